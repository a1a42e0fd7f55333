// Attribute features from the rectified face, and the Gaussian naive Bayes classifier.
#include "strata/perception/attributes.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace strata::perception {

const char* attribute_name(Attribute a) {
  switch (a) {
    case Attribute::color: return "color";
    case Attribute::material: return "material";
    case Attribute::shape: return "shape";
  }
  return "?";
}

size_t Distribution::argmax() const {
  return size_t(std::max_element(p.begin(), p.end()) - p.begin());
}

std::vector<double> softmax(const std::vector<double>& s, double temperature) {
  std::vector<double> p(s.size());
  if (s.empty()) return p;
  double m = *std::max_element(s.begin(), s.end()), z = 0;
  for (size_t i = 0; i < s.size(); ++i) z += p[i] = std::exp((s[i] - m) / temperature);
  for (double& x : p) x /= z;
  return p;
}

FacePatch extract_face(const cv::Mat& image, const std::array<double, 9>& Hd, const World& world, int size) {
  cv::Mat H(3, 3, CV_64F);
  for (int i = 0; i < 9; ++i) H.at<double>(i / 3, i % 3) = Hd[size_t(i)];
  const double h = 0.4 * world.tag_fraction;
  // patch px -> face units -> tag coordinates
  cv::Mat A = (cv::Mat_<double>(3, 3) << 1.0 / (size * h), 0, (0.5 / size - world.tag_center[0]) / h, 0, 1.0 / (size * h),
               (0.5 / size - world.tag_center[1]) / h, 0, 0, 1);
  cv::Mat M = H * A;
  FacePatch f;
  cv::Mat src = image;
  if (image.type() == CV_8UC1) cv::cvtColor(image, src, cv::COLOR_GRAY2BGR);
  cv::warpPerspective(src, f.bgr, M, cv::Size(size, size), cv::WARP_INVERSE_MAP | cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  // Reference levels: the tag's white ring (cells 0 and 9) and black ring (cells 1 and 8).
  cv::Mat g;
  cv::cvtColor(f.bgr, g, cv::COLOR_BGR2GRAY);
  double sw = 0, sb = 0;
  int nw = 0, nb = 0;
  const double side = world.tag_fraction, x0 = world.tag_center[0] - side / 2, y0 = world.tag_center[1] - side / 2;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) {
      bool ring0 = i == 0 || i == 9 || j == 0 || j == 9;
      bool ring1 = !ring0 && (i == 1 || i == 8 || j == 1 || j == 8);
      if (!ring0 && !ring1) continue;
      int x = int((x0 + (j + 0.5) * side / 10) * size), y = int((y0 + (i + 0.5) * side / 10) * size);
      if (x < 0 || y < 0 || x >= size || y >= size) continue;
      double v = g.at<uint8_t>(y, x);
      if (ring0) sw += v, ++nw;
      else sb += v, ++nb;
    }
  if (nw) f.white = sw / nw;
  if (nb) f.black = sb / nb;
  return f;
}

namespace {
struct Region {
  double u0, v0, u1, v1;
};
void region_pixels(const cv::Mat& m, const Region& r, std::vector<cv::Vec3d>& out) {
  const int s = m.rows;
  for (int y = std::max(0, int(r.v0 * s)); y < std::min(s, int(std::ceil(r.v1 * s))); ++y)
    for (int x = std::max(0, int(r.u0 * s)); x < std::min(s, int(std::ceil(r.u1 * s))); ++x) {
      auto p = m.at<cv::Vec3b>(y, x);
      out.emplace_back(p[0], p[1], p[2]);
    }
}
cv::Vec3d mean_of(const std::vector<cv::Vec3d>& v) {
  cv::Vec3d s(0, 0, 0);
  for (auto& x : v) s += x;
  return v.empty() ? s : s * (1.0 / double(v.size()));
}
}  // namespace

