// ProbLog layer: known answers, differential tests against enumeration of possible worlds, errors.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>

#include "strata/prob/problog.hpp"

using strata::prob::ProbLog;
using strata::prob::ProbLogError;

namespace {

std::map<std::string, double> run(const std::string& program) {
  std::map<std::string, double> out;
  for (const auto& r : ProbLog::from_string(program, "test.pl").evaluate()) out[r.atom] = r.p;
  return out;
}

}  // namespace

TEST(ProbLog, Alarm) {
  auto r = run("0.1::burglary. 0.2::earthquake. 0.7::hears_alarm(john).\n"
               "alarm :- burglary. alarm :- earthquake.\ncalls(X) :- alarm, hears_alarm(X).\n"
               "evidence(calls(john)). query(burglary). query(earthquake).\n");
  EXPECT_NEAR(r["burglary"], 0.1 / 0.28, 1e-12);
  EXPECT_NEAR(r["earthquake"], 0.2 / 0.28, 1e-12);
}

TEST(ProbLog, AnnotatedDisjunctionsAreExclusive) {
  auto r = run("0.6::m(stone); 0.3::m(brick).\nboth :- m(stone), m(brick).\nnone :- \\+ m(stone), \\+ m(brick).\n"
               "query(m(stone)). query(m(brick)). query(both). query(none).\n");
  EXPECT_NEAR(r["m(stone)"], 0.6, 1e-12);
  EXPECT_NEAR(r["m(brick)"], 0.3, 1e-12);
  EXPECT_NEAR(r["both"], 0.0, 1e-12);
  EXPECT_NEAR(r["none"], 0.1, 1e-12);
}

TEST(ProbLog, ReachabilityOnACyclicGraph) {
  // a <-> b, b -> c: P(path(a,c)) = P(ab) * P(bc), the cycle adds nothing.
  auto r = run("0.5::e(a,b). 0.5::e(b,a). 0.4::e(b,c).\npath(X,Y) :- e(X,Y).\n"
               "path(X,Y) :- e(X,Z), path(Z,Y).\nquery(path(a,c)). query(path(a,a)).\n");
  EXPECT_NEAR(r["path(a,c)"], 0.2, 1e-12);
  EXPECT_NEAR(r["path(a,a)"], 0.25, 1e-12);
}

TEST(ProbLog, FlexibleProbabilitiesAndNonGroundQueries) {
  auto r = run("w(a, 2). w(b, 4).\nP::p(X) :- w(X, W), P is 1/W.\nquery(p(X)).\n");
  EXPECT_NEAR(r["p(a)"], 0.5, 1e-12);
  EXPECT_NEAR(r["p(b)"], 0.25, 1e-12);
}

TEST(ProbLog, ProbabilisticClauseIsOneChoicePerGrounding) {
  auto r = run("q(1). q(2).\n0.5::h :- q(X).\nquery(h).\n");
  EXPECT_NEAR(r["h"], 0.75, 1e-12);
}

TEST(ProbLog, WeightedAtomsFromPerception) {
  ProbLog pl = ProbLog::from_string("ok(B) :- block(B), material(B, stone).\nquery(ok(b17)).\n", "t.pl");
  strata::logic::CategoricalGroup g{"material(b17)",
                                    {{"material(b17,stone)", 0.8}, {"material(b17,glass)", 0.15}},
                                    "block(b17)"};
  pl.add_weighted({{"block(b17)", 0.9}}, {g});
  auto r = pl.evaluate();
  ASSERT_EQ(r.size(), 1u);
  EXPECT_NEAR(r[0].p, 0.72, 1e-12);
}

