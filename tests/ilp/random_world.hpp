// Random learning tasks for the ILP tests: a world over constants c0..c5 with unary a/1, b/1 and
// a binary relation e/2 (plus a constant zz in each, so every predicate has a clause), a bias for
// a head f/1 or f/2 over them, and a target program drawn from the bias's hypothesis space.
#pragma once

#include <random>
#include <string>

#include "strata/ilp/learner.hpp"

namespace strata::ilp::test_tasks {

struct RandomWorld {
  std::string bias;  ///< bias.pl text
  std::string bk;    ///< background facts
  int n = 6;         ///< constants c0..c{n-1}
};

/// The world's facts: a(ci), b(ci) each with probability 1/2, e(ci,cj) (i != j) with `edge_p`.
inline RandomWorld random_world(std::mt19937& rng, int head_arity, int max_body, double edge_p) {
  RandomWorld w;
  w.bias = "head_pred(f," + std::to_string(head_arity) +
           "). body_pred(a,1). body_pred(b,1). body_pred(e,2).\n"
           "max_vars(3). max_body(" + std::to_string(max_body) + ").\n";
  w.bias += head_arity == 1 ? "type(f,(t,)).\n" : "type(f,(t,t)).\n";
  w.bias += "type(a,(t,)). type(b,(t,)). type(e,(t,t)).\n";
  std::bernoulli_distribution half(0.5), edge(edge_p);
  for (int i = 0; i < w.n; ++i) {
    if (half(rng)) w.bk += "a(c" + std::to_string(i) + ").\n";
    if (half(rng)) w.bk += "b(c" + std::to_string(i) + ").\n";
    for (int j = 0; j < w.n; ++j)
      if (i != j && edge(rng)) w.bk += "e(c" + std::to_string(i) + ",c" + std::to_string(j) + ").\n";
  }
  w.bk += "a(zz). b(zz). e(zz,zz).\n";
  return w;
}

/// 1 to `max_clauses` clauses of size <= 3 drawn from the space of `bias`, one per line.
inline std::string random_target(std::mt19937& rng, const Bias& bias, int max_clauses) {
  std::vector<std::string> space = enumerate_clauses(bias, 3);
  std::uniform_int_distribution<size_t> pick(0, space.size() - 1);
  int n = std::uniform_int_distribution<int>(1, max_clauses)(rng);
  std::string target;
  for (int k = 0; k < n; ++k) target += space[pick(rng)] + "\n";
  return target;
}

/// The size of a clause written as text (1 + its body literals).
inline int clause_size(const std::string& c) {
  size_t i = c.find(":-");
  if (i == std::string::npos) return 1;
  int lits = 1, depth = 0;
  for (size_t k = i + 2; k < c.size(); ++k) {
    if (c[k] == '(') ++depth;
    else if (c[k] == ')') --depth;
    else if (c[k] == ',' && depth == 0) ++lits;
  }
  return 1 + lits;
}

/// The head atoms f(ci) or f(ci,cj) of the world, in a fixed order.
inline std::vector<std::string> head_atoms(const RandomWorld& w, int head_arity) {
  std::vector<std::string> atoms;
  for (int i = 0; i < w.n; ++i)
    for (int j = 0; j < (head_arity == 1 ? 1 : w.n); ++j)
      atoms.push_back("f(c" + std::to_string(i) + (head_arity == 2 ? ",c" + std::to_string(j) : "") + ")");
  return atoms;
}

}  // namespace strata::ilp::test_tasks
