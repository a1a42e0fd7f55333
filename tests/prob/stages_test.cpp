// prob's stages on their own (ground, compile, weigh, count) and their agreement with the
// ProbLog class that composes them.
#include <gtest/gtest.h>

#include <cmath>

#include "strata/prob/compile.hpp"
#include "strata/prob/ground.hpp"
#include "strata/prob/lineage.hpp"
#include "strata/prob/problog.hpp"
#include "strata/prob/weigh.hpp"
#include "strata/prob/wmc.hpp"

using namespace strata::prob;
using strata::logic::CategoricalGroup;
using strata::logic::WeightedAtom;

namespace {

// The lineage probability of `goal` under `program` with the frame's weighted atoms and groups.
double lineage_probability(const std::string& program, const std::string& goal, const std::vector<WeightedAtom>& atoms,
                           const std::vector<CategoricalGroup>& groups = {}) {
  LineageGrounder lg(program, "rules.pl", {});
  lg.begin_frame();
  WeightedTerms w = WeightedTerms::read(atoms, groups);
  for (const auto& a : w.atoms)
    if (a.p > 0) lg.add_fact(a.term);
  for (const auto& g : w.groups)
    for (const auto& h : g.heads)
      if (h.p > 0) lg.add_fact(h.term, g.condition);
  std::vector<GroundProgram::Choice> choices = lg.add_choices(w);
  BddManager m(0);
  std::vector<Bdd> choice = encode_choices(choices, m).choice;
  Bdd f = m.bdd_false();
  lg.proofs("", goal, "Q", [&](const strata::logic::Engine::Query&, const Proof& p) { f |= proof_bdd(p, choice, m); });
  return WmcCircuit(f).evaluate(sequential_weights(choices, choice_probabilities(choices, atoms, groups)))[0];
}

// The ProbLog class's probability of the same query, the atoms added as probabilistic facts.
double problog_probability(const std::string& program, const std::string& goal, const std::vector<WeightedAtom>& atoms,
                           const std::vector<CategoricalGroup>& groups = {}) {
  ProbLog pl = ProbLog::from_string(program + "\nquery(" + goal + ").\n", "rules.pl");
  pl.add_weighted(atoms, groups);
  auto r = pl.evaluate();
  EXPECT_EQ(r.size(), 1u);
  return r.empty() ? -1 : r[0].p;
}

}  // namespace

TEST(Stages, LibraryDocExample) {  // docs/library.md, "The stages on their own"
  LineageGrounder lg("site_ok(S) :- block(B), on(B, S).", "rules.pl", {});
  lg.begin_frame();
  WeightedTerms w = WeightedTerms::read({{"block(b1)", 0.9}, {"on(b1,s1)", 0.5}});
  for (const auto& a : w.atoms) lg.add_fact(a.term);
  std::vector<GroundProgram::Choice> choices = lg.add_choices(w);
  BddManager m(0);
  std::vector<Bdd> choice = encode_choices(choices, m).choice;
  Bdd f = m.bdd_false();
  lg.proofs("", "site_ok(s1)", "Q", [&](const auto&, const Proof& p) { f |= proof_bdd(p, choice, m); });
  auto weights = sequential_weights(choices, choice_probabilities(choices, {{"block(b1)", 0.9}, {"on(b1,s1)", 0.5}}, {}));
  EXPECT_NEAR(WmcCircuit(f).evaluate(weights)[0], 0.45, 1e-12);
  EXPECT_EQ(lg.proof_count(), 1u);
}

TEST(Stages, LineageAgreesWithTheTabledGrounder) {
  // Reachability on a cyclic graph (a positive cycle: tabled), negation of a ground goal, and an
  // annotated disjunction with a condition: the lineage grounder and ProbLog give one answer.
  const std::string graph =
      "path(X, Y) :- edge(X, Y).\npath(X, Y) :- edge(X, Z), path(Z, Y).\n"
      "safe(X) :- node(X), \\+ blocked(X).\n"
      "good(X) :- safe(X), path(X, d).\n";
  std::vector<WeightedAtom> atoms = {{"edge(a,b)", 0.6}, {"edge(b,c)", 0.7}, {"edge(c,a)", 0.5}, {"edge(c,d)", 0.4},
                                     {"edge(b,d)", 0.2}, {"node(a)", 1.0},   {"blocked(a)", 0.3}};
  for (const char* q : {"path(a,d)", "path(c,c)", "good(a)"})
    EXPECT_NEAR(lineage_probability(graph, q, atoms), problog_probability(graph, q, atoms), 1e-12) << q;
  // A categorical group: colour(b1) is red 0.5, green 0.3 (else none), chosen when block(b1).
  const std::string colour = "warm(B) :- colour(B, red).\nwarm(B) :- colour(B, green), lit(B).\n";
  std::vector<WeightedAtom> blocks = {{"block(b1)", 0.8}, {"lit(b1)", 0.5}};
  std::vector<CategoricalGroup> groups = {{"colour(b1)", {{"colour(b1,red)", 0.5}, {"colour(b1,green)", 0.3}}, "block(b1)"}};
  const double expected = 0.8 * (0.5 + 0.3 * 0.5);
  EXPECT_NEAR(lineage_probability(colour, "warm(b1)", blocks, groups), expected, 1e-12);
  EXPECT_NEAR(problog_probability(colour, "warm(b1)", blocks, groups), expected, 1e-12);
}

