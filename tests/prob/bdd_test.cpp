// Tests of strata's knowledge compiler: formulas, BDDs, weighted model counting.
#include <gtest/gtest.h>
#include <pthread.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>
#include <random>
#include <thread>

#include "strata/prob/bdd.hpp"
#include "strata/prob/formula.hpp"
#include "strata/prob/semiring.hpp"
#include "strata/prob/wmc.hpp"

using namespace strata::prob;

namespace {

// Model counting: every literal weighs 1, so skipped variables weigh 2 (exercises smoothing).
struct CountSemiring {
  using value_type = double;
  double zero() const { return 0; }
  double one() const { return 1; }
  double plus(double a, double b) const { return a + b; }
  double times(double a, double b) const { return a * b; }
  bool is_zero(double a) const { return a == 0; }
  bool is_one(double a) const { return a == 1; }
};
static_assert(Semiring<CountSemiring>);
static_assert(!SelectiveSemiring<CountSemiring>);
static_assert(SelectiveSemiring<MaxProductSemiring>);
static_assert(DivisibleSemiring<LogProbabilitySemiring>);

// Truth tables over U <= 16 variables as bitsets (bit a = assignment a, var v = bit v of a).
using TT = std::vector<uint64_t>;

size_t words(unsigned U) { return U <= 6 ? 1 : size_t{1} << (U - 6); }
uint64_t tail_mask(unsigned U) { return U >= 6 ? ~0ull : ((1ull << (1u << U)) - 1); }

TT var_tt(unsigned U, Var v) {
  static constexpr uint64_t low[6] = {0xAAAAAAAAAAAAAAAAull, 0xCCCCCCCCCCCCCCCCull, 0xF0F0F0F0F0F0F0F0ull,
                                      0xFF00FF00FF00FF00ull, 0xFFFF0000FFFF0000ull, 0xFFFFFFFF00000000ull};
  TT t(words(U));
  for (size_t w = 0; w < t.size(); ++w) t[w] = v < 6 ? low[v] : (((w >> (v - 6)) & 1) ? ~0ull : 0);
  t.back() &= tail_mask(U);
  return t;
}

TT formula_tt(const Formula& f, Formula::Node root, unsigned U) {
  std::vector<TT> val(root + 1);
  for (Formula::Node n = 0; n <= root; ++n) {
    TT t(words(U), 0);
    switch (f.kind(n)) {
      case Formula::Kind::False: break;
      case Formula::Kind::True: std::fill(t.begin(), t.end(), ~0ull); break;
      case Formula::Kind::Var: t = var_tt(U, f.var_of(n)); break;
      case Formula::Kind::Not:
        for (size_t w = 0; w < t.size(); ++w) t[w] = ~val[f.children(n)[0]][w];
        break;
      case Formula::Kind::And:
        std::fill(t.begin(), t.end(), ~0ull);
        for (auto c : f.children(n))
          for (size_t w = 0; w < t.size(); ++w) t[w] &= val[c][w];
        break;
      case Formula::Kind::Or:
        for (auto c : f.children(n))
          for (size_t w = 0; w < t.size(); ++w) t[w] |= val[c][w];
        break;
    }
    t.back() &= tail_mask(U);
    val[n] = std::move(t);
  }
  return val[root];
}

bool bit(const TT& t, size_t a) { return (t[a >> 6] >> (a & 63)) & 1; }

std::vector<bool> assignment_of(size_t a, unsigned U) {
  std::vector<bool> x(U);
  for (unsigned v = 0; v < U; ++v) x[v] = (a >> v) & 1;
  return x;
}

// Weight of every assignment of U variables.
std::vector<double> assignment_weights(const std::vector<double>& pos, const std::vector<double>& neg, unsigned U) {
  std::vector<double> W{1.0};
  for (unsigned v = 0; v < U; ++v) {
    const size_t n = W.size();
    W.resize(2 * n);
    for (size_t a = 0; a < n; ++a) {
      W[a + n] = W[a] * pos[v];
      W[a] *= neg[v];
    }
  }
  return W;
}

double brute_wmc(const TT& t, const std::vector<double>& W) {
  double s = 0;
  for (size_t a = 0; a < W.size(); ++a)
    if (bit(t, a)) s += W[a];
  return s;
}

double brute_abs(const std::vector<double>& W) {
  double s = 0;
  for (double x : W) s += std::fabs(x);
  return s;
}

Formula::Node random_formula(Formula& f, uint32_t nvars, std::mt19937_64& rng, int gates) {
  std::vector<Formula::Node> pool;
  for (Var v = 0; v < nvars; ++v) pool.push_back(f.var(v));
  auto pick = [&]() {
    const size_t recent = std::min<size_t>(pool.size(), 6);
    const size_t i = (rng() & 1) ? pool.size() - 1 - rng() % recent : rng() % pool.size();
    const Formula::Node n = pool[i];
    return rng() % 3 == 0 ? f.negate(n) : n;
  };
  for (int g = 0; g < gates; ++g) {
    const unsigned k = static_cast<unsigned>(rng() % 20);
    Formula::Node n;
    if (k < 2) {
      n = f.negate(pick());
    } else if (k < 16) {
      std::vector<Formula::Node> xs;
      const unsigned arity = 2 + static_cast<unsigned>(rng() % 3);
      for (unsigned i = 0; i < arity; ++i) xs.push_back(pick());
      n = k < 9 ? f.conj(xs) : f.disj(xs);
    } else if (k < 18) {
      n = f.exclusive_or(pick(), pick());
    } else {
      n = f.ite(pick(), pick(), pick());
    }
    pool.push_back(n);
  }
  return pool.back();
}

std::vector<double> random_probs(unsigned n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> d(0.05, 0.95);
  std::vector<double> p(n);
  for (auto& x : p) x = d(rng);
  return p;
}

std::vector<Var> random_permutation(uint32_t n, std::mt19937_64& rng) {
  std::vector<Var> o(n);
  std::iota(o.begin(), o.end(), 0u);
  std::shuffle(o.begin(), o.end(), rng);
  return o;
}

bool is_permutation_of(const std::vector<Var>& o, uint32_t n) {
  std::vector<Var> s = o;
  std::sort(s.begin(), s.end());
  for (uint32_t i = 0; i < s.size(); ++i)
    if (s[i] != i) return false;
  return s.size() == n;
}

// Canonical BDD from a truth table over `nvars` variables: the disjunction of its minterms.
Bdd bdd_from_tt(BddManager& m, const TT& t, unsigned U, unsigned nvars) {
  std::vector<Bdd> terms;
  for (size_t a = 0; a < (size_t{1} << U); ++a) {
    if (!bit(t, a) || (a >> nvars) != 0) continue;
    std::vector<Lit> lits;
    for (unsigned v = 0; v < nvars; ++v) lits.push_back(Lit{v, ((a >> v) & 1) != 0});
    terms.push_back(m.cube(lits));
  }
  return m.disj(terms);
}

bool near(double a, double b, double scale, double rel = 1e-9) {
  if (std::isinf(a) || std::isinf(b)) return a == b;
  return std::fabs(a - b) <= rel * std::max({1.0, std::fabs(scale), std::fabs(b)});
}

// Queens on an n x n board: exactly one per row, at most one per column and diagonal.
Bdd queens(BddManager& m, int n) {
  auto x = [n](int r, int c) { return static_cast<Var>(r * n + c); };
  std::vector<Bdd> cs;
  for (int r = 0; r < n; ++r) {
    std::vector<Var> row;
    for (int c = 0; c < n; ++c) row.push_back(x(r, c));
    cs.push_back(m.exactly_one(row));
  }
  for (int c = 0; c < n; ++c) {
    std::vector<Var> col;
    for (int r = 0; r < n; ++r) col.push_back(x(r, c));
    cs.push_back(m.at_most_one(col));
  }
  for (int d = -(n - 1); d <= n - 1; ++d) {
    std::vector<Var> a, b;
    for (int r = 0; r < n; ++r) {
      if (r + d >= 0 && r + d < n) a.push_back(x(r, r + d));
      if (n - 1 - r + d >= 0 && n - 1 - r + d < n) b.push_back(x(r, n - 1 - r + d));
    }
    cs.push_back(m.at_most_one(a));
    cs.push_back(m.at_most_one(b));
  }
  Bdd all = m.bdd_true();
  for (const Bdd& c : cs) all &= c;  // row by row: small intermediates, large enough to be hard
  return all;
}

// Runs fn on a thread with a small stack (to prove nothing recurses on BDD depth).
void run_on_small_stack(size_t bytes, const std::function<void()>& fn) {
  struct Ctx {
    const std::function<void()>* fn;
    std::string error;
  } ctx{&fn, {}};
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  pthread_attr_setstacksize(&attr, bytes);
  pthread_t th;
  auto body = [](void* p) -> void* {
    auto* c = static_cast<Ctx*>(p);
    try {
      (*c->fn)();
    } catch (const std::exception& e) {
      c->error = e.what();
    }
    return nullptr;
  };
  ASSERT_EQ(pthread_create(&th, &attr, body, &ctx), 0);
  pthread_join(th, nullptr);
  pthread_attr_destroy(&attr);
  EXPECT_EQ(ctx.error, "");
}

}  // namespace

