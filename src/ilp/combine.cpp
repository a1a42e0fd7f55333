#include "combine.hpp"

#include <algorithm>
#include <numeric>

namespace strata::ilp::detail {

namespace {

// The combiners' answer: the chosen items in increasing order, the cost, and whether the search
// was exhaustive.
CombineResult make_result(bool found, std::vector<int> items, double cost, bool stopped, uint64_t nodes) {
  CombineResult r;
  r.found = found;
  r.items = std::move(items);
  std::sort(r.items.begin(), r.items.end());
  r.cost = cost;
  r.complete = !stopped;
  r.nodes = nodes;
  return r;
}

class Cover {
 public:
  Cover(const std::vector<CoverItem>& items, uint32_t npos, const AcceptFn& accept, const StopFn& stop)
      : items_(items), npos_(npos), accept_(accept), stop_(stop), by_elem_(npos), minsize_(npos, 1 << 30) {
    for (size_t k = 0; k < items.size(); ++k)
      items[k].pos.each([&](uint32_t e) {
        by_elem_[e].push_back(int(k));
        minsize_[e] = std::min(minsize_[e], items[k].size);
      });
    for (auto& v : by_elem_)
      std::sort(v.begin(), v.end(), [&](int a, int b) {
        if (items_[a].size != items_[b].size) return items_[a].size < items_[b].size;
        uint32_t ca = items_[a].pos.count(), cb = items_[b].pos.count();
        if (ca != cb) return ca > cb;
        return a < b;
      });
    // reach[e]: every positive some item covering e also covers (for the packing bound).
    if (uint64_t(npos) * npos <= uint64_t(1) << 28) {
      reach_.assign(npos, Bits(npos));
      for (uint32_t e = 0; e < npos; ++e)
        for (int k : by_elem_[e]) reach_[e] |= items[k].pos;
    }
  }

  CombineResult solve(int bound) {
    best_ = bound;
    Bits all(npos_);
    for (uint32_t e = 0; e < npos_; ++e) all.set(e);
    for (uint32_t e = 0; e < npos_; ++e)
      if (by_elem_[e].empty()) return result();  // some positive is covered by nothing
    std::vector<int> chosen;
    dfs(all, 0, chosen);
    return result();
  }

 private:
  const std::vector<CoverItem>& items_;
  uint32_t npos_;
  const AcceptFn& accept_;
  const StopFn& stop_;
  std::vector<std::vector<int>> by_elem_;
  std::vector<int> minsize_;
  std::vector<Bits> reach_;
  int best_ = 0;
  std::vector<int> best_items_;
  bool found_ = false, stopped_ = false;
  uint64_t nodes_ = 0;

  CombineResult result() const { return make_result(found_, best_items_, best_, stopped_, nodes_); }

  // A lower bound on the size still needed to cover `unc`, and the element to branch on.
  int bound_and_pick(const Bits& unc, uint32_t& pick) const {
    size_t fewest = SIZE_MAX;
    int lb = 0;
    unc.each([&](uint32_t e) {
      size_t n = by_elem_[e].size();
      if (n < fewest || (n == fewest && minsize_[e] > minsize_[pick])) {
        fewest = n;
        pick = e;
      }
      lb = std::max(lb, minsize_[e]);
    });
    if (reach_.empty()) return lb;
    // Packing: elements no item covers two of need distinct items.
    std::vector<uint32_t> es;
    unc.each([&](uint32_t e) { es.push_back(e); });
    std::stable_sort(es.begin(), es.end(), [&](uint32_t a, uint32_t b) { return minsize_[a] > minsize_[b]; });
    Bits blocked(npos_);
    int pack = 0;
    for (uint32_t e : es) {
      if (blocked.test(e)) continue;
      pack += minsize_[e];
      blocked |= reach_[e];
    }
    return std::max(lb, pack);
  }