FaceFeatures face_features(const FacePatch& face, const World& world) {
  FaceFeatures out;
  const cv::Mat& m = face.bgr;
  const double contrast = std::max(20.0, face.white - face.black);
  const double side = world.tag_fraction, tx0 = world.tag_center[0] - side / 2, ty0 = world.tag_center[1] - side / 2;
  // Background of the face: above the tag and beside it, away from the corners and the tag.
  const Region top{0.14, 0.07, 0.86, ty0 - 0.03};
  const Region left{0.06, ty0 + 0.05, tx0 - 0.03, std::min(0.84, ty0 + side)};
  const Region right{tx0 + side + 0.03, ty0 + 0.05, 0.94, std::min(0.84, ty0 + side)};
  std::vector<cv::Vec3d> bg;
  for (const Region& r : {top, left, right}) region_pixels(m, r, bg);
  cv::Vec3d mu = mean_of(bg);
  // Colour: the background's channels relative to the tag's black and white, and chromaticity.
  double sum = mu[0] + mu[1] + mu[2] + 1e-6;
  out.f[0] = {(mu[2] - face.black) / contrast, (mu[1] - face.black) / contrast, (mu[0] - face.black) / contrast,
              mu[2] / sum, mu[1] / sum};
  // Material: colour texture statistics of the top strip, relative to the tag's contrast: spread,
  // horizontal and vertical gradients, row and column profiles (stripes, mortar), saturation,
  // brightness and highlights.
  const int s = m.rows;
  cv::Rect rr(int(top.u0 * s), int(top.v0 * s), int((top.u1 - top.u0) * s), int((top.v1 - top.v0) * s));
  rr &= cv::Rect(0, 0, s, s);
  cv::Mat t;
  m(rr).convertTo(t, CV_64FC3, 1.0 / contrast);
  cv::Vec3d tm = mu * (1.0 / contrast);
  double spread = 0, dx = 0, dy = 0, bright = 0;
  std::vector<cv::Vec3d> rowm(size_t(t.rows), cv::Vec3d(0, 0, 0)), colm(size_t(t.cols), cv::Vec3d(0, 0, 0));
  std::vector<double> grey;
  for (int y = 0; y < t.rows; ++y)
    for (int x = 0; x < t.cols; ++x) {
      cv::Vec3d v = t.at<cv::Vec3d>(y, x);
      spread += cv::norm(v - tm, cv::NORM_L2SQR);
      if (x + 1 < t.cols) dx += cv::norm(t.at<cv::Vec3d>(y, x + 1) - v, cv::NORM_L1);
      if (y + 1 < t.rows) dy += cv::norm(t.at<cv::Vec3d>(y + 1, x) - v, cv::NORM_L1);
      rowm[size_t(y)] += v * (1.0 / t.cols);
      colm[size_t(x)] += v * (1.0 / t.rows);
      grey.push_back(v[0] + v[1] + v[2]);
    }
  const double np = std::max(1, t.rows * t.cols);
  auto profile = [](const std::vector<cv::Vec3d>& pr) {
    cv::Vec3d mean(0, 0, 0);
    for (auto& v : pr) mean += v * (1.0 / double(std::max<size_t>(1, pr.size())));
    double sd = 0;
    for (auto& v : pr) sd += cv::norm(v - mean, cv::NORM_L2SQR) / double(std::max<size_t>(1, pr.size()));
    return std::sqrt(sd);
  };
  double highlight = 0;
  if (!grey.empty()) {
    std::vector<double> g2 = grey;
    std::nth_element(g2.begin(), g2.begin() + long(g2.size() / 2), g2.end());
    double med = g2[g2.size() / 2];
    for (double g : grey) highlight += g > med + 0.25;
    highlight /= double(grey.size());
    for (double g : grey) bright += g / 3 / double(grey.size());
  }
  double sat = 0;
  for (auto& p : bg) {
    double mx = std::max({p[0], p[1], p[2]}), mn = std::min({p[0], p[1], p[2]});
    sat += (mx - mn) / (mx + 1);
  }
  sat /= double(std::max<size_t>(1, bg.size()));
  // Spreads, gradients and profiles on a log scale (positive, skewed: closer to Gaussian there).
  auto lg = [](double x) { return std::log(x + 1e-3); };
  out.f[1] = {lg(std::sqrt(spread / np)), lg(dx / np), lg(dy / np), lg(profile(rowm)), lg(profile(colm)), sat,
              bright - face.black / contrast, lg(highlight)};
  // Shape: how much each corner differs from the middle of the same edge (the same distance from
  // the border, so edge darkening and texture cancel): high where the background shows.
  auto patch_mean = [&](double u, double v, double hw) {
    std::vector<cv::Vec3d> px;
    region_pixels(m, {u - hw, v - hw, u + hw, v + hw}, px);
    return mean_of(px);
  };
  auto corner_diff = [&](double cu, double cv, double hw) {
    cv::Vec3d mid = patch_mean(0.5, cv, hw);
    return (cv::norm(patch_mean(cu, cv, hw) - mid) + cv::norm(patch_mean(1 - cu, cv, hw) - mid)) / contrast / 2;
  };
  // Quality: tag contrast, and the mean gradient over the tag relative to it (blur lowers it).
  {
    cv::Mat g;
    cv::cvtColor(m, g, cv::COLOR_BGR2GRAY);
    const int x0 = std::max(0, int(tx0 * s)), y0 = std::max(0, int(ty0 * s));
    const int x1 = std::min(s - 1, int((tx0 + side) * s)), y1 = std::min(s - 1, int((ty0 + side) * s));
    double grad = 0;
    int n = 0;
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x, ++n)
        grad += std::abs(int(g.at<uint8_t>(y, x + 1)) - int(g.at<uint8_t>(y, x))) +
                std::abs(int(g.at<uint8_t>(y + 1, x)) - int(g.at<uint8_t>(y, x)));
    out.quality = {(face.white - face.black) / 255.0, n ? grad / n / contrast : 0.0};
  }
  out.f[2] = {corner_diff(0.05, 0.05, 0.03), corner_diff(0.13, 0.13, 0.035), corner_diff(0.05, 0.95, 0.03),
              corner_diff(0.13, 0.87, 0.035)};
  return out;
}

