// Formula -> BDD compilation and variable-order heuristics (see strata/prob/bdd.hpp).
#include <algorithm>
#include <cmath>
#include <numeric>

#include "strata/prob/bdd.hpp"

namespace strata::prob {

using Kind = Formula::Kind;

Bdd BddManager::build(const Formula& f, Formula::Node root) {
  return std::move(build(f, std::span<const Formula::Node>(&root, 1))[0]);
}

std::vector<Bdd> BddManager::build(const Formula& f, std::span<const Formula::Node> roots) {
  while (num_vars() < f.num_vars()) new_var();
  if (roots.empty()) return {};
  Formula::Node top = 0;
  for (Formula::Node r : roots) {
    if (r >= f.size()) throw std::out_of_range("strata::prob::BddManager::build: no such formula node");
    top = std::max(top, r);
  }
  // uses[n]: references to n from reachable parents and from the root list. Children have
  // smaller ids than parents, so one descending pass sees every parent before its children.
  std::vector<uint32_t> uses(static_cast<size_t>(top) + 1, 0);
  for (Formula::Node r : roots) ++uses[r];
  for (size_t n = uses.size(); n-- > 0;)
    if (uses[n] > 0)
      for (Formula::Node c : f.children(static_cast<Formula::Node>(n))) ++uses[c];

  std::vector<Bdd> val(uses.size());
  std::vector<Bdd> args;
  for (size_t n = 0; n < uses.size(); ++n) {
    if (uses[n] == 0) continue;
    const auto node = static_cast<Formula::Node>(n);
    const auto kids = f.children(node);
    switch (f.kind(node)) {
      case Kind::False: val[n] = bdd_false(); break;
      case Kind::True: val[n] = bdd_true(); break;
      case Kind::Var: val[n] = var(f.var_of(node)); break;
      case Kind::Not: val[n] = ~val[kids[0]]; break;
      case Kind::And:
      case Kind::Or:
        args.clear();
        for (Formula::Node c : kids) args.push_back(val[c]);
        val[n] = f.kind(node) == Kind::And ? conj(args) : disj(args);
        args.clear();
        break;
    }
    for (Formula::Node c : kids)
      if (--uses[c] == 0) val[c] = Bdd();
    // A safe point (no operation in flight, every intermediate result is a handle).
    if (auto_reorder_ && live_ >= reorder_threshold_) {
      reorder();
      reorder_threshold_ = std::max(reorder_min_, 2 * live_);
    }
  }
  std::vector<Bdd> out;
  out.reserve(roots.size());
  for (Formula::Node r : roots) out.push_back(val[r]);
  return out;
}

namespace {

// Reachable non-constant nodes in depth-first pre-order (children left to right), each once.
std::vector<Formula::Node> dfs_preorder(const Formula& f, std::span<const Formula::Node> roots) {
  std::vector<Formula::Node> out;
  std::vector<uint8_t> seen(f.size(), 0);
  std::vector<Formula::Node> stack;
  for (auto it = roots.rbegin(); it != roots.rend(); ++it) stack.push_back(*it);
  while (!stack.empty()) {
    const Formula::Node n = stack.back();
    stack.pop_back();
    if (seen[n]) continue;
    seen[n] = 1;
    if (n == Formula::kFalse || n == Formula::kTrue) continue;
    out.push_back(n);
    const auto kids = f.children(n);
    for (size_t i = kids.size(); i-- > 0;)
      if (!seen[kids[i]]) stack.push_back(kids[i]);
  }
  return out;
}

// Variables in order of first appearance in `nodes`, then the others in index order.
std::vector<Var> vars_in_order(const Formula& f, const std::vector<Formula::Node>& nodes) {
  std::vector<Var> order;
  std::vector<uint8_t> seen(f.num_vars(), 0);
  for (Formula::Node n : nodes) {
    if (f.kind(n) != Kind::Var) continue;
    const Var v = f.var_of(n);
    if (!seen[v]) {
      seen[v] = 1;
      order.push_back(v);
    }
  }
  for (Var v = 0; v < f.num_vars(); ++v)
    if (!seen[v]) order.push_back(v);
  return order;
}

// FORCE (Aloul, Markov, Sakallah 2003) on the circuit: vertices are the reachable gates and
// variables, each gate with its children is a hyperedge (the gate's Tseitin clauses). Each
// round moves every vertex to the mean centre of gravity of its hyperedges and re-ranks; the
// placement with the smallest total span is kept. Starts from the DFS pre-order.
std::vector<Var> force_order(const Formula& f, std::span<const Formula::Node> roots) {
  std::vector<Formula::Node> verts = dfs_preorder(f, roots);
  const size_t nv = verts.size();
  if (nv < 3) return vars_in_order(f, verts);
  std::vector<uint32_t> index(f.size(), 0);  // node -> vertex index + 1
  for (size_t i = 0; i < nv; ++i) index[verts[i]] = static_cast<uint32_t>(i + 1);
  // Hyperedges as flat member lists.
  std::vector<uint32_t> edge_start{0}, members;
  for (size_t i = 0; i < nv; ++i) {
    const auto kids = f.children(verts[i]);
    if (kids.empty()) continue;
    members.push_back(static_cast<uint32_t>(i));
    for (Formula::Node c : kids)
      if (index[c] != 0) members.push_back(index[c] - 1);
    if (members.size() - edge_start.back() < 2) {
      members.resize(edge_start.back());
      continue;
    }
    edge_start.push_back(static_cast<uint32_t>(members.size()));
  }
  const size_t ne = edge_start.size() - 1;
  std::vector<double> pos(nv), sum(nv), cnt(nv);
  std::iota(pos.begin(), pos.end(), 0.0);
  auto span_of = [&](const std::vector<double>& p) {
    double total = 0;
    for (size_t e = 0; e < ne; ++e) {
      double lo = p[members[edge_start[e]]], hi = lo;
      for (uint32_t k = edge_start[e] + 1; k < edge_start[e + 1]; ++k) {
        lo = std::min(lo, p[members[k]]);
        hi = std::max(hi, p[members[k]]);
      }
      total += hi - lo;
    }
    return total;
  };
  std::vector<double> best = pos;
  double best_span = span_of(pos);
  std::vector<uint32_t> rank(nv);
  const int max_rounds = 10 + 2 * static_cast<int>(std::log2(static_cast<double>(nv)));
  int stale = 0;
  for (int round = 0; round < max_rounds && stale < 3; ++round) {
    std::fill(sum.begin(), sum.end(), 0.0);
    std::fill(cnt.begin(), cnt.end(), 0.0);
    for (size_t e = 0; e < ne; ++e) {
      double cog = 0;
      for (uint32_t k = edge_start[e]; k < edge_start[e + 1]; ++k) cog += pos[members[k]];
      cog /= static_cast<double>(edge_start[e + 1] - edge_start[e]);
      for (uint32_t k = edge_start[e]; k < edge_start[e + 1]; ++k) {
        sum[members[k]] += cog;
        cnt[members[k]] += 1;
      }
    }
    for (size_t i = 0; i < nv; ++i)
      if (cnt[i] > 0) sum[i] /= cnt[i];
      else sum[i] = pos[i];
    std::iota(rank.begin(), rank.end(), 0u);
    std::stable_sort(rank.begin(), rank.end(), [&](uint32_t a, uint32_t b) { return sum[a] < sum[b]; });
    for (size_t r = 0; r < nv; ++r) pos[rank[r]] = static_cast<double>(r);
    const double s = span_of(pos);
    if (s < best_span * 0.999) {
      best_span = s;
      best = pos;
      stale = 0;
    } else {
      ++stale;
    }
  }
  std::vector<uint32_t> by_pos(nv);
  std::iota(by_pos.begin(), by_pos.end(), 0u);
  std::sort(by_pos.begin(), by_pos.end(), [&](uint32_t a, uint32_t b) { return best[a] < best[b]; });
  std::vector<Formula::Node> placed;
  placed.reserve(nv);
  for (uint32_t i : by_pos) placed.push_back(verts[i]);
  return vars_in_order(f, placed);
}

}  // namespace

std::vector<Var> variable_order(const Formula& f, std::span<const Formula::Node> roots, OrderHeuristic h) {
  for (Formula::Node r : roots)
    if (r >= f.size()) throw std::out_of_range("strata::prob::variable_order: no such formula node");
  switch (h) {
    case OrderHeuristic::Natural: {
      std::vector<Var> order(f.num_vars());
      std::iota(order.begin(), order.end(), 0u);
      return order;
    }
    case OrderHeuristic::Dfs: return vars_in_order(f, dfs_preorder(f, roots));
    case OrderHeuristic::Force: return force_order(f, roots);
  }
  return {};
}

}  // namespace strata::prob
