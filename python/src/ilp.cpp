// python/src/ilp.cpp — strata.learn and strata.Task: the ILP learner (strata/ilp/learner.hpp).
#include <memory>

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "strata/ilp/bias.hpp"
#include "strata/ilp/learner.hpp"

namespace strata::python {

namespace {

struct PyTask {
  ilp::Task task;
  std::string origin;  // the folder, or "<strings>"
};

py::dict stats_dict(const ilp::LearnStats& s) {
  py::list levels;
  for (const auto& l : s.levels)
    levels.append(fields("size", l.size, "generated", l.generated, "tested", l.tested, "open", l.open, "candidates",
                         l.candidates));
  return fields("generated", s.generated, "tested", s.tested, "example_tests", s.example_tests, "limit_hits",
                s.limit_hits, "errors", s.errors, "first_error", s.first_error, "pruned_spec", s.pruned_spec,
                "pruned_subsumed", s.pruned_subsumed, "constraints", s.constraints, "candidates", s.candidates,
                "combine_calls", s.combine_calls, "combine_nodes", s.combine_nodes, "combine_budget_hits",
                s.combine_budget_hits, "max_clause_size", s.max_clause_size, "levels", levels, "t_load", s.t_load,
                "t_generate", s.t_generate, "t_test", s.t_test, "t_combine", s.t_combine, "t_recursion",
                s.t_recursion, "t_total", s.t_total);
}

}  // namespace

void bind_ilp(py::module_& m) {
  py::class_<PyTask, std::shared_ptr<PyTask>>(m, "Task",
      "A learning task: background knowledge (Prolog text), a bias (Popper's bias.pl) and examples "
      "(pos(Atom). / neg(Atom). with optional weights).\n\n"
      "Task(background, bias, examples)  -- from texts\n"
      "Task.from_dir(path)               -- a Popper task folder (bk.pl, bias.pl, exs.pl)\n\n"
      "Raises BiasError, TaskError or ParseError.")
      .def(py::init([](const std::string& background, const std::string& bias, const std::string& examples) {
             auto t = std::make_shared<PyTask>();
             t->origin = "<strings>";
             t->task.background = background;
             t->task.bias = ilp::parse_bias(bias, "bias.pl");
             t->task.examples = ilp::parse_examples(examples, "exs.pl", t->task.bias.head, &t->task.warnings);
             return t;
           }),
           py::arg("background"), py::arg("bias"), py::arg("examples"))
      .def_static("from_dir",
           [](py::object path, bool strict) {
             auto t = std::make_shared<PyTask>();
             t->origin = path_arg(path, "path");
             ilp::TaskReadOptions o;
             o.strict = strict;
             t->task = ilp::read_task(t->origin, o);
             return t;
           },
           py::arg("path"), py::arg("strict") = false,
           "Reads a Popper task folder. strict: a syntax error in exs.pl raises instead of skipping the clause.")
      .def_property_readonly("head", [](const PyTask& t) {
        return t.task.bias.head.name + "/" + std::to_string(t.task.bias.head.arity);
      }, "The head predicate, name/arity.")
      .def_property_readonly("body", [](const PyTask& t) {
        std::vector<std::string> out;
        for (const auto& b : t.task.bias.body) out.push_back(b.name + "/" + std::to_string(b.arity));
        return out;
      }, "The body predicates, name/arity.")
      .def_property_readonly("positives", [](const PyTask& t) {
        size_t n = 0;
        for (const auto& e : t.task.examples) n += e.positive;
        return n;
      })
      .def_property_readonly("negatives", [](const PyTask& t) {
        size_t n = 0;
        for (const auto& e : t.task.examples) n += !e.positive;
        return n;
      })
      .def_property_readonly("warnings", [](const PyTask& t) { return t.task.warnings; })
      .def("__repr__", [](const PyTask& t) {
        size_t pos = 0;
        for (const auto& e : t.task.examples) pos += e.positive;
        return "<strata.Task " + t.origin + ": " + t.task.bias.head.name + "/" + std::to_string(t.task.bias.head.arity) +
               ", " + std::to_string(pos) + " positive, " + std::to_string(t.task.examples.size() - pos) +
               " negative examples>";
      });

  py::class_<ilp::LearnResult>(m, "LearnResult", "What learn() found: the program and how the search went.")
      .def_readonly("found", &ilp::LearnResult::found, "A program was found (noisy: a non-empty one).")
      .def_readonly("partial", &ilp::LearnResult::partial,
                    "Not found: `program` is the consistent one covering the most positives instead.")
      .def_readonly("complete_search", &ilp::LearnResult::complete_search,
                    "No limit was hit: the program is optimal, or no program exists.")
      .def_property_readonly("optimal", [](const ilp::LearnResult& r) { return r.found && r.complete_search; },
                             "found and complete_search: no smaller program (noisy: lower score) exists.")
      .def_readonly("limit", &ilp::LearnResult::limit, "The limit that stopped the search ('timeout', 'max-tested', 'memory') or ''.")
      .def_readonly("program", &ilp::LearnResult::program, "The clauses, one str each, ending in '.'.")
      .def_readonly("size", &ilp::LearnResult::size, "Sum over clauses of 1 + body literals.")
      .def_property_readonly("train", [](const ilp::LearnResult& r) {
        return fields("tp", r.train.tp, "fn", r.train.fn, "fp", r.train.fp, "tn", r.train.tn);
      }, "The confusion counts on the training examples: {tp, fn, fp, tn}.")
      .def_readonly("weighted_fn", &ilp::LearnResult::weighted_fn)
      .def_readonly("weighted_fp", &ilp::LearnResult::weighted_fp)
      .def_readonly("score", &ilp::LearnResult::score, "noisy: weighted_fn + weighted_fp + size; else size.")
      .def_property_readonly("stats", [](const ilp::LearnResult& r) { return stats_dict(r.stats); },
                             "Search statistics (generated, tested, pruned..., levels, t_* seconds).")
      .def_readonly("warnings", &ilp::LearnResult::warnings)
      .def("__repr__", [](const ilp::LearnResult& r) {
        std::string p;
        for (const auto& c : r.program) p += (p.empty() ? "" : " ") + c;
        return "<strata.LearnResult " + (r.found ? "size " + std::to_string(r.size) + (r.complete_search ? ", optimal" : ", not proved optimal") + ": " + p
                                                 : std::string(r.complete_search ? "no program exists" : "nothing found")) +
               (r.limit.empty() ? "" : " (limit " + r.limit + ")") + ">";
      });

  m.def("learn",
        [](py::object task, double timeout, bool noisy, uint64_t max_tested, uint64_t max_steps, uint64_t max_depth,
           uint64_t max_memory_mb, uint64_t max_inventions) {
          std::shared_ptr<PyTask> t;
          if (py::isinstance<PyTask>(task)) {
            t = task.cast<std::shared_ptr<PyTask>>();
          } else {
            t = std::make_shared<PyTask>();
            t->origin = path_arg(task, "task (a Task or a task folder)");
            py::gil_scoped_release nogil;
            t->task = ilp::read_task(t->origin);
          }
          if (timeout < 0) throw py::value_error("timeout must be >= 0 seconds (0: none)");
          ilp::LearnOptions o;
          o.timeout = timeout;
          o.noisy = noisy;
          o.max_tested = max_tested;
          o.max_steps = max_steps;
          o.max_depth = max_depth;
          o.max_memory_mb = max_memory_mb;
          o.max_inventions = max_inventions;
          py::gil_scoped_release nogil;
          return ilp::learn(t->task, o);
        },
        py::arg("task"), py::kw_only(), py::arg("timeout") = 0.0, py::arg("noisy") = false, py::arg("max_tested") = 0,
        py::arg("max_steps") = 20000, py::arg("max_depth") = 2000, py::arg("max_memory_mb") = 4096,
        py::arg("max_inventions") = 20000,
        "Learns the head predicate of a task (a Task, or a Popper task folder: bk.pl, bias.pl, exs.pl).\n\n"
        "timeout: seconds (0: none); noisy: minimise false negatives + false positives + size (MDL);\n"
        "max_tested: hypotheses tested (0: none); max_steps / max_depth: one example test's bounds;\n"
        "max_memory_mb: the search's memory; max_inventions: with enable_pi, the inventions searched with.\n"
        "A hit limit ends the search early (result.limit names it).\n"
        "Returns a LearnResult. Raises TaskError, BiasError, ParseError.");
}

}  // namespace strata::python
