// strata/logic/weighted.hpp — the hand-over types between perception and the probabilistic layer.
//
// Perception produces them from images; prob turns them into probabilistic facts and annotated
// disjunctions. They live in strata::logic so that neither side depends on the other.
//
// Example (the ProbLog form in comments):
//   WeightedAtom det{"block(b17)", 0.97};                       // 0.97::block(b17).
//   CategoricalGroup mat{"material(b17)",
//                        {{"material(b17,stone)", 0.80}, {"material(b17,glass)", 0.15}},
//                        "block(b17)"};                         // 0.8::material(b17,stone);
//                                                               // 0.15::material(b17,glass) :- block(b17).
#pragma once

#include <string>
#include <vector>

namespace strata::logic {

/// An independent probabilistic ground atom: `p::atom.` `atom` is Prolog text of a ground atom.
struct WeightedAtom {
  std::string atom;
  double p = 1.0;
};

/// A categorical choice among ground atoms (an annotated disjunction): at most one of `atoms` is
/// true, atom i with probability ps[i]; the mass 1 - sum(ps) is "none of them". When `condition`
/// is not empty, the choice is made only when that ground atom is true (`... :- condition.`).
struct CategoricalGroup {
  std::string name;  ///< an identifier for reports (e.g. "material(b17)")
  std::vector<WeightedAtom> atoms;
  std::string condition;
};

}  // namespace strata::logic
