// strata/prob/wmc.hpp — weighted model counting over BDDs, in any commutative semiring.
//
// A WmcCircuit is an immutable, manager-independent snapshot of the BDD nodes reachable from
// one or more roots, flattened in topological order (children first). Build it once per
// compiled query; then evaluate() it under as many weight vectors / semirings as needed —
// nothing is recompiled, and concurrent evaluations from several threads are safe.
//
// Semantics. For weights w over the universe V = {0..w.size()-1} (which must contain the
// BDD's support),
//   WMC(f) = sum over models m of f over V of  prod_{v in V} (m(v) ? w.pos[v] : w.neg[v]).
// Variables outside the support, and variables skipped by an edge, contribute
// plus(pos, neg) each ("smoothing"). For probabilities with neg = 1 - pos that is 1 and is
// skipped; otherwise gap products come from an O(m)-space range-product table over the
// support (m variables), O(1) per edge, so evaluation is linear in the circuit size (plus
// O(|V|) for the weight vector) for every semiring.
//
// Complement edges. Every node carries two values, for its function and for its complement,
// computed in the same pass (no subtraction needed, so this works in every semiring).
//
//   WmcCircuit c({query & evidence, evidence});        // two roots, one pass
//   auto v = c.evaluate(probability_weights(p));        // v[0] / v[1] = P(query | evidence)
//   auto best = c.mpe(LiteralWeights<MaxProductSemiring>::from_positive(p), 0);
//   WmcGradient g = c.gradient(probability_weights(p), 0);   // dP/dp_v = g.d_prob(v)
#pragma once

#include <bit>
#include <initializer_list>
#include <span>
#include <stdexcept>
#include <vector>

#include "strata/prob/bdd.hpp"
#include "strata/prob/semiring.hpp"

namespace strata::prob {

namespace detail {

/// Products of sig[a..b) for any a <= b in O(1) (at most 2*kBlock multiplications), from
/// O(m) precomputation: in-block prefix / suffix products, and a disjoint sparse table over
/// the block products (O(m/kBlock * log m)). Needs only associativity and commutativity.
template <Semiring S>
class RangeProduct {
 public:
  using V = typename S::value_type;
  static constexpr size_t kBlock = 16;

  RangeProduct() = default;
  void build(const S& s, const std::vector<V>& sig) {
    s_ = &s;
    sig_ = &sig;
    const size_t m = sig.size();
    pre_.assign(m, s.one());
    suf_.assign(m, s.one());
    const size_t nb = (m + kBlock - 1) / kBlock;
    blk_.assign(nb, s.one());
    for (size_t b = 0; b < nb; ++b) {
      const size_t start = b * kBlock, end = std::min(m, start + kBlock);
      V acc = s.one();
      for (size_t i = start; i < end; ++i) pre_[i] = acc = s.times(acc, sig[i]);
      blk_[b] = acc;
      acc = s.one();
      for (size_t i = end; i-- > start;) suf_[i] = acc = s.times(sig[i], acc);
    }
    dst_.clear();
    for (size_t half = 1; half < nb; half *= 2) {
      std::vector<V> row(nb, s.one());
      for (size_t mid = half; mid < nb; mid += 2 * half) {
        V acc = s.one();
        for (size_t i = mid; i-- > mid - half;) row[i] = acc = s.times(blk_[i], acc);
        acc = s.one();
        for (size_t i = mid; i < std::min(nb, mid + half); ++i) row[i] = acc = s.times(acc, blk_[i]);
      }
      dst_.push_back(std::move(row));
    }
  }

  /// Product of sig[a..b); one() when a >= b.
  V range(size_t a, size_t b) const {
    const S& s = *s_;
    if (a >= b) return s.one();
    const size_t l = a, r = b - 1, bl = l / kBlock, br = r / kBlock;
    if (bl == br) {
      if (l % kBlock == 0) return pre_[r];
      if (r + 1 == std::min(sig_->size(), (bl + 1) * kBlock)) return suf_[l];
      V acc = (*sig_)[l];
      for (size_t i = l + 1; i <= r; ++i) acc = s.times(acc, (*sig_)[i]);
      return acc;
    }
    V acc = s.times(suf_[l], pre_[r]);
    if (bl + 1 < br) acc = s.times(acc, blocks(bl + 1, br - 1));
    return acc;
  }

 private:
  V blocks(size_t x, size_t y) const {
    if (x == y) return blk_[x];
    const size_t h = static_cast<size_t>(std::bit_width(x ^ y)) - 1;
    return s_->times(dst_[h][x], dst_[h][y]);
  }

