// The combiners against exhaustive search: on random instances (sizes, overlapping coverage,
// weighted examples) min_mdl and min_cover must find the optimum of the objective they state,
// with and without an accept callback that rejects some selections.
#include <gtest/gtest.h>

#include <random>

#include "../../src/ilp/combine.hpp"

using strata::ilp::detail::AcceptFn;
using strata::ilp::detail::Bits;
using strata::ilp::detail::CoverItem;
using strata::ilp::detail::min_cover;
using strata::ilp::detail::min_mdl;

namespace {

struct Instance {
  std::vector<CoverItem> items;
  std::vector<double> pw, nw;
};

// Items drawn around a few "true" clauses, so that many overlap (near duplicates, as the
// learner's candidates do), plus some random ones.
Instance random_instance(std::mt19937& rng, int nitems, uint32_t np, uint32_t nn, bool weighted) {
  Instance in;
  std::uniform_real_distribution<double> u(0, 1);
  for (uint32_t i = 0; i < np; ++i) in.pw.push_back(weighted ? 0.25 + u(rng) : 1.0);
  for (uint32_t i = 0; i < nn; ++i) in.nw.push_back(weighted ? 0.25 + u(rng) : 1.0);
  std::vector<CoverItem> base;
  for (int b = 0; b < 3; ++b) {
    CoverItem c{Bits(np), Bits(nn), 2 + int(rng() % 3)};
    for (uint32_t i = 0; i < np; ++i)
      if (u(rng) < 0.4) c.pos.set(i);
    for (uint32_t i = 0; i < nn; ++i)
      if (u(rng) < 0.15) c.neg.set(i);
    base.push_back(c);
  }
  for (int k = 0; k < nitems; ++k) {
    CoverItem c{Bits(np), Bits(nn), 2 + int(rng() % 5)};
    if (k % 4 == 3) {
      for (uint32_t i = 0; i < np; ++i)
        if (u(rng) < 0.3) c.pos.set(i);
      for (uint32_t i = 0; i < nn; ++i)
        if (u(rng) < 0.3) c.neg.set(i);
    } else {
      const CoverItem& b = base[size_t(k) % base.size()];
      for (uint32_t i = 0; i < np; ++i)
        if (b.pos.test(i) ? u(rng) < 0.85 : u(rng) < 0.05) c.pos.set(i);
      for (uint32_t i = 0; i < nn; ++i)
        if (b.neg.test(i) ? u(rng) < 0.8 : u(rng) < 0.05) c.neg.set(i);
    }
    in.items.push_back(c);
  }
  return in;
}

double mdl_of(const Instance& in, uint32_t mask) {
  Bits p(uint32_t(in.pw.size())), n(uint32_t(in.nw.size()));
  double size = 0;
  for (size_t k = 0; k < in.items.size(); ++k)
    if (k < 32 && (mask >> k & 1)) {  // (a shift by 32 or more is undefined)
      p |= in.items[k].pos;
      n |= in.items[k].neg;
      size += in.items[k].size;
    }
  double cost = size;
  for (uint32_t i = 0; i < in.pw.size(); ++i)
    if (!p.test(i)) cost += in.pw[i];
  for (uint32_t i = 0; i < in.nw.size(); ++i)
    if (n.test(i)) cost += in.nw[i];
  return cost;
}

std::vector<int> members(uint32_t mask) {
  std::vector<int> v;
  for (int k = 0; k < 32; ++k)
    if (mask >> k & 1) v.push_back(k);
  return v;
}

// Rejects selections holding two items whose indices sum to a multiple of 5: the rejections are
// closed under supersets, as the learner's are (clauses added to a program that entails a
// negative still entail it).
bool pair_rule(const std::vector<int>& sel) {
  for (size_t i = 0; i < sel.size(); ++i)
    for (size_t j = i + 1; j < sel.size(); ++j)
      if ((sel[i] + sel[j]) % 5 == 0) return false;
  return true;
}

}  // namespace

