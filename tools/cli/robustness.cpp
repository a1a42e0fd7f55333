// strata robustness: how well plans hold up as perception gets worse. For each noise level,
// rendered test scenes of the block world are perceived and planned by three methods on the
// same (paired) scenes — the probabilistic planner on the calibrated atoms, a crisp baseline
// that thresholds detections at 0.5 and takes each attribute's most probable value, and an
// oracle with the scene's true atoms — and each plan is executed in the simulator and judged
// in the true world with H_GT.
#if defined(STRATA_HAVE_plan) && defined(STRATA_HAVE_perception) && defined(STRATA_HAVE_domain)
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "cli.hpp"
#include "strata/domain/planner.hpp"
#include "strata/domain/world.hpp"
#include "strata/perception/calibrate.hpp"
#include "strata/perception/perception.hpp"
#include "strata/perception/render.hpp"
#include "strata/plan/plan.hpp"
#include "strata/prob/problog.hpp"

namespace strata::cli {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

const char* const kMethods[] = {"probabilistic", "crisp", "oracle"};
constexpr int kNumMethods = 3;

struct Outcome {
  bool has_plan = false;
  bool success = false;
  double probability = 0;  // the planner's probability that the plan reaches the goal
  json plan;               // towers and actions, or null
  std::string reason;
};

struct SceneRecord {
  int level_index = 0, scene = 0;
  std::string task;
  int detections = 0;
  Outcome out[kNumMethods];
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

Outcome judge(const plan::Result& r, const domain::World& world, const domain::BlockTask& task) {
  Outcome o;
  if (!r.best) {
    o.reason = r.reason.empty() ? "no plan" : r.reason;
    o.plan = nullptr;
    return o;
  }
  o.has_plan = true;
  o.probability = r.best->probability;
  o.plan = json::parse(plan::to_json(*r.best));
  std::vector<domain::Action> actions;
  for (const auto& a : r.best->actions) {
    domain::Action d;
    d.kind = a.kind == plan::Action::Kind::pick ? domain::Action::Kind::pick : domain::Action::Kind::place;
    d.block = a.block;
    d.site = a.site;
    d.level = a.level;
    actions.push_back(d);
  }
  domain::Simulator sim(world, task);
  domain::Execution ex = sim.execute(actions);
  o.success = ex.valid && ex.goal;
  if (!ex.valid) o.reason = ex.error;
  return o;
}

struct MethodSummary {
  double rate = 0, lo = 0, hi = 1, mean_probability = 0, ece = 0;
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
  return s;
}

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

// Success rate against noise level, one line per method with 95% intervals.
std::string success_svg(const std::string& knob, const std::vector<double>& levels,
                        const std::vector<std::vector<MethodSummary>>& sum) {
  const int W = 640, H = 420, x0 = 70, y0 = 40, pw = 420, ph = 300;
  const char* colours[] = {"#1f77b4", "#ff7f0e", "#2ca02c"};
  double lmin = *std::min_element(levels.begin(), levels.end()), lmax = *std::max_element(levels.begin(), levels.end());
  if (lmax <= lmin) lmax = lmin + 1;
  auto X = [&](double l) { return x0 + (l - lmin) / (lmax - lmin) * pw; };
  auto Y = [&](double v) { return y0 + ph - v * ph; };
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << x0 + pw / 2 << "\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">Goal satisfaction against "
    << knob << " noise (95% intervals)</text>\n"
    << "<rect x=\"" << x0 << "\" y=\"" << y0 << "\" width=\"" << pw << "\" height=\"" << ph
    << "\" fill=\"none\" stroke=\"black\"/>\n";
  for (int t = 0; t <= 4; ++t) {
    double v = t / 4.0;
    o << "<line x1=\"" << x0 - 4 << "\" y1=\"" << fmt(Y(v)) << "\" x2=\"" << x0 << "\" y2=\"" << fmt(Y(v))
      << "\" stroke=\"black\"/><text x=\"" << x0 - 8 << "\" y=\"" << fmt(Y(v) + 4) << "\" text-anchor=\"end\">"
      << int(v * 100) << "%</text>\n";
  }
  for (double l : levels)
    o << "<line x1=\"" << fmt(X(l)) << "\" y1=\"" << y0 + ph << "\" x2=\"" << fmt(X(l)) << "\" y2=\"" << y0 + ph + 4
      << "\" stroke=\"black\"/><text x=\"" << fmt(X(l)) << "\" y=\"" << y0 + ph + 18 << "\" text-anchor=\"middle\">"
      << fmt(l) << "</text>\n";
  o << "<text x=\"" << x0 + pw / 2 << "\" y=\"" << y0 + ph + 36 << "\" text-anchor=\"middle\">" << knob
    << " level</text>\n";
  for (int m = 0; m < kNumMethods; ++m) {
    double dx = (m - 1) * 4.0;  // side by side, so the intervals do not hide each other
    o << "<polyline fill=\"none\" stroke-width=\"2\" stroke=\"" << colours[m] << "\" points=\"";
    for (size_t i = 0; i < levels.size(); ++i) o << fmt(X(levels[i]) + dx) << "," << fmt(Y(sum[i][m].rate)) << " ";
    o << "\"/>\n";
    for (size_t i = 0; i < levels.size(); ++i)
      o << "<line x1=\"" << fmt(X(levels[i]) + dx) << "\" y1=\"" << fmt(Y(sum[i][m].lo)) << "\" x2=\""
        << fmt(X(levels[i]) + dx) << "\" y2=\"" << fmt(Y(sum[i][m].hi)) << "\" stroke=\"" << colours[m] << "\"/>"
        << "<circle cx=\"" << fmt(X(levels[i]) + dx) << "\" cy=\"" << fmt(Y(sum[i][m].rate)) << "\" r=\"3\" fill=\""
        << colours[m] << "\"/>\n";
    o << "<text x=\"" << x0 + pw + 12 << "\" y=\"" << y0 + 16 + 18 * m << "\" fill=\"" << colours[m] << "\">"
      << kMethods[m] << "</text>\n";
  }
  o << "</svg>\n";
  return o.str();
}

// Reliability of the probabilistic planner's plan probability: observed success against mean
// predicted probability per equal-mass bin.
std::string reliability_svg(std::vector<std::pair<double, int>> py, double ece) {
  const int W = 460, H = 440, x0 = 60, y0 = 40, pw = 340, ph = 340;
  std::sort(py.begin(), py.end());
  int bins = std::min<int>(10, int(py.size()));
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << x0 + pw / 2 << "\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">Plan probability "
    << "reliability (ECE " << fmt(ece) << ", equal-mass bins)</text>\n"
    << "<rect x=\"" << x0 << "\" y=\"" << y0 << "\" width=\"" << pw << "\" height=\"" << ph
    << "\" fill=\"none\" stroke=\"black\"/>\n<line x1=\"" << x0 << "\" y1=\"" << y0 + ph << "\" x2=\"" << x0 + pw
    << "\" y2=\"" << y0 << "\" stroke=\"#999\" stroke-dasharray=\"4,3\"/>\n";
  for (int t = 0; t <= 4; ++t) {
    double v = t / 4.0;
    o << "<text x=\"" << x0 - 8 << "\" y=\"" << fmt(y0 + ph - v * ph + 4) << "\" text-anchor=\"end\">" << fmt(v)
      << "</text><text x=\"" << fmt(x0 + v * pw) << "\" y=\"" << y0 + ph + 18 << "\" text-anchor=\"middle\">" << fmt(v)
      << "</text>\n";
  }
  o << "<text x=\"" << x0 + pw / 2 << "\" y=\"" << y0 + ph + 36
    << "\" text-anchor=\"middle\">predicted plan probability</text>\n"
    << "<text x=\"16\" y=\"" << y0 + ph / 2 << "\" transform=\"rotate(-90 16 " << y0 + ph / 2
    << ")\" text-anchor=\"middle\">observed goal satisfaction</text>\n";
  for (int b = 0; b < bins; ++b) {
    size_t s = py.size() * size_t(b) / size_t(bins), e = py.size() * size_t(b + 1) / size_t(bins);
    if (e <= s) continue;
    double mp = 0, my = 0;
    for (size_t i = s; i < e; ++i) mp += py[i].first, my += py[i].second;
    mp /= double(e - s), my /= double(e - s);
    o << "<circle cx=\"" << fmt(x0 + mp * pw) << "\" cy=\"" << fmt(y0 + ph - my * ph) << "\" r=\"5\" fill=\"#1f77b4\"/>\n";
  }
  o << "</svg>\n";
  return o.str();
}

void write_file(const fs::path& p, const std::string& text) {
  fs::path tmp = p;
  tmp += ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out || !(out << text) || !out.flush()) throw std::runtime_error(p.string() + ": cannot write");
  }
  fs::rename(tmp, p);
}

}  // namespace

