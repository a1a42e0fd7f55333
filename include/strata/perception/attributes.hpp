// strata/perception/attributes.hpp — block attributes perceived from appearance (perception hooks).
//
// The tag gives identity and where to look: the face around it is rectified through the tag's
// homography into a canonical patch, from which each attribute takes its own features (colour:
// colour statistics; material: texture statistics; shape: how the face's corners are filled).
// A classifier returns a categorical distribution over the catalogue's values plus "none" (for
// materials: a plain distractor). The built-in classifier is a Gaussian naive Bayes model fitted on
// rendered faces for colour and shape, and a multinomial logistic model for materials (whose
// features include the sensor noise and JPEG blockiness the texture is seen through); any other
// classifier can be plugged in through AttributeClassifier. Example:
//   FacePatch face = extract_face(image, detection.H, world);
//   auto feats = face_features(face);
//   Distribution d = model.classify(Attribute::material, feats);   // d.p[k] for model.labels(...)
#pragma once

#include <array>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "strata/perception/world.hpp"

namespace strata::perception {

enum class Attribute { color = 0, material = 1, shape = 2 };
inline constexpr int kAttributes = 3;
const char* attribute_name(Attribute a);  ///< "color", "material", "shape"

/// A categorical distribution: p[i] is the probability of labels[i]; sums to 1.
struct Distribution {
  std::vector<std::string> labels;
  std::vector<double> p;
  /// Index of the most probable label.
  size_t argmax() const;
};

/// The rectified front face of a block: `bgr` is size x size pixels, face units [0,1]^2.
struct FacePatch {
  cv::Mat bgr;
  double white = 255, black = 0;  ///< grey levels of the tag's white border and black square
  /// The sensor noise (grey levels, standard deviation) estimated in the image around the face.
  double noise = 0;
  /// JPEG blockiness around the face: log of the mean grey step across the image's 8x8 block
  /// boundaries over the mean step elsewhere (steps of at most 6 levels; about 0 uncompressed).
  double blockiness = 0;
  /// The tag's black square's side in image pixels (from the homography).
  double tag_px = 0;
};

/// Rectifies the face around a tag with homography `H` (tag coords -> image px). Pixels outside
/// the image are black. `size` is the patch side in pixels.
FacePatch extract_face(const cv::Mat& image, const std::array<double, 9>& H, const Table& world, int size = 64);

/// Feature vectors per attribute, computed from a face patch.
struct FaceFeatures {
  std::array<std::vector<double>, kAttributes> f;
  /// How well the face is seen (for calibration): the tag's contrast (white - black) / 255, its
  /// edge sharpness (mean gradient over the tag relative to that contrast), the sensor noise
  /// around the face (grey levels / 10), the image's JPEG blockiness there, and the tag's size
  /// (log(tag_px / 30)): what the image says of the conditions the face is seen in.
  std::array<double, 5> quality{};
};
inline constexpr int kQuality = 5;
FaceFeatures face_features(const FacePatch& face, const Table& world);

/// The hook: anything that maps an attribute and a face's features (or the face itself) to a
/// distribution over `labels(attr)`.
class AttributeClassifier {
 public:
  virtual ~AttributeClassifier() = default;
  virtual const std::vector<std::string>& labels(Attribute a) const = 0;
  virtual Distribution classify(Attribute a, const FaceFeatures& feats) const = 0;
};

/// Gaussian naive Bayes per attribute, with a temperature on the log-likelihoods and a beta
/// calibration of the top label (both set by calibration). Labels: the catalogue's values, plus "none" for materials.
class NaiveBayesClassifier : public AttributeClassifier {
 public:
  /// Each label is a mixture of `sub` Gaussian components (materials: one per colour, since a
  /// texture's statistics depend on the colour under it); component j of label k is k * sub + j.
  struct Model {
    std::vector<std::string> labels;
    int sub = 1;
    std::vector<std::vector<double>> mean, var;  ///< [component][feature]
    std::vector<double> log_prior;               ///< [component]
    double temperature = 1.0;
    /// Beta calibration of the top label q after the temperature (Kull et al. 2017, a Platt
    /// scaling with separate slopes), shifted by the face's quality:
    /// q' = sigmoid(c + a log q - b log(1 - q) + d0 quality[0] + d1 quality[1]),
    /// top_cal = {c, a, b, d0, d1}; the other labels share 1 - q' in their proportions.
    /// Identity: {0, 1, 1, 0, 0}.
    std::array<double, 5> top_cal{0.0, 1.0, 1.0, 0.0, 0.0};
    /// When not empty (3 + 3 kQuality + 3 K weights, K labels), replaces top_cal: a beta
    /// calibration of the top label whose slopes and shift depend on every quality feature x_k
    /// (the conditions the face is seen in) and on which label is on top, so that it holds
    /// within each condition and for each label, not only pooled over them:
    /// q' = sigmoid(w . [1, log q, -log(1-q), x_k..., x_k log q..., -x_k log(1-q)...,
    ///                   [top = j], [top = j] log q, -[top = j] log(1-q) for each label j]).
    std::vector<double> top_map;
    /// The same map fitted on plain tasks' scenes (no look-alike distractors): how often a face
    /// read as a material is one depends on how many faces imitate one, a property of the scenes
    /// (Population), not of one image. Empty: top_map serves both.
    std::vector<double> top_map_plain;
    /// The features of top_map for a top label `top` of probability q among `labels` labels.
    static std::vector<double> top_map_features(double q, const std::array<double, kQuality>& quality, size_t top,
                                                size_t labels);
    /// When not empty, the label's log-score is a multinomial logistic model instead of the
    /// Gaussians: weights[k][0] + sum_d weights[k][d + 1] (f[d] - center[d]) / scale[d]
    /// (materials: fitted with Ceres, since a texture is told from noise by how its statistics
    /// relate to the noise's, which naive Bayes cannot see).
    std::vector<std::vector<double>> weights;
    std::vector<double> center, scale;
    /// Calibrated probabilities from log-scores: softmax at the temperature, then top_cal.
    std::vector<double> probabilities(const std::vector<double>& scores, const std::array<double, kQuality>& quality,
                                      bool plain = false) const;
  };
  NaiveBayesClassifier() = default;
  explicit NaiveBayesClassifier(std::array<Model, kAttributes> m) : models_(std::move(m)) {}

