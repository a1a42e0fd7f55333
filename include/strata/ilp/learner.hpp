// strata/ilp/learner.hpp — learning a predicate from examples, background knowledge and a bias.
//
// strata's learner works in Popper's "learning from failures" style: it generates clauses in
// increasing size (the bias decides which), tests each against the examples with the logic
// engine, and prunes with what a test shows — a clause that entails a negative example is not a
// solution and its generalisations are not generated; one that entails no positive example, or
// only positives a smaller clause already covers, has its specialisations pruned. Consistent
// clauses are combined into the smallest program covering every positive example by an exact
// search over their coverage (Popper's combine stage). Recursive programs (base and recursive
// clauses) are generated and tested whole, up to Bias::max_clauses clauses.
//
// The result is optimal in Popper's sense when the search completes: no smaller program of the
// hypothesis space (size = sum over clauses of 1 + body literals) covers every positive and no
// negative example. With LearnOptions::noisy the objective is instead the minimum of
// false negatives + false positives + size (Popper's MDL); with example weights, of the weighted
// errors + size.
//
// Example (staged use, everything in memory):
//   using namespace strata::ilp;
//   Task t;
//   t.background = "edge(a,b). edge(b,c).";
//   t.bias = parse_bias("head_pred(p,2). body_pred(edge,2).", "bias");
//   t.examples = parse_examples("pos(p(a,b)). neg(p(b,a)).", "exs", t.bias.head);
//   LearnResult r = learn(t);
//   // r.found, r.program == {"p(A,B):-edge(A,B)."}, r.complete_search
//
// Predicate invention (Bias::invention, Popper's enable_pi): the program may also define one
// invented predicate, named inv1 as Popper names its first, by clauses over the body predicates
// (not recursive, not calling the target), and call it in the target's clauses; max_clauses then
// bounds the whole program, invented clauses included, and the result is the smallest program of
// that space when the search completes. Its arity is 1 up to the head's (at most 3); with types,
// each argument has one of the bias's types, with directions the first is an input and the rest
// outputs. The invented clauses come last in LearnResult::program. A bias or background
// knowledge already using the name inv1 is an error. How it is searched: src/ilp/invent.cpp.
//
// Errors: read_task/parse_examples throw TaskError (path and reason), logic::ParseError
// (file:line:col) and BiasError; learn() throws TaskError when the background knowledge does not
// load or a body predicate is not defined by it.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "strata/logic/error.hpp"
#include "strata/ilp/bias.hpp"
#include "strata/logic/ast.hpp"