// --- basics -----------------------------------------------------------------------------------

TEST(Bdd, HeaderExample) {
  Formula f;  // 0.3::a. 0.6::b. q :- a. q :- b.
  Formula::Node q = f.disj({f.var(0), f.var(1)});
  BddManager mgr(f.num_vars(), BddOptions{.order = variable_order(f, {q}, OrderHeuristic::Force)});
  Bdd bdd = mgr.build(f, q);
  WmcCircuit circuit(bdd);
  double p = circuit.evaluate(probability_weights({0.3, 0.6}))[0];
  double p2 = circuit.evaluate(probability_weights({0.5, 0.5}))[0];
  EXPECT_NEAR(p, 0.72, 1e-15);
  EXPECT_NEAR(p2, 0.75, 1e-15);

  Formula g;
  auto a = g.var(0), b = g.var(1);
  auto r = g.disj({g.conj({a, b}), g.negate(a)});
  EXPECT_FALSE(g.evaluate(r, {true, false}));
  EXPECT_EQ(g.to_string(r), "(x0 & x1) | ~x0\n");
}

TEST(Bdd, Constants) {
  BddManager m(2);
  const Bdd t = m.bdd_true(), f = m.bdd_false();
  EXPECT_TRUE(t.is_true());
  EXPECT_TRUE(f.is_false());
  EXPECT_TRUE(t.is_constant() && f.is_constant());
  EXPECT_EQ(~t, f);
  EXPECT_EQ(t & f, f);
  EXPECT_EQ(t | f, t);
  EXPECT_EQ(t ^ t, f);
  EXPECT_EQ(m.constant(true), t);
  EXPECT_EQ(t.node_count(), 1u);
  EXPECT_TRUE(t.eval({}));
  EXPECT_FALSE(f.eval({}));
  EXPECT_THROW(t.var(), std::logic_error);
  EXPECT_THROW(t.high(), std::logic_error);
  Bdd null;
  EXPECT_TRUE(null.is_null());
  EXPECT_FALSE(null.is_true());
  EXPECT_EQ(m.verify(), "");
}

TEST(Bdd, VariablesAndCofactors) {
  BddManager m(3, BddOptions{.order = {2, 0, 1}});
  EXPECT_EQ(m.level_of(2), 0u);
  EXPECT_EQ(m.var_at_level(1), 0u);
  const Bdd x0 = m.var(0), x1 = m.var(1), x2 = m.var(2);
  const Bdd f = (x0 & x1) | ~x2;
  EXPECT_EQ(f.var(), 2u);  // top of the order
  EXPECT_EQ(f.high(), x0 & x1);
  EXPECT_TRUE(f.low().is_true());
  EXPECT_EQ((~f).high(), ~(x0 & x1));
  EXPECT_EQ(f.support(), (std::vector<Var>{2, 0, 1}));
  EXPECT_EQ(f.node_count(), 4u);
  for (unsigned a = 0; a < 8; ++a) {
    const auto x = assignment_of(a, 3);
    EXPECT_EQ(f.eval(x), (x[0] && x[1]) || !x[2]);
  }
  EXPECT_EQ(m.new_var(), 3u);
  EXPECT_EQ(m.level_of(3), 3u);
  EXPECT_THROW(m.var(4), std::out_of_range);
  EXPECT_EQ(m.verify(), "");
}

TEST(Bdd, CanonicityOfIdentities) {
  BddManager m(4);
  const Bdd a = m.var(0), b = m.var(1), c = m.var(2), d = m.var(3);
  EXPECT_EQ(~(a & b), ~a | ~b);                          // De Morgan
  EXPECT_EQ(a & (b | c), (a & b) | (a & c));             // distributivity
  EXPECT_EQ(a | (a & b), a);                             // absorption
  EXPECT_EQ((a ^ b) ^ c, a ^ (b ^ c));                   // associativity
  EXPECT_EQ(a ^ b, (a & ~b) | (~a & b));
  EXPECT_EQ(~~a, a);
  EXPECT_TRUE((a & ~a).is_false());
  EXPECT_TRUE((a | ~a).is_true());
  EXPECT_EQ(m.ite(a, b, c), (a & b) | (~a & c));
  EXPECT_EQ(m.ite(a, b, ~b), ~(a ^ b));
  EXPECT_EQ(m.ite(~a, c, d), m.ite(a, d, c));
  EXPECT_EQ(m.ite(a, ~c, ~d), ~m.ite(a, c, d));
  EXPECT_EQ(m.ite(a, m.bdd_true(), d), a | d);
  EXPECT_EQ(m.ite(a, a, d), a | d);
  EXPECT_EQ(m.ite(a, d, a), a & d);
  EXPECT_EQ(~a ^ ~b, a ^ b);
  // Same function built in different orders of operations -> the same node.
  const Bdd f1 = ((a & b) | (c & d)) & ~(a & c);
  const Bdd f2 = (~a | ~c) & ((c & d) | (b & a));
  EXPECT_EQ(f1, f2);
  EXPECT_EQ(f1.id(), f2.id());
  EXPECT_EQ(m.verify(), "");
}

TEST(Bdd, IteMatchesDefinitionOnRandomFunctions) {
  std::mt19937_64 rng(7);
  for (int round = 0; round < 50; ++round) {
    Formula f;
    const auto r1 = random_formula(f, 6, rng, 8), r2 = random_formula(f, 6, rng, 8), r3 = random_formula(f, 6, rng, 8);
    BddManager m(6, BddOptions{.order = random_permutation(6, rng)});
    const auto bs = m.build(f, std::vector<Formula::Node>{r1, r2, r3});
    EXPECT_EQ(m.ite(bs[0], bs[1], bs[2]), (bs[0] & bs[1]) | (~bs[0] & bs[2]));
    EXPECT_EQ(m.ite(~bs[0], bs[2], ~bs[1]), (~bs[0] & bs[2]) | (bs[0] & ~bs[1]));
    EXPECT_EQ(bs[0] ^ bs[1], m.ite(bs[0], ~bs[1], bs[1]));
    EXPECT_EQ(m.verify(), "");
  }
}

