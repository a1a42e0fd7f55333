// A task's program loaded into an engine.
#include "strata/domain/program.hpp"

#include "strata/logic/writer.hpp"

namespace strata::domain {

namespace {

logic::EngineOptions options(uint64_t max_steps) {
  logic::EngineOptions o;
  o.limits.max_steps = max_steps;
  o.limits.max_depth = 100'000;
  o.unknown_fails = true;  // a learned rule set need not define every predicate the objective names
  return o;
}

}  // namespace

TaskProgram::TaskProgram(const World& world, const Task& task, std::string_view rules, uint64_t max_steps)
    : engine_(options(max_steps)) {
  engine_.consult_string(world.bk, "bk.pl");
  engine_.consult_string(task_facts(task, world), task.name + ".pl");
  engine_.consult_string(rules, "rules.pl");
  engine_.consult_string(world.objective, "objective.pl");
}

bool TaskProgram::holds(std::string_view goal) {
  try {
    return engine_.prove(goal);
  } catch (const logic::LimitExceeded&) {
  } catch (const logic::PrologError&) {
  }
  ++failures_;
  return false;
}

std::vector<std::string> TaskProgram::answers(std::string_view goal, const std::string& var, bool* ok) {
  std::vector<std::string> out;
  for (const logic::Ast& t : answer_terms(goal, var, ok)) out.push_back(logic::format_term(t, engine_.ops()));
  return out;
}

std::vector<logic::Ast> TaskProgram::answer_terms(std::string_view goal, const std::string& var, bool* ok) {
  std::vector<logic::Ast> out;
  if (ok) *ok = true;
  try {
    auto q = engine_.query(goal);
    while (q.next()) out.push_back(q.binding(var));
  } catch (const logic::LimitExceeded&) {
    ++failures_;
    if (ok) *ok = false;
  } catch (const logic::PrologError&) {
    ++failures_;
    if (ok) *ok = false;
  }
  return out;
}

std::string prolog_list(const std::vector<std::string>& xs) {
  std::string s = "[";
  for (size_t i = 0; i < xs.size(); ++i) s += (i ? "," : "") + xs[i];
  return s + "]";
}

std::string prolog_list_of_lists(const std::vector<std::vector<std::string>>& xss) {
  std::string s = "[";
  for (size_t i = 0; i < xss.size(); ++i) s += (i ? "," : "") + prolog_list(xss[i]);
  return s + "]";
}

}  // namespace strata::domain
