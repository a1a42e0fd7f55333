// src/ilp/exset.hpp — sets of example indices (internal to strata::ilp).
//
// IdSet: a sorted vector of indices, memory proportional to the set (coverage of search nodes,
// which shrinks as clauses get more specific). Bits: a dense bitset (candidates in the combiner,
// where unions and subset tests dominate).
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

namespace strata::ilp::detail {

using IdSet = std::vector<uint32_t>;

inline IdSet all_ids(uint32_t n) {
  IdSet s(n);
  for (uint32_t i = 0; i < n; ++i) s[i] = i;
  return s;
}

inline IdSet intersect(const IdSet& a, const IdSet& b) {
  IdSet r;
  r.reserve(std::min(a.size(), b.size()));
  std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(r));
  return r;
}

inline IdSet unite(const IdSet& a, const IdSet& b) {
  IdSet r;
  r.reserve(a.size() + b.size());
  std::set_union(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(r));
  return r;
}

inline bool subset(const IdSet& a, const IdSet& b) { return std::includes(b.begin(), b.end(), a.begin(), a.end()); }

class Bits {
 public:
  Bits() = default;
  explicit Bits(uint32_t n) : n_(n), w_((n + 63) / 64, 0) {}
  static Bits of(const IdSet& s, uint32_t n) {
    Bits b(n);
    for (uint32_t i : s) b.set(i);
    return b;
  }
  uint32_t size() const { return n_; }
  void set(uint32_t i) { w_[i >> 6] |= uint64_t(1) << (i & 63); }
  void reset(uint32_t i) { w_[i >> 6] &= ~(uint64_t(1) << (i & 63)); }
  bool test(uint32_t i) const { return (w_[i >> 6] >> (i & 63)) & 1; }
  uint32_t count() const {
    uint32_t c = 0;
    for (uint64_t x : w_) c += uint32_t(__builtin_popcountll(x));
    return c;
  }
  bool none() const {
    for (uint64_t x : w_)
      if (x) return false;
    return true;
  }
  bool subset_of(const Bits& o) const {
    for (size_t i = 0; i < w_.size(); ++i)
      if (w_[i] & ~o.w_[i]) return false;
    return true;
  }
  bool intersects(const Bits& o) const {
    for (size_t i = 0; i < w_.size(); ++i)
      if (w_[i] & o.w_[i]) return true;
    return false;
  }
  /// |this & ~o|
  uint32_t count_minus(const Bits& o) const {
    uint32_t c = 0;
    for (size_t i = 0; i < w_.size(); ++i) c += uint32_t(__builtin_popcountll(w_[i] & ~o.w_[i]));
    return c;
  }
  uint32_t count_and(const Bits& o) const {
    uint32_t c = 0;
    for (size_t i = 0; i < w_.size(); ++i) c += uint32_t(__builtin_popcountll(w_[i] & o.w_[i]));
    return c;
  }
  Bits& operator|=(const Bits& o) {
    for (size_t i = 0; i < w_.size(); ++i) w_[i] |= o.w_[i];
    return *this;
  }
  Bits& operator&=(const Bits& o) {
    for (size_t i = 0; i < w_.size(); ++i) w_[i] &= o.w_[i];
    return *this;
  }
  Bits& minus(const Bits& o) {
    for (size_t i = 0; i < w_.size(); ++i) w_[i] &= ~o.w_[i];
    return *this;
  }
  bool operator==(const Bits& o) const { return w_ == o.w_; }
  /// Index of the first set bit, or size() when none.
  uint32_t first() const {
    for (size_t i = 0; i < w_.size(); ++i)
      if (w_[i]) return uint32_t(i * 64 + size_t(__builtin_ctzll(w_[i])));
    return n_;
  }
  template <class F>
  void each(F&& f) const {
    for (size_t i = 0; i < w_.size(); ++i)
      for (uint64_t x = w_[i]; x; x &= x - 1) f(uint32_t(i * 64 + size_t(__builtin_ctzll(x))));
  }
  const std::vector<uint64_t>& words() const { return w_; }

 private:
  uint32_t n_ = 0;
  std::vector<uint64_t> w_;
};

}  // namespace strata::ilp::detail