TEST(Bdd, RestrictAndQuantify) {
  std::mt19937_64 rng(11);
  for (int round = 0; round < 40; ++round) {
    Formula f;
    const unsigned n = 7;
    const auto root = random_formula(f, n, rng, 12);
    const TT t = formula_tt(f, root, n);
    BddManager m(n, BddOptions{.order = random_permutation(n, rng)});
    const Bdd b = m.build(f, root);
    const Var v = static_cast<Var>(rng() % n), u = static_cast<Var>((v + 1 + rng() % (n - 1)) % n);
    const Bdd b1 = b.restrict(v, true), b0 = b.restrict(v, false);
    const Bdd x = m.var(v);
    EXPECT_EQ(b, m.ite(x, b1, b0));  // Shannon expansion
    for (size_t a = 0; a < (size_t{1} << n); ++a) {
      auto asg = assignment_of(a, n);
      const bool val = asg[v];
      asg[v] = true;
      const bool t1 = bit(t, a | (size_t{1} << v));
      EXPECT_EQ(b1.eval(asg), t1);
      asg[v] = val;
    }
    const std::vector<Var> vs{v, u};
    const Bdd ex = m.exists(b, vs);
    EXPECT_EQ(ex, (b1 | b0).restrict(u, true) | (b1 | b0).restrict(u, false));
    EXPECT_EQ(m.forall(b, vs), (b1 & b0).restrict(u, true) & (b1 & b0).restrict(u, false));
    EXPECT_EQ(m.exists(b, std::vector<Var>{}), b);
    const std::vector<Lit> lits{Lit::neg(v), Lit::pos(u)};
    EXPECT_EQ(m.restrict(b, lits), b0.restrict(u, true));
    EXPECT_EQ(m.restrict(~b, lits), ~b0.restrict(u, true));
    const std::vector<Lit> bad{Lit::neg(v), Lit::pos(v)};
    EXPECT_THROW(m.restrict(b, bad), std::invalid_argument);
    EXPECT_EQ(m.verify(), "");
  }
}

TEST(Bdd, CubesClausesAndCardinality) {
  BddManager m(5);
  const std::vector<Lit> lits{Lit::pos(0), Lit::neg(3), Lit::pos(4)};
  const Bdd c = m.cube(lits), cl = m.clause(lits);
  EXPECT_EQ(c, m.var(0) & ~m.var(3) & m.var(4));
  EXPECT_EQ(cl, m.var(0) | ~m.var(3) | m.var(4));
  EXPECT_EQ(c.node_count(), 4u);
  const std::vector<Var> vars{4, 1, 2, 1};  // duplicates ignored
  const Bdd amo = m.at_most_one(vars), eo = m.exactly_one(vars);
  Formula f;
  const auto famo = f.at_most_one(vars), feo = f.exactly_one(vars);
  for (unsigned a = 0; a < 32; ++a) {
    const auto x = assignment_of(a, 5);
    const int k = x[1] + x[2] + x[4];
    EXPECT_EQ(amo.eval(x), k <= 1);
    EXPECT_EQ(eo.eval(x), k == 1);
    EXPECT_EQ(f.evaluate(famo, x), k <= 1);
    EXPECT_EQ(f.evaluate(feo, x), k == 1);
  }
  EXPECT_EQ(m.build(f, famo), amo);
  EXPECT_EQ(m.build(f, feo), eo);
  // Linear size for adjacent variables: 100-way exactly-one.
  BddManager big(100);
  std::vector<Var> all(100);
  std::iota(all.begin(), all.end(), 0u);
  EXPECT_LE(big.exactly_one(all).node_count(), 2u * 100 + 1);
  Formula g;
  EXPECT_LE(big.build(g, g.exactly_one(all)).node_count(), 2u * 100 + 1);
  EXPECT_TRUE(m.exactly_one(std::vector<Var>{}).is_false());
  EXPECT_TRUE(m.at_most_one(std::vector<Var>{}).is_true());
}

// --- formulas ----------------------------------------------------------------------------------

TEST(Bdd, FormulaConstructionAndSimplification) {
  Formula f;
  const auto a = f.var(0), b = f.var(1), c = f.var(2);
  EXPECT_EQ(f.num_vars(), 3u);
  EXPECT_EQ(f.conj({a, b}), f.conj({a, b}));            // hash-consed
  EXPECT_NE(f.conj({a, b}), f.conj({b, a}));            // child order is kept
  EXPECT_EQ(f.conj({a, Formula::kTrue, a}), a);         // neutral and duplicate children
  EXPECT_EQ(f.conj({a, Formula::kFalse}), Formula::kFalse);
  EXPECT_EQ(f.disj({a, Formula::kTrue}), Formula::kTrue);
  EXPECT_EQ(f.conj({a, f.negate(a)}), Formula::kFalse);  // complementary children
  EXPECT_EQ(f.disj({b, c, f.negate(b)}), Formula::kTrue);
  EXPECT_EQ(f.negate(f.negate(c)), c);
  EXPECT_EQ(f.negate(Formula::kTrue), Formula::kFalse);
  EXPECT_EQ(f.conj(std::vector<Formula::Node>{}), Formula::kTrue);
  EXPECT_EQ(f.disj(std::vector<Formula::Node>{}), Formula::kFalse);
  const auto g = f.conj({a, b, c});
  EXPECT_EQ(f.kind(g), Formula::Kind::And);
  EXPECT_EQ(std::vector<Formula::Node>(f.children(g).begin(), f.children(g).end()),
            (std::vector<Formula::Node>{a, b, c}));
  EXPECT_EQ(f.kind(a), Formula::Kind::Var);
  EXPECT_EQ(f.var_of(c), 2u);
  EXPECT_EQ(f.lit(Lit::neg(1)), f.negate(b));
  EXPECT_EQ(f.var(9), f.var(9));
  EXPECT_EQ(f.num_vars(), 10u);
  EXPECT_EQ(f.add_var(), 10u);
  EXPECT_THROW(f.conj({a, 100000}), std::out_of_range);
  // Derived connectives agree with their truth tables.
  const auto imp = f.implies(a, b), eq = f.iff(a, b), x = f.exclusive_or(a, b), it = f.ite(a, b, c);
  for (unsigned v = 0; v < 8; ++v) {
    const auto s = assignment_of(v, 3);
    EXPECT_EQ(f.evaluate(imp, s), !s[0] || s[1]);
    EXPECT_EQ(f.evaluate(eq, s), s[0] == s[1]);
    EXPECT_EQ(f.evaluate(x, s), s[0] != s[1]);
    EXPECT_EQ(f.evaluate(it, s), s[0] ? s[1] : s[2]);
  }
}

TEST(Bdd, FormulaDump) {
  Formula f;
  const auto a = f.var(0), b = f.var(1), c = f.var(2);
  const auto n = f.conj({a, b});
  const auto r = f.disj({n, f.conj({n, c})});
  EXPECT_EQ(f.to_string(r), "n5 = x0 & x1\nn5 | (n5 & x2)\n");
  const auto s = f.negate(f.disj({a, f.negate(c)}));
  EXPECT_EQ(f.to_string(s), "~(x0 | ~x2)\n");
  const std::vector<Formula::Node> roots{r, n, Formula::kFalse};
  EXPECT_EQ(f.to_string(roots), "n5 = x0 & x1\nroot0 = n5 | (n5 & x2)\nroot1 = n5\nroot2 = false\n");
  EXPECT_EQ(f.to_string(Formula::kTrue), "true\n");
}

