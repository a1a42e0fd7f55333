// plan_example — the probabilistic planner as a perception pipeline would use it.
//
// A Session is made once from the rules (background knowledge, the rule set H, the objective);
// each camera frame's weighted atoms (what strata::perception's Grounding holds: `atoms` and
// `groups`) go to Session::plan, which returns the stage probabilities and the most probable
// goal-satisfying plan with its pick/place actions. Frames that differ only in probabilities
// re-use the compiled circuits. One Session per thread.
//
//   plan_example [DATA_DIR]     (default: the source tree's datasets/)
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "strata/plan/plan.hpp"
#include "strata/world/task.hpp"

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Stands in for perception: twelve blocks with presence and material probabilities, two
// obstacle markers. Frame f jitters the probabilities (same atoms: a re-evaluation).
void frame(int f, std::vector<strata::logic::WeightedAtom>& atoms, std::vector<strata::logic::CategoricalGroup>& groups) {
  static const char* blocks[][2] = {{"b0", "stone"},  {"b4", "stone"},  {"b8", "stone"},  {"b16", "brick"},
                                    {"b20", "brick"}, {"b24", "brick"}, {"b31", "glass"}, {"b35", "glass"},
                                    {"b49", "wood"},  {"b7", "stone"},  {"b26", "brick"}, {"b42", "glass"}};
  static const char* next[] = {"brick", "glass", "wood", "stone"};
  std::mt19937 rng(1000 + f);  // seeded: the same frames every run
  std::uniform_real_distribution<double> u(-0.04, 0.04);
  atoms.clear();
  groups.clear();
  for (auto& b : blocks) {
    std::string id = b[0], m = b[1];
    atoms.push_back({"block(" + id + ")", 0.92 + u(rng)});
    int mi = m == "stone" ? 0 : m == "brick" ? 1 : m == "glass" ? 2 : 3;
    double p = 0.88 + u(rng);
    groups.push_back({"material(" + id + ")",
                      {{"material(" + id + "," + m + ")", p}, {"material(" + id + "," + next[mi] + ")", (1 - p) * 0.9}},
                      "block(" + id + ")"});
  }
  atoms.push_back({"blocked(s12)", 0.95 + u(rng)});
  atoms.push_back({"blocked(s32)", 0.95 + u(rng)});
}

}  // namespace

int main(int argc, char** argv) {
  std::string data = argc > 1 ? argv[1] : STRATA_DATA_DIR;
  std::string dir = data + "/block_assembly/";
  try {
    std::string rules = slurp(dir + "bk.pl") + slurp(dir + "h_gt.pl") + slurp(dir + "objective.pl");
    // The planner knows no world: what a plan is comes from the task folder's task.json.
    const strata::world::TaskSpec task = strata::world::TaskSpec::load(dir);
    strata::plan::PlanOptions opts;
    opts.objective = task.objective;
    opts.heights = task.generator.test.goal;  // 2, 3, 4
    opts.k = 2;
    strata::plan::Session session(rules, opts);
    std::vector<strata::logic::WeightedAtom> atoms;
    std::vector<strata::logic::CategoricalGroup> groups;
    for (int f = 0; f < 3; ++f) {
      frame(f, atoms, groups);
      strata::plan::Result r = session.plan(atoms, groups);
      std::printf("frame %d: %s, %.2f ms CPU, %.2f ms wall (generate %.2f, ground %.2f, compile %.2f, search %.2f, explain %.2f); "
                  "%zu site lists, candidate towers", f, r.stats.reused ? "re-evaluated" : "compiled", r.stats.cpu_ms, r.stats.total_ms,
                  r.stats.generate_ms, r.stats.ground_ms, r.stats.compile_ms, r.stats.search_ms, r.stats.explain_ms,
                  r.stats.site_lists);
      for (size_t c : r.stats.candidates) std::printf(" %zu", c);
      std::printf(", %zu evaluations\n", r.stats.evaluations);
      if (!r.best) {
        std::printf("  no plan: %s\n", r.reason.c_str());
        return 1;
      }
      std::printf("  P(goal) = %.4f\n", r.best->probability);
      for (const auto& t : r.best->towers) {
        std::printf("  tower at %s:", t.site.c_str());
        for (const auto& b : t.blocks) std::printf(" %s", b.c_str());
        std::printf("\n");
      }
      std::printf("  actions:");
      for (const auto& a : r.best->actions) std::printf(" %s", a.to_string().c_str());
      std::printf("\n");
      for (const auto& in : r.best->explanation)
        std::printf("  uncertain: %s (p=%.3f), %s it would give P=%.4f\n", in.atom.c_str(), in.p,
                    in.if_true ? "certain" : "ruled out", in.if_true ? in.p_goal_if_true : in.p_goal_if_false);
      for (const auto& alt : r.alternatives) std::printf("  alternative P = %.4f\n", alt.probability);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "plan_example: %s\n", e.what());
    return 2;
  }
  return 0;
}
