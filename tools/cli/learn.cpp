// strata learn: learn a program from a Popper task directory.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "strata/ilp/learner.hpp"
#include "strata/logic/ast.hpp"

namespace strata::cli {

namespace {

std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

// A figure at num()'s six significant digits (the JSON's scores and seconds, as the text says
// them), an integer when it is one (so that readers such as tools/conformance see "5", not "5.0").
nlohmann::ordered_json six_digits(double x) {
  const double v = std::strtod(num(x).c_str(), nullptr);
  if (std::isfinite(v) && v == std::floor(v) && std::fabs(v) < 9007199254740992.0) return int64_t(v);
  return v;
}

// The result as JSON (nlohmann's ordered_json: the keys in this order, two-space indent).
void print_json(const ilp::LearnResult& r, bool noisy) {
  const ilp::LearnStats& s = r.stats;
  nlohmann::ordered_json j;
  j["found"] = r.found;
  j["optimal"] = r.found && r.complete_search;
  j["partial"] = r.partial;
  j["complete_search"] = r.complete_search;
  j["limit"] = r.limit.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(r.limit);
  j["program"] = r.program;
  j["size"] = r.size;
  j["tp"] = r.train.tp;
  j["fn"] = r.train.fn;
  j["fp"] = r.train.fp;
  j["tn"] = r.train.tn;
  if (noisy) j["mdl"] = six_digits(r.score);
  j["weighted_fn"] = six_digits(r.weighted_fn);
  j["weighted_fp"] = six_digits(r.weighted_fp);
  j["time"] = six_digits(s.t_total);
  j["stats"] = {{"generated", s.generated},
                {"tested", s.tested},
                {"example_tests", s.example_tests},
                {"pruned_specialisations", s.pruned_spec},
                {"pruned_subsumed", s.pruned_subsumed},
                {"constraints", s.constraints},
                {"candidates", s.candidates},
                {"limit_hits", s.limit_hits},
                {"errors", s.errors},
                {"combine_calls", s.combine_calls},
                {"combine_nodes", s.combine_nodes},
                {"combine_budget_hits", s.combine_budget_hits},
                {"max_clause_size", s.max_clause_size},
                {"t_load", six_digits(s.t_load)},
                {"t_generate", six_digits(s.t_generate)},
                {"t_test", six_digits(s.t_test)},
                {"t_recursion", six_digits(s.t_recursion)},
                {"t_combine", six_digits(s.t_combine)}};
  std::cout << j.dump(2) << "\n";
}

void print_stats(const ilp::LearnResult& r) {
  const ilp::LearnStats& s = r.stats;
  std::fprintf(stderr,
               "%% stats: generated %llu, tested %llu (example tests %llu, cut off by a limit %llu, errors %llu)\n"
               "%%        pruned: specialisations %llu, subsumed %llu; constraints %llu; candidates %llu\n"
               "%%        combine: %llu calls, %llu nodes, %llu stopped at their budget; largest clause size searched %d\n"
               "%%        time: load %.3f s, generate %.3f s, test %.3f s, recursion %.3f s, combine %.3f s, "
               "total %.3f s\n",
               (unsigned long long)s.generated, (unsigned long long)s.tested, (unsigned long long)s.example_tests,
               (unsigned long long)s.limit_hits, (unsigned long long)s.errors, (unsigned long long)s.pruned_spec,
               (unsigned long long)s.pruned_subsumed, (unsigned long long)s.constraints,
               (unsigned long long)s.candidates, (unsigned long long)s.combine_calls,
               (unsigned long long)s.combine_nodes, (unsigned long long)s.combine_budget_hits, s.max_clause_size, s.t_load, s.t_generate, s.t_test,
               s.t_recursion, s.t_combine, s.t_total);
  for (const ilp::LearnStats::Level& l : s.levels)
    std::fprintf(stderr, "%%        clauses of size %d: generated %llu, tested %llu, open %llu, candidates %llu\n", l.size,
                 (unsigned long long)l.generated, (unsigned long long)l.tested, (unsigned long long)l.open,
                 (unsigned long long)l.candidates);
}

}  // namespace

int cmd_learn(const std::vector<std::string>& argv) {
  Args a(argv, {"noisy", "json", "stats", "quiet", "ignore-unsupported", "strict"});
  a.check_known({"noisy", "json", "stats", "quiet", "ignore-unsupported", "strict", "timeout", "max-tested", "max-steps",
                 "max-depth", "max-body", "max-vars", "max-memory", "max-inventions"});
  if (a.positional().size() != 1) throw UsageError("expected one task directory");
  ilp::LearnOptions lo;
  lo.noisy = a.has("noisy");
  lo.timeout = a.get_seconds("timeout", kLearn.timeout);
  lo.max_tested = a.get_u64("max-tested", 0);
  lo.max_steps = a.get_u64("max-steps", lo.max_steps);
  lo.max_depth = a.get_u64("max-depth", lo.max_depth);
  lo.max_memory_mb = a.get_u64("max-memory", lo.max_memory_mb);
  lo.max_inventions = a.get_u64("max-inventions", lo.max_inventions);
  if (lo.max_memory_mb > (uint64_t(1) << 40)) throw UsageError("--max-memory is above 2^40 MB");
  if (lo.max_steps == 0 || lo.max_depth == 0) throw UsageError("--max-steps and --max-depth must be at least 1");
  bool quiet = a.has("quiet");
  ilp::TaskReadOptions ro;
  ro.bias.ignore_unsupported = a.has("ignore-unsupported");
  ro.strict = a.has("strict");
  ilp::Task task;
  ilp::LearnResult r;
  try {
    task = ilp::read_task(a.positional()[0], ro);
    // As Popper's --max-body / --max-vars: override the bias (and its defaults).
    if (a.has("max-body")) task.bias.max_body = int(a.get_u64("max-body", 0));
    if (a.has("max-vars")) task.bias.max_vars = int(a.get_u64("max-vars", 0));
    bool weighted = false;
    for (const ilp::Example& e : task.examples) weighted |= e.weight != 1.0;
    if (weighted && !lo.noisy && !quiet)
      std::fprintf(stderr, "strata learn: note: example weights matter only with --noisy\n");
    r = ilp::learn(task, lo);
  } catch (const ilp::BiasError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    if (e.unsupported()) std::fprintf(stderr, "strata learn: note: --ignore-unsupported warns and goes on without it\n");
    return e.unsupported() ? 3 : 2;
  } catch (const ilp::TaskError& e) {
    std::string m = e.what();
    std::fprintf(stderr, "%s%s", m.c_str(), !m.empty() && m.back() == '\n' ? "" : "\n");
    return 2;
  } catch (const logic::ParseError& e) {
    std::fprintf(stderr, "%s", e.what());
    return 2;
  }
  if (!quiet)
    for (const std::string& w : r.warnings) std::fprintf(stderr, "%s%s", w.c_str(), !w.empty() && w.back() == '\n' ? "" : "\n");
  if (a.has("json")) {
    print_json(r, lo.noisy);
  } else {
    for (const std::string& c : r.program) std::cout << c << "\n";
  }
  std::cout.flush();
  // Example tests that raised errors (a type error in bk.pl, ...) count as not covered: said, so
  // that "no program" is not taken for the bias's fault (a wrong hypothesis may raise one too).
  if (task.examples_skipped > 0)
    std::fprintf(stderr, "strata learn: warning: %zu clause(s) of exs.pl skipped for syntax errors (see above; --strict "
                 "makes them an error)\n", task.examples_skipped);
  if (r.stats.errors > 0)
    std::fprintf(stderr, "strata learn: warning: %llu example test(s) raised an error (counted as not covered), the first: %s\n",
                 (unsigned long long)r.stats.errors, r.stats.first_error.c_str());
  if (!quiet) {
    if (!r.found)
      std::fprintf(stderr, "strata learn: %s%s\n",
                   r.complete_search ? "no program within the bias covers the positive examples and no negative one"
                                     : "no program found before the limit was hit",
                   r.partial ? "; printed: the consistent program covering the most positives" : "");
    if (!r.complete_search)
      std::fprintf(stderr, "strata learn: warning: limit '%s' hit: %s\n", r.limit.c_str(),
                   r.found ? "the best program found is printed; it may not be optimal" : "the search is incomplete");
    std::fprintf(stderr, "%% size %d, tp %llu fn %llu fp %llu tn %llu%s, %s, %.3f s\n", r.size,
                 (unsigned long long)r.train.tp, (unsigned long long)r.train.fn, (unsigned long long)r.train.fp,
                 (unsigned long long)r.train.tn,
                 lo.noisy ? (", mdl " + num(r.score)).c_str() : "",
                 r.complete_search ? (r.found ? "optimal" : "search complete") : "not proved optimal", r.stats.t_total);
  }
  if (a.has("stats")) print_stats(r);
  return r.found ? 0 : 1;
}

}  // namespace strata::cli
