// strata/domain/staged.hpp — the staged learner: the targets of World::stages in order, each
// with its own examples and bias; after each, the learned clauses and the stage's injected
// clauses join the background knowledge (B <- B u H_tau). Needs the ilp layer.
//
// Example:
//   const World& w = embedded_world();
//   Repetition r = generate_repetition(w.catalogue, 1, 0);
//   auto demos = make_demonstrations(w, r.train[0]);
//   auto exs = extract_examples(w, r.train[0], demos, stage_targets(w));
//   StagedResult s = learn_staged(w, r.train[0], exs);
//   // s.rules: the rule set H (learned clauses + injected prior knowledge), to load after bk.pl
#pragma once

#include <map>
#include <string>
#include <vector>

#include "strata/domain/demos.hpp"
#include "strata/domain/world.hpp"
#include "strata/ilp/learner.hpp"

namespace strata::domain {

struct StageResult {
  std::string target;
  bool found = false;
  bool complete = false;             ///< the learner's search completed (no limit hit)
  std::vector<std::string> clauses;  ///< learned clauses, standard syntax
  size_t positives = 0, negatives = 0;
  double seconds = 0;
};

struct StagedOptions {
  ilp::LearnOptions learn;
  /// Background of each stage: learned clauses of earlier stages (false) or H_GT's (true).
  bool ground_truth_before = false;
  /// When not empty, each stage's problem is written to export_dir/<target>/ (bk.pl, exs.pl, bias.pl).
  std::string export_dir;
};

struct StagedResult {
  std::vector<StageResult> stages;
  std::map<std::string, std::vector<std::string>> learned;  ///< target -> clauses
  std::string rules;  ///< H: every stage's learned clauses then its injected clauses, in stage order
  double seconds = 0;
};

/// The targets of world.stages, in order.
std::vector<std::string> stage_targets(const World& world);

/// The background text of a stage's problem (bk.pl + task facts + the clauses that joined B).
std::string stage_background(const World& world, const Task& task, const std::string& joined);

/// Learns one stage's target over bk + facts + `joined` (clauses text) from `examples`.
StageResult learn_stage(const World& world, const Task& task, const Stage& stage, const std::string& joined,
                        const std::vector<LabelledExample>& examples, const StagedOptions& opts = {});

/// Learns every stage in order. A target missing from `examples` is an error (WorldError).
StagedResult learn_staged(const World& world, const Task& task,
                          const std::map<std::string, std::vector<LabelledExample>>& examples,
                          const StagedOptions& opts = {});

/// Informative example selection (counterexample-driven, beyond the paper): start from one
/// positive and one negative of `pool` (seeded order), learn, and add the first example of the
/// pool (seeded order) that the learned program misclassifies, until it classifies the whole pool
/// correctly (or the pool is exhausted). The result's `examples` are the selected ones: the
/// demonstrations a teacher would have to show.
struct Selection {
  StageResult stage;                       ///< the last learning run
  std::vector<LabelledExample> examples;   ///< selected, in selection order
  bool consistent = false;                 ///< the final program classifies every pool example correctly
};

Selection select_and_learn_stage(const World& world, const Task& task, const Stage& stage,
                                 const std::string& joined, const std::vector<LabelledExample>& pool,
                                 uint64_t seed, const StagedOptions& opts = {});

/// The staged learner with informative selection for every stage. `selected` (optional) receives
/// each target's selected examples.
StagedResult learn_staged_informative(const World& world, const Task& task,
                                      const std::map<std::string, std::vector<LabelledExample>>& pools,
                                      uint64_t seed, const StagedOptions& opts = {},
                                      std::map<std::string, std::vector<LabelledExample>>* selected = nullptr);

/// Which examples of `examples` the program bk + task facts + `joined` + `clauses` entails.
std::vector<bool> covered(const World& world, const Task& task, const std::string& joined,
                          const std::vector<std::string>& clauses, const std::vector<LabelledExample>& examples);

}  // namespace strata::domain
