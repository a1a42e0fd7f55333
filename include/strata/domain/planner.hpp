// strata/domain/planner.hpp — the crisp planner and the simulator of the block-assembly world.
//
// The planner consumes a rule set H (learned, or H_GT) and the hand-coded objective
// (objective.pl) and nothing else of the domain: for each goal height it enumerates candidate
// towers (ordered tuples of the task's distinct blocks) and keeps those objective_tower/2 accepts
// under H; it enumerates candidate site lists (ordered tuples of distinct sites) and keeps those
// objective_sites/1 accepts; it combines them depth first (towers in task order, no block twice)
// and returns the first combination objective/2 accepts, compiled bottom-up into pick/place
// actions.
//
// The simulator applies the paper's deterministic transition function: pick(B) needs an empty
// hand and B clear (nothing on it); place(B, S, Z) needs B held and Z the level just above the
// top of site S (z1 on an empty site, at most z4). A goal is judged on a final state with H_GT:
// some order of the occupied sites' towers satisfies objective/2.
//
// Example:
//   const World& w = embedded_world();
//   Repetition r = generate_repetition(w.catalogue, 1, 0);
//   Planner p(w, r.test, w.h_gt);
//   std::optional<Plan> plan = p.first();          // plan->actions: pick(b3), place(b3,s22,z1), ...
//                                                  // plan->towers: {site, blocks bottom first}, in goal order
//   Simulator sim(w, r.test);
//   Execution e = sim.execute(plan->actions);      // e.goal == true
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "strata/domain/world.hpp"

namespace strata::domain {

// A plan and its actions are the world vocabulary's (strata/world/vocabulary.hpp), the same
// types the probabilistic planner returns; the crisp planner's plans have probability 1.
using world::Action;
using world::Plan;
using world::Tower;

/// The bottom-up pick/place sequence that builds `towers` at `sites`.
std::vector<Action> compile_plan(const std::vector<std::vector<std::string>>& towers,
                                 const std::vector<std::string>& sites, const std::vector<std::string>& levels);

struct PlannerOptions {
  uint64_t max_checks = 1'000'000;   ///< objective/2 checks before giving up
  uint64_t max_steps = 50'000'000;   ///< inference steps of one enumeration query
};

struct PlannerStats {
  std::vector<size_t> candidate_towers;  ///< per goal height
  size_t candidate_site_lists = 0;
  uint64_t checks = 0;
  uint64_t limit_hits = 0;  ///< queries H cut off (a looping rule set); those candidates are rejected
};

class Planner {
 public:
  /// Throws logic::ParseError when `rules` does not parse.
  Planner(const World& world, const Task& task, std::string_view rules, PlannerOptions opts = {});
  ~Planner();
  Planner(const Planner&) = delete;
  Planner& operator=(const Planner&) = delete;

  /// The first goal-satisfying plan under the rules, or nullopt.
  std::optional<Plan> first();
  /// Every goal-satisfying plan (at most `max`), in the planner's enumeration order.
  std::vector<Plan> all(size_t max = SIZE_MAX);
  const PlannerStats& stats() const { return stats_; }

 private:
  struct Impl;
  Impl* impl_;
  PlannerStats stats_;
};

struct Position {
  std::string site;  ///< empty: the staging area (or the hand, see State::held)
  int level = 0;     ///< 1..4 on a site
};

struct State {
  std::map<std::string, Position> at;  ///< every block of the task
  std::string held;                    ///< the block in the hand, or empty
};

struct Execution {
  bool valid = true;   ///< every action was applicable
  std::string error;   ///< the first inapplicable action and why
  size_t steps = 0;    ///< actions applied
  std::vector<State> states;  ///< x0, x1, ... (x0 included)
  bool goal = false;   ///< the final state satisfies the goal under H_GT (false when invalid)
};

class Simulator {
 public:
  Simulator(const World& world, const Task& task);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  /// Every block in the staging area, the hand empty.
  State initial() const;
  /// Applies `a` to `s` (the transition function). False, with `why`, when not applicable.
  bool apply(State& s, const Action& a, std::string* why = nullptr) const;
  /// The towers standing on sites, bottom first, with their sites in site order.
  std::vector<std::vector<std::string>> towers(const State& s, std::vector<std::string>* sites) const;
  /// The goal under H_GT: some ordering of the standing towers satisfies objective/2.
  bool goal_satisfied(const State& s);
  /// Runs `plan` from initial(); `record_states` false leaves Execution::states with x0 only.
  Execution execute(const std::vector<Action>& plan, bool record_states = true);

 private:
  struct Impl;
  Impl* impl_;
};

}  // namespace strata::domain