TEST(ProbLog, Errors) {
  EXPECT_THROW(run("1.5::a.\nquery(a).\n"), ProbLogError);
  EXPECT_THROW(run("0.6::a; 0.6::b.\nquery(a).\n"), ProbLogError);
  EXPECT_THROW(run("0.5::a.\nevidence(a, true). evidence(a, false).\nquery(a).\n"), ProbLogError);
  EXPECT_THROW(run("0.5::a.\np :- a, \\+ q.\nq :- \\+ p.\nquery(p).\n"), ProbLogError);
  EXPECT_THROW(run("query(undefined_thing).\n"), ProbLogError);
  EXPECT_THROW(run("0.5::p(X).\nquery(p(X)).\n"), ProbLogError);
  // a non-ground query over an infinite domain: the grounding limit, reported as such
  strata::prob::ProbLogOptions o;
  o.limits.timeout = 0.5;
  try {
    ProbLog::from_string("nat(0).\nnat(s(X)) :- nat(X).\n0.5::a.\nquery(nat(X)).\n", "inf.pl", o).evaluate();
    ADD_FAILURE() << "no error for an infinite domain";
  } catch (const strata::LimitExceeded& e) {  // the one LimitExceeded, whichever layer's limit
    EXPECT_EQ(e.limit(), "time");
    EXPECT_NE(std::string(e.what()).find("may be infinite"), std::string::npos) << e.what();
  }
}

// A ground program that explodes (each of 39 disjunctions doubles the rule instances): the memory
// limit stops grounding even when the caller set no resident ceiling (the library's default).
TEST(ProbLog, ExplodingGroundingHitsTheMemoryLimit) {
  std::string p;
  const int n = 40;
  for (int i = 0; i < n; ++i) p += "0.5::a" + std::to_string(i) + ".\n";
  p += "q :- ";
  for (int i = 0; i + 1 < n; ++i) p += std::string(i ? ", " : "") + "(a" + std::to_string(i) + ";a" + std::to_string(i + 1) + ")";
  p += ".\nquery(q).\n";
  strata::prob::ProbLogOptions o;
  o.limits.max_memory_mb = 150;
  o.limits.timeout = 120;
  try {
    ProbLog::from_string(p, "chain.pl", o).evaluate();
    ADD_FAILURE() << "no limit hit";
  } catch (const strata::LimitExceeded& e) {
    EXPECT_EQ(e.limit(), "memory") << e.what();
  }
}

