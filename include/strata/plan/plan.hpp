// strata/plan/plan.hpp — the most probable goal-satisfying plans under perceived uncertainty.
//
// A Session holds a rule set (H, the background knowledge and the hand-coded objective, one
// Prolog text) and, per frame, takes perception's weighted atoms and returns the stage
// probabilities and the k+1 most probable plans:
//
//   strata::plan::Session s(rules_text);                    // bk.pl + H + objective.pl
//   strata::plan::Result r = s.plan(grounding.atoms, grounding.groups);
//   if (r.best) for (const auto& a : r.best->actions) std::cout << a.to_string() << "\n";
//
// What a plan is. With heights h_1..h_n (PlanOptions::heights), a plan is a list of n towers
// T_i (blocks bottom first, |T_i| = h_i) and a site list S = [S_1..S_n] such that, in the true
// world, the objective holds: objective_sites(S) and objective_tower(T_i, h_i) for every i
// (objective.pl: the first site is the anchor, sites distinct, the reversed list satisfies
// tower_site/1, each tower satisfies tower_from(T, z1)), with no block used twice. Its
// probability is P(objective_sites(S) & objective_tower(T_1,h_1) & ... | evidence) under ProbLog
// semantics, computed exactly on one BDD (shared atoms count once; nothing is multiplied as if
// independent). The predicate names are options; the planner knows nothing else of the domain.
//
// How. (1) Candidates: the towers of each height are enumerated by the crisp engine in the
// union world (every perceived atom of non-zero probability true) — a superset of the towers
// possible in any world when the towers' definition is monotone in the perceived atoms (no
// negation over them; true of H_GT and of the definite programs the learner produces); site
// lists are the answers of a non-ground ProbLog query (exact with negation, e.g. free/1).
// (2) The ProbLog layer grounds the candidates' queries; the ground program is compiled here
// into BDDs (sequential encoding of annotated disjunctions, as in strata::prob; positive
// cycles iterated to their least fixpoint). (3) Best-first search over partial plans (site
// list, then towers in order): a partial plan's exact probability bounds every completion
// (adding conjuncts cannot raise it), and so do the best candidates of the remaining slots;
// nodes are expanded lazily (first child, next sibling), so plans come out in exactly
// decreasing probability without enumerating the product of candidates.
//
// Explanations: for each probabilistic atom (choice) a plan depends on, gain = P(goal | atom) -
// P(goal) = (1 - p) dP/dp: how much the plan would gain if that atom were certain; the atoms
// with the largest gain are the ones whose uncertainty matters most. `Result::avoided` says for
// blocks left out of the best plan why (the best candidate tower using the block, and the atom
// that limits it).
//
// Re-evaluation: when a frame has the same atoms as the previous one (only probabilities
// differ, and none becomes 0 or 1 or leaves it), nothing is generated, ground or compiled
// again: the search runs on the compiled BDDs with the new weights (Result::stats.reused).
//
// Threads: a Session is not thread-safe; use one Session per thread (Sessions share nothing).
// Errors: PlanError (bad program, a candidate limit hit, unsupported ground program).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "strata/logic/error.hpp"
#include "strata/logic/weighted.hpp"
#include "strata/world/task.hpp"
#include "strata/world/vocabulary.hpp"