TEST(Stages, ChoicesKeepTheirOrigin) {
  ProbLog pl = ProbLog::from_string("0.5::own.\nq :- own, a.\nq :- m(x, blue).\nquery(q).\n", "p.pl");
  std::vector<WeightedAtom> atoms = {{"a", 0.4}};
  std::vector<CategoricalGroup> groups = {{"m(x)", {{"m(x,red)", 0.2}, {"m(x,blue)", 0.7}}, ""}};
  pl.add_weighted(atoms, groups);
  const GroundProgram& g = pl.ground();
  int own = 0, weighted = 0, group = 0;
  for (const auto& c : g.choices) {
    if (c.origin.kind == ChoiceOrigin::Kind::program) ++own;
    if (c.origin.kind == ChoiceOrigin::Kind::weighted) {
      ++weighted;
      EXPECT_EQ(c.origin.index, 0u);
      EXPECT_EQ(c.atom, "a");
    }
    if (c.origin.kind == ChoiceOrigin::Kind::group) {
      ++group;
      EXPECT_EQ(c.origin.index, 0u);
    }
  }
  EXPECT_EQ(own, 1);
  EXPECT_EQ(weighted, 1);
  EXPECT_EQ(group, 2);  // both heads of the disjunction
  EXPECT_NE(g.to_string().find("(weighted atom 0)"), std::string::npos) << g.to_string();
  EXPECT_NE(g.to_string().find("(group 0)"), std::string::npos) << g.to_string();
  // A new frame is new weights: the atom's and the head's probabilities come by origin, the
  // program's own choice keeps its 0.5.
  atoms[0].p = 0.9;
  groups[0].atoms[1].p = 0.1;
  std::vector<double> p = choice_probabilities(g.choices, atoms, groups);
  for (size_t i = 0; i < g.choices.size(); ++i) {
    const auto& c = g.choices[i];
    const double want = c.origin.kind == ChoiceOrigin::Kind::program    ? 0.5
                        : c.origin.kind == ChoiceOrigin::Kind::weighted ? 0.9
                        : c.head == 0                                   ? 0.2
                                                                        : 0.1;
    EXPECT_DOUBLE_EQ(p[i], want) << c.atom;
  }
  // compile + weigh + count agrees with evaluate() for the new probabilities.
  BddManager m(0);
  CompiledProgram cp = compile(g, m);
  const double counted = WmcCircuit(cp.atom[g.queries[0]]).evaluate(sequential_weights(g.choices, p))[0];
  const double expected = 1 - (1 - 0.5 * 0.9) * (1 - 0.1);
  EXPECT_NEAR(counted, expected, 1e-12);
  ProbLog again = ProbLog::from_string("0.5::own.\nq :- own, a.\nq :- m(x, blue).\nquery(q).\n", "p.pl");
  again.add_weighted(atoms, groups);
  EXPECT_NEAR(again.evaluate()[0].p, expected, 1e-12);
  // A probability outside [0,1] is refused, naming the atom.
  atoms[0].p = 1.5;
  try {
    choice_probabilities(g.choices, atoms, groups);
    FAIL() << "expected ProbLogError";
  } catch (const ProbLogError& e) {
    EXPECT_NE(std::string(e.what()).find("outside [0,1] for a"), std::string::npos) << e.what();
  }
  // An origin the frame does not have (a shorter hand-over) is refused too.
  EXPECT_THROW(choice_probabilities(g.choices, {}, groups), ProbLogError);
}

TEST(Stages, SequentialEncoding) {
  std::vector<GroundProgram::Choice> ad = {{"g", 0, 0.5, "x", {}}, {"g", 1, 0.3, "y", {}}, {"h", 0, 0.25, "z", {}}};
  std::vector<double> q = sequential_q(ad, choice_probabilities(ad));
  ASSERT_EQ(q.size(), 3u);
  EXPECT_DOUBLE_EQ(q[0], 0.5);
  EXPECT_NEAR(q[1], 0.6, 1e-15);  // 0.3 / (1 - 0.5)
  EXPECT_DOUBLE_EQ(q[2], 0.25);   // a new disjunction starts afresh
  BddManager m(0);
  ChoiceEncoding e = encode_choices(ad, m);
  auto w = sequential_weights(ad, choice_probabilities(ad));
  EXPECT_NEAR(WmcCircuit(e.choice[1]).evaluate(w)[0], 0.3, 1e-15);                // head y
  EXPECT_NEAR(WmcCircuit(e.choice[0] & e.choice[1]).evaluate(w)[0], 0.0, 1e-15);  // heads exclude
}

