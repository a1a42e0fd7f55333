// Noisy learning end to end against an exhaustive search: on small random tasks with mislabelled
// and weighted examples, `learn` with LearnOptions::noisy must reach the least MDL score
// (weighted false negatives + weighted false positives + size) over every set of clauses of the
// hypothesis space, and say its search completed. Its pruning (specialisations limited by a
// clause's coverage and negatives), candidate filter and combiner are all exercised; the
// exhaustive search uses none of them.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "strata/ilp/learner.hpp"
#include "strata/logic/engine.hpp"
#include "strata/logic/writer.hpp"
#include "random_world.hpp"

using namespace strata;
using namespace strata::ilp;

namespace {

struct Cov {
  std::vector<bool> pos, neg;
  int size = 0;
};

using test_tasks::clause_size;

// The least MDL score over all sets of clauses of the space (the empty set included).
double exhaustive_mdl(const Task& t, int max_size) {
  std::vector<std::string> pos, neg;
  std::vector<double> pw, nw;
  logic::OpTable ops;
  for (const Example& e : t.examples) {
    (e.positive ? pos : neg).push_back(logic::format_term(e.atom, ops));
    (e.positive ? pw : nw).push_back(e.weight);
  }
  std::vector<Cov> cs;
  for (const std::string& c : enumerate_clauses(t.bias, max_size)) {
    logic::Engine eng;
    eng.consult_string(t.background + "\n" + c + "\n", "h.pl");
    Cov x;
    for (const std::string& p : pos) x.pos.push_back(eng.prove(p));
    for (const std::string& n : neg) x.neg.push_back(eng.prove(n));
    x.size = clause_size(c);
    cs.push_back(x);
  }
  double total = 0;
  for (double w : pw) total += w;
  double best = total;  // the empty program
  std::vector<int> pc(pos.size(), 0), nc(neg.size(), 0);
  // Include/exclude over the clauses; a branch ends when its size and false positives alone reach
  // the best (false negatives only fall, false positives and size only grow).
  auto rec = [&](auto&& self, size_t i, double size) -> void {
    double fp = 0, fn = 0;
    for (size_t k = 0; k < neg.size(); ++k)
      if (nc[k]) fp += nw[k];
    for (size_t k = 0; k < pos.size(); ++k)
      if (!pc[k]) fn += pw[k];
    best = std::min(best, size + fp + fn);
    if (i == cs.size() || size + fp >= best) return;
    const Cov& c = cs[i];
    for (size_t k = 0; k < pos.size(); ++k) pc[k] += c.pos[k];
    for (size_t k = 0; k < neg.size(); ++k) nc[k] += c.neg[k];
    self(self, i + 1, size + c.size);
    for (size_t k = 0; k < pos.size(); ++k) pc[k] -= c.pos[k];
    for (size_t k = 0; k < neg.size(); ++k) nc[k] -= c.neg[k];
    self(self, i + 1, size);
  };
  rec(rec, 0, 0);
  return best;
}

// A random task over constants c0..c5, labelled by a random target from the space, with a
// fraction of the labels flipped and (when `weighted`) random weights.
Task noisy_task(std::mt19937& rng, int head_arity, int max_body, bool weighted, std::string* target) {
  test_tasks::RandomWorld w = test_tasks::random_world(rng, head_arity, max_body, 0.3);
  Task t;
  t.background = w.bk;
  t.bias = parse_bias(w.bias, "bias.pl");
  *target = test_tasks::random_target(rng, t.bias, 3);
  logic::Engine eng;
  eng.consult_string(w.bk + *target, "target.pl");
  std::bernoulli_distribution flip(0.15);
  std::uniform_int_distribution<int> wdist(1, 4);
  std::string exs;
  for (const std::string& atom : test_tasks::head_atoms(w, head_arity)) {
    bool label = eng.prove(atom) != flip(rng);
    std::string wt = weighted ? ", " + std::to_string(wdist(rng)) : "";
    exs += (label ? "pos(" : "neg(") + atom + wt + ").\n";
  }
  t.examples = parse_examples(exs, "exs.pl", t.bias.head);
  return t;
}

}  // namespace

TEST(NoisyOptimality, LearnerReachesTheExhaustiveMdl) {
  std::mt19937 rng(2024);
  int tasks = 0, combined = 0;
  for (int round = 0; round < 48; ++round) {
    std::string target;
    bool weighted = round % 3 == 2;
    int max_body = round % 4 < 2 ? 2 : 3;
    Task t = noisy_task(rng, round % 2 ? 2 : 1, max_body, weighted, &target);
    double total_pos = 0;
    for (const Example& e : t.examples)
      if (e.positive) total_pos += e.weight;
    if (total_pos == 0) continue;
    ++tasks;
    double best = exhaustive_mdl(t, max_body + 1);
    LearnOptions o;
    o.noisy = true;
    LearnResult r = learn(t, o);
    SCOPED_TRACE("round " + std::to_string(round) + " target:\n" + target + "learned:\n" +
                 [&] {
                   std::string s;
                   for (const std::string& c : r.program) s += c + "\n";
                   return s;
                 }());
    ASSERT_TRUE(r.complete_search);
    double got = r.found ? r.score : total_pos;
    EXPECT_NEAR(got, best, 1e-9);
    combined += r.program.size() >= 2;
  }
  EXPECT_GT(tasks, 40);
  EXPECT_GT(combined, 5);  // optimal programs of several clauses occur
}
