// Predicate invention (enable_pi) against an exhaustive search: on small random tasks labelled by
// a program that calls an invented predicate, `learn` must find a program as small as the
// smallest of the whole space (target clauses, clauses defining inv1, at most max_clauses in all)
// that covers every positive and no negative example, and say its search completed. The
// exhaustive search tries every set of invented clauses and every set of target clauses; it
// shares nothing with the learner but the clause enumeration of the bias (enumerate_clauses).
// Also: the names Popper gives, and bad input.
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

using test_tasks::clause_size;

bool calls_inv(const std::string& c) { return c.find("inv1(", c.find(":-")) != std::string::npos; }

// The world of random_world with head f/2, the target's bias text with enable_pi.
const char* kBias =
    "head_pred(f,2). body_pred(a,1). body_pred(b,1). body_pred(e,2).\n"
    "type(f,(t,t)). type(a,(t,)). type(b,(t,)). type(e,(t,t)).\n"
    "max_vars(3). max_body(2). max_clauses(3). enable_pi.\n";

struct Space {
  std::vector<std::string> target;  ///< clauses of f (those calling inv1 included)
  std::vector<std::string> inv;     ///< clauses defining inv1/2 and inv1/1
};

Space space() {
  Space s;
  Bias t = parse_bias(std::string(kBias) + "body_pred(inv1,2). type(inv1,(t,t)). body_pred(inv1,1). type(inv1,(t,)).\n",
                      "t.pl");
  t.invention = false;
  t.max_clauses = 3;
  s.target = enumerate_clauses(t, 3);
  for (int arity = 1; arity <= 2; ++arity) {
    Bias i = parse_bias(std::string("head_pred(inv1,") + std::to_string(arity) + "). body_pred(a,1). body_pred(b,1). "
                        "body_pred(e,2). type(inv1,(" + (arity == 1 ? "t," : "t,t") + ")). type(a,(t,)). "
                        "type(b,(t,)). type(e,(t,t)). max_vars(3). max_body(2).\n", "i.pl");
    for (const std::string& c : enumerate_clauses(i, 3)) s.inv.push_back(c);
  }
  return s;
}

int arity_of_inv_clause(const std::string& c) { return c.compare(0, 6, "inv1(A") == 0 && c[6] == ',' ? 2 : 1; }