  const S* s_ = nullptr;
  const std::vector<V>* sig_ = nullptr;
  std::vector<V> pre_, suf_, blk_;
  std::vector<std::vector<V>> dst_;
};

}  // namespace detail

/// Result of WmcCircuit::mpe: the best value and an assignment achieving it (over the whole
/// universe, i.e. w.size() variables). `satisfiable` is false iff the function is false;
/// then `assignment` is empty and `value` is zero.
template <class V>
struct Mpe {
  V value;
  std::vector<bool> assignment;
  bool satisfiable = false;
};

/// Result of WmcCircuit::gradient: value = WMC, d_pos[v] = dWMC/dw(x_v), d_neg[v] =
/// dWMC/dw(~x_v). With w(~x) = 1 - p the derivative w.r.t. p_v is d_prob(v).
struct WmcGradient {
  double value = 0;
  std::vector<double> d_pos, d_neg;
  double d_prob(Var v) const { return d_pos.at(v) - d_neg.at(v); }
};

class WmcCircuit {
 public:
  /// Snapshot of the BDD(s); all roots must be non-null handles of one manager. The circuit
  /// does not refer to the manager afterwards.
  explicit WmcCircuit(const Bdd& root);
  explicit WmcCircuit(std::span<const Bdd> roots);
  WmcCircuit(std::initializer_list<Bdd> roots) : WmcCircuit(std::span<const Bdd>(roots.begin(), roots.size())) {}

  size_t num_roots() const { return roots_.size(); }
  /// Number of nodes, the terminal included.
  size_t size() const { return nodes_.size(); }
  /// The variables the roots depend on, in BDD level order.
  const std::vector<Var>& support() const { return support_; }
  /// Weight vectors must have at least this many entries (max support variable + 1).
  size_t min_universe() const { return in_support_.size(); }

  /// WMC of every root. O(size() + w.size()). Throws std::invalid_argument if w is too short.
  template <Semiring S>
  std::vector<typename S::value_type> evaluate(const LiteralWeights<S>& w, const S& s = S{}) const;

  /// Most probable explanation of root `root` in a selective (max-like) semiring.
  template <SelectiveSemiring S>
  Mpe<typename S::value_type> mpe(const LiteralWeights<S>& w, size_t root = 0, const S& s = S{}) const;

  /// WMC of root `root` and its partial derivatives w.r.t. every literal weight, by one
  /// forward and one backward pass (reverse mode). Exact for arbitrary real weights; for a
  /// variable whose pos + neg is exactly 0 and that an edge skips, the derivatives come from
  /// two extra evaluations (WMC is multilinear: d/dw(x) = WMC with w(x)=1, w(~x)=0).
  WmcGradient gradient(const LiteralWeights<ProbabilitySemiring>& w, size_t root = 0) const;

 private:
  struct Node {
    Var var;        // terminal: 0
    uint32_t sidx;  // position of var in support_; terminal: support_.size()
    uint32_t hi;    // child index * 2 (then-edges are never complemented)
    uint32_t lo;    // child index * 2 + complement
  };
  template <Semiring S>
  struct Pass;

  void check_universe(size_t n) const;
  void check_root(size_t root) const;

  std::vector<Node> nodes_;        // topological: children before parents; 0 = terminal
  std::vector<uint32_t> roots_;    // index * 2 + complement
  std::vector<Var> support_;
  std::vector<uint8_t> in_support_;
};

// --- evaluation (templates) -----------------------------------------------------------------

template <Semiring S>
struct WmcCircuit::Pass {
  using V = typename S::value_type;
  const WmcCircuit& c;
  const LiteralWeights<S>& w;
  const S& s;
  std::vector<V> sig;  // plus(pos, neg) per support position
  bool smooth = false;
  detail::RangeProduct<S> gaps;
  V outside;           // product of plus(pos, neg) over universe variables outside the support
  std::vector<V> P, N; // value of each node's function and of its complement

