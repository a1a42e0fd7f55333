// src/ilp/exset.hpp — sets of example indices (internal to strata::ilp).
//
// IdSet: a sorted vector of indices (the examples a test found, built as it runs). Bits: a dense
// bitset (candidates in the combiner, where unions and subset tests dominate). ExSet: the
// coverage bounds the search holds for each clause, immutable and shared — a copy, or the result
// of an operation that leaves a set unchanged (a clause's bound equal to its generalisation's),
// shares the representation; a set is stored as sorted indices when small and as a bitset when
// more than 1/32 of the examples (so at most n/8 bytes); the bytes held are counted in an
// ExSet::Meter for the search's memory limit.
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>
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
  void clear() { std::fill(w_.begin(), w_.end(), 0); }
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

/// An immutable set of example indices below a universe size n (see the header comment).
class ExSet {
 public:
  /// Counts the bytes held by the sets made with it (shared representations once).
  struct Meter {
    size_t bytes = 0;
  };

  ExSet() = default;
  /// {0, ..., n-1}.
  static ExSet all(uint32_t n, Meter* m) {
    auto r = std::make_shared<Rep>(n, m);
    r->count = n;
    r->dense = true;
    r->words.assign((n + 63) / 64, ~uint64_t(0));
    if (n & 63) r->words.back() = (uint64_t(1) << (n & 63)) - 1;
    return ExSet(std::move(r));
  }
  /// The set of sorted, distinct indices `ids` (each < n).
  static ExSet of(const IdSet& ids, uint32_t n, Meter* m) {
    auto r = std::make_shared<Rep>(n, m);
    r->count = uint32_t(ids.size());
    if (dense_for(r->count, n)) {
      r->dense = true;
      r->words.assign((n + 63) / 64, 0);
      for (uint32_t i : ids) r->words[i >> 6] |= uint64_t(1) << (i & 63);
    } else {
      r->ids = ids;
    }
    return ExSet(std::move(r));
  }

  uint32_t size() const { return rep_ ? rep_->count : 0; }
  bool empty() const { return size() == 0; }
  /// True when both share one representation (then they are equal).
  bool same(const ExSet& o) const { return rep_ == o.rep_; }
  bool contains(uint32_t i) const {
    if (!rep_) return false;
    if (rep_->dense) return i < rep_->n && ((rep_->words[i >> 6] >> (i & 63)) & 1);
    return std::binary_search(rep_->ids.begin(), rep_->ids.end(), i);
  }
  /// Calls f(i) for each index in increasing order while it returns true; false when f stopped it.
  template <class F>
  bool each_while(F&& f) const {
    if (!rep_) return true;
    if (!rep_->dense) {
      for (uint32_t i : rep_->ids)
        if (!f(i)) return false;
      return true;
    }
    const std::vector<uint64_t>& w = rep_->words;
    for (size_t k = 0; k < w.size(); ++k)
      for (uint64_t x = w[k]; x; x &= x - 1)
        if (!f(uint32_t(k * 64 + size_t(__builtin_ctzll(x))))) return false;
    return true;
  }
  template <class F>
  void each(F&& f) const {
    each_while([&](uint32_t i) {
      f(i);
      return true;
    });
  }
  IdSet ids() const {
    IdSet v;
    v.reserve(size());
    each([&](uint32_t i) { v.push_back(i); });
    return v;
  }

  /// This set without the sorted indices `drop` (each in the set).
  ExSet minus(const IdSet& drop) const {
    if (drop.empty() || !rep_) return *this;
    if (!rep_->dense) {
      IdSet r;
      r.reserve(rep_->ids.size() - std::min(rep_->ids.size(), drop.size()));
      std::set_difference(rep_->ids.begin(), rep_->ids.end(), drop.begin(), drop.end(), std::back_inserter(r));
      return of(r, rep_->n, rep_->meter);
    }
    std::vector<uint64_t> w = rep_->words;
    uint32_t count = rep_->count;
    for (uint32_t i : drop) {
      uint64_t b = uint64_t(1) << (i & 63);
      if (w[i >> 6] & b) {
        w[i >> 6] &= ~b;
        --count;
      }
    }
    return from_words(std::move(w), count, rep_->n, rep_->meter);
  }

