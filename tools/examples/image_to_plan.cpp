// image_to_plan — from an image file to a plan, through the library alone.
//
// The perception layer finds the AprilTag of every block in the image, classifies its colour,
// material and shape, calibrates the confidences and grounds them into weighted atoms
// (`p::block(bN).`, annotated disjunctions for the attributes, `p::blocked(S).` per site). The
// planner takes those atoms as they are and returns the most probable plan whose towers satisfy
// the block world's objective under its rules (bk.pl + the ground-truth rule set H_GT +
// objective.pl, compiled into strata::domain), with its probability and pick/place actions.
//
//   image_to_plan IMAGE [DATA_DIR]
//
// DATA_DIR (default: world::default_data_dir(), i.e. $STRATA_DATA or the installed or
// source-tree datasets/) holds block_assembly/ with catalogue.json, world.json and
// calibration.json; when it is given, the rules are read from DATA_DIR/block_assembly too.
// Exit 0 with a plan, 1 when no plan exists, 2 on an error. `strata plan --rules h_gt.pl
// --atoms IMAGE` prints the same plan and probability.
#include <cstdio>
#include <exception>
#include <string>


#include "strata/domain/world.hpp"
#include "strata/perception/image_io.hpp"
#include "strata/perception/perception.hpp"
#include "strata/plan/plan.hpp"

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: image_to_plan IMAGE [DATA_DIR]\n");
    return 2;
  }
  namespace sp = strata::perception;
  namespace sd = strata::domain;
  const std::string image_path = argv[1];
  try {
    // 1. Perception: image -> detections -> calibrated, grounded weighted atoms.
    const std::string data = argc > 2 ? argv[2] : strata::world::default_data_dir();
    sp::Perceiver perceiver(data);  // catalogue, world and camera, the shipped calibration
    cv::Mat image = sp::read_image_file(image_path);  // PNG, JPEG, BMP, PNM; PerceptionError naming the file
    sp::SceneResult scene = perceiver.perceive(image);
    std::printf("perceived: %zu blocks, %zu weighted atoms, %zu annotated disjunctions\n", scene.blocks.size(),
                scene.grounding.atoms.size(), scene.grounding.groups.size());

    // 2. The rules: background knowledge, the rule set H and the objective, as one program.
    const sd::World world = argc > 2 ? sd::load_world(data + "/block_assembly") : sd::embedded_world();
    const std::string rules = world.bk + "\n" + world.h_gt + "\n" + world.objective + "\n";

    // 3. Planning: the most probable plan under ProbLog semantics over the perceived atoms.
    strata::plan::PlanOptions options;
    options.objective = world.spec.objective;         // what a plan is: the task's task.json "plan"
    options.heights = world.spec.generator.test.goal;  // the test task's goal: heights 2, 3, 4
    options.k = 0;                                     // the best plan only
    strata::plan::Session session(rules, options, "block_assembly");
    strata::plan::Result result = session.plan(scene.grounding.atoms, scene.grounding.groups);
    if (!result.best) {
      std::printf("no plan: %s\n", result.reason.c_str());
      return 1;
    }
    const strata::plan::Plan& plan = *result.best;
    std::printf("plan: P = %.6f\n", plan.probability);
    for (size_t i = 0; i < plan.towers.size(); ++i) {
      std::printf("  tower %zu at %s:", i + 1, plan.towers[i].site.c_str());
      for (const std::string& b : plan.towers[i].blocks) std::printf(" %s", b.c_str());
      std::printf("\n");
    }
    std::printf("actions:");
    for (const strata::plan::Action& a : plan.actions) std::printf(" %s", a.to_string().c_str());
    std::printf("\n");
    if (!plan.explanation.empty()) {
      const strata::plan::Influence& top = plan.explanation.front();
      std::printf("uncertainty that matters most: %s (p = %.4f)\n", top.atom.c_str(), top.p);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "image_to_plan: %s\n", e.what());
    return 2;
  }
  return 0;
}
