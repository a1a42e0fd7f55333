// python/src/logic.cpp — strata.Engine: the Prolog engine (strata/logic/engine.hpp).
#include <memory>
#include <optional>

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "strata/logic/engine.hpp"
#include "strata/logic/writer.hpp"

namespace strata::python {

namespace {

using logic::Engine;

// Limits given as keyword arguments (None: keep the current value).
struct LimitArgs {
  std::optional<uint64_t> max_depth, max_steps, max_memory_mb;
  std::optional<double> timeout;
  void apply(logic::Limits& l) const {
    if (max_depth) l.max_depth = *max_depth;
    if (max_steps) l.max_steps = *max_steps;
    if (max_memory_mb) l.max_memory_mb = *max_memory_mb;
    if (timeout) {
      if (*timeout < 0) throw py::value_error("timeout must be >= 0 seconds (0: none)");
      l.timeout = *timeout;
    }
  }
};

// A binding as a Python value (Engine.query(..., terms=True)): integers, floats, atoms and strings
// as int, float, str; proper lists as list; compounds as Term; unbound variables as Var.
struct Term {
  std::string name;
  py::tuple args;
};
struct Var {
  std::string name;
};

py::object to_python(const logic::Ast& t) {
  using K = logic::Ast::Kind;
  switch (t.kind) {
    case K::Var: return py::cast(Var{t.name});
    case K::Atom: return t.is_nil() ? py::object(py::list()) : py::object(py::str(t.name));
    case K::Int: return py::int_(t.ival);
    case K::Float: return py::float_(t.fval);
    case K::String: return py::str(t.name);
    case K::Compound: {
      py::tuple args(t.args.size());
      for (size_t i = 0; i < t.args.size(); ++i) args[i] = to_python(t.args[i]);
      return py::cast(Term{t.name, args});
    }
    case K::List: {
      py::list items;
      for (const auto& x : t.args) items.append(to_python(x));
      if (!t.tail || t.tail->is_nil()) return items;
      return py::cast(Term{"[|]", py::make_tuple(items, to_python(*t.tail))});  // a partial list [a,b|T]
    }
  }
  return py::none();
}

struct PyQuery;

// The engine and the query open on it (one at a time: opening another closes it).
struct PyEngine {
  Engine engine;
  Busy busy;
  std::weak_ptr<PyQuery> open;
  explicit PyEngine(logic::EngineOptions o) : engine(std::move(o)) {}
};

// An iterator over a query's answers. Holds the engine (py::keep_alive) while it lives.
struct PyQuery {
  PyEngine* owner = nullptr;
  std::optional<Engine::Query> q;
  std::string goal;
  logic::Limits saved;  // the engine's limits before this query's own (restored on close)
  bool restore = false;
  size_t answers = 0;
  bool terms = false;  // bindings as Python values instead of text

  void close() {
    if (q) {
      q->close();
      q.reset();
    }
    if (restore) {
      owner->engine.options().limits = saved;
      restore = false;
    }
  }
  ~PyQuery() {
    try {
      close();
    } catch (...) {
    }
  }

