// The probabilistic planner: noise-free scenes, an occluded block, best-first against brute
// force, the minimum-probability floor, re-evaluation with new weights, stage probabilities.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "strata/logic/engine.hpp"
#include "strata/plan/plan.hpp"
#include "strata/prob/problog.hpp"
#include "strata/world/task.hpp"

using strata::logic::CategoricalGroup;
using strata::logic::WeightedAtom;
using namespace strata::plan;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The block world's objective (datasets/block_assembly/task.json) and its test goal, heights 2, 3, 4.
PlanOptions Opts() {
  static const strata::world::TaskSpec spec = strata::world::TaskSpec::load(std::string(STRATA_SOURCE_DIR) + "/datasets/block_assembly");
  PlanOptions o;
  o.objective = spec.objective;
  o.heights = {2, 3, 4};
  return o;
}

std::string rules() {
  static const std::string text = [] {
    std::string d = std::string(STRATA_SOURCE_DIR) + "/datasets/block_assembly/";
    return slurp(d + "bk.pl") + "\n" + slurp(d + "h_gt.pl") + "\n" + slurp(d + "objective.pl") + "\n";
  }();
  return text;
}

struct Scene {
  std::vector<WeightedAtom> atoms;
  std::vector<CategoricalGroup> groups;
  std::map<std::string, std::string> truth;  // block -> material
};

const std::vector<std::string> kMaterials = {"stone", "brick", "glass", "wood"};

// The default task's twelve blocks (3 stone, 3 brick, 2 glass, 1 wood, and three more:
// a stone, a brick and a glass one), s12 and s32 blocked.
Scene scene(double p_block, double p_material, double p_blocked, std::mt19937* rng = nullptr) {
  const std::vector<std::pair<std::string, std::string>> blocks = {
      {"b0", "stone"}, {"b4", "stone"},  {"b8", "stone"},  {"b16", "brick"}, {"b20", "brick"}, {"b24", "brick"},
      {"b31", "glass"}, {"b35", "glass"}, {"b49", "wood"},  {"b7", "stone"},  {"b26", "brick"}, {"b42", "glass"}};
  Scene s;
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  for (const auto& [b, m] : blocks) {
    s.truth[b] = m;
    double pb = std::clamp(p_block + (rng ? u(*rng) : 0.0), 0.0, 1.0);
    s.atoms.push_back({"block(" + b + ")", pb});
    CategoricalGroup g{"material(" + b + ")", {}, "block(" + b + ")"};
    double pm = std::clamp(p_material + (rng ? u(*rng) : 0.0), 0.0, 1.0);
    g.atoms.push_back({"material(" + b + "," + m + ")", pm});
    if (pm < 1) {
      size_t other = (std::find(kMaterials.begin(), kMaterials.end(), m) - kMaterials.begin() + 1) % 4;
      g.atoms.push_back({"material(" + b + "," + kMaterials[other] + ")", (1 - pm) * 0.8});
    }
    s.groups.push_back(g);
  }
  for (std::string site : {"s12", "s32"}) s.atoms.push_back({"blocked(" + site + ")", p_blocked});
  return s;
}

// The objective checked by the crisp engine in the true world of a noise-free scene.
bool satisfies(const Plan& p, const Scene& s, const std::vector<int>& heights) {
  strata::logic::Engine e;
  e.consult_string(rules(), "rules.pl");
  std::ostringstream facts;
  for (const auto& [b, m] : s.truth) facts << "block(" << b << "). material(" << b << "," << m << ").\n";
  facts << "blocked(s12). blocked(s32).\ngoal_heights([";
  for (size_t i = 0; i < heights.size(); ++i) facts << (i ? "," : "") << heights[i];
  facts << "]).\n";
  e.consult_string(facts.str(), "facts.pl");
  std::string ts = "[", ss = "[";
  for (size_t i = 0; i < p.towers.size(); ++i) {
    ts += (i ? "," : "") + std::string("[");
    for (size_t j = 0; j < p.towers[i].blocks.size(); ++j) ts += (j ? "," : "") + p.towers[i].blocks[j];
    ts += "]";
    ss += (i ? "," : "") + p.towers[i].site;
  }
  return e.prove("objective(" + ts + "]," + ss + "])");
}

