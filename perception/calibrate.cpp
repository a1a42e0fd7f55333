// Calibration sets from rendered scenes, Ceres fits (logistic detection model, temperatures), and
// the calibration metrics.
#include "strata/perception/calibrate.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numeric>
#include <sstream>
#include <mutex>
#include <thread>
#include <exception>

#include <ceres/ceres.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "chart.hpp"

namespace strata::perception {

using nlohmann::json;

std::array<double, kDetectionFeatures> detection_features(const Detection& d) {
  const double m = d.margin / 50.0;
  return {1.0, m, d.hamming == 1 ? 1.0 : 0.0, d.hamming >= 2 ? 1.0 : 0.0, std::log(std::max(d.size_px, 1.0) / 30.0),
          d.hamming > 0 ? m : 0.0};
}

const std::array<const char*, kDetectionFeatures>& detection_feature_names() {
  static const std::array<const char*, kDetectionFeatures> n = {"1", "margin/50", "hamming=1", "hamming>=2",
                                                                "log(size_px/30)", "margin/50*(hamming>0)"};
  return n;
}

namespace {
double sigmoid(double z) { return z >= 0 ? 1 / (1 + std::exp(-z)) : std::exp(z) / (1 + std::exp(z)); }
double clampp(double p) { return std::clamp(p, 1e-6, 1 - 1e-6); }

// Mean negative log-likelihood of a logistic model, with a small ridge term (not on the bias,
// feature 0).
class LogisticNll : public ceres::FirstOrderFunction {
 public:
  LogisticNll(std::vector<std::vector<double>> x, std::vector<int> y, double ridge = 1e-3)
      : x_(std::move(x)), y_(std::move(y)), d_(x_.empty() ? 0 : int(x_[0].size())), ridge_(ridge) {}
  bool Evaluate(const double* w, double* cost, double* grad) const override {
    double c = 0;
    std::vector<double> g(size_t(d_), 0.0);
    const double n = double(x_.size());
    for (size_t i = 0; i < x_.size(); ++i) {
      double z = 0;
      for (int k = 0; k < d_; ++k) z += w[k] * x_[i][size_t(k)];
      // log(1 + e^z) - y z, stably
      c += (z > 0 ? z + std::log1p(std::exp(-z)) : std::log1p(std::exp(z))) - y_[i] * z;
      double r = sigmoid(z) - y_[i];
      for (int k = 0; k < d_; ++k) g[size_t(k)] += r * x_[i][size_t(k)];
    }
    *cost = c / n;
    for (int k = 1; k < d_; ++k) *cost += 0.5 * ridge_ * w[k] * w[k];
    if (grad) {
      for (int k = 0; k < d_; ++k) grad[k] = g[size_t(k)] / n + (k ? ridge_ * w[k] : 0);
    }
    return true;
  }
  int NumParameters() const override { return d_; }

 private:
  std::vector<std::vector<double>> x_;
  std::vector<int> y_;
  int d_;
  double ridge_;
};

// Mean NLL of the true label under softmax(scores / e^tau).
class TemperatureNll : public ceres::FirstOrderFunction {
 public:
  TemperatureNll(std::vector<std::vector<double>> s, std::vector<int> y) : s_(std::move(s)), y_(std::move(y)) {
    for (auto& v : s_) {
      double m = *std::max_element(v.begin(), v.end());
      for (double& x : v) x = std::max(x - m, -1e6);
    }
  }
  bool Evaluate(const double* tau, double* cost, double* grad) const override {
    const double T = std::exp(tau[0]);
    double c = 0, g = 0;
    for (size_t i = 0; i < s_.size(); ++i) {
      const auto& v = s_[i];
      double z = 0, ez = 0;
      for (double x : v) z += std::exp(x / T);
      for (double x : v) ez += std::exp(x / T) / z * x;
      c += -v[size_t(y_[i])] / T + std::log(z);
      g += (v[size_t(y_[i])] - ez) / T;
    }
    *cost = c / double(s_.size());
    if (grad) grad[0] = g / double(s_.size());
    return true;
  }
  int NumParameters() const override { return 1; }