TEST(Bdd, CnfInput) {
  // Pigeonhole 3 -> 2 (unsatisfiable) and a small satisfiable CNF, in DIMACS numbering.
  auto from_dimacs = [](std::vector<std::vector<int>> cs) {
    std::vector<std::vector<Lit>> out;
    for (auto& c : cs) {
      out.emplace_back();
      for (int k : c) out.back().push_back(Lit::from_dimacs(k));
    }
    return out;
  };
  Formula f;
  // p(i,j) = pigeon i in hole j: var 2*i + j + 1
  const auto php = f.cnf(from_dimacs({{1, 2}, {3, 4}, {5, 6}, {-1, -3}, {-1, -5}, {-3, -5}, {-2, -4}, {-2, -6}, {-4, -6}}));
  const auto sat = f.cnf(from_dimacs({{1, -2}, {2, 3}, {-1, -3, 4}}));
  BddManager m(f.num_vars());
  EXPECT_TRUE(m.build(f, php).is_false());
  const Bdd s = m.build(f, sat);
  const unsigned U = f.num_vars();
  const TT t = formula_tt(f, sat, U);
  double models = 0;
  for (size_t a = 0; a < (size_t{1} << U); ++a) models += bit(t, a);
  const LiteralWeights<CountSemiring> ones{std::vector<double>(U, 1), std::vector<double>(U, 1)};
  EXPECT_EQ(wmc(s, ones), models);
  EXPECT_EQ(Lit::from_dimacs(-3), Lit::neg(2));
}

// --- the differential test -------------------------------------------------------------------

TEST(Bdd, RandomDifferentialAgainstBruteForce) {
  std::mt19937_64 rng(20240611);
  const int kFormulas = 240;
  int checked_canonical = 0, gc_managers = 0;
  for (int round = 0; round < kFormulas; ++round) {
    const unsigned nvars = 1 + static_cast<unsigned>(rng() % 16);  // formula variables
    const unsigned U = std::min(16u, nvars + 2);                    // universe: up to two unused
    Formula f;
    const int gates = 2 + static_cast<int>(rng() % (3 * nvars + 4));
    const auto q = random_formula(f, nvars, rng, gates);
    const auto e = random_formula(f, nvars, rng, 2 + static_cast<int>(rng() % (2 * nvars + 2)));
    const TT tq = formula_tt(f, q, U), te = formula_tt(f, e, U);
    TT tqe(tq.size());
    for (size_t w = 0; w < tq.size(); ++w) tqe[w] = tq[w] & te[w];

    // Order: cycle through the heuristics and random permutations.
    std::vector<Var> order;
    const std::vector<Formula::Node> roots{q, e};
    switch (round % 4) {
      case 0: order = variable_order(f, roots, OrderHeuristic::Natural); break;
      case 1: order = variable_order(f, roots, OrderHeuristic::Dfs); break;
      case 2: order = variable_order(f, roots, OrderHeuristic::Force); break;
      default: order = random_permutation(f.num_vars(), rng); break;
    }
    ASSERT_TRUE(is_permutation_of(order, f.num_vars()));
    BddOptions opts{.order = order};
    if (round % 5 == 0) {
      opts.gc_threshold = 8;  // collections in the middle of operations
      ++gc_managers;
    }
    BddManager m(f.num_vars(), opts);
    const auto bs = m.build(f, roots);
    const Bdd& bq = bs[0];
    const Bdd& be = bs[1];
    ASSERT_EQ(m.verify(), "") << "round " << round;

    // Truth table.
    for (size_t a = 0; a < (size_t{1} << nvars); ++a) ASSERT_EQ(bq.eval(assignment_of(a, nvars)), bit(tq, a));

    // Canonicity: the same function built from its minterms is the same node.
    if (nvars <= 9) {
      EXPECT_EQ(bdd_from_tt(m, tq, U, nvars), bq) << "round " << round;
      ++checked_canonical;
    }

    // Probability and log-probability.
    const std::vector<double> p = random_probs(U, rng);
    const auto pw = probability_weights(p);
    const auto W = assignment_weights(pw.pos, pw.neg, U);
    const double P = brute_wmc(tq, W);
    const WmcCircuit c(bq);
    EXPECT_NEAR(c.evaluate(pw)[0], P, 1e-12) << "round " << round;
    const double lp = c.evaluate(log_probability_weights(p))[0];
    if (P == 0) EXPECT_EQ(lp, -INFINITY);
    else EXPECT_NEAR(lp, std::log(P), 1e-9);

    // Arbitrary literal weights (negative ones included), and AD-style neg = 1.
    std::uniform_real_distribution<double> wd(-1.0, 2.0);
    LiteralWeights<ProbabilitySemiring> gw{std::vector<double>(U), std::vector<double>(U)};
    for (unsigned v = 0; v < U; ++v) {
      gw.pos[v] = wd(rng);
      gw.neg[v] = (v % 3 == 0) ? 1.0 : wd(rng);
    }
    const auto GW = assignment_weights(gw.pos, gw.neg, U);
    EXPECT_TRUE(near(c.evaluate(gw)[0], brute_wmc(tq, GW), brute_abs(GW))) << "round " << round;

    // Model counting (every skipped variable doubles the count).
    const LiteralWeights<CountSemiring> ones{std::vector<double>(U, 1), std::vector<double>(U, 1)};
    double models = 0;
    for (size_t a = 0; a < (size_t{1} << U); ++a) models += bit(tq, a);
    EXPECT_EQ(c.evaluate(ones)[0], models);

    // MPE in max-product and max-log; ties: compare the value.
    double best = 0;
    for (size_t a = 0; a < W.size(); ++a)
      if (bit(tq, a)) best = std::max(best, W[a]);
    const auto mpe = c.mpe(LiteralWeights<MaxProductSemiring>::from_positive(p));
    EXPECT_EQ(mpe.satisfiable, P > 0);
    EXPECT_NEAR(mpe.value, best, 1e-12 * std::max(best, 1e-300));
    if (mpe.satisfiable) {
      ASSERT_EQ(mpe.assignment.size(), U);
      size_t a = 0;
      for (unsigned v = 0; v < U; ++v) a |= size_t{mpe.assignment[v]} << v;
      EXPECT_TRUE(bit(tq, a));
      EXPECT_NEAR(W[a], best, 1e-12 * best);
      const auto mpl = c.mpe(log_probability_weights<MaxLogSemiring>(p));
      EXPECT_NEAR(mpl.value, std::log(best), 1e-9);
    } else {
      EXPECT_TRUE(mpe.assignment.empty());
    }

    // Gradients: exact (multilinear brute force) and finite differences, probabilities and
    // arbitrary weights.
    const WmcGradient g = c.gradient(pw);
    EXPECT_NEAR(g.value, P, 1e-12);
    for (unsigned v = 0; v < U; ++v) {
      auto w1 = pw;
      w1.pos[v] = 1;
      w1.neg[v] = 0;
      const double dpos = brute_wmc(tq, assignment_weights(w1.pos, w1.neg, U));
      w1.pos[v] = 0;
      w1.neg[v] = 1;
      const double dneg = brute_wmc(tq, assignment_weights(w1.pos, w1.neg, U));
      EXPECT_NEAR(g.d_pos[v], dpos, 1e-10) << "round " << round << " var " << v;
      EXPECT_NEAR(g.d_neg[v], dneg, 1e-10) << "round " << round << " var " << v;
      const double h = 1e-6;
      auto pp = p, pm = p;
      pp[v] += h;
      pm[v] -= h;
      const double fd = (c.evaluate(probability_weights(pp))[0] - c.evaluate(probability_weights(pm))[0]) / (2 * h);
      EXPECT_NEAR(g.d_prob(v), fd, 1e-6) << "round " << round << " var " << v;
    }
    const WmcGradient gg = c.gradient(gw);
    for (unsigned v = 0; v < U; ++v) {
      auto w1 = gw;
      w1.pos[v] = 1;
      w1.neg[v] = 0;
      const auto W1 = assignment_weights(w1.pos, w1.neg, U);
      EXPECT_TRUE(near(gg.d_pos[v], brute_wmc(tq, W1), brute_abs(W1), 1e-8)) << "round " << round << " var " << v;
      w1.pos[v] = 0;
      w1.neg[v] = 1;
      const auto W0 = assignment_weights(w1.pos, w1.neg, U);
      EXPECT_TRUE(near(gg.d_neg[v], brute_wmc(tq, W0), brute_abs(W0), 1e-8)) << "round " << round << " var " << v;
    }

    // Conditional probability P(q | e).
    const double Pe = brute_wmc(te, W), Pqe = brute_wmc(tqe, W);
    if (Pe == 0) {
      EXPECT_THROW(conditional(bq, be, pw), std::domain_error);
    } else {
      EXPECT_NEAR(conditional(bq, be, pw), Pqe / Pe, 1e-9);
      EXPECT_TRUE(near(conditional(bq, be, log_probability_weights(p)), std::log(Pqe / Pe), 1.0));
      const WmcCircuit two({bq & be, be});
      const auto v = two.evaluate(pw);
      EXPECT_NEAR(v[0], Pqe, 1e-12);
      EXPECT_NEAR(v[1], Pe, 1e-12);
    }
    EXPECT_EQ(m.verify(), "") << "round " << round;
  }
  EXPECT_GE(checked_canonical, 100);
  EXPECT_GT(gc_managers, 0);
}