std::set<std::string> plan_blocks(const Plan& p) {
  std::set<std::string> out;
  for (const auto& t : p.towers) out.insert(t.blocks.begin(), t.blocks.end());
  return out;
}

}  // namespace

TEST(Planner, NoiseFreeSceneGivesACertainPlan) {
  Scene s = scene(1.0, 1.0, 1.0);
  Result r = plan(rules(), s.atoms, s.groups, Opts());
  ASSERT_TRUE(r.best) << r.reason;
  EXPECT_NEAR(r.best->probability, 1.0, 0.05);
  ASSERT_EQ(r.best->towers.size(), 3u);
  EXPECT_EQ(r.best->towers[0].site, "s22");
  EXPECT_EQ(r.best->towers[0].blocks.size(), 2u);
  EXPECT_EQ(r.best->towers[2].blocks.size(), 4u);
  EXPECT_TRUE(satisfies(*r.best, s, {2, 3, 4}));
  ASSERT_EQ(r.best->actions.size(), 18u);
  EXPECT_EQ(r.best->actions[0].to_string(), "pick(" + r.best->towers[0].blocks[0] + ")");
  EXPECT_EQ(r.best->actions[1].to_string(), "place(" + r.best->towers[0].blocks[0] + ",s22,z1)");
  EXPECT_EQ(r.best->actions[17].kind, Action::Kind::place);
  EXPECT_EQ(r.best->actions[17].level, "z4");
  EXPECT_TRUE(r.best->explanation.empty());  // nothing is uncertain
  for (const auto& a : r.alternatives) EXPECT_TRUE(satisfies(a, s, {2, 3, 4}));
}

TEST(Planner, ExplanationNamesAnObstacleThatMayBeThere) {
  // Certain blocks; the free sites s21 and s23, which every plan needs (s12 and s32 are
  // blocked), may hold an obstacle (0.3 and 0.1): P = 0.7 * 0.9, and the explanation says that
  // ruling the obstacles out matters, s21's most.
  Scene s = scene(1.0, 1.0, 1.0);
  s.atoms.push_back({"blocked(s21)", 0.3});
  s.atoms.push_back({"blocked(s23)", 0.1});
  Result r = plan(rules(), s.atoms, s.groups, Opts());
  ASSERT_TRUE(r.best) << r.reason;
  EXPECT_NEAR(r.best->probability, 0.63, 1e-9);
  ASSERT_GE(r.best->explanation.size(), 2u);
  const Influence& top = r.best->explanation[0];
  EXPECT_EQ(top.atom, "blocked(s21)");
  EXPECT_FALSE(top.if_true);
  EXPECT_NEAR(top.p_goal_if_false, 0.9, 1e-9);
  EXPECT_NEAR(top.gain, 0.9 - 0.63, 1e-9);
  EXPECT_EQ(r.best->explanation[1].atom, "blocked(s23)");
  EXPECT_NEAR(r.best->explanation[1].gain, 0.7 - 0.63, 1e-9);
}

TEST(Planner, NoisyScenePlanStillSatisfiesTheGoal) {
  std::mt19937 rng(7);
  Scene s = scene(0.93, 0.9, 0.95, &rng);
  Result r = plan(rules(), s.atoms, s.groups, Opts());
  ASSERT_TRUE(r.best) << r.reason;
  EXPECT_TRUE(satisfies(*r.best, s, {2, 3, 4}));
  EXPECT_GT(r.best->probability, 0.2);
  EXPECT_LT(r.best->probability, 1.0);
  ASSERT_FALSE(r.best->explanation.empty());
  for (size_t i = 1; i < r.best->explanation.size(); ++i)
    EXPECT_GE(r.best->explanation[i - 1].gain, r.best->explanation[i].gain);
  double prev = r.best->probability;
  for (const auto& a : r.alternatives) {
    EXPECT_LE(a.probability, prev + 1e-12);
    prev = a.probability;
  }
}

