#include "combine.hpp"

#include <algorithm>
#include <map>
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

// The exact MDL combiner. min_mdl first shrinks the instance without changing its optimum:
//  - an item covering no more positive weight than its size never lowers the cost, nor does one
//    whose size and negatives alone (with the positives no item covers) reach the bound;
//  - without an accept callback, an item is dropped when another is no larger, covers every
//    positive it covers and no negative it does not (swapping it in is never worse);
//  - examples covered by the same items are merged into one, weighted by their sum, and
//    positives no item covers become a constant.
// Then a depth-first branch and bound over the items. At a node (chosen items S, covering
// positives P and negatives N; candidates R, the items not decided), a set T of candidates adds
//   size(T) + w(neg(T) \ N) - w(pos(T) \ P).
// Its gain is bounded by the costliest item of T, whose size and new negatives T pays at least:
// with a_k = size_k + w(neg_k \ N) and R_t the candidates with a_k <= t,
//   gain(T) <= max over t of [ w(pos(R_t) \ P) - t ].
// Branching is on the item attaining that maximum (included first, then excluded), which
// lowers the bound fastest; a greedy descent gives the first incumbent.
class Mdl {
 public:
  Mdl(const std::vector<CoverItem>& items, const std::vector<double>& pw, const std::vector<double>& nw,
      const AcceptFn& accept, const StopFn& stop)
      : accept_(accept), stop_(stop), items_(&items), pw_(&pw), nw_(&nw) {}

  uint64_t max_work_ = 0;  ///< candidate evaluations allowed, 0: no limit
  bool budget_hit_ = false;

  CombineResult solve(double bound) {
    const std::vector<CoverItem>& items = *items_;
    const std::vector<double>& pw = *pw_;
    Bits reach(uint32_t(pw.size()));
    for (const CoverItem& it : items) reach |= it.pos;
    for (uint32_t e = 0; e < pw.size(); ++e)
      if (!reach.test(e)) unreachable_ += pw[e];
    for (double w : pw) total_ += w;
    for (size_t k = 0; k < items.size(); ++k)
      if (weight(items[k].pos, pw) > items[k].size + kEps &&
          items[k].size + weight(items[k].neg, *nw_) + unreachable_ < bound - kEps)
        keep_.push_back(int(k));
    if (!accept_) drop_dominated();
    compress();
    constant_ = total_ - reach_w_;  // positives no kept item covers
    best_ = bound - constant_;
    std::vector<int> cand(it_.size());
    std::iota(cand.begin(), cand.end(), 0);
    greedy();
    if (!accept_) improve();
    if (!stopped_) dfs(cand, false, Bits(uint32_t(pw_c_.size())), Bits(uint32_t(nw_c_.size())), 0, 0);
    std::vector<int> out;
    for (int k : best_items_) out.push_back(keep_[size_t(k)]);
    CombineResult r = make_result(found_, out, best_ + constant_, stopped_, nodes_);
    r.budget_hit = budget_hit_;
    return r;
  }

 private:
  static constexpr double kEps = 1e-9;
  const AcceptFn& accept_;
  const StopFn& stop_;
  const std::vector<CoverItem>* items_ = nullptr;
  const std::vector<double>* pw_ = nullptr;
  const std::vector<double>* nw_ = nullptr;
  double unreachable_ = 0, total_ = 0, reach_w_ = 0, constant_ = 0;
  bool unit_ = false;  // every example weighs 1
  std::vector<int> keep_;                // original index of each compressed item
  std::vector<CoverItem> it_;            // the kept items over merged examples
  std::vector<double> pw_c_, nw_c_;      // weights of the merged examples
  double best_ = 0;
  std::vector<int> best_items_, chosen_, greedy_sel_;
  bool found_ = false, stopped_ = false;
  uint64_t nodes_ = 0, work_ = 0;

