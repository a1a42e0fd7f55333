// Image to plan, end to end through the CLI: a stone block whose tag is badly occluded is
// avoided when another stone block can take its place, and the plan's report says why.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "strata/perception/perception.hpp"

namespace sp = strata::perception;
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

const std::string kData = std::string(STRATA_SOURCE_DIR) + "/datasets/block_assembly";

json plan_of(const fs::path& image, const fs::path& out) {
  std::string cmd = std::string(STRATA_CLI) + " plan --rules " + kData + "/h_gt.pl --atoms " + image.string() +
                    " --json > " + out.string() + " 2>/dev/null";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream in(out);
  return json::parse(in);
}

std::set<std::string> plan_blocks(const json& plan) {
  std::set<std::string> out;
  for (const auto& t : plan["towers"])
    for (const auto& b : t["blocks"]) out.insert(b.get<std::string>());
  return out;
}

}  // namespace

TEST(PlanFromImage, AvoidsABlockWhoseTagIsBadlyOccludedAndSaysWhy) {
  const sp::Table world = sp::Table::load(kData + "/world.json");
  const sp::Catalogue cat = sp::Catalogue::load(kData + "/catalogue.json");
  fs::path dir = fs::temp_directory_path() / ("strata_occluded_plan_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);

  // The default task, with one of its distractors made a real (textured) block, so that the
  // scene has four stone blocks where the goal (towers of 2, 3 and 4) needs three.
  sp::SceneSpec spec;
  spec.kind = sp::SceneKind::workspace;
  spec.task = world.default_task;
  auto stone = [&](int id) {
    const auto* b = cat.find(id);
    return b && b->material == "stone";
  };
  auto spare = std::find_if(spec.task.distractors.begin(), spec.task.distractors.end(), stone);
  ASSERT_NE(spare, spec.task.distractors.end()) << "the default task has no stone distractor to turn into a block";
  spec.task.distractors.erase(spare);
  const sp::RenderedScene scene = sp::render_scene(world, cat, spec, 11);
  ASSERT_TRUE(cv::imwrite((dir / "clean.png").string(), scene.image));

  json clean = plan_of(dir / "clean.png", dir / "clean.json");
  ASSERT_FALSE(clean["plan"].is_null()) << clean.dump();
  const std::set<std::string> used = plan_blocks(clean["plan"]);

  // A stone block of the clean plan: a fingertip over part of its tag's first row of data cells
  // (36h11: a 6x6 code inside a one-cell black border), inside the border so the tag is still
  // found, but its code read with errors.
  const sp::TrueBlock* victim = nullptr;
  for (const auto& b : scene.blocks)
    if (!b.distractor && stone(b.id) && used.count(cat.find(b.id)->constant)) victim = &b;
  ASSERT_NE(victim, nullptr);
  const std::string name = cat.find(victim->id)->constant;
  cv::Mat img = scene.image.clone();
  const auto& q = victim->tag_corners;
  auto at = [&](double u, double v) {  // bilinear in the tag's square, (0,0) at corner 0, (1,0) at corner 1
    auto c = [&](int i) { return cv::Point2d(q[size_t(i)][0], q[size_t(i)][1]); };
    return c(0) * (1 - u) * (1 - v) + c(1) * u * (1 - v) + c(2) * u * v + c(3) * (1 - u) * v;
  };
  const double cells = 3;
  const double u0 = 1.0 / 8, u1 = u0 + cells / 8, v0 = 1.0 / 8, v1 = 2.0 / 8;
  std::vector<cv::Point> patch;
  for (auto [u, v] : {std::pair{u0, v0}, {u1, v0}, {u1, v1}, {u0, v1}}) {
    cv::Point2d p = at(u, v);
    patch.emplace_back(int(std::lround(p.x)), int(std::lround(p.y)));
  }
  cv::fillConvexPoly(img, patch, cv::Scalar(130, 160, 205), cv::LINE_AA);
  ASSERT_TRUE(cv::imwrite((dir / "occluded.png").string(), img));

  json occ = plan_of(dir / "occluded.png", dir / "occluded.json");
  ASSERT_FALSE(occ["plan"].is_null()) << occ.dump();
  EXPECT_FALSE(plan_blocks(occ["plan"]).count(name)) << name << " is still used: " << occ["plan"].dump();
  // The block was still seen, with less confidence, and the report names it and what limits it.
  bool seen = false;
  for (const auto& a : occ["atoms"])
    if (a["atom"] == "block(" + name + ")") seen = a["p"].get<double>() > 0;
  EXPECT_TRUE(seen) << "the occluded tag was not detected at all";
  bool reported = false;
  for (const auto& a : occ["avoided"])
    if (a["block"] == name) {
      reported = true;
      std::printf("  %s\n", a["text"].get<std::string>().c_str());
      EXPECT_NE(a["text"].get<std::string>().find(name), std::string::npos) << a.dump();
      EXPECT_NE(a["limiting"]["atom"].get<std::string>().find(name), std::string::npos) << a.dump();
      EXPECT_LT(a["tower_probability"].get<double>(), occ["plan"]["probability"].get<double>()) << a.dump();
    }
  EXPECT_TRUE(reported) << occ["avoided"].dump();
  fs::remove_all(dir);
}
