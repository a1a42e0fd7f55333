// strata/prob/bdd.hpp — strata's knowledge compiler: reduced ordered BDDs with complement edges.
//
// A BddManager owns a forest of BDD nodes over variables 0..num_vars()-1 in a variable order
// fixed by the caller (level 0 is the top). Functions are referred to by Bdd handles (RAII:
// copying a handle keeps its function alive, dropping the last handle makes it garbage).
// Together with WmcCircuit (strata/prob/wmc.hpp) it is the compile-once / evaluate-many
// back end of ProbLog-style inference: the grounder produces a Formula, build() compiles it,
// and the circuit is evaluated under any number of weight vectors and semirings.
//
// Usage:
//
//   #include "strata/prob/bdd.hpp"
//   #include "strata/prob/wmc.hpp"
//   using namespace strata::prob;
//
//   Formula f;                                     // 0.3::a. 0.6::b. q :- a. q :- b.
//   Formula::Node q = f.disj({f.var(0), f.var(1)});
//   BddManager mgr(f.num_vars(), BddOptions{.order = variable_order(f, {q}, OrderHeuristic::Force)});
//   Bdd bdd = mgr.build(f, q);
//   WmcCircuit circuit(bdd);                       // compile once ...
//   double p = circuit.evaluate(probability_weights({0.3, 0.6}))[0];   // ... 0.72
//   double p2 = circuit.evaluate(probability_weights({0.5, 0.5}))[0];  // ... evaluate many: 0.75
//
// Representation. Nodes are 16 bytes (level, then-edge, else-edge, chain link) in one vector;
// an edge is a 32-bit value `node_index << 1 | complement`. Node 0 is the only terminal (true);
// false is its complement. Normal form: a node's then-edge is never complemented, so every
// Boolean function has exactly one edge (canonicity: f == g as functions iff the handles
// compare equal). Unique table: one chained hash table per level. Computed table: a lossy,
// direct-mapped cache keyed by (operation, normalised operands), CUDD style (commutative
// operands ordered, complements pulled out of XOR, ITE standard triples).
//
// Bounded recursion. AND and XOR, the operations formula compilation spends its time in,
// recurse on the C++ stack to a depth of at most 256 levels (about 32 KiB) and hand deeper
// subproblems to an iterative engine with an explicit heap stack; every other operation
// (ITE, quantification, restriction, traversal, garbage collection, reordering, evaluation)
// is iterative from the start. BDDs with hundreds of thousands of levels are therefore fine
// on small thread stacks (the tests run 10,000-level BDDs on a 256 KiB thread).
//
// Memory. Dead nodes (unreachable from live handles) are collected when the number of live
// nodes reaches a threshold (BddOptions::gc_threshold, then twice the survivors); collection
// can also run in the middle of an operation, whose intermediate results are roots.
// BddOptions::node_limit bounds the number of live nodes: an operation that would need more
// (after collecting garbage, and with less than 1/16 of the limit free) throws LimitExceeded
// naming "node_limit". An optional deadline (set_deadline) bounds time the same way
// ("deadline"). After either exception the manager and all existing handles remain valid;
// the partial results become garbage. The computed table grows with the node count up to
// 2^max_cache_log2 entries; hit rates on the benchmarks do not improve beyond 2^18 entries,
// while memory latency grows, hence the default cap of 2^20 (16 MiB).
//
// Threads. A manager and its handles belong to one thread at a time; distinct managers share
// nothing (no globals, no static state) and may be used concurrently. A WmcCircuit is an
// immutable snapshot that may be evaluated from any number of threads at once.
//
// Variable order. The caller fixes it (BddOptions::order, level -> variable). For formulas,
// variable_order() offers Natural (index order), Dfs (first appearance in a depth-first
// left-to-right traversal from the roots, the order ProbLog-style grounders tend to produce)
// and Force (the FORCE hypergraph-placement heuristic of Aloul, Markov and Sakallah, run on
// the circuit's gates and variables and started from the Dfs order). No static heuristic is
// best everywhere (bench/bdd_bench.cpp): on unrolled reachability Force <= Dfs < Natural
// (4x4 grid: 200 / 261 / 285 nodes; random 14-node graph: 395 / 390 / 2210), but on a flat
// DNF of grid paths Dfs and Force follow the first path and lose to a row-major Natural
// order (5544 vs 285 nodes). Force is the suggested default for grounder output.
//
// Reordering. reorder() sifts the variables in place (handles stay valid). After a build it
// is cheap and shrinks the circuit for later evaluations (4x4 grid: 200 -> 143 nodes in
// about 1 ms; 5x5: 1499 -> 947 in about 25 ms). BddOptions::auto_reorder also sifts during
// build() whenever the node count doubles; that rescues bad orders (grid-path DNF in Dfs
// order: 5544 -> 839) but multiplies compile time by 5-15x on the benchmarks, so it is off
// by default.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "strata/logic/error.hpp"

