// ILP layer: the hypothesis generator against hand counts, the learner against an exhaustive
// search on small random tasks (no pruning rule may lose the optimal program), recursion, noise
// and weights, limits, bad input and the `strata learn` command.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "strata/ilp/learner.hpp"
#include "strata/logic/engine.hpp"
#include "strata/logic/parser.hpp"
#include "strata/logic/writer.hpp"
#include "random_world.hpp"

using namespace strata;
using namespace strata::ilp;

namespace {

Task make_task(const std::string& bk, const std::string& bias, const std::string& exs) {
  Task t;
  t.background = bk;
  t.bias = parse_bias(bias, "bias.pl");
  t.examples = parse_examples(exs, "exs.pl", t.bias.head);
  return t;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += x + "\n";
  return s;
}

// Counts the clauses of each size.
std::map<int, int> sizes(const std::vector<std::string>& clauses) {
  std::map<int, int> m;
  for (const std::string& c : clauses) {
    size_t i = c.find(":-");
    int lits = 1;
    int depth = 0;
    for (size_t k = i + 2; k < c.size(); ++k) {
      if (c[k] == '(') ++depth;
      else if (c[k] == ')') --depth;
      else if (c[k] == ',' && depth == 0) ++lits;
    }
    ++m[1 + lits];
  }
  return m;
}

}  // namespace

// ---- the generator ----

TEST(Generator, CountsMatchAHandCount) {
  // f(A) with a/1, b/1, e/2 over one type, two variables, two body literals, no repeated variable
  // in a literal (as Popper). Size 2: f(A):-a(A). f(A):-b(A).
  // Size 3: a(A),b(A); e(A,B) with e(B,A), a(B) or b(B); e(B,A) with a(B) or b(B): 1 + 3 + 2 = 6.
  Bias b = parse_bias(
      "head_pred(f,1). body_pred(a,1). body_pred(b,1). body_pred(e,2).\n"
      "type(f,(t,)). type(a,(t,)). type(b,(t,)). type(e,(t,t)).\nmax_vars(2). max_body(2).\n",
      "bias.pl");
  std::vector<std::string> cs = enumerate_clauses(b, 3);
  std::map<int, int> m = sizes(cs);
  EXPECT_EQ(m[2], 2) << join(cs);
  EXPECT_EQ(m[3], 6) << join(cs);
  EXPECT_EQ(cs.size(), 8u);
  std::set<std::string> uniq(cs.begin(), cs.end());
  EXPECT_EQ(uniq.size(), cs.size());
  EXPECT_TRUE(uniq.count("f(A):-e(A,B),e(B,A).")) << join(cs);
  EXPECT_TRUE(uniq.count("f(A):-a(A),b(A).")) << join(cs);
}

TEST(Generator, TypesDirectionsAndSingletons) {
  // Types: e's second argument is of type u, so a(B) (type t) cannot follow e(A,B); c(B) can.
  // Directions: e(in,out) — e(B,A) would need B bound first. Singletons allowed: e(A,B) alone.
  Bias b = parse_bias(
      "head_pred(f,1). body_pred(a,1). body_pred(c,1). body_pred(e,2).\n"
      "type(f,(t,)). type(a,(t,)). type(c,(u,)). type(e,(t,u)).\n"
      "direction(f,(in,)). direction(a,(in,)). direction(c,(in,)). direction(e,(in,out)).\n"
      "max_vars(2). max_body(2). allow_singletons.\n",
      "bias.pl");
  std::vector<std::string> cs = enumerate_clauses(b, 3);
  // Size 2: a(A), e(A,B). Size 3: a(A),e(A,B); e(A,B),c(B).
  std::set<std::string> want = {"f(A):-a(A).", "f(A):-e(A,B).", "f(A):-a(A),e(A,B).", "f(A):-e(A,B),c(B)."};
  std::set<std::string> got(cs.begin(), cs.end());
  EXPECT_EQ(got, want) << join(cs);
}

TEST(Generator, RecursiveClausesCallLast) {
  Bias b = parse_bias(
      "head_pred(f,2). body_pred(tail,2). body_pred(empty,1). enable_recursion.\n"
      "type(f,(list,list)). type(tail,(list,list)). type(empty,(list,)).\n"
      "direction(f,(in,out)). direction(tail,(in,out)). direction(empty,(in,)).\nmax_vars(3). max_body(2).\n",
      "bias.pl");
  std::vector<std::string> cs = enumerate_clauses(b, 3);
  std::set<std::string> got(cs.begin(), cs.end());
  EXPECT_TRUE(got.count("f(A,B):-tail(A,B).")) << join(cs);
  EXPECT_TRUE(got.count("f(A,B):-tail(A,C),f(C,B).")) << join(cs);
  for (const std::string& c : cs) {
    size_t call = c.find("f(", 2);
    if (call != std::string::npos) {
      EXPECT_EQ(c.find("),", call), std::string::npos) << "the recursive call is not last in " << c;
    }
  }
  EXPECT_FALSE(got.count("f(A,B):-f(A,B).")) << join(cs);
}

// ---- optimality against an exhaustive search ----