// The smallest size of a program of the space (at most 3 clauses) covering every positive and no
// negative, or -1.
int exhaustive_size(const std::string& bk, const std::vector<std::string>& pos, const std::vector<std::string>& neg,
                    const Space& s) {
  logic::Engine eng;
  eng.consult_string(bk, "bk.pl");
  int best = -1;
  auto coverage = [&](const std::string& clause, std::vector<bool>& p, std::vector<bool>& n) {
    size_t m = eng.push_layer();
    eng.consult_string(clause + "\n", "c.pl");
    p.clear();
    n.clear();
    for (const std::string& x : pos) p.push_back(eng.prove(x));
    for (const std::string& x : neg) n.push_back(eng.prove(x));
    eng.pop_layer(m);
  };
  // Each invented-clause set (none, one or two clauses of one arity), then every set of
  // consistent target clauses within the clauses left.
  std::vector<std::vector<int>> inv_sets{{}};
  for (int i = 0; i < int(s.inv.size()); ++i) {
    inv_sets.push_back({i});
    for (int j = i + 1; j < int(s.inv.size()); ++j)
      if (arity_of_inv_clause(s.inv[size_t(i)]) == arity_of_inv_clause(s.inv[size_t(j)])) inv_sets.push_back({i, j});
  }
  for (const std::vector<int>& I : inv_sets) {
    size_t m = eng.push_layer();
    int isize = 0;
    std::string itext;
    for (int i : I) {
      itext += s.inv[size_t(i)] + "\n";
      isize += clause_size(s.inv[size_t(i)]);
    }
    int arity = I.empty() ? 0 : arity_of_inv_clause(s.inv[size_t(I[0])]);
    if (!I.empty()) eng.consult_string(itext, "inv.pl");
    struct C {
      std::vector<bool> p;
      int size;
      bool inv;
    };
    std::vector<C> cons;
    for (const std::string& c : s.target) {
      bool ci = calls_inv(c);
      if (ci && I.empty()) continue;
      // Calls of inv1 with the other arity would be undefined: skip them.
      if (ci) {
        size_t k = c.find("inv1(", c.find(":-"));
        size_t close = c.find(')', k);
        bool two = c.substr(k, close - k).find(',') != std::string::npos;
        if ((two ? 2 : 1) != arity) continue;
        bool other = false;
        for (size_t q = c.find("inv1(", close); q != std::string::npos; q = c.find("inv1(", q + 1)) {
          size_t cl = c.find(')', q);
          bool t2 = c.substr(q, cl - q).find(',') != std::string::npos;
          other |= (t2 ? 2 : 1) != arity;
        }
        if (other) continue;
      }
      std::vector<bool> p, n;
      coverage(c, p, n);
      if (std::find(n.begin(), n.end(), true) != n.end()) continue;
      cons.push_back({p, clause_size(c), ci});
    }
    int room = 3 - int(I.size());
    // Subsets of at most `room` consistent clauses; with I non-empty, one must call inv1.
    auto rec = [&](auto&& self, size_t from, int left, int size, std::vector<int>& cov, bool used) -> void {
      bool all = std::all_of(cov.begin(), cov.end(), [](int x) { return x > 0; });
      if (all && (I.empty() || used)) {
        int total = size + isize;
        if (best < 0 || total < best) best = total;
      }
      if (left == 0) return;
      for (size_t k = from; k < cons.size(); ++k) {
        if (best >= 0 && size + isize + cons[k].size >= best) continue;
        for (size_t e = 0; e < pos.size(); ++e) cov[e] += cons[k].p[e];
        self(self, k + 1, left - 1, size + cons[k].size, cov, used || cons[k].inv);
        for (size_t e = 0; e < pos.size(); ++e) cov[e] -= cons[k].p[e];
      }
    };
    std::vector<int> cov(pos.size(), 0);
    if (!pos.empty()) rec(rec, 0, room, 0, cov, false);
    eng.pop_layer(m);
  }
  return best;
}

bool perfect(const std::string& bk, const std::vector<std::string>& program, const std::vector<std::string>& pos,
             const std::vector<std::string>& neg) {
  logic::Engine eng;
  std::string text = bk;
  for (const std::string& c : program) text += c + "\n";
  eng.consult_string(text, "h.pl");
  for (const std::string& x : pos)
    if (!eng.prove(x)) return false;
  for (const std::string& x : neg)
    if (eng.prove(x)) return false;
  return true;
}

}  // namespace

TEST(Invention, LearnerFindsTheExhaustiveSmallestProgram) {
  Space s = space();
  ASSERT_GT(s.inv.size(), 10u);
  std::mt19937 rng(7);
  int tasks = 0, invented = 0;
  for (int round = 0; round < 10; ++round) {
    test_tasks::RandomWorld w = test_tasks::random_world(rng, 2, 2, 0.35);
    // A target that calls an invented predicate of two clauses: f(A,B) :- inv1(A,C), inv1(C,B)
    // or f(A,B) :- inv1(A,B), a(B) and the like, inv1 a disjunction drawn from the space.
    std::vector<std::string> inv2;
    for (const std::string& c : s.inv)
      if (arity_of_inv_clause(c) == 2) inv2.push_back(c);
    std::uniform_int_distribution<size_t> pick(0, inv2.size() - 1);
    const char* calls[] = {"f(A,B):-inv1(A,C),inv1(C,B).", "f(A,B):-inv1(A,B),a(B).", "f(A,B):-inv1(B,A),b(A).",
                           "f(A,B):-e(A,C),inv1(C,B)."};
    std::string target = std::string(calls[round % 4]) + "\n" + inv2[pick(rng)] + "\n" + inv2[pick(rng)] + "\n";
    logic::Engine eng;
    eng.consult_string(w.bk + target, "target.pl");
    std::vector<std::string> pos, neg;
    std::string exs;
    for (const std::string& atom : test_tasks::head_atoms(w, 2)) {
      bool label = eng.prove(atom);
      (label ? pos : neg).push_back(atom);
      exs += (label ? "pos(" : "neg(") + atom + ").\n";
    }
    if (pos.empty() || neg.empty()) continue;
    ++tasks;
    Task t;
    t.background = w.bk;
    t.bias = parse_bias(kBias, "bias.pl");
    t.examples = parse_examples(exs, "exs.pl", t.bias.head);
    LearnResult r = learn(t);
    int best = exhaustive_size(w.bk, pos, neg, s);
    SCOPED_TRACE("round " + std::to_string(round) + " target:\n" + target + "learned:\n" + [&] {
      std::string x;
      for (const std::string& c : r.program) x += c + "\n";
      return x;
    }());
    ASSERT_TRUE(r.complete_search) << r.limit;
    ASSERT_EQ(r.found, best >= 0);
    if (!r.found) continue;
    EXPECT_EQ(r.size, best);
    EXPECT_TRUE(perfect(w.bk, r.program, pos, neg));
    EXPECT_LE(r.program.size(), 3u);
    bool uses = false;
    for (const std::string& c : r.program) uses |= c.rfind("inv1(", 0) == 0;
    invented += uses;
  }
  EXPECT_GE(tasks, 8);
  EXPECT_GE(invented, 3);  // the smallest program invents in several of them
}