// --- WMC details -------------------------------------------------------------------------------

TEST(Bdd, WmcUniverseAndSmoothing) {
  BddManager m(3);
  const Bdd f = m.var(1);  // variables 0 and 2 are outside the support
  const WmcCircuit c(f);
  EXPECT_EQ(c.support(), std::vector<Var>{1});
  EXPECT_EQ(c.min_universe(), 2u);
  const LiteralWeights<ProbabilitySemiring> w({2.0, 3.0, 5.0}, {7.0, 11.0, 13.0});
  EXPECT_DOUBLE_EQ(c.evaluate(w)[0], (2.0 + 7.0) * 3.0 * (5.0 + 13.0));
  const LiteralWeights<ProbabilitySemiring> w2({2.0, 3.0}, {7.0, 11.0});
  EXPECT_DOUBLE_EQ(c.evaluate(w2)[0], 9.0 * 3.0);  // a universe of two variables
  const LiteralWeights<ProbabilitySemiring> w1({2.0}, {7.0});
  EXPECT_THROW(c.evaluate(w1), std::invalid_argument);
  // A skipped level: x0 | x2 with x1 in between.
  const Bdd g = m.var(0) | m.var(2);
  EXPECT_DOUBLE_EQ(wmc(g, w), 2.0 * 14.0 * 18.0 + 7.0 * 14.0 * 5.0);
  EXPECT_EQ(wmc(m.bdd_false(), w), 0.0);
  EXPECT_DOUBLE_EQ(wmc(m.bdd_true(), w), 9.0 * 14.0 * 18.0);
  EXPECT_THROW(LiteralWeights<ProbabilitySemiring>({1.0}, {}), std::invalid_argument);
  EXPECT_THROW(WmcCircuit(std::vector<Bdd>{}), std::invalid_argument);
  const Bdd null;
  EXPECT_THROW(WmcCircuit{null}, std::invalid_argument);
  EXPECT_THROW(c.gradient(w, 1), std::out_of_range);
}

TEST(Bdd, RangeProductOverLongSupports) {
  // 1000 variables: x0 & x999 skips 998 levels; general weights need every gap product.
  const unsigned n = 1000;
  BddManager m(n);
  const Bdd f = m.var(0) & m.var(n - 1);
  const Bdd g = m.var(0) | m.var(n - 1);
  std::vector<Bdd> rs{f, g};
  for (unsigned k = 1; k + 1 < n; k += 37) rs.push_back(m.var(k) ^ m.var(n - 1 - k / 2));
  const WmcCircuit c(rs);
  LiteralWeights<ProbabilitySemiring> w{std::vector<double>(n), std::vector<double>(n)};
  for (unsigned v = 0; v < n; ++v) {
    w.pos[v] = 0.5 + 0.001 * v;
    w.neg[v] = 0.6 - 0.0003 * v;
  }
  double all = 1;
  for (unsigned v = 0; v < n; ++v) all *= w.pos[v] + w.neg[v];
  const auto s = [&](unsigned v) { return w.pos[v] + w.neg[v]; };
  const auto vals = c.evaluate(w);
  EXPECT_NEAR(vals[0], all / s(0) / s(n - 1) * w.pos[0] * w.pos[n - 1], 1e-12 * all);
  EXPECT_NEAR(vals[1], all / s(0) / s(n - 1) * (s(0) * s(n - 1) - w.neg[0] * w.neg[n - 1]), 1e-12 * all);
  size_t i = 2;
  for (unsigned k = 1; k + 1 < n; k += 37, ++i) {
    const unsigned a = k, b = n - 1 - k / 2;
    const double expect = all / s(a) / s(b) * (w.pos[a] * w.neg[b] + w.neg[a] * w.pos[b]);
    EXPECT_NEAR(vals[i], expect, 1e-12 * all) << k;
  }
}

TEST(Bdd, GradientWithZeroLiteralSums) {
  // pos + neg = 0 for a skipped variable: the division-free fallback must kick in.
  BddManager m(4);
  const Bdd f = (m.var(0) & m.var(3)) | (~m.var(0) & m.var(1));
  LiteralWeights<ProbabilitySemiring> w({0.5, 2.0, 1.0, 0.25}, {0.7, -2.0, -1.0, 3.0});
  const WmcGradient g = WmcCircuit(f).gradient(w);
  const TT t = [&] {
    Formula ff;
    const auto r = ff.disj({ff.conj({ff.var(0), ff.var(3)}), ff.conj({ff.negate(ff.var(0)), ff.var(1)})});
    return formula_tt(ff, r, 4);
  }();
  EXPECT_NEAR(g.value, brute_wmc(t, assignment_weights(w.pos, w.neg, 4)), 1e-12);
  for (unsigned v = 0; v < 4; ++v) {
    auto w1 = w;
    w1.pos[v] = 1;
    w1.neg[v] = 0;
    EXPECT_NEAR(g.d_pos[v], brute_wmc(t, assignment_weights(w1.pos, w1.neg, 4)), 1e-12) << v;
    w1.pos[v] = 0;
    w1.neg[v] = 1;
    EXPECT_NEAR(g.d_neg[v], brute_wmc(t, assignment_weights(w1.pos, w1.neg, 4)), 1e-12) << v;
  }
}