  /// Fits every attribute from labelled faces: `labels[a][i]` is the index into `label_names[a]`
  /// of sample i; the material components are the samples' colours (labels[color]). Variances are
  /// shrunk towards 5% of the feature's global variance; a label without samples throws
  /// PerceptionError.
  static NaiveBayesClassifier fit(const std::vector<FaceFeatures>& samples,
                                  const std::array<std::vector<int>, kAttributes>& labels,
                                  const std::array<std::vector<std::string>, kAttributes>& label_names);

  const std::vector<std::string>& labels(Attribute a) const override { return models_[int(a)].labels; }
  /// Model::probabilities of the scores, floored at 1e-4 per label (renormalised): a perceived
  /// value is never certain.
  Distribution classify(Attribute a, const FaceFeatures& feats) const override;
  /// As classify, calibrated for plain tasks' scenes when `plain` (Model::top_map_plain).
  Distribution classify(Attribute a, const FaceFeatures& feats, bool plain) const;
  /// Log-scores before temperature (for calibration): the Gaussians' log-likelihoods, or the
  /// logistic model's logits when the model has weights.
  std::vector<double> scores(Attribute a, const FaceFeatures& feats) const;
  Model& model(Attribute a) { return models_[int(a)]; }
  const Model& model(Attribute a) const { return models_[int(a)]; }
  bool empty() const { return models_[0].labels.empty(); }

 private:
  std::array<Model, kAttributes> models_;
};

/// Softmax of scores / temperature.
std::vector<double> softmax(const std::vector<double>& scores, double temperature = 1.0);

}  // namespace strata::perception
