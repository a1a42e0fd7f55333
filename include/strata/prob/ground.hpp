// strata/prob/ground.hpp — stage 1 of the probabilistic layer: ground programs.
//
// The probabilistic layer is four stages, each with its own header and each printable:
//   ground  (this file, lineage.hpp)  a program and its queries -> the relevant ground program
//                                     (GroundProgram) or, per goal, its proofs (lineage);
//   compile (compile.hpp)             ground rules or proofs -> BDDs over the choices;
//   weigh   (weigh.hpp)               the choices' probabilities -> the circuit's literal weights
//                                     (the encoding of annotated disjunctions lives there);
//   count   (wmc.hpp; problog.hpp's sample, bounds, gradient) weighted model counts.
// prob::ProbLog (problog.hpp) composes them for ProbLog text; the planner (strata/plan) calls
// them directly.
//
// Perception's weighted atoms (logic::WeightedAtom, logic::CategoricalGroup) enter here: they are
// read once as terms (WeightedTerms::read), and every choice made from one records its origin
// (Choice::origin), so that later stages give it the atom's current probability without
// matching atoms by text.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "strata/logic/ast.hpp"
#include "strata/logic/error.hpp"
#include "strata/logic/weighted.hpp"

namespace strata::prob {

/// An error of the probabilistic layer (a bad program, probability, query or evidence), with the
/// file and line in the message where one is known.
class ProbLogError : public Error {
 public:
  using Error::Error;
};

/// Where a probabilistic choice comes from: the program's own probabilistic clause, or the
/// weighted atom / categorical group at `index` of the hand-over it was made from.
struct ChoiceOrigin {
  enum class Kind : uint8_t { program, weighted, group } kind = Kind::program;
  uint32_t index = 0;
  bool operator==(const ChoiceOrigin&) const = default;
};

/// The relevant ground program: atoms, their ground rules, and the probabilistic choices.
struct GroundProgram {
  struct Literal {
    enum Kind : uint8_t { Atom, NegAtom, Choice } kind;
    uint32_t index;   ///< atom id, or choice id
  };
  /// One head of one ground instance of a probabilistic clause (an annotated disjunction's heads
  /// are consecutive choices of one `group`, head 0 first).
  struct Choice {
    std::string group;  ///< the clause instance it belongs to, e.g. "c3(b17)"
    uint32_t head;      ///< which head of its annotated disjunction
    double p;           ///< probability of this head (as read; see weigh.hpp for a frame's)
    std::string atom;   ///< the atom this head makes true (e.g. "burglary"), when used
    ChoiceOrigin origin = {};
  };
  std::vector<std::string> atoms;                     ///< ground atoms, as text
  std::vector<std::vector<std::vector<Literal>>> rules;  ///< per atom: bodies (conjunctions)
  std::vector<Choice> choices;
  std::vector<uint32_t> queries;                      ///< atom ids
  std::vector<uint32_t> negated_queries;              ///< atom ids of queries written query(\+ A)
  std::vector<uint32_t> nonground_answers;            ///< answers of queries that kept variables
  std::vector<std::pair<uint32_t, bool>> evidence;    ///< atom id, value

  /// Prints the ground program as ProbLog-like text: choices, then rules, queries, evidence.
  std::string to_string() const;
};

/// Perception's hand-over read once as terms: every weighted atom and every head of every
/// categorical group parsed (and checked callable) where it enters the layer, with its
/// canonical text (as the grounder and the writer print it) for reports.
struct WeightedTerms {
  struct Term {
    logic::Ast term;
    std::string text;  ///< canonical text, e.g. "material(b17,stone)"
    double p = 1;
  };
  struct Group {
    std::vector<Term> heads;
    std::optional<logic::Ast> condition;
  };
  std::vector<Term> atoms;
  std::vector<Group> groups;

  /// Throws ProbLogError naming the atom ("weighted atom X: ...") when one is not a single
  /// callable term, or a condition is not a term.
  static WeightedTerms read(const std::vector<logic::WeightedAtom>& atoms,
                            const std::vector<logic::CategoricalGroup>& groups = {});
};

/// One term read on its own (standard operators), `what` naming it in errors: a ProbLogError
/// "WHAT: file:line:col: error: ..." with the location, for text that is not one term.
logic::Ast read_term(const std::string& text, const std::string& what);

/// A proof found by the lineage grounder (lineage.hpp): the choices it uses, as choice ids; a
/// proof that goes through a negated goal carries the term form instead: a list whose items are
/// choice ids and n(Proofs) for a negated goal (none of whose proofs may hold).
struct Proof {
  const std::vector<int64_t>* choices = nullptr;  ///< the plain form (no negation), or null
  const logic::Ast* term = nullptr;               ///< the term form, when `choices` is null
};

}  // namespace strata::prob
