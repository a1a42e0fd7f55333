// Engine tests: string in, string out, through the public API.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "strata/logic/engine.hpp"

using namespace strata::logic;

namespace {

std::vector<std::string> prove(const std::string& program, const std::string& goal, EngineOptions o = {}) {
  Engine e(o);
  e.consult_string(program, "test.pl");
  return e.answers(goal);
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (auto& x : v) s += x + "\n";
  return s;
}

const char* kApp = "app([],L,L).\napp([H|T],L,[H|R]) :- app(T,L,R).\n";

}  // namespace

TEST(Engine, AnswersInOrder) {
  EXPECT_EQ(joined(prove(kApp, "app(X,Y,[a,b])")),
            "app([],[a,b],[a,b])\napp([a],[b],[a,b])\napp([a,b],[],[a,b])\n");
}

TEST(Engine, NoAnswer) { EXPECT_TRUE(prove(kApp, "app([a],[b],[b,a])").empty()); }

TEST(Engine, CutPrunesClauseAndGoals) {
  const char* p = "p(1). p(2). p(3).\nfirst(X) :- p(X), !.\nq(X) :- p(X), X > 1, !.\nq(0).\n";
  EXPECT_EQ(joined(prove(p, "first(X)")), "first(1)\n");
  EXPECT_EQ(joined(prove(p, "q(X)")), "q(2)\n");
}

TEST(Engine, CutInsideDisjunctionCutsTheClause) {
  const char* p = "p(1). p(2).\nt(X) :- ( p(X), ! ; X = 9 ).\nt(8).\n";
  EXPECT_EQ(joined(prove(p, "t(X)")), "t(1)\n");
}

TEST(Engine, CutInsideNegationAndCallIsLocal) {
  const char* p = "p(1). p(2). p(3).\nn(X) :- p(X), \\+ (p(Y), !, Y > 1).\nc(X) :- call((p(X), !)) ; X = 4.\n";
  EXPECT_EQ(joined(prove(p, "n(X)")), "n(1)\nn(2)\nn(3)\n");
  EXPECT_EQ(joined(prove(p, "c(X)")), "c(1)\nc(4)\n");
}

TEST(Engine, IfThenElseAndSoftCut) {
  const char* p = "p(1). p(2).\ni(X, R) :- ( p(X) -> R = yes ; R = no ).\ns(X) :- ( p(X) *-> true ; X = none ).\n";
  EXPECT_EQ(joined(prove(p, "i(X,R)")), "i(1,yes)\n");
  EXPECT_EQ(joined(prove(p, "i(5,R)")), "i(5,no)\n");
  EXPECT_EQ(joined(prove(p, "s(X)")), "s(1)\ns(2)\n");
}

TEST(Engine, NegationAsFailure) {
  const char* p = "p(1).\n";
  EXPECT_EQ(prove(p, "\\+ p(2)").size(), 1u);
  EXPECT_TRUE(prove(p, "\\+ p(1)").empty());
  EXPECT_EQ(prove(p, "not(p(3))").size(), 1u);
}

TEST(Engine, Arithmetic) {
  EXPECT_EQ(joined(prove("", "X is 7 // -2, Y is -7 mod 2, Z is 2 ** 10, W is 7 / 2")),
            "-3 is 7// -2,1 is -7 mod 2,1024 is 2**10,3.5 is 7/2\n");
  EXPECT_EQ(joined(prove("", "X is max(1, 2.0), Y is truncate(3.7), Z is 1.0e10")),
            "2.0 is max(1,2.0),3 is truncate(3.7),10000000000.0 is 10000000000.0\n");
}

TEST(Engine, FindallBagofSetof) {
  const char* p = "age(peter, 7). age(ann, 11). age(pat, 8). age(tom, 5). age(mike, 11).\n";
  auto f = prove(p, "findall(N, age(N, _), L)");
  ASSERT_EQ(f.size(), 1u);
  EXPECT_NE(f[0].find(",[peter,ann,pat,tom,mike])"), std::string::npos) << f[0];
  auto r = prove(p, "setof(A-N, age(N, A), L)");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_NE(r[0].find("[5-tom,7-peter,8-pat,11-ann,11-mike]"), std::string::npos);
  auto g = prove(p, "bagof(N, age(N, A), L)");
  ASSERT_EQ(g.size(), 4u);  // one group per age, in order of age
  EXPECT_NE(g[0].find(",5),[tom])"), std::string::npos);
  EXPECT_NE(g[3].find(",11),[ann,mike])"), std::string::npos);
}

