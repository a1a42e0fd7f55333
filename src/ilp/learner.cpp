#include "strata/ilp/learner.hpp"

#include <unordered_set>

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
  std::string key;
  for (int s = 2; s <= max_size && !level.empty(); ++s) {
    std::vector<detail::Clause> next;
    std::unordered_set<std::string> seen;
    for (const detail::Clause& c : level) {
      lang.refine(c, bias.recursion ? -1 : 0, bias.recursion, [&](const detail::Lit& l) {
        detail::Clause ch = c;
        ch.body.push_back(l);
        for (int i = 0; i < l.arity; ++i) ch.nvars = std::max<uint8_t>(ch.nvars, uint8_t(l.v[i] + 1));
        if (lang.dead(ch, 0)) return;
        lang.canonical_key(ch, key);
        if (!seen.insert(key).second) return;
        next.push_back(std::move(ch));
      });
      if (max_clauses && next.size() > max_clauses)
        throw BiasError("error: more than " + std::to_string(max_clauses) + " clauses of size " + std::to_string(s));
    }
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
