// Task folders as data: the block world read from its folder is the compiled-in one, and the
// second world (datasets/bin_sorting) deals, plans, demonstrates and learns through the same code.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <string>

#include "strata/domain/demos.hpp"
#include "strata/domain/experiment.hpp"
#include "strata/domain/metrics.hpp"
#include "strata/domain/planner.hpp"
#include "strata/domain/world.hpp"

using namespace strata::domain;

namespace {

const std::string kData = std::string(STRATA_SOURCE_DIR) + "/datasets";

const World& Bins() {
  static const World w = load_world(kData + "/bin_sorting");
  return w;
}

const std::string& category(const World& w, int id) { return w.catalogue.value(w.catalogue.at(id), "category"); }

}  // namespace

TEST(TaskFolders, TheBlockWorldsFolderIsTheCompiledInWorld) {
  const World folder = load_world(kData + "/block_assembly");
  const World& embedded = embedded_world();
  EXPECT_EQ(folder.bk, embedded.bk);
  EXPECT_EQ(folder.h_gt, embedded.h_gt);
  EXPECT_EQ(folder.levels, embedded.levels);
  EXPECT_EQ(folder.sites, embedded.sites);
  EXPECT_EQ(folder.stages.size(), embedded.stages.size());
  const Repetition a = generate_repetition(folder, 3, 1), b = generate_repetition(embedded, 3, 1);
  EXPECT_EQ(task_facts(a.test, folder), task_facts(b.test, embedded));
  EXPECT_EQ(task_facts(a.train[2], folder), task_facts(b.train[2], embedded));
}

TEST(TaskFolders, BinSortingDealsByItsGenerator) {
  const World& w = Bins();
  EXPECT_EQ(w.levels.size(), 4u);
  EXPECT_EQ(w.sites.size(), 6u);
  ASSERT_EQ(w.stages.size(), 2u);
  EXPECT_EQ(w.stages[1].target, "sorted");
  for (int rep = 0; rep < 5; ++rep) {
    const Repetition r = generate_repetition(w, 11, rep);
    ASSERT_EQ(r.train.size(), 3u);
    ASSERT_EQ(r.train_places.size(), 3u);
    std::set<int> all;
    for (const Task* t : {&r.train[0], &r.train[1], &r.train[2], &r.test}) {
      std::map<std::string, std::vector<int>> by;
      for (int id : t->blocks) {
        EXPECT_TRUE(all.insert(id).second) << "item " << id << " dealt twice";
        if (!t->is_distractor(id)) by[category(w, id)].push_back(id);
      }
      EXPECT_EQ(by["fruit"].size(), t->test ? 4u : 2u);
      EXPECT_EQ(by["tool"].size(), t->test ? 2u : 3u);
      EXPECT_EQ(by["toy"].size(), t->test ? 2u : 1u);
      EXPECT_EQ(t->distractors.size(), 2u);
      EXPECT_EQ(t->heights, t->test ? (std::vector<int>{4, 2, 2}) : (std::vector<int>{2, 3, 1}));
      // Training: the items of one category all differ in size (task.json "distinct").
      if (!t->test)
        for (const auto& [cat, ids] : by) {
          std::set<std::string> sizes;
          for (int id : ids) sizes.insert(w.catalogue.value(w.catalogue.at(id), "size"));
          EXPECT_EQ(sizes.size(), ids.size()) << t->name << " " << cat;
        }
      // The test task blocks exactly the bins training uses.
      for (const std::string& b : t->blocked) {
        bool training_bin = std::find(r.train_places.begin(), r.train_places.end(), b) != r.train_places.end();
        EXPECT_EQ(training_bin, t->test) << t->name << " blocks " << b;
      }
    }
  }
  const std::string facts = task_facts(generate_repetition(w, 11, 0).test, w);
  EXPECT_NE(facts.find("item(o"), std::string::npos);
  EXPECT_NE(facts.find("goal_counts([4,2,2])."), std::string::npos);
  EXPECT_EQ(facts.find("material("), std::string::npos);
}

TEST(TaskFolders, BinSortingPlansDemonstratesAndLearns) {
  const World& w = Bins();
  const Repetition r = generate_repetition(w, 1, 0);
  Planner p(w, r.test, w.h_gt);
  auto plan = p.first();
  ASSERT_TRUE(plan);
  ASSERT_EQ(plan->towers.size(), 3u);
  for (const auto& g : plan->towers)
    for (const auto& o : g.blocks) {
      int id = std::stoi(o.substr(1));
      // c<row><col>: the labels of bk.pl, fruit / tool / toy by column
      const char* by_col[] = {"", "fruit", "tool", "toy"};
      EXPECT_EQ(category(w, id), by_col[g.site[2] - '0']) << o << " in " << g.site;
    }
  Simulator sim(w, r.test);
  EXPECT_TRUE(sim.execute(plan->actions).goal);

  // Negatives include reorderings within a bin (same category, wrong size order).
  const auto demos = make_demonstrations(w, r.train[0]);
  size_t reorders = 0;
  for (const auto& d : demos) {
    if (d.positive || d.kind != "swap") continue;
    std::map<std::string, std::vector<std::string>> on;
    for (const auto& a : d.actions)
      if (a.kind == Action::Kind::place) on[a.site].push_back(a.block);
    for (const auto& [site, items] : on) {
      std::set<std::string> cats;
      for (const auto& o : items) cats.insert(category(w, std::stoi(o.substr(1))));
      if (items.size() > 1 && cats.size() == 1) ++reorders;
    }
  }
  EXPECT_GT(reorders, 0u);
  const auto ex = extract_examples(w, r.train[0], demos, stage_targets(w));
  EXPECT_FALSE(ex.at("fits").empty());
  EXPECT_FALSE(ex.at("sorted").empty());

  // Learned from one training task, the rules agree with H_GT on every query of the test task
  // (its bins of four items are longer than any training shows: the recursion is needed).
  TrainOptions o;
  o.rep = 0;
  o.task = 1;
  TrainResult tr = train_rules(w, o);
  ASSERT_TRUE(tr.complete);
  RuleMatch m = rule_match(w, r.test, tr.staged.rules);
  EXPECT_TRUE(m.equal) << m.example << "\n" << tr.staged.rules;
  EXPECT_GT(m.queries, 1000u);
  EXPECT_TRUE(goal_satisfaction(w, r.test, tr.staged.rules));
  EXPECT_NE(tr.text.find("bin_sorting's rep0/task1"), std::string::npos) << tr.text;
}

TEST(TaskFolders, BadFoldersAreRefusedWithTheFile) {
  try {
    load_world(kData + "/no-such-task");
    FAIL() << "no error";
  } catch (const WorldError& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-task/task.json"), std::string::npos) << e.what();
  }
}