// Random programs: n probabilistic facts f0..f(n-1), derived atoms a0..a(m-1) each with a few
// rules over facts and earlier atoms (negation allowed), and reachability over random
// probabilistic edges (cyclic). Every query is checked against enumeration of the 2^n worlds.
TEST(ProbLog, DifferentialAgainstPossibleWorlds) {
  std::mt19937 rng(20261212);
  for (int prog = 0; prog < 60; ++prog) {
    int n = 3 + int(rng() % 14);  // 3..16 facts
    std::vector<double> p(n);
    std::ostringstream src;
    src.precision(17);
    for (int i = 0; i < n; ++i) {
      p[i] = double(rng() % 1000) / 1000.0;
      src << p[i] << "::f" << i << ".\n";
    }
    int m = 4;
    // rules[a] = list of bodies; literal encoding: +k fact k, -k-1 negated fact, 1000+j atom j, -(1000+j)-1 neg atom
    std::vector<std::vector<std::vector<int>>> rules(m);
    for (int a = 0; a < m; ++a) {
      int nr = 1 + int(rng() % 3);
      for (int r = 0; r < nr; ++r) {
        std::vector<int> body;
        int nl = 1 + int(rng() % 3);
        for (int l = 0; l < nl; ++l) {
          bool atom = a > 0 && rng() % 3 == 0;
          int idx = atom ? 1000 + int(rng() % a) : int(rng() % n);
          body.push_back(rng() % 4 == 0 ? -idx - 1 : idx);
        }
        rules[a].push_back(body);
        src << "a" << a << " :- ";
        for (size_t l = 0; l < body.size(); ++l) {
          int x = body[l] < 0 ? -body[l] - 1 : body[l];
          src << (l ? ", " : "") << (body[l] < 0 ? "\\+ " : "") << (x >= 1000 ? "a" : "f")
              << (x >= 1000 ? x - 1000 : x);
        }
        src << ".\n";
      }
      src << "query(a" << a << ").\n";
    }
    // edges over 4 nodes, each edge guarded by a fact
    std::vector<std::tuple<int, int, int>> edges;
    for (int k = 0; k < 5; ++k) {
      int u = int(rng() % 4), v = int(rng() % 4), f = int(rng() % n);
      edges.emplace_back(u, v, f);
      src << "e(" << u << "," << v << ") :- f" << f << ".\n";
    }
    src << "r(X,Y) :- e(X,Y).\nr(X,Y) :- e(X,Z), r(Z,Y).\nquery(r(0,3)).\nquery(r(1,1)).\n";
    auto got = run(src.str());
    std::vector<double> expect(m + 2, 0.0);
    for (uint32_t w = 0; w < (1u << n); ++w) {
      double pw = 1;
      for (int i = 0; i < n; ++i) pw *= (w >> i & 1) ? p[i] : 1 - p[i];
      std::vector<bool> val(m);
      for (int a = 0; a < m; ++a) {
        bool any = false;
        for (auto& body : rules[a]) {
          bool all = true;
          for (int lit : body) {
            int x = lit < 0 ? -lit - 1 : lit;
            bool v = x >= 1000 ? val[x - 1000] : bool(w >> x & 1);
            if (lit < 0) v = !v;
            all = all && v;
          }
          any = any || all;
        }
        val[a] = any;
        if (any) expect[a] += pw;
      }
      auto reach = [&](int s, int t) {
        std::vector<bool> seen(4, false);
        std::vector<int> todo{s};
        bool first = true;
        while (!todo.empty()) {
          int u = todo.back();
          todo.pop_back();
          for (auto [a, b, f] : edges) {
            if (a != u || !(w >> f & 1)) continue;
            if (b == t) return true;
            if (!seen[b]) {
              seen[b] = true;
              todo.push_back(b);
            }
          }
          first = false;
        }
        (void)first;
        return false;
      };
      if (reach(0, 3)) expect[m] += pw;
      if (reach(1, 1)) expect[m + 1] += pw;
    }
    for (int a = 0; a < m; ++a)
      EXPECT_NEAR(got["a" + std::to_string(a)], expect[a], 1e-9) << "program " << prog << ":\n" << src.str();
    EXPECT_NEAR(got["r(0,3)"], expect[m], 1e-9) << src.str();
    EXPECT_NEAR(got["r(1,1)"], expect[m + 1], 1e-9) << src.str();
  }
}

TEST(ProbLog, MostProbableExplanation) {
  // Worlds consistent with calls: b & e & h (.1*.2*.7), b & ~e & h (.1*.8*.7 = .056),
  // ~b & e & h (.9*.2*.7 = .126): the last is the most probable.
  ProbLog pl = ProbLog::from_string("0.1::b. 0.2::e. 0.7::h.\nalarm :- b. alarm :- e.\ncalls :- alarm, h.\n"
                                    "evidence(calls).\n", "t.pl");
  auto r = pl.mpe();
  EXPECT_NEAR(r.p, 0.9 * 0.2 * 0.7, 1e-12);
  std::map<std::string, bool> v(r.facts.begin(), r.facts.end());
  EXPECT_FALSE(v["b"]);
  EXPECT_TRUE(v["e"]);
  EXPECT_TRUE(v["h"]);
  // annotated disjunction: the MPE picks the likeliest head, not an artefact of the encoding
  ProbLog ad = ProbLog::from_string("0.3::c(a); 0.35::c(b); 0.35::c(d).\nq :- c(a).\nq :- c(b).\nevidence(q).\n", "ad.pl");
  auto m = ad.mpe();
  EXPECT_NEAR(m.p, 0.35, 1e-12);
}