TEST(Planner, AvoidsAnOccludedStoneBlockAndSaysWhy) {
  Scene s = scene(0.97, 0.95, 0.95);
  for (auto& a : s.atoms)
    if (a.atom == "block(b0)") a.p = 0.3;  // b0's tag badly occluded; b7 is a stone block too
  Result r = plan(rules(), s.atoms, s.groups, Opts());
  ASSERT_TRUE(r.best) << r.reason;
  EXPECT_FALSE(plan_blocks(*r.best).count("b0"));
  EXPECT_TRUE(plan_blocks(*r.best).count("b7"));
  auto it = std::find_if(r.avoided.begin(), r.avoided.end(), [](const Avoided& a) { return a.block == "b0"; });
  ASSERT_NE(it, r.avoided.end());
  EXPECT_EQ(it->limiting.atom, "block(b0)");
  EXPECT_NEAR(it->limiting.p, 0.3, 1e-12);
  EXPECT_NE(it->text.find("block(b0)"), std::string::npos);
  EXPECT_LT(it->tower_probability, r.best->probability);
  // Without an alternative (b7 gone), the plan must use b0, and its explanation names it first.
  Scene t = s;
  t.atoms.erase(std::remove_if(t.atoms.begin(), t.atoms.end(), [](const WeightedAtom& a) { return a.atom == "block(b7)"; }),
                t.atoms.end());
  t.groups.erase(std::remove_if(t.groups.begin(), t.groups.end(), [](const CategoricalGroup& g) { return g.condition == "block(b7)"; }),
                 t.groups.end());
  Result r2 = plan(rules(), t.atoms, t.groups, Opts());
  ASSERT_TRUE(r2.best) << r2.reason;
  EXPECT_TRUE(plan_blocks(*r2.best).count("b0"));
  ASSERT_FALSE(r2.best->explanation.empty());
  EXPECT_EQ(r2.best->explanation[0].atom, "block(b0)");
  EXPECT_LT(r2.best->probability, 0.3 + 1e-9);
}

// Five blocks with uncertain materials and presence, heights 1 and 2, uncertain sites:
// every pair of disjoint towers and every ordered pair of distinct sites, each plan's
// P(objective(Towers, Sites)) computed by ProbLog on its own. With `shared`, every material
// also depends on one atom (the light), so the towers are not independent.
void brute_force(bool shared, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.05, 0.95);
  std::vector<std::string> blocks = {"b1", "b2", "b3", "b4", "b5"};
  std::vector<std::string> sites = {"s11", "s12", "s13", "s21", "s22", "s23", "s31", "s32", "s33"};
  std::vector<WeightedAtom> atoms;
  std::vector<CategoricalGroup> groups;
  for (const auto& b : blocks) {
    atoms.push_back({"block(" + b + ")", u(rng)});
    double a = u(rng), c = u(rng) * (1 - a);
    groups.push_back({"material(" + b + ")",
                      {{"material(" + b + "," + kMaterials[rng() % 2] + ")", a},
                       {"material(" + b + "," + kMaterials[2 + rng() % 2] + ")", c}},
                      shared ? "block(" + b + "), light" : "block(" + b + ")"});
  }
  if (shared) atoms.push_back({"light", 0.7});
  // A shared atom: one obstacle in front of two sites' view (both depend on it).
  atoms.push_back({"blocked(s21)", 0.4});
  atoms.push_back({"blocked(s23)", 0.2});
  std::string prog = rules() + "goal_heights([1,2]).\n";
  PlanOptions opts = Opts();
  opts.heights = {1, 2};
  opts.k = 12;
  Result r = plan(prog, atoms, groups, opts);
  ASSERT_TRUE(r.best) << r.reason;

  std::ostringstream q;
  std::vector<std::string> plans;
  for (const auto& t1 : blocks)
    for (const auto& a : blocks)
      for (const auto& b : blocks) {
        if (a == b || a == t1 || b == t1) continue;
        for (const auto& s1 : sites)
          for (const auto& s2 : sites) {
            if (s1 == s2) continue;
            plans.push_back("objective([[" + t1 + "],[" + a + "," + b + "]],[" + s1 + "," + s2 + "])");
            q << "query(" << plans.back() << ").\n";
          }
      }
  strata::prob::ProbLog pl = strata::prob::ProbLog::from_string(prog + q.str(), "brute.pl");
  pl.add_weighted(atoms, groups);
  std::map<std::string, double> brute;
  std::vector<double> ps;
  for (const auto& x : pl.evaluate()) {
    brute[x.atom] = x.p;
    if (x.p > 0) ps.push_back(x.p);
  }
  std::sort(ps.rbegin(), ps.rend());
  std::vector<Plan> got{*r.best};
  got.insert(got.end(), r.alternatives.begin(), r.alternatives.end());
  ASSERT_EQ(got.size(), std::min<size_t>(13, ps.size()));
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_NEAR(got[i].probability, ps[i], 1e-9) << i;
    const auto& t = got[i].towers;
    std::string key = "objective([[" + t[0].blocks[0] + "],[" + t[1].blocks[0] + "," + t[1].blocks[1] + "]],[" +
                      t[0].site + "," + t[1].site + "])";
    ASSERT_TRUE(brute.count(key)) << key;
    EXPECT_NEAR(got[i].probability, brute[key], 1e-9) << key;
  }
  EXPECT_EQ(r.stats.independent, !shared);
  EXPECT_LT(r.stats.evaluations, plans.size());
}