#include "strata/prob/formula.hpp"

namespace strata::prob {

/// Base of the knowledge compiler's errors.
class CompileError : public Error {
 public:
  using Error::Error;
};

/// A resource limit was hit: strata::LimitExceeded (strata/logic/error.hpp), limit() "nodes"
/// (value(): the node budget) or "time" (value(): the milliseconds the deadline gave, 0 if
/// unknown).
using LimitExceeded = strata::LimitExceeded;

/// Heuristics for a variable order computed from a formula (see the file comment).
enum class OrderHeuristic : uint8_t { Natural, Dfs, Force };

/// A variable order (level -> variable, a permutation of 0..f.num_vars()-1) for the part of
/// `f` reachable from `roots`; variables that do not occur come last, in index order.
std::vector<Var> variable_order(const Formula& f, std::span<const Formula::Node> roots, OrderHeuristic h);
inline std::vector<Var> variable_order(const Formula& f, std::initializer_list<Formula::Node> roots,
                                       OrderHeuristic h) {
  return variable_order(f, std::span<const Formula::Node>(roots.begin(), roots.size()), h);
}

struct BddOptions {
  /// level -> variable; must be a permutation of 0..num_vars-1. Empty: the identity.
  std::vector<Var> order;
  /// Maximum number of live internal nodes (capped at 2^31 - 16).
  size_t node_limit = size_t{1} << 24;
  /// Live-node count that triggers the first garbage collection.
  size_t gc_threshold = size_t{1} << 16;
  /// The computed table grows with the number of nodes up to 2^max_cache_log2 entries (16 B each).
  unsigned max_cache_log2 = 20;
  /// Dynamic reordering: build() runs reorder() between gates whenever the live-node count
  /// has reached reorder_threshold (which then becomes twice the count after reordering).
  bool auto_reorder = false;
  size_t reorder_threshold = size_t{1} << 12;
  /// Sifting moves a variable no further in one direction once the node count exceeds
  /// max_growth times the best count seen for that variable.
  double max_growth = 1.2;
};

class BddManager;

/// A handle to a Boolean function in a BddManager. A default-constructed handle is null
/// (belongs to no manager); operations on null handles throw std::invalid_argument, as do
/// binary operations on handles of different managers. Handles must not outlive their
/// manager.
class Bdd {
 public:
  Bdd() noexcept = default;
  Bdd(const Bdd& o) noexcept : m_(o.m_), e_(o.e_) { inc(); }
  Bdd(Bdd&& o) noexcept : m_(o.m_), e_(o.e_) { o.m_ = nullptr; }
  Bdd& operator=(const Bdd& o) noexcept;
  Bdd& operator=(Bdd&& o) noexcept;
  ~Bdd() { dec(); }

  bool is_null() const noexcept { return m_ == nullptr; }
  bool is_true() const noexcept { return m_ != nullptr && e_ == 0; }
  bool is_false() const noexcept { return m_ != nullptr && e_ == 1; }
  bool is_constant() const noexcept { return m_ != nullptr && e_ <= 1; }
  BddManager* manager() const noexcept { return m_; }
  /// The edge: node index * 2 + complement bit. Unique per function within a manager.
  uint32_t id() const noexcept { return e_; }

  /// The top variable (the variable of the root node). Throws std::logic_error on constants.
  Var var() const;
  /// The cofactors f|var()=1 and f|var()=0 (complement edges resolved).
  Bdd high() const;
  Bdd low() const;

  Bdd operator~() const;
  Bdd operator&(const Bdd& o) const;
  Bdd operator|(const Bdd& o) const;
  Bdd operator^(const Bdd& o) const;
  Bdd& operator&=(const Bdd& o) { return *this = *this & o; }
  Bdd& operator|=(const Bdd& o) { return *this = *this | o; }
  Bdd& operator^=(const Bdd& o) { return *this = *this ^ o; }
  /// Same manager and same function.
  friend bool operator==(const Bdd& a, const Bdd& b) noexcept { return a.m_ == b.m_ && a.e_ == b.e_; }

  /// f|v=value.
  Bdd restrict(Var v, bool value) const;
  /// Value under a total assignment (indexed by variable; missing variables are false).
  bool eval(const std::vector<bool>& assignment) const;
  /// Number of nodes reachable from this function, the terminal included.
  size_t node_count() const;
  /// Variables the function depends on, in level order.
  std::vector<Var> support() const;
  std::string to_dot() const;

 private:
  friend class BddManager;
  friend class WmcCircuit;
  Bdd(BddManager* m, uint32_t e) noexcept : m_(m), e_(e) { inc(); }
  void inc() const noexcept;
  void dec() const noexcept;
  BddManager& mgr() const;

