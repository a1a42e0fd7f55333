// WmcCircuit construction and the reverse-mode gradient (see strata/prob/wmc.hpp).
#include "strata/prob/wmc.hpp"

#include <algorithm>
#include <unordered_map>

#include "node_map.hpp"

namespace strata::prob {

namespace {

constexpr uint32_t kNone = 0xFFFFFFFFu;
constexpr uint32_t kExpanded = 0x80000000u;

// node index -> circuit index: a flat vector for small managers, else a map sized to what the
// traversal reaches (a small query's circuit in a large manager must not cost the manager's size).
class IndexMap {
 public:
  explicit IndexMap(size_t manager_nodes) : flat_(manager_nodes <= 4096) {
    if (flat_) vec_.assign(manager_nodes, kNone);
  }
  uint32_t get(uint32_t i) const { return flat_ ? vec_[i] : map_.get(i); }
  void set(uint32_t i, uint32_t v) {
    if (flat_) vec_[i] = v;
    else map_.set(i, v);
  }

 private:
  bool flat_;
  std::vector<uint32_t> vec_;
  detail::NodeMap map_;
};

}  // namespace

WmcCircuit::WmcCircuit(const Bdd& root) : WmcCircuit(std::span<const Bdd>(&root, 1)) {}

WmcCircuit::WmcCircuit(std::span<const Bdd> roots) {
  if (roots.empty()) throw std::invalid_argument("strata::prob::WmcCircuit: no roots");
  const BddManager* mp = roots[0].m_;
  for (const Bdd& r : roots) {
    if (r.m_ == nullptr) throw std::invalid_argument("strata::prob::WmcCircuit: null handle");
    if (r.m_ != mp) throw std::invalid_argument("strata::prob::WmcCircuit: roots of different managers");
  }
  const BddManager& m = *mp;
  const auto& mn = m.nodes_;

  // Post-order (children first) over the reachable nodes, iteratively.
  IndexMap index(mn.size());
  index.set(0, 0);
  std::vector<uint32_t> order{0};
  std::vector<uint32_t> stack;
  for (const Bdd& r : roots)
    if (index.get(r.e_ >> 1) == kNone) stack.push_back(r.e_ >> 1);
  while (!stack.empty()) {
    const uint32_t x = stack.back();
    if (x & kExpanded) {
      stack.pop_back();
      const uint32_t i = x & ~kExpanded;
      if (index.get(i) == kNone) {
        index.set(i, static_cast<uint32_t>(order.size()));
        order.push_back(i);
      }
      continue;
    }
    if (index.get(x) != kNone) {
      stack.pop_back();
      continue;
    }
    stack.back() = x | kExpanded;
    const uint32_t lo = mn[x].lo >> 1, hi = mn[x].hi >> 1;
    if (index.get(lo) == kNone) stack.push_back(lo);
    if (index.get(hi) == kNone) stack.push_back(hi);
  }

  // Support in level order; positions per level.
  std::vector<uint32_t> level_pos(m.num_vars(), kNone);
  for (size_t k = 1; k < order.size(); ++k) level_pos[mn[order[k]].level] = 0;
  uint32_t max_var = 0;
  for (uint32_t l = 0; l < level_pos.size(); ++l) {
    if (level_pos[l] == kNone) continue;
    level_pos[l] = static_cast<uint32_t>(support_.size());
    support_.push_back(m.var_at_[l]);
    max_var = std::max(max_var, m.var_at_[l]);
  }
  in_support_.assign(support_.empty() ? 0 : static_cast<size_t>(max_var) + 1, 0);
  for (Var v : support_) in_support_[v] = 1;

  nodes_.resize(order.size());
  nodes_[0] = Node{0, static_cast<uint32_t>(support_.size()), 0, 0};
  for (size_t k = 1; k < order.size(); ++k) {
    const auto& n = mn[order[k]];
    nodes_[k] = Node{m.var_at_[n.level], level_pos[n.level], index.get(n.hi >> 1) << 1,
                     (index.get(n.lo >> 1) << 1) | (n.lo & 1)};
  }
  roots_.reserve(roots.size());
  for (const Bdd& r : roots) roots_.push_back((index.get(r.e_ >> 1) << 1) | (r.e_ & 1));
}

void WmcCircuit::check_universe(size_t n) const {
  if (n < in_support_.size())
    throw std::invalid_argument("strata::prob::WmcCircuit: weight vector has " + std::to_string(n) +
                                " variables, the circuit needs " + std::to_string(in_support_.size()));
}

void WmcCircuit::check_root(size_t root) const {
  if (root >= roots_.size()) throw std::out_of_range("strata::prob::WmcCircuit: no such root");
}

WmcGradient WmcCircuit::gradient(const LiteralWeights<ProbabilitySemiring>& w, size_t root) const {
  check_root(root);
  const ProbabilitySemiring s;
  const Pass<ProbabilitySemiring> pass(*this, w, s);
  const size_t n = nodes_.size(), m = support_.size(), nv = w.size();
  const uint32_t r = roots_[root];
  WmcGradient out;
  out.value = pass.root_value(r);
  out.d_pos.assign(nv, 0.0);
  out.d_neg.assign(nv, 0.0);

  // Adjoints of the node values; `flow` accumulates, per support position k, the sum of the
  // contributions of all edges skipping k (as a difference array): d/dsig_k = flow_k / sig_k.
  std::vector<double> AP(n, 0.0), AN(n, 0.0), flow(m + 1, 0.0);
  auto add_flow = [&](size_t a, size_t b, double x) {
    if (a < b) {
      flow[a] += x;
      flow[b] -= x;
    }
  };
  const double top = pass.gap(0, nodes_[r >> 1].sidx);
  const double rf = pass.outside * top;
  ((r & 1) ? AN : AP)[r >> 1] += rf;
  add_flow(0, nodes_[r >> 1].sidx, out.value);
  for (size_t i = n; i-- > 1;) {
    const double aP = AP[i], aN = AN[i];
    if (aP == 0.0 && aN == 0.0) continue;
    const Node& nd = nodes_[i];
    const uint32_t h = nd.hi >> 1, l = nd.lo >> 1;
    const bool lc = nd.lo & 1;
    const double wp = w.pos[nd.var], wn = w.neg[nd.var];
    const double gh = pass.gap(nd.sidx + 1, nodes_[h].sidx), gl = pass.gap(nd.sidx + 1, nodes_[l].sidx);
    const double hp = pass.P[h], hn = pass.N[h];
    const double lp = lc ? pass.N[l] : pass.P[l], ln = lc ? pass.P[l] : pass.N[l];
    const double th = aP * hp + aN * hn, tl = aP * lp + aN * ln;
    out.d_pos[nd.var] += gh * th;
    out.d_neg[nd.var] += gl * tl;
    AP[h] += aP * wp * gh;
    AN[h] += aN * wp * gh;
    (lc ? AN : AP)[l] += aP * wn * gl;
    (lc ? AP : AN)[l] += aN * wn * gl;
    add_flow(nd.sidx + 1, nodes_[h].sidx, wp * gh * th);
    add_flow(nd.sidx + 1, nodes_[l].sidx, wn * gl * tl);
  }
  std::vector<Var> exact;  // variables needing the multilinear fallback
  double acc = 0.0;
  for (size_t k = 0; k < m; ++k) {
    acc += flow[k];
    const Var v = support_[k];
    if (pass.sig[k] == 0.0) {
      exact.push_back(v);
      continue;
    }
    const double d = acc / pass.sig[k];
    out.d_pos[v] += d;
    out.d_neg[v] += d;
  }
  // Outside variables: d/dsig_v = (product of the other outside factors) * top * root value.
  {
    std::vector<Var> outside;
    for (size_t v = 0; v < nv; ++v)
      if (v >= in_support_.size() || !in_support_[v]) outside.push_back(static_cast<Var>(v));
    std::vector<double> prefix(outside.size() + 1, 1.0);
    for (size_t k = 0; k < outside.size(); ++k) prefix[k + 1] = prefix[k] * (w.pos[outside[k]] + w.neg[outside[k]]);
    const double rest = top * pass.edge(r);
    double suffix = 1.0;
    for (size_t k = outside.size(); k-- > 0;) {
      const double d = prefix[k] * suffix * rest;
      out.d_pos[outside[k]] += d;
      out.d_neg[outside[k]] += d;
      suffix *= w.pos[outside[k]] + w.neg[outside[k]];
    }
  }
  if (!exact.empty()) {
    LiteralWeights<ProbabilitySemiring> tmp = w;
    for (Var v : exact) {
      const double p = tmp.pos[v], q = tmp.neg[v];
      tmp.pos[v] = 1.0;
      tmp.neg[v] = 0.0;
      out.d_pos[v] = Pass<ProbabilitySemiring>(*this, tmp, s).root_value(r);
      tmp.pos[v] = 0.0;
      tmp.neg[v] = 1.0;
      out.d_neg[v] = Pass<ProbabilitySemiring>(*this, tmp, s).root_value(r);
      tmp.pos[v] = p;
      tmp.neg[v] = q;
    }
  }
  return out;
}

}  // namespace strata::prob
