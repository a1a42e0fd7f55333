// strata/domain/program.hpp — a task's program: background knowledge, task facts, a rule set H
// and the objective, loaded into one logic engine, queried with limits.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "strata/domain/world.hpp"
#include "strata/logic/engine.hpp"

namespace strata::domain {

class TaskProgram {
 public:
  /// Loads world.bk, task_facts(task), `rules` and world.objective. A rule set that does not
  /// parse throws logic::ParseError. `max_steps` bounds each query (a rule set may loop).
  TaskProgram(const World& world, const Task& task, std::string_view rules, uint64_t max_steps = 5'000'000);

  /// True when `goal` has an answer; a limit hit or a Prolog error counts as false.
  bool holds(std::string_view goal);
  /// Every answer of `goal` for `var` (written terms), or nullopt-like failure: `ok` false when
  /// the query hit a limit or raised an error.
  std::vector<std::string> answers(std::string_view goal, const std::string& var, bool* ok = nullptr);
  /// Every answer's binding of `var`, as terms; `ok` as for answers().
  std::vector<logic::Ast> answer_terms(std::string_view goal, const std::string& var, bool* ok = nullptr);
  logic::Engine& engine() { return engine_; }
  uint64_t failures() const { return failures_; }  ///< queries cut off by a limit or an error

 private:
  logic::Engine engine_;
  uint64_t failures_ = 0;
};

/// Writes a Prolog list of atoms: [a,b,c].
std::string prolog_list(const std::vector<std::string>& xs);
std::string prolog_list_of_lists(const std::vector<std::vector<std::string>>& xss);

}  // namespace strata::domain