  BddManager* m_ = nullptr;
  uint32_t e_ = 0;
};

/// Owner of BDD nodes. Not copyable or movable (handles point to it).
class BddManager {
 public:
  struct Stats {
    size_t num_vars = 0;
    size_t live_nodes = 0;        ///< internal nodes currently allocated (live or not yet collected)
    size_t peak_live_nodes = 0;
    size_t node_capacity = 0;     ///< slots in the node vector
    size_t gc_runs = 0;
    size_t gc_freed = 0;          ///< nodes reclaimed by all collections
    size_t cache_entries = 0;
    uint64_t cache_lookups = 0;
    uint64_t cache_hits = 0;
    uint64_t steps = 0;           ///< recursion steps of all operations
    size_t reorderings = 0;       ///< calls of reorder(), automatic ones included
    uint64_t swaps = 0;           ///< adjacent-level swaps made by reordering
  };

  explicit BddManager(uint32_t num_vars = 0, BddOptions options = {});
  ~BddManager();
  BddManager(const BddManager&) = delete;
  BddManager& operator=(const BddManager&) = delete;

  uint32_t num_vars() const { return static_cast<uint32_t>(level_of_.size()); }
  /// A new variable, placed at the bottom of the order.
  Var new_var();
  uint32_t level_of(Var v) const { return level_of_.at(v); }
  Var var_at_level(uint32_t level) const { return var_at_.at(level); }
  /// level -> variable.
  const std::vector<Var>& order() const { return var_at_; }

  Bdd bdd_true() { return Bdd(this, 0); }
  Bdd bdd_false() { return Bdd(this, 1); }
  Bdd constant(bool value) { return Bdd(this, value ? 0 : 1); }
  Bdd var(Var v);
  Bdd literal(Lit l);
  /// Conjunction / disjunction of literals.
  Bdd cube(std::span<const Lit> lits);
  Bdd clause(std::span<const Lit> lits);
  Bdd at_most_one(std::span<const Var> vars);
  Bdd exactly_one(std::span<const Var> vars);

  Bdd ite(const Bdd& f, const Bdd& g, const Bdd& h);
  /// n-ary AND / OR, combined as a balanced tree.
  Bdd conj(std::span<const Bdd> fs);
  Bdd disj(std::span<const Bdd> fs);
  /// Existential / universal quantification of the given variables.
  Bdd exists(const Bdd& f, std::span<const Var> vars);
  Bdd forall(const Bdd& f, std::span<const Var> vars);
  /// Cofactor by a partial assignment: f with each literal's variable fixed to make it true.
  /// Contradictory literals (x and ~x) throw std::invalid_argument.
  Bdd restrict(const Bdd& f, std::span<const Lit> assignment);

  /// Compiles formula nodes; variables beyond num_vars() are added at the bottom of the order.
  /// Gates are compiled bottom-up in id order, n-ary gates as balanced trees; intermediate
  /// results are released as soon as their last parent is built.
  Bdd build(const Formula& f, Formula::Node root);
  std::vector<Bdd> build(const Formula& f, std::span<const Formula::Node> roots);

  /// Operations throw LimitExceeded("deadline") once steady_clock passes `t` (checked every
  /// few thousand steps).
  void set_deadline(std::chrono::steady_clock::time_point t);
  void clear_deadline();

  /// Reorders the variables by sifting (Rudell 1993): each variable, largest level first, is
  /// moved through the order by swaps of adjacent levels and left where the number of live
  /// nodes was smallest. Nodes are rewritten in place, so every handle keeps its function
  /// (only order() and the shapes change); dead nodes are collected first and the computed
  /// table is emptied. A swap that could exceed the node limit is not made (never throws
  /// LimitExceeded). Returns the number of live nodes afterwards.
  size_t reorder();

  /// Frees all dead nodes now (also scrubs the computed table of entries that mention them).
  void collect_garbage();
  /// Empties the computed table.
  void clear_cache();
  Stats stats() const;

  /// Nodes reachable from any of the roots, the terminal included (shared nodes count once).
  size_t node_count(std::span<const Bdd> roots) const;
  /// Graphviz text. Then-edges are solid, else-edges dashed, complemented edges carry a dot
  /// ("odot" arrowhead); the terminal is the box "1"; nodes of one level share a rank.
  /// `name` maps variables to labels (default "x<v>").
  std::string to_dot(std::span<const Bdd> roots, const std::function<std::string(Var)>& name = {}) const;
  /// Checks the internal invariants (normal form, order, uniqueness, table consistency,
  /// counts). Returns "" when they hold, else a description of the first violation.
  std::string verify() const;

 private:
  friend class Bdd;
  friend class WmcCircuit;

