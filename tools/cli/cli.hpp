// The strata command line: shared helpers for the subcommands (argument parsing, errors).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "strata/logic/engine.hpp"

#include "defaults.hpp"

namespace strata::domain {
struct World;
}

namespace strata::cli {

/// A usage error: the CLI prints it with the command's usage and exits 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Arguments of one subcommand: `--name value`, `--name=value`, `--flag`, and positionals.
class Args {
 public:
  /// `flags` names the options that take no value.
  Args(const std::vector<std::string>& argv, const std::vector<std::string>& flags);
  bool has(const std::string& name) const { return opts_.count(name) > 0; }
  std::optional<std::string> get(const std::string& name) const;
  std::string get_or(const std::string& name, const std::string& dflt) const;
  uint64_t get_u64(const std::string& name, uint64_t dflt) const;
  /// A finite non-negative number (NaN and infinity are refused).
  double get_double(const std::string& name, double dflt) const;
  /// A timeout in seconds: non-negative, NaN refused; "inf" (or anything above
  /// logic::kNoTimeLimit, about 31 years) is clamped to kNoTimeLimit, which every layer reads as
  /// "no limit" and which converts to clock durations without overflow.
  double get_seconds(const std::string& name, double dflt) const;
  const std::vector<std::string>& positional() const { return pos_; }
  /// Throws UsageError for any option not in `known`.
  void check_known(const std::vector<std::string>& known) const;

 private:
  std::map<std::string, std::string> opts_;
  std::vector<std::string> pos_;
};

struct Command {
  const char* name;
  const char* usage;    ///< one line: arguments and options
  const char* summary;  ///< one line: what it does
  int (*run)(const std::vector<std::string>& args);
};

/// Runs the current command in the strata-perception executable (exec; returns only by throwing).
int forward_perception(const std::vector<std::string>& args);
/// Runs `strata-perception COMMAND ARGS...` in place of this process (exec, after flushing
/// stdout and stderr); returns only by throwing std::runtime_error when it cannot.
int run_in_perception(const std::string& command, const std::vector<std::string>& args);
/// A whole file's bytes; throws std::runtime_error naming the path and the reason.
std::string read_text(const std::string& path);
/// The engine limits of the options --max-depth, --max-steps, --timeout (seconds, one deadline
/// from now for the whole command; `default_timeout` when absent) and --max-memory (MB: the term
/// heap, and the growth of resident memory from now, which counts builtins' allocations).
logic::Limits limit_options(const Args& a, double default_timeout);
/// Whether a file name has an image's extension (png, jpg, jpeg, pgm, ppm, bmp; any case).
bool is_image_path(const std::string& path);

int cmd_prove(const std::vector<std::string>& args);
int cmd_check(const std::vector<std::string>& args);
int cmd_prob(const std::vector<std::string>& args);
int cmd_mpe(const std::vector<std::string>& args);
int cmd_explain(const std::vector<std::string>& args);
int cmd_learn(const std::vector<std::string>& args);
int cmd_render(const std::vector<std::string>& args);
int cmd_perceive(const std::vector<std::string>& args);
int cmd_calibrate(const std::vector<std::string>& args);
int cmd_perception_report(const std::vector<std::string>& args);
int cmd_block_plan(const std::vector<std::string>& args);
int cmd_train(const std::vector<std::string>& args);
int cmd_experiment(const std::vector<std::string>& args);
int cmd_plan(const std::vector<std::string>& args);
int cmd_batch(const std::vector<std::string>& args);
int cmd_merge(const std::vector<std::string>& args);
/// The rules learned from the embedded demonstrations, from the cache (learned and cached on
/// first use); returns the cached file's path. Only in strata-perception.
std::string learned_rules_cached(const strata::domain::World& world, bool quiet);
int cmd_submit(const std::vector<std::string>& args);
int cmd_robustness(const std::vector<std::string>& args);
/// A robustness run's knobs (--noise K, or --knobs K1,K2,...|all, without repeats) and levels
/// (--levels, sorted, without repeats): its cells are their product. Throws UsageError. Only in
/// strata-perception (`submit slurm robustness` counts the array's tasks with it).
struct RobustnessGrid {
  std::vector<std::string> knobs;
  std::vector<double> levels;
};
RobustnessGrid robustness_grid(const Args& a);

}  // namespace strata::cli