  static double weight(const Bits& b, const std::vector<double>& w) {
    double s = 0;
    b.each([&](uint32_t i) { s += w[i]; });
    return s;
  }
  /// w(a \ b) over the merged examples (a popcount when every example weighs 1).
  double weight_minus(const Bits& a, const Bits& b, const std::vector<double>& w) const {
    const auto& x = a.words();
    const auto& y = b.words();
    if (unit_) {
      uint64_t c = 0;
      for (size_t i = 0; i < x.size(); ++i) c += uint64_t(__builtin_popcountll(x[i] & ~y[i]));
      return double(c);
    }
    double s = 0;
    for (size_t i = 0; i < x.size(); ++i)
      for (uint64_t m = x[i] & ~y[i]; m; m &= m - 1) s += w[i * 64 + size_t(__builtin_ctzll(m))];
    return s;
  }

  // Drops each kept item another kept item dominates: no larger, covering every positive it
  // covers and no negative it does not (of equal ones, all but the first). Candidates come from
  // the items covering its positive covered by the fewest.
  void drop_dominated() {
    const std::vector<CoverItem>& items = *items_;
    std::vector<std::vector<uint32_t>> by(pw_->size());
    for (uint32_t i = 0; i < keep_.size(); ++i) items[size_t(keep_[i])].pos.each([&](uint32_t e) { by[e].push_back(i); });
    std::vector<int> kept;
    for (uint32_t i = 0; i < keep_.size(); ++i) {
      const CoverItem& b = items[size_t(keep_[i])];
      uint32_t rare = 0;
      size_t fewest = SIZE_MAX;
      b.pos.each([&](uint32_t e) {
        if (by[e].size() < fewest) {
          fewest = by[e].size();
          rare = e;
        }
      });
      bool dominated = false;
      for (uint32_t j : by[rare]) {
        if (j == i) continue;
        const CoverItem& a = items[size_t(keep_[j])];
        if (a.size <= b.size && a.neg.subset_of(b.neg) && b.pos.subset_of(a.pos)) {
          bool same = a.size == b.size && a.pos == b.pos && a.neg == b.neg;
          if (!same || j < i) {
            dominated = true;
            break;
          }
        }
      }
      if (!dominated) kept.push_back(keep_[i]);
    }
    keep_ = std::move(kept);
  }

  // Merges the examples covered by the same kept items into one, weighted by their sum. When
  // every example weighs 1 they are kept as they are instead: popcounts then beat the shorter
  // sets' weighted sums.
  void compress() {
    const std::vector<CoverItem>& items = *items_;
    it_.assign(keep_.size(), CoverItem());
    for (uint32_t i = 0; i < keep_.size(); ++i) it_[i].size = items[size_t(keep_[i])].size;
    unit_ = std::all_of(pw_->begin(), pw_->end(), [](double w) { return w == 1; }) &&
            std::all_of(nw_->begin(), nw_->end(), [](double w) { return w == 1; });
    if (unit_) {
      pw_c_ = *pw_;
      nw_c_ = *nw_;
      Bits u(uint32_t(pw_->size()));
      for (uint32_t i = 0; i < keep_.size(); ++i) {
        it_[i].pos = items[size_t(keep_[i])].pos;
        it_[i].neg = items[size_t(keep_[i])].neg;
        u |= it_[i].pos;
      }
      reach_w_ = u.count();
      return;
    }
    auto merge = [&](bool pos) {
      const std::vector<double>& w = pos ? *pw_ : *nw_;
      std::vector<double>& wout = pos ? pw_c_ : nw_c_;
      std::vector<std::vector<uint32_t>> by(w.size());  // kept items covering each example
      for (uint32_t i = 0; i < keep_.size(); ++i) {
        const CoverItem& c = items[size_t(keep_[i])];
        (pos ? c.pos : c.neg).each([&](uint32_t e) { by[e].push_back(i); });
      }
      std::map<std::vector<uint32_t>, uint32_t> group;
      std::vector<const std::vector<uint32_t>*> members;
      for (uint32_t e = 0; e < w.size(); ++e) {
        if (by[e].empty()) continue;
        auto [g, fresh] = group.try_emplace(by[e], uint32_t(wout.size()));
        if (fresh) {
          wout.push_back(0);
          members.push_back(&g->first);
        }
        wout[g->second] += w[e];
        if (pos) reach_w_ += w[e];
      }
      for (CoverItem& c : it_) (pos ? c.pos : c.neg) = Bits(uint32_t(wout.size()));
      for (uint32_t g = 0; g < members.size(); ++g)
        for (uint32_t i : *members[g]) (pos ? it_[i].pos : it_[i].neg).set(g);
    };
    merge(true);
    merge(false);
  }