namespace {

struct Exhaustive {
  int size = -1;  // -1: no program
};

// The smallest set of consistent clauses covering every positive, over every clause of the space.
Exhaustive exhaustive(const Task& t, int max_size) {
  std::vector<std::string> cs = enumerate_clauses(t.bias, max_size);
  std::vector<std::string> pos, neg;
  logic::OpTable ops;
  for (const Example& e : t.examples) (e.positive ? pos : neg).push_back(logic::format_term(e.atom, ops));
  struct C {
    std::vector<bool> cov;
    int size;
  };
  std::vector<C> cons;
  for (const std::string& c : cs) {
    logic::Engine eng;
    eng.consult_string(t.background + "\n" + c + "\n", "h.pl");
    bool bad = false;
    for (const std::string& n : neg)
      if (eng.prove(n)) bad = true;
    if (bad) continue;
    C x;
    for (const std::string& p : pos) x.cov.push_back(eng.prove(p));
    x.size = sizes({c}).begin()->first;
    if (std::count(x.cov.begin(), x.cov.end(), true) > 0) cons.push_back(x);
  }
  int best = 1 << 20;
  std::vector<int> covered(pos.size(), 0);
  auto rec = [&](auto&& self, int cost) -> void {
    if (cost >= best) return;
    size_t i = 0;
    while (i < pos.size() && covered[i]) ++i;
    if (i == pos.size()) {
      best = cost;
      return;
    }
    for (const C& c : cons)
      if (c.cov[i]) {
        for (size_t k = 0; k < pos.size(); ++k) covered[k] += c.cov[k];
        self(self, cost + c.size);
        for (size_t k = 0; k < pos.size(); ++k) covered[k] -= c.cov[k];
      }
  };
  rec(rec, 0);
  Exhaustive r;
  if (best < (1 << 20)) r.size = best;
  return r;
}

// A random task over constants c0..c5 whose target is drawn from the hypothesis space.
Task random_task(std::mt19937& rng, int head_arity, std::string* target) {
  test_tasks::RandomWorld w = test_tasks::random_world(rng, head_arity, 2, 0.25);
  Bias b = parse_bias(w.bias, "bias.pl");
  *target = test_tasks::random_target(rng, b, 2);
  logic::Engine eng;
  eng.consult_string(w.bk + *target, "target.pl");
  std::string exs;
  for (const std::string& atom : test_tasks::head_atoms(w, head_arity))
    exs += (eng.prove(atom) ? "pos(" : "neg(") + atom + ").\n";
  return make_task(w.bk, w.bias, exs);
}

}  // namespace

TEST(Optimality, PruningNeverLosesTheOptimalProgram) {
  // The learner prunes generalisations of inconsistent clauses, specialisations of clauses that
  // cover nothing, of consistent clauses, and of clauses whose positives a no larger candidate
  // covers, and drops subsumed candidates; the exhaustive search does none of this. Over many
  // random tasks the optimal sizes must agree, and the pruning rules must have fired.
  std::mt19937 rng(12345);
  uint64_t pruned = 0, subsumed = 0;
  int tasks = 0;
  for (int round = 0; round < 60; ++round) {
    std::string target;
    Task t = random_task(rng, round % 2 ? 2 : 1, &target);
    bool anypos = std::any_of(t.examples.begin(), t.examples.end(), [](const Example& e) { return e.positive; });
    if (!anypos) continue;
    ++tasks;
    Exhaustive ex = exhaustive(t, 3);
    LearnResult r = learn(t);
    SCOPED_TRACE("target:\n" + target + "learned:\n" + join(r.program));
    ASSERT_TRUE(r.complete_search);
    ASSERT_TRUE(r.found);
    ASSERT_NE(ex.size, -1);
    EXPECT_EQ(r.size, ex.size);
    EXPECT_EQ(r.train.fn, 0u);
    EXPECT_EQ(r.train.fp, 0u);
    pruned += r.stats.pruned_spec;
    subsumed += r.stats.pruned_subsumed;
  }
  EXPECT_GT(tasks, 40);
  EXPECT_GT(pruned, 0u);
  EXPECT_GT(subsumed, 0u);
}

namespace {

// Whether a program covers every positive and no negative, with the learner's per-example bounds
// (a proof cut off by them does not cover the example).
bool perfect(const std::string& bk, const std::vector<std::string>& prog, const std::vector<std::string>& pos,
             const std::vector<std::string>& neg) {
  logic::EngineOptions eo;
  eo.limits.max_steps = 20000;
  eo.limits.max_depth = 2000;
  eo.unknown_fails = true;
  logic::Engine eng(eo);
  eng.consult_string(bk + "\n" + join(prog), "p.pl");
  auto covers = [&](const std::string& g) {
    try {
      return eng.prove(g);
    } catch (const logic::LimitExceeded&) {
      return false;
    }
  };
  for (const std::string& n : neg)
    if (covers(n)) return false;
  for (const std::string& p : pos)
    if (!covers(p)) return false;
  return true;
}

}  // namespace

