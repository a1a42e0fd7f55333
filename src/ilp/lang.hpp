// src/ilp/lang.hpp — the hypothesis language, compiled from a Bias (internal to strata::ilp).
//
// A clause is its body: a set of literals over variables 0..nvars-1, of which 0..head_arity-1
// are the head's arguments in order (the head is always target(V0,...,Vn-1), as in Popper).
// Two clauses that differ only in the names of their body-only variables are the same clause;
// canonical_key() maps them to one key.
//
// Lang holds what the generator checks: types, directions, the bounds, the count constraints
// and bans of the bias. refine() lists the literals that may extend a clause so that every
// prefix of a clause is itself a clause of the search (inputs bound before use, each literal
// connected to what came before unless it has no inputs); valid() tells a clause that may be
// part of a program (Datalog heads, no singletons, head-connected, the bias constraints).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "strata/ilp/bias.hpp"

namespace strata::ilp::detail {

constexpr int kMaxArity = 8;
constexpr int kMaxVars = 32;

struct Lit {
  uint16_t pred = 0;  ///< index into Lang::preds
  uint8_t arity = 0;
  std::array<uint8_t, kMaxArity> v{};

  bool operator==(const Lit& o) const {
    if (pred != o.pred) return false;
    for (int i = 0; i < arity; ++i)
      if (v[i] != o.v[i]) return false;
    return true;
  }
  bool operator<(const Lit& o) const {
    if (pred != o.pred) return pred < o.pred;
    for (int i = 0; i < arity; ++i)
      if (v[i] != o.v[i]) return v[i] < o.v[i];
    return false;
  }
};

struct Clause {
  std::vector<Lit> body;  ///< in the order the generator built it (inputs bound before use)
  uint8_t nvars = 0;      ///< variables 0..nvars-1 occur (head variables always)
  int size() const { return 1 + int(body.size()); }
};

struct LPred {
  std::string name;
  int arity = 0;
  std::array<int16_t, kMaxArity> type{};  ///< type id per argument, -1 untyped
  uint32_t in_mask = 0;                   ///< bit i: argument i is an input
  bool has_dirs = false;
  bool is_head = false;                   ///< the head predicate called recursively
};

/// A count bound from CountConstraint, on one type or predicate id.
struct CountRule {
  int id = 0;
  Compare op = Compare::ne;
  int64_t value = 0;
  bool rejects(int64_t count) const;
  /// True when every count >= `count` is rejected (the clause cannot be extended into a valid one).
  bool dead(int64_t count) const;
};

struct VarInfo {
  std::array<int16_t, kMaxVars> type{};  ///< -1 unknown/untyped
  std::array<uint8_t, kMaxVars> occ{};   ///< occurrences in body literals
  uint32_t bound = 0;                    ///< vars bound (head inputs and body variables)
  int rec_lits = 0;
};

class Lang {
 public:
  explicit Lang(const Bias& b);

  const Bias& bias() const { return *bias_; }
  LPred head;
  std::vector<LPred> preds;  ///< body predicates; the recursive call last when recursion is on
  int rec_pred = -1;         ///< index of the recursive call in preds, or -1
  int head_arity = 0;
  int max_vars = 6, max_body = 6;
  bool datalog = true, singletons_ok = false, any_dirs = false;
  std::vector<std::string> type_names;
  std::vector<CountRule> type_counts, pred_counts;

  VarInfo info(const Clause& c) const;

  /// Calls emit(lit) for every literal that may extend `c` (see the header comment). `clause_index`
  /// is Popper's clause index for bans (0 non-recursive/base, >= 1 recursive); `allow_rec` lets
  /// the recursive call be added; `calls` < 0 lists the recursive call alone, > 0 all but it.
  template <class F>
  void refine(const Clause& c, int clause_index, bool allow_rec, F&& emit, int calls = 0) const;

  /// True when `c` may be a clause of a program (clause index as for refine()).
  bool valid(const Clause& c, int clause_index) const;
  /// True when no extension of `c` can be valid (a monotone bound is already broken).
  bool dead(const Clause& c, int clause_index) const;

  bool is_recursive(const Clause& c) const;

  /// The clauses one literal larger than those of `level` (refine() with `clause_index` and
  /// `allow_rec`), each once up to renaming, none dead, in generation order; stops adding once
  /// more than `max_clauses` (0: no bound) and returns false then.
  bool next_level(const std::vector<Clause>& level, int clause_index, bool allow_rec, std::vector<Clause>& next,
                  size_t max_clauses = 0) const;

  /// The canonical key of a clause: equal for clauses equal up to renaming body-only variables.
  std::string canonical_key(const Clause& c) const;
  void canonical_key(const Clause& c, std::string& out) const;
  /// `c` without its body literal `literal`, variables renumbered (in order of first occurrence)
  /// so that they stay 0..nvars-1.
  Clause without(const Clause& c, size_t literal) const;
  void without(const Clause& c, size_t literal, Clause& out) const;

  /// Body literal order for running `c`: with `ground_head` every head variable is bound (testing
  /// ground examples), else only the head's inputs (the order the program is printed in). Inputs
  /// are bound before use, the recursive call is delayed as long as possible.
  std::vector<int> exec_order(const Clause& c, bool ground_head) const;

 private:
  const Bias* bias_;
  bool literal_allowed(const Lit& l, int clause_index) const;
  bool rec_call_allowed(const Lit& l) const;
  void encode(const Clause& c, const std::array<uint8_t, kMaxVars>& map, std::string& out) const;
};

template <class F>
void Lang::refine(const Clause& c, int clause_index, bool allow_rec, F&& emit, int calls) const {
  if (int(c.body.size()) >= max_body) return;
  VarInfo vi = info(c);
  Lit lit;
  for (size_t pi = 0; pi < preds.size(); ++pi) {
    const LPred& p = preds[pi];
    if (p.is_head && (!allow_rec || vi.rec_lits > 0)) continue;
    if ((calls < 0 && !p.is_head) || (calls > 0 && p.is_head)) continue;
    lit.pred = uint16_t(pi);
    lit.arity = uint8_t(p.arity);
    // Depth-first over argument positions: an existing variable, or the next new one.
    int fresh = 0;
    uint32_t used = 0;
    auto rec = [&](auto&& self, int pos, bool connected) -> void {
      if (pos == p.arity) {
        if (!connected && (p.in_mask != 0 || !p.has_dirs) && p.arity > 0) return;
        for (const Lit& o : c.body)
          if (o == lit) return;
        if (!literal_allowed(lit, clause_index)) return;
        if (p.is_head && !rec_call_allowed(lit)) return;
        emit(lit);
        return;
      }
      bool input = p.has_dirs && ((p.in_mask >> pos) & 1);
      int16_t t = p.type[pos];
      for (int x = 0; x < c.nvars; ++x) {
        if ((used >> x) & 1) continue;
        if (input && !((vi.bound >> x) & 1)) continue;
        if (t >= 0 && vi.type[x] >= 0 && vi.type[x] != t) continue;
        lit.v[pos] = uint8_t(x);
        used |= 1u << x;
        self(self, pos + 1, true);
        used &= ~(1u << x);
      }
      if (!input && c.nvars + fresh < max_vars) {
        int x = c.nvars + fresh;
        lit.v[pos] = uint8_t(x);
        ++fresh;
        used |= 1u << x;
        self(self, pos + 1, connected);
        used &= ~(1u << x);
        --fresh;
      }
    };
    rec(rec, 0, false);
  }
}

}  // namespace strata::ilp::detail
