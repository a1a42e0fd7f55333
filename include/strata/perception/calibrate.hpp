// strata/perception/calibrate.hpp — calibrated confidences (fitted with Ceres) and their metrics.
//
// Detection correctness: p = sigmoid(w . detection_features(d)), fitted by maximum likelihood on
// rendered scenes whose near-miss clutter supplies the wrong detections. Attributes: the naive
// Bayes classifier (fitted on the training faces), then per attribute a temperature and a beta
// calibration of the top label (a three-parameter Platt scaling), fitted on separate faces. Example:
//   CalibrationSet train = make_calibration_set(world, cat, {.scenes = 60, .seed = 1});
//   Calibration c = fit_calibration(train, fit_set);  // Ceres
//   c.save("calibration.json");
//   double p = c.p_correct(detection);
#pragma once

#include <array>
#include <optional>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "strata/perception/attributes.hpp"
#include "strata/perception/detect.hpp"
#include "strata/perception/render.hpp"

namespace strata::perception {

/// The detection features the correctness model uses: 1, margin/50, [hamming = 1], [hamming = 2],
/// log(size_px/30), margin/50 * [hamming > 0].
inline constexpr int kDetectionFeatures = 6;
std::array<double, kDetectionFeatures> detection_features(const Detection& d);
/// Their names, as written in calibration JSON.
const std::array<const char*, kDetectionFeatures>& detection_feature_names();

/// The obstacle-marker model's features of a seen site: 1, f, v, r, f r, v r, t, t r (marker
/// fraction, visible share, registration, tint: SiteView). The products let the marker's colour
/// count for more where the site is seen where it is expected; the tint sees faint markers that
/// no pixel of which passes the marker-colour test.
inline constexpr int kMarkerFeatures = 8;
std::array<double, kMarkerFeatures> marker_features(double marker_fraction, double visible, double registered,
                                                    double tint = 0);

struct Calibration {
  /// Logistic weights of detection_features; overwritten by fitting or loading.
  std::array<double, kDetectionFeatures> det_weights{2.0, 0.0, -2.0, -4.0, 0.0, 0.0};
  bool det_fitted = false;
  NaiveBayesClassifier attributes;
  double blocked_prior = 0.3;  ///< P(blocked(S)) when site S cannot be seen
  /// P(blocked(S)) of a seen site from the fraction f of its region in the obstacle marker's
  /// colour, the share v of that region no detected block's face covers and the site's
  /// registration r (SiteView): sigmoid(marker . marker_features(f, v, r)),
  /// fitted on the calibration sets' sites (the initial values are the model before fitting,
  /// used by calibration files that lack it; files with two weights predate v and r). A site in
  /// full view, where it is expected, without the marker's colour is confidently free; one
  /// hidden behind blocks or seen through a camera that is not where it is believed to be stays
  /// near the rate of markers missed that way.
  std::array<double, kMarkerFeatures> marker{-2.52, 14.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  bool marker_fitted = false;

  double p_correct(const Detection& d) const;
  double p_blocked(double marker_fraction, double visible = 1, double registered = 0, double tint = 0) const;
  /// JSON round trip; load throws PerceptionError naming the path.
  std::string to_json() const;
  static Calibration from_json(const std::string& text, const std::string& path = "");
  static Calibration load(const std::string& path);
  void save(const std::string& path) const;
};

/// One detection of a rendered scene with its label (same id as a true block at that place).
struct DetectionSample {
  Detection det;
  bool correct = false;
  std::string noise;  ///< noise_to_string of its scene
};
/// One correctly identified block's face with its true attribute labels (indices into the
/// classifier's labels: catalogue order, materials "none" last for distractors).
struct FaceSample {
  FaceFeatures feats;
  std::array<int, kAttributes> label{};
  std::string noise;  ///< noise_to_string of its scene
};
/// A seen site of a rendered scene with no block on it: its marker-colour fraction and whether
/// an obstacle marker stands there.
struct SiteSample {
  double marker_fraction = 0;
  double visible = 1;     ///< share of the site's region not covered by a detected block's face
  double registered = 0;  ///< SiteView::registered
  double tint = 0;        ///< SiteView::tint
  int blocked = 0;
  std::string noise;      ///< noise_to_string of its scene
};

struct CalibrationSet {
  std::vector<DetectionSample> detections;
  std::vector<FaceSample> faces;
  std::vector<SiteSample> sites;
  int scenes = 0, true_tags = 0;  ///< true blocks rendered (for recall)
};

struct CalibrationSetOptions {
  int scenes = 40;
  uint64_t seed = 1;
  double max_level = 3;  ///< each scene draws 1-3 knobs at random levels up to this
  double clutter = 3;    ///< clutter level (near-miss cards give the negatives)
  int threads = 0;        ///< scenes rendered and detected in parallel (0: one per core)
  /// Plain tasks' scenes only: 12 blocks with plain distractors (three workspace scenes in four,
  /// the rest state scenes), for the plain population's maps (Model::top_map_plain).
  bool plain = false;
  /// Called after each scene with (done, total), under a lock; may be empty.
  std::function<void(int, int)> progress;
};

/// Renders scenes with mixed random noise (alternating workspace and state scenes with random
/// tasks), detects, and labels every detection against the ground truth. Deterministic by seed.
CalibrationSet make_calibration_set(const Table& world, const Catalogue& cat, const Detector& det,
                                    const CalibrationSetOptions& opts);
/// Labels of one rendered scene (used by make_calibration_set and the benchmarks).
void label_scene(const Table& world, const Catalogue& cat, const RenderedScene& scene,
                 const std::vector<Detection>& dets, const cv::Mat& image, CalibrationSet& out);

/// Fits the classifier on `train` and the detection model and temperatures on `fit` (Ceres);
/// with `fit_plain` (a set made with CalibrationSetOptions::plain) also the attributes' maps for
/// plain tasks (Model::top_map_plain).
Calibration fit_calibration(const Table& world, const Catalogue& cat, const CalibrationSet& train,
                            const CalibrationSet& fit, const CalibrationSet* fit_plain = nullptr);

/// The camera re-registered on the sites' drawn outlines, for where it is not what it is believed
/// to be (pose jitter, another focal length). Registration is that of SiteView::registered,
/// over the outline points no face of `occluders` covers. `cam` itself when the whole grid lines
/// up already (80% of the outline points seen register at least half as well as the best tenth
/// of them). Otherwise: 1. a focal length (k * fx, k from 1 down to 0.64) and an image
/// translation within one site's projected size, coarse then fine; 2. the translation as a move
/// of the camera's look-at point instead (a pan or tilt also turns and foreshortens the grid);
/// the best camera is kept when it registers the outlines by more than 0.05 better than `cam` and
/// the whole grid lines up under it; otherwise `cam`.
Camera register_on_sites(const Table& world, const cv::Mat& image, const Camera& cam,
                         const std::vector<Detection>& occluders);

/// The fraction of the central region of `site` (its disc of 0.4 site sizes, projected with
/// `cam`) whose pixels have the obstacle marker's colour; nullopt when the site is out of view
/// or the image is not BGR.
std::optional<double> site_marker_fraction(const Table& world, const cv::Mat& image, const Camera& cam,
                                           const std::string& site);
/// What the image shows of a site: the marker fraction as above, and the share of the same region
/// that no face of `occluders` covers (each detection's face: its tag's quad scaled to the
/// world's face layout, tag_fraction and tag_center); nullopt as above.
struct SiteView {
  double marker_fraction = 0, visible = 1;
  /// How well the site's drawn outline lies where its square projects: (table - outline) /
  /// (table + 1) in grey levels along the edges, where no face covers them (0 when too little
  /// of the outline is seen); drops when the camera is not where it is believed to be.
  double registered = 0;
  /// How far the disc's uncovered pixels lean from the site square's own colour (seen in its
  /// corners, outside the disc) towards the marker's: the median red-blue difference over the
  /// disc minus the corners', over the marker's excess in the world's colours (about 1 for a
  /// plain marker, its opacity for a faint one, 0 for a free site).
  double tint = 0;
};
std::optional<SiteView> site_view(const Table& world, const cv::Mat& image, const Camera& cam, const std::string& site,
                                  const std::vector<Detection>& occluders);

/// Metrics of probabilities `p` for binary outcomes `y`.
double nll(const std::vector<double>& p, const std::vector<int>& y);
/// Expected calibration error with `bins` equal-mass bins (sorted by p).
double ece_equal_mass(const std::vector<double>& p, const std::vector<int>& y, int bins = 10);
/// A reliability diagram (mean predicted vs observed frequency per equal-mass bin, before and
/// after) as a PNG image (BGR). Nothing is written; the caller saves it.
cv::Mat reliability_diagram(const std::string& title, const std::vector<double>& before,
                            const std::vector<double>& after, const std::vector<int>& y, int bins = 10);
/// Detection recall against noise level, one line per knob (`recall[k][j]`: knob k at
/// levels[j]), as a PNG image (BGR) (strata perception-report's recall.png). Nothing is written.
cv::Mat recall_chart(const std::vector<std::string>& knobs, const std::vector<double>& levels,
                     const std::vector<std::vector<double>>& recall);

/// Calibration report of a set under `c`: per target ("detection", "color", "material", "shape")
/// the predicted probabilities of the top label / detection and whether it was right.
struct Reliability {
  std::string target;
  std::vector<double> p_raw, p_cal;
  std::vector<int> y;
  std::vector<std::string> noise;  ///< each sample's scene noise (noise_to_string)
};
std::vector<Reliability> reliability(const Calibration& c, const CalibrationSet& set, bool plain = false);

}  // namespace strata::perception
