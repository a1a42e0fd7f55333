// Experiments split over machines (issue #18): `strata robustness --shard I/N` and
// `strata experiment paper --shard I/N` each write a shard folder — shard.json, the manifest
// (kind, shard, shards, what ran, and a digest per part of what determines the results), and
// records.jsonl, the raw records of what ran — and `strata merge` turns the folders of every
// shard back into exactly the files (and the stdout report) of the one-machine run.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace strata::domain {
struct RobustnessOptions;
struct RobustnessCell;
struct RobustnessSweep;
struct RobustnessResult;
struct ExperimentOptions;
struct ExperimentTaskRecord;
struct ExperimentResult;
struct World;
}  // namespace strata::domain

namespace strata::cli {

/// A --shard I/N option: part `index` of `count` (0 <= index < count).
struct ShardSpec {
  size_t index = 0, count = 1;
};
/// Parses "I/N"; throws UsageError("--shard takes I/N ...") for anything else.
ShardSpec parse_shard(const std::string& value);

/// The 64-bit FNV-1a hash of `bytes` (domain::stable_hash) as 16 lower-case hex digits.
std::string fnv1a_hex(std::string_view bytes);

/// The digest (FNV-1a, hex) of everything of a task the experiment and the staged learner read:
/// its Prolog texts, catalogue, layout, stages and task.json's facts, examples, rule match,
/// negative rates and generator. Shards of one experiment and an entry of batch's rules cache
/// are keyed by it.
std::string world_digest(const domain::World& w);

/// The digest of what perception reads of a task folder besides the calibration (Perceiver:
/// world.json and catalogue.json).
std::string perception_data_digest(const std::string& task_dir);

/// Whether `input` is a folder holding a shard.json of that kind (a robustness run's shard, an
/// experiment's shard). False for anything else, unreadable manifests included.
bool is_robustness_shard(const std::filesystem::path& input);
bool is_experiment_shard(const std::filesystem::path& input);

/// Merges the folders of every shard of one robustness run into `out_dir`: with one knob its
/// sweep files, with --knobs the summary files and one folder per knob, exactly as the
/// one-machine run writes them, and the same report on stdout. Throws std::runtime_error naming
/// the problem for a missing shard, a shard given twice, different shard counts, a part (options,
/// rules, calibration, data) that differs from shard 0's, a shard that ran other cells, or a cell
/// with missing or repeated scenes. In `strata` (without perception) it hands the merge to
/// strata-perception (exec). Returns the exit code (0).
int merge_robustness_shards(const std::string& out_dir, const std::vector<std::string>& shard_dirs);
/// The same for `strata experiment paper --shard`: results.json, results.csv, results.svg and
/// learned_rules.pl in `out_dir`, the table on stdout. Refuses as above (parts: options, world;
/// a repetition with missing training tasks).
int merge_experiment_shards(const std::string& out_dir, const std::vector<std::string>& shard_dirs);

// --- shared with the commands (robustness.cpp, domain.cpp) ---

/// Writes `dir`/records.jsonl (one line per scene: {"cell": C, "record": scene_record_json})
/// and then `dir`/shard.json, each atomically (a folder with a shard.json is whole). Needs the
/// perception build (strata-perception).
void write_robustness_shard(const std::string& dir, const ShardSpec& spec, const domain::RobustnessOptions& opts,
                            const std::vector<domain::RobustnessCell>& cells);
/// Writes `dir`/records.jsonl (one experiment_record_json per line) and then `dir`/shard.json.
void write_experiment_shard(const std::string& dir, const ShardSpec& spec, const domain::World& world,
                            const domain::ExperimentOptions& opts, const std::vector<domain::ExperimentTaskRecord>& records);

/// One sweep's files where the one-machine run writes them: `out_dir`, or `out_dir`/KNOB with
/// several knobs (opts.summary). (robustness.cpp; perception build only.)
void write_robustness_sweep(const std::string& out_dir, const domain::RobustnessOptions& opts,
                            const domain::RobustnessSweep& sweep);
/// The end of `strata robustness`: the sweeps' files when `write_sweeps`, the reports on stdout,
/// the planning time on stderr, the summary files with several knobs. Returns the exit code.
int finish_robustness(const std::string& out_dir, const domain::RobustnessOptions& opts,
                      const domain::RobustnessResult& result, bool write_sweeps);
/// The end of `strata experiment paper`: results.json/csv/svg and learned_rules.pl in `out`
/// (created when missing), the table on stdout, timing on stderr. Returns the exit code.
int finish_experiment(const std::string& out, const domain::ExperimentOptions& opts,
                      const domain::ExperimentResult& result);

}  // namespace strata::cli
