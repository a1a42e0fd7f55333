// Tests of the block-assembly world: generator, planner, simulator, demonstrations, metrics,
// Popper export, and (with the ilp layer) the staged learner.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "strata/domain/demos.hpp"
#include "strata/domain/metrics.hpp"
#include "strata/domain/planner.hpp"
#include "strata/domain/program.hpp"
#include "strata/domain/world.hpp"
#include "strata/logic/engine.hpp"
#include "strata/domain/staged.hpp"

using namespace strata::domain;

namespace {

const World& W() { return embedded_world(); }
// The block world with the auxiliary anchor_neighbour/1 stage (stages_neighbour.txt): every target
// learned in milliseconds, for the tests of the staged machinery rather than of tower_site's search.
const World& WN() {
  static const World w = with_stages(embedded_world(), "stages_neighbour.txt");
  return w;
}

int count_material(const Task& t, const std::string& m) {
  int n = 0;
  for (int id : t.blocks)
    if (!t.is_distractor(id) && W().catalogue.at(id).material == m) ++n;
  return n;
}

std::string read(const std::string& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST(DomainWorld, EmbeddedMatchesTheRepositoryFiles) {
  World disk = load_world(std::string(STRATA_SOURCE_DIR) + "/datasets/block_assembly");
  EXPECT_EQ(disk.bk, W().bk);
  EXPECT_EQ(disk.h_gt, W().h_gt);
  EXPECT_EQ(disk.objective, W().objective);
  ASSERT_EQ(W().catalogue.blocks.size(), 60u);
  EXPECT_EQ(W().catalogue.at(17).constant, "b17");
  EXPECT_EQ(W().catalogue.at(17).material, "brick");  // 17 = 1*15 + 0*3 + 2
  EXPECT_EQ(W().catalogue.at(17).shape, "prism");
  ASSERT_GE(W().stages.size(), 3u);
  EXPECT_EQ(W().stages.front().target, "target_z");
  EXPECT_EQ(W().stages.back().target, "tower_site");
  EXPECT_EQ(W().stages.front().inject.size(), 1u);
}

TEST(DomainGenerator, CountsHeightsBlockedSitesAndDisjointIdentities) {
  for (int rep = 0; rep < 10; ++rep) {
    Repetition r = generate_repetition(W(), 7, rep);
    ASSERT_EQ(r.train.size(), 4u);
    std::set<int> all;
    std::vector<const Task*> tasks;
    for (const auto& t : r.train) tasks.push_back(&t);
    tasks.push_back(&r.test);
    for (const Task* t : tasks) {
      EXPECT_EQ(t->blocks.size(), 12u) << t->name;
      for (int id : t->blocks) EXPECT_TRUE(all.insert(id).second) << "block " << id << " dealt twice";
      EXPECT_EQ(count_material(*t, "stone"), 3);
      EXPECT_EQ(count_material(*t, "brick"), 3);
      EXPECT_EQ(count_material(*t, "glass"), 2);
      EXPECT_EQ(count_material(*t, "wood"), t->test ? 1 : 0);
      EXPECT_EQ(t->distractors.size(), t->test ? 3u : 4u);
      EXPECT_EQ(t->heights, t->test ? (std::vector<int>{2, 3, 4}) : (std::vector<int>{2, 3, 3}));
      ASSERT_EQ(t->blocked.size(), 2u);
      for (const auto& s : t->blocked) {
        bool training_site = s == r.train_places.at(0) || s == r.train_places.at(1);
        EXPECT_EQ(training_site, t->test) << t->name << " blocks " << s;
      }
    }
    EXPECT_EQ(all.size(), 60u);
    ASSERT_EQ(r.train_places.size(), 2u);
    EXPECT_TRUE(r.train_places[0] == "s21" || r.train_places[0] == "s23");
    EXPECT_TRUE(r.train_places[1] == "s12" || r.train_places[1] == "s32");
  }
}

TEST(DomainGenerator, Deterministic) {
  Repetition a = generate_repetition(W(), 3, 2), b = generate_repetition(W(), 3, 2);
  Repetition c = generate_repetition(W(), 4, 2);
  EXPECT_EQ(task_facts(a.train[1], W()), task_facts(b.train[1], W()));
  EXPECT_EQ(task_facts(a.test, W()), task_facts(b.test, W()));
  EXPECT_NE(task_facts(a.test, W()), task_facts(c.test, W()));
  // Distractors have no material fact.
  std::string f = task_facts(a.test, W());
  for (int id : a.test.distractors) {
    std::string b0 = W().catalogue.at(id).constant;
    EXPECT_EQ(f.find("material(" + b0 + ","), std::string::npos);
    EXPECT_NE(f.find("color(" + b0 + ","), std::string::npos);
  }
}

TEST(DomainPlanner, GroundTruthPlanOnTheTestTask) {
  Repetition r = generate_repetition(W(), 1, 0);
  Planner p(W(), r.test, W().h_gt);
  auto plan = p.first();
  ASSERT_TRUE(plan.has_value());
  ASSERT_EQ(plan->towers.size(), 3u);
  std::vector<std::string> sites;
  for (const auto& t : plan->towers) sites.push_back(t.site);
  EXPECT_EQ(sites[0], "s22");
  std::set<std::string> others(sites.begin() + 1, sites.end());
  EXPECT_EQ(others, (std::set<std::string>{r.test.blocked[0] == "s21" || r.test.blocked[1] == "s21" ? "s23" : "s21",
                                           r.test.blocked[0] == "s12" || r.test.blocked[1] == "s12" ? "s32" : "s12"}));
  ASSERT_EQ(plan->actions.size(), 18u);  // 9 blocks, a pick and a place each
  const std::vector<std::string> order = {"stone", "brick", "glass", "wood"};
  size_t i = 0;
  for (size_t t = 0; t < plan->towers.size(); ++t) {
    const std::vector<std::string>& blocks = plan->towers[t].blocks;
    EXPECT_EQ(blocks.size(), size_t(r.test.heights[t]));
    for (size_t k = 0; k < blocks.size(); ++k) {
      const Action& pick = plan->actions[i++];
      const Action& place = plan->actions[i++];
      EXPECT_EQ(pick.to_string(), "pick(" + blocks[k] + ")");
      EXPECT_EQ(place.to_string(), "place(" + blocks[k] + "," + sites[t] + ",z" + std::to_string(k + 1) + ")");
      int id = std::stoi(blocks[k].substr(1));
      EXPECT_EQ(W().catalogue.at(id).material, order[k]);
      EXPECT_FALSE(r.test.is_distractor(id));
    }
  }
  Simulator sim(W(), r.test);
  Execution e = sim.execute(plan->actions);
  EXPECT_TRUE(e.valid) << e.error;
  EXPECT_TRUE(e.goal);
  EXPECT_EQ(e.states.size(), 19u);
}

TEST(DomainObjective, SiteListsAreDistinct) {
  // objective_sites/1 on an unbound list of a given length: every answer has distinct sites
  Repetition r = generate_repetition(W(), 1, 0);
  strata::logic::Engine e;
  e.consult_string(W().bk + "\n" + task_facts(r.test, W()) + "\n" + W().h_gt + "\n" + W().objective, "task");
  auto q = e.query("length(S, 3), objective_sites(S)");
  int n = 0;
  while (q.next()) {
    std::string s = q.goal_text();
    ++n;
    std::set<std::string> sites;
    auto args = q.binding("S").args;
    for (const auto& a : args) sites.insert(a.name);
    EXPECT_EQ(sites.size(), 3u) << s;
  }
  EXPECT_GT(n, 0);
}

TEST(DomainSimulator, TransitionFunction) {
  Repetition r = generate_repetition(W(), 1, 0);
  Simulator sim(W(), r.train[0]);
  State s = sim.initial();
  std::string a = W().catalogue.at(r.train[0].blocks[0]).constant, b = W().catalogue.at(r.train[0].blocks[1]).constant;
  std::string why;
  EXPECT_FALSE(sim.apply(s, {Action::Kind::place, a, "s22", "z1"}, &why));  // not held
  ASSERT_TRUE(sim.apply(s, {Action::Kind::pick, a, "", ""}, &why)) << why;
  EXPECT_FALSE(sim.apply(s, {Action::Kind::pick, b, "", ""}, &why));         // hand full
  EXPECT_FALSE(sim.apply(s, {Action::Kind::place, a, "s22", "z2"}, &why));   // floating
  ASSERT_TRUE(sim.apply(s, {Action::Kind::place, a, "s22", "z1"}, &why)) << why;
  ASSERT_TRUE(sim.apply(s, {Action::Kind::pick, b, "", ""}, &why));
  ASSERT_TRUE(sim.apply(s, {Action::Kind::place, b, "s22", "z2"}, &why)) << why;
  EXPECT_FALSE(sim.apply(s, {Action::Kind::pick, a, "", ""}, &why));         // not clear
  EXPECT_EQ(s.at[b].level, 2);
  EXPECT_FALSE(sim.goal_satisfied(s));
  EXPECT_FALSE(sim.goal_satisfied(sim.initial()));
}

TEST(DomainDemonstrations, PositivesAreEveryGroundTruthPlanNegativesFail) {
  Repetition r = generate_repetition(W(), 1, 0);
  const Task& t = r.train[0];
  auto demos = make_demonstrations(W(), t);
  size_t pos = 0;
  std::set<std::string> kinds;
  for (const auto& d : demos) {
    pos += d.positive;
    kinds.insert(d.kind);
  }
  // 3! stone orders x 3! brick orders x 2 glass orders x 2 orders of the two neighbour sites.
  EXPECT_EQ(pos, 144u);
  EXPECT_EQ(kinds, (std::set<std::string>{"plan", "swap", "distractor", "site"}));
  Simulator sim(W(), t);
  for (size_t i = 0; i < demos.size(); i += 97) EXPECT_EQ(sim.execute(demos[i].actions).goal, demos[i].positive) << i;
  auto exs = extract_examples(W(), t, demos, {"target_z", "tower_from", "anchor_neighbour", "tower_site"});
  size_t zpos = 0;
  for (const auto& e : exs["target_z"]) zpos += e.positive;
  EXPECT_EQ(zpos, 8u);  // the 8 labelled blocks at their levels
  TaskProgram gt(W(), t, W().h_gt);
  for (const auto& [target, v] : exs)
    for (size_t i = 0; i < v.size(); i += 7) EXPECT_EQ(gt.holds(v[i].atom), v[i].positive) << v[i].atom;
  // Subsampling keeps every positive; the same seed gives the same examples.
  auto a = subsample(exs["tower_from"], 0.2, 5, "tower_from", 0), b = subsample(exs["tower_from"], 0.2, 5, "tower_from", 0);
  EXPECT_EQ(exs_text(a), exs_text(b));
  size_t apos = 0;
  for (const auto& e : a) apos += e.positive;
  size_t allpos = 0;
  for (const auto& e : exs["tower_from"]) allpos += e.positive;
  EXPECT_EQ(apos, allpos);
  EXPECT_LT(a.size(), exs["tower_from"].size());
  auto c = budget(a, 10, 5);
  EXPECT_EQ(c.size(), 10u);
  size_t cpos = 0;
  for (const auto& e : c) cpos += e.positive;
  EXPECT_GE(cpos, 1u);
  EXPECT_LE(cpos, 9u);
}

TEST(DomainMetrics, GroundTruthScoresFullAWrongProgramDoesNot) {
  Repetition r = generate_repetition(W(), 1, 0);
  EXPECT_TRUE(goal_satisfaction(W(), r.test, W().h_gt));
  RuleMatch gt = rule_match(W(), r.test, W().h_gt);
  EXPECT_TRUE(gt.equal);
  EXPECT_GT(gt.queries, 50000u);
  EXPECT_TRUE(syntactic_match(W().h_gt, W().h_gt, {"target_z", "tower_from", "tower_site"}));

  // A hand-made wrong program: a non-recursive tower_from (towers of height 2 and 3 only) and
  // glass at z3 learned as "any block at z3 that is not brick or stone" missing.
  std::map<std::string, std::vector<std::string>> wrong = {
      {"tower_from",
       {"tower_from(L,Z):-head(L,H),target_z(H,Z),tail(L,R),empty(R).",
        "tower_from(L,Z):-head(L,H),target_z(H,Z),tail(L,R),succ_z(Z,Z2),head(R,H2),target_z(H2,Z2),tail(R,R2),empty(R2).",
        "tower_from(L,Z):-head(L,H),target_z(H,Z),tail(L,R),succ_z(Z,Z2),head(R,H2),target_z(H2,Z2),tail(R,R2),succ_z(Z2,Z3),head(R2,H3),target_z(H3,Z3),tail(R2,R3),empty(R3)."}}};
  std::string rules = combine_rules(W(), wrong);
  EXPECT_TRUE(goal_satisfaction(W(), r.train[0], rules));   // enough for training's heights
  EXPECT_FALSE(goal_satisfaction(W(), r.test, rules));      // not for a tower of 4
  RuleMatch m = rule_match(W(), r.test, rules);
  EXPECT_FALSE(m.equal);
  EXPECT_GT(m.mismatches, 0u);
  EXPECT_FALSE(syntactic_match(rules, W().h_gt, {"tower_from"}));
  EXPECT_TRUE(syntactic_match(rules, W().h_gt, {"target_z", "tower_site"}));

  // Renaming and body order do not matter to the syntactic match; a missing clause does.
  EXPECT_TRUE(syntactic_match("tower_site(A):-tail(A,C),goal_anchor(B),head(A,B),empty(C).\n"
                              "tower_site(X):-head(X,Y),free(Y),anchor_neighbour(Y),tail(X,W),tower_site(W).",
                              W().h_gt, {"tower_site"}));
  EXPECT_FALSE(syntactic_match("tower_site(A):-head(A,B),goal_anchor(B),tail(A,C),empty(C).", W().h_gt,
                               {"tower_site"}));
  // A target_z that sends glass to z2 fails every metric.
  std::map<std::string, std::vector<std::string>> wrong_z = {
      {"target_z",
       {"target_z(B,Z):-material(B,M),stone(M),z1(Z).", "target_z(B,Z):-material(B,M),brick(M),z2(Z).",
        "target_z(B,Z):-material(B,M),glass(M),z2(Z)."}}};
  std::string rz = combine_rules(W(), wrong_z);
  EXPECT_FALSE(goal_satisfaction(W(), r.test, rz));
  EXPECT_FALSE(rule_match(W(), r.test, rz).equal);
}

// The rule match's queries follow the stage list: with stages_neighbour.txt they include
// anchor_neighbour/1, which a program inventing its neighbour predicate does not define. The
// same task judged under both lists, in either order, gets each list's own queries.
TEST(DomainMetrics, RuleMatchQueriesFollowTheStageList) {
  Repetition r = generate_repetition(W(), 2, 0);
  std::string rules;
  for (const auto& c : clauses_of(W().h_gt, "target_z")) rules += c + "\n";
  for (const auto& c : clauses_of(W().h_gt, "tower_from")) rules += c + "\n";
  rules += "tower_site(A):-head(A,B),goal_anchor(B),tail(A,C),empty(C).\n"
           "tower_site(A):-head(A,B),free(B),tower_site_inv1(B),tail(A,C),tower_site(C).\n"
           "tower_site_inv1(A):-adj_h(A,B),goal_anchor(B).\n"
           "tower_site_inv1(A):-adj_v(A,B),goal_anchor(B).\n";
  auto check = [](const RuleMatch& n, const RuleMatch& d) {
    EXPECT_TRUE(d.equal) << d.example;
    EXPECT_FALSE(n.equal);
    EXPECT_NE(n.example.find("anchor_neighbour("), std::string::npos) << n.example;
    EXPECT_GT(n.queries, d.queries);
  };
  {
    RuleMatch n = rule_match(WN(), r.test, rules);
    check(n, rule_match(W(), r.test, rules));
  }
  {
    RuleMatch d = rule_match(W(), r.test, rules);
    check(rule_match(WN(), r.test, rules), d);
  }
}

TEST(DomainPopper, ExportedTaskDirectory) {
  Repetition r = generate_repetition(W(), 1, 0);
  std::string dir = (std::filesystem::temp_directory_path() / "strata_domain_test_export").string();
  std::filesystem::remove_all(dir);
  std::vector<LabelledExample> ex = {{"tower_site([s22])", true}, {"tower_site([s11,s22])", false}};
  write_popper_task(dir, W().bk + task_facts(r.train[0], W()), exs_text(ex), W().stages.back().bias);
  EXPECT_EQ(read(dir + "/exs.pl"), "pos(tower_site([s22])).\nneg(tower_site([s11,s22])).\n");
  EXPECT_NE(read(dir + "/bk.pl").find("goal_heights([2,3,3])."), std::string::npos);
  EXPECT_NE(read(dir + "/bias.pl").find("head_pred(tower_site,1)."), std::string::npos);
  strata::ilp::Task t = strata::ilp::read_task(dir);
  EXPECT_EQ(t.bias.head.name, "tower_site");
  EXPECT_EQ(t.examples.size(), 2u);
  std::filesystem::remove_all(dir);
}

TEST(DomainStaged, LearnsTheGroundTruthFromOneTrainingTask) {
  Repetition r = generate_repetition(WN(), 1, 0);
  const Task& t = r.train[0];
  auto demos = make_demonstrations(WN(), t);
  auto pools = extract_examples(WN(), t, demos, stage_targets(WN()));
  std::map<std::string, std::vector<LabelledExample>> exs;
  for (auto& [k, v] : pools) exs[k] = subsample(v, 0.5, 1, k, 0);
  std::string dir = (std::filesystem::temp_directory_path() / "strata_domain_test_staged").string();
  std::filesystem::remove_all(dir);
  StagedOptions o;
  o.export_dir = dir;
  StagedResult s = learn_staged(WN(), t, exs, o);
  for (const auto& st : s.stages) EXPECT_TRUE(st.found) << st.target;
  EXPECT_TRUE(rule_match(WN(), r.test, s.rules).equal);
  EXPECT_TRUE(goal_satisfaction(WN(), r.test, s.rules));
  // Each exported stage is a Popper task whose bk holds the earlier stages' clauses.
  std::string bk = read(dir + "/tower_from/bk.pl");
  EXPECT_NE(bk.find("target_z(B,Z) :- material(B,M), wood(M), z4(Z)."), std::string::npos);
  EXPECT_EQ(read(dir + "/target_z/bk.pl").find("target_z("), std::string::npos);
  strata::ilp::Task pt = strata::ilp::read_task(dir + "/tower_site");
  strata::ilp::LearnResult again = strata::ilp::learn(pt);
  EXPECT_EQ(again.program, s.learned["tower_site"]);
  std::filesystem::remove_all(dir);
}

#include "strata/domain/experiment.hpp"

TEST(DomainExperiment, SameSeedSameBytesWhateverTheJobs) {
  ExperimentOptions o;
  o.reps = 1;
  o.seed = 3;
  o.fractions = {1.0};
  ExperimentResult a = run_paper_experiment(WN(), o);
  o.jobs = 2;
  ExperimentResult b = run_paper_experiment(WN(), o);
  EXPECT_EQ(a.json(), b.json());
  EXPECT_EQ(a.csv(), b.csv());
  EXPECT_EQ(a.svg(), b.svg());
  ASSERT_EQ(a.keys.back(), "all");
  const Scores& all = a.full().at("all");
  EXPECT_EQ(all.evaluations, 4u);
  EXPECT_EQ(all.goal_test, 1.0);
  EXPECT_EQ(all.rule_match, 1.0);
  EXPECT_NE(a.json().find("\"tower_site\": {\"goal_satisfaction_train\""), std::string::npos);
  EXPECT_FALSE(a.example_rules.empty());
}

TEST(DomainSelection, InformativeExamplesAreFewAndSufficient) {
  Repetition r = generate_repetition(WN(), 1, 0);
  const Task& t = r.train[1];
  auto pools = extract_examples(WN(), t, make_demonstrations(WN(), t), stage_targets(WN()));
  std::map<std::string, std::vector<LabelledExample>> chosen;
  StagedResult s = learn_staged_informative(WN(), t, pools, 1, {}, &chosen);
  size_t total = 0, pool_total = 0;
  for (const auto& [k, v] : chosen) {
    total += v.size();
    pool_total += pools[k].size();
    // Every selected example is in the pool with the same label; the learned stage classifies the
    // whole pool correctly.
    for (const auto& e : v) {
      bool found = false;
      for (const auto& p : pools[k]) found = found || (p.atom == e.atom && p.positive == e.positive);
      EXPECT_TRUE(found) << e.atom;
    }
  }
  EXPECT_LT(total, pool_total / 4);
  EXPECT_TRUE(rule_match(WN(), r.test, s.rules).equal);
  EXPECT_TRUE(goal_satisfaction(WN(), r.test, s.rules));
  // The selected tower_site examples alone teach the target (with the learned earlier stages).
  std::string joined;
  for (const auto& st : WN().stages) {
    if (st.target == "tower_site") break;
    for (const auto& c : s.learned[st.target]) joined += c + "\n";
    for (const auto& c : st.inject) joined += c + "\n";
  }
  auto cov = covered(WN(), t, joined, s.learned["tower_site"], pools["tower_site"]);
  for (size_t i = 0; i < cov.size(); ++i) EXPECT_EQ(cov[i], pools["tower_site"][i].positive) << pools["tower_site"][i].atom;
}

TEST(DomainCli, TrainWritesARuleSetTheBlockPlannerUses) {
  std::string dir = (std::filesystem::temp_directory_path() / "strata_domain_test_cli").string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::string cli = STRATA_CLI;
  ASSERT_EQ(std::system((cli + " train --seed 2 --out " + dir + "/H.pl 2>/dev/null").c_str()), 0);
  std::string h = read(dir + "/H.pl");
  EXPECT_NE(h.find("tower_from("), std::string::npos);
  EXPECT_NE(h.find("target_z(B,Z) :- material(B,M), wood(M), z4(Z)."), std::string::npos);
  ASSERT_EQ(std::system((cli + " block-plan --seed 2 --task test --rules " + dir + "/H.pl > " + dir + "/plan.txt 2>/dev/null").c_str()), 0);
  std::string plan = read(dir + "/plan.txt");
  EXPECT_NE(plan.find("% goal satisfied under H_GT: yes"), std::string::npos);
  EXPECT_NE(plan.find(",s22,z1)"), std::string::npos);
  EXPECT_NE(plan.find(",z4)"), std::string::npos);  // the test task's tower of 4
  // Usage errors exit 2.
  EXPECT_EQ(WEXITSTATUS(std::system((cli + " experiment paper --select best 2>/dev/null").c_str())), 2);
  EXPECT_EQ(WEXITSTATUS(std::system((cli + " train 2>/dev/null").c_str())), 2);
  std::filesystem::remove_all(dir);
}

TEST(DomainGenerator, SparesAddCandidatesLookAlikesAndMarkersDeterministically) {
  for (int rep = 0; rep < 6; ++rep) {
    const Repetition plain = generate_repetition(W(), 9, rep);
    const Repetition a = generate_repetition(W(), 9, rep, 2), b = generate_repetition(W(), 9, rep, 2);
    // The deal without spares is untouched: training tasks and the test task's own blocks.
    EXPECT_EQ(task_facts(a.train[0], W()), task_facts(plain.train[0], W()));
    for (int id : plain.test.blocks) EXPECT_TRUE(std::count(a.test.blocks.begin(), a.test.blocks.end(), id)) << id;
    EXPECT_EQ(a.test.blocked, plain.test.blocked);
    // Two extra blocks per needed material, two look-alike distractors, a style per marker.
    EXPECT_EQ(a.test.blocks.size(), plain.test.blocks.size() + 4 * 2 + 2);
    for (const char* m : {"stone", "brick", "glass", "wood"})
      EXPECT_EQ(count_material(a.test, m), count_material(plain.test, m) + 2) << m;
    ASSERT_EQ(a.test.lookalikes.size(), 2u);
    for (const auto& la : a.test.lookalikes) {
      EXPECT_TRUE(a.test.is_distractor(la.id));
      EXPECT_GE(la.strength, 0.25);
      EXPECT_LE(la.strength, 0.5);
    }
    EXPECT_EQ(a.test.markers.size(), a.test.blocked.size());
    std::set<int> ids(a.test.blocks.begin(), a.test.blocks.end());
    EXPECT_EQ(ids.size(), a.test.blocks.size()) << "a block twice";
    // The same seed gives the same task, another seed another.
    EXPECT_EQ(task_facts(a.test, W()), task_facts(b.test, W()));
    EXPECT_EQ(a.test.lookalikes[0].strength, b.test.lookalikes[0].strength);
    EXPECT_NE(task_facts(a.test, W()),
              task_facts(generate_repetition(W(), 10, rep, 2).test, W()));
    // Spares of a material include a look-alike: a colour and shape that a needed block of
    // another material in the task has (the catalogue has every combination).
    for (const char* m : {"stone", "brick", "glass", "wood"}) {
      bool alike = false;
      for (int id : a.test.blocks) {
        const Block& s = W().catalogue.at(id);
        if (a.test.is_distractor(id) || s.material != m ||
            std::count(plain.test.blocks.begin(), plain.test.blocks.end(), id))
          continue;
        for (int o : plain.test.blocks) {
          const Block& n = W().catalogue.at(o);
          alike = alike || (!plain.test.is_distractor(o) && n.material != m && n.color == s.color && n.shape == s.shape);
        }
      }
      EXPECT_TRUE(alike) << m;
    }
  }
}

// The default stages.txt: the paper's three targets, tower_site/1 in one stage with an invented
// neighbour predicate; learned from one training task, it plans like H_GT, matches it on every
// query and, with the invented predicate mapped onto H_GT's anchor_neighbour/1, syntactically.
TEST(DomainStaged, PaperStagesInventTheNeighbourPredicate) {
  const World& w = W();
  ASSERT_EQ(w.stages.size(), 3u);
  EXPECT_EQ(w.stages[0].target, "target_z");
  EXPECT_EQ(w.stages[1].target, "tower_from");
  EXPECT_EQ(w.stages[2].target, "tower_site");
  EXPECT_NE(w.stages[2].bias.find("enable_pi."), std::string::npos);
  // H_GT's anchor_neighbour/1 is now auxiliary: it joins rule sets that take H_GT's tower_site.
  std::vector<std::string> aux = auxiliary_clauses(w);
  ASSERT_EQ(aux.size(), 2u);
  EXPECT_NE(combine_rules(w, {}).find("adj_h("), std::string::npos);  // anchor_neighbour's body
  EXPECT_TRUE(auxiliary_clauses(WN()).empty());
  ASSERT_EQ(WN().stages.size(), 4u);
  EXPECT_EQ(WN().stages[2].target, "anchor_neighbour");
  EXPECT_THROW(with_stages(W(), "no_such_stages.txt"), strata::world::WorldError);

  Repetition r = generate_repetition(w, 1, 0);
  const Task& t = r.train[0];
  auto demos = make_demonstrations(w, t);
  auto pools = extract_examples(w, t, demos, stage_targets(w));
  std::map<std::string, std::vector<LabelledExample>> exs;
  for (auto& [k, v] : pools) exs[k] = subsample(v, 1.0, 1, k, 0);
  StagedResult s = learn_staged(w, t, exs, StagedOptions{});
  for (const auto& st : s.stages) EXPECT_TRUE(st.found && st.complete) << st.target;
  EXPECT_NE(s.rules.find("tower_site_inv1("), std::string::npos) << s.rules;
  EXPECT_TRUE(rule_match(w, r.test, s.rules).equal);
  EXPECT_TRUE(goal_satisfaction(w, r.test, s.rules));
  EXPECT_TRUE(syntactic_match(s.rules, w.h_gt, {"tower_site"})) << s.rules;
  // Without the mapping (another auxiliary name) it does not match.
  std::string renamed = s.rules;
  for (size_t i; (i = renamed.find("tower_site_inv1")) != std::string::npos;) renamed.replace(i, 15, "tower_site_aux");
  EXPECT_FALSE(syntactic_match(renamed, w.h_gt, {"tower_site"}));
}