  void dfs(const Bits& unc, int cost, std::vector<int>& chosen) {
    if (stopped_) return;
    if ((++nodes_ & 1023) == 0 && stop_ && stop_()) {
      stopped_ = true;
      return;
    }
    if (unc.none()) {
      if (cost < best_ && (!accept_ || accept_(chosen))) {
        best_ = cost;
        best_items_ = chosen;
        found_ = true;
      }
      return;
    }
    uint32_t pick = unc.first();
    int lb = bound_and_pick(unc, pick);
    if (cost + lb >= best_) return;
    for (int k : by_elem_[pick]) {
      const CoverItem& it = items_[k];
      if (cost + it.size + (unc.count_minus(it.pos) ? 2 : 0) >= best_) continue;
      Bits next = unc;
      next.minus(it.pos);
      chosen.push_back(k);
      dfs(next, cost + it.size, chosen);
      chosen.pop_back();
      if (stopped_) return;
    }
  }
};

class Mdl {
 public:
  Mdl(const std::vector<CoverItem>& items, const std::vector<double>& pw, const std::vector<double>& nw,
      const AcceptFn& accept, const StopFn& stop)
      : items_(items), pw_(pw), nw_(nw), accept_(accept), stop_(stop) {
    order_.resize(items.size());
    std::iota(order_.begin(), order_.end(), 0);
    auto gain = [&](int k) { return weight(items_[k].pos, pw_) - weight(items_[k].neg, nw_) - items_[k].size; };
    std::stable_sort(order_.begin(), order_.end(), [&](int a, int b) { return gain(a) > gain(b); });
    uint32_t np = uint32_t(pw.size());
    suffix_.assign(order_.size() + 1, Bits(np));
    for (size_t i = order_.size(); i-- > 0;) {
      suffix_[i] = suffix_[i + 1];
      suffix_[i] |= items_[order_[i]].pos;
    }
    total_pos_ = 0;
    for (double w : pw) total_pos_ += w;
  }

  CombineResult solve(double bound) {
    best_ = bound;
    Bits p(uint32_t(pw_.size())), n(uint32_t(nw_.size()));
    std::vector<int> chosen;
    dfs(0, p, n, 0, 0, chosen);
    return make_result(found_, best_items_, best_, stopped_, nodes_);
  }

 private:
  const std::vector<CoverItem>& items_;
  const std::vector<double>& pw_;
  const std::vector<double>& nw_;
  const AcceptFn& accept_;
  const StopFn& stop_;
  std::vector<int> order_;
  std::vector<Bits> suffix_;
  double total_pos_ = 0;
  double best_ = 0;
  std::vector<int> best_items_;
  bool found_ = false, stopped_ = false;
  uint64_t nodes_ = 0;

  static double weight(const Bits& b, const std::vector<double>& w) {
    double s = 0;
    b.each([&](uint32_t i) { s += w[i]; });
    return s;
  }

  // covered: positives covered so far (weight cw); negs: negatives covered (weight nwsum).
  void dfs(size_t i, const Bits& covered, const Bits& negs, double cw, double cost_sn, std::vector<int>& chosen) {
    if (stopped_) return;
    if ((++nodes_ & 1023) == 0 && stop_ && stop_()) {
      stopped_ = true;
      return;
    }
    double cost = (total_pos_ - cw) + cost_sn;  // fn + (fp + size)
    if (cost < best_ - 1e-9 && (!accept_ || accept_(chosen))) {
      best_ = cost;
      best_items_ = chosen;
      found_ = true;
    }
    if (i == order_.size()) return;
    // Bound: fp + size so far, plus positives no remaining item can cover.
    Bits reach = covered;
    reach |= suffix_[i];
    double unreachable = total_pos_ - cw - weight(Bits(reach).minus(covered), pw_);
    if (cost_sn + unreachable >= best_ - 1e-9) return;
    const CoverItem& it = items_[order_[i]];
    Bits np = covered;
    np |= it.pos;
    double gain = weight(Bits(np).minus(covered), pw_);
    if (gain > 0) {
      Bits nn = negs;
      nn |= it.neg;
      double extra = weight(Bits(nn).minus(negs), nw_);
      chosen.push_back(order_[i]);
      dfs(i + 1, np, nn, cw + gain, cost_sn + it.size + extra, chosen);
      chosen.pop_back();
    }
    dfs(i + 1, covered, negs, cw, cost_sn, chosen);
  }
};

}  // namespace

CombineResult min_cover(const std::vector<CoverItem>& items, uint32_t npos, int bound, const AcceptFn& accept,
                        const StopFn& stop) {
  if (npos == 0) {
    CombineResult r;
    r.found = bound > 0;
    r.cost = 0;
    return r;
  }
  return Cover(items, npos, accept, stop).solve(bound);
}

CombineResult min_mdl(const std::vector<CoverItem>& items, const std::vector<double>& pos_w,
                      const std::vector<double>& neg_w, double bound, const AcceptFn& accept, const StopFn& stop) {
  return Mdl(items, pos_w, neg_w, accept, stop).solve(bound);
}

}  // namespace strata::ilp::detail