TEST(Engine, CatchThrow) {
  EXPECT_EQ(joined(prove("", "catch(throw(my), E, true)")), "catch(throw(my),my,true)\n");
  auto r = prove("", "catch(X is foo + 1, error(type_error(T, V), _), true)");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_NE(r[0].find("type_error(evaluable,foo/0)"), std::string::npos);
}

TEST(Engine, UncaughtErrorsAreTyped) {
  Engine e;
  e.consult_string("p :- undefined_thing(1).\n", "t.pl");
  try {
    e.prove("p");
    FAIL() << "expected an existence error";
  } catch (const PrologError& err) {
    EXPECT_NE(std::string(err.what()).find("undefined_thing/1"), std::string::npos);
  }
}

TEST(Engine, ParseErrorHasLocation) {
  Engine e;
  try {
    e.consult_string("p(a).\nq(b :- .\n", "bad.pl");
    FAIL() << "expected a parse error";
  } catch (const ParseError& err) {
    EXPECT_EQ(err.location().line, 2);
    EXPECT_EQ(std::string(err.what()).rfind("bad.pl:2:", 0), 0u) << err.what();
  }
}

TEST(Engine, DeepRecursionUsesNoCStack) {
  const char* p = "len([], 0).\nlen([_|T], N) :- len(T, M), N is M + 1.\n"
                  "mk(0, []) :- !.\nmk(N, [x|T]) :- M is N - 1, mk(M, T).\n";
  auto r = prove(p, "mk(1000000, L), len(L, N), N == 1000000");
  EXPECT_EQ(r.size(), 1u);
}

TEST(Engine, DepthLimit) {
  EngineOptions o;
  o.limits.max_depth = 1000;
  Engine e(o);
  e.consult_string("p :- p, q.\nq.\n", "t.pl");
  try {
    e.prove("p");
    FAIL();
  } catch (const LimitExceeded& l) {
    EXPECT_EQ(l.limit(), "depth");
  }
}

TEST(Engine, StepLimitStopsTailRecursion) {
  EngineOptions o;
  o.limits.max_steps = 100000;
  Engine e(o);
  e.consult_string("loop :- loop.\n", "t.pl");
  try {
    e.prove("loop");
    FAIL();
  } catch (const LimitExceeded& l) {
    EXPECT_EQ(l.limit(), "steps");
  }
  // the engine is usable again afterwards
  EXPECT_TRUE(e.prove("true"));
}

TEST(Engine, TimeLimit) {
  EngineOptions o;
  o.limits.timeout = 0.2;
  Engine e(o);
  e.consult_string("r :- r.\n", "t.pl");
  try {
    e.prove("r");
    FAIL();
  } catch (const LimitExceeded& l) {
    EXPECT_EQ(l.limit(), "time");
  }
}

TEST(Engine, MemoryLimit) {
  EngineOptions o;
  o.limits.max_memory_mb = 16;
  Engine e(o);
  try {
    e.prove("numlist(1, 10000000, L)");
    FAIL();
  } catch (const LimitExceeded& l) {
    EXPECT_EQ(l.limit(), "memory");
  }
}

TEST(Engine, TablingLeftRecursionOnACycle) {
  const char* p = ":- table path/2.\nedge(a,b). edge(b,c). edge(c,a). edge(c,d).\n"
                  "path(X,Y) :- path(X,Z), edge(Z,Y).\npath(X,Y) :- edge(X,Y).\n";
  auto r = prove(p, "findall(Y, path(a,Y), L), msort(L, S)");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_NE(r[0].find("[a,b,c,d]"), std::string::npos) << r[0];
}

TEST(Engine, TablingMutualRecursion) {
  const char* p = ":- table even/1, odd/1.\nnum(0). num(1). num(2). num(3). num(4).\n"
                  "succ_n(X, Y) :- num(X), num(Y), Y =:= X + 1.\n"
                  "even(0).\neven(Y) :- odd(X), succ_n(X, Y).\nodd(Y) :- even(X), succ_n(X, Y).\n";
  auto r = prove(p, "findall(X, even(X), L), msort(L, S)");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_NE(r[0].find("[0,2,4]"), std::string::npos) << r[0];
}

TEST(Engine, AssertRetractLogicalUpdateView) {
  const char* p = ":- dynamic f/1.\nf(1). f(2).\n";
  auto r = prove(p, "findall(X, (f(X), assertz(f(3))), L), findall(Y, f(Y), M)");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_NE(r[0].find("[1,2]"), std::string::npos);
  EXPECT_NE(r[0].find("[1,2,3,3]"), std::string::npos);
  auto d = prove(p, "retract(f(1)), findall(Y, f(Y), M)");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NE(d[0].find("[2]"), std::string::npos);
}