TEST(Invention, KinshipAsPopper) {
  Task t;
  t.background =
      "mother(ann,amy). mother(ann,andy). mother(amy,amelia). mother(linda,gavin).\n"
      "father(steve,amy). father(steve,andy). father(gavin,amelia). father(andy,spongebob).\n";
  t.bias = parse_bias("max_vars(4). max_body(3). max_clauses(3). enable_pi.\n"
                      "head_pred(grandparent,2). body_pred(mother,2). body_pred(father,2).\n", "bias.pl");
  t.examples = parse_examples(
      "pos(grandparent(ann,amelia)). pos(grandparent(steve,amelia)). pos(grandparent(ann,spongebob)).\n"
      "pos(grandparent(steve,spongebob)). pos(grandparent(linda,amelia)). neg(grandparent(amy,amelia)).\n",
      "exs.pl", t.bias.head);
  LearnResult r = learn(t);
  ASSERT_TRUE(r.found);
  EXPECT_TRUE(r.complete_search);
  EXPECT_EQ(r.size, 7);
  EXPECT_EQ(r.program, (std::vector<std::string>{"grandparent(A,B):-inv1(A,C),inv1(C,B).", "inv1(A,B):-mother(A,B).",
                                                 "inv1(A,B):-father(A,B)."}));
  // The limit on inventions holds and is reported.
  LearnOptions few;
  few.max_inventions = 1;
  LearnResult cut = learn(t, few);
  EXPECT_FALSE(cut.complete_search);
  EXPECT_EQ(cut.limit, "max-inventions");
  EXPECT_FALSE(cut.found);
  // Without invention max_clauses bounds recursive programs only: the four clauses of size 3.
  t.bias.invention = false;
  LearnResult plain = learn(t);
  EXPECT_EQ(plain.size, 12);
}

TEST(Invention, NameClashIsAnError) {
  Task t;
  t.background = "p(a). p(b).\n";
  t.examples = parse_examples("pos(f(a)). neg(f(c)).\n", "exs.pl", PredSpec{"f", 1, {}, {}});
  // In the bias.
  t.bias = parse_bias("head_pred(f,1). body_pred(p,1). body_pred(inv1,1). enable_pi.\n", "bias.pl");
  t.background += "inv1(a).\n";
  try {
    learn(t);
    FAIL() << "no error";
  } catch (const BiasError& e) {
    EXPECT_NE(std::string(e.what()).find("inv1"), std::string::npos) << e.what();
  }
  // In the background knowledge only.
  t.bias = parse_bias("head_pred(f,1). body_pred(p,1). enable_pi.\n", "bias.pl");
  try {
    learn(t);
    FAIL() << "no error";
  } catch (const TaskError& e) {
    EXPECT_NE(std::string(e.what()).find("bk.pl: error: enable_pi: the background knowledge defines inv1/1"),
              std::string::npos)
        << e.what();
  }
  // Without enable_pi the name is free.
  t.bias = parse_bias("head_pred(f,1). body_pred(inv1,1).\n", "bias.pl");
  LearnResult r = learn(t);
  EXPECT_EQ(r.program, (std::vector<std::string>{"f(A):-inv1(A)."}));
}