TEST(Optimality, RecursivePruningNeverLosesTheOptimalProgram) {
  // Random graphs; targets drawn from programs of one or two clauses with recursion allowed.
  // Every program of at most two clauses of the space is tried exhaustively; the learner must
  // find a perfect program no larger than the smallest one found so.
  std::mt19937 rng(4242);
  std::string bias =
      "head_pred(f,2). body_pred(e,2). body_pred(a,1). enable_recursion. max_clauses(2).\n"
      "type(f,(t,t)). type(e,(t,t)). type(a,(t,)). max_vars(3). max_body(2).\n";
  Bias b = parse_bias(bias, "bias.pl");
  std::vector<std::string> space = enumerate_clauses(b, 3);
  ASSERT_GT(space.size(), 10u);
  int checked = 0;
  for (int round = 0; round < 12; ++round) {
    const int n = 5;
    std::bernoulli_distribution edge(0.3), half(0.5);
    std::string bk = "a(zz). e(zz,zz).\n";
    for (int i = 0; i < n; ++i) {
      if (half(rng)) bk += "a(c" + std::to_string(i) + ").\n";
      for (int j = 0; j < n; ++j)
        if (i != j && edge(rng)) bk += "e(c" + std::to_string(i) + ",c" + std::to_string(j) + ").\n";
    }
    std::uniform_int_distribution<size_t> pick(0, space.size() - 1);
    std::vector<std::string> target = {space[pick(rng)], space[pick(rng)]};
    logic::EngineOptions eo;
    eo.limits.max_steps = 20000;
    eo.limits.max_depth = 2000;
    logic::Engine eng(eo);
    eng.consult_string(bk + join(target), "t.pl");
    std::vector<std::string> pos, neg;
    std::string exs;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        std::string atom = "f(c" + std::to_string(i) + ",c" + std::to_string(j) + ")";
        bool yes = false;
        try {
          yes = eng.prove(atom);
        } catch (const logic::LimitExceeded&) {
        }
        (yes ? pos : neg).push_back(atom);
        exs += (yes ? "pos(" : "neg(") + atom + ").\n";
      }
    if (pos.empty()) continue;
    int best = 1 << 20;
    for (size_t x = 0; x < space.size(); ++x)
      for (size_t y = x; y < space.size(); ++y) {
        std::vector<std::string> prog = {space[x]};
        if (y != x) prog.push_back(space[y]);
        int size = 0;
        for (const std::string& c : prog) size += sizes({c}).begin()->first;
        if (size < best && perfect(bk, prog, pos, neg)) best = size;
      }
    Task t = make_task(bk, bias, exs);
    LearnResult r = learn(t);
    SCOPED_TRACE("target:\n" + join(target) + "learned:\n" + join(r.program));
    ASSERT_TRUE(r.complete_search);
    if (best == (1 << 20)) continue;  // the target loops on some example: no 2-clause program is perfect
    ++checked;
    ASSERT_TRUE(r.found);
    EXPECT_LE(r.size, best);
    EXPECT_EQ(r.train.fn + r.train.fp, 0u);
    EXPECT_TRUE(perfect(bk, r.program, pos, neg));
  }
  EXPECT_GE(checked, 6);
}

TEST(Optimality, CombinesThreeClausesWithoutMaxClauses) {
  // Like the block world's target_z/2: three non-recursive clauses, no max_clauses in the bias.
  std::string bk =
      "stone(b1). stone(b2). brick(b3). brick(b4). wood(b5). wood(b6). glass(b7).\n"
      "block(b1). block(b2). block(b3). block(b4). block(b5). block(b6). block(b7).\n";
  std::string bias =
      "head_pred(target_z,2). body_pred(stone,1). body_pred(brick,1). body_pred(wood,1). body_pred(glass,1).\n"
      "body_pred(block,1). body_pred(z1,1). body_pred(z2,1). body_pred(z3,1).\n"
      "type(target_z,(block,zone)). type(stone,(block,)). type(brick,(block,)). type(wood,(block,)).\n"
      "type(glass,(block,)). type(block,(block,)). type(z1,(zone,)). type(z2,(zone,)). type(z3,(zone,)).\n";
  bk += "z1(z1). z2(z2). z3(z3).\n";
  std::string exs;
  const char* zone_of[] = {"z1", "z1", "z2", "z2", "z3", "z3", ""};
  for (int i = 0; i < 7; ++i)
    for (const char* z : {"z1", "z2", "z3"})
      exs += std::string(zone_of[i] == std::string(z) ? "pos" : "neg") + "(target_z(b" + std::to_string(i + 1) +
             "," + z + ")).\n";
  Task t = make_task(bk, bias, exs);
  LearnResult r = learn(t);
  ASSERT_TRUE(r.found);
  EXPECT_TRUE(r.complete_search);
  EXPECT_EQ(r.size, 9) << join(r.program);
  EXPECT_EQ(r.program.size(), 3u);
  EXPECT_EQ(r.train.fn + r.train.fp, 0u);
  std::set<std::string> got(r.program.begin(), r.program.end());
  EXPECT_TRUE(got.count("target_z(A,B):-stone(A),z1(B).")) << join(r.program);
}

// ---- recursion ----

TEST(Recursion, LearnsLastOfAList) {
  std::string bk =
      "head([H|_],H). tail([_|T],T). empty([]).\n";
  std::string bias =
      "head_pred(last,2). body_pred(head,2). body_pred(tail,2). body_pred(empty,1).\n"
      "type(last,(list,element)). type(head,(list,element)). type(tail,(list,list)). type(empty,(list,)).\n"
      "direction(last,(in,out)). direction(head,(in,out)). direction(tail,(in,out)). direction(empty,(in,)).\n"
      "enable_recursion. max_vars(4). max_body(3). max_clauses(2).\n";
  std::string exs =
      "pos(last([a],a)). pos(last([b,a],a)). pos(last([c,b,d],d)). pos(last([e,f,g,h],h)). pos(last([x,y],y)).\n"
      "neg(last([a,b],a)). neg(last([c,b,d],c)). neg(last([c,b,d],b)). neg(last([e,f,g,h],g)). neg(last([x],y)).\n";
  Task t = make_task(bk, bias, exs);
  LearnResult r = learn(t);
  ASSERT_TRUE(r.found) << join(r.program);
  EXPECT_TRUE(r.complete_search);
  EXPECT_EQ(r.train.fn + r.train.fp, 0u) << join(r.program);
  EXPECT_EQ(r.size, 7) << join(r.program);
  ASSERT_EQ(r.program.size(), 2u);
  EXPECT_EQ(r.program[1], "last(A,B):-tail(A,C),last(C,B).");
  // The program answers the task's queries left to right, with its output unbound.
  logic::Engine eng;
  eng.consult_string(bk + join(r.program), "p.pl");
  EXPECT_EQ(eng.answers("last([p,q,r],X)"), std::vector<std::string>{"last([p,q,r],r)"});
}