TEST(Bdd, MpeEdgeCases) {
  BddManager m(3);
  const Bdd f = m.var(0) ^ m.var(1);
  const WmcCircuit unsat(m.bdd_false());
  const auto u = unsat.mpe(LiteralWeights<MaxProductSemiring>::from_positive({0.5, 0.5, 0.5}));
  EXPECT_FALSE(u.satisfiable);
  EXPECT_EQ(u.value, 0.0);
  // All weights zero: the value is zero but the assignment is still a model.
  const LiteralWeights<MaxProductSemiring> zero({0, 0, 0}, {0, 0, 0});
  const auto z = WmcCircuit(f).mpe(zero);
  EXPECT_TRUE(z.satisfiable);
  EXPECT_EQ(z.value, 0.0);
  EXPECT_TRUE(f.eval(z.assignment));
  // Variables outside the support take their better literal.
  const auto b = WmcCircuit(f).mpe(LiteralWeights<MaxProductSemiring>::from_positive({0.9, 0.8, 0.3}));
  EXPECT_NEAR(b.value, 0.9 * 0.2 * 0.7, 1e-15);
  EXPECT_EQ(b.assignment, (std::vector<bool>{true, false, false}));
}

TEST(Bdd, LogSemiringDoesNotUnderflow) {
  const unsigned n = 2000;
  Formula f;
  std::vector<Formula::Node> xs;
  for (Var v = 0; v < n; ++v) xs.push_back(f.var(v));
  const auto chain = f.conj(xs);
  BddManager m(n);
  const Bdd b = m.build(f, chain);
  EXPECT_EQ(b.node_count(), n + 1);
  const WmcCircuit c(b);
  const std::vector<double> p(n, 0.01);
  EXPECT_EQ(c.evaluate(probability_weights(p))[0], 0.0);  // underflows in linear space
  EXPECT_NEAR(c.evaluate(log_probability_weights(p))[0], n * std::log(0.01), 1e-8);
  EXPECT_NEAR(c.mpe(log_probability_weights<MaxLogSemiring>(p)).value, n * std::log(0.01), 1e-8);
  // Complement: P(~chain) = 1 - 0.01^n, log ~ -0.01^n ~ 0.
  EXPECT_NEAR(WmcCircuit(~b).evaluate(log_probability_weights(p))[0], 0.0, 1e-300);
  const auto d = LogProbabilitySemiring{}.negate(std::log(0.3));
  EXPECT_NEAR(d, std::log(0.7), 1e-15);
  EXPECT_NEAR(LogProbabilitySemiring{}.negate(std::log(0.9)), std::log(0.1), 1e-14);
}

TEST(Bdd, ReevaluationDoesNotRecompile) {
  Formula f;
  std::mt19937_64 rng(5);
  const auto q = random_formula(f, 10, rng, 30);
  BddManager m(10);
  const Bdd b = m.build(f, q);
  const auto steps = m.stats().steps;
  const WmcCircuit c(b);
  const TT t = formula_tt(f, q, 10);
  for (int i = 0; i < 20; ++i) {
    const auto p = random_probs(10, rng);
    const auto w = probability_weights(p);
    EXPECT_NEAR(c.evaluate(w)[0], brute_wmc(t, assignment_weights(w.pos, w.neg, 10)), 1e-12);
  }
  EXPECT_EQ(m.stats().steps, steps);  // the manager was not touched
}

// --- resources -----------------------------------------------------------------------------

TEST(Bdd, NodeLimitThrowsCleanly) {
  BddManager m(64, BddOptions{.order = {}, .node_limit = 3000});
  const Bdd keep = m.var(3) & m.var(7);
  try {
    queens(m, 8);
    FAIL() << "expected LimitExceeded";
  } catch (const LimitExceeded& e) {
    EXPECT_EQ(e.limit(), "nodes");
    EXPECT_EQ(e.value(), 3000u);
    EXPECT_NE(std::string(e.what()).find("node limit"), std::string::npos);
  }
  EXPECT_LE(m.stats().peak_live_nodes, 3000u);
  EXPECT_EQ(m.verify(), "");
  // Still usable, old handles intact.
  EXPECT_EQ(keep, m.var(7) & m.var(3));
  EXPECT_EQ(m.verify(), "");
  // A catch by the base class works too, and small problems still fit.
  BddManager small(36, BddOptions{.order = {}, .node_limit = 100});
  EXPECT_THROW(queens(small, 6), strata::Error);
  BddManager ok(36);
  const Bdd q6 = queens(ok, 6);
  const LiteralWeights<CountSemiring> ones{std::vector<double>(36, 1), std::vector<double>(36, 1)};
  EXPECT_EQ(wmc(q6, ones), 4.0);  // 6-queens has 4 solutions
}

TEST(Bdd, DeadlineThrows) {
  BddManager m(64);
  m.set_deadline(std::chrono::steady_clock::now() - std::chrono::milliseconds(1));
  try {
    queens(m, 8);
    FAIL() << "expected LimitExceeded";
  } catch (const LimitExceeded& e) {
    EXPECT_EQ(e.limit(), "time");
  }
  EXPECT_EQ(m.verify(), "");
  m.clear_deadline();
  const LiteralWeights<CountSemiring> ones{std::vector<double>(64, 1), std::vector<double>(64, 1)};
  EXPECT_EQ(wmc(queens(m, 8), ones), 92.0);
}

TEST(Bdd, GarbageCollection) {
  BddManager m(20);
  Bdd keep;
  {
    std::vector<Bdd> tmp;
    for (Var v = 0; v + 1 < 20; ++v) tmp.push_back(m.var(v) ^ m.var(v + 1) ^ m.var((v * 7) % 20));
    keep = m.disj(tmp) & m.var(0);
  }
  const size_t before = m.stats().live_nodes;
  const size_t needed = keep.node_count() - 1;
  m.collect_garbage();
  const auto st = m.stats();
  EXPECT_LT(st.live_nodes, before);
  EXPECT_EQ(st.live_nodes, needed);
  EXPECT_GE(st.gc_runs, 1u);
  EXPECT_EQ(m.verify(), "");
  {
    const Bdd again = keep;
    EXPECT_EQ(again.node_count(), needed + 1);
  }
  // Slots are reused: rebuilding the dropped functions does not grow the node vector.
  const size_t cap = m.stats().node_capacity;
  Bdd x = m.var(2) ^ m.var(3);
  EXPECT_EQ(m.stats().node_capacity, cap);
  keep = Bdd();
  x = Bdd();
  m.collect_garbage();
  EXPECT_EQ(m.stats().live_nodes, 0u);
  EXPECT_EQ(m.verify(), "");

  // Collections in the middle of operations give the same functions as no collection.
  std::mt19937_64 rng(99);
  size_t runs = 0;
  for (int round = 0; round < 20; ++round) {
    Formula f;
    const auto q = random_formula(f, 12, rng, 40);
    BddManager a(12), b(12, BddOptions{.order = {}, .node_limit = size_t{1} << 24, .gc_threshold = 4});
    const Bdd fa = a.build(f, q), fb = b.build(f, q);
    runs += b.stats().gc_runs;
    EXPECT_EQ(b.verify(), "");
    const auto w = probability_weights(random_probs(12, rng));
    EXPECT_NEAR(wmc(fa, w), wmc(fb, w), 1e-12);
    EXPECT_EQ(fa.node_count(), fb.node_count());
  }
  EXPECT_GT(runs, 20u);
}