  bool take(double cost) {
    if (cost >= best_ - kEps) return false;
    if (accept_) {
      std::vector<int> orig;
      for (int k : chosen_) orig.push_back(keep_[size_t(k)]);
      std::sort(orig.begin(), orig.end());
      if (!accept_(orig)) return false;
    }
    best_ = cost;
    best_items_ = chosen_;
    found_ = true;
    return true;
  }

  // The first incumbent: add the item lowering the cost most while one does.
  void greedy() {
    Bits P(uint32_t(pw_c_.size())), N(uint32_t(nw_c_.size()));
    double cw = 0, csn = 0;
    std::vector<bool> used(it_.size(), false);
    for (;;) {
      int bk = -1;
      double bg = kEps;
      for (size_t k = 0; k < it_.size(); ++k) {
        if (used[k]) continue;
        double g = weight_minus(it_[k].pos, P, pw_c_) - it_[k].size - weight_minus(it_[k].neg, N, nw_c_);
        if (g > bg) {
          bg = g;
          bk = int(k);
        }
      }
      if (bk < 0) break;
      const CoverItem& c = it_[size_t(bk)];
      cw += weight_minus(c.pos, P, pw_c_);
      csn += c.size + weight_minus(c.neg, N, nw_c_);
      P |= c.pos;
      N |= c.neg;
      used[size_t(bk)] = true;
      chosen_.push_back(bk);
      take(reach_w_ - cw + csn);
    }
    greedy_sel_ = chosen_;
    chosen_.clear();
  }

  // Improves the incumbent by local search before the branch and bound (a better first bound
  // prunes more, and a search stopped at its budget returns at least this). First a greedy fill
  // from each item alone, the best kept; then moves: a move drops one or two chosen items and
  // then adds, greedily, the item lowering the cost most while one does (so a general clause can
  // give way to several precise ones in one move); the best move is taken while it lowers the
  // cost. Each greedy step costs one evaluation per item, counted in the work budget. Only
  // without `accept` (every selection is a program).
  void improve() {
    std::vector<int> sel = found_ ? best_items_ : greedy_sel_;
    std::vector<bool> in(it_.size(), false);
    Bits P(uint32_t(pw_c_.size())), N(uint32_t(nw_c_.size()));
    // `base` and then the greedy's additions; `cost` their cost.
    auto refill = [&](std::vector<int> base, double& cost) {
      P.clear();
      N.clear();
      std::fill(in.begin(), in.end(), false);
      cost = reach_w_;  // every reachable positive uncovered
      auto add = [&](int k, double gain) {
        P |= it_[size_t(k)].pos;
        N |= it_[size_t(k)].neg;
        in[size_t(k)] = true;
        cost -= gain;
      };
      for (int k : base) {
        const CoverItem& c = it_[size_t(k)];
        add(k, weight_minus(c.pos, P, pw_c_) - c.size - weight_minus(c.neg, N, nw_c_));
      }
      for (;;) {
        work_ += it_.size();
        if (max_work_ && work_ > max_work_) {
          stopped_ = budget_hit_ = true;
          return base;
        }
        int bk = -1;
        double bg = kEps;
        for (size_t k = 0; k < it_.size(); ++k) {
          if (in[k]) continue;
          const CoverItem& c = it_[k];
          double g = weight_minus(c.pos, P, pw_c_) - c.size - weight_minus(c.neg, N, nw_c_);
          if (g > bg) {
            bg = g;
            bk = int(k);
          }
        }
        if (bk < 0) return base;
        add(bk, bg);
        base.push_back(bk);
      }
    };
    double cur = 0;
    sel = refill(sel, cur);
    // Multi-start: a greedy fill from each item alone (the greedy's first choice, the most
    // covering item, is often a general clause that more precise ones should replace).
    // At most half the work budget goes to it, so that the branch and bound keeps the rest.
    for (size_t k = 0; k < it_.size() && !stopped_; ++k) {
      if (max_work_ && work_ > max_work_ / 2) break;
      if (stop_ && (k & 15) == 0 && stop_()) {
        stopped_ = true;
        break;
      }
      double c = 0;
      std::vector<int> cand = refill({int(k)}, c);
      if (c < cur - kEps) {
        cur = c;
        sel = std::move(cand);
      }
    }

    for (int pass = 0; pass < 100 && !stopped_; ++pass) {
      double best_cost = cur - kEps;
      std::vector<int> best_sel;
      bool better = false;
      if (stop_ && stop_()) stopped_ = true;
      // Drop sel[r1] and sel[r2] (r2 == r1: sel[r1] alone), then refill.
      for (size_t r1 = 0; r1 < sel.size() && !stopped_; ++r1)
        for (size_t r2 = r1; r2 < sel.size() && !stopped_; ++r2) {
          std::vector<int> base;
          for (size_t q = 0; q < sel.size(); ++q)
            if (q != r1 && q != r2) base.push_back(sel[q]);
          double c = 0;
          std::vector<int> cand = refill(base, c);
          if (c < best_cost) {
            best_cost = c;
            best_sel = std::move(cand);
            better = true;
          }
        }
      if (!better) break;
      sel = std::move(best_sel);
      cur = best_cost;
      chosen_ = sel;
      take(cur);
      chosen_.clear();
    }
  }

