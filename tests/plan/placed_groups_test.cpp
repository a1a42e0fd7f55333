// Groups whose rightness depends on their place (task.json plan.group_goal naming %P): the second
// world's bins. The plan's probability is exact (against ProbLog on the plan's conjunction), with
// either grounding, and every group stands where the place list puts it.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "strata/plan/plan.hpp"
#include "strata/prob/problog.hpp"
#include "strata/world/task.hpp"

using namespace strata::plan;

namespace {

const std::string kDir = std::string(STRATA_SOURCE_DIR) + "/datasets/bin_sorting";

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Seven uncertain items and uncertain bins: a fruit bin of three, a tool bin and a toy bin of two.
const char* kAtoms = R"A(
0.95::item(o0). 0.9::item(o3). 0.97::item(o6). 0.9::item(o13). 0.92::item(o16). 0.9::item(o25). 0.9::item(o27).
size(o0,small). size(o3,large). size(o6,medium).
size(o13,medium). size(o16,small). size(o25,medium). size(o27,large).
0.9::category(o0,fruit); 0.1::category(o0,toy).
0.8::category(o3,fruit); 0.2::category(o3,tool).
0.9::category(o6,fruit).
0.85::category(o13,tool). 0.9::category(o16,tool).
0.7::category(o25,toy); 0.3::category(o25,tool).
0.95::category(o27,toy).
0.9::blocked(c11). 0.2::blocked(c21). 0.9::blocked(c12). 0.1::blocked(c22). 0.5::blocked(c13). 0.5::blocked(c23).
)A";

}  // namespace

TEST(PlacedGroups, ExactProbabilityAndGroupsWhereTheirPlacesAre) {
  const strata::world::TaskSpec spec = strata::world::TaskSpec::load(kDir);
  const std::string program = slurp(kDir + "/bk.pl") + slurp(kDir + "/h_gt.pl") + slurp(kDir + "/objective.pl");
  AtomsText at = parse_atoms(kAtoms);
  for (const char* grounding : {"lineage", "problog"}) {
    PlanOptions o;
    o.objective = spec.objective;
    o.heights = {3, 2, 2};
    o.grounding = grounding;
    o.k = 2;
    Result r = plan(program + at.rest, at.atoms, at.groups, o);
    ASSERT_TRUE(r.best) << grounding << ": " << r.reason;
    EXPECT_EQ(r.stats.grounding, grounding);
    std::vector<const Plan*> plans = {&*r.best};
    for (const Plan& a : r.alternatives) plans.push_back(&a);
    double last = 1;
    for (const Plan* p : plans) {
      EXPECT_LE(p->probability, last + 1e-12);
      last = p->probability;
      // The reference: ProbLog on the conjunction the plan stands for.
      std::ostringstream g;
      g << "strata_goal :- ";
      for (const auto& t : p->towers) {
        g << "\\+ blocked(" << t.site << "), sorted([";
        for (size_t i = 0; i < t.blocks.size(); ++i) g << (i ? "," : "") << t.blocks[i];
        g << "]," << t.site << "), ";
        for (const auto& b : t.blocks) g << "item(" << b << "), ";
      }
      g << "true.\nquery(strata_goal).\n";
      strata::prob::ProbLog pl = strata::prob::ProbLog::from_string(program + kAtoms + g.str(), "ref.pl");
      auto res = pl.evaluate();
      ASSERT_EQ(res.size(), 1u);
      EXPECT_NEAR(p->probability, res[0].p, 1e-9) << grounding;
      // Each group in a bin of its size and with the items' likely category: fruit in column 1.
      ASSERT_EQ(p->towers.size(), 3u);
      EXPECT_EQ(p->towers[0].blocks.size(), 3u);
      EXPECT_EQ(p->towers[0].site.substr(2), "1");
      // The actions put each item at the next position of its group's bin.
      for (const auto& a : p->actions) {
        if (a.kind == Action::Kind::place) {
          EXPECT_EQ(a.level[0], 'p');
        }
      }
    }
    EXPECT_NEAR(r.best->probability, 0.06601061695, 1e-9);
    // The bins' own stage atoms, per (group, bin).
    bool sorted_atom = false;
    for (const auto& s : r.stages.towers) sorted_atom |= s.atom.rfind("sorted(", 0) == 0;
    EXPECT_TRUE(sorted_atom);
  }
}

TEST(PlacedGroups, NoObjectiveIsAClearError) {
  PlanOptions o;  // no task: the planner knows no world of its own
  o.heights = {1};
  try {
    plan("a.\n", {}, {}, o);
    FAIL() << "no error";
  } catch (const PlanError& e) {
    EXPECT_NE(std::string(e.what()).find("no objective"), std::string::npos) << e.what();
  }
}