TEST(Bdd, DeepBddsOnASmallStack) {
  // Everything at 10,000 levels on a 256 KiB stack: formula build, apply between deep BDDs,
  // quantification, restriction, collection, evaluation, gradient, MPE, printing.
  const unsigned n = 10000;
  struct Out {
    size_t chain_nodes = 0, parity_nodes = 0, or_nodes = 0;
    bool xor_is_last = false, exists_ok = false, restrict_ok = false, formula_ok = false;
    double log_chain = 0, p_parity = 0, p_or = 0, grad0 = 0, mpe_value = 0;
    size_t dot_size = 0, dump_size = 0;
    std::string verify;
  } out;
  run_on_small_stack(256 * 1024, [&] {
    BddManager m(n, BddOptions{.order = {}, .node_limit = size_t{1} << 24, .gc_threshold = 1 << 12});
    Formula f;
    // A right-nested chain of depth n: x0 & (x1 & (x2 & ...)).
    Formula::Node chain = Formula::kTrue, orc = Formula::kFalse;
    for (Var v = n; v-- > 0;) {
      chain = f.conj({f.var(v), chain});
      orc = f.disj({orc, f.var(v)});
    }
    out.dump_size = f.to_string(chain).size();
    std::vector<bool> ones(n, true);
    out.formula_ok = f.evaluate(chain, ones);
    const auto bs = m.build(f, std::vector<Formula::Node>{chain, orc});
    out.chain_nodes = bs[0].node_count();
    out.or_nodes = bs[1].node_count();
    Bdd parity = m.bdd_false(), parity2 = m.bdd_false();
    for (Var v = n; v-- > 0;) {
      parity = m.var(v) ^ parity;
      if (v + 1 < n) parity2 = m.var(v) ^ parity2;
    }
    out.parity_nodes = parity.node_count();
    out.xor_is_last = (parity ^ parity2) == m.var(n - 1);  // apply through all levels
    std::vector<Var> evens;
    for (Var v = 0; v < n; v += 2) evens.push_back(v);
    const Bdd ex = m.exists(bs[0], evens);
    std::vector<Lit> odd_lits;
    for (Var v = 1; v < n; v += 2) odd_lits.push_back(Lit::pos(v));
    out.exists_ok = ex == m.cube(odd_lits);
    Bdd parity_evens = m.bdd_false();
    for (size_t i = evens.size(); i-- > 0;) parity_evens = m.var(evens[i]) ^ parity_evens;  // bottom-up
    out.restrict_ok = m.restrict(parity, odd_lits) == parity_evens;  // 5000 odd ones cancel
    m.collect_garbage();
    const WmcCircuit c({bs[0], parity, bs[1]});
    const std::vector<double> p(n, 0.5);
    out.log_chain = c.evaluate(log_probability_weights(p))[0];
    const auto v = c.evaluate(probability_weights(p));
    out.p_parity = v[1];
    out.p_or = v[2];
    out.grad0 = c.gradient(probability_weights(p), 1).d_prob(0);
    out.mpe_value = c.mpe(log_probability_weights<MaxLogSemiring>(p), 0).value;
    out.dot_size = parity.to_dot().size();
    out.verify = m.verify();
  });
  EXPECT_EQ(out.chain_nodes, n + 1);
  EXPECT_EQ(out.or_nodes, n + 1);
  EXPECT_EQ(out.parity_nodes, n + 1);  // complement edges: one node per level
  EXPECT_TRUE(out.xor_is_last);
  EXPECT_TRUE(out.exists_ok);
  EXPECT_TRUE(out.restrict_ok);
  EXPECT_TRUE(out.formula_ok);
  EXPECT_NEAR(out.log_chain, n * std::log(0.5), 1e-6);
  EXPECT_DOUBLE_EQ(out.p_parity, 0.5);
  EXPECT_DOUBLE_EQ(out.p_or, 1.0);
  EXPECT_DOUBLE_EQ(out.grad0, 0.0);  // parity at p = 1/2 does not depend on any single p
  EXPECT_NEAR(out.mpe_value, n * std::log(0.5), 1e-6);
  EXPECT_GT(out.dot_size, n * 20);
  EXPECT_GT(out.dump_size, n * 4);
  EXPECT_EQ(out.verify, "");
}

TEST(Bdd, IndependentManagersOnThreads) {
  auto workload = [](uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::vector<double> out;
    for (int i = 0; i < 25; ++i) {
      Formula f;
      const auto q = random_formula(f, 14, rng, 50);
      BddManager m(f.num_vars(), BddOptions{.order = variable_order(f, {q}, OrderHeuristic::Force), .gc_threshold = 64});
      const Bdd b = m.build(f, q);
      out.push_back(wmc(b, probability_weights(random_probs(f.num_vars(), rng))));
      out.push_back(static_cast<double>(b.node_count()));
    }
    return out;
  };
  std::vector<std::vector<double>> ref, got(4);
  for (uint64_t s = 0; s < 4; ++s) ref.push_back(workload(s));
  std::vector<std::thread> ts;
  for (uint64_t s = 0; s < 4; ++s) ts.emplace_back([&, s] { got[s] = workload(s); });
  for (auto& t : ts) t.join();
  EXPECT_EQ(got, ref);
}

// --- orders, printing, errors ------------------------------------------------------------------

TEST(Bdd, VariableOrderHeuristics) {
  // (a0 & b0) | (a1 & b1) | ... with a_i = var i, b_i = var k+i: the index order separates
  // each pair (exponential BDD); DFS and FORCE interleave them (linear).
  const unsigned k = 12;
  Formula f;
  std::vector<Formula::Node> terms;
  for (unsigned i = 0; i < k; ++i) terms.push_back(f.conj({f.var(i), f.var(k + i)}));
  const auto root = f.disj(terms);
  size_t sizes[3];
  const OrderHeuristic hs[3] = {OrderHeuristic::Natural, OrderHeuristic::Dfs, OrderHeuristic::Force};
  for (int i = 0; i < 3; ++i) {
    const auto order = variable_order(f, {root}, hs[i]);
    ASSERT_TRUE(is_permutation_of(order, 2 * k));
    BddManager m(2 * k, BddOptions{.order = order});
    sizes[i] = m.build(f, root).node_count();
  }
  EXPECT_GT(sizes[0], 1000u);
  EXPECT_LE(sizes[1], 2 * k + 1);
  EXPECT_LE(sizes[2], 2 * k + 1);
  // Unused variables come last.
  Formula g(5);
  const auto r = g.conj({g.var(3), g.var(1)});
  EXPECT_EQ(variable_order(g, {r}, OrderHeuristic::Dfs), (std::vector<Var>{3, 1, 0, 2, 4}));
  EXPECT_EQ(variable_order(g, {r}, OrderHeuristic::Natural), (std::vector<Var>{0, 1, 2, 3, 4}));
  EXPECT_TRUE(is_permutation_of(variable_order(g, {r}, OrderHeuristic::Force), 5));
  EXPECT_THROW(variable_order(g, {999}, OrderHeuristic::Dfs), std::out_of_range);
}

TEST(Bdd, DotOutput) {
  BddManager m(3);
  const Bdd f = (m.var(0) & ~m.var(1)) | m.var(2);
  const std::string dot = f.to_dot();
  EXPECT_EQ(dot.rfind("digraph bdd {", 0), 0u);
  EXPECT_NE(dot.find("[shape=box,label=\"1\"]"), std::string::npos);
  EXPECT_NE(dot.find("label=\"x0\""), std::string::npos);
  EXPECT_NE(dot.find("label=\"x2\""), std::string::npos);
  EXPECT_NE(dot.find("arrowhead=odot"), std::string::npos);
  EXPECT_NE(dot.find("style=dashed"), std::string::npos);
  EXPECT_EQ(dot.back(), '\n');
  const std::vector<Bdd> roots{f, ~f};
  const std::string named = m.to_dot(roots, [](Var v) { return std::string(1, static_cast<char>('a' + v)) + "\"q"; });
  EXPECT_NE(named.find("label=\"b\\\"q\""), std::string::npos);
  EXPECT_NE(named.find("label=\"f1\""), std::string::npos);
  // Deterministic.
  EXPECT_EQ(f.to_dot(), dot);
}

