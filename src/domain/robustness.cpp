// The robustness experiment (see strata/domain/robustness.hpp): paired scenes rendered at each
// noise level, perceived, planned by three methods, executed and judged; its files and reports.
#include "strata/domain/robustness.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include <nlohmann/json.hpp>

#include "strata/domain/planner.hpp"
#include "strata/domain/plot.hpp"
#include "strata/perception/calibrate.hpp"
#include "strata/perception/perception.hpp"
#include "strata/perception/render.hpp"
#include "strata/plan/plan.hpp"
#include "strata/prob/problog.hpp"

namespace strata::domain {

namespace {

using json = nlohmann::json;

const char* const kMethods[] = {"probabilistic", "crisp", "oracle"};
const char* const kAtomKindNames[] = {"block", "color", "material", "shape", "blocked", "plan_events"};

// Everything fixed for one call: the rules, the options, perception, the paired scenes.
struct Setup {
  std::vector<double> levels;
  int scenes = 20, spares = 0;
  uint64_t seed = 1;
  std::string mode = "catalogue", program, rules_name;
  plan::PlanOptions po;
  unsigned jobs = 1;
  const World* world = nullptr;
  const perception::Perceiver* perc = nullptr;
  // Progress over every sweep: scenes done, scenes in all, the callback (serialised).
  size_t total = 0;
  mutable size_t done = 0;
  mutable std::mutex mu;
  const std::function<void(size_t, size_t)>* progress = nullptr;
  void tick() const {
    std::lock_guard<std::mutex> lk(mu);
    ++done;
    if (progress && *progress) (*progress)(done, total);
  }
};

std::string fmt(double v) { return plot::num(v); }

// printf into a string (the reports' tables).
void appendf(std::string& out, const char* format, ...) __attribute__((format(printf, 2, 3)));
void appendf(std::string& out, const char* format, ...) {
  char buf[1024];
  va_list ap;
  va_start(ap, format);
  int n = std::vsnprintf(buf, sizeof buf, format, ap);
  va_end(ap);
  if (n < 0) return;
  if (size_t(n) < sizeof buf) {
    out.append(buf, size_t(n));
    return;
  }
  std::string big(size_t(n) + 1, '\0');
  va_start(ap, format);
  std::vsnprintf(big.data(), big.size(), format, ap);
  va_end(ap);
  out.append(big.data(), size_t(n));
}

// The crisp baseline's atoms: detections at p >= 0.5 are certain, each attribute of a kept
// block takes its most probable value, blocked sites at p >= 0.5 are blocked.
plan::AtomsText threshold(const perception::Grounding& g) {
  plan::AtomsText t;
  std::vector<std::string> kept;
  for (const auto& a : g.atoms)
    if (a.p >= 0.5) {
      t.atoms.push_back({a.atom, 1.0});
      kept.push_back(a.atom);
    }
  for (const auto& grp : g.groups) {
    if (!grp.condition.empty() && std::find(kept.begin(), kept.end(), grp.condition) == kept.end()) continue;
    const logic::WeightedAtom* best = nullptr;
    double none = 1;
    for (const auto& a : grp.atoms) {
      none -= a.p;
      if (!best || a.p > best->p) best = &a;
    }
    if (best && best->p > none) t.atoms.push_back({best->atom, 1.0});
  }
  return t;
}

// A method's plan, executed in the simulator and judged in the true world with H_GT.
Outcome judge(const plan::Result& r, const World& world, const Task& task) {
  Outcome o;
  if (!r.best) {
    o.reason = r.reason.empty() ? "no plan" : r.reason;
    return o;
  }
  o.has_plan = true;
  o.probability = r.best->probability;
  o.plan = *r.best;
  Simulator sim(world, task);
  Execution ex = sim.execute(r.best->actions);
  o.success = ex.valid && ex.goal;
  if (!ex.valid) o.reason = ex.error;
  return o;
}

std::string functor(const std::string& atom) { return atom.substr(0, atom.find('(')); }

std::map<std::string, double> atom_probabilities(const perception::Grounding& g) {
  std::map<std::string, double> p;  // atom -> its probability (a group's atoms given its condition)
  for (const auto& a : g.atoms) p[a.atom] = a.p;
  for (const auto& grp : g.groups)
    for (const auto& a : grp.atoms) p[a.atom] = a.p;
  return p;
}

// The events a plan assumes, with their perceived probabilities `p` and their truth: each used
// site free, each used block real and of the material its level needs (the catalogue's
// material of that level: stone z1, brick z2, glass z3, wood z4, as in the block world's H_GT).
std::vector<std::pair<std::string, Prediction>> plan_events(const std::vector<Tower>& towers,
                                                      const std::map<std::string, double>& p,
                                                      const std::set<std::string>& truth, const World& world) {
  std::vector<std::pair<std::string, Prediction>> out;
  // task.json robustness.level_values: the attribute whose k-th value the object at level k
  // needs (the block world's material: stone z1, brick z2, glass z3, wood z4); without it an
  // object's event is its presence alone.
  const std::string& level_attr = world.spec.level_values;
  const int li = level_attr.empty() ? -1 : world.catalogue.attribute(level_attr);
  static const std::vector<std::string> none;
  const auto& vals = li >= 0 ? world.catalogue.attributes[size_t(li)].values : none;
  const std::string& obj = world.spec.object_pred;
  const std::string& blocked = world.spec.blocked_pred;
  for (const Tower& t : towers) {
    auto it = p.find(blocked + "(" + t.site + ")");
    out.push_back({"\\+" + blocked + "(" + t.site + ")",
                   {it == p.end() ? 1.0 : 1 - it->second, int(!truth.count(blocked + "(" + t.site + ")"))}});
    for (size_t k = 0; k < t.blocks.size() && (li < 0 || k < vals.size()); ++k) {
      const std::string& b = t.blocks[k];
      const std::string blk = obj + "(" + b + ")";
      auto pb = p.find(blk);
      // absent from the atoms: not perceived at all
      double pe = pb == p.end() ? 0.0 : pb->second;
      if (li < 0) {
        out.push_back({blk, {pe, int(truth.count(blk))}});
        continue;
      }
      const std::string mat = level_attr + "(" + b + "," + vals[k] + ")";
      auto pm = p.find(mat);
      pe *= pm == p.end() ? 0.0 : pm->second;
      out.push_back({blk + "&" + mat, {pe, int(truth.count(blk) && truth.count(mat))}});
    }
  }
  return out;
}

// The probabilistic method's atoms against the scene's truth (see kAtomKinds). The material a
// tower position needs is the catalogue's material of that level (stone z1, brick z2, glass z3,
// wood z4: the block world's H_GT).
void score_atoms(SceneRecord& rec, const perception::Grounding& g, const plan::Result& r,
                 const std::vector<std::string>& true_atoms, const World& world) {
  std::set<std::string> truth(true_atoms.begin(), true_atoms.end());
  for (const auto& a : g.atoms) {
    const std::string f = functor(a.atom);
    if (f == world.spec.object_pred) rec.atoms[0].push_back({a.p, int(truth.count(a.atom))});
    if (f == world.spec.blocked_pred) rec.atoms[4].push_back({a.p, int(truth.count(a.atom))});
  }
  for (const auto& grp : g.groups) {
    if (grp.atoms.empty()) continue;
    const std::string f = functor(grp.atoms[0].atom);
    // The attributes drawn as colour, texture and outline (kinds "color", "material", "shape").
    const world::Catalogue& cat = world.catalogue;
    int kind = f == cat.colour_attribute ? 1 : f == cat.texture_attribute ? 2 : f == cat.outline_attribute ? 3 : -1;
    if (kind < 0 || (!grp.condition.empty() && !truth.count(grp.condition))) continue;
    const logic::WeightedAtom* best = nullptr;
    double none = 1;
    bool any_true = false;
    for (const auto& a : grp.atoms) {
      none -= a.p;
      any_true = any_true || truth.count(a.atom);
      if (!best || a.p > best->p) best = &a;
    }
    if (none > best->p)
      rec.atoms[kind].push_back({std::max(0.0, none), any_true ? 0 : 1});
    else
      rec.atoms[kind].push_back({best->p, int(truth.count(best->atom))});
  }
  if (!r.best) return;
  for (const auto& [e, pred] : plan_events(r.best->towers, atom_probabilities(g), truth, world)) {
    rec.atoms[5].push_back(pred);
    if (!pred.y) rec.false_events.push_back({e, pred.p});
  }
}

double brier(const std::vector<double>& p, const std::vector<int>& y) {
  double s = 0;
  for (size_t i = 0; i < p.size(); ++i) s += (p[i] - y[i]) * (p[i] - y[i]);
  return p.empty() ? 0 : s / double(p.size());
}

// Mean negative log-likelihood with probabilities clipped to [1e-6, 1 - 1e-6] (a certain plan
// that fails costs 13.8, not infinity).
double log_loss(const std::vector<double>& p, const std::vector<int>& y) {
  double s = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    double q = std::clamp(p[i], 1e-6, 1 - 1e-6);
    s -= y[i] ? std::log(q) : std::log(1 - q);
  }
  return p.empty() ? 0 : s / double(p.size());
}

MethodSummary summarise(const std::vector<const SceneRecord*>& rs, int m) {
  MethodSummary s;
  std::vector<double> p;
  std::vector<int> y;
  for (const SceneRecord* r : rs) {
    const Outcome& o = r->out[m];
    s.successes += o.success;
    s.plans += o.has_plan;
    p.push_back(o.has_plan ? o.probability : 0.0);
    y.push_back(o.success ? 1 : 0);
    s.mean_probability += p.back();
  }
  double n = double(rs.size());
  s.rate = n > 0 ? double(s.successes) / n : 0;
  std::tie(s.lo, s.hi) = prob::wilson_interval(double(s.successes), n);
  s.mean_probability = n > 0 ? s.mean_probability / n : 0;
  s.ece = p.empty() ? 0 : perception::ece_equal_mass(p, y, std::min<int>(10, int(p.size())));
  s.brier = brier(p, y);
  s.log_loss = log_loss(p, y);
  return s;
}

// Calibration of one kind of atom over some scenes, and how its errors depend on each other
// within a scene: `dispersion` is the variance over scenes of a scene's errors less the errors
// its probabilities expect (about that difference's mean, so that a bias shared by all scenes
// does not count), divided by the variance independent atoms would give (the sum of p(1 - p));
// about 1 for errors independent given the probabilities, above 1 when errors come together in
// some scenes (something the probabilities do not see makes a whole scene harder).
json atom_report(const std::vector<const SceneRecord*>& rs, int kind) {
  std::vector<double> p;
  std::vector<int> y;
  std::vector<double> excess;  // per scene: errors - expected errors
  double var_ind = 0, mean_p = 0, acc = 0;
  for (const SceneRecord* r : rs) {
    double err = 0, expect = 0;
    for (const Prediction& a : r->atoms[kind]) {
      p.push_back(a.p);
      y.push_back(a.y);
      err += 1 - a.y;
      expect += 1 - a.p;
      var_ind += a.p * (1 - a.p);
      mean_p += a.p;
      acc += a.y;
    }
    excess.push_back(err - expect);
  }
  double mean_excess = 0, var_obs = 0;
  for (double e : excess) mean_excess += e / double(std::max<size_t>(1, excess.size()));
  for (double e : excess) var_obs += (e - mean_excess) * (e - mean_excess);
  const double n = double(p.size());
  json j = {{"atoms", p.size()}};
  if (p.empty()) return j;
  j["mean_p"] = mean_p / n;
  j["accuracy"] = acc / n;
  j["ece"] = perception::ece_equal_mass(p, y, std::min<int>(10, int(p.size())));
  j["brier"] = brier(p, y);
  if (var_ind > 1e-12) j["dispersion"] = var_obs / var_ind;
  return j;
}

// Success rate against noise level in `panel`, one line per method with 95% intervals.
void success_panel(plot::Doc& d, const plot::Panel& pan, const std::string& title, const std::vector<double>& levels,
                   const std::vector<std::vector<MethodSummary>>& sum, bool legend) {
  d.text(pan.x0 + pan.pw / 2, pan.y0 - 10, title, "middle", 13);
  d.axes(pan, levels, "level", "goal satisfaction", true);
  for (int m = 0; m < kRobustnessMethods; ++m) {
    double dx = (m - 1) * 4.0;  // side by side, so the intervals do not hide each other
    std::vector<std::pair<double, double>> pts;
    for (size_t i = 0; i < levels.size(); ++i) pts.emplace_back(pan.X(levels[i]) + dx, pan.Y(sum[i][size_t(m)].rate));
    d.polyline(pts, plot::colour(m));
    for (size_t i = 0; i < levels.size(); ++i) {
      d.line(pts[i].first, pan.Y(sum[i][size_t(m)].lo), pts[i].first, pan.Y(sum[i][size_t(m)].hi), plot::colour(m));
      d.circle(pts[i].first, pts[i].second, 3, plot::colour(m));
    }
    if (legend) d.text(pan.x0 + pan.pw + 12, pan.y0 + 16 + 18 * m, robustness_method(m), "start", 12, plot::colour(m));
  }
}

// Reliability of predicted probabilities: observed frequency against mean prediction per
// equal-mass bin, in `panel`.
void reliability_panel(plot::Doc& d, const plot::Panel& pan, const std::string& title,
                       std::vector<std::pair<double, int>> py) {
  std::sort(py.begin(), py.end());
  d.text(pan.x0 + pan.pw / 2, pan.y0 - 10, title, "middle", 13);
  d.axes(pan, {0, 0.25, 0.5, 0.75, 1}, "predicted plan probability", "observed goal satisfaction", false);
  d.line(pan.X(0), pan.Y(0), pan.X(1), pan.Y(1), "#999", {{"stroke-dasharray", "4,3"}});
  int bins = std::min<int>(10, int(py.size()));
  for (int b = 0; b < bins; ++b) {
    size_t s = py.size() * size_t(b) / size_t(bins), e = py.size() * size_t(b + 1) / size_t(bins);
    if (e <= s) continue;
    double mp = 0, my = 0;
    for (size_t i = s; i < e; ++i) mp += py[i].first, my += py[i].second;
    mp /= double(e - s), my /= double(e - s);
    d.circle(pan.X(mp), pan.Y(my), 5, plot::colour(0));
  }
}

// One scene at one level: rendered, perceived, planned by the three methods, judged.
void run_scene(const Setup& st, const std::string& knob, plan::Session& session, SceneRecord& rec) {
  const World& world = *st.world;
  const perception::Perceiver& perc = *st.perc;
  Repetition rep = generate_repetition(world, st.seed, rec.scene, st.spares);
  const Task& task = rep.test;
  rec.task = task.name;
  perception::SceneSpec spec;
  spec.kind = perception::SceneKind::workspace;
  spec.task = task;
  spec.object_predicate = world.spec.object_pred;
  spec.blocked_predicate = world.spec.blocked_pred;
  perception::set_noise(spec.noise, knob, st.levels[size_t(rec.level_index)]);
  uint64_t scene_seed = derive_seed(st.seed, 0x5ce9e, uint64_t(rec.scene));
  perception::RenderedScene scene = perception::render_scene(perc.world(), perc.catalogue(), spec, scene_seed);
  perception::SceneResult sr = perc.perceive(scene.image);
  rec.detections = int(sr.blocks.size());
  if (st.mode == "catalogue") {
    perception::GroundOptions go;
    go.mode = perception::GroundingMode::catalogue;
    go.state = false;
    go.catalogue = &perc.catalogue();
    go.distractors = task.distractors;
    go.blocked_prior = perc.calibration().blocked_prior;
    go.object_predicate = world.spec.object_pred;
    go.blocked_predicate = world.spec.blocked_pred;
    go.levels = world.levels;
    sr.grounding = perception::ground(sr.blocks, sr.sites, go);
  }
  // (a) the probabilistic planner on the calibrated atoms
  plan::Result pr = session.plan(sr.grounding.atoms, sr.grounding.groups);
  rec.plan_cpu_ms = pr.stats.cpu_ms;
  rec.out[0] = judge(pr, world, task);
  score_atoms(rec, sr.grounding, pr, scene.true_atoms, world);
  // (b) thresholded atoms, planned as certain
  plan::AtomsText crisp = threshold(sr.grounding);
  plan::Result cr = session.plan(crisp.atoms, crisp.groups);
  rec.out[1] = judge(cr, world, task);
  if (cr.best && !rec.out[1].success) {  // what the crisp plan took for certain that was not, and how likely perception said it was
    std::set<std::string> truth(scene.true_atoms.begin(), scene.true_atoms.end());
    for (const auto& [e, pred] : plan_events(cr.best->towers, atom_probabilities(sr.grounding), truth, world))
      if (!pred.y) rec.crisp_false_events.push_back({e, pred.p});
  }
  // (c) the oracle: the scene's true atoms
  std::vector<logic::WeightedAtom> truth;
  for (const auto& t : scene.true_atoms) truth.push_back({t, 1.0});
  rec.out[2] = judge(session.plan(truth), world, task);
}

// Scenes to run: each record with its level_index and scene set, and the knob it runs under.
struct Item {
  const std::string* knob;
  SceneRecord* rec;
};

// The items in parallel (st.jobs workers, each with its own planner session).
void run_items(const Setup& st, const std::vector<Item>& items) {
  std::atomic<size_t> next{0};
  auto worker = [&] {
    plan::Session session(st.program, st.po, st.rules_name);
    for (;;) {
      size_t w = next++;
      if (w >= items.size()) break;
      SceneRecord& rec = *items[w].rec;
      try {
        run_scene(st, *items[w].knob, session, rec);
      } catch (const std::exception& e) {
        rec.error = e.what();
      }
      st.tick();
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < std::min<unsigned>(st.jobs, unsigned(items.size())); ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
}

// Everything of `opts` that every scene shares, but perception (st.perc, set by the caller).
void init_setup(Setup& st, const World& world, const RobustnessOptions& opts) {
  st.levels = opts.levels;
  st.scenes = opts.scenes;
  st.spares = opts.spares;
  st.seed = opts.seed;
  st.mode = opts.mode;
  st.jobs = std::max(1u, opts.jobs);
  st.world = &world;
  st.rules_name = opts.rules_name;
  st.program = world.bk + "\n" + (opts.rules.empty() ? world.h_gt : opts.rules) + "\n" + world.objective + "\n";
  st.po.k = 0;
  st.po.heights = opts.heights;
  st.po.objective = world.spec.objective;
  { plan::Session check(st.program, st.po, st.rules_name); }  // the rules load: errors now, not per scene
  st.progress = &opts.progress;
}

// The population the attribute probabilities are calibrated for: tasks with spares hold
// look-alike distractors, plain tasks none (PerceiveOptions::population).
perception::Perceiver make_perceiver(const World& world, const RobustnessOptions& opts) {
  perception::PerceiveOptions popts;
  popts.population = opts.spares > 0 ? perception::Population::spares : perception::Population::plain;
  const std::string dir = !opts.data_dir.empty() ? opts.data_dir : !world.dir.empty() ? world.dir : strata::world::default_data_dir();
  return perception::Perceiver(dir, opts.calibration, popts);
}

// One knob over every level: the scenes in parallel, then the summaries and robustness.json.
RobustnessSweep run_sweep(const Setup& st, const std::string& knob, const RobustnessOptions& opts) {
  // Work items: (level, scene); the same scenes (task, layout, seed) at every level.
  std::vector<SceneRecord> records(st.levels.size() * size_t(st.scenes));
  std::vector<Item> items;
  for (size_t w = 0; w < records.size(); ++w) {
    records[w].level_index = int(w / size_t(st.scenes));
    records[w].scene = int(w % size_t(st.scenes));
    items.push_back({&knob, &records[w]});
  }
  run_items(st, items);
  return summarize_sweep(knob, std::move(records), opts);
}

}  // namespace

RobustnessSweep summarize_sweep(const std::string& knob, std::vector<SceneRecord> records,
                                const RobustnessOptions& opts) {
  const std::vector<double>& levels = opts.levels;
  const size_t scenes = size_t(std::max(0, opts.scenes));
  auto where = [&](size_t li, size_t sc) {
    return "knob " + knob + " level " + (li < levels.size() ? fmt(levels[li]) : "#" + std::to_string(li)) +
           " scene " + std::to_string(sc);
  };
  std::vector<int> seen(levels.size() * scenes, 0);
  for (const SceneRecord& r : records) {
    if (r.level_index < 0 || r.scene < 0 || size_t(r.level_index) >= levels.size() || size_t(r.scene) >= scenes)
      throw WorldError("knob " + knob + " level #" + std::to_string(r.level_index) + " scene " +
                       std::to_string(r.scene) + ": no such scene in the options");
    if (seen[size_t(r.level_index) * scenes + size_t(r.scene)]++)
      throw WorldError(where(size_t(r.level_index), size_t(r.scene)) + ": recorded twice");
  }
  for (size_t w = 0; w < seen.size(); ++w)
    if (!seen[w]) throw WorldError(where(w / scenes, w % scenes) + ": missing");
  std::sort(records.begin(), records.end(), [](const SceneRecord& x, const SceneRecord& y) {
    return std::pair(x.level_index, x.scene) < std::pair(y.level_index, y.scene);
  });
  RobustnessSweep sw;
  sw.knob = knob;
  sw.records = std::move(records);

  // Summaries per level and method, paired differences, calibration over all levels.
  json per_level = json::array();
  for (size_t li = 0; li < levels.size(); ++li) {
    std::vector<const SceneRecord*> rs;
    for (const auto& r : sw.records)
      if (size_t(r.level_index) == li) rs.push_back(&r);
    std::vector<MethodSummary> s;
    json methods = json::object();
    for (int m = 0; m < kRobustnessMethods; ++m) {
      s.push_back(summarise(rs, m));
      const MethodSummary& x = s.back();
      methods[robustness_method(m)] = {{"goal_satisfaction", x.rate}, {"ci95", {x.lo, x.hi}},
                              {"plans", x.plans},           {"mean_plan_probability", x.mean_probability},
                              {"ece", x.ece},               {"brier", x.brier},
                              {"log_loss", x.log_loss}};
    }
    // paired difference probabilistic - crisp over the same scenes
    double mean = 0, var = 0;
    for (const SceneRecord* r : rs) mean += double(r->out[0].success) - double(r->out[1].success);
    mean /= double(rs.size());
    for (const SceneRecord* r : rs) {
      double d = double(r->out[0].success) - double(r->out[1].success) - mean;
      var += d * d;
    }
    double se = rs.size() > 1 ? std::sqrt(var / double(rs.size() - 1) / double(rs.size())) : 0;
    json atoms = json::object();
    for (int k = 0; k < kAtomKinds; ++k) atoms[atom_kind(k)] = atom_report(rs, k);
    for (const SceneRecord* r : rs) {
      sw.errors += !r->error.empty();
      sw.py.emplace_back(r->out[0].has_plan ? r->out[0].probability : 0.0, r->out[0].success ? 1 : 0);
    }
    per_level.push_back({{"level", levels[li]},
                         {"scenes", rs.size()},
                         {"methods", methods},
                         {"paired_difference_probabilistic_minus_crisp",
                          {{"mean", mean}, {"ci95", {mean - 1.96 * se, mean + 1.96 * se}}}},
                         {"atoms", atoms}});
    sw.sums.push_back(std::move(s));
  }
  std::vector<double> ps;
  std::vector<int> ys;
  for (auto [p, y] : sw.py) ps.push_back(p), ys.push_back(y);
  std::vector<const SceneRecord*> all;
  for (const auto& r : sw.records) all.push_back(&r);
  json atoms = json::object();
  for (int k = 0; k < kAtomKinds; ++k) atoms[atom_kind(k)] = atom_report(all, k);
  sw.plan_ece = perception::ece_equal_mass(ps, ys, std::min<int>(10, int(ps.size())));
  sw.plan_brier = brier(ps, ys);
  sw.plan_log_loss = log_loss(ps, ys);
  json result = {{"noise", knob},
               {"levels", levels},
               {"scenes_per_level", opts.scenes},
               {"seed", opts.seed},
               {"spares", opts.spares},
               {"population", opts.spares > 0 ? "spares" : "plain"},
               {"rules", opts.rules_name},
               {"grounding", opts.mode},
               {"heights", opts.heights},
               {"methods", {"probabilistic: the most probable plan on the calibrated atoms",
                            "crisp: detections thresholded at 0.5, attributes at their most probable value",
                            "oracle: the scene's true atoms"}},
               {"per_level", per_level},
               {"probabilistic_plan_probability_ece", sw.plan_ece},
               {"probabilistic_plan_probability_brier", sw.plan_brier},
               {"probabilistic_plan_probability_log_loss", sw.plan_log_loss},
               {"atoms", atoms},
               {"scenes_failed", sw.errors}};
  sw.json = result.dump(2) + "\n";
  return sw;
}

const char* robustness_method(int m) { return kMethods[m]; }
const char* atom_kind(int k) { return kAtomKindNames[k]; }

void check_robustness_options(const RobustnessOptions& opts) {
  const auto& known = perception::noise_knobs();
  for (const std::string& k : opts.knobs) {
    size_t n = 0;
    for (size_t b = 0, e; b <= k.size(); b = e + 1) {
      e = k.find('+', b);
      if (e == std::string::npos) e = k.size();
      const std::string part = k.substr(b, e - b);
      if (part.empty()) throw WorldError("empty knob in '" + k + "'");
      ++n;
      if (std::find(known.begin(), known.end(), part) == known.end()) {
        std::string all;
        for (const auto& x : known) all += (all.empty() ? "" : ", ") + x;
        throw WorldError("unknown knob '" + part + "' in '" + k + "' (knobs: " + all + "; a mixture: K1+K2)");
      }
    }
    if (n == 0) throw WorldError("empty knob in '" + k + "'");
  }
  if (opts.knobs.empty()) throw WorldError("no noise knob given");
  if (opts.levels.empty()) throw WorldError("no noise level given");
  for (size_t i = 0; i < opts.levels.size(); ++i) {
    const double l = opts.levels[i];
    if (!(l >= 0 && l <= 3)) throw WorldError("noise level " + std::to_string(l) + " is outside [0, 3]");
    if (i > 0 && !(l > opts.levels[i - 1])) throw WorldError("noise levels must be ascending, without repeats");
  }
  if (opts.scenes <= 0) throw WorldError("the number of scenes must be positive");
  if (opts.spares < 0 || opts.spares > 4) throw WorldError("spares takes 0 to 4");
  if (opts.mode != "catalogue" && opts.mode != "perceived") throw WorldError("mode takes catalogue or perceived");
  if (opts.heights.empty()) throw WorldError("no tower heights");
  for (int h : opts.heights)
    if (h <= 0) throw WorldError("tower height " + std::to_string(h) + " is not positive");
}

RobustnessResult run_robustness(const World& world, const RobustnessOptions& opts,
                                const std::function<void(const RobustnessSweep&)>& sweep_done) {
  check_robustness_options(opts);
  Setup st;
  init_setup(st, world, opts);
  perception::Perceiver perc = make_perceiver(world, opts);
  st.perc = &perc;
  st.total = opts.knobs.size() * st.levels.size() * size_t(st.scenes);
  RobustnessResult res;
  for (const std::string& k : opts.knobs) {
    res.sweeps.push_back(run_sweep(st, k, opts));
    if (sweep_done) sweep_done(res.sweeps.back());
  }
  return res;
}

size_t robustness_cell_count(const RobustnessOptions& opts) { return opts.knobs.size() * opts.levels.size(); }

std::vector<RobustnessCell> run_robustness_cells(const World& world, const RobustnessOptions& opts,
                                                 const std::vector<size_t>& cells) {
  check_robustness_options(opts);
  const size_t n = robustness_cell_count(opts);
  std::vector<char> taken(n, 0);
  for (size_t c : cells) {
    if (c >= n)
      throw WorldError("cell " + std::to_string(c) + " does not exist (the options have " + std::to_string(n) + " cells)");
    if (taken[c]++) throw WorldError("cell " + std::to_string(c) + " is asked for twice");
  }
  std::vector<RobustnessCell> out(cells.size());
  std::vector<Item> items;
  for (size_t i = 0; i < cells.size(); ++i) {
    RobustnessCell& cell = out[i];
    cell.index = cells[i];
    cell.knob = cells[i] / opts.levels.size();
    cell.level = cells[i] % opts.levels.size();
    cell.records.resize(size_t(opts.scenes));
    for (int sc = 0; sc < opts.scenes; ++sc) {
      SceneRecord& r = cell.records[size_t(sc)];
      r.level_index = int(cell.level);
      r.scene = sc;
      items.push_back({&opts.knobs[cell.knob], &r});
    }
  }
  Setup st;
  init_setup(st, world, opts);
  perception::Perceiver perc = make_perceiver(world, opts);
  st.perc = &perc;
  st.total = items.size();
  run_items(st, items);
  return out;
}

std::vector<OutputFile> sweep_files(const RobustnessSweep& sw, const RobustnessOptions& st) {
  std::vector<OutputFile> out;
  out.push_back({"robustness.json", sw.json});
  std::string lines;
  for (const auto& r : sw.records) {
    json j = {{"level", st.levels[size_t(r.level_index)]}, {"scene", r.scene}, {"task", r.task}, {"detections", r.detections}};
    if (!r.error.empty()) j["error"] = r.error;
    json fe = json::array();
    for (const Assumption& e : r.false_events) fe.push_back({{"event", e.what}, {"p", e.p}});
    for (int m = 0; m < kRobustnessMethods; ++m) {
      const Outcome& o = r.out[m];
      j[kMethods[m]] = {{"success", o.success},
                        {"probability", o.probability},
                        {"plan", o.plan ? json::parse(plan::to_json(*o.plan)) : json(nullptr)}};
      if (!o.reason.empty()) j[kMethods[m]]["reason"] = o.reason;
    }
    if (!fe.empty()) j["probabilistic"]["false_assumptions"] = fe;
    json cf = json::array();
    for (const Assumption& e : r.crisp_false_events) cf.push_back({{"event", e.what}, {"perceived_p", e.p}});
    if (!cf.empty()) j["crisp"]["false_assumptions"] = cf;
    lines += j.dump() + "\n";
  }
  out.push_back({"scenes.jsonl", lines});
  {
    plot::Doc d(640, 420);
    success_panel(d, {70, 40, 420, 300, st.levels.front(), st.levels.back()},
                  "Goal satisfaction against " + sw.knob + " noise (95% intervals)", st.levels, sw.sums, true);
    out.push_back({"robustness.svg", d.str()});
  }
  {
    plot::Doc d(460, 440);
    reliability_panel(d, {70, 40, 340, 340, 0, 1}, sw.knob + ": plan probability (ECE " + fmt(sw.plan_ece) + ")", sw.py);
    out.push_back({"reliability.svg", d.str()});
  }
  return out;
}

std::string sweep_report(const RobustnessSweep& sw, const RobustnessOptions& st) {
  std::string o;
  appendf(o, "%-10s %-8s %-15s %-22s %-13s %-7s %s\n", "knob", "level", "method", "goal satisfaction", "mean P(plan)",
          "ECE", "Brier");
  for (size_t li = 0; li < st.levels.size(); ++li)
    for (int m = 0; m < kRobustnessMethods; ++m) {
      const MethodSummary& s = sw.sums[li][size_t(m)];
      appendf(o, "%-10s %-8s %-15s %5.1f%% [%5.1f, %5.1f]   %-13.3f %-7.3f %.3f\n", sw.knob.c_str(),
              fmt(st.levels[li]).c_str(), kMethods[m], 100 * s.rate, 100 * s.lo, 100 * s.hi, s.mean_probability, s.ece,
              s.brier);
    }
  appendf(o, "%s: probabilistic plan probability over all levels: ECE %.3f, Brier %.3f\n", sw.knob.c_str(), sw.plan_ece,
          sw.plan_brier);
  if (sw.errors) appendf(o, "%zu scenes could not be evaluated (see scenes.jsonl)\n", sw.errors);
  // The first scene where acting on the probabilities made the difference, and why.
  for (const SceneRecord& r : sw.records) {
    if (!r.out[0].success || r.out[1].success || r.crisp_false_events.empty()) continue;
    const Assumption& e = r.crisp_false_events.front();
    std::string towers;
    for (const Tower& t : r.out[0].plan->towers) {
      if (!towers.empty()) towers += "; ";
      towers.append(t.site).append(":");
      for (const std::string& b : t.blocks) towers.append(" ").append(b);
    }
    appendf(o, "%s level %s, scene %d: the crisp plan failed: it took %s as certain, which perception gave P = %.3f;\n"
               "  the probabilistic plan (P = %.3f) reached the goal: %s\n",
            sw.knob.c_str(), fmt(st.levels[size_t(r.level_index)]).c_str(), r.scene, e.what.c_str(), e.p,
            r.out[0].probability, towers.c_str());
    break;
  }
  return o;
}

namespace {
// The plan probability's (P, success) pairs pooled over every sweep.
void pooled(const RobustnessResult& res, std::vector<double>& ps, std::vector<int>& ys,
            std::vector<std::pair<double, int>>* all_py = nullptr) {
  for (const RobustnessSweep& sw : res.sweeps)
    for (auto [p, y] : sw.py) {
      ps.push_back(p), ys.push_back(y);
      if (all_py) all_py->emplace_back(p, y);
    }
}
}  // namespace

std::vector<OutputFile> summary_files(const RobustnessResult& res, const RobustnessOptions& st) {
  // The summary over knobs: one table (summary.json, summary.tsv), one plot of every knob, and
  // the plan probability's calibration pooled over all sweeps.
  const std::vector<RobustnessSweep>& sweeps = res.sweeps;
  std::vector<double> ps;
  std::vector<int> ys;
  std::vector<std::pair<double, int>> all_py;
  pooled(res, ps, ys, &all_py);
  json table = json::array();
  std::string tsv = "knob\tlevel\tmethod\tscenes\tgoal_satisfaction\tci95_lo\tci95_hi\tmean_plan_probability\tece\tbrier\tlog_loss\n";
  for (const RobustnessSweep& sw : sweeps) {
    for (size_t li = 0; li < st.levels.size(); ++li)
      for (int m = 0; m < kRobustnessMethods; ++m) {
        const MethodSummary& s = sw.sums[li][size_t(m)];
        table.push_back({{"knob", sw.knob}, {"level", st.levels[li]}, {"method", kMethods[m]}, {"goal_satisfaction", s.rate},
                         {"ci95", {s.lo, s.hi}}, {"mean_plan_probability", s.mean_probability}, {"ece", s.ece},
                         {"brier", s.brier}, {"log_loss", s.log_loss}});
        tsv += sw.knob + "\t" + fmt(st.levels[li]) + "\t" + kMethods[m] + "\t" + std::to_string(st.scenes) + "\t" +
               fmt(s.rate) + "\t" + fmt(s.lo) + "\t" + fmt(s.hi) + "\t" + fmt(s.mean_probability) + "\t" + fmt(s.ece) +
               "\t" + fmt(s.brier) + "\t" + fmt(s.log_loss) + "\n";
      }
  }
  json per_knob = json::object();
  for (const RobustnessSweep& sw : sweeps)
    per_knob[sw.knob] = {{"ece", sw.plan_ece}, {"brier", sw.plan_brier}, {"log_loss", sw.plan_log_loss}};
  const double pooled_ece = perception::ece_equal_mass(ps, ys, std::min<int>(10, int(ps.size())));
  std::vector<std::string> knobs;
  for (const RobustnessSweep& sw : sweeps) knobs.push_back(sw.knob);
  json summary = {{"knobs", knobs},
                  {"levels", st.levels},
                  {"scenes_per_level", st.scenes},
                  {"seed", st.seed},
                  {"spares", st.spares},
                  {"rules", st.rules_name},
                  {"grounding", st.mode},
                  {"table", table},
                  {"probabilistic_plan_probability", {{"pooled", {{"ece", pooled_ece}, {"brier", brier(ps, ys)},
                                                                  {"log_loss", log_loss(ps, ys)}}},
                                                      {"per_knob", per_knob}}}};
  std::vector<OutputFile> out;
  out.push_back({"summary.json", summary.dump(2) + "\n"});
  out.push_back({"summary.tsv", tsv});
  {
    const int cols = std::min<int>(3, int(sweeps.size())), rows = (int(sweeps.size()) + cols - 1) / cols;
    const double cw = 330, rh = 290;
    plot::Doc d(int(cols * cw + 130), int(rows * rh + 40));
    for (size_t i = 0; i < sweeps.size(); ++i) {
      const double x = 70 + double(i % size_t(cols)) * cw, y = 50 + double(i / size_t(cols)) * rh;
      success_panel(d, {x, y, cw - 100, rh - 100, st.levels.front(), st.levels.back()}, sweeps[i].knob, st.levels,
                    sweeps[i].sums, i + 1 == size_t(cols) || sweeps.size() == 1);
    }
    out.push_back({"robustness.svg", d.str()});
  }
  {
    plot::Doc d(460, 440);
    reliability_panel(d, {70, 40, 340, 340, 0, 1}, "all knobs: plan probability (ECE " + fmt(pooled_ece) + ")", all_py);
    out.push_back({"reliability.svg", d.str()});
  }
  return out;
}

std::string summary_report(const RobustnessResult& res) {
  std::vector<double> ps;
  std::vector<int> ys;
  pooled(res, ps, ys);
  const double pooled_ece = perception::ece_equal_mass(ps, ys, std::min<int>(10, int(ps.size())));
  std::string o;
  appendf(o, "pooled over %zu knobs: probabilistic plan probability ECE %.3f, Brier %.3f\n", res.sweeps.size(),
          pooled_ece, brier(ps, ys));
  return o;
}

// Records as JSON: every field, doubles in nlohmann's shortest form that reads back to the same
// bits (non-finite ones, which JSON has no numbers for, as the strings "nan", "inf", "-inf").
namespace {

json exact(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return v;
}

[[noreturn]] void bad_record(const std::string& what) { throw WorldError("scene record: " + what); }

const json& field(const json& j, const char* name) {
  if (!j.is_object()) bad_record(std::string("expected an object holding \"") + name + "\"");
  auto it = j.find(name);
  if (it == j.end()) bad_record(std::string("no field \"") + name + "\"");
  return *it;
}

double get_double(const json& j, const char* name) {
  const json& v = field(j, name);
  if (v.is_number()) return v.get<double>();
  if (v.is_string()) {
    const std::string t = v.get<std::string>();
    if (t == "nan") return std::nan("");
    if (t == "inf") return HUGE_VAL;
    if (t == "-inf") return -HUGE_VAL;
  }
  bad_record(std::string("field \"") + name + "\" is not a number");
}

std::string get_string(const json& j, const char* name) {
  const json& v = field(j, name);
  if (!v.is_string()) bad_record(std::string("field \"") + name + "\" is not a string");
  return v.get<std::string>();
}

bool get_bool(const json& j, const char* name) {
  const json& v = field(j, name);
  if (!v.is_boolean()) bad_record(std::string("field \"") + name + "\" is not true or false");
  return v.get<bool>();
}

int get_int(const json& j, const char* name) {
  const json& v = field(j, name);
  if (!v.is_number_integer()) bad_record(std::string("field \"") + name + "\" is not an integer");
  return v.get<int>();
}

const json& get_array(const json& j, const char* name) {
  const json& v = field(j, name);
  if (!v.is_array()) bad_record(std::string("field \"") + name + "\" is not an array");
  return v;
}

json plan_json(const world::Plan& p) {
  json towers = json::array(), actions = json::array(), expl = json::array();
  for (const Tower& t : p.towers) towers.push_back({{"site", t.site}, {"blocks", t.blocks}});
  for (const Action& a : p.actions)
    actions.push_back({{"pick", a.kind == Action::Kind::pick}, {"block", a.block}, {"site", a.site}, {"level", a.level}});
  for (const world::Influence& x : p.explanation)
    expl.push_back({{"atom", x.atom}, {"p", exact(x.p)}, {"p_goal_if_true", exact(x.p_goal_if_true)},
                    {"p_goal_if_false", exact(x.p_goal_if_false)}, {"gain", exact(x.gain)}, {"if_true", x.if_true}});
  return {{"probability", exact(p.probability)}, {"towers", towers}, {"actions", actions}, {"explanation", expl}};
}

world::Plan plan_from(const json& j) {
  world::Plan p;
  p.probability = get_double(j, "probability");
  for (const json& t : get_array(j, "towers")) {
    Tower tw;
    tw.site = get_string(t, "site");
    for (const json& b : get_array(t, "blocks")) {
      if (!b.is_string()) bad_record("a tower's block is not a string");
      tw.blocks.push_back(b.get<std::string>());
    }
    p.towers.push_back(std::move(tw));
  }
  for (const json& a : get_array(j, "actions")) {
    Action act;
    act.kind = get_bool(a, "pick") ? Action::Kind::pick : Action::Kind::place;
    act.block = get_string(a, "block");
    act.site = get_string(a, "site");
    act.level = get_string(a, "level");
    p.actions.push_back(std::move(act));
  }
  for (const json& x : get_array(j, "explanation")) {
    world::Influence in;
    in.atom = get_string(x, "atom");
    in.p = get_double(x, "p");
    in.p_goal_if_true = get_double(x, "p_goal_if_true");
    in.p_goal_if_false = get_double(x, "p_goal_if_false");
    in.gain = get_double(x, "gain");
    in.if_true = get_bool(x, "if_true");
    p.explanation.push_back(std::move(in));
  }
  return p;
}

json assumptions_json(const std::vector<Assumption>& v) {
  json a = json::array();
  for (const Assumption& x : v) a.push_back({{"what", x.what}, {"p", exact(x.p)}});
  return a;
}

std::vector<Assumption> assumptions_from(const json& j, const char* name) {
  std::vector<Assumption> v;
  for (const json& x : get_array(j, name)) v.push_back({get_string(x, "what"), get_double(x, "p")});
  return v;
}

}  // namespace

std::string scene_record_json(const SceneRecord& r) {
  json out = json::array();
  for (int m = 0; m < kRobustnessMethods; ++m) {
    const Outcome& o = r.out[m];
    out.push_back({{"has_plan", o.has_plan}, {"success", o.success}, {"probability", exact(o.probability)},
                   {"plan", o.plan ? plan_json(*o.plan) : json(nullptr)}, {"reason", o.reason}});
  }
  json atoms = json::object();
  for (int k = 0; k < kAtomKinds; ++k) {
    json a = json::array();
    for (const Prediction& x : r.atoms[k]) a.push_back({exact(x.p), x.y});
    atoms[atom_kind(k)] = a;
  }
  json j = {{"level_index", r.level_index},
            {"scene", r.scene},
            {"task", r.task},
            {"detections", r.detections},
            {"out", out},
            {"atoms", atoms},
            {"false_events", assumptions_json(r.false_events)},
            {"crisp_false_events", assumptions_json(r.crisp_false_events)},
            {"plan_cpu_ms", exact(r.plan_cpu_ms)},
            {"error", r.error}};
  return j.dump();
}

SceneRecord scene_record_from_json(const std::string& text) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    bad_record(std::string("not JSON: ") + e.what());
  }
  SceneRecord r;
  r.level_index = get_int(j, "level_index");
  r.scene = get_int(j, "scene");
  r.task = get_string(j, "task");
  r.detections = get_int(j, "detections");
  const json& out = get_array(j, "out");
  if (out.size() != size_t(kRobustnessMethods)) bad_record("field \"out\" does not hold one outcome per method");
  for (int m = 0; m < kRobustnessMethods; ++m) {
    const json& o = out[size_t(m)];
    Outcome& x = r.out[m];
    x.has_plan = get_bool(o, "has_plan");
    x.success = get_bool(o, "success");
    x.probability = get_double(o, "probability");
    if (!field(o, "plan").is_null()) x.plan = plan_from(field(o, "plan"));
    x.reason = get_string(o, "reason");
  }
  const json& atoms = field(j, "atoms");
  for (int k = 0; k < kAtomKinds; ++k)
    for (const json& a : get_array(atoms, atom_kind(k))) {
      if (!a.is_array() || a.size() != 2 || !a[1].is_number_integer()) bad_record("an atom is not [p, truth]");
      json p = {{"p", a[0]}};
      r.atoms[k].push_back({get_double(p, "p"), a[1].get<int>()});
    }
  r.false_events = assumptions_from(j, "false_events");
  r.crisp_false_events = assumptions_from(j, "crisp_false_events");
  r.plan_cpu_ms = get_double(j, "plan_cpu_ms");
  r.error = get_string(j, "error");
  return r;
}

}  // namespace strata::domain
