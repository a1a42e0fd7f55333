// python/src/bindings.hpp — what the binding sources of the Python module strata share.
//
// One source per layer (logic.cpp, prob.cpp, ilp.cpp, perception.cpp, plan.cpp) defines
// bind_<layer>(m); errors.cpp registers the exception classes and the translator; module.cpp is
// the module's entry point.
#pragma once

#include <mutex>
#include <stdexcept>
#include <string>

#include <pybind11/pybind11.h>

#include "strata/world/task.hpp"

#include "strata/logic/weighted.hpp"

namespace strata::python {

namespace py = pybind11;

void bind_errors(py::module_& m);
void bind_logic(py::module_& m);
void bind_prob(py::module_& m);
void bind_ilp(py::module_& m);
void bind_perception(py::module_& m);
void bind_plan(py::module_& m);
void bind_batch(py::module_& m);
void bind_robustness(py::module_& m);

/// A dict of keyword-value pairs, each value cast to Python:
/// fields("atom", a.atom, "p", a.p) is {'atom': ..., 'p': ...}. (The TU includes pybind11/stl.h
/// for values that are containers.)
inline void add_fields(py::dict&) {}
template <class V, class... Rest>
void add_fields(py::dict& d, const char* key, V&& value, Rest&&... rest) {
  d[key] = std::forward<V>(value);  // (accessor assignment casts C++ values, keeps Python objects)
  add_fields(d, std::forward<Rest>(rest)...);
}
template <class... KV>
py::dict fields(KV&&... kv) {
  py::dict d;
  add_fields(d, std::forward<KV>(kv)...);
  return d;
}

/// {x.atom: x.p} for a sequence of atoms with probabilities (weighted atoms, query results,
/// stage probabilities), in their order.
template <class Seq>
py::dict by_atom(const Seq& items) {
  py::dict d;
  for (const auto& x : items) d[py::str(x.atom)] = x.p;
  return d;
}

/// A str or an os.PathLike as a path string (TypeError otherwise).
std::string path_arg(const py::handle& p, const char* what);

/// The program of a Session: bk.pl + rules + objective.pl, as `strata plan` puts it together
/// (plan.cpp; see strata.Session's docstring). `name` is set to the rules' file name for diagnostics.
/// `task` (None, or a task folder, `spec` its task.json or null): the background and objective
/// files task.json names (bk.pl and objective.pl without one) instead of data_dir's.
std::string session_program(const py::handle& rules, const py::handle& bk, const py::handle& objective,
                            const py::handle& data_dir, std::string& name, const world::TaskSpec* spec,
                            const py::handle& task);

/// world::default_data_dir() ($STRATA_DATA, the installed or the source tree's datasets/);
/// defined in perception.cpp.
std::string default_data_dir_text();

/// Weighted atoms from a dict {atom: p} or an iterable of (atom, p) pairs; categorical groups
/// from an iterable of dicts {"name": str, "atoms": {atom: p} or [(atom, p)], "condition": str}.
/// TypeError/ValueError with the offending item named.
std::vector<logic::WeightedAtom> weighted_atoms_arg(const py::handle& atoms);
std::vector<logic::CategoricalGroup> groups_arg(const py::handle& groups);

/// The C++ objects the module wraps (Engine, ProbLog, Session) are not thread-safe; their Python
/// wrappers hold one of these so that a second thread calling the same object while the first
/// runs without the GIL gets a RuntimeError instead of a data race.
class Busy {
 public:
  class Hold {
   public:
    Hold(Busy& b, const char* what) : b_(b) {
      if (!b_.mu_.try_lock())
        throw std::runtime_error(std::string(what) +
                                 " is in use by another thread (use one object per thread)");
    }
    ~Hold() { b_.mu_.unlock(); }
    Hold(const Hold&) = delete;
    Hold& operator=(const Hold&) = delete;

   private:
    Busy& b_;
  };

 private:
  std::mutex mu_;
};

}  // namespace strata::python
