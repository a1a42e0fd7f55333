// strata/perception/perception.hpp — the whole perception chain, image to weighted atoms.
//
// Example:
//   Perceiver perc(world::default_data_dir());   // catalogue, world, default calibration
//   SceneResult r = perc.perceive(image);        // image: cv::Mat (BGR or grey)
//   std::cout << to_problog(r.grounding);
// Each stage is also callable on its own (detect.hpp, attributes.hpp, calibrate.hpp, ground.hpp),
// and perceive_detections() takes detections (and optionally distributions) made elsewhere.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "strata/perception/attributes.hpp"
#include "strata/perception/calibrate.hpp"
#include "strata/perception/detect.hpp"
#include "strata/perception/ground.hpp"
#include "strata/perception/render.hpp"
#include "strata/perception/world.hpp"

namespace strata::perception {

/// Which scenes the attribute probabilities are calibrated for (a property of the scenes, not of
/// one image): `spares`, tasks with spare blocks and look-alike distractors as
/// generate_repetition(..., spares) makes them (the calibration's default population); `plain`,
/// tasks whose distractors are all plain (no face imitates a material).
enum class Population { spares, plain };
/// "spares" or "plain"; throws std::invalid_argument naming any other text.
Population parse_population(const std::string& text);

struct PerceiveOptions {
  GroundingMode mode = GroundingMode::perceived;
  bool state = true;
  DetectorOptions detector;
  Population population = Population::spares;
  /// The predicates of the atoms of an object's presence and of a blocked place (a task folder's
  /// task.json facts.object and facts.blocked: Perceiver(dir) sets them from the folder).
  std::string object_predicate = "block", blocked_predicate = "blocked";
};

struct SceneResult {
  std::vector<PerceivedBlock> blocks;  ///< every detection of a catalogue id, never thresholded
  std::vector<SiteObservation> sites;
  Grounding grounding;
};

/// The task folder `dir` names: `dir` itself when it holds world.json (a task folder), else
/// dir/block_assembly (a data folder, such as world::default_data_dir()).
std::string task_folder(const std::string& dir);

class Perceiver {
 public:
  /// Loads world.json, catalogue.json and calibration.json from the task folder `dir` names
  /// (task_folder(): a task folder, or a data folder holding block_assembly/);
  /// `calibration_path` (when not empty) replaces the folder's calibration. When the folder has
  /// a task.json, its facts name the atoms' predicates (opts' object and blocked predicates).
  explicit Perceiver(const std::string& dir, const std::string& calibration_path = "",
                     PerceiveOptions opts = {});
  Perceiver(Table world, Catalogue cat, Calibration cal, PerceiveOptions opts = {});
  Perceiver(const Perceiver&) = delete;
  Perceiver& operator=(const Perceiver&) = delete;

  /// The whole chain on one image taken by `cam` (default: the world's camera). Thread-safe.
  SceneResult perceive(const cv::Mat& image) const { return perceive(image, world_.camera); }
  SceneResult perceive(const cv::Mat& image, const Camera& cam) const;
  /// From detections made elsewhere: locates those not yet located (Detection::located; clear it
  /// to locate again with `cam`), classifies attributes from `image` (when not
  /// empty and `dists` is empty), calibrates and grounds. `dists`, when given, has one entry per
  /// detection and replaces the built-in classifier.
  SceneResult perceive_detections(const cv::Mat& image, const Camera& cam, std::vector<Detection> dets,
                                  const std::vector<std::array<Distribution, kAttributes>>& dists = {}) const;
  /// Obstacle markers: p_blocked per site from the marker colour in the site's image region and
  /// the share of it no face of `occluders` covers (Calibration::p_blocked; at most 0.02 where
  /// one of `dets` stands; perceive passes those with p_correct >= 0.5, and every detection of a
  /// catalogue id as occluders). Sites out of view get the calibration's blocked_prior. The
  /// three-argument form takes `dets` as the occluders.
  std::vector<SiteObservation> observe_sites(const cv::Mat& image, const Camera& cam,
                                             const std::vector<Detection>& dets) const;
  std::vector<SiteObservation> observe_sites(const cv::Mat& image, const Camera& cam, const std::vector<Detection>& dets,
                                             const std::vector<Detection>& occluders) const;

  const Table& world() const { return world_; }
  const Catalogue& catalogue() const { return cat_; }
  const Calibration& calibration() const { return cal_; }
  const Detector& detector() const { return *det_; }
  PerceiveOptions& options() { return opts_; }

 private:
  Table world_;
  Catalogue cat_;
  Calibration cal_;
  PerceiveOptions opts_;
  std::unique_ptr<Detector> det_;
};

}  // namespace strata::perception