TEST(Engine, LayersAddAndRemoveHypotheses) {
  Engine e;
  e.consult_string("bk(1). bk(2). bk(3).\n", "bk.pl");
  size_t mark = e.push_layer();
  e.consult_string("h(X) :- bk(X), X > 1.\n", "hyp");
  EXPECT_EQ(e.answers("h(X)").size(), 2u);
  e.pop_layer(mark);
  EXPECT_FALSE(e.prove("h(2)"));  // h/1's clauses are gone
  size_t mark2 = e.push_layer();
  e.consult_string("h(X) :- bk(X), X < 2.\n", "hyp2");
  EXPECT_EQ(e.answers("h(X)").size(), 1u);
  e.pop_layer(mark2);
}

TEST(Engine, ConjunctiveQueriesAcrossLayers) {
  // A top-level conjunction compiles into a cached auxiliary predicate; it must survive the
  // layer it was first compiled in (a frame's facts come and go, the queries stay).
  Engine e;
  e.consult_string("site(s1). site(s2). ok(X,Y) :- b(X), site(Y).\n", "bk.pl");
  for (int round = 0; round < 3; ++round) {
    size_t mark = e.push_layer();
    e.consult_string(round == 1 ? "b(x). b(y).\n" : "b(x).\n", "frame");
    size_t nb = round == 1 ? 2 : 1;
    EXPECT_EQ(e.answers("b(X), site(Y)").size(), 2 * nb) << "round " << round;
    EXPECT_EQ(e.answers("( b(X) ; site(X) )").size(), nb + 2) << "round " << round;
    EXPECT_EQ(e.answers("findall(X, b(X), L)").size(), 1u) << "round " << round;
    EXPECT_EQ(e.answers("ok(X,Y)").size(), 2 * nb) << "round " << round;
    e.pop_layer(mark);
    EXPECT_FALSE(e.prove("b(_)"));
  }
}

TEST(Engine, IndexingOnAnyBoundArgument) {
  std::ostringstream p;
  for (int i = 0; i < 20000; ++i) p << "f(k" << i << ", v" << (i % 100) << ", " << i << ").\n";
  Engine e;
  e.consult_string(p.str(), "big.pl");
  uint64_t before = e.stats().inferences;
  auto r = e.answers("f(X, v7, 19907)");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0], "f(k19907,v7,19907)");
  EXPECT_LT(e.stats().inferences - before, 5u);
}

TEST(Engine, SmallestBucketKeepsClauseOrder) {
  // in(E, P, V) over 3 examples and 400 positions, with clauses whose first or second argument
  // is a variable among them: with E and P bound the engine tries position P's bucket (a few
  // clauses), not example E's (hundreds); the answers and their order must be those of the
  // clauses in program order, the variable-headed ones included.
  std::ostringstream p;
  for (int pos = 0; pos < 400; ++pos) {
    for (int ex = 0; ex < 3; ++ex) p << "in(" << ex << ", " << pos << ", c" << (pos * 7 + ex) % 10 << ").\n";
    if (pos % 50 == 0) {
      p << "in(_, " << pos << ", any" << pos << ").\n";  // every example, one position
      p << "in(1, _, one" << pos << ").\n";              // one example, every position
    }
  }
  p << "in(1, _, last).\n";
  p << "by_example(V) :- in(1, Q, V), Q = 250.\n";  // the same answers through example 1's bucket
  std::vector<std::string> want;
  for (int k = 0; k < 250; k += 50) want.push_back("one" + std::to_string(k));
  want.push_back("c" + std::to_string((250 * 7 + 1) % 10));
  want.push_back("any250");
  want.push_back("one250");
  for (int k = 300; k < 400; k += 50) want.push_back("one" + std::to_string(k));
  want.push_back("last");
  std::string direct, via_e;
  for (const std::string& w : want) {
    direct += "in(1,250," + w + ")\n";
    via_e += "by_example(" + w + ")\n";
  }
  EXPECT_EQ(joined(prove(p.str(), "in(1, 250, V)")), direct);
  EXPECT_EQ(joined(prove(p.str(), "by_example(V)")), via_e);
}

TEST(Engine, ClpfdOneUnknown) {
  EXPECT_EQ(joined(prove(":- use_module(library(clpfd)).\n", "X #= 3 + 4, 10 #= Y + 2, 3 #< 5")),
            "7#=3+4,10#=8+2,3#<5\n");
}