TEST(ProbLog, ChangingWeightsReevaluatesWithoutRecompiling) {
  const char* prog = "0.6::m(b,stone); 0.3::m(b,brick).\n0.9::seen(b).\nok :- seen(b), m(b,stone).\nquery(ok).\n";
  ProbLog pl = ProbLog::from_string(prog, "t.pl");
  EXPECT_NEAR(pl.evaluate()[0].p, 0.54, 1e-12);
  pl.set_probability("seen(b)", 0.5);
  pl.set_probability("m(b,stone)", 0.2);
  EXPECT_NEAR(pl.evaluate()[0].p, 0.1, 1e-12);
  EXPECT_THROW(pl.set_probability("m(b,brick)", 0.9), ProbLogError);  // 0.2 + 0.9 > 1
  EXPECT_THROW(pl.set_probability("nothing", 0.5), ProbLogError);
  // explain() adds a query and grounds again: the new probabilities hold there too, and after.
  auto ex = pl.explain("ok", 1);
  ASSERT_EQ(ex.size(), 1u);
  EXPECT_NEAR(ex[0].p, 0.5 * 0.2, 1e-12);
  EXPECT_NEAR(pl.evaluate()[0].p, 0.1, 1e-12);
}

TEST(ProbLog, ExplanationsAreTheMostProbableProofs) {
  ProbLog pl = ProbLog::from_string("0.1::b. 0.2::e. 0.7::h.\nalarm :- b. alarm :- e.\ncalls :- alarm, h.\n", "t.pl");
  auto ex = pl.explain("calls", 2);
  ASSERT_EQ(ex.size(), 2u);
  EXPECT_NEAR(ex[0].p, 0.9 * 0.2 * 0.7, 1e-12);  // ~b, e, h
  EXPECT_NEAR(ex[1].p, 0.1 * 0.7, 1e-12);        // b, h
  EXPECT_EQ(ex[1].literals, (std::vector<std::string>{"b", "h"}));
}

namespace {

// Random cyclic programs for the approximate methods: reachability over probabilistic edges
// (facts and annotated disjunctions), a negated atom, and sometimes evidence.
std::string random_cyclic_program(std::mt19937& rng, bool with_evidence) {
  std::ostringstream src;
  src.precision(17);
  int nodes = 4 + int(rng() % 3);
  for (int k = 0; k < 9; ++k) {
    int u = int(rng() % nodes), v = int(rng() % nodes);
    double p = 0.1 + double(rng() % 800) / 1000.0;
    if (k % 3 == 0) {
      int v2 = (v + 1) % nodes;
      src << p / 2 << "::e(" << u << "," << v << "); " << p / 2 << "::e(" << u << "," << v2 << ").\n";
    } else {
      src << p << "::e(" << u << "," << v << ").\n";
    }
  }
  src << "0.4::blocked(" << rng() % nodes << ").\n";
  src << "r(X,Y) :- e(X,Y), \\+ blocked(Y).\nr(X,Y) :- e(X,Z), \\+ blocked(Z), r(Z,Y).\n";
  src << "query(r(0," << nodes - 1 << ")).\nquery(r(1,1)).\nquery(\\+ r(2,0)).\n";
  if (with_evidence) src << "evidence(r(" << nodes - 1 << ",0)).\n";
  return src.str();
}

}  // namespace

TEST(ProbLogApprox, BoundsBracketTheExactProbabilityAtEveryDepthAndMeetIt) {
  std::mt19937 rng(7);
  for (int prog = 0; prog < 30; ++prog) {
    std::string src = random_cyclic_program(rng, prog % 3 == 0);
    ProbLog pl = ProbLog::from_string(src, "cyclic.pl");
    std::vector<strata::prob::QueryResult> exact;
    try {
      exact = pl.evaluate();
    } catch (const ProbLogError&) {
      continue;  // impossible evidence: covered by the error tests
    }
    for (uint32_t d = 1; d <= 8; ++d) {
      strata::prob::BoundsOptions bo;
      bo.max_depth = d;
      auto rep = pl.bounds(bo);
      ASSERT_EQ(rep.results.size(), exact.size());
      for (size_t i = 0; i < exact.size(); ++i) {
        EXPECT_LE(rep.results[i].lower, exact[i].p + 1e-9) << "depth " << d << "\n" << src;
        EXPECT_GE(rep.results[i].upper, exact[i].p - 1e-9) << "depth " << d << "\n" << src;
      }
    }
    auto full = pl.bounds({});
    EXPECT_TRUE(full.exact) << src;
    for (size_t i = 0; i < exact.size(); ++i) EXPECT_NEAR(full.results[i].p, exact[i].p, 1e-9) << src;
  }
}

