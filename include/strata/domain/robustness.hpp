// strata/domain/robustness.hpp — the robustness experiment: how well plans hold up as
// perception gets worse (the library behind `strata robustness`; needs the perception and plan
// layers: it is its own library, strata::robustness, so that strata::domain does not pull in
// OpenCV).
//
// For each noise level, rendered test scenes of the block world are perceived and planned by
// three methods on the same (paired) scenes — the probabilistic planner on the calibrated atoms,
// a crisp baseline that thresholds detections at 0.5 and takes each attribute's most probable
// value, and an oracle with the scene's true atoms — and each plan is executed in the simulator
// and judged in the true world with H_GT. Per level it reports success with intervals, the plan
// probability's calibration (ECE, Brier, log loss), the paired difference probabilistic - crisp,
// and the calibration of the atoms themselves (per kind of atom, and of the events a plan
// assumes, with their dependence within a scene); several knobs run in one call.
//
// Example:
//   RobustnessOptions o;
//   o.knobs = {"tagsize"};
//   o.levels = {0, 1.5};
//   o.scenes = 3;
//   RobustnessResult r = run_robustness(embedded_world(), o);
//   for (const auto& f : sweep_files(r.sweeps[0], o)) write(f.name, f.text);  // robustness.json, ...
//
// Results are deterministic in the options (any `jobs`); CPU times are reported apart
// (SceneRecord::plan_cpu_ms) and are in no file. Nothing is written: the caller writes files.
// Errors: throws plan::PlanError (rules that do not load), perception::PerceptionError or
// world::WorldError (data, calibration); a scene that fails is recorded (SceneRecord::error).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "strata/domain/world.hpp"
#include "strata/world/vocabulary.hpp"