TEST(Planner, BestFirstEqualsBruteForce) {
  for (unsigned seed : {11u, 12u, 13u}) brute_force(false, seed);
}

TEST(Planner, BestFirstEqualsBruteForceWithSharedAtoms) {
  for (unsigned seed : {21u, 22u}) brute_force(true, seed);
}

TEST(Planner, MinimumProbabilityFloor) {
  std::mt19937 rng(3);
  Scene s = scene(0.9, 0.85, 0.9, &rng);
  PlanOptions opts = Opts();
  opts.min_prob = 0.99;
  Result r = plan(rules(), s.atoms, s.groups, opts);
  EXPECT_FALSE(r.best);
  EXPECT_TRUE(r.alternatives.empty());
  EXPECT_NE(r.reason.find("minimum probability"), std::string::npos) << r.reason;
  opts.min_prob = 0;
  Result r0 = plan(rules(), s.atoms, s.groups, opts);
  ASSERT_TRUE(r0.best);
  EXPECT_LT(r0.best->probability, 0.99);
  opts.min_prob = r0.best->probability * 0.999;
  Result r1 = plan(rules(), s.atoms, s.groups, opts);
  ASSERT_TRUE(r1.best);
  EXPECT_NEAR(r1.best->probability, r0.best->probability, 1e-12);
  for (const auto& a : r1.alternatives) EXPECT_GE(a.probability, opts.min_prob);
}

TEST(Planner, NoPlanWithoutEnoughBlocks) {
  Scene s = scene(1.0, 1.0, 1.0);
  // Only two stone blocks left: three towers need three.
  for (auto& a : s.atoms)
    if (a.atom == "block(b0)" || a.atom == "block(b7)") a.p = 0;
  Result r = plan(rules(), s.atoms, s.groups, Opts());
  EXPECT_FALSE(r.best);
  EXPECT_FALSE(r.reason.empty());
}