TEST(ProbLogApprox, SamplingEstimatesAreWithinTheirStatedError) {
  std::mt19937 rng(11);
  int checked = 0, outside = 0;
  for (int prog = 0; prog < 20; ++prog) {
    std::string src = random_cyclic_program(rng, prog % 2 == 0);
    ProbLog pl = ProbLog::from_string(src, "cyclic.pl");
    std::vector<strata::prob::QueryResult> exact;
    try {
      exact = pl.evaluate();
    } catch (const ProbLogError&) {
      continue;
    }
    strata::prob::SampleOptions so;
    so.samples = 20000;
    so.seed = uint64_t(prog);
    auto rep = pl.sample(so);
    ASSERT_EQ(rep.results.size(), exact.size());
    EXPECT_EQ(rep.samples, so.samples);
    for (size_t i = 0; i < exact.size(); ++i) {
      const auto& r = rep.results[i];
      EXPECT_LE(r.lower, r.p);
      EXPECT_GE(r.upper, r.p);
      // a 95% interval misses now and then; five standard errors never should
      double se = std::sqrt(std::max(exact[i].p * (1 - exact[i].p), 1e-4) / double(rep.accepted));
      EXPECT_NEAR(r.p, exact[i].p, 5 * se + 1e-9) << src;
      ++checked;
      if (exact[i].p < r.lower - 1e-12 || exact[i].p > r.upper + 1e-12) ++outside;
    }
  }
  ASSERT_GT(checked, 20);
  EXPECT_LE(double(outside) / checked, 0.15) << outside << " of " << checked << " intervals miss";
}

TEST(ProbLogApprox, SamplingIsDeterministicBySeedAndReportsImpossibleEvidence) {
  std::string src = "0.3::a. 0.6::b. c :- a. c :- b.\nquery(c).\n";
  strata::prob::SampleOptions so;
  so.samples = 5000;
  so.seed = 42;
  auto r1 = ProbLog::from_string(src, "t.pl").sample(so);
  auto r2 = ProbLog::from_string(src, "t.pl").sample(so);
  EXPECT_EQ(r1.results[0].p, r2.results[0].p);
  so.seed = 43;
  auto r3 = ProbLog::from_string(src, "t.pl").sample(so);
  EXPECT_NE(r1.results[0].p, r3.results[0].p);
  EXPECT_THROW(ProbLog::from_string("0.5::a. b :- a.\nevidence(b). evidence(a,false).\nquery(b).\n", "t.pl").sample(so),
               ProbLogError);
}

TEST(ProbLogApprox, CircuitAsGraphviz) {
  std::string dot = ProbLog::from_string("0.3::a. 0.6::b. c :- a, b.\nquery(c).\n", "t.pl").circuit_dot();
  EXPECT_NE(dot.find("digraph"), std::string::npos);
  EXPECT_NE(dot.find("\"a\""), std::string::npos);
  EXPECT_NE(dot.find("\"b\""), std::string::npos);
}

TEST(ProbLog, LogProbabilitiesDoNotUnderflow) {
  // 400 independent facts of probability 0.1 in one conjunction: P = 1e-400 underflows a double.
  std::ostringstream src;
  for (int i = 0; i < 400; ++i) src << "0.1::f" << i << ".\n";
  src << "all :- ";
  for (int i = 0; i < 400; ++i) src << (i ? ", " : "") << "f" << i;
  src << ".\nquery(all).\n";
  auto r = ProbLog::from_string(src.str(), "long.pl").evaluate();
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].p, 0.0);
  EXPECT_NEAR(r[0].log_p, 400 * std::log(0.1), 1e-6);
  auto a = ProbLog::from_string("0.3::a. 0.2::b. c :- a. c :- b.\nquery(c).\n", "t.pl").evaluate();
  EXPECT_NEAR(a[0].log_p, std::log(0.44), 1e-12);
}