  py::dict next() {
    if (!q) throw py::stop_iteration();
    Busy::Hold hold(owner->busy, "this Engine");
    bool more = false;
    try {
      py::gil_scoped_release nogil;
      more = q->next();
    } catch (...) {
      close();  // the engine closed the query (a limit, an uncaught Prolog error)
      throw;
    }
    if (!more) {
      close();
      throw py::stop_iteration();
    }
    ++answers;
    py::dict d;
    for (const std::string& v : q->var_names()) {
      if (v.empty() || v[0] == '_') continue;
      logic::Ast b = q->binding(v);
      if (terms) d[py::str(v)] = to_python(b);
      else d[py::str(v)] = logic::format_term(b, owner->engine.ops());
    }
    return d;
  }
};

}  // namespace

std::vector<logic::WeightedAtom> weighted_atoms_arg(const py::handle& atoms) {
  std::vector<logic::WeightedAtom> out;
  if (atoms.is_none()) return out;
  auto add = [&](const py::handle& a, const py::handle& p) {
    if (!py::isinstance<py::str>(a)) throw py::type_error("a weighted atom must be a str, e.g. 'block(b1)'");
    double v;
    try {
      v = p.cast<double>();
    } catch (const py::cast_error&) {
      throw py::type_error("the probability of " + a.cast<std::string>() + " must be a number");
    }
    if (!(v >= 0 && v <= 1)) throw py::value_error("the probability of " + a.cast<std::string>() + " is not in [0, 1]");
    out.push_back({a.cast<std::string>(), v});
  };
  if (py::isinstance<py::dict>(atoms)) {
    for (auto [k, v] : atoms.cast<py::dict>()) add(k, v);
    return out;
  }
  if (py::isinstance<py::str>(atoms)) throw py::type_error("weighted atoms: a dict {atom: p} or a list of (atom, p) pairs, not a str");
  for (const py::handle& item : py::iter(atoms)) {
    py::sequence pair;
    try {
      pair = item.cast<py::sequence>();
    } catch (const py::cast_error&) {
      throw py::type_error("weighted atoms: each item must be an (atom, p) pair");
    }
    if (py::isinstance<py::str>(item) || pair.size() != 2) throw py::type_error("weighted atoms: each item must be an (atom, p) pair");
    add(pair[0], pair[1]);
  }
  return out;
}

std::vector<logic::CategoricalGroup> groups_arg(const py::handle& groups) {
  std::vector<logic::CategoricalGroup> out;
  if (groups.is_none()) return out;
  for (const py::handle& item : py::iter(groups)) {
    if (!py::isinstance<py::dict>(item))
      throw py::type_error("a categorical group must be a dict {'name': ..., 'atoms': {atom: p}, 'condition': ...}");
    py::dict d = item.cast<py::dict>();
    if (!d.contains("atoms")) throw py::value_error("a categorical group needs 'atoms'");
    logic::CategoricalGroup g;
    g.atoms = weighted_atoms_arg(d["atoms"]);
    double sum = 0;
    for (const auto& a : g.atoms) sum += a.p;
    if (sum > 1 + 1e-9) throw py::value_error("a categorical group's probabilities sum above 1");
    g.name = d.contains("name") ? py::str(d["name"]).cast<std::string>() : std::string();
    if (d.contains("condition") && !d["condition"].is_none()) g.condition = py::str(d["condition"]).cast<std::string>();
    out.push_back(std::move(g));
  }
  return out;
}

void bind_logic(py::module_& m) {
  py::class_<Term>(m, "Term", "A compound term of an answer (Engine.query(..., terms=True)): name and args (a tuple).")
      .def(py::init([](std::string name, py::iterable args) { return Term{std::move(name), py::tuple(args)}; }),
           py::arg("name"), py::arg("args"))
      .def_readonly("name", &Term::name)
      .def_readonly("args", &Term::args)
      .def("__eq__", [](const Term& a, py::object b) {
        return py::isinstance<Term>(b) && a.name == b.cast<const Term&>().name && a.args.equal(b.cast<const Term&>().args);
      })
      .def("__hash__", [](const Term& t) { return py::hash(py::make_tuple(t.name, t.args)); })
      .def("__repr__", [](const Term& t) {
        return "Term(" + py::repr(py::str(t.name)).cast<std::string>() + ", " + py::repr(t.args).cast<std::string>() + ")";
      });
  py::class_<Var>(m, "Var", "An unbound variable of an answer (Engine.query(..., terms=True)).")
      .def_readonly("name", &Var::name)
      .def("__eq__", [](const Var& a, py::object b) { return py::isinstance<Var>(b) && a.name == b.cast<const Var&>().name; })
      .def("__hash__", [](const Var& v) { return py::hash(py::str(v.name)); })
      .def("__repr__", [](const Var& v) { return "Var(" + py::repr(py::str(v.name)).cast<std::string>() + ")"; });

  py::class_<PyQuery, std::shared_ptr<PyQuery>>(m, "Query",
      "An open query: iterate it for its answers, each a dict from the goal's variable names to the "
      "binding's text (variables starting with _ are left out; an unbound variable's text is _N).\n"
      "Opening another query on the same Engine closes this one; close() ends it early.")
      .def("__iter__", [](std::shared_ptr<PyQuery> self) { return self; })
      .def("__next__", &PyQuery::next)
      .def("close", [](PyQuery& q) {
        Busy::Hold hold(q.owner->busy, "this Engine");
        q.close();
      }, "Ends the query and undoes its bindings.")
      .def_property_readonly("goal", [](const PyQuery& q) { return q.goal; })
      .def_property_readonly("is_open", [](const PyQuery& q) { return q.q.has_value(); })
      .def("__enter__", [](std::shared_ptr<PyQuery> self) { return self; })
      .def("__exit__", [](PyQuery& q, py::args) {
        Busy::Hold hold(q.owner->busy, "this Engine");
        q.close();
      })
      .def("__repr__", [](const PyQuery& q) {
        return "<strata.Query " + q.goal + (q.q ? " open, " : " closed, ") + std::to_string(q.answers) +
               " answers so far>";
      });

  py::class_<PyEngine>(m, "Engine",
      "A Prolog engine (SLD resolution; ISO builtins, tabling, clpfd-style arithmetic).\n\n"
      "Engine(*, max_depth=10_000_000, max_steps=10_000_000_000, timeout=0.0, max_memory_mb=4096,\n"
      "       unknown_fails=False)\n\n"
      "The limits hold per query (timeout in seconds, 0: none); hitting one raises\n"
      "strata.LimitExceeded naming it. unknown_fails makes a call of an undefined predicate fail\n"
      "instead of raising an existence error. One Engine per thread: an Engine is not thread-safe.\n\n"
      "    e = strata.Engine()\n"
      "    e.consult_string('app([],L,L). app([H|T],L,[H|R]) :- app(T,L,R).')\n"
      "    [a['X'] for a in e.query('app(X, _, [a,b])')]   # ['[]', '[a]', '[a,b]']")
      .def(py::init([](std::optional<uint64_t> max_depth, std::optional<uint64_t> max_steps, double timeout,
                       std::optional<uint64_t> max_memory_mb, bool unknown_fails) {
             logic::EngineOptions o;
             LimitArgs{max_depth, max_steps, max_memory_mb, timeout}.apply(o.limits);
             o.unknown_fails = unknown_fails;
             return std::make_unique<PyEngine>(std::move(o));
           }),
           py::kw_only(), py::arg("max_depth") = py::none(), py::arg("max_steps") = py::none(),
           py::arg("timeout") = 0.0, py::arg("max_memory_mb") = py::none(), py::arg("unknown_fails") = false)
      .def("consult_file",
           [](PyEngine& self, py::object path) {
             std::string p = path_arg(path, "path");
             Busy::Hold hold(self.busy, "this Engine");
             py::gil_scoped_release nogil;
             self.engine.consult_file(p);
           },
           py::arg("path"),
           "Loads a program file: clauses are added, directives run. Raises ParseError (file, line, column) "
           "or IoError.")
      .def("consult_string",
           [](PyEngine& self, const std::string& text, const std::string& name) {
             Busy::Hold hold(self.busy, "this Engine");
             py::gil_scoped_release nogil;
             self.engine.consult_string(text, name);
           },
           py::arg("text"), py::arg("name") = "<string>",
           "Loads program text; `name` is the file name in diagnostics. Raises ParseError.")
      .def("query",
           [](PyEngine& self, const std::string& goal, bool terms, std::optional<uint64_t> max_depth,
              std::optional<uint64_t> max_steps, std::optional<double> timeout, std::optional<uint64_t> max_memory_mb) {
             Busy::Hold hold(self.busy, "this Engine");
             if (auto prev = self.open.lock()) prev->close();
             auto q = std::make_shared<PyQuery>();
             q->owner = &self;
             q->goal = goal;
             q->terms = terms;
             LimitArgs la{max_depth, max_steps, max_memory_mb, timeout};
             if (max_depth || max_steps || max_memory_mb || timeout) {
               q->saved = self.engine.options().limits;
               la.apply(self.engine.options().limits);
               q->restore = true;
             }
             try {
               q->q.emplace(self.engine.query(goal));
             } catch (...) {
               q->close();
               throw;
             }
             self.open = q;
             return q;
           },
           py::arg("goal"), py::kw_only(), py::arg("terms") = false, py::arg("max_depth") = py::none(), py::arg("max_steps") = py::none(),
           py::arg("timeout") = py::none(), py::arg("max_memory_mb") = py::none(), py::keep_alive<0, 1>(),
           "Opens a query of `goal` (Prolog text); iterate the result for answers (dicts from variable name "
           "to the binding's text; with terms=True to its value: int, float, str for atoms and strings, list, "
           "Term for compounds, Var for unbound variables). Keyword limits hold for this query only. Raises ParseError for bad goal "
           "text; iterating raises LimitExceeded or PrologError.")
      .def("prove",
           [](PyEngine& self, const std::string& goal) {
             Busy::Hold hold(self.busy, "this Engine");
             if (auto prev = self.open.lock()) prev->close();
             py::gil_scoped_release nogil;
             return self.engine.prove(goal);
           },
           py::arg("goal"), "True when `goal` has at least one answer.")
      .def("answers",
           [](PyEngine& self, const std::string& goal, std::optional<size_t> max_answers) {
             Busy::Hold hold(self.busy, "this Engine");
             if (auto prev = self.open.lock()) prev->close();
             py::gil_scoped_release nogil;
             return self.engine.answers(goal, max_answers.value_or(SIZE_MAX));
           },
           py::arg("goal"), py::arg("max_answers") = py::none(),
           "Every answer's goal text (the goal with the answer's bindings), as print/1 writes it.")
      .def_property_readonly("warnings", [](const PyEngine& self) { return self.engine.warnings(); },
                             "Warnings produced while loading (failed directives and the like).")
      .def_property_readonly("limits", [](PyEngine& self) {
        const logic::Limits& l = self.engine.options().limits;
        return fields("max_depth", l.max_depth, "max_steps", l.max_steps, "timeout", l.timeout, "max_memory_mb",
                      l.max_memory_mb);
      }, "The engine's limits (a copy: give them to the constructor or to query()).")
      .def_property_readonly("stats", [](const PyEngine& self) {
        logic::EngineStats s = self.engine.stats();
        return fields("inferences", s.inferences, "choicepoints", s.choicepoints, "clauses", s.clauses,
                      "ground_terms", s.ground_terms);
      }, "Counters of the engine's work: inferences, choicepoints, clauses, ground_terms.")
      .def("__repr__", [](const PyEngine& self) {
        return "<strata.Engine " + std::to_string(self.engine.stats().clauses) + " clauses>";
      });
}

}  // namespace strata::python
