// strata/prob/formula.hpp — plain Boolean formulas (circuits), the knowledge compiler's input.
//
// A Formula is a DAG of gates over variables 0..num_vars()-1: constants, variables, NOT and
// n-ary AND / OR. Nodes are identified by dense ids (Formula::Node); a node's children always
// have smaller ids than the node itself, so every id order is a topological order and all
// traversals in strata are plain loops (no recursion, no depth limit).
//
// Construction is hash-consed: asking twice for the same gate over the same children returns
// the same id, so shared subformulas are shared nodes. The builders simplify locally and
// cheaply (constant folding, double negation, dropping duplicate children, unit/empty gates)
// but do no other reasoning; equivalence is decided by the BDD (strata/prob/bdd.hpp).
//
// The formula knows nothing of Prolog: the grounder maps ground atoms to variables and rules
// to gates, and hands the resulting circuit to BddManager::build.
//
//   strata::prob::Formula f;
//   auto a = f.var(0), b = f.var(1);
//   auto r = f.disj({f.conj({a, b}), f.negate(a)});   // (x0 & x1) | ~x0
//   bool v = f.evaluate(r, {true, false});             // false
//   std::string text = f.to_string(r);                 // "(x0 & x1) | ~x0\n"
#pragma once

#include <cstdint>
#include <initializer_list>
#include <span>
#include <string>
#include <vector>

namespace strata::prob {

/// A Boolean variable: an index 0..n-1. Weights, orders and assignments are indexed by it.
using Var = uint32_t;

/// A literal: a variable or its negation.
struct Lit {
  Var var = 0;
  bool positive = true;

  static constexpr Lit pos(Var v) { return Lit{v, true}; }
  static constexpr Lit neg(Var v) { return Lit{v, false}; }
  /// DIMACS convention: +k is variable k-1, -k its negation (k != 0).
  static constexpr Lit from_dimacs(int k) {
    return k > 0 ? Lit{static_cast<Var>(k - 1), true} : Lit{static_cast<Var>(-k - 1), false};
  }
  constexpr Lit operator~() const { return Lit{var, !positive}; }
  friend constexpr bool operator==(Lit, Lit) = default;
};

/// A Boolean circuit. Not thread-safe for concurrent mutation; const methods may be called
/// concurrently.
class Formula {
 public:
  using Node = uint32_t;
  enum class Kind : uint8_t { False, True, Var, Not, And, Or };

  static constexpr Node kFalse = 0;  ///< the constant false (always node 0)
  static constexpr Node kTrue = 1;   ///< the constant true (always node 1)

  /// A formula over variables 0..num_vars-1 (more are added on demand by var()).
  explicit Formula(uint32_t num_vars = 0);

  uint32_t num_vars() const { return num_vars_; }
  /// Adds a fresh variable and returns it.
  Var add_var() { return num_vars_++; }
  /// Number of nodes (including the two constants).
  size_t size() const { return kind_.size(); }

  // --- construction ------------------------------------------------------------------------
  Node constant(bool value) const { return value ? kTrue : kFalse; }
  /// The variable node of `v`; raises num_vars() to v+1 if needed.
  Node var(Var v);
  Node lit(Lit l) { return l.positive ? var(l.var) : negate(var(l.var)); }
  Node negate(Node a);
  /// n-ary AND / OR. Empty conj is true, empty disj is false; a single child is returned as is.
  Node conj(std::span<const Node> xs);
  Node conj(std::initializer_list<Node> xs) { return conj(std::span<const Node>(xs.begin(), xs.size())); }
  Node disj(std::span<const Node> xs);
  Node disj(std::initializer_list<Node> xs) { return disj(std::span<const Node>(xs.begin(), xs.size())); }
  Node implies(Node a, Node b) { return disj({negate(a), b}); }
  Node iff(Node a, Node b);
  Node exclusive_or(Node a, Node b);
  /// if-then-else: (c & t) | (~c & e).
  Node ite(Node c, Node t, Node e);

  /// A clause (disjunction of literals) and a CNF (conjunction of clauses).
  Node clause(std::span<const Lit> lits);
  Node cnf(const std::vector<std::vector<Lit>>& clauses);

  /// "At most one" / "exactly one" of the given variables (duplicates are ignored). Encoded
  /// without auxiliary variables as a DAG of size O(k): with the variables adjacent in the
  /// BDD order it compiles to a BDD of O(k) nodes. This is the encoding of an annotated
  /// disjunction's choice variables.
  Node at_most_one(std::span<const Var> vars);
  Node exactly_one(std::span<const Var> vars);

  // --- inspection --------------------------------------------------------------------------
  Kind kind(Node n) const { return static_cast<Kind>(kind_[n]); }
  /// The variable of a Var node.
  Var var_of(Node n) const { return arg_[n]; }
  /// The children of a Not (one), And or Or node; empty for constants and variables.
  std::span<const Node> children(Node n) const;

  /// Value of `root` under `assignment` (indexed by variable; missing variables are false).
  /// Linear in the number of nodes with id <= root.
  bool evaluate(Node root, const std::vector<bool>& assignment) const;

  /// Textual dump. Gates used more than once (in the part reachable from the roots) are
  /// printed once as definitions "n<id> = <expr>" in topological order and referred to by
  /// name; with one root the last line is the root's expression, with several roots the
  /// lines "root<i> = <expr>" follow. Syntax: x<v>, ~e, (a & b & ...), (a | b | ...), true,
  /// false; the outermost parentheses of a line are omitted.
  std::string to_string(Node root) const;
  std::string to_string(std::span<const Node> roots) const;

 private:
  Node make_gate(Kind k, std::span<const Node> kids);
  Node intern(Kind k, uint32_t arg, std::span<const Node> kids);
  size_t hash_of(Kind k, uint32_t arg, std::span<const Node> kids) const;
  bool same(Node n, Kind k, uint32_t arg, std::span<const Node> kids) const;
  void grow_table();
  void write_expr(std::string& out, Node n, const std::vector<uint8_t>& named, bool top) const;

  uint32_t num_vars_ = 0;
  std::vector<uint8_t> kind_;      // Kind per node
  std::vector<uint32_t> arg_;      // Var: variable; Not: child; And/Or: offset into kids_
  std::vector<uint32_t> nkids_;    // And/Or: number of children
  std::vector<Node> kids_;         // children of And/Or nodes, concatenated
  std::vector<Node> var_node_;     // variable -> its Var node (0 = not created yet)
  std::vector<uint32_t> table_;    // hash-consing table (open addressing, node id + 1; 0 = empty)
  size_t table_used_ = 0;
  std::vector<uint32_t> stamp_;    // scratch for duplicate removal
  uint32_t stamp_gen_ = 0;
  std::vector<Node> scratch_;
};

}  // namespace strata::prob
