// strata/domain/demos.hpp — demonstrations, the examples of each target, subsampling, and the
// export of a learning problem as a Popper task directory.
//
// Positive demonstrations are every plan the planner finds with H_GT; negative ones perturb each
// positive plan: two objects swapped, of different classes (task.json
// generator.class_attribute: the block world's material) or within one group, an object replaced by a distractor, a group moved to another
// place (any place the plan does not use) or the first group's place swapped with another's; a
// perturbation is kept when its final state does not satisfy the goal. Examples are read off
// every state after a place action by task.json's "examples" templates and labelled with H_GT
// (docs/tasks.md; the block world's: datasets/block_assembly/README.md).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "strata/domain/planner.hpp"
#include "strata/domain/world.hpp"

namespace strata::domain {

struct Demonstration {
  std::vector<Action> actions;
  bool positive = true;
  std::string kind;  ///< "plan", "swap", "distractor", "site"
};

/// Every positive demonstration (H_GT plans) then the negatives, in a fixed order.
std::vector<Demonstration> make_demonstrations(const World& world, const Task& task);

struct LabelledExample {
  std::string atom;  ///< a ground atom of a target
  bool positive = true;
};

/// The targets whose examples task.json's "examples" read off a state, in their order.
std::vector<std::string> extractable_targets(const World& world);

/// The distinct examples of each target in `targets` over every state of every demonstration,
/// first-seen order, labelled with H_GT. Throws WorldError for a target it cannot extract.
std::map<std::string, std::vector<LabelledExample>> extract_examples(const World& world, const Task& task,
                                                                     const std::vector<Demonstration>& demos,
                                                                     const std::vector<std::string>& targets);

/// Stratified subsampling: every positive, and each negative with probability `negative_rate`,
/// decided by a generator seeded from (seed, a stable offset of `target`, `task_key`).
std::vector<LabelledExample> subsample(const std::vector<LabelledExample>& pool, double negative_rate, uint64_t seed,
                                       const std::string& target, uint64_t task_key);

/// The first `n` examples of a stratified order of `examples`: positives and negatives shuffled
/// apart (seeded) and taken in proportion, at least one of each class when both exist.
std::vector<LabelledExample> budget(const std::vector<LabelledExample>& examples, size_t n, uint64_t seed);

/// `pos(A).` / `neg(A).` lines.
std::string exs_text(const std::vector<LabelledExample>& examples);

/// Writes DIR/bk.pl, DIR/exs.pl and DIR/bias.pl (creating DIR). Throws WorldError.
void write_popper_task(const std::string& dir, const std::string& bk, const std::string& exs, const std::string& bias);

/// A stable 64-bit hash of a string (FNV-1a).
uint64_t stable_hash(const std::string& s);

}  // namespace strata::domain