TEST(Bdd, Errors) {
  BddManager a(2), b(2);
  const Bdd x = a.var(0), y = b.var(0);
  EXPECT_THROW(x & y, std::invalid_argument);
  EXPECT_THROW(a.ite(x, x, y), std::invalid_argument);
  EXPECT_THROW(Bdd() & x, std::invalid_argument);
  EXPECT_THROW(~Bdd(), std::invalid_argument);
  EXPECT_THROW(WmcCircuit({x, y}), std::invalid_argument);
  EXPECT_FALSE(x == y);
  EXPECT_THROW(BddManager(3, BddOptions{.order = {0, 1}}), std::invalid_argument);
  EXPECT_THROW(BddManager(2, BddOptions{.order = {1, 1}}), std::invalid_argument);
  EXPECT_THROW(a.exists(x, std::vector<Var>{7}), std::out_of_range);
  Formula f;
  EXPECT_THROW(a.build(f, 5), std::out_of_range);
  // build() extends the manager's variables.
  const auto r = f.var(4);
  EXPECT_EQ(a.build(f, r).var(), 4u);
  EXPECT_EQ(a.num_vars(), 5u);
}

// --- reordering ---------------------------------------------------------------------------------

TEST(Bdd, SiftingFindsTheInterleavedOrder) {
  // (a0 & b0) | ... | (a11 & b11) with all a's above all b's: 2^13-ish nodes; sifting finds a
  // linear order.
  const unsigned k = 12;
  BddManager m(2 * k);
  Bdd f = m.bdd_false();
  for (unsigned i = 0; i < k; ++i) f |= m.var(i) & m.var(k + i);
  const size_t before = f.node_count();
  EXPECT_GT(before, 8000u);
  std::vector<bool> probe(2 * k);
  std::mt19937_64 rng(3);
  std::vector<std::pair<std::vector<bool>, bool>> samples;
  for (int s = 0; s < 300; ++s) {
    for (unsigned v = 0; v < 2 * k; ++v) probe[v] = rng() & 1;
    samples.emplace_back(probe, f.eval(probe));
  }
  const size_t live = m.reorder();
  EXPECT_EQ(m.verify(), "");
  // One pass of sifting is not guaranteed optimal (2k + 1); it gets close.
  EXPECT_LE(f.node_count(), 2 * k + 5);
  EXPECT_EQ(live, f.node_count() - 1);
  EXPECT_TRUE(is_permutation_of(m.order(), 2 * k));
  for (const auto& [x, v] : samples) EXPECT_EQ(f.eval(x), v);
  const auto st = m.stats();
  EXPECT_EQ(st.reorderings, 1u);
  EXPECT_GT(st.swaps, 0u);
  // The manager keeps working in the new order.
  const Bdd g = f & ~m.var(0);
  EXPECT_EQ(g, ~m.var(0) & f);
  EXPECT_EQ(m.verify(), "");
}

TEST(Bdd, ReorderingPreservesEveryFunction) {
  std::mt19937_64 rng(17);
  for (int round = 0; round < 40; ++round) {
    const unsigned n = 4 + static_cast<unsigned>(rng() % 9);
    Formula f;
    std::vector<Formula::Node> roots;
    for (int r = 0; r < 4; ++r) roots.push_back(random_formula(f, n, rng, 6 + static_cast<int>(rng() % 30)));
    BddOptions opts;
    opts.order = random_permutation(f.num_vars(), rng);
    if (round % 3 == 0) opts.node_limit = 64;  // swaps that might exceed it are skipped
    BddManager m(f.num_vars(), opts);
    std::vector<Bdd> bs;
    try {
      bs = m.build(f, roots);
    } catch (const LimitExceeded&) {
      continue;
    }
    const auto weights = probability_weights(random_probs(n, rng));
    std::vector<double> before;
    for (const Bdd& b : bs) before.push_back(wmc(b, weights));
    std::vector<TT> tts;
    for (auto r : roots) tts.push_back(formula_tt(f, r, n));
    m.reorder();
    ASSERT_EQ(m.verify(), "") << "round " << round;
    EXPECT_LE(m.stats().live_nodes, opts.node_limit);
    for (size_t i = 0; i < bs.size(); ++i) {
      for (size_t a = 0; a < (size_t{1} << n); ++a) ASSERT_EQ(bs[i].eval(assignment_of(a, n)), bit(tts[i], a));
      EXPECT_NEAR(wmc(bs[i], weights), before[i], 1e-12);
    }
    // Operations after reordering agree with the formula.
    if (opts.node_limit > 64) {
      const Bdd both = bs[0] & bs[1];
      for (size_t a = 0; a < (size_t{1} << n); ++a)
        ASSERT_EQ(both.eval(assignment_of(a, n)), bit(tts[0], a) && bit(tts[1], a));
      EXPECT_EQ(bdd_from_tt(m, tts[2], n, n), bs[2]);  // still canonical
    }
    EXPECT_EQ(m.verify(), "");
  }
}

TEST(Bdd, AutomaticReorderingDuringBuild) {
  // The DNF of all simple corner-to-corner paths of a 4x4 grid in the DFS order is ~5500
  // nodes; with reordering during the build it ends up close to the best known order.
  const int n = 4;
  std::vector<std::pair<int, int>> edges;
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      if (c + 1 < n) edges.emplace_back(r * n + c, r * n + c + 1);
      if (r + 1 < n) edges.emplace_back(r * n + c, (r + 1) * n + c);
    }
  std::vector<std::vector<std::pair<int, Var>>> adj(n * n);
  for (size_t i = 0; i < edges.size(); ++i) {
    adj[edges[i].first].emplace_back(edges[i].second, static_cast<Var>(i));
    adj[edges[i].second].emplace_back(edges[i].first, static_cast<Var>(i));
  }
  Formula f;
  std::vector<Formula::Node> paths, path;
  std::vector<uint8_t> on(n * n, 0);
  std::function<void(int)> walk = [&](int v) {  // 184 paths of length <= 15: shallow
    if (v == n * n - 1) {
      paths.push_back(f.conj(path));
      return;
    }
    on[v] = 1;
    for (auto [u, e] : adj[v]) {
      if (on[u]) continue;
      path.push_back(f.var(e));
      walk(u);
      path.pop_back();
    }
    on[v] = 0;
  };
  walk(0);
  EXPECT_EQ(paths.size(), 184u);
  const auto q = f.disj(paths);
  const auto order = variable_order(f, {q}, OrderHeuristic::Dfs);
  BddManager plain(f.num_vars(), BddOptions{.order = order});
  const Bdd b0 = plain.build(f, q);
  BddOptions opts{.order = order};
  opts.auto_reorder = true;
  opts.reorder_threshold = 256;
  BddManager m(f.num_vars(), opts);
  const Bdd b1 = m.build(f, q);
  EXPECT_GT(m.stats().reorderings, 0u);
  EXPECT_GT(b0.node_count(), 5000u);
  EXPECT_LT(b1.node_count(), 400u);
  std::mt19937_64 rng(8);
  const auto w = probability_weights(random_probs(f.num_vars(), rng));
  EXPECT_NEAR(wmc(b0, w), wmc(b1, w), 1e-12);
  EXPECT_EQ(m.verify(), "");
}
