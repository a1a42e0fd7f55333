// strata/prob/problog.hpp — ProbLog programs: reading, relevant grounding, exact inference.
//
// A ProbLog program is Prolog with probabilistic facts `0.7::a.`, probabilistic clauses
// `0.6::h(X) :- b(X).` (one independent choice per grounding of the clause), annotated
// disjunctions `0.6::m(b,stone); 0.3::m(b,brick) :- c.` (with `<-` accepted for `:-`), flexible
// probabilities (`P::a(X) :- w(X,W), P is 1/W.`), `query/1` (ground or not), `evidence/1,2`.
//
// Pipeline, each stage printable:
//   1. the program is read with strata's parser and rewritten into plain Prolog for the engine;
//   2. grounding runs a tabled meta-interpreter from the queries and evidence only, recording the
//      ground rules it uses (the relevant ground program: GroundProgram, `to_string()`);
//   3. each ground atom becomes a BDD over the probabilistic choices: strongly connected
//      components are processed bottom-up, a positive cycle is iterated to its least fixpoint
//      (so reachability on cyclic graphs is exact), negation is allowed when stratified;
//   4. query probabilities are weighted model counts, conditioned on the evidence.
//
// Example:
//   strata::prob::ProbLog pl = strata::prob::ProbLog::from_string(
//       "0.3::burglary. 0.2::earthquake.\n"
//       "alarm :- burglary. alarm :- earthquake.\nquery(alarm).\n", "alarm.pl");
//   for (const auto& r : pl.evaluate()) std::cout << r.atom << ": " << r.p << "\n";  // alarm: 0.44
//
// Errors (ProbLogError, with the file and line where one is known): a probability outside
// [0,1], an annotated disjunction whose probabilities sum above 1, a non-ground probabilistic
// choice, evidence with probability 0, a cycle through negation, an unknown predicate.
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "strata/logic/error.hpp"
#include "strata/logic/engine.hpp"
#include "strata/logic/weighted.hpp"
#include "strata/prob/bdd.hpp"
#include "strata/prob/compile.hpp"
#include "strata/prob/ground.hpp"
#include "strata/prob/weigh.hpp"

namespace strata::prob {

struct ProbLogOptions {
  /// Limits of the grounding proof. When limits.max_resident_bytes is 0, grounding may grow the
  /// process's resident memory by at most limits.max_memory_mb (the copies the grounder keeps,
  /// which the term heap does not count), so that a program whose ground program explodes ends
  /// with LimitExceeded("memory") rather than the kernel's OOM killer.
  logic::Limits limits;
  size_t bdd_node_limit = 50'000'000;  ///< live BDD nodes before compilation gives up
};

struct QueryResult {
  std::string atom;
  double p = 0;
  /// ln P, computed in the log semiring (log-sum-exp), so it stays finite where p underflows
  /// to 0 on long products; -infinity when the query is impossible.
  double log_p = 0;
};

/// The derivative of a query's probability (given the evidence) with respect to the
/// probability of one probabilistic atom, the others fixed (for a head of an annotated
/// disjunction, the other heads keep their probabilities). Computed from the compiled circuit
/// by one backward pass: a sensitivity, e.g. which perceived atom a plan's probability hangs on.
struct AtomGradient {
  std::string atom;
  double p = 0;  ///< the atom's current probability
  double d = 0;  ///< dP(query | evidence) / dp
};

/// Approximate inference (ProbLog::sample, ProbLog::bounds), for programs whose exact
/// compilation is too large; exact inference (evaluate) stays the default.
struct SampleOptions {
  uint64_t samples = 10000;  ///< worlds drawn (rejection sampling: those violating the evidence are dropped)
  uint64_t seed = 0;         ///< the same seed gives the same estimates
  double timeout = 0;    ///< stop early after this long (0: no limit); reported in stopped_by
};
struct BoundsOptions {
  uint32_t max_depth = 64;            ///< deepest unfolding of a recursive component tried
  double timeout = 10;            ///< anytime: the bounds of the last finished depth are returned
  size_t bdd_node_limit = 5'000'000;  ///< likewise when the BDDs of one depth grow beyond this
};
/// One query's approximate probability: for sampling the estimate and its 95% (Wilson)
/// interval; for bounds the midpoint of guaranteed bounds lower <= P <= upper.
struct ApproxResult {
  std::string atom;
  double p = 0, lower = 0, upper = 1;
};
struct ApproxReport {
  std::string method;           ///< "sample" or "bounds"
  std::vector<ApproxResult> results;  ///< in the order of evaluate()'s results
  uint64_t samples = 0, accepted = 0;  ///< sample: worlds drawn, and those consistent with the evidence
  uint32_t depth = 0;           ///< bounds: the deepest finished unfolding
  bool exact = false;           ///< bounds: nothing was cut off, lower == upper is the exact answer
  std::string stopped_by;       ///< "samples", "time", "node_limit", "depth" or "converged"
};
/// The Wilson score interval at 95% for `successes` out of `n` trials ({0, 1} when n = 0).
std::pair<double, double> wilson_interval(double successes, double n);

/// Monte Carlo: draws worlds of the probabilistic choices (seeded), computes the least model of
/// the ground program in each, and counts. The error is stated as a 95% interval.
ApproxReport sample(const GroundProgram& g, const SampleOptions& opts, const std::string& name = "<program>");
/// Anytime bounds: for depth d = 1, 2, ... the ground program is unfolded to depth d inside
/// each recursive component; the proofs completed give a lower bound, and the goals cut off at
/// the bound, taken as true, an upper bound (both exact BDD probabilities, conditioned on the
/// evidence as [P(q,e)_lo / P(e)_hi, P(q,e)_hi / P(e)_lo]). Each depth is unfolded twice: with
/// shared (memoised) subgoals, cheap, and, while it stays affordable, with a loop check, whose
/// upper bound tends to the least fixpoint on cyclic programs. Deeper unfoldings tighten the
/// bounds until they meet (exact), the time or node limit is hit, or max_depth.
ApproxReport bounds(const GroundProgram& g, const BoundsOptions& opts, const std::string& name = "<program>");

/// The most probable world given the evidence: its probability and the truth value of every
/// probabilistic atom the queries and evidence depend on.
/// One explanation of a query: a conjunction of probabilistic atoms (true, or `\+` false) that
/// entails it (with the evidence), and its probability.
struct Explanation {
  std::string query;
  double p = 0;
  std::vector<std::string> literals;
};

struct MpeResult {
  double p = 0;
  std::vector<std::pair<std::string, bool>> facts;
};

class ProbLog {
 public:
  static ProbLog from_file(const std::string& path, ProbLogOptions opts = {});
  static ProbLog from_string(const std::string& text, const std::string& name = "<string>",
                             ProbLogOptions opts = {});
  ProbLog(ProbLog&&) noexcept;
  ProbLog& operator=(ProbLog&&) noexcept;
  ~ProbLog();

