// strata/prob/weigh.hpp — stage 3 of the probabilistic layer: choice probabilities into the
// literal weights of a compiled circuit (see ground.hpp for the stages).
//
// The one place where annotated disjunctions are encoded for counting. Sequential encoding: a
// disjunction with heads 1..k gets independent variables y_1..y_k with
//   q_i = p_i / (1 - p_1 - ... - p_{i-1}),
// and head i holds when ~y_1 & ... & ~y_{i-1} & y_i (compile.hpp builds those BDDs); a single
// probabilistic fact is the case k = 1, q = p. The one-hot encoding used for MPE is in
// compile.hpp (its weights are the p_i themselves).
//
// A new frame of the same scene is new weights only: the circuits stay (the planner's Session
// and ProbLog::set_probability both re-weigh without re-grounding).
#pragma once

#include <span>
#include <vector>

#include "strata/logic/weighted.hpp"
#include "strata/prob/ground.hpp"
#include "strata/prob/semiring.hpp"

namespace strata::prob {

/// The probability of every choice now: a program's own choice keeps Choice::p; a choice made
/// from the hand-over takes the current probability of the weighted atom or group head it came
/// from (Choice::origin), which may differ from the one it was ground with. Throws ProbLogError
/// ("probability P outside [0,1] for ATOM") for a probability outside [0,1] or NaN.
std::vector<double> choice_probabilities(std::span<const GroundProgram::Choice> choices,
                                         const std::vector<logic::WeightedAtom>& atoms,
                                         const std::vector<logic::CategoricalGroup>& groups);
/// The choices' own probabilities (Choice::p).
std::vector<double> choice_probabilities(std::span<const GroundProgram::Choice> choices);

/// The sequential encoding's q_i for choices in order (a disjunction's heads consecutive, head 0
/// first), from their probabilities `p`.
std::vector<double> sequential_q(std::span<const GroundProgram::Choice> choices, std::span<const double> p);

/// The chain rule through the sequential encoding: from d_q[j] = dP/dq_j (per choice, in choice
/// order) to dP/dp_i for every choice i. Within an annotated disjunction q_j = p_j / rest_j with
/// rest_j = 1 - p_1 - ... - p_{j-1}, so dq_i/dp_i = 1/rest_i and dq_j/dp_i = p_j/rest_j^2 for the
/// heads j after i; a head whose rest is (numerically) 0 contributes nothing.
std::vector<double> sequential_chain_rule(std::span<const GroundProgram::Choice> choices, std::span<const double> p,
                                          std::span<const double> d_q);

/// Literal weights of the sequential encoding: one variable per choice, in choice order, weight
/// q_i when true and 1 - q_i when false.
LiteralWeights<ProbabilitySemiring> sequential_weights(std::span<const GroundProgram::Choice> choices,
                                                       std::span<const double> p);

}  // namespace strata::prob