NaiveBayesClassifier NaiveBayesClassifier::fit(const std::vector<FaceFeatures>& samples,
                                               const std::array<std::vector<int>, kAttributes>& labels,
                                               const std::array<std::vector<std::string>, kAttributes>& names) {
  if (samples.empty()) throw PerceptionError("", "no samples to fit the attribute classifier");
  std::array<Model, kAttributes> models;
  for (int a = 0; a < kAttributes; ++a) {
    Model& m = models[size_t(a)];
    m.labels = names[size_t(a)];
    m.sub = a == int(Attribute::material) ? int(names[0].size()) : 1;
    auto comp = [&](size_t i) {
      return size_t(labels[size_t(a)][i] * m.sub + (m.sub > 1 ? labels[0][i] : 0));
    };
    const size_t K = m.labels.size() * size_t(m.sub);
    const size_t D = samples[0].f[size_t(a)].size();
    m.mean.assign(K, std::vector<double>(D, 0));
    m.var.assign(K, std::vector<double>(D, 0));
    std::vector<double> count(K, 0), gmean(D, 0), gvar(D, 0);
    for (size_t i = 0; i < samples.size(); ++i) {
      size_t k = comp(i);
      count[k] += 1;
      for (size_t d = 0; d < D; ++d) {
        m.mean[k][d] += samples[i].f[size_t(a)][d];
        gmean[d] += samples[i].f[size_t(a)][d] / double(samples.size());
      }
    }
    for (size_t l = 0; l < m.labels.size(); ++l) {
      double n = 0;
      for (int j = 0; j < m.sub; ++j) n += count[l * size_t(m.sub) + size_t(j)];
      if (n == 0)
        throw PerceptionError("", std::string("no sample of ") + attribute_name(Attribute(a)) + " '" + m.labels[l] + "'");
    }
    for (size_t k = 0; k < K; ++k)
      if (count[k] > 0)
        for (double& v : m.mean[k]) v /= count[k];
    for (size_t i = 0; i < samples.size(); ++i) {
      size_t k = comp(i);
      for (size_t d = 0; d < D; ++d) {
        double e = samples[i].f[size_t(a)][d] - m.mean[k][d];
        m.var[k][d] += e * e;
        double g = samples[i].f[size_t(a)][d] - gmean[d];
        gvar[d] += g * g / double(samples.size());
      }
    }
    // Variances shrunk towards a fraction of the global one (small components are noisy).
    for (size_t k = 0; k < K; ++k)
      for (size_t d = 0; d < D; ++d) {
        double prior = 0.05 * gvar[d] + 1e-9, w = 2.0;
        m.var[k][d] = (m.var[k][d] + w * prior) / (count[k] + w);
      }
    const double total = double(samples.size());
    for (size_t k = 0; k < K; ++k) m.log_prior.push_back(std::log((count[k] + 0.5) / (total + 0.5 * double(K))));
  }
  return NaiveBayesClassifier(std::move(models));
}

