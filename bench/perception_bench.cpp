// Perception benchmarks, per 640x480 image: render, detect (libapriltag's detection alone, and
// strata's Detector::detect with the pose mapped to a site and level), classify (the attribute
// classifier on every detection's face) and ground (calibrated correctness, obstacle markers,
// atoms and the ProbLog text). Printed last: strata's own stages as a share of the detector's time
// (goal: at most 25%).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
#include <opencv2/imgproc.hpp>

#include "strata/perception/perception.hpp"

namespace sp = strata::perception;

namespace {

struct Fixture {
  sp::Perceiver perc{strata::world::default_data_dir()};
  std::vector<sp::RenderedScene> scenes;
  Fixture() {
    // Workspace and state scenes with moderate mixed noise, as a camera would see them.
    for (uint64_t seed = 1; seed <= 4; ++seed) {
      sp::SceneSpec spec;
      spec.kind = seed % 2 ? sp::SceneKind::workspace : sp::SceneKind::state;
      spec.noise = sp::parse_noise("pixel=1,jpeg=1,contrast=0.5");
      scenes.push_back(sp::render_scene(perc.world(), perc.catalogue(), spec, seed));
    }
  }
};
Fixture& fx() {
  static Fixture f;
  return f;
}

void BM_Render(benchmark::State& st) {
  auto& f = fx();
  sp::SceneSpec spec;
  spec.kind = st.range(0) ? sp::SceneKind::state : sp::SceneKind::workspace;
  spec.noise = sp::parse_noise("pixel=1,jpeg=1,contrast=0.5");
  uint64_t seed = 1;
  for (auto _ : st) benchmark::DoNotOptimize(sp::render_scene(f.perc.world(), f.perc.catalogue(), spec, seed++));
}
BENCHMARK(BM_Render)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(0.5);

// libapriltag alone (grey image ready, one detector of the default options).
void BM_AprilTagOnly(benchmark::State& st) {
  auto& f = fx();
  std::vector<cv::Mat> grey;
  for (auto& s : f.scenes) {
    cv::Mat g;
    cv::cvtColor(s.image, g, cv::COLOR_BGR2GRAY);
    grey.push_back(g);
  }
  apriltag_detector_t* td = apriltag_detector_create();
  apriltag_family_t* fam = tag36h11_create();
  sp::DetectorOptions o;
  apriltag_detector_add_family_bits(td, fam, o.max_hamming);
  td->quad_decimate = o.decimate;
  td->quad_sigma = o.sigma;
  td->refine_edges = o.refine;
  td->nthreads = o.threads;
  size_t i = 0;
  for (auto _ : st) {
    const cv::Mat& g = grey[i++ % grey.size()];
    image_u8_t im{g.cols, g.rows, int(g.step), g.data};
    zarray_t* z = apriltag_detector_detect(td, &im);
    benchmark::DoNotOptimize(z);
    apriltag_detections_destroy(z);
  }
  apriltag_detector_destroy(td);
  tag36h11_destroy(fam);
}
BENCHMARK(BM_AprilTagOnly)->Unit(benchmark::kMillisecond)->MinTime(0.5);

void BM_Detect(benchmark::State& st) {
  auto& f = fx();
  size_t i = 0, n = 0;
  for (auto _ : st) {
    const auto& s = f.scenes[i++ % f.scenes.size()];
    auto d = f.perc.detector().detect(s.image, s.camera);
    n += d.size();
    benchmark::DoNotOptimize(d);
  }
  st.counters["detections"] = benchmark::Counter(double(n) / double(st.iterations()));
}
BENCHMARK(BM_Detect)->Unit(benchmark::kMillisecond)->MinTime(0.5);

std::vector<std::vector<sp::Detection>> detections();

// The pose of every detection (libapriltag's estimate_tag_pose) and its site and level (strata's).
void BM_Locate(benchmark::State& st) {
  auto& f = fx();
  auto dets = detections();
  size_t i = 0;
  for (auto _ : st) {
    const size_t k = i++ % f.scenes.size();
    for (sp::Detection& d : dets[k]) f.perc.detector().locate(d, f.scenes[k].camera);
    benchmark::DoNotOptimize(dets[k]);
  }
}
BENCHMARK(BM_Locate)->Unit(benchmark::kMillisecond)->MinTime(0.5);

std::vector<std::vector<sp::Detection>> detections() {
  std::vector<std::vector<sp::Detection>> out;
  for (auto& s : fx().scenes) out.push_back(fx().perc.detector().detect(s.image, s.camera));
  return out;
}

void BM_Classify(benchmark::State& st) {
  auto& f = fx();
  const auto dets = detections();
  const auto& cal = f.perc.calibration();
  size_t i = 0;
  for (auto _ : st) {
    const size_t k = i++ % f.scenes.size();
    for (const sp::Detection& d : dets[k]) {
      sp::FaceFeatures ff = sp::face_features(sp::extract_face(f.scenes[k].image, d.H, f.perc.world()), f.perc.world());
      for (int a = 0; a < sp::kAttributes; ++a) benchmark::DoNotOptimize(cal.attributes.classify(sp::Attribute(a), ff));
    }
  }
}
BENCHMARK(BM_Classify)->Unit(benchmark::kMillisecond)->MinTime(0.5);

void BM_Ground(benchmark::State& st) {
  auto& f = fx();
  const auto dets = detections();
  const auto& cal = f.perc.calibration();
  // Attribute distributions made once (classification is timed above).
  std::vector<std::vector<sp::PerceivedBlock>> blocks(dets.size());
  for (size_t k = 0; k < dets.size(); ++k)
    for (const sp::Detection& d : dets[k]) {
      sp::PerceivedBlock b;
      b.det = d;
      sp::FaceFeatures ff = sp::face_features(sp::extract_face(f.scenes[k].image, d.H, f.perc.world()), f.perc.world());
      for (int a = 0; a < sp::kAttributes; ++a) b.attrs[size_t(a)] = cal.attributes.classify(sp::Attribute(a), ff);
      blocks[k].push_back(b);
    }
  sp::GroundOptions go;
  go.blocked_prior = cal.blocked_prior;
  size_t i = 0;
  for (auto _ : st) {
    const size_t k = i++ % f.scenes.size();
    auto bs = blocks[k];
    for (auto& b : bs) b.p_correct = cal.p_correct(b.det);
    auto sites = f.perc.observe_sites(f.scenes[k].image, f.scenes[k].camera, dets[k]);
    auto g = sp::ground(bs, sites, go);
    benchmark::DoNotOptimize(sp::to_problog(g));
  }
}
BENCHMARK(BM_Ground)->Unit(benchmark::kMillisecond)->MinTime(0.5);

// The whole chain as a user calls it.
void BM_Perceive(benchmark::State& st) {
  auto& f = fx();
  size_t i = 0;
  for (auto _ : st) {
    const auto& s = f.scenes[i++ % f.scenes.size()];
    benchmark::DoNotOptimize(f.perc.perceive(s.image, s.camera));
  }
}
BENCHMARK(BM_Perceive)->Unit(benchmark::kMillisecond)->MinTime(0.5);

// Keeps each benchmark's CPU time per iteration (ms) for the summary: every stage runs on one
// thread, and CPU time does not count the waits of a shared machine.
class Recorder : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, double> ms;
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs)
      if (r.iterations > 0) ms[r.benchmark_name()] = r.GetAdjustedCPUTime() * 1e3 / benchmark::GetTimeUnitMultiplier(r.time_unit);
    ConsoleReporter::ReportRuns(runs);
  }
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  Recorder rec;
  benchmark::RunSpecifiedBenchmarks(&rec);
  auto get = [&](const char* n) {
    for (auto& [k, v] : rec.ms)
      if (k.rfind(n, 0) == 0) return v;
    return -1.0;
  };
  const double render = get("BM_Render/0"), april = get("BM_AprilTagOnly"), detect = get("BM_Detect"),
               locate = get("BM_Locate"), classify = get("BM_Classify"), ground = get("BM_Ground"),
               whole = get("BM_Perceive");
  if (april > 0 && detect > 0 && locate >= 0 && classify >= 0 && ground >= 0) {
    // The detector's time: libapriltag's detection and its estimate_tag_pose (most of locate);
    // strata's own: the grey conversion and the rest of Detector::detect, classify, ground.
    const double own = std::max(0.0, detect - april - locate) + classify + ground;
    std::printf("CPU time per 640x480 image: render %.1f ms; detect %.1f ms = libapriltag detection %.1f ms + "
                "pose and site/level %.1f ms + the rest %.1f ms; classify %.2f ms; ground %.2f ms; "
                "perceive() end to end %.1f ms\n",
                render, detect, april, locate, std::max(0.0, detect - april - locate), classify, ground, whole);
    std::printf("the detector's share (libapriltag detection + estimate_tag_pose) %.1f%% of the whole; strata's own "
                "stages add %.1f%% to it (goal: at most 25%%); classify + ground add %.1f%% to Detector::detect\n",
                100 * (april + locate) / (april + locate + own), 100 * own / (april + locate),
                100 * (classify + ground) / detect);
  }
  benchmark::Shutdown();
  return 0;
}
