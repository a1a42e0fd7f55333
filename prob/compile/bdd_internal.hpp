// Internal constants and hashes shared by the BddManager sources (not installed).
#pragma once

#include <cstddef>
#include <cstdint>

namespace strata::prob::detail {

constexpr uint32_t kTrue = 0;    // edge to the terminal
constexpr uint32_t kFalse = 1;   // its complement
constexpr uint32_t kNil = 0xFFFFFFFFu;
constexpr uint32_t kTermLevel = 0xFFFFFFFFu;
constexpr uint32_t kFreeLevel = 0xFFFFFFFEu;
// Binary operations store a tag in the third cache-key slot; tags are never valid edges.
constexpr uint32_t kTagBase = 0xFFFFFFF0u;
constexpr uint32_t kMaxNodes = 0x7FFFFFF0u;  // node indices stay below, edges below kTagBase

enum Op : uint8_t { kAnd, kXor, kIte, kExists, kRestrict };
constexpr uint32_t tag(Op op) { return kTagBase + op; }

constexpr unsigned kInitialCacheLog2 = 14;
constexpr size_t kInitialBuckets = 16;  // per level
// Depth up to which AND / XOR recurse on the C++ stack (about 80 bytes per level); deeper
// subproblems go to the iterative engine.
constexpr unsigned kMaxRecursion = 256;
constexpr uint64_t kDeadlineMask = 0xFFF;

// Unique-table hash of a node's children (the level selects the subtable).
inline uint64_t hash_pair(uint32_t a, uint32_t b) {
  return ((static_cast<uint64_t>(a) << 32) | b) * 0x9E3779B97F4A7C15ull;
}

// Computed-table hash of an operation's key.
inline uint64_t hash_triple(uint32_t f, uint32_t g, uint32_t h) {
  uint64_t x = f + static_cast<uint64_t>(g) * 0xC2B2AE3D27D4EB4Full + static_cast<uint64_t>(h) * 0x165667B19E3779F9ull;
  x ^= x >> 29;
  return x * 0x9E3779B97F4A7C15ull;
}

}  // namespace strata::prob::detail
