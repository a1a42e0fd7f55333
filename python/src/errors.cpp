// python/src/errors.cpp — strata's C++ errors as Python exceptions under one base, strata.Error.
//
// Every C++ error derives from strata::Error (strata/logic/error.hpp); the translator maps each
// layer's class to its Python class and copies what the error knows: its source location (file,
// line, column; None when unknown) and, for a hit limit, the limit's name and value.
#include <filesystem>
#include <optional>

#include "bindings.hpp"
#include "strata/ilp/bias.hpp"
#include "strata/ilp/learner.hpp"
#include "strata/logic/engine.hpp"
#include "strata/logic/error.hpp"
#include "strata/logic/writer.hpp"
#include "strata/perception/world.hpp"  // PerceptionError only
#include "strata/world/vocabulary.hpp"  // WorldError
#include "strata/plan/plan.hpp"
#include "strata/prob/ground.hpp"

namespace strata::python {

namespace {

// The exception classes, created once and kept for the life of the process.
struct Classes {
  PyObject *error, *parse, *limit, *prolog, *io, *halt, *problog, *plan, *perception, *world, *task, *bias;
};
Classes classes{};

PyObject* make_class(py::module_& m, const char* name, PyObject* base, const char* doc) {
  std::string qual = std::string("strata.") + name;
  PyObject* c = PyErr_NewExceptionWithDoc(qual.c_str(), doc, base, nullptr);
  if (!c) throw py::error_already_set();
  m.add_object(name, py::handle(c));  // the module holds a reference; `classes` keeps its own
  Py_INCREF(c);
  return c;
}

py::object text(const std::string& s) {
  PyObject* o = PyUnicode_DecodeUTF8(s.data(), Py_ssize_t(s.size()), "replace");
  if (!o) throw py::error_already_set();
  return py::reinterpret_steal<py::object>(o);
}

void raise(PyObject* cls, const std::string& what, const std::optional<logic::Location>& loc,
           std::initializer_list<std::pair<const char*, py::object>> extra = {}) {
  py::object inst = py::reinterpret_borrow<py::object>(cls)(text(what));
  if (loc) {
    inst.attr("file") = loc->file ? text(*loc->file) : py::none();
    inst.attr("line") = py::int_(loc->line);
    inst.attr("column") = py::int_(loc->col);
  } else {
    inst.attr("file") = py::none();
    inst.attr("line") = py::none();
    inst.attr("column") = py::none();
  }
  for (const auto& [k, v] : extra) inst.attr(k) = v;
  PyErr_SetObject(cls, inst.ptr());
}

}  // namespace

std::string path_arg(const py::handle& p, const char* what) {
  if (py::isinstance<py::str>(p)) return p.cast<std::string>();
  py::object fspath = py::module_::import("os").attr("fspath");
  try {
    py::object s = fspath(p);
    if (py::isinstance<py::str>(s)) return s.cast<std::string>();
  } catch (py::error_already_set&) {
  }
  throw py::type_error(std::string(what) + " must be a str or an os.PathLike, not " +
                       py::str(py::type::of(p).attr("__name__")).cast<std::string>());
}

void bind_errors(py::module_& m) {
  Classes& c = classes;
  c.error = make_class(m, "Error", PyExc_Exception,
                       "The base of every error strata raises. `file`, `line` and `column` say where in a "
                       "source text the error arose (None when not known).");
  c.parse = make_class(m, "ParseError", c.error,
                       "A syntax error in a program text; `file`, `line`, `column` locate it, `reason` is "
                       "the message without the location and `source_line` the offending line.");
  c.limit = make_class(m, "LimitExceeded", c.error,
                       "A resource limit was hit: `limit` is 'time', 'steps', 'depth', 'memory' or 'nodes'; "
                       "`value` the limit's value where one applies (else 0).");
  c.prolog = make_class(m, "PrologError", c.error, "An uncaught Prolog exception; `ball` is the thrown term's text.");
  c.io = make_class(m, "IoError", c.error, "A file could not be read.");
  c.halt = make_class(m, "HaltRequest", c.error, "The program called halt/0,1; `code` is the exit code it asked for.");
  c.problog = make_class(m, "ProbLogError", c.error, "An error of a ProbLog program (located where known).");
  c.plan = make_class(m, "PlanError", c.error, "An error of the planner: a bad program, a limit hit, ...");
  c.perception = make_class(m, "PerceptionError", c.error,
                            "An error of the perception layer; `path` is the file concerned (may be '').");
  c.world = make_class(m, "WorldError", c.error,
                       "A world data file (catalogue.json, world.json) that cannot be used, or a request the world "
                       "cannot meet; `path` is the file concerned (may be '').");
  c.task = make_class(m, "TaskError", c.error, "An ILP task or its files are unusable.");
  c.bias = make_class(m, "BiasError", c.error, "A bias (bias.pl) is malformed or uses an unsupported construct.");

  py::register_exception_translator([](std::exception_ptr p) {
    const Classes& k = classes;
    try {
      if (p) std::rethrow_exception(p);
    } catch (const logic::ParseError& e) {
      raise(k.parse, e.what(), e.location(), {{"reason", text(e.message())}, {"source_line", text(e.source_line())}});
    } catch (const strata::LimitExceeded& e) {
      raise(k.limit, e.what(), e.location(), {{"limit", text(e.limit())}, {"value", py::int_(e.value())}});
    } catch (const logic::PrologError& e) {
      raise(k.prolog, e.what(), e.location(), {{"ball", text(logic::format_term(e.ball(), logic::OpTable{}))}});
    } catch (const logic::IoError& e) {
      raise(k.io, e.what(), e.location());
    } catch (const logic::HaltRequest& e) {
      raise(k.halt, e.what(), e.location(), {{"code", py::int_(e.code())}});
    } catch (const prob::ProbLogError& e) {
      raise(k.problog, e.what(), e.location());
    } catch (const plan::PlanError& e) {
      raise(k.plan, e.what(), e.location());
    } catch (const perception::PerceptionError& e) {
      raise(k.perception, e.what(), e.location(), {{"path", text(e.path)}});
    } catch (const world::WorldError& e) {
      raise(k.world, e.what(), e.location(), {{"path", text(e.path)}});
    } catch (const ilp::TaskError& e) {
      raise(k.task, e.what(), e.location());
    } catch (const ilp::BiasError& e) {
      raise(k.bias, e.what(), e.location());
    } catch (const strata::Error& e) {
      raise(k.error, e.what(), e.location());
    }
  });
}

}  // namespace strata::python