TEST(Engine, OutputGoesToTheGivenStreamOnly) {
  Engine e;
  std::ostringstream out;
  e.set_output(&out);
  EXPECT_TRUE(e.prove("write(hello), nl, print('A b'), format(\"~w-~a~n\", [x, y])"));
  EXPECT_EQ(out.str(), "hello\n'A b'x-y\n");
}

TEST(Engine, CyclicTermsDoNotHang) {
  Engine e;
  auto q = e.query("X = f(X), Y = f(Y), X = Y");
  ASSERT_TRUE(q.next());
  EXPECT_THROW(q.goal_text(), PrologError);
}

TEST(Engine, UserDefinitionReplacesLibrary) {
  EXPECT_EQ(joined(prove("append(_, _, mine).\n", "append(a, b, X)")), "append(a,b,mine)\n");
}

TEST(Engine, MetaCallWithControlConstructs) {
  const char* p = "p(1). p(2). p(3).\n";
  EXPECT_EQ(prove(p, "G = (p(X), X > 1), call(G)").size(), 2u);
  EXPECT_EQ(prove(p, "G = (p(X) -> true ; fail), call(G)").size(), 1u);
  EXPECT_EQ(prove(p, "call(\\+, p(4))").size(), 1u);
  EXPECT_EQ(prove(p, "forall(p(X), X > 0)").size(), 1u);
  EXPECT_EQ(prove(p, "maplist(p, [1, 3])").size(), 1u);
}

TEST(Engine, GroundTermsAreHashConsed) {
  Engine e;
  uint64_t before = e.stats().ground_terms;
  e.consult_string("p([1,2,3], f(a)).\nq(f(a)).\nr(X) :- X = [1,2,3].\n", "t.pl");
  EXPECT_EQ(e.stats().ground_terms - before, 2u);  // [1,2,3] and f(a), once each
  EXPECT_EQ(e.answers("p(L, T), q(T), r(L)").size(), 1u);
}

// Issue #14: limits hold while a proof only backtracks, and builtins' allocations count.
namespace {
std::string limit_hit(const std::string& program, const std::string& goal, EngineOptions o) {
  Engine e(o);
  e.consult_string(program, "test.pl");
  try {
    e.answers(goal);
  } catch (const LimitExceeded& l) {
    return l.limit();
  }
  return "";
}
}  // namespace

TEST(Limits, StepsCountRedos) {
  EngineOptions o;
  o.limits.max_steps = 1000;
  EXPECT_EQ(limit_hit("", "between(1, 1000000000000, _), fail", o), "steps");
  EXPECT_EQ(limit_hit("f(1). f(2). f(3).\n", "f(_), f(_), f(_), f(_), f(_), f(_), f(_), fail", o), "steps");
}

TEST(Limits, DeadlineHoldsWhileBacktracking) {
  EngineOptions o;
  o.limits.deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(300);
  auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(limit_hit("", "between(1, 1000000000000, _), fail", o), "time");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.3);
  // The same deadline holds for a later query of the engine: it is absolute.
  EXPECT_EQ(limit_hit("", "repeat, fail", o), "time");
}

TEST(Limits, InfiniteOrNanSecondsAreNoLimit) {
  for (double s : {std::numeric_limits<double>::infinity(), std::nan(""), 1e300}) {
    EngineOptions o;
    o.limits.timeout = s;
    EXPECT_EQ(joined(prove("p(1).", "p(X)", o)), "p(1)\n");
  }
}

TEST(Limits, ResidentMemoryCountsBuiltinCopies) {
  EngineOptions o;
  o.limits.max_resident_bytes = resident_ceiling(size_t(40) << 20);
  // findall/3 copies its answers outside the term heap; assertz/1 stores clauses outside it.
  EXPECT_EQ(limit_hit("", "findall(X-[X], between(1, 100000000, X), _)", o), "memory");
  EngineOptions o2;
  o2.limits.max_resident_bytes = resident_ceiling(size_t(40) << 20);
  EXPECT_EQ(limit_hit("", "between(1, 100000000, X), assertz(g(X, [X, X])), fail", o2), "memory");
  // length/2 is refused before it allocates its list.
  EngineOptions o3;
  o3.limits.max_memory_mb = 16;
  EXPECT_EQ(limit_hit("", "length(_, 100000000)", o3), "memory");
}

TEST(Limits, HugeHeapIsClampedNotBadAlloc) {
  EngineOptions o;
  o.limits.max_memory_mb = uint64_t(1) << 30;
  EXPECT_EQ(joined(prove("p(1).", "p(X)", o)), "p(1)\n");
}
