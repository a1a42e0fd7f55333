// Dynamic variable reordering by sifting (see BddManager::reorder in strata/prob/bdd.hpp).
//
// The primitive is the in-place swap of two adjacent levels i (variable x) and i+1 (y):
//   * y-nodes move up to level i unchanged;
//   * x-nodes that do not depend on y move down to level i+1 unchanged;
//   * an x-node F = x ? (y ? F11 : F10) : (y ? F01 : F00) is rewritten in place as
//     F = y ? (x ? F11 : F01) : (x ? F10 : F00), with the two x-nodes built (or found) at
//     level i+1.
// F keeps its index, so parents and handles are unaffected and every node keeps its function.
// Then-edges stay regular: F11 is a then-descendant of F's regular then-edge. During a
// reordering every node carries its number of parent edges (iref_); a node without parents
// and handles dies at once, and so, transitively, do its children.
#include <algorithm>
#include <numeric>

#include "bdd_internal.hpp"
#include "strata/prob/bdd.hpp"

namespace strata::prob {

using namespace detail;

namespace {
// Sifting considers at most this many variables per reorder() (the largest levels first).
constexpr size_t kMaxSiftedVars = 1000;
}  // namespace

void BddManager::insert(uint32_t i) {
  Subtable& st = subtables_[nodes_[i].level];
  const size_t k = hash_pair(nodes_[i].hi, nodes_[i].lo) >> st.shift;
  nodes_[i].next = st.buckets[k];
  st.buckets[k] = i;
  if (++st.count > st.buckets.size()) grow_subtable(st);
}

void BddManager::unlink(uint32_t i) {
  Subtable& st = subtables_[nodes_[i].level];
  uint32_t* link = &st.buckets[hash_pair(nodes_[i].hi, nodes_[i].lo) >> st.shift];
  while (*link != i) link = &nodes_[*link].next;
  *link = nodes_[i].next;
  --st.count;
}

// The node (level, hi, lo) with one more parent edge; new nodes count their own children.
uint32_t BddManager::swap_make(uint32_t lvl, uint32_t hi, uint32_t lo) {
  if (hi == lo) {
    ++iref_[hi >> 1];
    return hi;
  }
  const uint32_t comp = hi & 1;
  hi ^= comp;
  lo ^= comp;
  const Subtable& st = subtables_[lvl];
  for (uint32_t i = st.buckets[hash_pair(hi, lo) >> st.shift]; i != kNil; i = nodes_[i].next) {
    if (nodes_[i].hi == hi && nodes_[i].lo == lo) {
      ++iref_[i];
      return (i << 1) | comp;
    }
  }
  const uint32_t i = alloc();  // no collection while reordering
  if (iref_.size() < nodes_.size()) iref_.resize(nodes_.size(), 0);
  nodes_[i] = Node{lvl, hi, lo, kNil};
  insert(i);
  iref_[i] = 1;
  ++iref_[hi >> 1];
  ++iref_[lo >> 1];
  return (i << 1) | comp;
}

// Drops one parent edge of `node`; frees it (and, transitively, its children) when no
// parent and no handle is left.
void BddManager::swap_deref(uint32_t node) {
  if (node == 0 || --iref_[node] > 0 || refs_[node] > 0) return;
  std::vector<uint32_t>& stack = swap_scratch_[1];
  stack.clear();
  stack.push_back(node);
  while (!stack.empty()) {
    const uint32_t i = stack.back();
    stack.pop_back();
    unlink(i);
    for (uint32_t c : {nodes_[i].hi >> 1, nodes_[i].lo >> 1})
      if (c != 0 && --iref_[c] == 0 && refs_[c] == 0) stack.push_back(c);
    nodes_[i].level = kFreeLevel;
    nodes_[i].next = free_head_;
    free_head_ = i;
    --live_;
  }
}

// Swaps levels i and i+1. Returns false (and changes nothing) if the new nodes could exceed
// the node limit.
bool BddManager::swap_levels(uint32_t i) {
  const uint32_t j = i + 1;
  if (live_ + 2 * static_cast<size_t>(subtables_[i].count) > node_limit_) return false;
  std::vector<uint32_t>& dep = swap_scratch_[2];
  dep.clear();
  // The unique-table hash ignores the level, so the two subtables trade places wholesale:
  // y-nodes only need their level changed, and of the x-nodes only those depending on y
  // leave their table (to be rewritten at level i).
  std::swap(subtables_[i], subtables_[j]);
  {
    Subtable& sy = subtables_[i];
    size_t seen = 0;
    for (size_t b = 0; seen < sy.count; ++b)
      for (uint32_t k = sy.buckets[b]; k != kNil; k = nodes_[k].next, ++seen) nodes_[k].level = i;
  }
  {
    Subtable& sx = subtables_[j];
    const size_t total = sx.count;
    size_t seen = 0;
    for (size_t b = 0; seen < total; ++b) {
      uint32_t* link = &sx.buckets[b];
      while (*link != kNil) {
        const uint32_t k = *link;
        ++seen;
        // Children of an x-node now at level i are exactly the former y-nodes.
        if (nodes_[nodes_[k].hi >> 1].level == i || nodes_[nodes_[k].lo >> 1].level == i) {
          *link = nodes_[k].next;
          --sx.count;
          dep.push_back(k);
        } else {
          nodes_[k].level = j;
          link = &nodes_[k].next;
        }
      }
    }
  }
  auto cof = [&](uint32_t e, uint32_t& e1, uint32_t& e0) {
    const Node& n = nodes_[e >> 1];
    if (n.level == i) {
      e1 = n.hi ^ (e & 1);
      e0 = n.lo ^ (e & 1);
    } else {
      e1 = e0 = e;
    }
  };
  for (uint32_t k : dep) {
    const uint32_t f1 = nodes_[k].hi, f0 = nodes_[k].lo;
    uint32_t f11, f10, f01, f00;
    cof(f1, f11, f10);
    cof(f0, f01, f00);
    const uint32_t a = swap_make(j, f11, f01);  // regular: f11 is
    const uint32_t b = swap_make(j, f10, f00);
    nodes_[k].level = i;
    nodes_[k].hi = a;
    nodes_[k].lo = b;
    insert(k);
    swap_deref(f1 >> 1);
    swap_deref(f0 >> 1);
  }
  std::swap(var_at_[i], var_at_[j]);
  level_of_[var_at_[i]] = i;
  level_of_[var_at_[j]] = j;
  ++swaps_;
  if ((swaps_ & 63) == 0) check_deadline();
  return true;
}

// Moves variable v to the level (reachable by swaps that respect the limits) with the fewest
// live nodes: first towards the nearer end of the order, then to the other end, then back.
void BddManager::sift(Var v) {
  const uint32_t n = num_vars();
  uint32_t lvl = level_of_[v];
  size_t best = live_;
  uint32_t best_lvl = lvl;
  auto over = [&] { return static_cast<double>(live_) > max_growth_ * static_cast<double>(best); };
  auto note = [&] {
    if (live_ < best) {
      best = live_;
      best_lvl = lvl;
    }
  };
  auto down = [&] {
    while (lvl + 1 < n && !over() && swap_levels(lvl)) {
      ++lvl;
      note();
    }
  };
  auto up = [&] {
    while (lvl > 0 && !over() && swap_levels(lvl - 1)) {
      --lvl;
      note();
    }
  };
  if (n - 1 - lvl < lvl) {
    down();
    up();
  } else {
    up();
    down();
  }
  while (lvl < best_lvl && swap_levels(lvl)) ++lvl;
  while (lvl > best_lvl && swap_levels(lvl - 1)) --lvl;
}

size_t BddManager::reorder() {
  if (!frames_.empty() || !pending_.empty())
    throw std::logic_error("strata::prob::BddManager::reorder: an operation is in progress");
  collect();
  clear_cache();
  ++reorderings_;
  iref_.assign(nodes_.size(), 0);
  for (size_t i = 1; i < nodes_.size(); ++i) {
    if (nodes_[i].level == kFreeLevel) continue;
    ++iref_[nodes_[i].hi >> 1];
    ++iref_[nodes_[i].lo >> 1];
  }
  std::vector<Var> vars;
  for (uint32_t l = 0; l < num_vars(); ++l)
    if (subtables_[l].count > 0) vars.push_back(var_at_[l]);
  std::stable_sort(vars.begin(), vars.end(), [&](Var a, Var b) {
    return subtables_[level_of_[a]].count > subtables_[level_of_[b]].count;
  });
  if (vars.size() > kMaxSiftedVars) vars.resize(kMaxSiftedVars);
  reordering_ = true;
  try {
    for (Var v : vars) sift(v);
  } catch (...) {  // deadline: the order reached so far is consistent
    reordering_ = false;
    iref_.clear();
    throw;
  }
  reordering_ = false;
  iref_.clear();
  iref_.shrink_to_fit();
  for (auto& v : swap_scratch_) {  // scratch of swap_levels / swap_deref
    v.clear();
    v.shrink_to_fit();
  }
  gc_threshold_ = std::min(node_limit_, std::max(gc_min_, 2 * live_));
  return live_;
}

}  // namespace strata::prob