namespace strata::ilp {

struct Example {
  logic::Ast atom;       ///< a ground atom of the head predicate
  bool positive = true;
  double weight = 1.0;   ///< > 0: the cost of misclassifying the example (noisy learning)
  logic::Location loc;   ///< where it was read, for diagnostics
};

struct Task {
  std::string background;                      ///< Prolog text (a Popper bk.pl)
  std::string background_name = "bk.pl";       ///< its name in diagnostics
  std::vector<logic::Ast> background_clauses;  ///< clauses added after the text (rules learned earlier)
  std::vector<Example> examples;
  Bias bias;
  std::vector<std::string> warnings;           ///< diagnostics from reading the task (skipped clauses)
  size_t examples_skipped = 0;                 ///< clauses of exs.pl skipped for a syntax error
};

/// A task or its files are unusable (missing file, malformed example, undefined predicate...).
class TaskError : public Error {
 public:
  using Error::Error;
};

struct TaskReadOptions {
  BiasReadOptions bias;
  /// A syntax error in exs.pl is a TaskError (its diagnostic, as an error) instead of a skipped
  /// clause counted in Task::examples_skipped.
  bool strict = false;
};

/// Reads a Popper task directory: DIR/bk.pl, DIR/exs.pl and DIR/bias.pl. Syntax errors in
/// exs.pl are warnings in Task::warnings (see parse_examples); bk.pl is read by learn().
Task read_task(const std::string& dir, const TaskReadOptions& opts = {});

/// Parses examples: `pos(Atom).`, `neg(Atom).`, and weighted `pos(Atom, W).`, `neg(Atom, W).`
/// with a number W > 0. Each Atom must be a ground atom of `head`, else TaskError. A syntax error
/// is a logic::ParseError, or, when `warnings` is given, a warning there and the clause is skipped
/// as SWI-Prolog (and so Popper) skips it.
std::vector<Example> parse_examples(std::string_view text, const std::string& file, const PredSpec& head,
                                    std::vector<std::string>* warnings = nullptr);

struct LearnOptions {
  bool noisy = false;          ///< minimise (weighted) false negatives + false positives + size
  double timeout = 0;          ///< seconds for learn(); 0: no limit
  uint64_t max_tested = 0;     ///< hypotheses tested; 0: no limit
  /// Inference steps of one example test; beyond it the example is not covered. A program with a
  /// recursive clause is first tested with a tenth of it (at least 1000); it is a candidate
  /// solution only if it proves, within that, some positive its base clauses do not, before the
  /// first example (smallest first) that the smaller bound cuts off — the rest then count as cut
  /// off too — and its candidates' examples are then decided with the full bound.
  uint64_t max_steps = 20000;
  uint64_t max_depth = 2000;   ///< proof depth of one example test, likewise
  /// Memory the search may take, in MiB: beyond it the search stops (limit "memory"). 0: none.
  /// Counted as the larger of an estimate of the clauses held and their coverage bounds
  /// (checked at every poll) and, on Linux, the growth of the process's resident memory since
  /// the search began (sampled every 50 ms: it also counts indexes, caches, the engine's growth
  /// and the allocator's overhead, and other threads' memory). The search stops at the first
  /// poll past the limit; what it then finishes (the final combination, the result) may take a
  /// little more. The engine's own per-proof limits are separate.
  uint64_t max_memory_mb = 4096;
  /// With Bias::invention: the inventions (definitions of inv1) the target is searched with,
  /// each one search; beyond it the search stops (limit "max-inventions"), as it does when the
  /// clauses that may define inv1 number more than 50 times it. 0: no limit.
  uint64_t max_inventions = 20000;
};

struct Confusion {
  uint64_t tp = 0, fn = 0, fp = 0, tn = 0;
};

struct LearnStats {
  uint64_t generated = 0;      ///< clauses generated (after duplicate removal)
  uint64_t tested = 0;         ///< clauses and recursive programs tested against examples
  uint64_t example_tests = 0;  ///< example queries run
  uint64_t limit_hits = 0;     ///< example tests cut off by max_steps / max_depth
  uint64_t errors = 0;         ///< example tests that raised a Prolog error (counted as not covered)
  std::string first_error;     ///< the first of those errors (its message and the example), if any
  uint64_t pruned_spec = 0;    ///< clauses not tested: a generalisation needs no specialising
  uint64_t pruned_subsumed = 0;  ///< clauses whose specialisations a smaller consistent clause dominates
  uint64_t constraints = 0;    ///< pruning facts recorded (closed clauses, failed programs)
  uint64_t candidates = 0;     ///< consistent clauses and programs kept for combining
  uint64_t combine_calls = 0, combine_nodes = 0;
  /// Noisy mode: combinations during the search that stopped at their node budget (their best
  /// selection kept; the combination is redone without a budget when the search ends).
  uint64_t combine_budget_hits = 0;
  int max_clause_size = 0;     ///< largest clause size searched
  /// Per clause size: clauses generated, tested, left open (to specialise), candidates found.
  struct Level {
    int size = 0;
    uint64_t generated = 0, tested = 0, open = 0, candidates = 0;
  };
  std::vector<Level> levels;
  double t_load = 0, t_generate = 0, t_test = 0, t_combine = 0, t_recursion = 0, t_total = 0;  ///< seconds
};

struct LearnResult {
  bool found = false;           ///< a program was found (for noisy learning: a non-empty one)
  bool complete_search = false; ///< no limit was hit: the program is optimal / no program exists
  /// Not noisy, not found: no program covering every positive was found, and `program` is the
  /// best consistent one seen instead (the most positives covered, then the smallest), as Popper
  /// prints its best program at a limit. `train` says how much it covers. Empty when none was seen.
  bool partial = false;
  std::string limit;            ///< the limit that stopped the search ("timeout", "max-tested", "memory"), or empty
  std::vector<logic::Ast> clauses;   ///< the program, body literals in execution order
  std::vector<std::string> program;  ///< the same, one clause per element, standard syntax ending in '.'
  int size = 0;                 ///< sum over clauses of 1 + body literals
  Confusion train;              ///< on the training examples
  double weighted_fn = 0, weighted_fp = 0;  ///< sums of weights of misclassified examples
  double score = 0;             ///< noisy: weighted_fn + weighted_fp + size; else size
  LearnStats stats;
  std::vector<std::string> warnings;  ///< loading the background knowledge, ignored bias constructs
};

/// Learns the head predicate of `task.bias`. Never prints; see the header comment for errors.
LearnResult learn(const Task& task, const LearnOptions& opts = {});

/// The clauses of the hypothesis space of `bias` of size (1 + body literals) at most `max_size`,
/// each once up to renaming of body-only variables, by increasing size, in the generator's order
/// and in the syntax of LearnResult::program (with recursion on, recursive clauses included).
/// For inspecting a bias and for tests. Throws BiasError when a size level holds more than
/// `max_clauses` clauses (0: no bound).
std::vector<std::string> enumerate_clauses(const Bias& bias, int max_size, uint64_t max_clauses = 1000000);

}  // namespace strata::ilp
