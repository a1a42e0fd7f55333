// strata robustness: how well plans hold up as perception gets worse. For each noise level,
// rendered test scenes of the block world are perceived and planned by three methods on the
// same (paired) scenes — the probabilistic planner on the calibrated atoms, a crisp baseline
// that thresholds detections at 0.5 and takes each attribute's most probable value, and an
// oracle with the scene's true atoms — and each plan is executed in the simulator and judged
// in the true world with H_GT. Per level it reports success with intervals, the plan
// probability's calibration (ECE, Brier, log loss), the paired difference probabilistic - crisp,
// and the calibration of the atoms themselves (per kind of atom, and of the events a plan
// assumes, with their dependence within a scene); --knobs runs several knobs in one call.
#if defined(STRATA_HAVE_plan) && defined(STRATA_HAVE_perception) && defined(STRATA_HAVE_domain)
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "cli.hpp"
#include "output.hpp"
#include "strata/domain/planner.hpp"
#include "strata/domain/world.hpp"
#include "strata/perception/calibrate.hpp"
#include "strata/perception/perception.hpp"
#include "strata/perception/render.hpp"
#include "strata/plan/plan.hpp"
#include "strata/prob/problog.hpp"
#include "svg.hpp"

namespace strata::cli {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

const char* const kMethods[] = {"probabilistic", "crisp", "oracle"};
constexpr int kNumMethods = 3;
// The kinds of atoms whose calibration is reported: detections (block/1), the top label of each
// attribute of a truly present block, obstacle markers (blocked/1), and the events a
// probabilistic plan assumes (each used block real and of the material its level needs, each
// used site free).
const char* const kAtomKinds[] = {"block", "color", "material", "shape", "blocked", "plan_events"};
constexpr int kNumAtomKinds = 6;

struct Outcome {
  bool has_plan = false;
  bool success = false;
  double probability = 0;  // the planner's probability that the plan reaches the goal
  json plan;               // towers and actions, or null
  std::string reason;
};

struct Pred {
  double p;
  int y;
};
struct Event {
  std::string what;  // "block(b7)&material(b7,stone)" or "\\+blocked(s21)"
  double p;
};

struct SceneRecord {
  int level_index = 0, scene = 0;
  std::string task;
  int detections = 0;
  Outcome out[kNumMethods];
  std::vector<Pred> atoms[kNumAtomKinds];  // the probabilistic method's atoms with their truth
  std::vector<Event> false_events;         // the probabilistic plan's assumptions that are false
  std::vector<Event> crisp_false_events;   // the crisp plan's, with their perceived probabilities
  double plan_cpu_ms = 0;                  // the probabilistic planner's CPU time (not written to files)
  std::string error;  // a scene that could not be evaluated (counted as failures of every method)
};

std::vector<double> parse_levels(const std::string& s) {
  std::vector<double> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != 0 || !(v >= 0 && v <= 3)) throw UsageError("--levels takes levels in [0,3], e.g. 0,1,2,3");
    out.push_back(v);
  }
  if (out.empty()) throw UsageError("--levels takes levels in [0,3], e.g. 0,1,2,3");
  return out;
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