 private:
  std::vector<std::vector<double>> s_;
  std::vector<int> y_;
};

// Mean NLL of a multinomial logistic model (K labels, weights [k][1 + d], features already
// standardised), with a ridge term on the non-bias weights.
class SoftmaxNll : public ceres::FirstOrderFunction {
 public:
  SoftmaxNll(std::vector<std::vector<double>> x, std::vector<int> y, int labels, double ridge)
      : x_(std::move(x)), y_(std::move(y)), k_(labels), d_(x_.empty() ? 0 : int(x_[0].size())), ridge_(ridge) {}
  bool Evaluate(const double* w, double* cost, double* grad) const override {
    const int P = k_ * (d_ + 1);
    double c = 0;
    std::vector<double> g(static_cast<size_t>(P), 0.0), z(static_cast<size_t>(k_), 0.0);
    for (size_t i = 0; i < x_.size(); ++i) {
      double mx = -1e300;
      for (int k = 0; k < k_; ++k) {
        const double* wk = w + k * (d_ + 1);
        double v = wk[0];
        for (int d = 0; d < d_; ++d) v += wk[d + 1] * x_[i][size_t(d)];
        z[size_t(k)] = v;
        mx = std::max(mx, v);
      }
      double sum = 0;
      for (int k = 0; k < k_; ++k) sum += std::exp(z[size_t(k)] - mx);
      c += mx + std::log(sum) - z[size_t(y_[i])];
      for (int k = 0; k < k_; ++k) {
        const double r = std::exp(z[size_t(k)] - mx) / sum - (k == y_[i] ? 1.0 : 0.0);
        double* gk = g.data() + k * (d_ + 1);
        gk[0] += r;
        for (int d = 0; d < d_; ++d) gk[d + 1] += r * x_[i][size_t(d)];
      }
    }
    const double n = std::max<double>(1, double(x_.size()));
    *cost = c / n;
    for (int k = 0; k < k_; ++k)
      for (int d = 1; d <= d_; ++d) *cost += 0.5 * ridge_ * w[k * (d_ + 1) + d] * w[k * (d_ + 1) + d];
    if (grad)
      for (int p = 0; p < P; ++p) grad[p] = g[size_t(p)] / n + (p % (d_ + 1) ? ridge_ * w[p] : 0.0);
    return true;
  }
  int NumParameters() const override { return k_ * (d_ + 1); }