TEST(Recursion, LoopingRecursiveClausesDoNotHideTheSolution) {
  // dropk: recursive clauses such as f(A,B,C):-increment(B,D),f(A,D,C) run every example to the
  // quick step bound; their pairs stop at the first example cut off, and the optimal program is
  // still found and proved optimal.
  std::string bk =
      "tail([_|T],T). head([H|_],H). increment(A,B):-succ(A,B). decrement(A,B):-succ(B,A).\n"
      "one(1). zero(0). geq(A,B):-A>=B.\n";
  std::string bias =
      "head_pred(f,3). body_pred(head,2). body_pred(tail,2). body_pred(increment,2). body_pred(decrement,2).\n"
      "body_pred(geq,2). body_pred(one,1). body_pred(zero,1). enable_recursion.\n"
      "type(f,(list,element,list)). type(head,(list,element)). type(tail,(list,list)).\n"
      "type(increment,(element,element)). type(decrement,(element,element)). type(geq,(element,element)).\n"
      "type(one,(element,)). type(zero,(element,)).\n"
      "direction(f,(in,in,out)). direction(head,(in,out)). direction(tail,(in,out)).\n"
      "direction(increment,(in,out)). direction(decrement,(in,out)). direction(geq,(in,in)).\n"
      "direction(one,(out,)). direction(zero,(out,)). max_body(4).\n";
  std::string exs =
      "pos(f([4,5,6],1,[5,6])). pos(f([4,5,6,7],2,[6,7])). pos(f([1,2,3,4,5],3,[4,5])). pos(f([9,8],2,[])).\n"
      "neg(f([4,5,6],1,[6])). neg(f([4,5,6,7],2,[5,6,7])). neg(f([1,2,3,4,5],3,[5])). neg(f([9,8],1,[])).\n";
  Task t = make_task(bk, bias, exs);
  LearnResult r = learn(t);
  ASSERT_TRUE(r.found) << join(r.program);
  EXPECT_TRUE(r.complete_search);
  EXPECT_EQ(r.train.fn + r.train.fp, 0u) << join(r.program);
  EXPECT_EQ(r.size, 7) << join(r.program);
}

TEST(Recursion, TowerFromAsInTheBlockWorld) {
  // tower_from/2 of issue #4: a recursive program over lists whose clauses have 4 and 5 body
  // literals, the second with the recursive call last.
  std::string bk =
      "head([H|_],H). tail([_|T],T). empty([]).\n"
      "material(s1,stone). material(s2,stone). material(r1,brick). material(r2,brick). material(g1,glass). material(g2,glass). material(w1,wood). material(w2,wood).\n"
      "stone(stone). brick(brick). glass(glass). wood(wood).\n"
      "z1(z1). z2(z2). z3(z3). z4(z4).\n"
      "succ_z(z1,z2). succ_z(z2,z3). succ_z(z3,z4).\n"
      "target_z(B,Z) :- material(B,M), stone(M), z1(Z).\n"
      "target_z(B,Z) :- material(B,M), brick(M), z2(Z).\n"
      "target_z(B,Z) :- material(B,M), glass(M), z3(Z).\n"
      "target_z(B,Z) :- material(B,M), wood(M), z4(Z).\n";
  std::string bias =
      "% Popper bias for tower_from/2: list predicates, level succession and the learned target_z/2.\n"
      "head_pred(tower_from,2).\n"
      "body_pred(head,2).\n"
      "body_pred(tail,2).\n"
      "body_pred(empty,1).\n"
      "body_pred(target_z,2).\n"
      "body_pred(succ_z,2).\n"
      "type(tower_from,(list,level)).\n"
      "type(head,(list,block)).\n"
      "type(tail,(list,list)).\n"
      "type(empty,(list,)).\n"
      "type(target_z,(block,level)).\n"
      "type(succ_z,(level,level)).\n"
      "direction(tower_from,(in,in)).\n"
      "direction(head,(in,out)).\n"
      "direction(tail,(in,out)).\n"
      "direction(empty,(in,)).\n"
      "direction(target_z,(in,in)).\n"
      "direction(succ_z,(in,out)).\n"
      "enable_recursion.\n"
      "max_vars(5).\n"
      "max_body(5).\n"
      "max_clauses(2).\n";
  std::string exs =
      "pos(tower_from([s1],z1)). pos(tower_from([s1,r1],z1)). pos(tower_from([s2,r2,g1],z1)). pos(tower_from([s1,r1,g2,w1],z1)).\n"
      "pos(tower_from([r1,g1],z2)). pos(tower_from([g1,w2],z3)). pos(tower_from([w1],z4)). pos(tower_from([r2],z2)).\n"
      "neg(tower_from([r1],z1)). neg(tower_from([s1,g1],z1)). neg(tower_from([s1,r1],z2)). neg(tower_from([r1,s1],z1)).\n"
      "neg(tower_from([s1,r1,w1],z1)). neg(tower_from([g1,g2],z3)). neg(tower_from([],z1)). neg(tower_from([w1,s1],z4)).\n"
      "neg(tower_from([s1,s2],z1)). neg(tower_from([s1,r1,g1,s2],z1)).\n"
      "neg(tower_from([r1,r2],z1)). neg(tower_from([g1,w1,w2],z3)).\n";
  Task t = make_task(bk, bias, exs);
  LearnResult r = learn(t);
  ASSERT_TRUE(r.found);
  EXPECT_TRUE(r.complete_search);
  EXPECT_EQ(r.size, 11) << join(r.program);
  EXPECT_EQ(r.program, (std::vector<std::string>{
                           "tower_from(A,B):-head(A,C),target_z(C,B),tail(A,D),empty(D).",
                           "tower_from(A,B):-head(A,C),target_z(C,B),tail(A,D),succ_z(B,E),tower_from(D,E)."}));
}