  /// Adds evidence before grounding. `atom` is read as one term on its own (never pasted into
  /// the program text): a ProbLogError with `source`:line:col locations when it is not a single
  /// callable term.
  void add_evidence(const std::string& atom, bool value, const std::string& source = "<evidence>");
  /// Adds the evidence of a command-line text such as `calls(john)=false; alarm` (the form of
  /// `strata prob --evidence`): one term, whose `;`-separated items are `Atom`, `Atom = true` or
  /// `Atom = false` (spaces allowed). Errors are located in `source` (e.g. "--evidence").
  void add_evidence_text(const std::string& text, const std::string& source = "--evidence");
  /// Adds weighted atoms and categorical groups (perception's hand-over) as probabilistic
  /// facts and annotated disjunctions of the program, before grounding.
  void add_weighted(const std::vector<logic::WeightedAtom>& atoms,
                    const std::vector<logic::CategoricalGroup>& groups = {});
  /// The same for a hand-over already read as terms; every choice ground from item i records
  /// ChoiceOrigin{weighted or group, i} (GroundProgram::Choice::origin).
  void add_weighted(const WeightedTerms& w);

  /// Grounds (once) and returns the relevant ground program.
  const GroundProgram& ground();
  /// P(query | evidence) for every query, in the order of the program's query/1 facts (a
  /// non-ground query contributes each of its ground answers).
  std::vector<QueryResult> evaluate();
  /// Approximate inference over the relevant ground program (see sample() and bounds() above).
  ApproxReport sample(const SampleOptions& opts = {});
  ApproxReport bounds(const BoundsOptions& opts = {});
  /// The query BDDs (conditioned on the evidence) as Graphviz text, choices named by their atoms.
  std::string circuit_dot();
  /// The most probable explanation (MPE) of the evidence.
  MpeResult mpe();
  /// The k most probable explanations of `query` (Prolog text, ground or not, read as one term
  /// on its own: errors are located in "<query>"), each a conjunction of probabilistic choices
  /// under which the query and the evidence hold. k = 0 is a ProbLogError.
  std::vector<Explanation> explain(const std::string& query, size_t k = 3);
  /// Changes the probability of a probabilistic atom (as text, e.g. "material(b17,stone)";
  /// for a head of an annotated disjunction, that head). The next evaluate() re-evaluates the
  /// compiled circuits with the new weights: nothing is re-ground or recompiled — the use for a
  /// new frame of the same scene. Throws ProbLogError for an unknown atom or a bad probability.
  void set_probability(const std::string& atom, double p);
  /// dP/dp for every probabilistic atom the query depends on, for the query at `index` in
  /// evaluate()'s order; sorted by |d|, largest first. Atoms without a name (choices of
  /// probabilistic clauses) are named by their clause instance.
  std::vector<AtomGradient> gradient(size_t index);

 private:
  ProbLog();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace strata::prob
