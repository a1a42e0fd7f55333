// python/src/plan.cpp — strata.Session: the most probable plans under perceived uncertainty
// (strata/plan/plan.hpp). The program is put together as `strata plan` does it: bk.pl + the
// rules + objective.pl.
#include <optional>
#include <filesystem>
#include <fstream>
#include <atomic>
#include <chrono>
#include <memory>
#include <sstream>
#include <thread>


#include <pybind11/stl.h>

#include "bindings.hpp"
#include "perceived.hpp"
#include "strata/perception/image_io.hpp"
#include "strata/plan/plan.hpp"
#include "strata/world/task.hpp"

namespace strata::python {

namespace {

namespace fs = std::filesystem;
using plan::PlanOptions;

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw py::value_error(path + ": cannot read the file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A rules argument: an os.PathLike, or a str naming an existing file, is a file; any other str is text.
bool is_file_arg(const py::handle& h, std::string& path) {
  if (!py::isinstance<py::str>(h)) {
    path = path_arg(h, "rules");
    return true;
  }
  std::string s = h.cast<std::string>();
  std::error_code ec;
  if (s.find('\n') == std::string::npos && s.size() < 4096 && fs::is_regular_file(s, ec)) {
    path = s;
    return true;
  }
  return false;
}

// bk.pl / objective.pl: False or '' -> none; a path -> it; None -> next to the rules file, else the
// data folder's block_assembly/.
std::string companion(const py::handle& arg, const char* file, const std::string& rules_path, const std::string& data_dir,
                      const std::string& task_dir = "") {
  if (py::isinstance<py::bool_>(arg)) {
    if (!arg.cast<bool>()) return "";
    throw py::type_error(std::string(file) + ": give a path, None (found next to the rules or in the data folder) or False");
  }
  if (!arg.is_none()) {
    std::string p = path_arg(arg, file);
    return p.empty() ? "" : read_text_file(p);
  }
  std::error_code ec;
  if (!task_dir.empty()) {  // the task folder's file, when the task is given
    fs::path t = fs::path(task_dir) / file;
    if (!fs::exists(t, ec)) throw py::value_error(task_dir + ": the task folder has no " + file);
    return read_text_file(t.string());
  }
  if (!rules_path.empty()) {
    fs::path next = fs::path(rules_path).parent_path() / file;
    if (fs::exists(next, ec)) return read_text_file(next.string());
  }
  fs::path d = fs::path(data_dir) / "block_assembly" / file;
  if (fs::exists(d, ec)) return read_text_file(d.string());
  throw py::value_error(std::string("cannot find ") + file + " (give " + (std::string(file).find("bk") != std::string::npos ? "bk" : "objective") +
                        "=PATH, or False for none)");
}

// The options a keyword argument may set (None: keep).
struct OptionArgs {
  std::optional<std::vector<int>> heights;
  std::optional<size_t> k, explain_atoms, max_expansions, max_candidates;
  std::optional<double> min_prob, timeout;
  std::optional<uint64_t> max_steps, max_memory_mb;
  std::optional<std::string> grounding;
  void apply(PlanOptions& o) const {
    if (heights) {
      if (heights->empty()) throw py::value_error("heights must name at least one tower height");
      for (int h : *heights)
        if (h <= 0 || h > 64) throw py::value_error("heights must be positive integers (at most 64)");
      o.heights = *heights;
    }
    if (k) o.k = *k;
    if (explain_atoms) o.explain_atoms = *explain_atoms;
    if (max_expansions) o.max_expansions = *max_expansions;
    if (max_candidates) o.max_candidates = *max_candidates;
    if (min_prob) {
      if (!(*min_prob >= 0 && *min_prob <= 1)) throw py::value_error("min_prob must be a probability in [0, 1]");
      o.min_prob = *min_prob;
    }
    if (timeout) {
      if (!(*timeout >= 0)) throw py::value_error("timeout must be >= 0 seconds");
      o.timeout = *timeout;
    }
    if (max_steps) o.max_steps = *max_steps;
    if (max_memory_mb) o.max_memory_mb = *max_memory_mb;
    if (grounding) {
      if (*grounding != "auto" && *grounding != "lineage" && *grounding != "problog")
        throw py::value_error("grounding must be 'auto', 'lineage' or 'problog'");
      o.grounding = *grounding;
    }
  }
};

struct PySession {
  std::unique_ptr<plan::Session> session;
  std::string name;
  Busy busy;
};

py::list towers_list(const std::vector<plan::Tower>& ts) {
  py::list out;
  for (const auto& t : ts) out.append(fields("site", t.site, "blocks", t.blocks));
  return out;
}

py::dict influence_dict(const plan::Influence& in) {
  return fields("atom", in.atom, "p", in.p, "p_goal_if_true", in.p_goal_if_true, "p_goal_if_false", in.p_goal_if_false,
                "gain", in.gain, "if_true", in.if_true);
}

std::string plan_repr(const plan::Plan& p) {
  std::ostringstream o;
  o.precision(6);
  o << "<strata.Plan P=" << p.probability;
  for (const auto& t : p.towers) {
    o << " " << t.site << ":[";
    for (size_t i = 0; i < t.blocks.size(); ++i) o << (i ? "," : "") << t.blocks[i];
    o << "]";
  }
  o << ">";
  return o.str();
}

}  // namespace

// The task folder (task) or the data folder's block_assembly/ (data_dir, default
// strata.default_data_dir()), loaded: its task.json.
world::TaskSpec load_task_spec(const py::handle& data_dir, const py::handle& task) {
  std::string dir = !task.is_none() ? path_arg(task, "task")
                                    : (data_dir.is_none() ? default_data_dir_text() : path_arg(data_dir, "data_dir")) +
                                          "/block_assembly";
  try {
    return world::TaskSpec::load(dir);
  } catch (const world::WorldError& e) {
    throw py::value_error(e.what());
  }
}

std::string session_program(const py::handle& rules, const py::handle& bk, const py::handle& objective,
                            const py::handle& data_dir, std::string& name, const world::TaskSpec* spec,
                            const py::handle& task) {
  std::string rules_path, rules_text;
  if (is_file_arg(rules, rules_path)) rules_text = read_text_file(rules_path);
  else rules_text = rules.cast<std::string>();
  std::string data = data_dir.is_none() ? default_data_dir_text() : path_arg(data_dir, "data_dir");
  std::string task_dir;
  if (!task.is_none()) {
    if (!data_dir.is_none()) throw py::value_error("give task or data_dir, not both");
    task_dir = path_arg(task, "task");
    std::error_code ec;
    if (!fs::is_directory(task_dir, ec)) throw py::value_error(task_dir + ": not a folder (task: a task folder such as "
                                                                          "datasets/block_assembly)");
  }
  // A task folder's files are the names its task.json gives; else bk.pl and objective.pl.
  const std::string bk_file = task_dir.empty() || !spec ? "bk.pl" : spec->background;
  const std::string objective_file = task_dir.empty() || !spec ? "objective.pl" : spec->objective_file;
  std::string program;
  for (const std::string& part : {companion(bk, bk_file.c_str(), rules_path, data, task_dir), rules_text,
                                  companion(objective, objective_file.c_str(), rules_path, data, task_dir)})
    if (!part.empty()) program += part + "\n";
  name = rules_path.empty() ? "rules.pl" : rules_path;
  return program;
}

// The planner's options for a task: the objective's vocabulary, and its test goal as the
// default heights.
PlanOptions task_plan_options(const world::TaskSpec& spec) {
  PlanOptions o;
  o.objective = spec.objective;
  o.heights = spec.generator.test.goal;
  return o;
}

void bind_plan(py::module_& m) {
  py::class_<plan::Plan>(m, "Plan", "A plan: towers on sites that satisfy the objective, and its probability.")
      .def_readonly("probability", &plan::Plan::probability, "P(the objective holds for these towers | evidence), exact.")
      .def_property_readonly("towers", [](const plan::Plan& p) { return towers_list(p.towers); },
                             "The towers in the order of the heights: dicts {site, blocks (bottom first)}.")
      .def_property_readonly("actions", [](const plan::Plan& p) {
        std::vector<std::string> out;
        for (const auto& a : p.actions) out.push_back(a.to_string());
        return out;
      }, "pick/place actions, tower by tower, bottom up: 'pick(b4)', 'place(b4,s22,z1)'.")
      .def_property_readonly("explanation", [](const plan::Plan& p) {
        py::list out;
        for (const auto& in : p.explanation) out.append(influence_dict(in));
        return out;
      }, "The atoms whose uncertainty matters most, largest gain first: dicts {atom, p, p_goal_if_true, "
         "p_goal_if_false, gain, if_true}.")
      .def("to_json", [](const plan::Plan& p) { return plan::to_json(p); }, "The plan as JSON text (as strata plan --json).")
      .def("__repr__", &plan_repr);

  py::class_<plan::Result, std::shared_ptr<plan::Result>>(m, "PlanResult",
      "Session.plan's answer: the best plan, the alternatives, the stage probabilities and statistics.")
      .def_property_readonly("best", [](const plan::Result& r) -> py::object {
        return r.best ? py::cast(*r.best) : py::none();
      }, "The most probable plan (a Plan), or None (see reason).")
      .def_readonly("alternatives", &plan::Result::alternatives, "The next most probable plans, decreasing.")
      .def_readonly("reason", &plan::Result::reason, "Why there is no plan, when there is none.")
      .def_readonly("exact", &plan::Result::exact, "False when a limit stopped the search early.")
      .def_property_readonly("avoided", [](const plan::Result& r) {
        py::list out;
        for (const auto& a : r.avoided)
          out.append(fields("block", a.block, "best_tower", a.best_tower, "height", a.height, "tower_probability",
                            a.tower_probability, "limiting", influence_dict(a.limiting), "text", a.text));
        return out;
      }, "Blocks in candidate towers but not in the best plan, and why: dicts {block, best_tower, height, "
         "tower_probability, limiting, text}.")
      .def_property_readonly("stages", [](const plan::Result& r) {
        return fields("atoms", by_atom(r.stages.atoms), "towers", by_atom(r.stages.towers), "sites",
                      by_atom(r.stages.sites));
      }, "Confidence through the rules' stages: {'atoms': {target_z(B,Z): p}, 'towers': {tower_from(T,z1): p}, "
         "'sites': {tower_site(R): p}}.")
      .def_property_readonly("stats", [](const plan::Result& r) {
        const auto& s = r.stats;
        return fields("candidates", s.candidates, "site_lists", s.site_lists, "expansions", s.expansions,
                      "evaluations", s.evaluations, "ground_atoms", s.ground_atoms, "choices", s.choices, "reused",
                      s.reused, "independent", s.independent, "grounding", s.grounding, "fallback", s.fallback,
                      "limit_hit", s.limit_hit, "generate_ms", s.generate_ms, "ground_ms", s.ground_ms, "compile_ms",
                      s.compile_ms, "search_ms", s.search_ms, "explain_ms", s.explain_ms, "total_ms", s.total_ms,
                      "cpu_ms", s.cpu_ms);
      }, "Search statistics (candidates per height, expansions, timings in ms, ...).")
      .def("to_json", [](const plan::Result& r) { return plan::to_json(r); }, "The whole result as JSON text.")
      .def("__repr__", [](const plan::Result& r) {
        return "<strata.PlanResult " + (r.best ? plan_repr(*r.best) : "no plan: " + r.reason) + ", " +
               std::to_string(r.alternatives.size()) + " alternatives>";
      });

  py::class_<PySession>(m, "Session",
      "A planning session: a rule set, then one plan() per frame (re-using the compiled program when only\n"
      "probabilities change).\n\n"
      "Session(rules, *, bk=None, objective=None, data_dir=None, heights=(2, 3, 4), k=3, min_prob=0.0,\n"
      "        explain_atoms=5, timeout=60.0, max_expansions=None, max_candidates=None, max_steps=None,\n"
      "        max_memory_mb=None, grounding='auto')\n\n"
      "rules: a path (str naming a file, or os.PathLike) or Prolog text of the rules H. The program is\n"
      "bk.pl + rules + objective.pl as in `strata plan`: bk and objective default to the files next to the\n"
      "rules file, else to data_dir's block_assembly/ (default: strata.default_data_dir()); give a path, or\n"
      "False to leave one out (e.g. when `rules` is the whole program). task: a task folder (such as\n"
      "datasets/block_assembly) whose bk.pl and objective.pl are used instead. Raises PlanError for a bad program.\n"
      "One Session per thread (plan() releases the GIL).")
      .def(py::init([](py::object rules, py::object bk, py::object objective, py::object data_dir,
                       std::optional<std::vector<int>> heights, std::optional<size_t> k, std::optional<double> min_prob,
                       std::optional<size_t> explain_atoms, std::optional<double> timeout,
                       std::optional<size_t> max_expansions, std::optional<size_t> max_candidates,
                       std::optional<uint64_t> max_steps, std::optional<uint64_t> max_memory_mb,
                       std::optional<std::string> grounding, py::object task) {
             auto s = std::make_unique<PySession>();
             // task.json first when there is one (it names the files); a folder without it is
             // refused for its missing files first, then for task.json.
             if (!task.is_none() && !data_dir.is_none()) throw py::value_error("give task or data_dir, not both");
             std::optional<world::TaskSpec> spec;
             std::error_code ec;
             if (task.is_none() || fs::exists(fs::path(path_arg(task, "task")) / "task.json", ec))
               spec = load_task_spec(data_dir, task);
             std::string program = session_program(rules, bk, objective, data_dir, s->name, spec ? &*spec : nullptr, task);
             if (!spec) spec = load_task_spec(data_dir, task);
             PlanOptions o = task_plan_options(*spec);
             OptionArgs{heights, k, explain_atoms, max_expansions, max_candidates, min_prob, timeout, max_steps,
                        max_memory_mb, grounding}.apply(o);
             py::gil_scoped_release nogil;
             s->session = std::make_unique<plan::Session>(program, o, s->name);
             return s;
           }),
           py::arg("rules"), py::kw_only(), py::arg("bk") = py::none(), py::arg("objective") = py::none(),
           py::arg("data_dir") = py::none(), py::arg("heights") = py::none(), py::arg("k") = py::none(),
           py::arg("min_prob") = py::none(), py::arg("explain_atoms") = py::none(), py::arg("timeout") = py::none(),
           py::arg("max_expansions") = py::none(), py::arg("max_candidates") = py::none(),
           py::arg("max_steps") = py::none(), py::arg("max_memory_mb") = py::none(), py::arg("grounding") = py::none(),
           py::arg("task") = py::none())
      .def("plan",
           [](PySession& self, py::object atoms, py::object groups, std::optional<std::vector<int>> heights,
              std::optional<size_t> k, std::optional<double> min_prob, std::optional<size_t> explain_atoms,
              std::optional<double> timeout, std::optional<size_t> max_expansions) {
             std::vector<logic::WeightedAtom> wa;
             std::vector<logic::CategoricalGroup> wg;
             if (py::isinstance<Perceived>(atoms)) {
               if (!groups.is_none()) throw py::type_error("groups: a Perceived brings its own groups");
               const auto& g = atoms.cast<const Perceived&>().scene.grounding;
               wa = g.atoms;
               wg = g.groups;
             } else if (py::isinstance<py::str>(atoms)) {
               if (!groups.is_none()) throw py::type_error("groups: ProbLog text brings its own annotated disjunctions");
               plan::AtomsText at = plan::parse_atoms(atoms.cast<std::string>(), "atoms.pl");
               if (at.rest.find_first_not_of(" \t\r\n") != std::string::npos)
                 throw py::value_error("the atoms text has clauses besides weighted atoms and annotated disjunctions; "
                                       "put them in the Session's rules");
               wa = std::move(at.atoms);
               wg = std::move(at.groups);
             } else {
               wa = weighted_atoms_arg(atoms);
               wg = groups_arg(groups);
             }
             Busy::Hold hold(self.busy, "this Session");
             PlanOptions saved = self.session->options();
             OptionArgs{heights, k, explain_atoms, max_expansions, std::nullopt, min_prob, timeout, std::nullopt,
                        std::nullopt, std::nullopt}.apply(self.session->options());
             auto r = std::make_shared<plan::Result>();
             try {
               py::gil_scoped_release nogil;
               *r = self.session->plan(wa, wg);
             } catch (...) {
               self.session->options() = saved;
               throw;
             }
             self.session->options() = saved;
             return r;
           },
           py::arg("atoms"), py::arg("groups") = py::none(), py::kw_only(), py::arg("heights") = py::none(),
           py::arg("k") = py::none(), py::arg("min_prob") = py::none(), py::arg("explain_atoms") = py::none(),
           py::arg("timeout") = py::none(), py::arg("max_expansions") = py::none(),
           "Plans one frame. `atoms`: a Perceived (Perceiver.perceive's result), ProbLog text of weighted atoms "
           "(Perceived.to_problog()'s form), or {atom: p} / [(atom, p)] with `groups` (dicts {name, atoms, "
           "condition}). Keyword options hold for this call only. Returns a PlanResult; raises PlanError.")
      .def_property_readonly("options", [](PySession& self) {
        const PlanOptions& o = self.session->options();
        return fields("heights", o.heights, "k", o.k, "min_prob", o.min_prob, "explain_atoms", o.explain_atoms,
                      "timeout", o.timeout, "max_expansions", o.max_expansions, "max_candidates", o.max_candidates,
                      "max_steps", o.max_steps, "max_memory_mb", o.max_memory_mb, "grounding", o.grounding);
      }, "The session's options (a copy).")
      .def("__repr__", [](const PySession& self) { return "<strata.Session " + self.name + ">"; });
}

namespace {

// One image of a batch: what the workers produce without the GIL.
struct BatchItem {
  std::string path, error;
  std::shared_ptr<Perceived> seen;
  std::shared_ptr<plan::Result> result;
  double read_ms = 0, perceive_ms = 0, plan_ms = 0;
};

bool batch_image(const fs::path& p) {
  std::string e = p.extension().string();
  for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e == ".png" || e == ".jpg" || e == ".jpeg" || e == ".pgm";
}

}  // namespace

void bind_batch(py::module_& m) {
  m.def("batch",
        [](py::object images, py::object rules, std::optional<size_t> jobs, py::object perceiver, py::object bk,
           py::object objective, py::object data_dir, py::object calibration, std::optional<std::vector<int>> heights,
           size_t k, std::optional<double> min_prob, std::optional<double> timeout) {
          std::vector<std::string> paths;
          std::string folder;
          if (!py::isinstance<py::str>(images) && py::hasattr(images, "__iter__") && !py::hasattr(images, "__fspath__")) {
            for (const py::handle& p : images) paths.push_back(path_arg(p, "an image path"));
          } else {
            folder = path_arg(images, "images (a folder or a list of image paths)");
            std::error_code ec;
            if (!fs::is_directory(folder, ec)) throw py::value_error(folder + ": not a folder");
            for (auto it = fs::recursive_directory_iterator(folder, fs::directory_options::skip_permission_denied, ec);
                 it != fs::recursive_directory_iterator(); it.increment(ec)) {
              if (ec) break;
              std::error_code fe;
              if (it->is_regular_file(fe) && batch_image(it->path())) paths.push_back(it->path().string());
            }
            std::sort(paths.begin(), paths.end());
          }
          std::string name;
          const world::TaskSpec spec = load_task_spec(data_dir, py::none());
          std::string program = session_program(rules, bk, objective, data_dir, name, &spec, py::none());
          PlanOptions o = task_plan_options(spec);
          o.k = k;
          OptionArgs{heights, std::nullopt, std::nullopt, std::nullopt, std::nullopt, min_prob, timeout, std::nullopt,
                     std::nullopt, std::nullopt}.apply(o);
          std::shared_ptr<perception::Perceiver> perc;
          if (!perceiver.is_none()) {
            if (!py::isinstance<perception::Perceiver>(perceiver)) throw py::type_error("perceiver must be a strata.Perceiver");
            perc = perceiver.cast<std::shared_ptr<perception::Perceiver>>();
          } else {
            std::string d = data_dir.is_none() ? default_data_dir_text() : path_arg(data_dir, "data_dir");
            std::string c = calibration.is_none() ? "" : path_arg(calibration, "calibration");
            py::gil_scoped_release nogil;
            perc = std::make_shared<perception::Perceiver>(d, c);
          }
          size_t n_jobs = jobs.value_or(std::max(1u, std::thread::hardware_concurrency()));
          if (n_jobs == 0) throw py::value_error("jobs must be at least 1");
          std::vector<BatchItem> items(paths.size());
          {
            py::gil_scoped_release nogil;
            plan::Session check(program, o, name);  // the rules load: an error now, not per image
            std::atomic<size_t> next{0};
            auto worker = [&] {
              std::optional<plan::Session> session;
              using Clock = std::chrono::steady_clock;
              auto ms = [](Clock::time_point a, Clock::time_point b) {
                return std::chrono::duration<double, std::milli>(b - a).count();
              };
              for (size_t i; (i = next.fetch_add(1)) < items.size();) {
                BatchItem& it = items[i];
                it.path = paths[i];
                try {
                  if (!session) session.emplace(program, o, name);
                  auto t0 = Clock::now();
                  cv::Mat img = strata::perception::read_image_file(it.path);  // PerceptionError naming it
                  auto t1 = Clock::now();
                  it.seen = std::make_shared<Perceived>();
                  it.seen->scene = perc->perceive(img, perc->world().camera.scaled_to(img.cols, img.rows));
                  auto t2 = Clock::now();
                  it.result = std::make_shared<plan::Result>(session->plan(it.seen->scene.grounding.atoms,
                                                                           it.seen->scene.grounding.groups));
                  auto t3 = Clock::now();
                  it.read_ms = ms(t0, t1), it.perceive_ms = ms(t1, t2), it.plan_ms = ms(t2, t3);
                } catch (const std::exception& e) {
                  it.error = e.what();
                  it.seen.reset();
                  it.result.reset();
                }
              }
            };
            std::vector<std::thread> pool;
            for (size_t t = 1; t < std::min(n_jobs, std::max<size_t>(items.size(), 1)); ++t) pool.emplace_back(worker);
            worker();
            for (auto& t : pool) t.join();
          }
          py::list out;
          for (auto& it : items)
            out.append(!it.error.empty()
                           ? fields("image", it.path, "error", it.error)
                           : fields("image", it.path, "perceived", it.seen, "result", it.result, "timings",
                                    fields("read_ms", it.read_ms, "perceive_ms", it.perceive_ms, "plan_ms", it.plan_ms)));
          return out;
        },
        py::arg("images"), py::arg("rules"), py::kw_only(), py::arg("jobs") = py::none(), py::arg("perceiver") = py::none(),
        py::arg("bk") = py::none(), py::arg("objective") = py::none(), py::arg("data_dir") = py::none(),
        py::arg("calibration") = py::none(), py::arg("heights") = py::none(), py::arg("k") = 1,
        py::arg("min_prob") = py::none(), py::arg("timeout") = py::none(),
        "Every image of a folder (recursively: .png, .jpg, .jpeg, .pgm, in path order) or of a list of paths through "
        "perception and the planner, as `strata batch` does, on `jobs` threads (default: the cores; the GIL is "
        "released throughout), one Perceiver shared and a Session per thread. `rules`, `bk`, `objective`, "
        "`data_dir` as for Session; `perceiver`: a Perceiver to use (else one from data_dir and calibration). "
        "Returns one dict per image, in order: {'image', 'perceived': Perceived, 'result': PlanResult, 'timings': "
        "{read_ms, perceive_ms, plan_ms}}, or {'image', 'error': message} for an image that failed. Raises "
        "PlanError when the rules do not load.");
}

}  // namespace strata::python
