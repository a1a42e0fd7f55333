// python/src/prob.cpp — strata.ProbLog: exact probabilistic inference (strata/prob/problog.hpp).
#include <optional>

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "strata/prob/problog.hpp"

namespace strata::python {

namespace {

using prob::ProbLog;

struct PyProbLog {
  std::optional<ProbLog> pl;
  std::string name;
  Busy busy;
};

prob::ProbLogOptions options(std::optional<uint64_t> max_steps, std::optional<uint64_t> max_depth,
                             std::optional<double> timeout, std::optional<uint64_t> max_memory_mb,
                             std::optional<size_t> bdd_node_limit) {
  prob::ProbLogOptions o;
  if (max_steps) o.limits.max_steps = *max_steps;
  if (max_depth) o.limits.max_depth = *max_depth;
  if (timeout) {
    if (*timeout < 0) throw py::value_error("timeout must be >= 0 seconds (0: none)");
    o.limits.timeout = *timeout;
  }
  if (max_memory_mb) o.limits.max_memory_mb = *max_memory_mb;
  if (bdd_node_limit) o.bdd_node_limit = *bdd_node_limit;
  return o;
}

// Runs f on the program without the GIL, one caller at a time.
template <class F>
auto run(PyProbLog& self, F&& f) {
  Busy::Hold hold(self.busy, "this ProbLog");
  py::gil_scoped_release nogil;
  return f(*self.pl);
}

size_t query_index(PyProbLog& self, const py::handle& query) {
  if (py::isinstance<py::int_>(query)) {
    long i = query.cast<long>();
    size_t n = run(self, [](ProbLog& p) { return p.evaluate().size(); });
    if (i < 0 || size_t(i) >= n) throw py::index_error("query index " + std::to_string(i) + " out of range (" + std::to_string(n) + " queries)");
    return size_t(i);
  }
  if (!py::isinstance<py::str>(query)) throw py::type_error("query must be an index (int) or a query atom (str)");
  std::string atom = query.cast<std::string>();
  auto rs = run(self, [](ProbLog& p) { return p.evaluate(); });
  for (size_t i = 0; i < rs.size(); ++i)
    if (rs[i].atom == atom) return i;
  std::string known;
  for (const auto& r : rs) known += (known.empty() ? "" : ", ") + r.atom;
  throw py::key_error("no query " + atom + " (the queries: " + known + ")");
}

const char* kLimits =
    "Keyword limits: max_steps, max_depth, timeout (seconds) and max_memory_mb hold for the grounding proof, "
    "bdd_node_limit for compilation; hitting one raises strata.LimitExceeded.";

}  // namespace

void bind_prob(py::module_& m) {
  py::class_<PyProbLog>(m, "ProbLog",
      (std::string("A ProbLog program: probabilistic facts, clauses, annotated disjunctions, query/1, evidence/1,2.\n\n"
                   "ProbLog(text, name='<string>', *, max_steps=None, max_depth=None, timeout=None,\n"
                   "        max_memory_mb=None, bdd_node_limit=None)\n\n") + kLimits +
       "\n\n    pl = strata.ProbLog('0.3::burglary. 0.2::earthquake. alarm :- burglary. "
       "alarm :- earthquake. query(alarm).')\n    pl.probabilities()   # {'alarm': 0.44}")
          .c_str())
      .def(py::init([](const std::string& text, const std::string& name, std::optional<uint64_t> max_steps,
                       std::optional<uint64_t> max_depth, std::optional<double> timeout,
                       std::optional<uint64_t> max_memory_mb, std::optional<size_t> bdd_node_limit) {
             auto o = options(max_steps, max_depth, timeout, max_memory_mb, bdd_node_limit);
             auto p = std::make_unique<PyProbLog>();
             p->name = name;
             {
               py::gil_scoped_release nogil;
               p->pl.emplace(ProbLog::from_string(text, name, o));
             }
             return p;
           }),
           py::arg("text"), py::arg("name") = "<string>", py::kw_only(), py::arg("max_steps") = py::none(),
           py::arg("max_depth") = py::none(), py::arg("timeout") = py::none(), py::arg("max_memory_mb") = py::none(),
           py::arg("bdd_node_limit") = py::none())
      .def_static("from_file",
           [](py::object path, std::optional<uint64_t> max_steps, std::optional<uint64_t> max_depth,
              std::optional<double> timeout, std::optional<uint64_t> max_memory_mb, std::optional<size_t> bdd_node_limit) {
             std::string ps = path_arg(path, "path");
             auto o = options(max_steps, max_depth, timeout, max_memory_mb, bdd_node_limit);
             auto p = std::make_unique<PyProbLog>();
             p->name = ps;
             {
               py::gil_scoped_release nogil;
               p->pl.emplace(ProbLog::from_file(ps, o));
             }
             return p;
           },
           py::arg("path"), py::kw_only(), py::arg("max_steps") = py::none(), py::arg("max_depth") = py::none(),
           py::arg("timeout") = py::none(), py::arg("max_memory_mb") = py::none(), py::arg("bdd_node_limit") = py::none(),
           "Reads a ProbLog program file. Raises ProbLogError (located) or IoError.")
      .def("add_evidence",
           [](PyProbLog& self, const std::string& atom, bool value) {
             run(self, [&](ProbLog& p) { p.add_evidence(atom, value); return 0; });
           },
           py::arg("atom"), py::arg("value") = true, "Adds evidence (before the first evaluation).")
      .def("add_weighted",
           [](PyProbLog& self, py::object atoms, py::object groups) {
             auto a = weighted_atoms_arg(atoms);
             auto g = groups_arg(groups);
             run(self, [&](ProbLog& p) { p.add_weighted(a, g); return 0; });
           },
           py::arg("atoms"), py::arg("groups") = py::none(),
           "Adds weighted atoms ({atom: p} or [(atom, p)]) and categorical groups (dicts with name, atoms, "
           "condition) as probabilistic facts and annotated disjunctions, before grounding.")
      .def("probabilities",
           [](PyProbLog& self) {
             return by_atom(run(self, [](ProbLog& p) { return p.evaluate(); }));
           },
           "P(query | evidence) for every query, as a dict from the query atom's text to its probability "
           "(in the program's query order).")
      .def("log_probabilities",
           [](PyProbLog& self) {
             auto rs = run(self, [](ProbLog& p) { return p.evaluate(); });
             py::dict d;
             for (const auto& r : rs) d[py::str(r.atom)] = r.log_p;
             return d;
           },
           "ln P(query | evidence) per query (finite where the probability underflows; -inf when impossible).")
      .def("set_probability",
           [](PyProbLog& self, const std::string& atom, double p) {
             run(self, [&](ProbLog& pl) { pl.set_probability(atom, p); return 0; });
           },
           py::arg("atom"), py::arg("p"),
           "Changes a probabilistic atom's probability; the next evaluation re-weighs the compiled circuits "
           "(nothing is ground or compiled again). Raises ProbLogError for an unknown atom or a bad p.")
      .def("gradient",
           [](PyProbLog& self, py::object query) {
             size_t i = query_index(self, query);
             auto gs = run(self, [&](ProbLog& p) { return p.gradient(i); });
             py::list out;
             for (const auto& g : gs) out.append(fields("atom", g.atom, "p", g.p, "d", g.d));
             return out;
           },
           py::arg("query") = 0,
           "dP(query | evidence)/dp for every probabilistic atom the query depends on, as a list of dicts "
           "{atom, p, d}, largest |d| first. `query`: its index in probabilities()' order or its atom text.")
      .def("mpe",
           [](PyProbLog& self) {
             auto r = run(self, [](ProbLog& p) { return p.mpe(); });
             py::dict facts;
             for (const auto& [a, v] : r.facts) facts[py::str(a)] = v;
             return fields("p", r.p, "facts", facts);
           },
           "The most probable world given the evidence: {'p': probability, 'facts': {atom: truth value}}.")
      .def("explain",
           [](PyProbLog& self, const std::string& query, size_t k) {
             if (k == 0) throw py::value_error("k must be at least 1");
             auto es = run(self, [&](ProbLog& p) { return p.explain(query, k); });
             py::list out;
             for (const auto& e : es) out.append(fields("query", e.query, "p", e.p, "literals", e.literals));
             return out;
           },
           py::arg("query"), py::arg("k") = 3,
           "The k most probable explanations of `query` (Prolog text), each a dict {query, p, literals}: "
           "a conjunction of probabilistic choices (`\\+ a` for false) under which query and evidence hold.")
      .def("sample",
           [](PyProbLog& self, uint64_t samples, uint64_t seed, double timeout) {
             prob::SampleOptions o;
             o.samples = samples;
             o.seed = seed;
             o.timeout = timeout;
             auto r = run(self, [&](ProbLog& p) { return p.sample(o); });
             py::dict d;
             for (const auto& x : r.results) d[py::str(x.atom)] = py::make_tuple(x.p, x.lower, x.upper);
             return d;
           },
           py::kw_only(), py::arg("samples") = 10000, py::arg("seed") = 0, py::arg("timeout") = 0.0,
           "Monte Carlo estimates: {query: (p, lower, upper)} with a 95% (Wilson) interval.")
      .def("ground", [](PyProbLog& self) { return run(self, [](ProbLog& p) { return p.ground().to_string(); }); },
           "The relevant ground program, as ProbLog-like text.")
      .def("circuit_dot", [](PyProbLog& self) { return run(self, [](ProbLog& p) { return p.circuit_dot(); }); },
           "The query BDDs (conditioned on the evidence) as Graphviz text.")
      .def("__repr__", [](const PyProbLog& self) { return "<strata.ProbLog " + self.name + ">"; });
}

}  // namespace strata::python
