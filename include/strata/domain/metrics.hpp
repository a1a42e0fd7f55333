// strata/domain/metrics.hpp — the paper's metrics: goal satisfaction, logical rule match (on
// every ground query over a task's objects, sites and levels) and syntactic match up to renaming.
#pragma once

#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "strata/domain/world.hpp"

namespace strata::domain {

/// The clauses of `program` whose head is `pred` (any arity), written in standard syntax, each
/// ending in '.'. Throws logic::ParseError.
std::vector<std::string> clauses_of(std::string_view program, const std::string& pred);

/// H_GT's clauses of the predicates no stage learns (with the block world's stages.txt: anchor_neighbour/1,
/// which H_GT's tower_site/1 calls).
std::vector<std::string> auxiliary_clauses(const World& world);

/// A rule set for evaluation: for each stage of `world.stages` in order, the learned clauses of
/// its target when `learned` has them (followed by the stage's injected clauses), else H_GT's
/// clauses for it; then, when some stage took H_GT's, H_GT's auxiliary clauses.
std::string combine_rules(const World& world, const std::map<std::string, std::vector<std::string>>& learned);

/// Plans with `rules` and judges the plan's final state with H_GT. False when there is no plan.
bool goal_satisfaction(const World& world, const Task& task, std::string_view rules);

struct RuleMatch {
  bool equal = true;
  size_t queries = 0;      ///< ground queries compared
  size_t mismatches = 0;
  std::string example;     ///< one query on which they differ (empty when equal)
};

/// `rules` against H_GT on every ground query of the task: the queries of task.json's
/// "rule_match" templates whose target is one of world.stages' (for the block world:
/// target_z(B,Z) for each block and level, anchor_neighbour(S) for each site, tower_site(L) for
/// each list of 1..3 distinct sites, tower_from(T,Z) for each list of 1..4 distinct blocks and
/// each level); a target without a template: no queries.
RuleMatch rule_match(const World& world, const Task& task, std::string_view rules);

/// `text` (clauses) with every occurrence of the name `from` as a whole word (a predicate's
/// calls and definitions) replaced by `to`.
std::string rename_predicate(std::string_view text, const std::string& from, const std::string& to);

/// True when the clauses of `preds` in `learned` and in `reference` are the same sets up to
/// variable renaming and the order of body literals; a predicate `learned` invented
/// (<target>_inv1) may stand for one `reference` defines besides `preds`, its clauses then
/// compared too (tower_site_inv1 for H_GT's anchor_neighbour).
bool syntactic_match(std::string_view learned, std::string_view reference, const std::vector<std::string>& preds);

}  // namespace strata::domain