TEST(MinMdl, EqualsExhaustiveSearchOnRandomInstances) {
  std::mt19937 rng(7);
  int nontrivial = 0;
  for (int trial = 0; trial < 300; ++trial) {
    bool weighted = trial % 2 == 1;
    bool with_accept = trial % 3 == 2;
    int n = 4 + int(rng() % 11);
    Instance in = random_instance(rng, n, 10 + uint32_t(rng() % 40), 5 + uint32_t(rng() % 30), weighted);
    double best = 1e300;
    uint32_t best_mask = 0;
    for (uint32_t m = 0; m < (1u << n); ++m) {
      if (with_accept && !pair_rule(members(m))) continue;
      double c = mdl_of(in, m);
      if (c < best - 1e-9) {
        best = c;
        best_mask = m;
      }
    }
    AcceptFn acc = with_accept ? AcceptFn(pair_rule) : AcceptFn();
    // Bounded by the empty program's cost, as the learner's first call is.
    double bound = mdl_of(in, 0);
    auto r = min_mdl(in.items, in.pw, in.nw, bound, acc, nullptr);
    ASSERT_TRUE(r.complete);
    if (best < bound - 1e-9) {
      ASSERT_TRUE(r.found) << "trial " << trial;
      EXPECT_NEAR(r.cost, best, 1e-6) << "trial " << trial;
      EXPECT_NEAR(mdl_of(in, [&] {
                    uint32_t m = 0;
                    for (int k : r.items) m |= 1u << k;
                    return m;
                  }()),
                  best, 1e-6)
          << "trial " << trial;
      if (with_accept) {
        EXPECT_TRUE(pair_rule(r.items));
      }
      nontrivial += __builtin_popcount(best_mask) >= 2;
    } else {
      EXPECT_FALSE(r.found) << "trial " << trial;
    }
  }
  EXPECT_GT(nontrivial, 50);  // the instances exercise combinations, not single items
}

TEST(MinMdl, HonoursTheBoundAndStops) {
  std::mt19937 rng(3);
  Instance in = random_instance(rng, 12, 40, 30, false);
  double best = 1e300;
  for (uint32_t m = 0; m < (1u << 12); ++m) best = std::min(best, mdl_of(in, m));
  // Nothing below the optimum exists.
  auto r = min_mdl(in.items, in.pw, in.nw, best, nullptr, nullptr);
  EXPECT_FALSE(r.found);
  EXPECT_TRUE(r.complete);
  // A stop at once reports an incomplete search.
  Instance big = random_instance(rng, 200, 300, 300, true);
  auto s = min_mdl(big.items, big.pw, big.nw, mdl_of(big, 0), nullptr, [] { return true; });
  EXPECT_FALSE(s.complete);
}

TEST(MinMdl, AWorkBudgetReturnsTheBestSoFarAndSaysSo) {
  std::mt19937 rng(5);
  Instance big = random_instance(rng, 40, 120, 120, false);
  double bound = mdl_of(big, 0);
  auto full = min_mdl(big.items, big.pw, big.nw, bound, nullptr, nullptr);
  ASSERT_TRUE(full.complete);
  ASSERT_TRUE(full.found);
  auto cut = min_mdl(big.items, big.pw, big.nw, bound, nullptr, nullptr, 1000);
  EXPECT_TRUE(cut.budget_hit);
  EXPECT_FALSE(cut.complete);
  ASSERT_TRUE(cut.found);  // the greedy incumbent at least
  EXPECT_GE(cut.cost, full.cost - 1e-9);
  // The same budget gives the same answer (the budget is work, not time).
  auto again = min_mdl(big.items, big.pw, big.nw, bound, nullptr, nullptr, 1000);
  EXPECT_EQ(again.items, cut.items);
  EXPECT_EQ(again.nodes, cut.nodes);
}

TEST(MinCover, EqualsExhaustiveSearchOnRandomInstances) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    int n = 3 + int(rng() % 10);
    Instance in = random_instance(rng, n, 6 + uint32_t(rng() % 20), 1, false);
    uint32_t np = uint32_t(in.pw.size());
    bool with_accept = trial % 2 == 1;
    int best = 1 << 30;
    for (uint32_t m = 0; m < (1u << n); ++m) {
      if (with_accept && !pair_rule(members(m))) continue;
      Bits p(np);
      int size = 0;
      for (int k = 0; k < n; ++k)
        if (m >> k & 1) {
          p |= in.items[size_t(k)].pos;
          size += in.items[size_t(k)].size;
        }
      if (p.count() == np) best = std::min(best, size);
    }
    AcceptFn acc = with_accept ? AcceptFn(pair_rule) : AcceptFn();
    auto r = min_cover(in.items, np, 1 << 20, acc, nullptr);
    if (best == 1 << 30) {
      EXPECT_FALSE(r.found) << "trial " << trial;
    } else {
      ASSERT_TRUE(r.found) << "trial " << trial;
      EXPECT_EQ(int(r.cost), best) << "trial " << trial;
    }
  }
}