TEST(Stages, SequentialChainRuleMatchesFiniteDifferences) {
  // an annotated disjunction of three heads and a fact; P = sum_j c_j q_j (linear in the q's)
  std::vector<GroundProgram::Choice> ch = {
      {"g", 0, 0.5, "x", {}}, {"g", 1, 0.2, "y", {}}, {"g", 2, 0.1, "z", {}}, {"h", 0, 0.4, "w", {}}};
  const std::vector<double> c = {0.7, -1.3, 2.1, 0.9};
  auto value = [&](const std::vector<double>& p) {
    std::vector<double> q = sequential_q(ch, p);
    double v = 0;
    for (size_t j = 0; j < q.size(); ++j) v += c[j] * q[j];
    return v;
  };
  const std::vector<double> p = {0.5, 0.2, 0.1, 0.4};
  const std::vector<double> d = sequential_chain_rule(ch, p, c);  // dP/dq_j = c_j
  ASSERT_EQ(d.size(), 4u);
  for (size_t i = 0; i < p.size(); ++i) {
    std::vector<double> up = p, down = p;
    up[i] += 1e-6;
    down[i] -= 1e-6;
    EXPECT_NEAR(d[i], (value(up) - value(down)) / 2e-6, 1e-6) << i;
  }
}

TEST(Stages, HandOverIsReadOnceAsTerms) {
  WeightedTerms w = WeightedTerms::read({{"material( b1 , 'stone' )", 0.7}}, {{"c", {{"c(b1,red)", 0.4}}, "block(b1)"}});
  ASSERT_EQ(w.atoms.size(), 1u);
  EXPECT_EQ(w.atoms[0].text, "material(b1,stone)");
  EXPECT_DOUBLE_EQ(w.atoms[0].p, 0.7);
  ASSERT_EQ(w.groups.size(), 1u);
  ASSERT_TRUE(w.groups[0].condition.has_value());
  EXPECT_TRUE(w.groups[0].condition->is_compound("block", 1));
  try {
    WeightedTerms::read({{"block(b1", 0.5}});
    FAIL() << "expected ProbLogError";
  } catch (const ProbLogError& e) {
    EXPECT_NE(std::string(e.what()).find("weighted atom block(b1"), std::string::npos) << e.what();
  }
  try {
    WeightedTerms::read({{"42", 0.5}});
    FAIL() << "expected ProbLogError";
  } catch (const ProbLogError& e) {
    EXPECT_NE(std::string(e.what()).find("is not an atom"), std::string::npos) << e.what();
  }
}

TEST(Stages, LineageSaysWhatItDoesNotTake) {
  EXPECT_EQ(LineageGrounder("p :- q.", "a.pl", {}).unsupported(), "");
  LineageGrounder prob_clauses("0.5::p.", "a.pl", {});
  EXPECT_NE(prob_clauses.unsupported(), "");
  prob_clauses.begin_frame();
  EXPECT_THROW(prob_clauses.add_choices(WeightedTerms::read({})), LineageUnsupported);
  LineageGrounder ite("p(X) :- ( q(X) -> true ; r(X) ).", "a.pl", {});
  ite.begin_frame();
  WeightedTerms w = WeightedTerms::read({{"q(1)", 0.5}});
  for (const auto& a : w.atoms) ite.add_fact(a.term);
  ite.add_choices(w);
  EXPECT_THROW(ite.proofs("", "p(1)", "Q", [](const auto&, const Proof&) {}), LineageUnsupported);
  // A new frame forgets the previous one's facts (unknown predicates fail, as in the planner).
  strata::logic::EngineOptions eo;
  eo.unknown_fails = true;
  LineageGrounder lg("ok :- f.", "a.pl", eo);
  lg.begin_frame();
  WeightedTerms wf = WeightedTerms::read({{"f", 0.5}});
  lg.add_fact(wf.atoms[0].term);
  lg.add_choices(wf);
  int n = 0;
  lg.proofs("", "ok", "Q", [&](const auto&, const Proof&) { ++n; });
  EXPECT_EQ(n, 1);
  lg.begin_frame();
  lg.add_choices(WeightedTerms::read({}));
  n = 0;
  lg.proofs("", "ok", "Q", [&](const auto&, const Proof&) { ++n; });
  EXPECT_EQ(n, 0);
}