std::vector<double> NaiveBayesClassifier::scores(Attribute a, const FaceFeatures& feats) const {
  const Model& m = models_[int(a)];
  const auto& f = feats.f[size_t(int(a))];
  const size_t sub = size_t(std::max(1, m.sub));
  std::vector<double> comp(m.mean.size());
  for (size_t k = 0; k < comp.size(); ++k) {
    double l = m.log_prior[k];
    for (size_t d = 0; d < f.size() && d < m.mean[k].size(); ++d) {
      double e = f[d] - m.mean[k][d];
      l -= 0.5 * (e * e / m.var[k][d] + std::log(m.var[k][d]));
    }
    comp[k] = std::isfinite(l) ? l : -1e300;
  }
  std::vector<double> s(m.labels.size(), -1e300);
  for (size_t k = 0; k < s.size(); ++k) {
    double mx = -1e300;
    for (size_t j = 0; j < sub && k * sub + j < comp.size(); ++j) mx = std::max(mx, comp[k * sub + j]);
    double z = 0;
    for (size_t j = 0; j < sub && k * sub + j < comp.size(); ++j) z += std::exp(comp[k * sub + j] - mx);
    s[k] = mx + std::log(std::max(z, 1e-300));
  }
  return s;
}

std::vector<double> NaiveBayesClassifier::Model::probabilities(const std::vector<double>& scores,
                                                               const std::array<double, 2>& quality) const {
  std::vector<double> p = softmax(scores, temperature);
  if (p.size() < 2 || top_cal == std::array<double, 5>{0.0, 1.0, 1.0, 0.0, 0.0}) return p;
  const size_t top = size_t(std::max_element(p.begin(), p.end()) - p.begin());
  const double q = std::clamp(p[top], 1e-12, 1 - 1e-12);
  const double z = top_cal[0] + top_cal[1] * std::log(q) - top_cal[2] * std::log(1 - q) + top_cal[3] * quality[0] +
                   top_cal[4] * quality[1];
  const double q2 = z >= 0 ? 1 / (1 + std::exp(-z)) : std::exp(z) / (1 + std::exp(z));
  const double rest = 1 - q, rest2 = 1 - q2;
  for (size_t k = 0; k < p.size(); ++k)
    p[k] = k == top ? q2 : (rest > 0 ? p[k] * rest2 / rest : rest2 / double(p.size() - 1));
  return p;
}

Distribution NaiveBayesClassifier::classify(Attribute a, const FaceFeatures& feats) const {
  const Model& m = models_[int(a)];
  auto p = m.probabilities(scores(a, feats), feats.quality);
  const double floor = 1e-4;
  for (double& x : p) x = (x + floor) / (1 + floor * double(p.size()));
  return Distribution{m.labels, p};
}

}  // namespace strata::perception