TEST(Planner, SessionReevaluatesWhenOnlyWeightsChange) {
  std::mt19937 rng(5);
  Scene s = scene(0.9, 0.85, 0.9, &rng);
  Session session(rules(), Opts());
  Result a = session.plan(s.atoms, s.groups);
  EXPECT_FALSE(a.stats.reused);
  ASSERT_TRUE(a.best);
  Scene t = s;
  for (auto& x : t.atoms) x.p = std::min(0.99, x.p * 1.05);
  for (auto& g : t.groups) g.atoms[0].p = std::min(0.95, g.atoms[0].p + 0.05), g.atoms[1].p = 0.04;
  Result b = session.plan(t.atoms, t.groups);
  EXPECT_TRUE(b.stats.reused);
  ASSERT_TRUE(b.best);
  Result fresh = plan(rules(), t.atoms, t.groups, Opts());
  ASSERT_TRUE(fresh.best);
  EXPECT_NEAR(b.best->probability, fresh.best->probability, 1e-12);
  EXPECT_GT(b.best->probability, a.best->probability);
  ASSERT_EQ(b.stages.atoms.size(), fresh.stages.atoms.size());
  for (size_t i = 0; i < b.stages.atoms.size(); ++i) EXPECT_NEAR(b.stages.atoms[i].p, fresh.stages.atoms[i].p, 1e-12);
  // A new atom changes the structure: rebuilt, and the same as a fresh session's.
  t.atoms.push_back({"blocked(s21)", 0.1});
  Result c = session.plan(t.atoms, t.groups);
  EXPECT_FALSE(c.stats.reused);
  Result cf = plan(rules(), t.atoms, t.groups, Opts());
  ASSERT_TRUE(c.best) << c.reason;
  ASSERT_TRUE(cf.best) << cf.reason;
  EXPECT_NEAR(c.best->probability, cf.best->probability, 1e-12);
  EXPECT_EQ(c.stats.site_lists, cf.stats.site_lists);
  // And back to the first scene.
  Result d = session.plan(s.atoms, s.groups);
  EXPECT_FALSE(d.stats.reused);
  ASSERT_TRUE(d.best) << d.reason;
  EXPECT_NEAR(d.best->probability, a.best->probability, 1e-12);
}

TEST(Planner, StageProbabilitiesMatchProbLog) {
  std::mt19937 rng(9);
  Scene s = scene(0.9, 0.8, 0.9, &rng);
  Result r = plan(rules(), s.atoms, s.groups, Opts());
  ASSERT_TRUE(r.best);
  std::string t0 = "[";
  for (size_t j = 0; j < r.best->towers[0].blocks.size(); ++j) t0 += (j ? "," : "") + r.best->towers[0].blocks[j];
  std::string tower = "tower_from(" + t0 + "],z1)";
  strata::prob::ProbLog pl = strata::prob::ProbLog::from_string(
      rules() + "query(target_z(b16,z2)). query(" + tower + "). query(tower_site([s23,s21,s22])).\n", "q.pl");
  pl.add_weighted(s.atoms, s.groups);
  std::map<std::string, double> ref;
  for (const auto& x : pl.evaluate()) ref[x.atom] = x.p;
  auto find = [](const std::vector<StageProbability>& v, const std::string& a) {
    for (const auto& x : v)
      if (x.atom == a) return x.p;
    return -1.0;
  };
  EXPECT_NEAR(find(r.stages.atoms, "target_z(b16,z2)"), ref["target_z(b16,z2)"], 1e-12);
  EXPECT_NEAR(find(r.stages.towers, tower), ref[tower], 1e-12);
  EXPECT_NEAR(find(r.stages.sites, "tower_site([s23,s21,s22])"), ref["tower_site([s23,s21,s22])"], 1e-12);
  // The plan's probability is P(objective(Towers, Sites)) as ProbLog computes it.
  const Plan& p = *r.best;
  std::string goal = "objective([";
  for (size_t i = 0; i < p.towers.size(); ++i) {
    goal += (i ? ",[" : "[");
    for (size_t j = 0; j < p.towers[i].blocks.size(); ++j) goal += (j ? "," : "") + p.towers[i].blocks[j];
    goal += "]";
  }
  goal += "],[" + p.towers[0].site + "," + p.towers[1].site + "," + p.towers[2].site + "])";
  strata::prob::ProbLog pg =
      strata::prob::ProbLog::from_string(rules() + "goal_heights([2,3,4]).\nquery(" + goal + ").\n", "g.pl");
  pg.add_weighted(s.atoms, s.groups);
  EXPECT_NEAR(pg.evaluate()[0].p, p.probability, 1e-9);
}

