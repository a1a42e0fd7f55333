// strata render / perceive / calibrate / perception-report: thin wrappers over strata::perception.

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>
#include "strata/perception/image_io.hpp"

#include "cli.hpp"
#include "image.hpp"
#include "output.hpp"
#include "strata/domain/planner.hpp"
#include "strata/domain/world.hpp"
#include "task.hpp"
#include "strata/perception/perception.hpp"

namespace strata::cli {

namespace fs = std::filesystem;
namespace sp = strata::perception;
using nlohmann::json;

namespace {

// The task folder perception reads world.json, catalogue.json and calibration.json from.
std::string data_dir(const Args& a) { return perceivable_task_folder(a); }

void write_file(const fs::path& p, const std::string& text) { write_file_atomic(p.string(), text); }

void write_png(const fs::path& p, const cv::Mat& img) {  // replaced whole (output.hpp), as every output
  std::vector<uint8_t> png = sp::encode_png(img);
  write_file_atomic(p.string(), std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

json result_json(const std::string& image, const sp::SceneResult& r) {
  json dets = json::array();
  for (const sp::PerceivedBlock& b : r.blocks)
    dets.push_back({{"id", b.det.id}, {"hamming", b.det.hamming}, {"margin", b.det.margin}, {"p_correct", b.p_correct},
                    {"site", b.det.site.empty() ? json(nullptr) : json(b.det.site)},
                    {"level", b.det.level ? json(std::string("z").append(std::to_string(b.det.level))) : json(nullptr)}});
  return {{"image", image}, {"detections", dets}, {"atoms", json::parse(sp::to_json(r.grounding))}};
}

sp::SceneKind scene_kind(const std::string& s) {
  if (s == "workspace") return sp::SceneKind::workspace;
  if (s == "state") return sp::SceneKind::state;
  throw UsageError("--scene must be workspace or state, got '" + s + "'");
}

sp::Noise noise_arg(const Args& a) {
  try {
    return sp::parse_noise(a.get_or("noise", ""));
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--noise: ") + e.what());
  }
}

}  // namespace

int cmd_render(const std::vector<std::string>& argv) {
  Args a(argv, {});
  a.check_known({"scene", "seed", "count", "noise", "out", "data", "task", "spares"});
  if (!a.has("out")) throw UsageError("--out DIR is required");
  const std::string dir = data_dir(a);
  sp::Table world = sp::Table::load(dir + "/world.json");
  sp::Catalogue cat = sp::Catalogue::load(dir + "/catalogue.json");
  sp::SceneSpec spec;
  spec.kind = scene_kind(a.get_or("scene", "workspace"));
  spec.object_predicate = task_world(a).spec.object_pred;
  spec.blocked_predicate = task_world(a).spec.blocked_pred;
  spec.noise = noise_arg(a);
  const uint64_t seed = a.get_u64("seed", 1), count = a.get_u64("count", 1);
  fs::path out = *a.get("out");
  fs::create_directories(out);
  // --spares N: the block world's test task of repetition (seed, i) with N spares per needed
  // material, look-alikes and faint or partly hidden markers (as strata robustness renders it).
  const int spares = int(a.get_u64("spares", 0));
  if (spares > 0 && spec.kind != sp::SceneKind::workspace) throw UsageError("--spares goes with --scene workspace");
  const bool tty = ::isatty(2) != 0;
  for (uint64_t i = 0; i < count; ++i) {
    // A layout without a default scene: the task's generated test tasks; a state scene shows the
    // test task's goal state, its H_GT plan built.
    if (spares > 0 || world.default_task.blocks.empty()) {
      const domain::World& w = task_world(a);
      spec.task = domain::generate_repetition(w, seed, int(i), spares).test;
      if (spec.kind == sp::SceneKind::state) {
        domain::Planner planner(w, spec.task, w.h_gt);
        const auto plan = planner.first();
        if (!plan) throw std::runtime_error(spec.task.name + ": H_GT has no plan to show as a state scene");
        for (const auto& t : plan->towers) {
          world::Task::Stack stack{t.site, {}};
          for (const std::string& c : t.blocks)
            for (const world::Block& b : w.catalogue.blocks)
              if (b.constant == c) stack.blocks.push_back(b.id);
          spec.task.state.push_back(std::move(stack));
        }
      }
    }
    sp::RenderedScene s = sp::render_scene(world, cat, spec, seed + i);
    std::string stem = a.get_or("scene", "workspace") + "_" + std::to_string(seed + i);
    write_png(out / (stem + ".png"), s.image);
    write_file(out / (stem + ".json"), s.truth_json() + "\n");
    // progress: a line rewritten in place on a terminal, a whole line every tenth otherwise
    if (count > 1 && tty) std::fprintf(stderr, "\rrendered %llu/%llu", (unsigned long long)(i + 1), (unsigned long long)count);
    else if (count > 1 && ((i + 1) % std::max<uint64_t>(1, count / 10) == 0 || i + 1 == count))
      std::fprintf(stderr, "rendered %llu/%llu\n", (unsigned long long)(i + 1), (unsigned long long)count);
  }
  if (count > 1 && tty) std::fprintf(stderr, "\n");
  return 0;
}

int cmd_perceive(const std::vector<std::string>& argv) {
  Args a(argv, {});
  a.check_known({"calibration", "out", "max-pixels", "mode", "camera", "data", "task", "emit", "decimate", "sigma", "refine",
                 "detector-threads", "population"});
  if (a.positional().size() != 1) throw UsageError("expected one IMAGE or DIR");
  sp::PerceiveOptions po;
  std::string mode = a.get_or("mode", "perceived");
  if (mode == "catalogue") po.mode = sp::GroundingMode::catalogue;
  else if (mode != "perceived") throw UsageError("--mode must be perceived or catalogue");
  // libapriltag's parameters (quad_decimate, quad_sigma, refine_edges, nthreads).
  po.detector.decimate = float(a.get_double("decimate", po.detector.decimate));
  po.detector.sigma = float(a.get_double("sigma", po.detector.sigma));
  po.detector.refine = a.get_u64("refine", po.detector.refine ? 1 : 0) != 0;
  po.detector.threads = int(a.get_u64("detector-threads", uint64_t(po.detector.threads)));
  po.population = population_option(a.get_or("population", "spares"));
  if (!(po.detector.decimate >= 1) || !(po.detector.sigma >= 0) || po.detector.threads < 1)
    throw UsageError("--decimate must be >= 1, --sigma >= 0, --detector-threads >= 1");
  std::string emit = a.get_or("emit", "");
  if (!emit.empty() && emit != "problog") throw UsageError("--emit takes 'problog'");
  const uint64_t max_pixels = a.get_u64("max-pixels", kDefaultMaxPixels);
  sp::Perceiver perc(data_dir(a), a.get_or("calibration", ""), po);
  sp::Camera base = a.has("camera") ? sp::load_camera(*a.get("camera")) : perc.world().camera;
  fs::path in = a.positional()[0];
  std::vector<std::string> files;
  std::map<std::string, std::string> unreadable;  // a symlink loop, a dangling link: an error line each
  std::error_code ec;
  if (fs::is_directory(in, ec)) {
    for (auto it = fs::recursive_directory_iterator(in, fs::directory_options::skip_permission_denied, ec);
         it != fs::recursive_directory_iterator(); it.increment(ec)) {
      if (ec) break;
      std::error_code fe;
      bool regular = it->is_regular_file(fe);
      if (!is_image_path(it->path())) continue;
      if (fe) unreadable[it->path().string()] = fe.message();
      if (fe || regular) files.push_back(it->path().string());
    }
    if (ec) throw sp::PerceptionError(in.string(), "cannot list the folder: " + ec.message());
    std::sort(files.begin(), files.end());
  } else if (fs::exists(in, ec)) {
    files.push_back(in.string());
  } else {
    throw sp::PerceptionError(in.string(), "no such file or directory");
  }
  std::unique_ptr<LockedOutput> fout;
  if (a.has("out")) {
    std::vector<std::string> inputs = files;
    for (const char* o : {"calibration", "camera"}) inputs.push_back(a.get_or(o, ""));
    refuse_output_over_input(*a.get("out"), inputs);
    fout = std::make_unique<LockedOutput>(*a.get("out"), false);
  }
  int errors = 0;
  for (size_t i = 0; i < files.size(); ++i) {
    json line;
    try {
      if (auto bad = unreadable.find(files[i]); bad != unreadable.end())
        throw sp::PerceptionError(files[i], bad->second);
      cv::Mat img = read_image(files[i], max_pixels);
      sp::SceneResult r = perc.perceive(img, base.scaled_to(img.cols, img.rows));
      line = result_json(files[i], r);
      if (emit == "problog") std::cout << "% " << files[i] << "\n" << sp::to_problog(r.grounding);
    } catch (const sp::PerceptionError& e) {
      line = {{"image", files[i]}, {"error", e.what()}};
      ++errors;
    } catch (const cv::Exception& e) {
      line = {{"image", files[i]}, {"error", files[i] + ": " + e.what()}};
      ++errors;
    }
    if (fout) fout->write(line.dump() + "\n");  // checked: a full disk is an error
    else std::cout << line.dump() << "\n";
    if (files.size() > 1) std::fprintf(stderr, "\rperceived %zu/%zu", i + 1, files.size());
  }
  if (files.size() > 1) std::fprintf(stderr, "\n");
  if (errors) std::fprintf(stderr, "strata perceive: %d of %zu images could not be read (see their 'error')\n", errors, files.size());
  if (fout) fout->close();
  return 0;
}

namespace {

struct Fig {
  double nll_b, ece_b, nll_a, ece_a;
  size_t n;
};
Fig figures(const sp::Reliability& r) {
  return {sp::nll(r.p_raw, r.y), sp::ece_equal_mass(r.p_raw, r.y), sp::nll(r.p_cal, r.y), sp::ece_equal_mass(r.p_cal, r.y),
          r.y.size()};
}

std::function<void(int, int)> progress(const char* what) {
  return [what](int done, int total) {
    std::fprintf(stderr, "\r%s: %d/%d scenes", what, done, total);
    if (done == total) std::fprintf(stderr, "\n");
  };
}

}  // namespace

namespace {
// A reliability target as the task names it: the attribute drawn as colour, texture or outline
// (perception's models "color", "material", "shape"; the block world's own names).
std::string target_label(const sp::Catalogue& cat, const std::string& target) {
  const std::string& n = target == "color" ? cat.colour_attribute : target == "material" ? cat.texture_attribute
                         : target == "shape" ? cat.outline_attribute : target;
  return n.empty() ? target : n;
}
}  // namespace

int cmd_calibrate(const std::vector<std::string>& argv) {
  Args a(argv, {});
  a.check_known({"out", "scenes", "seed", "report", "data", "task", "max-level"});
  if (!a.has("out")) throw UsageError("--out C.json is required");
  const std::string dir = data_dir(a);
  sp::Table world = sp::Table::load(dir + "/world.json");
  sp::Catalogue cat = sp::Catalogue::load(dir + "/catalogue.json");
  sp::Detector det(world, cat);
  const int n = int(std::max<uint64_t>(3, a.get_u64("scenes", 900)));
  const uint64_t seed = a.get_u64("seed", 1);
  sp::CalibrationSetOptions o;
  o.scenes = n / 3;
  o.max_level = a.get_double("max-level", 3);
  o.seed = seed * 3;
  o.progress = progress("training set");
  sp::CalibrationSet train = sp::make_calibration_set(world, cat, det, o);
  o.seed = seed * 3 + 1;
  o.progress = progress("fitting set");
  sp::CalibrationSet fit = sp::make_calibration_set(world, cat, det, o);
  o.seed = seed * 3 + 2;
  o.progress = progress("held-out set");
  sp::CalibrationSet test = sp::make_calibration_set(world, cat, det, o);
  // The plain population's maps: a fitting set of plain tasks' scenes (no look-alikes).
  o.seed = seed * 3 + 1;
  o.plain = true;
  o.progress = progress("fitting set, plain tasks");
  sp::CalibrationSet fit_plain = sp::make_calibration_set(world, cat, det, o);
  sp::Calibration c = sp::fit_calibration(world, cat, train, fit, &fit_plain);
  c.save(*a.get("out"));
  std::printf("calibration written to %s (%zu+%zu detections, %zu+%zu faces)\n", a.get("out")->c_str(),
              train.detections.size(), fit.detections.size(), train.faces.size(), fit.faces.size());
  std::printf("held-out set: %d scenes, mixed noise, %zu detections, %zu faces\n", test.scenes, test.detections.size(),
              test.faces.size());
  std::printf("%-10s %6s %10s %10s %10s %10s\n", "target", "n", "NLL before", "ECE before", "NLL after", "ECE after");
  for (const sp::Reliability& r : sp::reliability(c, test)) {
    Fig f = figures(r);
    const std::string name = target_label(cat, r.target);
    std::printf("%-10s %6zu %10.4f %10.4f %10.4f %10.4f\n", name.c_str(), f.n, f.nll_b, f.ece_b, f.nll_a, f.ece_a);
    if (a.has("report")) {
      fs::create_directories(*a.get("report"));
      write_png(fs::path(*a.get("report")) / ("reliability_" + name + ".png"),
                sp::reliability_diagram(name + " (held-out, mixed noise)", r.p_raw, r.p_cal, r.y));
    }
  }
  std::printf("(ECE: equal-mass bins, 10; detection 'before' = trusting the detector: 0.99 - 0.2 * hamming;\n"
              " attribute 'before' = naive Bayes at temperature 1, top label)\n");
  // Within conditions: the held-out samples of scenes with one knob (clutter aside), by knob and
  // level (0-1, 1-2, 2-3): calibration that holds pooled need not hold within each.
  std::printf("\nheld-out, scenes with one knob: mean p / accuracy / ECE after calibration\n%-10s %-6s", "knob", "level");
  const auto rel = sp::reliability(c, test);
  for (const sp::Reliability& r : rel) std::printf(" %-22s", target_label(cat, r.target).c_str());
  std::printf("\n");
  for (const std::string& k : sp::noise_knobs()) {
    if (k == "clutter") continue;
    for (int b = 0; b < 3; ++b) {
      std::printf("%-10s %d-%d   ", k.c_str(), b, b + 1);
      for (const sp::Reliability& r : rel) {
        std::vector<double> p;
        std::vector<int> y;
        for (size_t i = 0; i < r.y.size(); ++i) {
          sp::Noise nz = sp::parse_noise(r.noise[i]);
          nz.clutter = 1;  // the calibration sets' clutter is the same in every scene
          sp::Noise rest = nz;
          sp::set_noise(rest, k, 0);
          if (!sp::noise_to_string(rest).empty()) continue;  // another knob is on too
          const std::string str = sp::noise_to_string(nz);    // "" or "k=level"
          const double level = str.empty() ? 0 : std::stod(str.substr(str.find('=') + 1));
          if (level < b || (level >= b + 1 && b < 2)) continue;
          p.push_back(r.p_cal[i]);
          y.push_back(r.y[i]);
        }
        if (p.size() < 20) { std::printf(" %-22s", "-"); continue; }
        double mp = 0, acc = 0;
        for (size_t i = 0; i < p.size(); ++i) mp += p[i], acc += y[i];
        char cell[64];
        std::snprintf(cell, sizeof cell, "%.3f/%.3f/%.3f n%zu", mp / double(p.size()), acc / double(p.size()),
                      sp::ece_equal_mass(p, y), p.size());
        std::printf(" %-22s", cell);
      }
      std::printf("\n");
    }
  }
  return 0;
}

int cmd_perception_report(const std::vector<std::string>& argv) {
  Args a(argv, {});
  a.check_known({"calibration", "scenes", "levels", "seed", "out", "data", "task", "knobs"});
  sp::Perceiver perc(data_dir(a), a.get_or("calibration", ""));
  const sp::Table& world = perc.world();
  const sp::Catalogue& cat = perc.catalogue();
  const int n = int(std::max<uint64_t>(1, a.get_u64("scenes", 6)));
  const uint64_t seed = a.get_u64("seed", 1000);
  std::vector<double> levels;
  {
    std::stringstream ss(a.get_or("levels", "0,1,2,3"));
    std::string t;
    while (std::getline(ss, t, ',')) levels.push_back(std::stod(t));
  }
  std::vector<std::string> knobs;
  {
    std::stringstream ss(a.get_or("knobs", "pixel,defocus,motion,contrast,occlusion,jpeg,jitter,tagsize"));
    std::string t;
    while (std::getline(ss, t, ',')) knobs.push_back(t);
  }
  std::printf("%-9s %5s %4s %6s %6s %6s %6s %6s %6s %7s %7s %7s %6s %6s %6s\n", "knob", "level", "tags", "recall", "wrong",
              "place", "color", "matl", "shape", "det NLL", "det ECE", "att NLL", "ECE c", "ECE m", "ECE s");
  std::vector<std::vector<double>> recall_curve(knobs.size());
  double t_render = 0, t_detect = 0, t_rest = 0;
  int timed = 0;
  for (size_t k = 0; k < knobs.size(); ++k) {
    for (double lv : levels) {
      sp::CalibrationSet set;
      int placed_ok = 0, placed_n = 0;
      for (int i = 0; i < n; ++i) {
        sp::SceneSpec spec;
        spec.kind = i % 2 ? sp::SceneKind::state : sp::SceneKind::workspace;
        try {
          sp::set_noise(spec.noise, knobs[k], lv);
        } catch (const std::invalid_argument& e) {
          throw UsageError(e.what());
        }
        auto t0 = std::chrono::steady_clock::now();
        sp::RenderedScene s = sp::render_scene(world, cat, spec, seed + uint64_t(i));
        auto t1 = std::chrono::steady_clock::now();
        // The perceiver knows the lens (intrinsics) but not the pose jitter.
        sp::Camera cam = s.nominal_camera;
        cam.fx = s.camera.fx, cam.fy = s.camera.fy;
        auto dets = perc.detector().detect(s.image, cam);
        auto t2 = std::chrono::steady_clock::now();
        sp::SceneResult r = perc.perceive_detections(s.image, cam, dets);
        auto t3 = std::chrono::steady_clock::now();
        t_render += std::chrono::duration<double>(t1 - t0).count();
        t_detect += std::chrono::duration<double>(t2 - t1).count();
        t_rest += std::chrono::duration<double>(t3 - t2).count();
        ++timed;
        size_t before = set.detections.size();
        sp::label_scene(world, cat, s, r.blocks.empty() ? dets : [&] {
          std::vector<sp::Detection> v;
          for (auto& b : r.blocks) v.push_back(b.det);
          return v;
        }(), s.image, set);
        for (size_t j = before; j < set.detections.size(); ++j) {
          if (!set.detections[j].correct) continue;
          const sp::Detection& d = set.detections[j].det;
          for (const sp::TrueBlock& b : s.blocks)
            if (b.id == d.id) {
              ++placed_n;
              placed_ok += b.site == d.site && b.level == d.level;
            }
        }
      }
      // Recall: true blocks with a correct detection.
      std::vector<int> found;
      for (auto& d : set.detections)
        if (d.correct) found.push_back(d.det.id);
      std::sort(found.begin(), found.end());
      size_t correct = size_t(std::unique(found.begin(), found.end()) - found.begin());
      (void)correct;
      size_t ncorrect = 0, nwrong = 0;
      for (auto& d : set.detections) (d.correct ? ncorrect : nwrong)++;
      double recall = set.true_tags ? double(ncorrect) / set.true_tags : 0;
      recall_curve[k].push_back(recall);
      auto rel = sp::reliability(perc.calibration(), set);
      double acc[3] = {0, 0, 0}, ece[3] = {0, 0, 0};
      std::vector<double> ap;
      std::vector<int> ay;
      for (int at = 0; at < 3; ++at) {
        const auto& r = rel[size_t(at + 1)];
        for (size_t j = 0; j < r.y.size(); ++j) acc[at] += r.y[j];
        if (!r.y.empty()) acc[at] /= double(r.y.size());
        ece[at] = sp::ece_equal_mass(r.p_cal, r.y);
        ap.insert(ap.end(), r.p_cal.begin(), r.p_cal.end());
        ay.insert(ay.end(), r.y.begin(), r.y.end());
      }
      std::printf("%-9s %5.1f %4d %6.3f %6.3f %6.3f %6.3f %6.3f %6.3f %7.4f %7.4f %7.4f %6.3f %6.3f %6.3f\n", knobs[k].c_str(), lv,
                  set.true_tags, recall, set.detections.empty() ? 0.0 : double(nwrong) / double(set.detections.size()),
                  placed_n ? double(placed_ok) / placed_n : 0.0, acc[0], acc[1], acc[2], sp::nll(rel[0].p_cal, rel[0].y),
                  sp::ece_equal_mass(rel[0].p_cal, rel[0].y), sp::nll(ap, ay), ece[0], ece[1], ece[2]);
      std::fflush(stdout);
    }
  }
  std::printf("(recall: true blocks detected with their id; wrong: share of detections that are not a true block there;\n"
              " place: site and level right among correct detections; color/matl/shape: top-label accuracy;\n"
              " det NLL/ECE: calibrated p_correct; att NLL: top-label confidence of the three attributes pooled;\n"
              " ECE c/m/s: equal-mass ECE (10 bins) of the colour, material and shape top-label confidence;\n"
              " few scenes per row: figures of small samples, see strata calibrate for the held-out set)\n");
  std::printf("wall time per 640x480 image: render %.1f ms, detect (with pose) %.1f ms, classify+calibrate+ground "
              "%.1f ms (= %.0f%% of detect; bench/perception_bench has the stages in CPU time)\n",
              1e3 * t_render / timed, 1e3 * t_detect / timed, 1e3 * t_rest / timed, 100 * t_rest / std::max(1e-9, t_detect));
  if (a.has("out")) {
    fs::create_directories(*a.get("out"));
    write_png(fs::path(*a.get("out")) / "recall.png", sp::recall_chart(knobs, levels, recall_curve));
  }
  return 0;
}

}  // namespace strata::cli
