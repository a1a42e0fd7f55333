// strata/logic/engine.hpp — the proof engine: SLD resolution over Prolog programs.
//
// An Engine owns its symbol table, its clause database, its operator table and its stacks; no
// state is shared between engines, so one engine per thread is safe. An engine runs one
// top-level query at a time.
//
// Example:
//   strata::logic::Engine e;
//   e.consult_string("app([],L,L). app([H|T],L,[H|R]) :- app(T,L,R).", "demo.pl");
//   auto q = e.query("app(X, Y, [a,b])");
//   while (q.next()) std::string s = q.goal_text();   // "app([],[a,b],[a,b])", ...
//
// Errors: consult_* throw ParseError (file:line:col diagnostics) or IoError; Query::next()
// throws PrologError for an uncaught Prolog exception and LimitExceeded when a limit of
// EngineOptions::limits is hit (the query is then closed).
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <ostream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "strata/logic/ast.hpp"
#include "strata/logic/parser.hpp"

namespace strata::logic {

/// Resource limits of a proof. Each is checked while the proof runs -- on calls, on calls of
/// builtins and on every backtrack into a clause, a builtin's alternatives (between/3, ...) or a
/// table, so that a loop of pure backtracking (`between(1,inf,_), fail`) stops too; hitting one
/// throws LimitExceeded naming it. Zero means "no limit" for steps, seconds and resident bytes.
/// Time and resident memory are sampled every 4,096 steps (the resident memory at most every
/// 5 ms, about 10 us a sample): a limit holds within that much work past it.
struct Limits {
  uint64_t max_depth = 10'000'000;        ///< nested (non-tail) calls
  uint64_t max_steps = 10'000'000'000ULL; ///< inference steps (calls and redos), per query
  double timeout = 0;                 ///< wall time per query; 0, infinity or NaN: none
  /// Term heap size in MB (trail and choicepoints extra). The heap is reserved, not committed,
  /// and never larger than the machine's physical memory (a larger request is clamped to it).
  uint64_t max_memory_mb = 4096;
  /// An absolute deadline, shared by every query (a caller's overall timeout, such as the
  /// learner's); the default (the clock's epoch) is none. The earlier of it and timeout holds.
  std::chrono::steady_clock::time_point deadline{};
  /// A ceiling on the process's resident memory (Linux: /proc/self/statm), which counts what
  /// the term heap does not: findall/3 and assertz/1 copies, tables, atoms. 0: none.
  /// resident_ceiling(mb) gives "the memory in use now plus mb".
  size_t max_resident_bytes = 0;
  /// With max_resident_bytes: sample the resident memory at every query's first step (memory
  /// the caller allocated between queries is then seen at once). False: every 5 ms across
  /// queries only, for callers that run hundreds of thousands of short queries a second (the
  /// learner's example tests: a sample is three system calls).
  bool sample_resident_per_query = true;
};

/// `mb` megabytes in bytes, saturating (a huge --max-memory is no limit, not an overflow).
inline size_t mb_bytes(uint64_t mb) { return mb >= (uint64_t(1) << 43) ? SIZE_MAX : size_t(mb) << 20; }

/// Limits::timeout at or beyond this (about 31 years), infinity or NaN mean no time limit.
inline constexpr double kNoTimeLimit = 1e9;

/// The process's resident memory in bytes (Linux: /proc/self/statm; 0 where it cannot be read).
size_t resident_bytes();
/// The resident memory now plus `bytes`: a ceiling for Limits::max_resident_bytes that lets a
/// proof grow by `bytes`.
inline size_t resident_ceiling(size_t bytes) { return resident_bytes() + bytes; }

struct EngineOptions {
  Limits limits;
  /// Calling a predicate with no clauses: an existence error (ISO, SWI) or plain failure.
  bool unknown_fails = false;
  ParseOptions parse;
};

/// A limit of Limits was hit: strata::LimitExceeded (strata/logic/error.hpp), whose `limit()` is
/// "depth", "steps", "time" or "memory".
using LimitExceeded = strata::LimitExceeded;

/// An uncaught Prolog exception. `ball()` is the thrown term; `what()` describes it.
class PrologError : public Error {
 public:
  PrologError(Ast ball, std::string message) : Error(message), ball_(std::move(ball)) {}
  const Ast& ball() const { return ball_; }

