// strata/domain/experiment.hpp — the paper's experiment (needs the ilp layer).
//
// For each repetition (seeded) and each of its 4 training tasks: demonstrations from H_GT,
// examples per target, stratified subsampling; then, for each fraction of the example budget,
// (a) each target learned alone (the earlier targets' H_GT in B) and evaluated with H_GT for the
// others, and (b) the staged learner over every target, evaluated as a whole. Metrics: goal
// satisfaction on the training task and on the repetition's test task (plan with the rules,
// judged with H_GT), logical rule match on the test task, syntactic match up to renaming.
// Everything is deterministic in the options; timings are reported apart (ExperimentResult::timing)
// and are not part of json()/csv()/svg().
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "strata/domain/staged.hpp"
#include "strata/domain/world.hpp"
#include "strata/ilp/learner.hpp"

namespace strata::domain {

/// The default time limit of each target's learning in train and the experiment, in seconds (the
/// CLI's too, tools/cli/defaults.hpp): the targets take 3 ms to 4 s of CPU, tower_site/1 inventing
/// its neighbour predicate the slowest, several times that on a loaded machine.
inline constexpr double kLearnTimeout = 60;

struct ExperimentOptions {
  int reps = 10;
  uint64_t seed = 1;
  /// Fraction of each target's negatives kept by the stratified subsampling; a target not here
  /// takes task.json's experiment.negative_rate, and 1 when that has none either.
  std::map<std::string, double> negative_rate;
  /// Fractions of the subsampled examples for the sweep (the last should be 1: the full budget).
  std::vector<double> fractions = {0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.7, 1.0};
  std::string export_dir;  ///< when set: DIR/rep<R>/task<T>/<target>/ for the full budget
  ilp::LearnOptions learn = [] {
    ilp::LearnOptions o;
    o.timeout = kLearnTimeout;
    return o;
  }();
  int jobs = 1;  ///< training tasks evaluated in parallel (results do not depend on it)
  /// "random": the paper's stratified random sampling, swept over `fractions`. "informative":
  /// counterexample-driven selection from every extracted example (select_and_learn_stage); one
  /// point, whose demonstrations are the selected examples.
  std::string select = "random";
  std::function<void(const std::string&)> progress;  ///< one line per finished training task
};

struct Scores {
  double goal_train = 0, goal_test = 0, rule_match = 0, syntactic = 0;
  double examples = 0;  ///< mean number of pos/neg lines (for "all": summed over targets)
  size_t evaluations = 0;
};

struct SweepPoint {
  double fraction = 0;
  std::map<std::string, Scores> scores;  ///< per target and "all"
};

struct ExperimentResult {
  std::vector<std::string> keys;  ///< the targets in stage order, then "all"
  std::vector<SweepPoint> sweep;  ///< one per fraction; the last is the full budget
  std::map<std::string, std::optional<double>> demos_needed;  ///< nullopt: 100% never reached
  std::vector<std::string> example_rules;  ///< the learned rule set H of rep 0, task 0 (full budget)
  std::string example_task;
  int reps = 0;
  uint64_t seed = 0;
  std::string select;
  /// The task's published demonstrations needed (task.json experiment.reference; the block
  /// world's: the paper's, keys <target> and <target>_hand_picked), written to results.json as
  /// "<reference_name>_demos_needed" when reference_name is set.
  std::string reference_name;
  std::map<std::string, double> reference;
  struct Timing {
    std::vector<double> task_seconds;  ///< per training task: staged learning + planning the test task
    double total_seconds = 0;
  } timing;