  struct Node {
    uint32_t level;  // kTermLevel for the terminal, kFreeLevel for a free slot
    uint32_t hi;     // then-edge, never complemented
    uint32_t lo;     // else-edge
    uint32_t next;   // unique-table chain / free list
  };
  struct Subtable {
    std::vector<uint32_t> buckets;
    uint32_t shift = 62;  // 64 - log2(buckets.size())
    uint32_t count = 0;
  };
  struct CacheEntry {
    uint32_t f, g, h, r;
  };
  // One pending operation of the apply engine. Children write their results into the
  // parent's rhi / rlo slots (kNil until then); all operand and result fields are GC roots.
  struct Frame {
    uint32_t f, g, h;  // operands (normalised once state > 0)
    uint32_t level;    // level being split on
    uint32_t rhi, rlo; // results of the then- / else-cofactor
    uint32_t parent;   // index of the parent frame, kNil for the root
    uint8_t op;
    uint8_t state;
    uint8_t neg;       // complement the result
    uint8_t slot;      // 0: write to parent's rhi, 1: to its rlo
  };

  uint32_t level(uint32_t e) const { return nodes_[e >> 1].level; }
  uint32_t run(uint8_t op, uint32_t f, uint32_t g, uint32_t h);
  uint32_t and_rec(uint32_t f, uint32_t g, unsigned depth);
  uint32_t xor_rec(uint32_t f, uint32_t g, unsigned depth);
  bool begin(Frame& fr, uint32_t& r);
  void push_child(uint32_t parent, bool high);
  bool cache_lookup(uint32_t f, uint32_t g, uint32_t h, uint32_t& r);
  void cache_insert(uint32_t f, uint32_t g, uint32_t h, uint32_t r);
  void resize_cache(unsigned log2);
  uint32_t make(uint32_t level, uint32_t hi, uint32_t lo);
  uint32_t alloc();
  void grow_subtable(Subtable& st);
  void collect();
  void check_deadline();
  void check(const Bdd& f) const;
  void check(const Bdd& f, const Bdd& g) const;
  Bdd wrap(uint32_t e) { return Bdd(this, e); }
  Bdd apply_and(const Bdd& f, const Bdd& g);
  Bdd apply_xor(const Bdd& f, const Bdd& g);
  void reachable(std::span<const uint32_t> roots, std::vector<uint32_t>& out) const;
  // reordering (reorder.cpp)
  void sift(Var v);
  bool swap_levels(uint32_t i);
  uint32_t swap_make(uint32_t level, uint32_t hi, uint32_t lo);
  void swap_deref(uint32_t node);
  void unlink(uint32_t node);
  void insert(uint32_t node);

  std::vector<Node> nodes_;
  std::vector<uint32_t> refs_;        // external (handle) references per node
  std::vector<Subtable> subtables_;   // per level
  std::vector<uint32_t> level_of_;    // var -> level
  std::vector<Var> var_at_;           // level -> var
  std::vector<CacheEntry> cache_;
  unsigned cache_log2_ = 0;
  unsigned max_cache_log2_ = 22;
  std::vector<Frame> frames_;
  std::vector<uint32_t> pending_;     // partial results of the recursive fast paths (GC roots)
  uint32_t root_result_ = 0;
  uint32_t free_head_;
  size_t live_ = 0;
  size_t peak_ = 0;
  size_t node_limit_;
  size_t gc_min_;
  size_t gc_threshold_;
  size_t gc_runs_ = 0;
  size_t gc_freed_ = 0;
  uint64_t lookups_ = 0;
  uint64_t hits_ = 0;
  uint64_t steps_ = 0;
  bool auto_reorder_ = false;
  size_t reorder_min_ = 0;
  size_t reorder_threshold_ = 0;
  double max_growth_ = 1.2;
  bool reordering_ = false;
  std::vector<uint32_t> iref_;        // during reorder(): parent edges per node
  std::vector<uint32_t> swap_scratch_[3];
  size_t reorderings_ = 0;
  uint64_t swaps_ = 0;
  bool has_deadline_ = false;
  std::chrono::steady_clock::time_point deadline_{};
  uint64_t deadline_ms_ = 0;
};

// --- inline handle plumbing ---------------------------------------------------------------

inline void Bdd::inc() const noexcept {
  if (m_) ++m_->refs_[e_ >> 1];
}
inline void Bdd::dec() const noexcept {
  if (m_) --m_->refs_[e_ >> 1];
}
inline Bdd& Bdd::operator=(const Bdd& o) noexcept {
  o.inc();
  dec();
  m_ = o.m_;
  e_ = o.e_;
  return *this;
}
inline Bdd& Bdd::operator=(Bdd&& o) noexcept {
  if (this != &o) {
    dec();
    m_ = o.m_;
    e_ = o.e_;
    o.m_ = nullptr;
  }
  return *this;
}

}  // namespace strata::prob
