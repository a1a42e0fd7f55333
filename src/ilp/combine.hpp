// src/ilp/combine.hpp — combining tested hypotheses into programs (internal to strata::ilp).
//
// min_cover: the smallest total size of items whose positive coverage covers every positive
// example (weighted set cover, solved exactly by branch and bound: branch on the uncovered
// example with the fewest covering items; bound by a packing of examples no single item covers
// together). This is Popper's combine stage for consistent clauses, whose union stays
// consistent.
//
// min_mdl: the subset of items minimising weighted false negatives + weighted false positives +
// total size (Popper's MDL objective, weighted), exactly: the instance is first reduced (useless
// and dominated items dropped, examples covered by the same items merged), then searched by
// branch and bound, bounding what the undecided items can still gain by their costliest member
// (see combine.cpp).
//
// Both accept an `accept` callback that may reject a selection (a recursive program combined
// with other clauses must be tested whole); rejected selections are skipped and the search goes
// on. Rejections must be closed under supersets (as the learner's are: adding clauses to a
// program that entails a negative does not undo that) (min_mdl drops dominated items only without one). Both stop early when `stop()` returns
// true and then report complete = false.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "exset.hpp"

namespace strata::ilp::detail {

struct CoverItem {
  Bits pos;   ///< positives covered
  Bits neg;   ///< negatives covered (min_mdl only)
  int size = 0;
};

struct CombineResult {
  bool found = false;
  std::vector<int> items;  ///< indices into the item list, ascending
  double cost = 0;         ///< total size (min_cover) or MDL score (min_mdl)
  bool complete = true;    ///< false when stopped early
  bool budget_hit = false; ///< min_mdl: stopped by max_work (not by stop())
  uint64_t nodes = 0;
};

using AcceptFn = std::function<bool(const std::vector<int>& items)>;
using StopFn = std::function<bool()>;

/// Smallest cover of all `npos` positives with total size < `bound`.
CombineResult min_cover(const std::vector<CoverItem>& items, uint32_t npos, int bound, const AcceptFn& accept,
                        const StopFn& stop);

/// Subset of items minimising sum of pos_w over uncovered positives + sum of neg_w over covered
/// negatives + total size, among selections with cost < `bound`. `max_work` (0: none) bounds the
/// branch and bound's work in candidate evaluations, a deterministic budget: when it is spent the
/// best selection found so far is returned with complete = false and budget_hit = true.
CombineResult min_mdl(const std::vector<CoverItem>& items, const std::vector<double>& pos_w,
                      const std::vector<double>& neg_w, double bound, const AcceptFn& accept, const StopFn& stop,
                      uint64_t max_work = 0);

}  // namespace strata::ilp::detail