TEST(ProbLog, GradientsMatchFiniteDifferences) {
  // facts, an annotated disjunction, a cycle and evidence
  std::string src =
      "0.3::a. 0.6::b. 0.5::m(x); 0.2::m(y); 0.1::m(z).\n"
      "0.7::e(1,2). 0.4::e(2,1). 0.5::e(2,3).\n"
      "r(X,Y) :- e(X,Y). r(X,Y) :- e(X,Z), r(Z,Y).\n"
      "q :- a, m(x). q :- b, m(y), r(1,3). q :- m(z), \\+ a.\n"
      "evidence(ev). ev :- b. ev :- m(y).\nquery(q).\n";
  ProbLog pl = ProbLog::from_string(src, "t.pl");
  auto grads = pl.gradient(0);
  ASSERT_FALSE(grads.empty());
  for (const auto& gr : grads) {
    const double h = 1e-6;
    ProbLog up = ProbLog::from_string(src, "t.pl"), down = ProbLog::from_string(src, "t.pl");
    up.set_probability(gr.atom, gr.p + h);
    down.set_probability(gr.atom, gr.p - h);
    double fd = (up.evaluate()[0].p - down.evaluate()[0].p) / (2 * h);
    EXPECT_NEAR(gr.d, fd, 1e-6) << gr.atom;
  }
  for (size_t i = 1; i < grads.size(); ++i) EXPECT_GE(std::fabs(grads[i - 1].d), std::fabs(grads[i].d));
}

TEST(ProbLog, FindallOverProbabilisticGoalsIsPerWorld) {
  auto r = run("0.3::a(1). 0.4::a(2).\np(1) :- a(1). p(2) :- a(1). p(3) :- a(2).\n"
               "f(L) :- findall(q(A), p(A), L).\nquery(f(L)).\n");
  ASSERT_EQ(r.size(), 4u);  // lists that hold in no world are not answers
  EXPECT_NEAR(r["f([q(1),q(2),q(3)])"], 0.12, 1e-12);
  EXPECT_NEAR(r["f([q(1),q(2)])"], 0.18, 1e-12);
  EXPECT_NEAR(r["f([q(3)])"], 0.28, 1e-12);
  EXPECT_NEAR(r["f([])"], 0.42, 1e-12);
  // :- unknown(fail) makes an undefined predicate fail; call/N adds arguments
  auto u = run(":- unknown(fail).\n0.3::p(1). 0.4::p(2).\nq :- call(p, X), X > 1.\nquery(undefined). query(q).\n");
  EXPECT_EQ(u["undefined"], 0.0);
  EXPECT_NEAR(u["q"], 0.4, 1e-12);
}

TEST(ProbLog, NewWeightsForADisjunctionCompiledWithConstants) {
  // 0.4 is all the mass left after 0.6: b's variable compiles as a constant, so new weights for
  // the disjunction must recompile rather than re-evaluate
  ProbLog pl = ProbLog::from_string("0.6::a; 0.4::b.\nc :- b.\nquery(c). query(a).\n", "t.pl");
  EXPECT_NEAR(pl.evaluate()[0].p, 0.4, 1e-12);
  pl.set_probability("b", 0.2);
  auto r = pl.evaluate();
  EXPECT_NEAR(r[0].p, 0.2, 1e-12);
  EXPECT_NEAR(r[1].p, 0.6, 1e-12);
  pl.set_probability("a", 0.3);
  r = pl.evaluate();
  EXPECT_NEAR(r[0].p, 0.2, 1e-12);
  EXPECT_NEAR(r[1].p, 0.3, 1e-12);
  auto g = pl.gradient(0);  // dP(c)/dp(b) = 1
  bool seen = false;
  for (const auto& x : g)
    if (x.atom == "b") {
      seen = true;
      EXPECT_NEAR(x.d, 1.0, 1e-9);
    }
  EXPECT_TRUE(seen);
}