namespace strata::plan {

class PlanError : public Error {
 public:
  using Error::Error;
};

// A plan, its towers and actions and the influences that explain it are the world vocabulary's
// (strata/world/vocabulary.hpp), shared with perception and the domain.
using world::Action;
using world::Influence;
using world::Plan;
using world::Tower;

/// Why a block is not in the best plan.
struct Avoided {
  std::string block;
  std::vector<std::string> best_tower;  ///< the most probable candidate tower that uses it
  std::string place;                    ///< its place, when the objective ties groups to places (%P)
  int height = 0;
  double tower_probability = 0;         ///< P(objective_tower(best_tower, height))
  Influence limiting;                   ///< the atom with the largest gain in that tower
  std::string text;                     ///< one line for people
};

struct StageProbability {
  std::string atom;
  double p = 0;
};

/// Confidence propagated through the rules' stages.
struct Stages {
  std::vector<StageProbability> atoms;   ///< answers of Objective::stage_queries
  std::vector<StageProbability> towers;  ///< Objective::group_atom per candidate group
  std::vector<StageProbability> sites;   ///< Objective::places_atom per candidate place list
};

struct SearchStats {
  std::vector<size_t> candidates;  ///< candidate towers per height (non-zero probability)
  size_t site_lists = 0;
  size_t expansions = 0;           ///< queue pops
  size_t evaluations = 0;          ///< exact conjunction probabilities computed
  size_t ground_atoms = 0, choices = 0;
  bool reused = false;             ///< weights changed only: no generation, grounding, compilation
  /// The parts of every plan depend on disjoint choices (then the search multiplies their
  /// probabilities and bounds by products; otherwise it conjoins BDDs and bounds by minima).
  bool independent = false;
  std::string grounding;           ///< "lineage" or "problog" (see PlanOptions::grounding)
  std::string fallback;            ///< why the lineage interpreter was not used, when it was not
  std::string limit_hit;           ///< "max_expansions" or "timeout" when the search stopped early
  double generate_ms = 0, ground_ms = 0, compile_ms = 0, search_ms = 0, explain_ms = 0, total_ms = 0;  ///< wall
  double cpu_ms = 0;               ///< CPU time of the calling thread for the whole plan() call
};

struct Result {
  std::optional<Plan> best;        ///< empty: no plan (see reason)
  std::vector<Plan> alternatives;  ///< the next most probable plans, in decreasing probability
  std::string reason;              ///< why there is no plan, when there is none
  bool exact = true;               ///< false when a limit stopped the search (then best may not be optimal)
  std::vector<Avoided> avoided;    ///< blocks in candidate towers but not in the best plan
  Stages stages;
  SearchStats stats;
};

struct PlanOptions {
  /// The group sizes (the block world's tower heights), in the objective's order: the task's goal
  /// fact (task.json facts.goal). Required.
  std::vector<int> heights;
  size_t k = 3;                          ///< alternatives besides the best plan
  double min_prob = 0;                   ///< plans below this probability are not returned
  size_t explain_atoms = 5;              ///< influences per plan
  // Limits (reported in SearchStats::limit_hit, or a PlanError naming the limit).
  size_t max_expansions = 2'000'000;     ///< search queue pops
  double timeout = 60;                 ///< wall time of one search
  size_t max_candidates = 200'000;       ///< candidate towers per height (PlanError "max_candidates")
  uint64_t max_steps = 200'000'000;      ///< inference steps of candidate generation and grounding
  /// The memory one plan may take (MB): the engine's term heap and the growth of the process's
  /// resident memory from the plan's start, in candidate generation and grounding (PlanError
  /// naming "memory"); 0: none. timeout bounds those phases too (from the plan's start).
  uint64_t max_memory_mb = 4096;
  /// How candidates are ground: "lineage" (the program is compiled so that each clause threads
  /// the list of probabilistic choices its proof uses, and the crisp engine runs it: negation of
  /// a ground goal is the negated disjunction of its proofs; ground calls of rule predicates are
  /// memoised, tabled for recursive predicates, so cycles through ground calls terminate, while
  /// cycles through non-ground calls hit max_steps), "problog" (the ProbLog layer's tabled
  /// grounder: any ProbLog program, slower), or "auto": lineage, and problog when the program
  /// has what lineage does not take (probabilistic clauses, query/evidence, if-then-else,
  /// call/N, findall over uncertain goals, a step limit).
  std::string grounding = "auto";
  /// With grounding "auto": the inference steps one lineage query may take before the ProbLog
  /// grounder takes over (stats.fallback says so); 0: max_steps.
  uint64_t lineage_steps = 20'000'000;
  /// The objective's vocabulary: what a plan is, the candidates' generator, the stage atoms
  /// reported and the levels of actions (world::Objective; a task folder's task.json "plan",
  /// read by world::TaskSpec::load). Required: the planner knows no world of its own.
  world::Objective objective;
};

class Session {
 public:
  /// `program`: Prolog/ProbLog text with the rules H, the background knowledge and the
  /// objective. Checked (parsed and loaded) here: throws PlanError.
  explicit Session(std::string program, PlanOptions opts = {}, std::string name = "rules.pl");
  Session(Session&&) noexcept;
  Session& operator=(Session&&) noexcept;
  ~Session();

  /// One frame: perception's weighted atoms and categorical groups (strata::perception's
  /// Grounding{atoms, groups} as is). Throws PlanError.
  Result plan(const std::vector<logic::WeightedAtom>& atoms,
              const std::vector<logic::CategoricalGroup>& groups = {});
  /// Options for the next frames; changing heights or vocabulary forces a rebuild.
  PlanOptions& options();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// One-shot planning: Session(program, opts).plan(atoms, groups).
Result plan(const std::string& program, const std::vector<logic::WeightedAtom>& atoms,
            const std::vector<logic::CategoricalGroup>& groups = {}, const PlanOptions& opts = {});

/// Parses weighted atoms from ProbLog text (`p::atom.` and `p1::a1; p2::a2 :- cond.`), the form
/// perception's to_problog() writes. Every other clause (crisp facts such as goal_heights/1,
/// rules) is returned in `rest`, program text to add to the rules. Throws PlanError.
struct AtomsText {
  std::vector<logic::WeightedAtom> atoms;
  std::vector<logic::CategoricalGroup> groups;
  std::string rest;
};
AtomsText parse_atoms(const std::string& text, const std::string& name = "atoms.pl");

/// JSON of a plan ({"probability","towers","actions","explanation"}) and of a whole result.
std::string to_json(const Plan& p);
std::string to_json(const Result& r);

}  // namespace strata::plan