TEST(Staged, LearnedClausesJoinTheNextTasksBackground) {
  // Stage 1 learns level/2 from materials; stage 2 learns a recursive predicate over it, with
  // stage 1's clauses (LearnResult::clauses) as background clauses, all in memory.
  std::string bk1 =
      "stone(s1). stone(s2). brick(r1). brick(r2). glass(g1).\n"
      "z1(z1). z2(z2). z3(z3).\n";
  Task t1 = make_task(bk1,
                      "head_pred(level,2). body_pred(stone,1). body_pred(brick,1). body_pred(glass,1).\n"
                      "body_pred(z1,1). body_pred(z2,1). body_pred(z3,1).\n"
                      "type(level,(block,zone)). type(stone,(block,)). type(brick,(block,)). type(glass,(block,)).\n"
                      "type(z1,(zone,)). type(z2,(zone,)). type(z3,(zone,)).\n",
                      "pos(level(s1,z1)). pos(level(s2,z1)). pos(level(r1,z2)). pos(level(r2,z2)). pos(level(g1,z3)).\n"
                      "neg(level(s1,z2)). neg(level(r1,z1)). neg(level(g1,z1)). neg(level(g1,z2)). neg(level(s2,z3)).\n"
                      "neg(level(r2,z3)).\n");
  LearnResult r1 = learn(t1);
  ASSERT_TRUE(r1.found);
  EXPECT_EQ(r1.size, 9) << join(r1.program);
  Task t2 = make_task(bk1 + "head([H|_],H). tail([_|T],T). empty([]). next_z(z1,z2). next_z(z2,z3).\n",
                      "head_pred(ok,2). body_pred(head,2). body_pred(tail,2). body_pred(empty,1).\n"
                      "body_pred(level,2). body_pred(next_z,2). enable_recursion. max_vars(5). max_body(5).\n"
                      "type(ok,(list,zone)). type(head,(list,block)). type(tail,(list,list)). type(empty,(list,)).\n"
                      "type(level,(block,zone)). type(next_z,(zone,zone)).\n"
                      "direction(ok,(in,in)). direction(head,(in,out)). direction(tail,(in,out)).\n"
                      "direction(empty,(in,)). direction(level,(in,in)). direction(next_z,(in,out)).\n",
                      "pos(ok([s1],z1)). pos(ok([s1,r1],z1)). pos(ok([s2,r2,g1],z1)). pos(ok([r1,g1],z2)).\n"
                      "pos(ok([g1],z3)).\n"
                      "neg(ok([r1],z1)). neg(ok([s1,s2],z1)). neg(ok([s1,g1],z1)). neg(ok([r1,r2],z1)).\n"
                      "neg(ok([],z1)). neg(ok([s1,r1],z2)). neg(ok([g1,s1],z3)).\n");
  t2.background_clauses = r1.clauses;
  LearnResult r2 = learn(t2);
  ASSERT_TRUE(r2.found) << join(r2.program);
  EXPECT_EQ(r2.train.fn + r2.train.fp, 0u) << join(r2.program);
  EXPECT_TRUE(r2.complete_search);
  // Without stage 1's clauses, level/2 is not defined: an error naming it.
  Task t3 = t2;
  t3.background_clauses.clear();
  EXPECT_THROW(learn(t3), TaskError);
}

// ---- noise and weights ----

namespace {

Task weighted_task(double wpos, double wneg) {
  // f(A):-a(A) covers the negative f(4); f(A):-b(A) misses the positive f(3). Which is better
  // depends on the weights of those two examples.
  std::string bk = "a(0). a(1). a(2). a(3). a(4). b(0). b(1). b(2). c(9).\n";
  std::string bias = "head_pred(f,1). body_pred(a,1). body_pred(b,1). body_pred(c,1).\n";
  std::string exs = "pos(f(0)). pos(f(1)). pos(f(2)). pos(f(3), " + std::to_string(wpos) + "). neg(f(4), " +
                    std::to_string(wneg) + "). neg(f(5)).\n";
  return make_task(bk, bias, exs);
}

}  // namespace

TEST(Noise, WeightsDecideBetweenErrors) {
  LearnOptions o;
  o.noisy = true;
  LearnResult heavy_pos = learn(weighted_task(5, 1), o);
  ASSERT_TRUE(heavy_pos.found);
  EXPECT_EQ(heavy_pos.program, std::vector<std::string>{"f(A):-a(A)."});
  EXPECT_DOUBLE_EQ(heavy_pos.score, 1 + 2);
  EXPECT_EQ(heavy_pos.train.fp, 1u);
  LearnResult heavy_neg = learn(weighted_task(1, 5), o);
  ASSERT_TRUE(heavy_neg.found);
  EXPECT_EQ(heavy_neg.program, std::vector<std::string>{"f(A):-b(A)."});
  EXPECT_DOUBLE_EQ(heavy_neg.score, 1 + 2);
  EXPECT_EQ(heavy_neg.train.fn, 1u);
  // Without --noisy no program is perfect.
  LearnResult exact = learn(weighted_task(1, 1));
  EXPECT_FALSE(exact.found);
  EXPECT_TRUE(exact.complete_search);
}