  friend ExSet intersect(const ExSet& a, const ExSet& b) {
    if (a.same(b) || !b.rep_) return b;
    if (!a.rep_) return a;
    const Rep &x = *a.rep_, &y = *b.rep_;
    if (x.dense && y.dense) {
      std::vector<uint64_t> w(x.words.size());
      uint32_t c = 0;
      for (size_t k = 0; k < w.size(); ++k) {
        w[k] = x.words[k] & y.words[k];
        c += uint32_t(__builtin_popcountll(w[k]));
      }
      if (c == x.count) return a;
      if (c == y.count) return b;
      return from_words(std::move(w), c, x.n, x.meter);
    }
    IdSet r;
    if (!x.dense && !y.dense) {
      r.reserve(std::min(x.ids.size(), y.ids.size()));
      std::set_intersection(x.ids.begin(), x.ids.end(), y.ids.begin(), y.ids.end(), std::back_inserter(r));
    } else {
      const ExSet& s = x.dense ? b : a;  // the sparse one
      const ExSet& d = x.dense ? a : b;
      r.reserve(s.size());
      for (uint32_t i : s.rep_->ids)
        if (d.contains(i)) r.push_back(i);
    }
    if (r.size() == x.count) return a;
    if (r.size() == y.count) return b;
    return of(r, x.n, x.meter);
  }

  friend ExSet unite(const ExSet& a, const ExSet& b) {
    if (a.same(b) || !b.rep_) return a;
    if (!a.rep_) return b;
    const Rep &x = *a.rep_, &y = *b.rep_;
    if (!x.dense && !y.dense) {
      IdSet r;
      r.reserve(x.ids.size() + y.ids.size());
      std::set_union(x.ids.begin(), x.ids.end(), y.ids.begin(), y.ids.end(), std::back_inserter(r));
      if (r.size() == x.count) return a;
      if (r.size() == y.count) return b;
      return of(r, x.n, x.meter);
    }
    std::vector<uint64_t> w((x.n + 63) / 64, 0);
    for (const Rep* z : {&x, &y}) {
      if (z->dense) {
        for (size_t k = 0; k < w.size(); ++k) w[k] |= z->words[k];
      } else {
        for (uint32_t i : z->ids) w[i >> 6] |= uint64_t(1) << (i & 63);
      }
    }
    uint32_t c = 0;
    for (uint64_t v : w) c += uint32_t(__builtin_popcountll(v));
    if (c == x.count) return a;
    if (c == y.count) return b;
    return from_words(std::move(w), c, x.n, x.meter);
  }

  /// Bytes of a set of `count` of `n` indices in its representation.
  static size_t bytes_for(uint32_t count, uint32_t n) {
    return sizeof(Rep) + 16 + (dense_for(count, n) ? (size_t(n) + 63) / 64 * 8 : size_t(count) * 4);
  }

 private:
  struct Rep {
    uint32_t n = 0, count = 0;
    bool dense = false;
    Meter* meter = nullptr;
    size_t charged = 0;
    IdSet ids;                   ///< sparse: the indices, sorted
    std::vector<uint64_t> words;  ///< dense: bit i of word i/64
    Rep(uint32_t n_, Meter* m) : n(n_), meter(m) {}
    Rep(const Rep&) = delete;
    Rep& operator=(const Rep&) = delete;
    ~Rep() {
      if (meter) meter->bytes -= charged;
    }
  };
  std::shared_ptr<Rep> rep_;

  explicit ExSet(std::shared_ptr<Rep> r) : rep_(std::move(r)) {
    if (rep_->meter) {
      rep_->charged = sizeof(Rep) + 16 + rep_->ids.capacity() * 4 + rep_->words.capacity() * 8;
      rep_->meter->bytes += rep_->charged;
    }
  }
  static bool dense_for(uint32_t count, uint32_t n) { return uint64_t(count) * 32 > n; }
  static ExSet from_words(std::vector<uint64_t> w, uint32_t count, uint32_t n, Meter* m) {
    auto r = std::make_shared<Rep>(n, m);
    r->count = count;
    if (dense_for(count, n)) {
      r->dense = true;
      r->words = std::move(w);
    } else {
      r->ids.reserve(count);
      for (size_t k = 0; k < w.size(); ++k)
        for (uint64_t x = w[k]; x; x &= x - 1) r->ids.push_back(uint32_t(k * 64 + size_t(__builtin_ctzll(x))));
    }
    return ExSet(std::move(r));
  }
};

}  // namespace strata::ilp::detail