 private:
  Ast ball_;
};

/// halt/0 or halt/1 was called: the program asks its host to stop with `code`. The library
/// never exits; the CLI does.
class HaltRequest : public Error {
 public:
  explicit HaltRequest(int code) : Error("halt(" + std::to_string(code) + ")"), code_(code) {}
  int code() const { return code_; }

 private:
  int code_;
};

/// A file could not be read. `what()` names the path and the reason.
class IoError : public Error {
 public:
  using Error::Error;
};

/// Counters of the engine's work, cumulative since construction or reset_stats().
struct EngineStats {
  uint64_t inferences = 0;   ///< predicate calls
  uint64_t choicepoints = 0;
  uint64_t clauses = 0;      ///< user clauses in the database now
  uint64_t ground_terms = 0; ///< distinct ground compound terms of clause code (hash-consed, shared)
};

class Machine;  // the implementation (src/logic/machine.hpp)

class Engine {
 public:
  explicit Engine(EngineOptions opts = {});
  ~Engine();
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  /// Loads a program file: clauses are added (assertz order), directives run as they are read.
  void consult_file(const std::string& path);
  /// Loads program text; `name` is the file name used in diagnostics.
  void consult_string(std::string_view text, const std::string& name = "<string>");
  /// Adds one clause (a term `H :- B` or a fact) at the end of its predicate.
  void add_clause(const Ast& clause);

  /// Warnings produced while loading (directives that failed, and the like), as diagnostics.
  const std::vector<std::string>& warnings() const;

  /// An open top-level query. Move-only; closing (or destroying) it undoes its bindings.
  class Query {
   public:
    Query(Query&&) noexcept;
    Query& operator=(Query&&) noexcept;
    ~Query();
    /// Finds the next answer. False when there are no more.
    bool next();
    /// The goal with the current answer's bindings applied; unbound variables are named `_N`.
    Ast goal() const;
    /// The goal written as print/1 writes it.
    std::string goal_text() const;
    /// The binding of a named variable of the goal text (as an AST), or a Var node if unbound.
    Ast binding(const std::string& var_name) const;
    /// Bulk answers without building ASTs: when the named variable is bound to a proper list of
    /// atoms (their names, unquoted) or of integers, fills `out` and returns true; else false.
    bool atom_list(const std::string& var_name, std::vector<std::string>& out) const;
    bool int_list(const std::string& var_name, std::vector<int64_t>& out) const;
    const std::vector<std::string>& var_names() const;
    void close();

   private:
    friend class Engine;
    Query(Engine* e, size_t id, std::vector<std::string> names);
    Engine* engine_ = nullptr;
    size_t id_ = 0;
    std::vector<std::string> names_;
  };

  /// Opens a query. Throws ParseError for malformed goal text. One open query per engine.
  Query query(std::string_view goal_text);
  Query query(const Ast& goal, std::vector<std::string> var_names = {});

  /// Convenience: true when the goal has at least one answer (the query is closed again).
  bool prove(std::string_view goal_text);
  bool prove(const Ast& goal);
  /// Convenience: every answer's goal text.
  std::vector<std::string> answers(std::string_view goal_text, size_t max_answers = SIZE_MAX);

  /// Incremental databases (the ILP learner's hypotheses): every clause added after
  /// push_layer() is removed by the matching pop_layer(), in O(clauses removed).
  size_t push_layer();
  void pop_layer(size_t mark);

  /// Where write/1, print/1, nl/0 and format/1,2 write. Default: nowhere (output dropped).
  void set_output(std::ostream* out);

  OpTable& ops();
  EngineOptions& options();
  EngineStats stats() const;

  Machine& machine() { return *m_; }

 private:
  std::unique_ptr<Machine> m_;
};

}  // namespace strata::logic