namespace strata::domain {

/// The methods compared, in the order of SceneRecord::out: "probabilistic", "crisp", "oracle".
constexpr int kRobustnessMethods = 3;
const char* robustness_method(int m);

struct RobustnessOptions {
  /// Each one of perception::noise_knobs() or a mixture K1+K2+... whose knobs all take the level.
  std::vector<std::string> knobs;
  std::vector<double> levels = {0, 1, 2, 3};  ///< in [0, 3], ascending
  int scenes = 20;                            ///< scenes per level (the same scenes at every level)
  int spares = 0;                             ///< generate_repetition's spares (0 to 4)
  uint64_t seed = 1;
  /// "catalogue": identity (and so the attributes) from the tag, the uncertainty is the
  /// detection's; "perceived": attributes read from the image as well.
  std::string mode = "catalogue";
  std::string rules;  ///< the rule set H (Prolog text); empty: the world's H_GT
  std::string rules_name = "H_GT (datasets/block_assembly/h_gt.pl)";
  std::vector<int> heights = {2, 3, 4};  ///< the goal's tower heights
  /// Perception's task folder (world.json, catalogue.json, calibration.json), or a data folder
  /// holding block_assembly/ (perception::task_folder); empty: the world's folder, else
  /// world::default_data_dir().
  std::string data_dir;
  std::string calibration;               ///< calibration file; empty: the default calibration
  unsigned jobs = 1;                     ///< scenes perceived and planned in parallel
  /// Several knobs: a summary over knobs (summary_files) and each sweep in a folder of its own.
  bool summary = false;
  /// Called after each scene with (scenes done, scenes in all), one call at a time (from the
  /// worker threads, serialised).
  std::function<void(size_t done, size_t total)> progress;
};

/// A method's plan on one scene, and whether it reached the goal in the true world.
struct Outcome {
  bool has_plan = false;
  bool success = false;
  double probability = 0;          ///< the planner's probability that the plan reaches the goal
  std::optional<world::Plan> plan; ///< the best plan as the planner returned it, or none
  std::string reason;              ///< why there is no plan, or why it failed in the simulator
};

/// A perceived probability and the truth of its atom (1 true, 0 false).
struct Prediction {
  double p;
  int y;
};
/// A plan's assumption: "block(b7)&material(b7,stone)" or "\+blocked(s21)", with its probability.
struct Assumption {
  std::string what;
  double p;
};

/// The kinds of atoms whose calibration is reported: detections (block/1), the top label of each
/// attribute of a truly present block, obstacle markers (blocked/1), and the events a
/// probabilistic plan assumes (each used block real and of the material its level needs, each
/// used site free).
constexpr int kAtomKinds = 6;
const char* atom_kind(int k);  ///< "block", "color", "material", "shape", "blocked", "plan_events"

struct SceneRecord {
  int level_index = 0, scene = 0;
  std::string task;
  int detections = 0;
  Outcome out[kRobustnessMethods];
  std::vector<Prediction> atoms[kAtomKinds];   ///< the probabilistic method's atoms with their truth
  std::vector<Assumption> false_events;        ///< the probabilistic plan's assumptions that are false
  std::vector<Assumption> crisp_false_events;  ///< the crisp plan's, with their perceived probabilities
  double plan_cpu_ms = 0;                      ///< the probabilistic planner's CPU time (in no file)
  std::string error;  ///< a scene that could not be evaluated (counted as failures of every method)
};

struct MethodSummary {
  double rate = 0, lo = 0, hi = 1, mean_probability = 0, ece = 0, brier = 0, log_loss = 0;
  size_t successes = 0, plans = 0;
};

/// One knob's sweep over the levels.
struct RobustnessSweep {
  std::string knob;
  std::vector<SceneRecord> records;              ///< level-major: records[level * scenes + scene]
  std::vector<std::vector<MethodSummary>> sums;  ///< [level][method]
  std::vector<std::pair<double, int>> py;        ///< the probabilistic plans' (P, success), all levels
  double plan_ece = 0, plan_brier = 0, plan_log_loss = 0;  ///< of those, over all levels
  size_t errors = 0;                             ///< scenes that could not be evaluated
  std::string json;                              ///< robustness.json's text
};

struct RobustnessResult {
  std::vector<RobustnessSweep> sweeps;  ///< one per knob, in the options' order
};

/// Checks the options before anything runs: every knob (or each part of a mixture K1+K2) is one of
/// perception::noise_knobs(), at least one knob, levels in [0, 3] and ascending, scenes > 0,
/// spares 0 to 4, mode "catalogue" or "perceived", heights positive. Throws world::WorldError
/// saying which (run_robustness calls it first).
void check_robustness_options(const RobustnessOptions& opts);

/// Runs every knob's sweep. `sweep_done`, when given, is called after each sweep (before the
/// next starts), e.g. to write its files.
RobustnessResult run_robustness(const World& world, const RobustnessOptions& opts,
                                const std::function<void(const RobustnessSweep&)>& sweep_done = {});

/// The experiment in parts, for runs split over machines (`strata robustness --shard I/N`, then
/// `strata merge`). A cell is one (knob, level) pair; cells are numbered knob-major: cell c is
/// knob c / levels.size() at level c % levels.size(). A scene's task, layout and rendering seed
/// depend only on (seed, spares, scene) and its noise only on (knob, level), so a cell run alone
/// gives the same records as the same cell in a whole run.
struct RobustnessCell {
  size_t index = 0;                  ///< the cell's number (see above)
  size_t knob = 0, level = 0;        ///< indices into the options' knobs and levels
  std::vector<SceneRecord> records;  ///< its scenes in order: records[s].scene == s
};

/// The number of cells of the options: knobs.size() * levels.size().
size_t robustness_cell_count(const RobustnessOptions& opts);

/// Runs the cells `cells` (numbers as above, each below robustness_cell_count, no repeats) with
/// every scene of each, and returns them in the order given. Checks the options first
/// (check_robustness_options) and throws WorldError for a bad cell number; otherwise throws
/// what run_robustness throws. `opts.progress` counts the scenes of these cells.
std::vector<RobustnessCell> run_robustness_cells(const World& world, const RobustnessOptions& opts,
                                                 const std::vector<size_t>& cells);

/// One knob's sweep rebuilt from its records: the summaries, the calibration and
/// robustness.json, exactly as run_robustness computes them. `records` must hold each
/// (level_index, scene) of the options once, in any order (they are sorted level-major);
/// throws WorldError naming the first (level, scene) that is missing, repeated or out of range.
RobustnessSweep summarize_sweep(const std::string& knob, std::vector<SceneRecord> records,
                                const RobustnessOptions& opts);

/// A SceneRecord as one line of JSON (no newline) holding every field, plan_cpu_ms included;
/// doubles are written so that they read back to the same bits. scene_record_from_json reads it
/// back; it throws WorldError saying which field is missing or malformed.
std::string scene_record_json(const SceneRecord& record);
SceneRecord scene_record_from_json(const std::string& text);

/// A file of the experiment's output: its name (relative to the output folder) and its text.
struct OutputFile {
  std::string name, text;
};
/// robustness.json, scenes.jsonl, robustness.svg and reliability.svg of one sweep.
std::vector<OutputFile> sweep_files(const RobustnessSweep& sweep, const RobustnessOptions& opts);
/// summary.json, summary.tsv, robustness.svg (every knob) and reliability.svg (pooled).
std::vector<OutputFile> summary_files(const RobustnessResult& result, const RobustnessOptions& opts);
/// The sweep's table for people (per level and method), its calibration line, and the first
/// scene where acting on the probabilities made the difference.
std::string sweep_report(const RobustnessSweep& sweep, const RobustnessOptions& opts);
/// The pooled calibration of the plan probability over every sweep, one line.
std::string summary_report(const RobustnessResult& result);

}  // namespace strata::domain