TEST(Planner, ParseAtomsAndJson) {
  AtomsText a = parse_atoms("0.9::block(b1).\n0.8::material(b1,stone); 0.1::material(b1,brick) :- block(b1).\n"
                            "goal_heights([2]).\n");
  ASSERT_EQ(a.atoms.size(), 1u);
  EXPECT_EQ(a.atoms[0].atom, "block(b1)");
  ASSERT_EQ(a.groups.size(), 1u);
  EXPECT_EQ(a.groups[0].condition, "block(b1)");
  ASSERT_EQ(a.groups[0].atoms.size(), 2u);
  EXPECT_DOUBLE_EQ(a.groups[0].atoms[1].p, 0.1);
  EXPECT_NE(a.rest.find("goal_heights([2])"), std::string::npos);
  EXPECT_THROW(parse_atoms("1.5::a."), PlanError);
  Scene s = scene(1.0, 1.0, 1.0);
  Result r = plan(rules(), s.atoms, s.groups, Opts());
  std::string j = to_json(r);
  EXPECT_NE(j.find("\"actions\":[\"pick("), std::string::npos);
  EXPECT_NE(j.find("\"site\":\"s22\""), std::string::npos);
}

TEST(Planner, LineageAndProbLogGroundingAgree) {
  std::mt19937 rng(17);
  Scene s = scene(0.9, 0.8, 0.9, &rng);
  PlanOptions lo = Opts(), po = Opts();
  lo.grounding = "lineage";
  po.grounding = "problog";
  Result a = plan(rules(), s.atoms, s.groups, lo);
  Result b = plan(rules(), s.atoms, s.groups, po);
  EXPECT_EQ(a.stats.grounding, "lineage");
  EXPECT_EQ(b.stats.grounding, "problog");
  ASSERT_TRUE(a.best && b.best);
  EXPECT_NEAR(a.best->probability, b.best->probability, 1e-12);
  ASSERT_EQ(a.alternatives.size(), b.alternatives.size());
  for (size_t i = 0; i < a.alternatives.size(); ++i)
    EXPECT_NEAR(a.alternatives[i].probability, b.alternatives[i].probability, 1e-12);
  EXPECT_EQ(a.stats.candidates, b.stats.candidates);
  EXPECT_EQ(a.stats.site_lists, b.stats.site_lists);
  std::map<std::string, double> sb;
  for (const auto& x : b.stages.atoms) sb[x.atom] = x.p;
  ASSERT_EQ(a.stages.atoms.size(), sb.size());
  for (const auto& x : a.stages.atoms) EXPECT_NEAR(x.p, sb[x.atom], 1e-12) << x.atom;
  // A program with its own probabilistic clause: auto falls back to ProbLog's grounder.
  Result c = plan(rules() + "0.9::lit.\n", s.atoms, s.groups, Opts());
  EXPECT_EQ(c.stats.grounding, "problog");
  EXPECT_FALSE(c.stats.fallback.empty());
  ASSERT_TRUE(c.best);
  EXPECT_NEAR(c.best->probability, a.best->probability, 1e-12);
  lo.grounding = "lineage";
  EXPECT_THROW(plan(rules() + "0.9::lit.\n", s.atoms, s.groups, lo), PlanError);
}