int cmd_robustness(const std::vector<std::string>& argv) {
  Args a(argv, {});
  a.check_known({"noise", "levels", "scenes", "seed", "out", "rules", "calibration", "data", "j", "heights", "mode"});
  if (!a.positional().empty()) throw UsageError("unexpected argument " + a.positional()[0]);
  auto knob = a.get("noise");
  auto out_dir = a.get("out");
  if (!knob || !out_dir) throw UsageError("--noise KNOB and --out DIR are required");
  {
    const auto& ks = perception::noise_knobs();
    if (std::find(ks.begin(), ks.end(), *knob) == ks.end()) {
      std::string all;
      for (const auto& k : ks) all += (all.empty() ? "" : ", ") + k;
      throw UsageError("--noise: unknown knob " + *knob + " (knobs: " + all + ")");
    }
  }
  std::vector<double> levels = parse_levels(a.get_or("levels", "0,1,2,3"));
  int scenes = int(a.get_u64("scenes", 20));
  if (scenes <= 0) throw UsageError("--scenes must be positive");
  uint64_t seed = a.get_u64("seed", 1);
  // catalogue: identity (and so the attributes) from the tag, the uncertainty is the detection's;
  // perceived: attributes read from the image as well
  std::string mode = a.get_or("mode", "catalogue");
  if (mode != "catalogue" && mode != "perceived") throw UsageError("--mode takes catalogue or perceived");
  unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  unsigned jobs = unsigned(std::max<uint64_t>(1, a.get_u64("j", hw)));

  const domain::World& world = domain::embedded_world();
  std::string rules_name = "H_GT (datasets/block_assembly/h_gt.pl)";
  std::string rules = world.h_gt;
  if (auto r = a.get("rules")) {
    rules = read_text(*r);
    rules_name = *r;
  }
  std::string program = world.bk + "\n" + rules + "\n" + world.objective + "\n";
  plan::PlanOptions po;
  po.k = 0;
  if (auto h = a.get("heights")) {
    po.heights.clear();
    std::stringstream ss(*h);
    std::string item;
    while (std::getline(ss, item, ',')) po.heights.push_back(std::atoi(item.c_str()));
  }
  { plan::Session check(program, po, rules_name); }  // the rules load: errors now, not per scene
  perception::Perceiver perc(a.get_or("data", perception::default_data_dir()), a.get_or("calibration", ""));

  std::error_code ec;
  fs::create_directories(*out_dir, ec);
  if (ec) throw std::runtime_error(*out_dir + ": cannot create: " + ec.message());

  // Work items: (level, scene); the same scenes (task, layout, seed) at every level.
  size_t total = levels.size() * size_t(scenes);
  std::vector<SceneRecord> records(total);
  std::atomic<size_t> next{0}, done{0};
  std::mutex progress_mu;
  bool tty = isatty(2);
  auto worker = [&] {
    plan::Session session(program, po, rules_name);
    for (;;) {
      size_t w = next++;
      if (w >= total) break;
      SceneRecord& rec = records[w];
      rec.level_index = int(w / size_t(scenes));
      rec.scene = int(w % size_t(scenes));
      try {
        domain::Repetition rep = domain::generate_repetition(world.catalogue, seed, rec.scene);
        const domain::BlockTask& task = rep.test;
        rec.task = task.name;
        perception::SceneSpec spec;
        spec.kind = perception::SceneKind::workspace;
        spec.task.blocks = task.blocks;
        spec.task.distractors = task.distractors;
        spec.task.blocked = task.blocked;
        perception::set_noise(spec.noise, *knob, levels[size_t(rec.level_index)]);
        uint64_t scene_seed = domain::derive_seed(seed, 0x5ce9e, uint64_t(rec.scene));
        perception::RenderedScene scene = perception::render_scene(perc.world(), perc.catalogue(), spec, scene_seed);
        perception::SceneResult sr = perc.perceive(scene.image);
        rec.detections = int(sr.blocks.size());
        if (mode == "catalogue") {
          perception::GroundOptions go;
          go.mode = perception::GroundingMode::catalogue;
          go.state = false;
          go.catalogue = &perc.catalogue();
          go.distractors = task.distractors;
          go.blocked_prior = perc.calibration().blocked_prior;
          sr.grounding = perception::ground(sr.blocks, sr.sites, go);
        }
        // (a) the probabilistic planner on the calibrated atoms
        rec.out[0] = judge(session.plan(sr.grounding.atoms, sr.grounding.groups), world, task);
        // (b) thresholded atoms, planned as certain
        plan::AtomsText crisp = threshold(sr.grounding);
        rec.out[1] = judge(session.plan(crisp.atoms, crisp.groups), world, task);
        // (c) the oracle: the scene's true atoms
        std::vector<logic::WeightedAtom> truth;
        for (const auto& t : scene.true_atoms) truth.push_back({t, 1.0});
        rec.out[2] = judge(session.plan(truth), world, task);
      } catch (const std::exception& e) {
        rec.error = e.what();
      }
      size_t d = ++done;
      std::lock_guard<std::mutex> lk(progress_mu);
      if (tty) {
        int width = 30, filled = int(double(d) / double(total) * width);
        std::fprintf(stderr, "\r[%s%s] %zu/%zu scenes", std::string(size_t(filled), '#').c_str(),
                     std::string(size_t(width - filled), ' ').c_str(), d, total);
        if (d == total) std::fprintf(stderr, "\n");
      } else if (d == total || d % std::max<size_t>(1, total / 10) == 0) {
        std::fprintf(stderr, "strata robustness: %zu/%zu scenes\n", d, total);
      }
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < std::min<unsigned>(jobs, unsigned(total)); ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();

  // Summaries per level and method, paired differences, calibration over all levels.
  json per_level = json::array();
  std::vector<std::vector<MethodSummary>> sums;
  std::vector<std::pair<double, int>> all_py;
  size_t errors = 0;
  for (size_t li = 0; li < levels.size(); ++li) {
    std::vector<const SceneRecord*> rs;
    for (const auto& r : records)
      if (size_t(r.level_index) == li) rs.push_back(&r);
    std::vector<MethodSummary> s;
    json methods = json::object();
    for (int m = 0; m < kNumMethods; ++m) {
      s.push_back(summarise(rs, m));
      methods[kMethods[m]] = {{"goal_satisfaction", s.back().rate},
                              {"ci95", {s.back().lo, s.back().hi}},
                              {"plans", s.back().plans},
                              {"mean_plan_probability", s.back().mean_probability},
                              {"ece", s.back().ece}};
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
    for (const SceneRecord* r : rs) {
      errors += !r->error.empty();
      all_py.emplace_back(r->out[0].has_plan ? r->out[0].probability : 0.0, r->out[0].success ? 1 : 0);
    }
    per_level.push_back({{"level", levels[li]},
                         {"scenes", rs.size()},
                         {"methods", methods},
                         {"paired_difference_probabilistic_minus_crisp",
                          {{"mean", mean}, {"ci95", {mean - 1.96 * se, mean + 1.96 * se}}}}});
    sums.push_back(std::move(s));
  }
  std::vector<double> ps;
  std::vector<int> ys;
  for (auto [p, y] : all_py) ps.push_back(p), ys.push_back(y);
  double ece = perception::ece_equal_mass(ps, ys, std::min<int>(10, int(ps.size())));
  json result = {{"noise", *knob},
                 {"levels", levels},
                 {"scenes_per_level", scenes},
                 {"seed", seed},
                 {"rules", rules_name},
                 {"grounding", mode},
                 {"heights", po.heights},
                 {"methods", {"probabilistic: the most probable plan on the calibrated atoms",
                              "crisp: detections thresholded at 0.5, attributes at their most probable value",
                              "oracle: the scene's true atoms"}},
                 {"per_level", per_level},
                 {"probabilistic_plan_probability_ece", ece},
                 {"scenes_failed", errors}};
  fs::path dir(*out_dir);
  write_file(dir / "robustness.json", result.dump(2) + "\n");
  std::string lines;
  for (const auto& r : records) {
    json j = {{"level", levels[size_t(r.level_index)]}, {"scene", r.scene}, {"task", r.task}, {"detections", r.detections}};
    if (!r.error.empty()) j["error"] = r.error;
    for (int m = 0; m < kNumMethods; ++m) {
      const Outcome& o = r.out[m];
      j[kMethods[m]] = {{"success", o.success}, {"probability", o.probability}, {"plan", o.plan}};
      if (!o.reason.empty()) j[kMethods[m]]["reason"] = o.reason;
    }
    lines += j.dump() + "\n";
  }
  write_file(dir / "scenes.jsonl", lines);
  write_file(dir / "robustness.svg", success_svg(*knob, levels, sums));
  write_file(dir / "reliability.svg", reliability_svg(all_py, ece));

  std::printf("%-8s %-15s %-22s %-15s %s\n", "level", "method", "goal satisfaction", "mean P(plan)", "ECE");
  for (size_t li = 0; li < levels.size(); ++li)
    for (int m = 0; m < kNumMethods; ++m) {
      const MethodSummary& s = sums[li][size_t(m)];
      std::printf("%-8s %-15s %5.1f%% [%5.1f, %5.1f]   %-15.3f %.3f\n", fmt(levels[li]).c_str(), kMethods[m],
                  100 * s.rate, 100 * s.lo, 100 * s.hi, s.mean_probability, s.ece);
    }
  std::printf("probabilistic plan probability ECE over all levels: %.3f\n", ece);
  if (errors) std::printf("%zu scenes could not be evaluated (see scenes.jsonl)\n", errors);
  std::printf("wrote %s, scenes.jsonl, robustness.svg, reliability.svg in %s\n", "robustness.json", out_dir->c_str());
  return 0;
}

}  // namespace strata::cli

#endif