  const std::map<std::string, Scores>& full() const { return sweep.back().scores; }
  std::string json() const;
  std::string csv() const;
  std::string svg() const;  ///< goal satisfaction (test) and rule match against demonstrations
};

/// Runs the experiment. Throws WorldError / ilp::TaskError / logic errors on unusable input.
/// The same as run_experiment_reps over every repetition, then summarize_experiment (and the
/// timing).
ExperimentResult run_paper_experiment(const World& world, const ExperimentOptions& opts = {});

/// The experiment in parts, for runs split over machines (`strata experiment paper --shard I/N`,
/// then `strata merge`): each repetition's training tasks evaluated apart, then the aggregation.
/// A repetition's tasks and samples depend only on (seed, rep), so a repetition run alone gives
/// the same records as in a whole run (given that learning finishes within the timeout, as the
/// whole run's determinism needs too).

/// One method's evaluation on one training task at one fraction of the budget.
struct TaskEvaluation {
  bool goal_train = false, goal_test = false, match = false, syntactic = false;
  double examples = 0;  ///< pos/neg lines learned from (for "all": summed over targets)
};

/// A training task's raw outcome: everything the aggregation reads.
struct ExperimentTaskRecord {
  int rep = 0, task = 0;   ///< the repetition and its training task
  std::string task_name;   ///< the training task's name (learned_rules.pl names rep 0's task 0)
  std::vector<std::map<std::string, TaskEvaluation>> by_fraction;  ///< [fraction][target or "all"]
  std::vector<std::string> full_rules;  ///< the staged learner's rules at the full budget, by line
  double task_seconds = 0;  ///< staged learning + planning the test task (timing: in no file)
};

/// What the aggregation needs of the world: the targets in stage order, and the number of
/// training tasks of every repetition.
struct ExperimentShape {
  std::vector<std::string> targets;
  size_t tasks_per_rep = 0;
  std::string reference_name;              ///< task.json experiment.reference_name
  std::map<std::string, double> reference; ///< published demonstrations needed, printed beside ours
};
ExperimentShape experiment_shape(const World& world, const ExperimentOptions& opts);

/// The options as run_paper_experiment runs them: "informative" sweeps the full budget only.
/// Throws WorldError for an unknown selection or fractions that do not end with 1.
ExperimentOptions normalized_experiment_options(const ExperimentOptions& opts);

/// Runs every training task of the repetitions `reps` (each in [0, opts.reps), no repeats) and
/// returns their records in (rep, task) order. `opts.progress` reports these tasks only. Throws
/// what run_paper_experiment throws, and WorldError for a bad repetition number.
std::vector<ExperimentTaskRecord> run_experiment_reps(const World& world, const ExperimentOptions& opts,
                                                      const std::vector<int>& reps);

/// The result from the records of every repetition: exactly run_paper_experiment's (its timing
/// holds the records' task_seconds; total_seconds is their sum). `records` must hold each
/// (rep, task) of [0, opts.reps) x [0, shape.tasks_per_rep) once, in any order, each with one
/// entry per fraction holding every target and "all"; throws WorldError naming the first
/// (rep, task) that is missing, repeated, out of range or incomplete.
ExperimentResult summarize_experiment(const ExperimentOptions& opts, const ExperimentShape& shape,
                                      std::vector<ExperimentTaskRecord> records);

/// A record as one line of JSON (no newline), every field; doubles read back to the same bits.
/// experiment_record_from_json reads it back; throws WorldError saying which field is wrong.
std::string experiment_record_json(const ExperimentTaskRecord& record);
ExperimentTaskRecord experiment_record_from_json(const std::string& text);

/// The rule set H learned from the embedded demonstrations, as `strata train` learns it: the
/// paper's protocol on training task `task` of repetition `rep` (seeded) at the full example
/// budget, then the staged learner. `text` is H with a header comment, to load after bk.pl.
struct TrainOptions {
  uint64_t seed = 1;
  int rep = 0;
  int task = 0;
  double timeout = kLearnTimeout;  ///< seconds per target
  std::string export_dir;  ///< when set: each stage's Popper task directory
};
struct TrainResult {
  StagedResult staged;
  std::string task_name;
  size_t demonstrations = 0;
  bool complete = false;  ///< every target learned
  std::string text;
};
TrainResult train_rules(const World& world, const TrainOptions& opts = {});

/// The negative rate of `target`: opts.negative_rate's, else the task's (task.json), else 1.
double negative_rate_for(const World& world, const ExperimentOptions& opts, const std::string& target);

}  // namespace strata::domain
