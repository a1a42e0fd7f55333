// strata/prob/semiring.hpp — commutative semirings for weighted model counting.
//
// A semiring (in the sense of ProbLog's Semiring / Scallop's provenance) provides a value
// type, zero (weight of the empty set of models), one (weight of the empty product), plus
// (disjoint alternatives) and times (independent conjunction), and the tests is_zero / is_one.
// WmcCircuit::evaluate needs exactly that (the Semiring concept). Extra capabilities:
//   negate(a)  - the weight of ~x given the weight of x (LiteralWeights::from_positive);
//   divide(a,b)- for conditional queries (conditional());
//   selective  - plus(a, b) is always a or b (max-like); enables WmcCircuit::mpe.
// Semiring objects are passed by const reference and may carry state (e.g. a modulus).
//
//   auto w = probability_weights({0.3, 0.6});            // w(x) = p, w(~x) = 1 - p
//   auto lw = log_probability_weights({0.3, 0.6});       // log p, log1p(-p)
//   LiteralWeights<ProbabilitySemiring> ad({0.2, 0.5}, {1.0, 1.0});  // arbitrary negatives
#pragma once

#include <cmath>
#include <concepts>
#include <limits>
#include <stdexcept>
#include <vector>

namespace strata::prob {

template <class S>
concept Semiring = requires(const S& s, const typename S::value_type& a, const typename S::value_type& b) {
  { s.zero() } -> std::convertible_to<typename S::value_type>;
  { s.one() } -> std::convertible_to<typename S::value_type>;
  { s.plus(a, b) } -> std::convertible_to<typename S::value_type>;
  { s.times(a, b) } -> std::convertible_to<typename S::value_type>;
  { s.is_zero(a) } -> std::convertible_to<bool>;
  { s.is_one(a) } -> std::convertible_to<bool>;
};

template <class S>
concept NegatableSemiring = Semiring<S> && requires(const S& s, const typename S::value_type& a) {
  { s.negate(a) } -> std::convertible_to<typename S::value_type>;
};

template <class S>
concept DivisibleSemiring = Semiring<S> && requires(const S& s, const typename S::value_type& a) {
  { s.divide(a, a) } -> std::convertible_to<typename S::value_type>;
};

/// Max-like semirings: plus(a, b) returns one of its arguments and values compare with ==.
template <class S>
concept SelectiveSemiring = Semiring<S> && S::selective && std::equality_comparable<typename S::value_type>;

/// Probabilities (or any real weights): +, *.
struct ProbabilitySemiring {
  using value_type = double;
  double zero() const { return 0.0; }
  double one() const { return 1.0; }
  double plus(double a, double b) const { return a + b; }
  double times(double a, double b) const { return a * b; }
  bool is_zero(double a) const { return a == 0.0; }
  bool is_one(double a) const { return a == 1.0; }
  double negate(double a) const { return 1.0 - a; }
  double divide(double a, double b) const { return a / b; }
};

/// Natural-log probabilities: plus is log-sum-exp, times is +. No underflow on long products.
struct LogProbabilitySemiring {
  using value_type = double;
  static constexpr double kNegInf = -std::numeric_limits<double>::infinity();
  double zero() const { return kNegInf; }
  double one() const { return 0.0; }
  double plus(double a, double b) const {
    if (a == kNegInf) return b;
    if (b == kNegInf) return a;
    return a > b ? a + std::log1p(std::exp(b - a)) : b + std::log1p(std::exp(a - b));
  }
  double times(double a, double b) const { return a + b; }
  bool is_zero(double a) const { return a == kNegInf; }
  bool is_one(double a) const { return a == 0.0; }
  /// log(1 - exp(a)), computed stably.
  double negate(double a) const {
    if (a == kNegInf) return 0.0;
    return a > -0.6931471805599453 ? std::log(-std::expm1(a)) : std::log1p(-std::exp(a));
  }
  double divide(double a, double b) const { return a - b; }
};

/// Max-product (Viterbi) over probabilities: most probable explanation.
struct MaxProductSemiring {
  using value_type = double;
  static constexpr bool selective = true;
  double zero() const { return 0.0; }
  double one() const { return 1.0; }
  double plus(double a, double b) const { return a < b ? b : a; }
  double times(double a, double b) const { return a * b; }
  bool is_zero(double a) const { return a == 0.0; }
  bool is_one(double a) const { return a == 1.0; }
  double negate(double a) const { return 1.0 - a; }
  double divide(double a, double b) const { return a / b; }
};

/// Max-sum over log probabilities: MPE without underflow.
struct MaxLogSemiring {
  using value_type = double;
  static constexpr bool selective = true;
  static constexpr double kNegInf = -std::numeric_limits<double>::infinity();
  double zero() const { return kNegInf; }
  double one() const { return 0.0; }
  double plus(double a, double b) const { return a < b ? b : a; }
  double times(double a, double b) const { return a + b; }
  bool is_zero(double a) const { return a == kNegInf; }
  bool is_one(double a) const { return a == 0.0; }
  double negate(double a) const { return LogProbabilitySemiring{}.negate(a); }
  double divide(double a, double b) const { return a - b; }
};

/// Per-variable literal weights: pos[v] = w(x_v), neg[v] = w(~x_v). The vector length is the
/// universe of the count: variables below size() that a BDD does not mention contribute the
/// factor plus(pos[v], neg[v]) (1 for probabilities, not in general).
template <Semiring S>
struct LiteralWeights {
  using value_type = typename S::value_type;
  std::vector<value_type> pos, neg;

  LiteralWeights() = default;
  LiteralWeights(std::vector<value_type> p, std::vector<value_type> n) : pos(std::move(p)), neg(std::move(n)) {
    if (pos.size() != neg.size()) throw std::invalid_argument("strata::prob::LiteralWeights: pos/neg size mismatch");
  }
  size_t size() const { return pos.size(); }

  /// neg[v] = s.negate(pos[v]).
  static LiteralWeights from_positive(std::vector<value_type> p, const S& s = S{})
    requires NegatableSemiring<S>
  {
    std::vector<value_type> n;
    n.reserve(p.size());
    for (const value_type& x : p) n.push_back(s.negate(x));
    return LiteralWeights(std::move(p), std::move(n));
  }
};

/// w(x) = p, w(~x) = 1 - p.
inline LiteralWeights<ProbabilitySemiring> probability_weights(std::vector<double> p) {
  return LiteralWeights<ProbabilitySemiring>::from_positive(std::move(p));
}

/// w(x) = log p, w(~x) = log(1 - p), computed from the probabilities (no cancellation).
template <class S = LogProbabilitySemiring>
LiteralWeights<S> log_probability_weights(const std::vector<double>& p) {
  std::vector<double> lp, ln;
  lp.reserve(p.size());
  ln.reserve(p.size());
  for (double x : p) {
    lp.push_back(std::log(x));
    ln.push_back(std::log1p(-x));
  }
  return LiteralWeights<S>(std::move(lp), std::move(ln));
}

}  // namespace strata::prob