TEST(Noise, MislabelledExampleIsTolerated) {
  std::string bk;
  std::string exs;
  for (int i = 0; i < 12; ++i) {
    bk += "n(" + std::to_string(i) + ").\n";
    if (i % 2 == 0) bk += "even(" + std::to_string(i) + ").\n";
    bool label = i % 2 == 0;
    if (i == 7) label = true;  // noise
    exs += std::string(label ? "pos" : "neg") + "(f(" + std::to_string(i) + ")).\n";
  }
  Task t = make_task(bk, "head_pred(f,1). body_pred(n,1). body_pred(even,1).\n", exs);
  LearnOptions o;
  o.noisy = true;
  LearnResult r = learn(t, o);
  ASSERT_TRUE(r.found);
  EXPECT_EQ(r.program, std::vector<std::string>{"f(A):-even(A)."});
  EXPECT_EQ(r.train.fn, 1u);
  EXPECT_EQ(r.train.fp, 0u);
  EXPECT_DOUBLE_EQ(r.score, 3);
  EXPECT_FALSE(learn(t).found);
}

// ---- limits ----

TEST(Limits, MaxTestedStopsAndSaysSo) {
  std::mt19937 rng(7);
  std::string target;
  Task t = random_task(rng, 2, &target);
  LearnOptions o;
  o.max_tested = 1;
  LearnResult r = learn(t, o);
  EXPECT_FALSE(r.complete_search);
  EXPECT_EQ(r.limit, "max-tested");
  LearnOptions quick;
  quick.timeout = 1e-9;
  LearnResult q = learn(t, quick);
  EXPECT_FALSE(q.complete_search);
  EXPECT_EQ(q.limit, "timeout");
}

TEST(Limits, StepBoundCountsAsNotCovered) {
  // loop/1 never terminates: the step bound cuts each test off; the search still completes.
  Task t = make_task("loop(X) :- loop(X).\nok(1). ok(2).\n", "head_pred(f,1). body_pred(loop,1). body_pred(ok,1).\n",
                     "pos(f(1)). pos(f(2)). neg(f(3)).\n");
  LearnOptions o;
  o.max_steps = 1000;
  LearnResult r = learn(t, o);
  ASSERT_TRUE(r.found);
  EXPECT_EQ(r.program, std::vector<std::string>{"f(A):-ok(A)."});
  EXPECT_GT(r.stats.limit_hits, 0u);
}

TEST(Limits, ManyNegativesWithinTheMemoryLimit) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer's shadow memory and quarantine take more than the 16 MB allowed";
#endif
  // 30,000 examples, 29,400 of them negative, ten unary predicates: the search holds a few hundred
  // clauses, each with bounds on the examples it may entail. As sorted ids those would take about
  // 120 KB a clause (20 MB in all, over the 16 MB allowed here); as shared sets and bitsets far
  // less. The limit counts the growth of resident memory during the search, and the engine's
  // indexes and the tester's tables over the 30,000 examples take several MB of it.
  std::string bk, exs;
  const int n = 30000;
  std::mt19937 rng(11);
  for (int i = 0; i < n; ++i) {
    if (i % 7 == 0) bk += "a(" + std::to_string(i) + ").\n";
    if (i % 5 == 0) bk += "b(" + std::to_string(i) + ").\n";
    for (char p = 'k'; p <= 'r'; ++p)
      if (rng() % 3 == 0) bk += std::string(1, p) + "(" + std::to_string(i) + ").\n";
    exs += std::string(i % 35 == 0 ? "pos" : "neg") + "(f(" + std::to_string(i) + ")).\n";
  }
  std::string bias = "head_pred(f,1). max_body(3). body_pred(a,1). body_pred(b,1).\n";
  for (char p = 'k'; p <= 'r'; ++p) bias += "body_pred(" + std::string(1, p) + ",1).\n";
  Task t = make_task(bk, bias, exs);
  LearnOptions o;
  o.max_memory_mb = 16;
  LearnResult r = learn(t, o);
  EXPECT_TRUE(r.complete_search) << r.limit;
  EXPECT_EQ(r.limit, "");
  ASSERT_TRUE(r.found);
  EXPECT_EQ(r.size, 3);
  EXPECT_EQ(r.train.fp, 0u);
  EXPECT_EQ(r.train.fn, 0u);
  // The same program without a memory limit.
  LearnOptions unlimited;
  unlimited.max_memory_mb = 0;
  LearnResult full = learn(t, unlimited);
  EXPECT_TRUE(full.complete_search);
  EXPECT_EQ(full.program, r.program);
}

