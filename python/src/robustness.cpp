// python/src/robustness.cpp — strata.robustness: the robustness experiment (strata/domain/
// robustness.hpp), its sweeps returned as Python objects: each knob's robustness.json parsed,
// its report and its files' texts (the caller writes them, as `strata robustness` does).
#include <filesystem>
#include <fstream>
#include <sstream>

#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "strata/domain/robustness.hpp"
#include "strata/domain/world.hpp"

namespace strata::python {

namespace {

// rules: None (the world's H_GT), a path (os.PathLike, or a str naming an existing file), or text.
void rules_arg(const py::object& rules, domain::RobustnessOptions& o) {
  if (rules.is_none()) return;
  std::string path;
  if (!py::isinstance<py::str>(rules)) {
    path = path_arg(rules, "rules");
  } else {
    std::string s = rules.cast<std::string>();
    std::error_code ec;
    if (s.find('\n') == std::string::npos && std::filesystem::is_regular_file(s, ec)) path = s;
    else o.rules = s, o.rules_name = "<rules>";
  }
  if (!path.empty()) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw py::value_error(path + ": cannot read the file");
    std::ostringstream ss;
    ss << in.rdbuf();
    o.rules = ss.str();
    o.rules_name = path;
  }
}

}  // namespace

void bind_robustness(py::module_& m) {
  m.def(
      "robustness",
      [](std::vector<std::string> knobs, std::vector<double> levels, int scenes, int spares, uint64_t seed,
         std::string mode, py::object rules, std::vector<int> heights, py::object data_dir, py::object calibration,
         unsigned jobs, py::object progress) {
        if (knobs.empty()) throw py::value_error("knobs: give at least one noise knob (e.g. ['pixel'])");
        if (jobs == 0) throw py::value_error("jobs must be at least 1");
        domain::RobustnessOptions o;
        o.knobs = std::move(knobs);
        o.levels = std::move(levels);
        o.scenes = scenes;
        o.spares = spares;
        o.seed = seed;
        o.mode = std::move(mode);
        o.heights = std::move(heights);
        o.jobs = jobs;
        o.summary = o.knobs.size() > 1;
        rules_arg(rules, o);
        if (!data_dir.is_none()) o.data_dir = path_arg(data_dir, "data_dir");
        if (!calibration.is_none()) o.calibration = path_arg(calibration, "calibration");
        if (!progress.is_none()) {
          py::function cb = progress.cast<py::function>();
          // Called from the worker threads, one call at a time: take the GIL for it.
          o.progress = [cb](size_t done, size_t total) {
            py::gil_scoped_acquire g;
            cb(done, total);
          };
        }
        domain::RobustnessResult r;
        {
          py::gil_scoped_release nogil;
          r = domain::run_robustness(domain::embedded_world(), o);
        }
        py::object loads = py::module_::import("json").attr("loads");
        py::list sweeps;
        for (const auto& s : r.sweeps) {
          py::dict d;
          d["knob"] = s.knob;
          d["result"] = loads(s.json);
          d["report"] = domain::sweep_report(s, o);
          py::dict files;
          for (const auto& f : domain::sweep_files(s, o)) files[py::str(f.name)] = f.text;
          d["files"] = files;
          d["errors"] = s.errors;
          sweeps.append(d);
        }
        py::dict out;
        out["sweeps"] = sweeps;
        if (o.summary) {
          py::dict files;
          for (const auto& f : domain::summary_files(r, o)) files[py::str(f.name)] = f.text;
          out["summary_files"] = files;
          out["summary"] = domain::summary_report(r);
        }
        return out;
      },
      py::arg("knobs"), py::kw_only(), py::arg("levels") = std::vector<double>{0, 1, 2, 3}, py::arg("scenes") = 20,
      py::arg("spares") = 0, py::arg("seed") = 1, py::arg("mode") = "catalogue", py::arg("rules") = py::none(),
      py::arg("heights") = std::vector<int>{2, 3, 4}, py::arg("data_dir") = py::none(),
      py::arg("calibration") = py::none(), py::arg("jobs") = 1, py::arg("progress") = py::none(),
      "robustness(knobs, *, levels=[0,1,2,3], scenes=20, spares=0, seed=1, mode='catalogue', rules=None,\n"
      "           heights=[2,3,4], data_dir=None, calibration=None, jobs=1, progress=None) -> dict\n\n"
      "The robustness experiment of `strata robustness`: for each noise knob (or mixture 'K1+K2') and\n"
      "level, rendered scenes are perceived and planned by the probabilistic planner, a crisp baseline\n"
      "and an oracle, each plan judged in the true world. Returns {'sweeps': [...]} with, per knob,\n"
      "'knob', 'result' (robustness.json parsed: success rates with intervals, calibration of the plan\n"
      "probability, atom calibration), 'report' (the CLI's table), 'files' (name -> text of\n"
      "robustness.json, scenes.jsonl, robustness.svg, reliability.svg; nothing is written) and\n"
      "'errors'; with several knobs also 'summary' and 'summary_files'. rules: None (H_GT), a path or\n"
      "Prolog text. progress(done, total) is called after each scene. Deterministic in the options\n"
      "(any jobs). Releases the GIL while it runs.");
}

}  // namespace strata::python
