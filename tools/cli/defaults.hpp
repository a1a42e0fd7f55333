// The command line's default limits, in one place, each with its reason. Every verb that takes
// --timeout S, --max-steps N, --max-depth N or --max-memory MB gives them one meaning (the wall
// time, inference steps, proof depth and memory of the work named below); `strata VERB --help`
// prints its verb's line of this table and docs/cli.md shows all of it. A limit that is hit is
// reported, never silent (docs/limits.md).
#pragma once

#include <string>

#include "strata/domain/experiment.hpp"

namespace strata::cli {

struct LimitDefault {
  const char* verbs;       ///< the verbs it applies to
  double timeout;          ///< seconds
  const char* covers;      ///< what the timeout bounds
  const char* reason;      ///< why this value
};

/// One inference over one program: prove, prob (exact and --approx sample), mpe, explain.
inline constexpr LimitDefault kInference{
    "prove, prob, mpe, explain", 300, "the whole command (loading the program, then proving or grounding, "
    "compiling and evaluating)",
    "every ProbLog conformance program and ../shared/bench/prob program takes under 0.1 s, so five minutes is "
    "room for programs thousands of times larger, and a recursion over an unbounded domain still ends with an "
    "error in minutes"};
/// Loading files only (directives run).
inline constexpr LimitDefault kCheck{
    "check", 60, "each file's loading (its directives)",
    "check only parses and loads: a directive that runs for a minute is a mistake to report, not work to wait for"};
/// Anytime bounds: the budget is a quality knob, the last finished depth is returned.
inline constexpr LimitDefault kBounds{
    "prob --approx bounds", 10, "the deepening of the bounds",
    "anytime: the bounds of the last finished depth are returned when the time is up, so the budget trades "
    "tightness for time rather than guarding against a runaway"};
/// Learning one Popper task.
inline constexpr LimitDefault kLearn{
    "learn", 600, "the whole search",
    "the budget Popper v3.1.0 was measured with on its example tasks (../shared/conformance/popper, "
    "--timeout 600); the search ends with the best program found so far, reported as not proved optimal"};
/// One frame's plan.
inline constexpr LimitDefault kPlan{
    "plan, batch", 60, "each plan (candidate generation, grounding, search, explanations)",
    "a frame's plan takes milliseconds (median 7 ms); a robot that waits a minute for one has no use for it, "
    "and a batch must move on to the next image"};
/// Learning the block world's targets from demonstrations.
inline constexpr LimitDefault kTrain{
    "train, experiment", domain::kLearnTimeout, "each target's learning in each repetition",
    "the paper's targets are learned in 3 ms to 4 s of CPU (tower_site/1 inventing its neighbour predicate "
    "the slowest), up to several times that on a loaded machine; an experiment runs hundreds of repetitions, "
    "so one stuck target must not hold it for long"};

inline constexpr const LimitDefault* kLimitDefaults[] = {&kInference, &kCheck, &kBounds, &kLearn, &kPlan, &kTrain};

/// The --help line for `verb`: "--timeout S: default N s (covers; reason)", or "" when the verb
/// takes no --timeout.
std::string limit_help(const std::string& verb);

}  // namespace strata::cli