TEST(Limits, TimeoutIsHonouredDuringLongTests) {
  // slow/1 runs to the step bound on every example, so testing a clause with it over 4,000
  // examples takes seconds; the search (eight predicates, bodies of up to five literals) cannot
  // end in time. The timeout must stop it within a few example tests, not after the clause's.
  std::string bk = "slow(X) :- spin(X, 0).\nspin(X, N) :- M is N + 1, spin(X, M).\n";
  std::string exs;
  for (int i = 0; i < 4000; ++i) {
    for (char p = 'p'; p <= 'v'; ++p)
      if ((i * 7 + p) % 3 == 0) bk += std::string(1, p) + "(" + std::to_string(i) + ").\n";
    exs += std::string(i % 40 == 0 ? "pos" : "neg") + "(f(" + std::to_string(i) + ")).\n";
  }
  std::string bias = "head_pred(f,1). max_body(5). max_vars(1). body_pred(slow,1).\n";
  for (char p = 'p'; p <= 'v'; ++p) bias += "body_pred(" + std::string(1, p) + ",1).\n";
  Task t = make_task(bk, bias, exs);
  LearnOptions o;
  o.timeout = 0.3;
  auto t0 = std::chrono::steady_clock::now();
  LearnResult r = learn(t, o);
  double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_FALSE(r.complete_search);
  EXPECT_EQ(r.limit, "timeout");
  EXPECT_LT(r.stats.t_total, o.timeout + 0.25) << r.stats.example_tests << " example tests";
  EXPECT_LT(secs, o.timeout + 0.5);
  // Whatever program it printed is one it tested: consistent.
  if (r.found) {
    EXPECT_EQ(r.train.fp, 0u);
  }
}

// ---- bad input ----

namespace {

// Temporary directories made by the tests, removed when the test program ends.
struct TempDirs {
  std::vector<std::string> dirs;
  ~TempDirs() {
    for (const std::string& d : dirs) {
      std::error_code ec;
      std::filesystem::remove_all(d, ec);
    }
  }
};
TempDirs temp_dirs;

std::string temp_dir() {
  char tmpl[] = "/tmp/strata-ilp-test-XXXXXX";
  char* d = mkdtemp(tmpl);
  if (!d) return "";
  temp_dirs.dirs.push_back(d);
  return d;
}

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

}  // namespace

TEST(BadInput, MissingFilesAndDirectories) {
  EXPECT_THROW(read_task("/nonexistent/strata-task"), TaskError);
  std::string d = temp_dir();
  ASSERT_FALSE(d.empty());
  write(d + "/bias.pl", "head_pred(f,1). body_pred(a,1).\n");
  write(d + "/bk.pl", "a(1).\n");
  try {
    read_task(d);
    FAIL() << "no exs.pl, no error";
  } catch (const TaskError& e) {
    EXPECT_NE(std::string(e.what()).find("exs.pl"), std::string::npos) << e.what();
  }
  write(d + "/exs.pl", "pos(f(1)).\n");
  Task t = read_task(d);
  LearnResult r = learn(t);
  EXPECT_EQ(r.program, std::vector<std::string>{"f(A):-a(A)."});
}

TEST(BadInput, BodyPredicateMissingFromBackground) {
  Task t = make_task("a(1).\n", "head_pred(f,1). body_pred(a,1). body_pred(nothere,1).\n", "pos(f(1)).\n");
  try {
    learn(t);
    FAIL() << "no error";
  } catch (const TaskError& e) {
    EXPECT_NE(std::string(e.what()).find("nothere/1"), std::string::npos) << e.what();
  }
}

TEST(BadInput, MalformedExamples) {
  Bias b = parse_bias("head_pred(f,1). body_pred(a,1).\n", "bias.pl");
  EXPECT_THROW(parse_examples("pos(g(1)).\n", "exs.pl", b.head), TaskError);       // not the head predicate
  EXPECT_THROW(parse_examples("pos(f(1,2)).\n", "exs.pl", b.head), TaskError);     // wrong arity
  EXPECT_THROW(parse_examples("pos(f(X)).\n", "exs.pl", b.head), TaskError);       // not ground
  EXPECT_THROW(parse_examples("pos(f(1), -2).\n", "exs.pl", b.head), TaskError);   // weight <= 0
  EXPECT_THROW(parse_examples("pos(f(1), w).\n", "exs.pl", b.head), TaskError);    // weight not a number
  EXPECT_THROW(parse_examples("example(f(1)).\n", "exs.pl", b.head), TaskError);   // neither pos nor neg
  EXPECT_THROW(parse_examples("pos(f(1)\n", "exs.pl", b.head), logic::ParseError); // syntax
  std::vector<std::string> warnings;
  auto exs = parse_examples("pos(f(1)\n. pos(f(2)).\nneg(f(3), 0.5).\n", "exs.pl", b.head, &warnings);
  ASSERT_EQ(exs.size(), 2u);
  EXPECT_EQ(warnings.size(), 1u);
  EXPECT_DOUBLE_EQ(exs[1].weight, 0.5);
  EXPECT_FALSE(exs[1].positive);
  try {
    parse_examples("pos(f(1)).\npos(g(1)).\n", "exs.pl", b.head);
    FAIL();
  } catch (const TaskError& e) {
    EXPECT_NE(std::string(e.what()).find("exs.pl:2:"), std::string::npos) << e.what();
  }
}

TEST(BadInput, UnsupportedBiasConstructNamesFileLineColumn) {
  std::string text = "head_pred(f,1).\nbody_pred(a,1).\n  { body_literal(0,a,1,(0,)) }.\n";
  try {
    parse_bias(text, "bias.pl");
    FAIL() << "no error";
  } catch (const BiasError& e) {
    EXPECT_TRUE(e.unsupported());
    EXPECT_NE(std::string(e.what()).find("bias.pl:3:3: error:"), std::string::npos) << e.what();
  }
  BiasReadOptions o;
  o.ignore_unsupported = true;
  Bias b = parse_bias(text, "bias.pl", o);
  ASSERT_EQ(b.notes.size(), 1u);
  EXPECT_NE(b.notes[0].find("bias.pl:3:3: warning:"), std::string::npos) << b.notes[0];
  EXPECT_THROW(parse_bias("body_pred(a,1).\n", "bias.pl"), BiasError);  // no head
}

// ---- the command line ----