  // cand: the undecided items, by increasing a_k when `sorted` (a_k changes only when an item
  // is included, so an excluding branch passes the order on).
  void dfs(const std::vector<int>& cand, bool sorted, const Bits& P, const Bits& N, double cw, double csn) {
    if (stopped_) return;
    work_ += cand.size() + 1;
    if (max_work_ && work_ > max_work_) {
      stopped_ = budget_hit_ = true;
      return;
    }
    if ((++nodes_ & 255) == 1 && stop_ && stop_()) {
      stopped_ = true;
      return;
    }
    double cost = reach_w_ - cw + csn;  // uncovered reachable positives + size + negatives
    take(cost);
    struct Cand {
      double a, pg;
      int k;
    };
    std::vector<Cand> cs;
    cs.reserve(cand.size());
    for (int k : cand) {
      const CoverItem& c = it_[size_t(k)];
      double pg = weight_minus(c.pos, P, pw_c_);
      if (pg <= c.size + kEps) continue;  // cannot lower the cost now, nor after more items
      cs.push_back({c.size + weight_minus(c.neg, N, nw_c_), pg, k});
    }
    if (cs.empty()) return;
    if (!sorted)
      std::sort(cs.begin(), cs.end(), [](const Cand& x, const Cand& y) { return x.a < y.a || (x.a == y.a && x.k < y.k); });
    Bits u = P;
    double max_gain = 0;
    size_t arg = 0;
    for (size_t o = 0; o < cs.size(); ++o) {
      u |= it_[size_t(cs[o].k)].pos;
      double g = weight_minus(u, P, pw_c_) - cs[o].a;
      if (g > max_gain) {
        max_gain = g;
        arg = o;
      }
    }
    if (cost - max_gain >= best_ - kEps) return;
    int k = cs[arg].k;
    std::vector<int> rest;
    rest.reserve(cs.size());
    for (const Cand& c : cs)
      if (c.k != k) rest.push_back(c.k);
    const CoverItem& c = it_[size_t(k)];
    {
      Bits p2 = P, n2 = N;
      p2 |= c.pos;
      n2 |= c.neg;
      chosen_.push_back(k);
      dfs(rest, false, p2, n2, cw + cs[arg].pg, csn + cs[arg].a);
      chosen_.pop_back();
    }
    dfs(rest, true, P, N, cw, csn);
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
                      const std::vector<double>& neg_w, double bound, const AcceptFn& accept, const StopFn& stop,
                      uint64_t max_work) {
  Mdl m(items, pos_w, neg_w, accept, stop);
  m.max_work_ = max_work;
  return m.solve(bound);
}

}  // namespace strata::ilp::detail
