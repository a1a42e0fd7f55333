// A map from BDD node index to uint32 for one traversal: open addressing with linear probing,
// sized to what the traversal reaches rather than to the manager (a traversal of a 50-node BDD
// in a manager of a million nodes costs 50 steps, not a million-entry clear).
#pragma once

#include <cstdint>
#include <vector>

namespace strata::prob::detail {

class NodeMap {
 public:
  static constexpr uint32_t kNone = 0xFFFFFFFFu;

  NodeMap() { keys_.assign(64, kNone), vals_.assign(64, kNone); }

  uint32_t get(uint32_t k) const {
    for (size_t i = hash(k);; i = (i + 1) & mask()) {
      if (keys_[i] == k) return vals_[i];
      if (keys_[i] == kNone) return kNone;
    }
  }
  void set(uint32_t k, uint32_t v) {
    if (2 * (size_ + 1) > keys_.size()) grow();
    size_t i = hash(k);
    while (keys_[i] != kNone && keys_[i] != k) i = (i + 1) & mask();
    if (keys_[i] == kNone) ++size_;
    keys_[i] = k, vals_[i] = v;
  }
  bool insert(uint32_t k) {  // as a set: true when k was not there
    if (get(k) != kNone) return false;
    set(k, 0);
    return true;
  }

 private:
  size_t mask() const { return keys_.size() - 1; }
  size_t hash(uint32_t k) const { return (uint64_t(k) * 0x9E3779B97F4A7C15ull >> 20) & mask(); }
  void grow() {
    std::vector<uint32_t> ok = std::move(keys_), ov = std::move(vals_);
    keys_.assign(ok.size() * 2, kNone), vals_.assign(ok.size() * 2, kNone);
    size_ = 0;
    for (size_t i = 0; i < ok.size(); ++i)
      if (ok[i] != kNone) set(ok[i], ov[i]);
  }
  std::vector<uint32_t> keys_, vals_;
  size_t size_ = 0;
};

}  // namespace strata::prob::detail