  Pass(const WmcCircuit& circuit, const LiteralWeights<S>& weights, const S& semiring)
      : c(circuit), w(weights), s(semiring), outside(semiring.one()) {
    c.check_universe(w.size());
    const size_t m = c.support_.size();
    sig.reserve(m);
    for (Var v : c.support_) {
      sig.push_back(s.plus(w.pos[v], w.neg[v]));
      if (!s.is_one(sig.back())) smooth = true;
    }
    if (smooth) gaps.build(s, sig);
    for (size_t v = 0; v < w.size(); ++v)
      if (v >= c.in_support_.size() || !c.in_support_[v]) outside = s.times(outside, s.plus(w.pos[v], w.neg[v]));
    const size_t n = c.nodes_.size();
    P.assign(n, s.zero());
    N.assign(n, s.zero());
    P[0] = s.one();
    for (size_t i = 1; i < n; ++i) {
      const Node& nd = c.nodes_[i];
      const uint32_t h = nd.hi >> 1, l = nd.lo >> 1;
      const bool lc = nd.lo & 1;
      V wh = w.pos[nd.var], wl = w.neg[nd.var];
      if (smooth) {
        wh = s.times(wh, gaps.range(nd.sidx + 1, c.nodes_[h].sidx));
        wl = s.times(wl, gaps.range(nd.sidx + 1, c.nodes_[l].sidx));
      }
      P[i] = s.plus(s.times(wh, P[h]), s.times(wl, lc ? N[l] : P[l]));
      N[i] = s.plus(s.times(wh, N[h]), s.times(wl, lc ? P[l] : N[l]));
    }
  }

  const V& edge(uint32_t e) const { return (e & 1) ? N[e >> 1] : P[e >> 1]; }
  V gap(size_t a, size_t b) const { return smooth ? gaps.range(a, b) : s.one(); }
  /// Everything above the root's node: outside variables and the levels above it.
  V root_factor(uint32_t e) const { return s.times(outside, gap(0, c.nodes_[e >> 1].sidx)); }
  V root_value(uint32_t e) const { return s.times(root_factor(e), edge(e)); }
};

template <Semiring S>
std::vector<typename S::value_type> WmcCircuit::evaluate(const LiteralWeights<S>& w, const S& s) const {
  const Pass<S> pass(*this, w, s);
  std::vector<typename S::value_type> out;
  out.reserve(roots_.size());
  for (uint32_t r : roots_) out.push_back(pass.root_value(r));
  return out;
}

template <SelectiveSemiring S>
Mpe<typename S::value_type> WmcCircuit::mpe(const LiteralWeights<S>& w, size_t root, const S& s) const {
  check_root(root);
  const Pass<S> pass(*this, w, s);
  const uint32_t r = roots_[root];
  Mpe<typename S::value_type> out{pass.root_value(r), {}, r != 1};
  if (!out.satisfiable) return out;
  // Unconstrained variables (outside the support or skipped) take their better literal.
  out.assignment.resize(w.size());
  for (size_t v = 0; v < w.size(); ++v) out.assignment[v] = s.plus(w.pos[v], w.neg[v]) == w.pos[v];
  // Follow the best branch from the root. On ties prefer a satisfiable child, so that the
  // assignment is a model even when all weights along the way are zero.
  uint32_t e = r;
  while ((e >> 1) != 0) {
    const Node& nd = nodes_[e >> 1];
    const uint32_t c = e & 1, eh = nd.hi ^ c, el = nd.lo ^ c;
    const auto vh = s.times(s.times(w.pos[nd.var], pass.gap(nd.sidx + 1, nodes_[eh >> 1].sidx)), pass.edge(eh));
    const auto vl = s.times(s.times(w.neg[nd.var], pass.gap(nd.sidx + 1, nodes_[el >> 1].sidx)), pass.edge(el));
    const bool high = vh == vl ? eh != 1 : s.plus(vh, vl) == vh;
    out.assignment[nd.var] = high;
    e = high ? eh : el;
  }
  return out;
}

/// WMC of one BDD (builds a throw-away circuit; keep a WmcCircuit to evaluate repeatedly).
template <Semiring S>
typename S::value_type wmc(const Bdd& f, const LiteralWeights<S>& w, const S& s = S{}) {
  return WmcCircuit(f).evaluate(w, s)[0];
}

/// WMC(query & evidence) / WMC(evidence), e.g. P(q | e). Throws std::domain_error when the
/// evidence has weight zero.
template <DivisibleSemiring S>
typename S::value_type conditional(const Bdd& query, const Bdd& evidence, const LiteralWeights<S>& w,
                                   const S& s = S{}) {
  const WmcCircuit c({query & evidence, evidence});
  const auto v = c.evaluate(w, s);
  if (s.is_zero(v[1])) throw std::domain_error("strata::prob::conditional: evidence has weight zero");
  return s.divide(v[0], v[1]);
}

}  // namespace strata::prob
