#include "strata/ilp/learner.hpp"


#include "lang.hpp"
#include "search.hpp"
#include "strata/logic/writer.hpp"
#include "tester.hpp"

namespace strata::ilp {

LearnResult learn(const Task& task, const LearnOptions& opts) {
  task.bias.validate();
  if (task.bias.invention) return detail::learn_with_invention(task, opts);
  return detail::run_search(task, opts);
}

std::vector<std::string> enumerate_clauses(const Bias& bias, int max_size, uint64_t max_clauses) {
  bias.validate();
  detail::Lang lang(bias);
  logic::OpTable ops;
  std::vector<std::string> out;
  std::vector<detail::Clause> level(1);
  level[0].nvars = uint8_t(lang.head_arity);
  for (int s = 2; s <= max_size && !level.empty(); ++s) {
    std::vector<detail::Clause> next;
    if (!lang.next_level(level, bias.recursion ? -1 : 0, bias.recursion, next, max_clauses))
      throw BiasError("error: more than " + std::to_string(max_clauses) + " clauses of size " + std::to_string(s));
    for (const detail::Clause& c : next) {
      bool rec = lang.is_recursive(c);
      bool ok = rec ? (lang.valid(c, 1) || lang.valid(c, 2)) : lang.valid(c, 0);
      if (ok) out.push_back(logic::format_term(detail::clause_ast(lang, c, false), ops) + ".");
    }
    level = std::move(next);
  }
  return out;
}

}  // namespace strata::ilp