// Rules with a cycle through ground calls (a site reaches the anchor over uncertain links, which
// go both ways) and a recursive predicate called on many towers: the compiled lineage (tabled
// there) gives the ProbLog grounder's plans and stage probabilities.
TEST(Planner, LineageOfCyclicRulesEqualsProbLogGrounding) {
  std::string prog = rules();
  const std::string old = "anchor_neighbour(S) :- adj_h(S,A), goal_anchor(A).\n"
                          "anchor_neighbour(S) :- adj_v(S,A), goal_anchor(A).\n";
  size_t at = prog.find(old);
  ASSERT_NE(at, std::string::npos);
  prog.replace(at, old.size(),
               "anchor_neighbour(S) :- goal_anchor(A), S \\== A, reaches(S,A).\n"
               "reaches(X,Y) :- link(X,Y).\n"
               "reaches(X,Y) :- link(X,Z), reaches(Z,Y).\n");
  std::mt19937 rng(29);
  Scene s = scene(0.9, 0.8, 0.9, &rng);
  const std::vector<std::pair<std::string, double>> links = {
      {"link(s21,s22)", 0.8}, {"link(s22,s21)", 0.7}, {"link(s23,s21)", 0.9}, {"link(s21,s23)", 0.6},
      {"link(s12,s23)", 0.5}, {"link(s23,s12)", 0.5}, {"link(s32,s22)", 0.3}, {"link(s22,s32)", 0.95}};
  for (const auto& [a, p] : links) s.atoms.push_back({a, p});
  PlanOptions lo = Opts(), po = Opts();
  lo.grounding = "lineage";
  po.grounding = "problog";
  Result a = plan(prog, s.atoms, s.groups, lo);
  Result b = plan(prog, s.atoms, s.groups, po);
  ASSERT_EQ(a.stats.grounding, "lineage") << a.stats.fallback;
  ASSERT_TRUE(a.best && b.best) << a.reason << " / " << b.reason;
  EXPECT_NEAR(a.best->probability, b.best->probability, 1e-12);
  ASSERT_EQ(a.alternatives.size(), b.alternatives.size());
  for (size_t i = 0; i < a.alternatives.size(); ++i)
    EXPECT_NEAR(a.alternatives[i].probability, b.alternatives[i].probability, 1e-12) << i;
  std::map<std::string, double> sb;
  for (const auto& x : b.stages.sites) sb[x.atom] = x.p;
  ASSERT_FALSE(a.stages.sites.empty());
  for (const auto& x : a.stages.sites) {
    ASSERT_TRUE(sb.count(x.atom)) << x.atom;
    EXPECT_NEAR(x.p, sb[x.atom], 1e-12) << x.atom;
  }
  // The same cycle through a non-ground call (reaches(S,A) before A is known): its table's
  // answers are the A's with their proofs' choice sets, finitely many.
  std::string open = prog;
  const std::string ground = "anchor_neighbour(S) :- goal_anchor(A), S \\== A, reaches(S,A).\n";
  at = open.find(ground);
  ASSERT_NE(at, std::string::npos);
  open.replace(at, ground.size(), "anchor_neighbour(S) :- reaches(S,A), goal_anchor(A), S \\== A.\n");
  Result c = plan(open, s.atoms, s.groups, lo);
  ASSERT_TRUE(c.best) << c.reason;
  EXPECT_NEAR(c.best->probability, b.best->probability, 1e-12);
  ASSERT_EQ(c.alternatives.size(), b.alternatives.size());
  for (size_t i = 0; i < c.alternatives.size(); ++i)
    EXPECT_NEAR(c.alternatives[i].probability, b.alternatives[i].probability, 1e-12) << i;
  // A lineage query that takes more than lineage_steps hands the program to the ProbLog grounder.
  PlanOptions ao = Opts();
  ao.lineage_steps = 1000;
  Result d = plan(prog, s.atoms, s.groups, ao);
  EXPECT_EQ(d.stats.grounding, "problog");
  EXPECT_NE(d.stats.fallback.find("limit"), std::string::npos) << d.stats.fallback;
  ASSERT_TRUE(d.best) << d.reason;
  EXPECT_NEAR(d.best->probability, b.best->probability, 1e-12);
}

TEST(Planner, ErrorsKeepTheirSourceLocation) {
  // A syntax error in the rules, and one in a weighted atom: PlanError carries where it is.
  try {
    Session s("ok.\np(X) :- q(X.\n", Opts(), "rules.pl");
    FAIL() << "expected PlanError";
  } catch (const PlanError& e) {
    ASSERT_TRUE(e.location().has_value()) << e.what();
    EXPECT_EQ(e.location()->line, 2);
    EXPECT_EQ(e.location()->file_name(), "rules.pl");
  }
  Scene s = scene(1.0, 1.0, 1.0);
  s.atoms.push_back({"block(b99", 0.5});
  try {
    plan(rules(), s.atoms, s.groups, Opts());
    FAIL() << "expected PlanError";
  } catch (const strata::Error& e) {  // the one base class of every layer's errors
    EXPECT_NE(dynamic_cast<const PlanError*>(&e), nullptr);
    ASSERT_TRUE(e.location().has_value()) << e.what();
    EXPECT_NE(std::string(e.what()).find("weighted atom block(b99"), std::string::npos) << e.what();
  }
}