namespace {

struct CliRun {
  int rc = -1;
  std::string out, err;
};

CliRun run_cli(const std::string& args) {
  std::string errf = temp_dir() + "/err";
  std::string cmd = std::string(STRATA_CLI) + " " + args + " 2>" + errf;
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  int st = pclose(p);
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  std::ifstream in(errf);
  std::stringstream ss;
  ss << in.rdbuf();
  r.err = ss.str();
  return r;
}

}  // namespace

TEST(Cli, LearnPrintsOnlyTheProgram) {
  std::string d = temp_dir();
  write(d + "/bias.pl", "head_pred(f,1).\nbody_pred(a,1).\nbody_pred(b,1).\n");
  write(d + "/bk.pl", "a(1). a(2). a(3). b(1). b(2).\n");
  write(d + "/exs.pl", "pos(f(1)). pos(f(2)). neg(f(3)).\n");
  CliRun r = run_cli("learn " + d);
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.out, "f(A):-b(A).\n");
  EXPECT_NE(r.err.find("optimal"), std::string::npos) << r.err;
  CliRun j = run_cli("learn --json " + d);
  EXPECT_EQ(j.rc, 0);
  EXPECT_NE(j.out.find("\"program\": [\n    \"f(A):-b(A).\"\n  ]"), std::string::npos) << j.out;
  EXPECT_NE(j.out.find("\"size\": 2"), std::string::npos) << j.out;
  CliRun s = run_cli("learn --stats " + d);
  EXPECT_EQ(s.out, "f(A):-b(A).\n");
  EXPECT_NE(s.err.find("generated"), std::string::npos) << s.err;
  // No program: exit 1.
  write(d + "/exs.pl", "pos(f(1)). pos(f(3)). neg(f(2)).\n");
  CliRun none = run_cli("learn " + d);
  EXPECT_EQ(none.rc, 1) << none.err;
  EXPECT_EQ(none.out, "");
  // An unsupported bias line: file:line:col, unless --ignore-unsupported.
  write(d + "/exs.pl", "pos(f(1)). pos(f(2)). neg(f(3)).\n");
  write(d + "/bias.pl", "head_pred(f,1).\nbody_pred(a,1).\nbody_pred(b,1).\n{ body_literal(0,a,1,(0,)) }.\n");
  CliRun un = run_cli("learn " + d);
  EXPECT_NE(un.rc, 0);
  EXPECT_NE(un.err.find("bias.pl:4:1: error:"), std::string::npos) << un.err;
  CliRun ig = run_cli("learn --ignore-unsupported " + d);
  EXPECT_EQ(ig.rc, 0) << ig.err;
  EXPECT_EQ(ig.out, "f(A):-b(A).\n");
  EXPECT_NE(ig.err.find("warning"), std::string::npos) << ig.err;
  // Missing directory: an error, exit 2.
  CliRun miss = run_cli("learn " + d + "/nope");
  EXPECT_EQ(miss.rc, 2);
}

// The examples of docs/learning.md ("In the library") and of include/strata/ilp/learner.hpp.
TEST(Docs, ReadmeAndHeaderExamples) {
  Task t;
  t.background = "on(b1,b2). on(b2,b3). on(b3,b4).";
  t.bias = parse_bias("head_pred(above,2). body_pred(on,2). enable_recursion.", "bias");
  t.examples = parse_examples("pos(above(b1,b4)). pos(above(b1,b2)). neg(above(b3,b1)).", "exs", t.bias.head);
  LearnResult r = learn(t);
  EXPECT_EQ(r.program, (std::vector<std::string>{"above(A,B):-on(A,B).", "above(A,B):-on(A,C),above(C,B)."}));
  Task h;
  h.background = "edge(a,b). edge(b,c).";
  h.bias = parse_bias("head_pred(p,2). body_pred(edge,2).", "bias");
  h.examples = parse_examples("pos(p(a,b)). neg(p(b,a)).", "exs", h.bias.head);
  LearnResult hr = learn(h);
  EXPECT_TRUE(hr.complete_search);
  EXPECT_EQ(hr.program, std::vector<std::string>{"p(A,B):-edge(A,B)."});
}

// No program covers every positive: the best consistent one seen is returned as partial (the most
// positives, then the smallest), not found; the CLI prints it and exits 1.
TEST(Partial, BestConsistentProgramWhenNoneCoversEveryPositive) {
  Task t;
  t.background = "a(1). a(2). b(3). b(5). c(3).\n";
  t.bias = parse_bias("head_pred(f,1). body_pred(a,1). body_pred(b,1). body_pred(c,1).\n", "bias.pl");
  t.examples = parse_examples("pos(f(1)). pos(f(2)). pos(f(3)). pos(f(4)). neg(f(5)).\n", "exs.pl", t.bias.head);
  LearnResult r = learn(t);
  EXPECT_FALSE(r.found);
  EXPECT_TRUE(r.partial);
  EXPECT_TRUE(r.complete_search);
  EXPECT_EQ(r.train.tp, 3u);
  EXPECT_EQ(r.train.fn, 1u);
  EXPECT_EQ(r.train.fp, 0u);
  EXPECT_EQ(r.program, (std::vector<std::string>{"f(A):-a(A).", "f(A):-c(A)."}));
  // Nothing consistent covers a positive: no program at all.
  t.examples = parse_examples("pos(f(4)). neg(f(5)).\n", "exs.pl", t.bias.head);
  LearnResult none = learn(t);
  EXPECT_FALSE(none.found);
  EXPECT_FALSE(none.partial);
  EXPECT_TRUE(none.program.empty());
}
