// weigh: choice probabilities into literal weights (see strata/prob/weigh.hpp).
#include "strata/prob/weigh.hpp"

#include <algorithm>
#include <cmath>

namespace strata::prob {

namespace {
std::string choice_label(const GroundProgram::Choice& c) {
  return c.atom.empty() ? c.group + "#" + std::to_string(c.head) : c.atom;
}
}  // namespace

std::vector<double> choice_probabilities(std::span<const GroundProgram::Choice> choices,
                                         const std::vector<logic::WeightedAtom>& atoms,
                                         const std::vector<logic::CategoricalGroup>& groups) {
  std::vector<double> out(choices.size());
  for (size_t i = 0; i < choices.size(); ++i) {
    const GroundProgram::Choice& c = choices[i];
    double p = c.p;
    if (c.origin.kind == ChoiceOrigin::Kind::weighted) {
      if (c.origin.index >= atoms.size())
        throw ProbLogError("choice " + choice_label(c) + " comes from weighted atom " + std::to_string(c.origin.index) +
                           ", but only " + std::to_string(atoms.size()) + " are given");
      p = atoms[c.origin.index].p;
    } else if (c.origin.kind == ChoiceOrigin::Kind::group) {
      if (c.origin.index >= groups.size() || c.head >= groups[c.origin.index].atoms.size())
        throw ProbLogError("choice " + choice_label(c) + " comes from group " + std::to_string(c.origin.index) +
                           ", which the frame does not have");
      p = groups[c.origin.index].atoms[c.head].p;
    }
    if (!(p >= 0 && p <= 1)) throw ProbLogError("probability " + std::to_string(p) + " outside [0,1] for " + choice_label(c));
    out[i] = p;
  }
  return out;
}

std::vector<double> choice_probabilities(std::span<const GroundProgram::Choice> choices) {
  std::vector<double> out(choices.size());
  for (size_t i = 0; i < choices.size(); ++i) out[i] = choices[i].p;
  return out;
}

std::vector<double> sequential_q(std::span<const GroundProgram::Choice> choices, std::span<const double> p) {
  std::vector<double> q(choices.size());
  double before = 0;
  for (size_t i = 0; i < choices.size(); ++i) {
    if (choices[i].head == 0) before = 0;
    const double rest = 1 - before;
    q[i] = rest <= 1e-15 ? 0.0 : std::min(1.0, p[i] / rest);
    before += p[i];
  }
  return q;
}

std::vector<double> sequential_chain_rule(std::span<const GroundProgram::Choice> choices, std::span<const double> p,
                                          std::span<const double> d_q) {
  std::vector<double> out(choices.size(), 0.0);
  for (size_t i = 0; i < choices.size(); ++i) {
    const size_t b = i - choices[i].head;  // the disjunction's first head
    size_t e = b;
    while (e < choices.size() && choices[e].group == choices[b].group) ++e;
    double before = 0, d = 0;
    for (size_t j = b; j < e; ++j) {
      const double rest = 1 - before;
      if (rest > 1e-15) {
        if (j == i) d += d_q[j] / rest;
        else if (j > i) d += d_q[j] * p[j] / (rest * rest);
      }
      before += p[j];
    }
    out[i] = d;
  }
  return out;
}

LiteralWeights<ProbabilitySemiring> sequential_weights(std::span<const GroundProgram::Choice> choices,
                                                       std::span<const double> p) {
  return probability_weights(sequential_q(choices, p));
}

}  // namespace strata::prob
