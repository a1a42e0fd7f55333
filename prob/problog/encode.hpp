// Internal helpers shared by exact and approximate ProbLog inference over a GroundProgram.
#pragma once

#include <string>
#include <vector>

#include "strata/prob/bdd.hpp"
#include "strata/prob/problog.hpp"

namespace strata::prob::detail {

/// BDD variables for the probabilistic choices of `g`.
/// Sequential encoding (for probabilities): an annotated disjunction with heads 1..k gets
/// independent y_i with q_i = p_i / (1 - p_1 - ... - p_{i-1}), and head i holds when
/// ~y_1 & ... & ~y_{i-1} & y_i. One-hot encoding (for MPE, where the don't-care variables of
/// the sequential one would distort maxima): x_1..x_k and x_none with weights p_i / 1 and the
/// constraint exactly-one (conjoined into `constraint`).
struct ChoiceEncoding {
  std::vector<Bdd> choice;       ///< per choice: the BDD that holds when it is taken
  std::vector<Var> choice_var;   ///< per choice: its variable
  std::vector<double> pos, neg;  ///< literal weights per BDD variable
  Bdd constraint;
  std::vector<bool> eliminated;  ///< per choice: its variable was replaced by a constant (simplify)
};
/// With `simplify` (sequential encoding only), a variable whose weight is 0 or 1 (a head that
/// takes all the remaining mass of its disjunction, as in 0.6::a; 0.4::b, or a 0/1 fact) is
/// replaced by its constant: smaller BDDs, but new weights for it need a new compilation.
ChoiceEncoding encode_choices(const GroundProgram& g, BddManager& mgr, bool one_hot, bool simplify = false);

/// Strongly connected components of the atom dependency graph, children before parents, and
/// for each atom its component's index. Throws ProbLogError (prefixed with `name`) for a cycle
/// through negation. `cyclic[c]` says whether component c has a positive cycle.
struct Components {
  std::vector<std::vector<uint32_t>> comps;
  std::vector<int> comp;
  std::vector<bool> cyclic;
};
Components atom_components(const GroundProgram& g, const std::string& name);

}  // namespace strata::prob::detail