 private:
  std::vector<std::vector<double>> x_;
  std::vector<int> y_;
  int k_, d_;
  double ridge_;
};

void minimize(ceres::FirstOrderFunction* f, double* params, int iterations = 200) {
  ceres::GradientProblem problem(f);
  ceres::GradientProblemSolver::Options o;
  o.max_num_iterations = iterations;
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(o, problem, params, &summary);
}

json model_json(const NaiveBayesClassifier::Model& m) {
  json j = {{"labels", m.labels}, {"components_per_label", m.sub}, {"mean", m.mean}, {"var", m.var}, {"log_prior", m.log_prior},
            {"temperature", m.temperature}, {"top_calibration", m.top_cal}};
  if (!m.top_map.empty()) j["top_map"] = m.top_map;
  if (!m.top_map_plain.empty()) j["top_map_plain"] = m.top_map_plain;
  if (!m.weights.empty()) j["logistic"] = {{"center", m.center}, {"scale", m.scale}, {"weights", m.weights}};
  return j;
}

// The multinomial logistic model of one attribute on faces `x` (feature vectors) with labels `y`
// (Ceres, L-BFGS): features standardised by their mean and standard deviation, a ridge of 1e-4
// (held-out NLL: 0.146 at 1e-3, 0.126 at 1e-4, 0.136 at 1e-5 with the default sets).
void fit_logistic(NaiveBayesClassifier::Model& m, const std::vector<std::vector<double>>& x, const std::vector<int>& y) {
  if (x.empty()) return;
  const size_t D = x[0].size(), K = m.labels.size();
  m.center.assign(D, 0);
  m.scale.assign(D, 0);
  for (const auto& v : x)
    for (size_t d = 0; d < D; ++d) m.center[d] += v[d] / double(x.size());
  for (const auto& v : x)
    for (size_t d = 0; d < D; ++d) m.scale[d] += (v[d] - m.center[d]) * (v[d] - m.center[d]) / double(x.size());
  for (double& s : m.scale) s = std::sqrt(s) + 1e-9;
  std::vector<std::vector<double>> xs;
  for (const auto& v : x) {
    std::vector<double> z(D);
    for (size_t d = 0; d < D; ++d) z[d] = (v[d] - m.center[d]) / m.scale[d];
    xs.push_back(std::move(z));
  }
  std::vector<double> w(K * (D + 1), 0.0);
  minimize(new SoftmaxNll(std::move(xs), y, int(K), 1e-4), w.data(), 2000);
  m.weights.assign(K, std::vector<double>(D + 1));
  for (size_t k = 0; k < K; ++k)
    for (size_t d = 0; d <= D; ++d) m.weights[k][d] = w[k * (D + 1) + d];
}
}  // namespace

double Calibration::p_correct(const Detection& d) const {
  auto x = detection_features(d);
  double z = 0;
  for (size_t k = 0; k < x.size(); ++k) z += det_weights[k] * x[k];
  return sigmoid(z);
}

std::array<double, kMarkerFeatures> marker_features(double f, double v, double r, double t) {
  return {1.0, f, v, r, f * r, v * r, t, t * r};
}

double Calibration::p_blocked(double f, double visible, double registered, double tint) const {
  auto x = marker_features(f, visible, registered, tint);
  double z = 0;
  for (size_t k = 0; k < x.size(); ++k) z += marker[k] * x[k];
  return std::clamp(sigmoid(z), 0.001, 0.999);
}

std::string Calibration::to_json() const {
  json j;
  j["format"] = "strata-perception-calibration-1";
  j["detection"] = {{"features", detection_feature_names()}, {"weights", det_weights},
                    {"fitted", det_fitted}};
  j["blocked_prior"] = blocked_prior;
  j["marker"] = {{"features", {"bias", "marker_fraction", "visible", "registered", "marker_fraction*registered", "visible*registered", "tint", "tint*registered"}}, {"weights", marker}, {"fitted", marker_fitted}};
  json a;
  for (int k = 0; k < kAttributes; ++k) a[attribute_name(Attribute(k))] = model_json(attributes.model(Attribute(k)));
  j["attributes"] = a;
  return j.dump(1);
}

Calibration Calibration::from_json(const std::string& text, const std::string& path) {
  Calibration c;
  try {
    json j = json::parse(text);
    if (j.value("format", "") != "strata-perception-calibration-1")
      throw PerceptionError(path, "not a strata perception calibration (format field)");
    auto w = j.at("detection").at("weights").get<std::vector<double>>();
    auto names = j.at("detection").at("features").get<std::vector<std::string>>();
    if (w.size() != size_t(kDetectionFeatures) || names.size() != w.size() ||
        !std::equal(names.begin(), names.end(), detection_feature_names().begin()))
      throw PerceptionError(path, "detection model: expected the " + std::to_string(kDetectionFeatures) +
                                      " features of this strata (recalibrate with 'strata calibrate')");
    std::copy(w.begin(), w.end(), c.det_weights.begin());
    c.det_fitted = j.at("detection").value("fitted", true);
    c.blocked_prior = j.at("blocked_prior").get<double>();
    if (j.contains("marker")) {
      auto mw = j.at("marker").at("weights").get<std::vector<double>>();
      if (mw.size() != 2 && mw.size() != 6 && mw.size() != size_t(kMarkerFeatures))  // 2, 6: older files
        throw PerceptionError(path, "marker model: expected " + std::to_string(kMarkerFeatures) + " weights");
      c.marker.fill(0.0);
      std::copy(mw.begin(), mw.end(), c.marker.begin());
      c.marker_fitted = j.at("marker").value("fitted", true);
    }
    std::array<NaiveBayesClassifier::Model, kAttributes> ms;
    for (int k = 0; k < kAttributes; ++k) {
      const json& m = j.at("attributes").at(attribute_name(Attribute(k)));
      auto& mk = ms[size_t(k)];
      mk.labels = m.at("labels").get<std::vector<std::string>>();
      mk.sub = m.value("components_per_label", 1);
      mk.mean = m.at("mean").get<std::vector<std::vector<double>>>();
      mk.var = m.at("var").get<std::vector<std::vector<double>>>();
      mk.log_prior = m.at("log_prior").get<std::vector<double>>();
      mk.temperature = m.at("temperature").get<double>();
      if (m.contains("top_calibration")) {
        auto pl = m.at("top_calibration").get<std::vector<double>>();
        if (pl.size() != 5) throw PerceptionError(path, "top_calibration must be [c, a, b, d0, d1]");
        std::copy(pl.begin(), pl.end(), mk.top_cal.begin());
      }
      if (m.contains("top_map")) {
        mk.top_map = m.at("top_map").get<std::vector<double>>();
        const size_t want = size_t(3 + 3 * kQuality) + 3 * mk.labels.size();
        if (mk.top_map.size() != want)
          throw PerceptionError(path, "top_map must have " + std::to_string(want) + " weights");
      }
      if (m.contains("top_map_plain")) {
        mk.top_map_plain = m.at("top_map_plain").get<std::vector<double>>();
        if (mk.top_map_plain.size() != mk.top_map.size())
          throw PerceptionError(path, "top_map_plain must have as many weights as top_map");
      }
      if (m.contains("logistic")) {
        const json& l = m.at("logistic");
        mk.center = l.at("center").get<std::vector<double>>();
        mk.scale = l.at("scale").get<std::vector<double>>();
        mk.weights = l.at("weights").get<std::vector<std::vector<double>>>();
        bool ok = mk.weights.size() == mk.labels.size() && mk.scale.size() == mk.center.size();
        for (const auto& w : mk.weights) ok = ok && w.size() == mk.center.size() + 1;
        for (double sc : mk.scale) ok = ok && sc > 0;
        if (!ok) throw PerceptionError(path, std::string("inconsistent logistic model for ") + attribute_name(Attribute(k)));
      }
      const size_t K = mk.labels.size() * size_t(std::max(1, mk.sub));
      if (mk.sub < 1 || mk.mean.size() != K || mk.var.size() != K || mk.log_prior.size() != K || !(mk.temperature > 0))
        throw PerceptionError(path, std::string("inconsistent model for ") + attribute_name(Attribute(k)));
    }
    c.attributes = NaiveBayesClassifier(std::move(ms));
  } catch (const json::exception& e) {
    throw PerceptionError(path, std::string("bad calibration JSON: ") + e.what());
  }
  return c;
}

Calibration Calibration::load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw PerceptionError(path, "cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  return from_json(ss.str(), path);
}

void Calibration::save(const std::string& path) const {
  std::ofstream out(path, std::ios::binary);
  out << to_json() << "\n";
  if (!out) throw PerceptionError(path, "cannot write file");
}

void label_scene(const Table& world, const Catalogue& cat, const RenderedScene& scene, const std::vector<Detection>& dets,
                 const cv::Mat& image, CalibrationSet& out) {
  out.scenes += 1;
  out.true_tags += int(scene.blocks.size());
  const std::string noise = noise_to_string(scene.noise);
  for (const Detection& d : dets) {
    const TrueBlock* match = nullptr;
    for (const TrueBlock& b : scene.blocks) {
      if (b.id != d.id) continue;
      double cx = 0, cy = 0;
      for (auto& p : b.tag_corners) cx += p[0] / 4, cy += p[1] / 4;
      if (std::hypot(cx - d.center[0], cy - d.center[1]) < std::max(3.0, 0.5 * d.size_px)) match = &b;
    }
    out.detections.push_back({d, match != nullptr, noise});
    if (!match) continue;
    const Block& info = *cat.find(d.id);
    FaceSample fs;
    fs.feats = face_features(extract_face(image, d.H, world), world);
    fs.label[0] = cat.index_of(0, info.color);
    fs.label[1] = match->distractor ? int(cat.materials.size()) : cat.index_of(1, info.material);
    fs.label[2] = cat.index_of(2, info.shape);
    fs.noise = noise;
    out.faces.push_back(std::move(fs));
  }
}

namespace {
// The seen sites of a scene on which no block stands, with their marker fraction (the camera
// the robot believes in: the nominal one) and whether a marker is there.
void label_sites(const Table& world, const Catalogue& cat, const RenderedScene& scene, const std::vector<Detection>& dets,
                 CalibrationSet& out) {
  std::vector<Detection> faces;  // as the pipeline: every detection of a catalogue id
  for (const Detection& d : dets)
    if (cat.find(d.id)) faces.push_back(d);
  const Camera reg = register_on_sites(world, scene.image, scene.nominal_camera, faces);
  for (const Site& s : world.sites) {
    bool occupied = false;
    for (const TrueBlock& b : scene.blocks) occupied = occupied || b.site == s.name;
    if (occupied) continue;
    auto v = site_view(world, scene.image, reg, s.name, faces);
    if (!v) continue;
    bool blocked = std::find(scene.blocked.begin(), scene.blocked.end(), s.name) != scene.blocked.end();
    out.sites.push_back({v->marker_fraction, v->visible, v->registered, v->tint, blocked ? 1 : 0, noise_to_string(scene.noise)});
  }
}
}  // namespace

CalibrationSet make_calibration_set(const Table& world, const Catalogue& cat, const Detector& det,
                                    const CalibrationSetOptions& opts) {
  const auto& knobs = noise_knobs();
  std::vector<CalibrationSet> per_scene(size_t(std::max(0, opts.scenes)));
  std::mutex mu;
  int done = 0;
  auto one = [&](int i) {
    cv::RNG rng(opts.seed * 1000003ull + uint64_t(i) * 7919ull + 17);
    SceneSpec spec;
    // Scenes as the block world's tasks make them: half are workspace scenes of a task with two
    // spares (22 blocks, 5 of them distractors, 2 of those look-alikes: a faint texture of a
    // material), a quarter workspace scenes of a plain task (12 blocks, 3 plain distractors), a
    // quarter state scenes (towers on sites). What a probability means depends on the mix: a
    // face read as stone is right less often where more distractors imitate stone.
    spec.kind = i % 4 == 3 ? SceneKind::state : SceneKind::workspace;
    const bool crowded = !opts.plain && (i % 4 == 1 || i % 4 == 2);
    const size_t nb = crowded ? 22 : 12, nd = crowded ? 5 : 3;
    std::vector<int> ids(cat.blocks.size());
    std::iota(ids.begin(), ids.end(), 0);
    for (size_t k = 0; k < nb; ++k) std::swap(ids[k], ids[size_t(rng.uniform(int(k), int(ids.size())))]);
    spec.task.blocks.assign(ids.begin(), ids.begin() + long(nb));
    spec.task.distractors.assign(ids.begin() + long(nb - nd), ids.begin() + long(nb));
    for (size_t k = 0; crowded && k < 2; ++k)
      spec.task.lookalikes.push_back({spec.task.distractors[k],
                                      cat.materials[size_t(rng.uniform(0, int(cat.materials.size())))],
                                      rng.uniform(0.25, 0.5)});
    std::vector<std::string> sites;
    for (const Site& s : world.sites) sites.push_back(s.name);
    for (size_t k = 0; k < sites.size(); ++k) std::swap(sites[k], sites[size_t(rng.uniform(int(k), int(sites.size())))]);
    size_t next = 0, b = 0;
    if (spec.kind == SceneKind::state) {
      for (int t = 0; t < 3 && b < spec.task.blocks.size(); ++t) {
        Task::Stack tw{sites[next++], {}};
        int h = rng.uniform(1, int(world.levels.size()) + 1);
        for (int k = 0; k < h && b < spec.task.blocks.size(); ++k) tw.blocks.push_back(spec.task.blocks[b++]);
        spec.task.state.push_back(tw);
      }
    }
    int nblocked = rng.uniform(0, 3);
    for (int k = 0; k < nblocked; ++k) {
      spec.task.blocked.push_back(sites[next++]);
      // markers plain, faint or partly hidden, one in three each (as tasks with spares have them)
      Task::Marker m;
      m.site = spec.task.blocked.back();
      switch (rng.uniform(0, 3)) {
        case 0: break;
        case 1: m.alpha = rng.uniform(0.25, 0.5); break;
        default: m.hidden = rng.uniform(0.4, 0.75), m.angle = rng.uniform(0.0, 6.283185307179586);
      }
      spec.task.markers.push_back(m);
    }
    // One knob in half the scenes (as a sweep of one knob sees them), two or three otherwise.
    int nk = rng.uniform(0, 2) ? 1 : rng.uniform(2, 4);
    for (int k = 0; k < nk; ++k)
      set_noise(spec.noise, knobs[size_t(rng.uniform(0, int(knobs.size()) - 1))], rng.uniform(0.0, opts.max_level));
    spec.noise.clutter = opts.clutter;
    RenderedScene scene = render_scene(world, cat, spec, opts.seed * 7777ull + uint64_t(i));
    auto dets = det.detect(scene.image, scene.camera);
    label_scene(world, cat, scene, dets, scene.image, per_scene[size_t(i)]);
    label_sites(world, cat, scene, dets, per_scene[size_t(i)]);
    std::lock_guard<std::mutex> lock(mu);
    ++done;
    if (opts.progress) opts.progress(done, opts.scenes);
  };
  // Scenes are independent and each has its own seed: the set is the same for any thread count.
  const int nt = std::max(1, std::min(opts.threads > 0 ? opts.threads : int(std::thread::hardware_concurrency()),
                                      std::max(1, opts.scenes)));
  std::exception_ptr error;
  std::vector<std::thread> workers;
  for (int t = 0; t < nt; ++t)
    workers.emplace_back([&, t] {
      try {
        for (int i = t; i < opts.scenes; i += nt) one(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        if (!error) error = std::current_exception();
      }
    });
  for (auto& w : workers) w.join();
  if (error) std::rethrow_exception(error);
  CalibrationSet set;
  for (CalibrationSet& s : per_scene) {
    set.scenes += s.scenes;
    set.true_tags += s.true_tags;
    set.detections.insert(set.detections.end(), std::make_move_iterator(s.detections.begin()),
                          std::make_move_iterator(s.detections.end()));
    set.faces.insert(set.faces.end(), std::make_move_iterator(s.faces.begin()), std::make_move_iterator(s.faces.end()));
    set.sites.insert(set.sites.end(), s.sites.begin(), s.sites.end());
  }
  return set;
}

namespace {
// The conditional top-label map of attribute `a` (at the model's temperature) on `faces`; empty
// when they hold fewer than 60 wrong or right top labels.
std::vector<double> fit_top_map(const NaiveBayesClassifier& cls, Attribute a, const std::vector<FaceSample>& faces) {
  const auto& m = cls.model(a);
  std::vector<std::vector<double>> px;
  std::vector<int> py;
  for (const FaceSample& f : faces) {
    auto p = softmax(cls.scores(a, f.feats), m.temperature);
    size_t top = size_t(std::max_element(p.begin(), p.end()) - p.begin());
    double q = std::clamp(p[top], 1e-12, 1 - 1e-12);
    px.push_back(NaiveBayesClassifier::Model::top_map_features(q, f.feats.quality, top, p.size()));
    py.push_back(int(top) == f.label[size_t(a)]);
  }
  // The map's parameters (18 + 3 per label) need enough errors to be fitted: with fewer than 60
  // wrong top labels (or right ones) the temperature alone is kept. A small ridge keeps the
  // quality terms from running off where few faces are wrong.
  const long right = std::count(py.begin(), py.end(), 1), wrong = long(py.size()) - right;
  if (right < 60 || wrong < 60) return {};
  std::vector<double> w(px[0].size(), 0.0);
  w[1] = 1, w[2] = 1;
  minimize(new LogisticNll(px, py, 1e-5), w.data(), 1000);
  return w;
}
}  // namespace

Calibration fit_calibration(const Table& world, const Catalogue& cat, const CalibrationSet& train,
                            const CalibrationSet& fit, const CalibrationSet* fit_plain) {
  (void)world;
  Calibration c;
  // Attribute classifier on the training faces.
  std::vector<FaceFeatures> feats;
  std::array<std::vector<int>, kAttributes> labels;
  for (const FaceSample& f : train.faces) {
    feats.push_back(f.feats);
    for (int a = 0; a < kAttributes; ++a) labels[size_t(a)].push_back(f.label[size_t(a)]);
  }
  auto materials = cat.materials;
  materials.push_back("none");
  c.attributes = NaiveBayesClassifier::fit(feats, labels, {cat.colors, materials, cat.shapes});
  // Materials: a multinomial logistic model on the same faces replaces the Gaussians' scores.
  {
    std::vector<std::vector<double>> x;
    for (const FaceFeatures& f : feats) x.push_back(f.f[size_t(Attribute::material)]);
    fit_logistic(c.attributes.model(Attribute::material), x, labels[size_t(Attribute::material)]);
  }
  // Temperatures on the held-apart faces.
  for (int a = 0; a < kAttributes; ++a) {
    std::vector<std::vector<double>> s;
    std::vector<int> y;
    std::vector<std::array<double, kQuality>> quality;
    for (const FaceSample& f : fit.faces) {
      s.push_back(c.attributes.scores(Attribute(a), f.feats));
      y.push_back(f.label[size_t(a)]);
      quality.push_back(f.feats.quality);
    }
    double tau = 0;
    if (!s.empty()) minimize(new TemperatureNll(s, y), &tau);
    auto& m = c.attributes.model(Attribute(a));
    m.temperature = std::exp(tau);
    // The top label's map at that temperature, on the same faces, and on plain tasks' faces.
    m.top_map = fit_top_map(c.attributes, Attribute(a), fit.faces);
    if (fit_plain && !m.top_map.empty()) m.top_map_plain = fit_top_map(c.attributes, Attribute(a), fit_plain->faces);
  }
  // Detection correctness on both sets' detections.
  std::vector<std::vector<double>> x;
  std::vector<int> y;
  for (const CalibrationSet* set : {&train, &fit})
    for (const DetectionSample& d : set->detections) {
      auto f = detection_features(d.det);
      x.emplace_back(f.begin(), f.end());
      y.push_back(d.correct);
    }
  if (!x.empty()) {
    std::array<double, kDetectionFeatures> w = c.det_weights;
    minimize(new LogisticNll(x, y), w.data());
    c.det_weights = w;
    c.det_fitted = true;
  }
  // The obstacle-marker model on both sets' seen, empty sites (needs both outcomes).
  std::vector<std::vector<double>> sx;
  std::vector<int> sy;
  for (const CalibrationSet* set : {&train, &fit})
    for (const SiteSample& s : set->sites) {
      auto f = marker_features(s.marker_fraction, s.visible, s.registered, s.tint);
      sx.emplace_back(f.begin(), f.end());
      sy.push_back(s.blocked);
    }
  const long blocked = std::count(sy.begin(), sy.end(), 1);
  if (blocked > 0 && blocked < long(sy.size())) {
    std::array<double, kMarkerFeatures> w = c.marker;
    // A weak prior (weights of order 10, not the 1e-3 ridge of the other fits): the marker and
    // the registration separate the sites well, and a strong ridge would flatten the model.
    minimize(new LogisticNll(sx, sy, 1.0 / (100.0 * double(sx.size()))), w.data());
    c.marker = w;
    c.marker_fitted = true;
  }
  return c;
}

double nll(const std::vector<double>& p, const std::vector<int>& y) {
  double s = 0;
  for (size_t i = 0; i < p.size(); ++i) s -= y[i] ? std::log(clampp(p[i])) : std::log(1 - clampp(p[i]));
  return p.empty() ? 0 : s / double(p.size());
}

namespace {
std::vector<std::array<double, 3>> equal_mass_bins(const std::vector<double>& p, const std::vector<int>& y, int bins) {
  std::vector<size_t> idx(p.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::stable_sort(idx.begin(), idx.end(), [&](size_t a, size_t b) { return p[a] < p[b]; });
  std::vector<std::array<double, 3>> out;  // mean p, frequency, count
  const size_t n = p.size();
  bins = std::max(1, std::min<int>(bins, int(n)));
  for (int b = 0; b < bins && n; ++b) {
    size_t lo = n * size_t(b) / size_t(bins), hi = n * size_t(b + 1) / size_t(bins);
    double sp = 0, sy = 0;
    for (size_t i = lo; i < hi; ++i) sp += p[idx[i]], sy += y[idx[i]];
    double m = double(hi - lo);
    if (m > 0) out.push_back({sp / m, sy / m, m});
  }
  return out;
}
}  // namespace

double ece_equal_mass(const std::vector<double>& p, const std::vector<int>& y, int bins) {
  double e = 0;
  for (auto& b : equal_mass_bins(p, y, bins)) e += b[2] / double(p.size()) * std::abs(b[0] - b[1]);
  return e;
}

cv::Mat reliability_diagram(const std::string& title, const std::vector<double>& before, const std::vector<double>& after,
                            const std::vector<int>& y, int bins) {
  const int W = 420, M = 50, P = W - 2 * M;
  PngChart c(W, W, M, M, P, P, 1);
  c.frame(1);
  cv::line(c.img, c.pt(0, 0), c.pt(1, 1), cv::Scalar(160, 160, 160), 1, cv::LINE_AA);
  for (int k = 1; k < 10; ++k) {
    cv::line(c.img, c.pt(k / 10.0, 0), c.pt(k / 10.0, 0.015), cv::Scalar(0, 0, 0));
    cv::line(c.img, c.pt(0, k / 10.0), c.pt(0.015, k / 10.0), cv::Scalar(0, 0, 0));
  }
  auto series = [&](const std::vector<double>& p, cv::Scalar col, int row, const char* name) {
    std::vector<std::pair<double, double>> xy;
    for (const auto& b : equal_mass_bins(p, y, bins)) xy.emplace_back(b[0], b[1]);
    c.series(xy, 4, col);
    char buf[96];
    std::snprintf(buf, sizeof buf, "%s: ECE %.3f  NLL %.3f", name, ece_equal_mass(p, y, bins), nll(p, y));
    c.text(buf, {M + 8, M + 18 + 18 * row}, 0.45, col);
  };
  if (!before.empty()) series(before, cv::Scalar(40, 40, 220), 0, "before");
  if (!after.empty()) series(after, cv::Scalar(200, 90, 20), 1, "after");
  c.text(title, {M, 30}, 0.55);
  c.text("predicted probability (equal-mass bins)", {M + 40, W - 15}, 0.42);
  c.text("observed", {4, M + P / 2}, 0.42);
  return c.img;
}

cv::Mat recall_chart(const std::vector<std::string>& knobs, const std::vector<double>& levels,
                     const std::vector<std::vector<double>>& recall) {
  // Recall against level, one line per knob.
  const int W = 560, H = 380, M = 50;
  const double lmax = levels.empty() ? 0 : *std::max_element(levels.begin(), levels.end());
  PngChart c(W, H, M, M, W - 2 * M - 90, H - 2 * M, std::max(1e-9, lmax));
  c.frame(lmax);
  for (double lv : levels) {
    cv::line(c.img, c.pt(lv, 0), c.pt(lv, 0) + cv::Point(0, 4), cv::Scalar(0, 0, 0));
    char buf[16];
    std::snprintf(buf, sizeof buf, "%g", lv);
    c.text(buf, c.pt(lv, 0) + cv::Point(-4, 18), 0.4);
  }
  for (double y : {0.0, 0.5, 1.0}) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%.1f", y);
    c.text(buf, c.pt(0, y) + cv::Point(-30, 4), 0.4);
  }
  c.text("noise level", c.pt(lmax / 2, 0) + cv::Point(-40, 36), 0.45);
  for (size_t k = 0; k < knobs.size() && k < recall.size(); ++k) {
    cv::Scalar col((k * 97) % 200, (k * 53 + 80) % 200, (k * 151 + 40) % 220);
    std::vector<std::pair<double, double>> xy;
    for (size_t j = 0; j < levels.size() && j < recall[k].size(); ++j) xy.emplace_back(levels[j], recall[k][j]);
    c.series(xy, 3, col);
    c.text(knobs[k], {W - M - 80, M + 16 * int(k)}, 0.45, col);
  }
  c.text("detection recall vs noise level", {M, 30}, 0.55);
  return c.img;
}

std::vector<Reliability> reliability(const Calibration& c, const CalibrationSet& set, bool plain) {
  std::vector<Reliability> out;
  Reliability det{"detection", {}, {}, {}, {}};
  for (const DetectionSample& d : set.detections) {
    // Before calibration: the detector is trusted, less so per corrected bit.
    det.p_raw.push_back(std::max(0.5, 0.99 - 0.2 * d.det.hamming));
    det.p_cal.push_back(c.p_correct(d.det));
    det.y.push_back(d.correct);
    det.noise.push_back(d.noise);
  }
  out.push_back(det);
  for (int a = 0; a < kAttributes; ++a) {
    Reliability r{attribute_name(Attribute(a)), {}, {}, {}, {}};
    const auto& m = c.attributes.model(Attribute(a));
    for (const FaceSample& f : set.faces) {
      auto s = c.attributes.scores(Attribute(a), f.feats);
      auto raw = softmax(s, 1.0), cal = m.probabilities(s, f.feats.quality, plain);
      size_t top = size_t(std::max_element(cal.begin(), cal.end()) - cal.begin());
      r.p_raw.push_back(raw[top]);
      r.p_cal.push_back(cal[top]);
      r.y.push_back(int(top) == f.label[size_t(a)]);
      r.noise.push_back(f.noise);
    }
    out.push_back(r);
  }
  if (!set.sites.empty()) {
    Reliability b{"blocked", {}, {}, {}, {}};
    const Calibration before;  // the marker model before fitting
    for (const SiteSample& s : set.sites) {
      b.p_raw.push_back(before.p_blocked(s.marker_fraction, s.visible, s.registered, s.tint));
      b.p_cal.push_back(c.p_blocked(s.marker_fraction, s.visible, s.registered, s.tint));
      b.y.push_back(s.blocked);
      b.noise.push_back(s.noise);
    }
    out.push_back(b);
  }
  return out;
}

}  // namespace strata::perception
