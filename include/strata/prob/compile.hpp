// strata/prob/compile.hpp — stage 2 of the probabilistic layer: ground rules or proofs into BDDs
// over the probabilistic choices (see ground.hpp for the stages).
//
// compile() turns a GroundProgram into one BDD per ground atom: the atoms' strongly connected
// components are processed bottom-up, a positive cycle is iterated from false to its least
// fixpoint (so reachability on cyclic graphs is exact), negation is allowed when stratified (a
// cycle through negation is a ProbLogError). proof_bdd() turns one proof of the lineage grounder
// into the conjunction of its choices. Counting is wmc.hpp's WmcCircuit over these BDDs, with
// weigh.hpp's weights.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "strata/prob/bdd.hpp"
#include "strata/prob/ground.hpp"

namespace strata::prob {

/// BDD variables for probabilistic choices (see weigh.hpp for the sequential encoding). The
/// one-hot encoding (for MPE, where the don't-care variables of the sequential one would distort
/// maxima) gives x_1..x_k and x_none with weights p_i / 1 and the constraint exactly-one
/// (conjoined into `constraint`).
struct ChoiceEncoding {
  std::vector<Bdd> choice;       ///< per choice: the BDD that holds when it is taken
  std::vector<Var> choice_var;   ///< per choice: its variable
  std::vector<double> pos, neg;  ///< literal weights per BDD variable, from Choice::p
  Bdd constraint;
  std::vector<bool> eliminated;  ///< per choice: its variable was replaced by a constant (simplify)
};

struct CompileOptions {
  bool one_hot = false;
  /// Sequential encoding only: a variable whose weight is 0 or 1 (a head that takes all the
  /// remaining mass of its disjunction, as in 0.6::a; 0.4::b, or a 0/1 fact) is replaced by its
  /// constant: smaller BDDs, but new weights for it need a new compilation.
  bool simplify = false;
};

/// The choices' variables, created in `mgr` in choice order (the sequential encoding: one per
/// choice, so choice i is variable i of a fresh manager).
ChoiceEncoding encode_choices(std::span<const GroundProgram::Choice> choices, BddManager& mgr,
                              const CompileOptions& opts = {});

/// Strongly connected components of the atom dependency graph, children before parents, and
/// for each atom its component's index. Throws ProbLogError (prefixed with `name`) for a cycle
/// through negation. `cyclic[c]` says whether component c has a positive cycle.
struct Components {
  std::vector<std::vector<uint32_t>> comps;
  std::vector<int> comp;
  std::vector<bool> cyclic;
};
Components atom_components(const GroundProgram& g, const std::string& name);

/// A compiled ground program: the choices' encoding, each atom's BDD and the evidence's.
struct CompiledProgram {
  ChoiceEncoding encoding;
  std::vector<Bdd> atom;  ///< per ground atom
  Bdd evidence;           ///< the conjunction of the evidence literals (true when none)
};

/// Compiles every ground atom of `g` (see the file comment). BDD limits of `mgr` (node budget,
/// deadline) throw strata::LimitExceeded; a cycle through negation throws ProbLogError.
CompiledProgram compile(const GroundProgram& g, BddManager& mgr, const CompileOptions& opts = {},
                        const std::string& name = "<program>");

/// The conjunction of a proof's choices (`choice`: the encoding's per-choice BDDs); a negated
/// goal n(Proofs) contributes the negation of their disjunction.
Bdd proof_bdd(const Proof& proof, const std::vector<Bdd>& choice, BddManager& mgr);

}  // namespace strata::prob