Outcome judge(const plan::Result& r, const domain::World& world, const domain::Task& task) {
  Outcome o;
  if (!r.best) {
    o.reason = r.reason.empty() ? "no plan" : r.reason;
    o.plan = nullptr;
    return o;
  }
  o.has_plan = true;
  o.probability = r.best->probability;
  o.plan = json::parse(plan::to_json(*r.best));
  domain::Simulator sim(world, task);
  domain::Execution ex = sim.execute(r.best->actions);  // the planner's actions are the domain's (world::Action)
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
std::vector<std::pair<std::string, Pred>> plan_events(const std::vector<plan::Tower>& towers,
                                                      const std::map<std::string, double>& p,
                                                      const std::set<std::string>& truth, const domain::World& world) {
  std::vector<std::pair<std::string, Pred>> out;
  const auto& mats = world.catalogue.materials;
  for (const plan::Tower& t : towers) {
    auto it = p.find("blocked(" + t.site + ")");
    out.push_back({"\\+blocked(" + t.site + ")",
                   {it == p.end() ? 1.0 : 1 - it->second, int(!truth.count("blocked(" + t.site + ")"))}});
    for (size_t k = 0; k < t.blocks.size() && k < mats.size(); ++k) {
      const std::string& b = t.blocks[k];
      const std::string blk = "block(" + b + ")", mat = "material(" + b + "," + mats[k] + ")";
      auto pb = p.find(blk), pm = p.find(mat);
      // absent from the atoms: not perceived at all
      double pe = (pb == p.end() ? 0.0 : pb->second) * (pm == p.end() ? 0.0 : pm->second);
      out.push_back({blk + "&" + mat, {pe, int(truth.count(blk) && truth.count(mat))}});
    }
  }
  return out;
}

// The probabilistic method's atoms against the scene's truth (see kAtomKinds). The material a
// tower position needs is the catalogue's material of that level (stone z1, brick z2, glass z3,
// wood z4: the block world's H_GT).
void score_atoms(SceneRecord& rec, const perception::Grounding& g, const plan::Result& r,
                 const std::vector<std::string>& true_atoms, const domain::World& world) {
  std::set<std::string> truth(true_atoms.begin(), true_atoms.end());
  for (const auto& a : g.atoms) {
    const std::string f = functor(a.atom);
    if (f == "block") rec.atoms[0].push_back({a.p, int(truth.count(a.atom))});
    if (f == "blocked") rec.atoms[4].push_back({a.p, int(truth.count(a.atom))});
  }
  for (const auto& grp : g.groups) {
    if (grp.atoms.empty()) continue;
    const std::string f = functor(grp.atoms[0].atom);
    int kind = f == "color" ? 1 : f == "material" ? 2 : f == "shape" ? 3 : -1;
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

struct MethodSummary {
  double rate = 0, lo = 0, hi = 1, mean_probability = 0, ece = 0, brier = 0, log_loss = 0;
  size_t successes = 0, plans = 0;
};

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
    for (const Pred& a : r->atoms[kind]) {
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
void success_panel(svg::Doc& d, const svg::Panel& pan, const std::string& title, const std::vector<double>& levels,
                   const std::vector<std::vector<MethodSummary>>& sum, bool legend) {
  d.text(pan.x0 + pan.pw / 2, pan.y0 - 10, title, "middle", 13);
  d.axes(pan, levels, "level", "goal satisfaction", true);
  for (int m = 0; m < kNumMethods; ++m) {
    double dx = (m - 1) * 4.0;  // side by side, so the intervals do not hide each other
    std::vector<std::pair<double, double>> pts;
    for (size_t i = 0; i < levels.size(); ++i) pts.emplace_back(pan.X(levels[i]) + dx, pan.Y(sum[i][size_t(m)].rate));
    d.polyline(pts, svg::colour(m));
    for (size_t i = 0; i < levels.size(); ++i) {
      d.line(pts[i].first, pan.Y(sum[i][size_t(m)].lo), pts[i].first, pan.Y(sum[i][size_t(m)].hi), svg::colour(m));
      d.circle(pts[i].first, pts[i].second, 3, svg::colour(m));
    }
    if (legend) d.text(pan.x0 + pan.pw + 12, pan.y0 + 16 + 18 * m, kMethods[m], "start", 12, svg::colour(m));
  }
}

// Reliability of predicted probabilities: observed frequency against mean prediction per
// equal-mass bin, in `panel`.
void reliability_panel(svg::Doc& d, const svg::Panel& pan, const std::string& title,
                       std::vector<std::pair<double, int>> py) {
  std::sort(py.begin(), py.end());
  d.text(pan.x0 + pan.pw / 2, pan.y0 - 10, title, "middle", 13);
  d.axes(pan, {0, 0.25, 0.5, 0.75, 1}, "predicted plan probability", "observed goal satisfaction", false);
  d.line(pan.X(0), pan.Y(0), pan.X(1), pan.Y(1), "#999", " stroke-dasharray=\"4,3\"");
  int bins = std::min<int>(10, int(py.size()));
  for (int b = 0; b < bins; ++b) {
    size_t s = py.size() * size_t(b) / size_t(bins), e = py.size() * size_t(b + 1) / size_t(bins);
    if (e <= s) continue;
    double mp = 0, my = 0;
    for (size_t i = s; i < e; ++i) mp += py[i].first, my += py[i].second;
    mp /= double(e - s), my /= double(e - s);
    d.circle(pan.X(mp), pan.Y(my), 5, svg::colour(0));
  }
}

std::string fmt(double v) { return svg::num(v); }

// An output file replaced whole (output.hpp: a temporary file beside it, fsync'ed and renamed;
// any failure is an error and leaves the old file as it was).
void write_file(const fs::path& p, const std::string& text) { write_file_atomic(p.string(), text); }

// Everything fixed for one call: the rules, the options, perception, the paired scenes.
struct Setup {
  std::vector<double> levels;
  int scenes = 20, spares = 0;
  uint64_t seed = 1;
  std::string mode = "catalogue", program, rules_name;
  plan::PlanOptions po;
  unsigned jobs = 1;
  const domain::World* world = nullptr;
  const perception::Perceiver* perc = nullptr;
};

// The result of one knob's sweep: records and summaries, robustness.json's object.
struct Sweep {
  std::string knob;
  std::vector<SceneRecord> records;
  std::vector<std::vector<MethodSummary>> sums;  // [level][method]
  std::vector<std::pair<double, int>> py;        // the probabilistic plans' (P, success), all levels
  json result;
  size_t errors = 0;
};

class Progress {
 public:
  explicit Progress(size_t total) : total_(total), tty_(isatty(2)) {}
  void tick() {
    std::lock_guard<std::mutex> lk(mu_);
    size_t d = ++done_;
    if (tty_) {
      int width = 30, filled = int(double(d) / double(total_) * width);
      std::fprintf(stderr, "\r[%s%s] %zu/%zu scenes", std::string(size_t(filled), '#').c_str(),
                   std::string(size_t(width - filled), ' ').c_str(), d, total_);
      if (d == total_) std::fprintf(stderr, "\n");
    } else if (d == total_ || d % std::max<size_t>(1, total_ / 10) == 0) {
      std::fprintf(stderr, "strata robustness: %zu/%zu scenes\n", d, total_);
    }
  }

 private:
  size_t total_, done_ = 0;
  bool tty_;
  std::mutex mu_;
};

void run_scene(const Setup& st, const std::string& knob, plan::Session& session, SceneRecord& rec) {
  const domain::World& world = *st.world;
  const perception::Perceiver& perc = *st.perc;
  domain::Repetition rep = domain::generate_repetition(world.catalogue, st.seed, rec.scene, st.spares);
  const domain::Task& task = rep.test;
  rec.task = task.name;
  perception::SceneSpec spec;
  spec.kind = perception::SceneKind::workspace;
  spec.task = task;
  perception::set_noise(spec.noise, knob, st.levels[size_t(rec.level_index)]);
  uint64_t scene_seed = domain::derive_seed(st.seed, 0x5ce9e, uint64_t(rec.scene));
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

Sweep run_sweep(const Setup& st, const std::string& knob, Progress& progress) {
  Sweep sw;
  sw.knob = knob;
  const std::vector<double>& levels = st.levels;
  // Work items: (level, scene); the same scenes (task, layout, seed) at every level.
  size_t total = levels.size() * size_t(st.scenes);
  sw.records.resize(total);
  std::atomic<size_t> next{0};
  auto worker = [&] {
    plan::Session session(st.program, st.po, st.rules_name);
    for (;;) {
      size_t w = next++;
      if (w >= total) break;
      SceneRecord& rec = sw.records[w];
      rec.level_index = int(w / size_t(st.scenes));
      rec.scene = int(w % size_t(st.scenes));
      try {
        run_scene(st, knob, session, rec);
      } catch (const std::exception& e) {
        rec.error = e.what();
      }
      progress.tick();
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < std::min<unsigned>(st.jobs, unsigned(total)); ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();

  // Summaries per level and method, paired differences, calibration over all levels.
  json per_level = json::array();
  for (size_t li = 0; li < levels.size(); ++li) {
    std::vector<const SceneRecord*> rs;
    for (const auto& r : sw.records)
      if (size_t(r.level_index) == li) rs.push_back(&r);
    std::vector<MethodSummary> s;
    json methods = json::object();
    for (int m = 0; m < kNumMethods; ++m) {
      s.push_back(summarise(rs, m));
      const MethodSummary& x = s.back();
      methods[kMethods[m]] = {{"goal_satisfaction", x.rate}, {"ci95", {x.lo, x.hi}},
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
    for (int k = 0; k < kNumAtomKinds; ++k) atoms[kAtomKinds[k]] = atom_report(rs, k);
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
  for (int k = 0; k < kNumAtomKinds; ++k) atoms[kAtomKinds[k]] = atom_report(all, k);
  sw.result = {{"noise", knob},
               {"levels", levels},
               {"scenes_per_level", st.scenes},
               {"seed", st.seed},
               {"spares", st.spares},
               {"population", st.spares > 0 ? "spares" : "plain"},
               {"rules", st.rules_name},
               {"grounding", st.mode},
               {"heights", st.po.heights},
               {"methods", {"probabilistic: the most probable plan on the calibrated atoms",
                            "crisp: detections thresholded at 0.5, attributes at their most probable value",
                            "oracle: the scene's true atoms"}},
               {"per_level", per_level},
               {"probabilistic_plan_probability_ece", perception::ece_equal_mass(ps, ys, std::min<int>(10, int(ps.size())))},
               {"probabilistic_plan_probability_brier", brier(ps, ys)},
               {"probabilistic_plan_probability_log_loss", log_loss(ps, ys)},
               {"atoms", atoms},
               {"scenes_failed", sw.errors}};
  return sw;
}

// robustness.json, scenes.jsonl, robustness.svg and reliability.svg of one sweep in `dir`.
void write_sweep(const Sweep& sw, const Setup& st, const fs::path& dir) {
  write_file(dir / "robustness.json", sw.result.dump(2) + "\n");
  std::string lines;
  for (const auto& r : sw.records) {
    json j = {{"level", st.levels[size_t(r.level_index)]}, {"scene", r.scene}, {"task", r.task}, {"detections", r.detections}};
    if (!r.error.empty()) j["error"] = r.error;
    json fe = json::array();
    for (const Event& e : r.false_events) fe.push_back({{"event", e.what}, {"p", e.p}});
    for (int m = 0; m < kNumMethods; ++m) {
      const Outcome& o = r.out[m];
      j[kMethods[m]] = {{"success", o.success}, {"probability", o.probability}, {"plan", o.plan}};
      if (!o.reason.empty()) j[kMethods[m]]["reason"] = o.reason;
    }
    if (!fe.empty()) j["probabilistic"]["false_assumptions"] = fe;
    json cf = json::array();
    for (const Event& e : r.crisp_false_events) cf.push_back({{"event", e.what}, {"perceived_p", e.p}});
    if (!cf.empty()) j["crisp"]["false_assumptions"] = cf;
    lines += j.dump() + "\n";
  }
  write_file(dir / "scenes.jsonl", lines);
  {
    svg::Doc d(640, 420);
    success_panel(d, {70, 40, 420, 300, st.levels.front(), st.levels.back()},
                  "Goal satisfaction against " + sw.knob + " noise (95% intervals)", st.levels, sw.sums, true);
    write_file(dir / "robustness.svg", d.str());
  }
  {
    svg::Doc d(460, 440);
    reliability_panel(d, {70, 40, 340, 340, 0, 1},
                      sw.knob + ": plan probability (ECE " + fmt(sw.result["probabilistic_plan_probability_ece"]) + ")",
                      sw.py);
    write_file(dir / "reliability.svg", d.str());
  }
}

void print_sweep(const Sweep& sw, const Setup& st) {
  std::printf("%-10s %-8s %-15s %-22s %-13s %-7s %s\n", "knob", "level", "method", "goal satisfaction", "mean P(plan)",
              "ECE", "Brier");
  for (size_t li = 0; li < st.levels.size(); ++li)
    for (int m = 0; m < kNumMethods; ++m) {
      const MethodSummary& s = sw.sums[li][size_t(m)];
      std::printf("%-10s %-8s %-15s %5.1f%% [%5.1f, %5.1f]   %-13.3f %-7.3f %.3f\n", sw.knob.c_str(),
                  fmt(st.levels[li]).c_str(), kMethods[m], 100 * s.rate, 100 * s.lo, 100 * s.hi, s.mean_probability,
                  s.ece, s.brier);
    }
  std::printf("%s: probabilistic plan probability over all levels: ECE %.3f, Brier %.3f\n", sw.knob.c_str(),
              double(sw.result["probabilistic_plan_probability_ece"]),
              double(sw.result["probabilistic_plan_probability_brier"]));
  if (sw.errors) std::printf("%zu scenes could not be evaluated (see scenes.jsonl)\n", sw.errors);
  // The first scene where acting on the probabilities made the difference, and why.
  for (const SceneRecord& r : sw.records) {
    if (!r.out[0].success || r.out[1].success || r.crisp_false_events.empty()) continue;
    const Event& e = r.crisp_false_events.front();
    std::string towers;
    for (const auto& t : r.out[0].plan.at("towers")) {
      if (!towers.empty()) towers += "; ";
      towers.append(t.at("site").get<std::string>()).append(":");
      for (const auto& b : t.at("blocks")) towers.append(" ").append(b.get<std::string>());
    }
    std::printf("%s level %s, scene %d: the crisp plan failed: it took %s as certain, which perception gave P = %.3f;\n"
                "  the probabilistic plan (P = %.3f) reached the goal: %s\n",
                sw.knob.c_str(), fmt(st.levels[size_t(r.level_index)]).c_str(), r.scene, e.what.c_str(), e.p,
                r.out[0].probability, towers.c_str());
    break;
  }
}

}  // namespace

int cmd_robustness(const std::vector<std::string>& argv) {
  Args a(argv, {});
  a.check_known({"noise", "knobs", "levels", "scenes", "seed", "out", "rules", "calibration", "data", "j", "heights",
                 "mode", "spares"});
  if (!a.positional().empty()) throw UsageError("unexpected argument " + a.positional()[0]);
  auto out_dir = a.get("out");
  if ((!a.has("noise") && !a.has("knobs")) || !out_dir)
    throw UsageError("--noise KNOB (or --knobs K1,K2,...|all) and --out DIR are required");
  if (a.has("noise") && a.has("knobs")) throw UsageError("give --noise KNOB or --knobs K1,K2,..., not both");
  const auto& known = perception::noise_knobs();
  std::vector<std::string> knobs;
  if (auto k = a.get("noise")) {
    knobs.push_back(*k);
  } else {
    std::string list = *a.get("knobs");
    if (list == "all") {
      knobs = known;
    } else {
      std::stringstream ss(list);
      std::string item;
      while (std::getline(ss, item, ','))
        if (std::find(knobs.begin(), knobs.end(), item) == knobs.end()) knobs.push_back(item);
    }
  }
  // A knob is one of noise_knobs() or a mixture K1+K2+... whose knobs all take the level.
  for (const std::string& k : knobs) {
    std::stringstream parts(k);
    std::string part;
    size_t n = 0;
    while (std::getline(parts, part, '+')) {
      ++n;
      if (std::find(known.begin(), known.end(), part) == known.end()) {
        std::string all;
        for (const auto& x : known) all += (all.empty() ? "" : ", ") + x;
        throw UsageError("unknown knob '" + part + "' in '" + k + "' (knobs: " + all + "; a mixture: K1+K2)");
      }
    }
    if (n == 0 || k.back() == '+') throw UsageError("empty knob in '" + k + "'");
  }
  if (knobs.empty()) throw UsageError("--knobs names no knob");
  Setup st;
  st.levels = parse_levels(a.get_or("levels", "0,1,2,3"));
  std::sort(st.levels.begin(), st.levels.end());
  st.scenes = int(a.get_u64("scenes", 20));
  if (st.scenes <= 0) throw UsageError("--scenes must be positive");
  uint64_t spares = a.get_u64("spares", 0);
  if (spares > 4) throw UsageError("--spares takes 0 to 4");
  st.spares = int(spares);
  st.seed = a.get_u64("seed", 1);
  // catalogue: identity (and so the attributes) from the tag, the uncertainty is the detection's;
  // perceived: attributes read from the image as well
  st.mode = a.get_or("mode", "catalogue");
  if (st.mode != "catalogue" && st.mode != "perceived") throw UsageError("--mode takes catalogue or perceived");
  unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  st.jobs = unsigned(std::max<uint64_t>(1, a.get_u64("j", hw)));

  const domain::World& world = domain::embedded_world();
  st.world = &world;
  st.rules_name = "H_GT (datasets/block_assembly/h_gt.pl)";
  std::string rules = world.h_gt;
  if (auto r = a.get("rules")) {
    rules = read_text(*r);
    st.rules_name = *r;
  }
  st.program = world.bk + "\n" + rules + "\n" + world.objective + "\n";
  st.po.k = 0;
  if (auto h = a.get("heights")) {
    st.po.heights.clear();
    std::stringstream ss(*h);
    std::string item;
    while (std::getline(ss, item, ',')) st.po.heights.push_back(std::atoi(item.c_str()));
  }
  { plan::Session check(st.program, st.po, st.rules_name); }  // the rules load: errors now, not per scene
  // The population the attribute probabilities are calibrated for: tasks with spares hold
  // look-alike distractors, plain tasks none (PerceiveOptions::population).
  perception::PerceiveOptions popts;
  popts.population = st.spares > 0 ? perception::Population::spares : perception::Population::plain;
  perception::Perceiver perc(a.get_or("data", world::default_data_dir()), a.get_or("calibration", ""), popts);
  st.perc = &perc;

  std::error_code ec;
  fs::create_directories(*out_dir, ec);
  if (ec) throw std::runtime_error(*out_dir + ": cannot create: " + ec.message());
  const fs::path dir(*out_dir);
  const bool several = a.has("knobs");
  Progress progress(knobs.size() * st.levels.size() * size_t(st.scenes));
  std::vector<Sweep> sweeps;
  for (const std::string& k : knobs) {
    sweeps.push_back(run_sweep(st, k, progress));
    fs::path d = several ? dir / k : dir;
    fs::create_directories(d, ec);
    if (ec) throw std::runtime_error(d.string() + ": cannot create: " + ec.message());
    write_sweep(sweeps.back(), st, d);
  }
  for (const Sweep& sw : sweeps) print_sweep(sw, st);
  {  // timing goes to stderr only: the files are the same for any -j and machine
    std::vector<double> ms;
    for (const Sweep& sw : sweeps)
      for (const SceneRecord& r : sw.records)
        if (r.error.empty()) ms.push_back(r.plan_cpu_ms);
    if (!ms.empty()) {
      std::sort(ms.begin(), ms.end());
      std::fprintf(stderr, "strata robustness: probabilistic planning %.1f ms CPU per scene (median of %zu; max %.1f)\n",
                   ms[ms.size() / 2], ms.size(), ms.back());
    }
  }
  if (!several) {
    std::printf("wrote robustness.json, scenes.jsonl, robustness.svg, reliability.svg in %s\n", out_dir->c_str());
    return 0;
  }
  // The summary over knobs: one table (summary.json, summary.tsv), one plot of every knob, and
  // the plan probability's calibration pooled over all sweeps.
  std::vector<double> ps;
  std::vector<int> ys;
  std::vector<std::pair<double, int>> all_py;
  json table = json::array();
  std::string tsv = "knob\tlevel\tmethod\tscenes\tgoal_satisfaction\tci95_lo\tci95_hi\tmean_plan_probability\tece\tbrier\tlog_loss\n";
  for (const Sweep& sw : sweeps) {
    for (auto [p, y] : sw.py) ps.push_back(p), ys.push_back(y), all_py.emplace_back(p, y);
    for (size_t li = 0; li < st.levels.size(); ++li)
      for (int m = 0; m < kNumMethods; ++m) {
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
  for (const Sweep& sw : sweeps)
    per_knob[sw.knob] = {{"ece", sw.result["probabilistic_plan_probability_ece"]},
                         {"brier", sw.result["probabilistic_plan_probability_brier"]},
                         {"log_loss", sw.result["probabilistic_plan_probability_log_loss"]}};
  const double pooled_ece = perception::ece_equal_mass(ps, ys, std::min<int>(10, int(ps.size())));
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
  write_file(dir / "summary.json", summary.dump(2) + "\n");
  write_file(dir / "summary.tsv", tsv);
  {
    const int cols = std::min<int>(3, int(sweeps.size())), rows = (int(sweeps.size()) + cols - 1) / cols;
    const double cw = 330, rh = 290;
    svg::Doc d(int(cols * cw + 130), int(rows * rh + 40));
    for (size_t i = 0; i < sweeps.size(); ++i) {
      const double x = 70 + double(i % size_t(cols)) * cw, y = 50 + double(i / size_t(cols)) * rh;
      success_panel(d, {x, y, cw - 100, rh - 100, st.levels.front(), st.levels.back()}, sweeps[i].knob, st.levels,
                    sweeps[i].sums, i + 1 == size_t(cols) || sweeps.size() == 1);
    }
    write_file(dir / "robustness.svg", d.str());
  }
  {
    svg::Doc d(460, 440);
    reliability_panel(d, {70, 40, 340, 340, 0, 1}, "all knobs: plan probability (ECE " + fmt(pooled_ece) + ")", all_py);
    write_file(dir / "reliability.svg", d.str());
  }
  std::printf("pooled over %zu knobs: probabilistic plan probability ECE %.3f, Brier %.3f\n", sweeps.size(), pooled_ece,
              brier(ps, ys));
  std::printf("wrote summary.json, summary.tsv, robustness.svg, reliability.svg in %s and one folder per knob\n",
              out_dir->c_str());
  return 0;
}

}  // namespace strata::cli

#endif
