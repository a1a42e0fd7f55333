// Attribute features from the rectified face, and the Gaussian naive Bayes classifier.
#include "strata/perception/attributes.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <utility>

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

namespace {
// The sensor noise around a face, in grey levels: Immerkaer's estimator (the response to the
// 3x3 kernel [1 -2 1; -2 4 -2; 1 -2 1], whose gain on white noise is 6) with the median of its
// magnitude over a band of a face's size around the face, outside it (the table is smooth at that
// scale, so what remains is the sensor's noise; the median ignores edges). Used to tell a
// material's fine texture from noise. Also the JPEG blockiness over the same window (face
// included): the log ratio of the mean grey step across the image's 8x8 block boundaries to the
// mean step elsewhere, over steps of at most 6 grey levels (smooth regions, where the blocks
// show; edges would drown them): about 0 uncompressed, rising with compression.
std::pair<double, double> surround_noise(const cv::Mat& image, const cv::Mat& Htag, const Table& world) {
  const double h = 0.4 * world.tag_fraction;
  std::vector<cv::Point2f> quad;
  for (auto [u, v] : {std::pair{0.0, 0.0}, {1.0, 0.0}, {1.0, 1.0}, {0.0, 1.0}}) {
    cv::Mat p = Htag * (cv::Mat_<double>(3, 1) << (u - world.tag_center[0]) / h, (v - world.tag_center[1]) / h, 1.0);
    const double w = p.at<double>(2);
    if (!(std::abs(w) > 1e-12)) return {0, 0};
    quad.emplace_back(float(p.at<double>(0) / w), float(p.at<double>(1) / w));
  }
  const cv::Rect face = cv::boundingRect(quad);
  const int m = std::max(3, std::max(face.width, face.height));
  const cv::Rect win = cv::Rect(face.x - m, face.y - m, face.width + 2 * m, face.height + 2 * m) &
                       cv::Rect(0, 0, image.cols, image.rows);
  if (win.width < 3 || win.height < 3) return {0, 0};
  cv::Mat g;
  if (image.type() == CV_8UC3) cv::cvtColor(image(win), g, cv::COLOR_BGR2GRAY);
  else image(win).copyTo(g);
  cv::Mat inside(win.size(), CV_8UC1, cv::Scalar(0));
  std::vector<cv::Point> q;
  for (auto& p : quad) q.emplace_back(int(std::lround(p.x)) - win.x, int(std::lround(p.y)) - win.y);
  cv::fillConvexPoly(inside, q, cv::Scalar(255));
  cv::dilate(inside, inside, cv::Mat(), cv::Point(-1, -1), 1);
  std::vector<float> r;
  r.reserve(size_t(win.area()));
  for (int y = 1; y + 1 < g.rows; y += 2) {  // every other pixel each way: plenty for a median
    const uint8_t *a = g.ptr<uint8_t>(y - 1), *b = g.ptr<uint8_t>(y), *c = g.ptr<uint8_t>(y + 1);
    const uint8_t* in = inside.ptr<uint8_t>(y);
    for (int x = 1; x + 1 < g.cols; x += 2) {
      if (in[x]) continue;
      int v = a[x - 1] - 2 * a[x] + a[x + 1] - 2 * b[x - 1] + 4 * b[x] - 2 * b[x + 1] + c[x - 1] - 2 * c[x] + c[x + 1];
      r.push_back(float(std::abs(v)));
    }
  }
  double on = 0, off = 0, non = 0, noff = 0;
  auto step = [&](int d, bool boundary) {
    d = std::abs(d);
    if (d > 6) return;
    if (boundary) on += d, non += 1;
    else off += d, noff += 1;
  };
  for (int y = 0; y < g.rows; ++y) {
    const uint8_t* a = g.ptr<uint8_t>(y);
    const uint8_t* b = y + 1 < g.rows ? g.ptr<uint8_t>(y + 1) : nullptr;
    for (int x = 0; x < g.cols; ++x) {
      if (x + 1 < g.cols) step(a[x + 1] - a[x], (win.x + x) % 8 == 7);
      if (b) step(b[x] - a[x], (win.y + y) % 8 == 7);
    }
  }
  const double blockiness = non > 0 && noff > 0 ? std::log((on / non + 0.01) / (off / noff + 0.01)) : 0;
  if (r.size() < 16) return {0, blockiness};
  std::nth_element(r.begin(), r.begin() + long(r.size() / 2), r.end());
  return {r[r.size() / 2] / (0.6745 * 6), blockiness};
}
}  // namespace

FacePatch extract_face(const cv::Mat& image, const std::array<double, 9>& Hd, const Table& world, int size) {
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
  std::tie(f.noise, f.blockiness) = surround_noise(image, H, world);
  {  // the tag's black square's side in pixels: the mean of its four projected edges
    auto pt = [&](double x, double y) {
      const double w = Hd[6] * x + Hd[7] * y + Hd[8];
      return cv::Point2d((Hd[0] * x + Hd[1] * y + Hd[2]) / w, (Hd[3] * x + Hd[4] * y + Hd[5]) / w);
    };
    const cv::Point2d c[4] = {pt(-1, -1), pt(1, -1), pt(1, 1), pt(-1, 1)};
    double side = 0;
    for (int k = 0; k < 4; ++k) side += cv::norm(c[k] - c[(k + 1) % 4]) / 4;
    f.tag_px = std::isfinite(side) ? side : 0;
  }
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

FaceFeatures face_features(const FacePatch& face, const Table& world) {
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
  // Material: texture statistics over the whole face outside the tag (every shape's inside,
  // away from the outline), relative to the tag's contrast: colour spread, fine-scale energy
  // (Immerkaer's kernel) next to the sensor noise measured around the face (so that a texture
  // can be told from noise), horizontal and vertical gradients, row and column profiles of the
  // strip above the tag (stripes, mortar) and row profiles of the strips beside it, saturation,
  // brightness and highlights; then the colour features and the quality (a material's
  // statistics depend on both).
  const int s = m.rows;
  cv::Mat g;
  cv::cvtColor(m, g, cv::COLOR_BGR2GRAY);
  const double cc = world.corner_cut, ct = 1.3 * cc, mg = 0.06;
  enum : uint8_t { kOut = 0, kTop = 1, kSide = 2, kBottom = 3 };
  // The region's layout depends on the patch size and the world's face layout only: computed
  // once per thread and kept while those stay the same.
  struct Layout {
    int s = 0;
    double cc = -1, tf = -1, tcx = -1, tcy = -1;
    std::vector<uint8_t> where;
  };
  thread_local Layout layout;
  const bool fresh = layout.s != s || layout.cc != cc || layout.tf != world.tag_fraction ||
                     layout.tcx != world.tag_center[0] || layout.tcy != world.tag_center[1];
  if (fresh) layout = Layout{s, cc, world.tag_fraction, world.tag_center[0], world.tag_center[1],
                             std::vector<uint8_t>(size_t(s * s), kOut)};
  std::vector<uint8_t>& where = layout.where;
  for (int y = 0; y < s && fresh; ++y)
    for (int x = 0; x < s; ++x) {
      const double u = (x + 0.5) / s, v = (y + 0.5) / s;
      bool in = u >= mg && u <= 1 - mg && v >= mg && v <= 1 - mg;                // cube
      in = in && u + v >= ct + mg * std::sqrt(2.0) && (1 - u) + v >= ct + mg * std::sqrt(2.0);  // prism
      for (double cu : {cc, 1 - cc})                                               // cylinder
        for (double cv_ : {cc, 1 - cc})
          if ((u - cu) * (cu < 0.5 ? 1 : -1) < 0 && (v - cv_) * (cv_ < 0.5 ? 1 : -1) < 0)
            in = in && std::hypot(u - cu, v - cv_) <= cc - mg;
      const bool tag = u > tx0 - 0.03 && u < tx0 + side + 0.03 && v > ty0 - 0.03 && v < ty0 + side + 0.03;
      if (!in || tag) continue;
      where[size_t(y * s + x)] = v < ty0 - 0.03 ? kTop : v > ty0 + side + 0.03 ? kBottom : kSide;
    }
  auto at = [&](int x, int y) { return where[size_t(y * s + x)]; };
  cv::Vec3d rm(0, 0, 0);
  double nr = 0;
  for (int y = 0; y < s; ++y)
    for (int x = 0; x < s; ++x)
      if (at(x, y)) rm += cv::Vec3d(m.at<cv::Vec3b>(y, x)), nr += 1;
  if (nr > 0) rm *= 1.0 / nr;
  double spread = 0, hf = 0, dx = 0, dy = 0, nhf = 0, ndx = 0, ndy = 0, bright = 0, highlight = 0, sat = 0;
  std::vector<double> grey;
  const size_t ns = static_cast<size_t>(s);
  std::vector<cv::Vec3d> row_top(ns), row_side(ns), col_top(ns);
  std::vector<double> nrow_top(ns, 0), nrow_side(ns, 0), ncol_top(ns, 0);
  auto px = [&](int x, int y) { return cv::Vec3d(m.at<cv::Vec3b>(y, x)); };
  for (int y = 0; y < s; ++y)
    for (int x = 0; x < s; ++x) {
      const uint8_t w = at(x, y);
      if (!w) continue;
      const cv::Vec3d p = px(x, y);
      spread += cv::norm(p - rm, cv::NORM_L2SQR);
      const double gv = g.at<uint8_t>(y, x);
      grey.push_back(gv);
      bright += gv;
      const double mx = std::max({p[0], p[1], p[2]}), mn = std::min({p[0], p[1], p[2]});
      sat += (mx - mn) / (mx + 1);
      if (x + 1 < s && at(x + 1, y)) dx += cv::norm(px(x + 1, y) - p, cv::NORM_L1), ndx += 1;
      if (y + 1 < s && at(x, y + 1)) dy += cv::norm(px(x, y + 1) - p, cv::NORM_L1), ndy += 1;
      if (x > 0 && y > 0 && x + 1 < s && y + 1 < s && at(x - 1, y) && at(x + 1, y) && at(x, y - 1) && at(x, y + 1) &&
          at(x - 1, y - 1) && at(x + 1, y + 1) && at(x - 1, y + 1) && at(x + 1, y - 1)) {
        auto G = [&](int xx, int yy) { return double(g.at<uint8_t>(yy, xx)); };
        hf += std::abs(G(x - 1, y - 1) - 2 * G(x, y - 1) + G(x + 1, y - 1) - 2 * G(x - 1, y) + 4 * gv - 2 * G(x + 1, y) +
                       G(x - 1, y + 1) - 2 * G(x, y + 1) + G(x + 1, y + 1)) / 6;
        nhf += 1;
      }
      if (w == kTop) row_top[size_t(y)] += p, nrow_top[size_t(y)] += 1, col_top[size_t(x)] += p, ncol_top[size_t(x)] += 1;
      if (w == kSide) row_side[size_t(y)] += p, nrow_side[size_t(y)] += 1;
    }
  auto profile_sd = [](const std::vector<cv::Vec3d>& sum, const std::vector<double>& n) {
    std::vector<cv::Vec3d> v;
    for (size_t i = 0; i < sum.size(); ++i)
      if (n[i] >= 2) v.push_back(sum[i] * (1.0 / n[i]));
    if (v.size() < 2) return 0.0;
    cv::Vec3d mu(0, 0, 0);
    double sd = 0;
    for (auto& x : v) mu += x * (1.0 / double(v.size()));
    for (auto& x : v) sd += cv::norm(x - mu, cv::NORM_L2SQR) / double(v.size());
    return std::sqrt(sd);
  };
  const double npx = std::max(1.0, nr);
  if (!grey.empty()) {
    std::vector<double> g2 = grey;
    std::nth_element(g2.begin(), g2.begin() + long(g2.size() / 2), g2.end());
    const double med = g2[g2.size() / 2];
    for (double v : grey) highlight += v > med + 0.25 * contrast;
    highlight /= double(grey.size());
  }
  // Spreads, energies, gradients and profiles on a log scale (positive, skewed: closer to
  // Gaussian there, and a texture over noise becomes a difference); the spread also relative to
  // the face's own brightness (stone and wood scale the colour).
  auto lg = [](double x) { return std::log(x + 1e-3); };
  const double sd = std::sqrt(spread / npx);
  // A robust spread: the median colour distance from the region's median grey pixel's colour,
  // which a thin strip of something else (an occluder beside the tag) does not move.
  double mad = 0;
  {
    std::vector<double> dist;
    for (int y = 0; y < s; ++y)
      for (int x = 0; x < s; ++x)
        if (at(x, y)) dist.push_back(cv::norm(px(x, y) - rm));
    if (!dist.empty()) {
      std::nth_element(dist.begin(), dist.begin() + long(dist.size() / 2), dist.end());
      mad = dist[dist.size() / 2];
    }
  }
  out.f[1] = {lg(sd / contrast),
              lg(sd / (cv::norm(rm) + 0.05 * contrast)),
              lg(nhf ? hf / nhf / contrast : 0),
              lg(face.noise / contrast),
              lg(ndx ? dx / ndx / contrast : 0),
              lg(ndy ? dy / ndy / contrast : 0),
              lg(profile_sd(row_top, nrow_top) / contrast),
              lg(profile_sd(col_top, ncol_top) / contrast),
              lg(profile_sd(row_side, nrow_side) / contrast),
              sat / npx,
              (bright / npx - face.black) / contrast,
              lg(highlight),
              face.blockiness,
              lg(mad / contrast)};
  for (double c : out.f[0]) out.f[1].push_back(c);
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
    const int x0 = std::max(0, int(tx0 * s)), y0 = std::max(0, int(ty0 * s));
    const int x1 = std::min(s - 1, int((tx0 + side) * s)), y1 = std::min(s - 1, int((ty0 + side) * s));
    double grad = 0;
    int n = 0;
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x, ++n)
        grad += std::abs(int(g.at<uint8_t>(y, x + 1)) - int(g.at<uint8_t>(y, x))) +
                std::abs(int(g.at<uint8_t>(y + 1, x)) - int(g.at<uint8_t>(y, x)));
    out.quality = {(face.white - face.black) / 255.0, n ? grad / n / contrast : 0.0, face.noise / 10.0, face.blockiness,
                   std::log(std::max(face.tag_px, 1.0) / 30.0)};
  }
  // How the texture statistics relate to how the face is seen (a texture's statistics under
  // noise or blur are not a shift of its clean ones): their products with the noise and the
  // quality, and the squares of spread, fine-scale energy and noise.
  {
    const std::vector<double> tex(out.f[1].begin(), out.f[1].begin() + 14);
    const double mods[4] = {tex[3], tex[12], out.quality[0], out.quality[1]};
    out.f[1].push_back(out.quality[0]);
    out.f[1].push_back(out.quality[1]);
    for (double md : mods)
      for (size_t i = 0; i < tex.size(); ++i)
        if (i != 3 && i != 12) out.f[1].push_back(tex[i] * md);
    for (size_t i : {0, 1, 2, 3}) out.f[1].push_back(tex[i] * tex[i]);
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
  if (!m.weights.empty()) {
    std::vector<double> s(m.weights.size(), 0.0);
    for (size_t k = 0; k < s.size(); ++k) {
      const auto& w = m.weights[k];
      double z = w.empty() ? 0 : w[0];
      for (size_t d = 0; d < f.size() && d + 1 < w.size() && d < m.center.size(); ++d)
        z += w[d + 1] * (f[d] - m.center[d]) / m.scale[d];
      s[k] = std::isfinite(z) ? z : -1e300;
    }
    return s;
  }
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

std::vector<double> NaiveBayesClassifier::Model::top_map_features(double q, const std::array<double, kQuality>& x,
                                                                  size_t top, size_t labels) {
  q = std::clamp(q, 1e-12, 1 - 1e-12);
  const double lq = std::log(q), l1 = -std::log(1 - q);
  std::vector<double> g = {1.0, lq, l1};
  for (double v : x) g.push_back(v);
  for (double v : x) g.push_back(v * lq);
  for (double v : x) g.push_back(v * l1);
  for (size_t j = 0; j < labels; ++j) {
    const double on = j == top ? 1.0 : 0.0;
    g.push_back(on);
    g.push_back(on * lq);
    g.push_back(on * l1);
  }
  return g;
}

std::vector<double> NaiveBayesClassifier::Model::probabilities(const std::vector<double>& scores,
                                                               const std::array<double, kQuality>& quality,
                                                               bool plain) const {
  const std::vector<double>& top_map = plain && !top_map_plain.empty() ? top_map_plain : this->top_map;
  std::vector<double> p = softmax(scores, temperature);
  if (p.size() < 2 || (top_map.empty() && top_cal == std::array<double, 5>{0.0, 1.0, 1.0, 0.0, 0.0})) return p;
  const size_t top = size_t(std::max_element(p.begin(), p.end()) - p.begin());
  const double q = std::clamp(p[top], 1e-12, 1 - 1e-12);
  double z = 0;
  if (!top_map.empty()) {
    const std::vector<double> g = top_map_features(q, quality, top, p.size());
    for (size_t k = 0; k < g.size() && k < top_map.size(); ++k) z += top_map[k] * g[k];
  } else {
    z = top_cal[0] + top_cal[1] * std::log(q) - top_cal[2] * std::log(1 - q) + top_cal[3] * quality[0] +
        top_cal[4] * quality[1];
  }
  const double q2 = z >= 0 ? 1 / (1 + std::exp(-z)) : std::exp(z) / (1 + std::exp(z));
  const double rest = 1 - q, rest2 = 1 - q2;
  for (size_t k = 0; k < p.size(); ++k)
    p[k] = k == top ? q2 : (rest > 0 ? p[k] * rest2 / rest : rest2 / double(p.size() - 1));
  return p;
}

Distribution NaiveBayesClassifier::classify(Attribute a, const FaceFeatures& feats) const {
  return classify(a, feats, false);
}

Distribution NaiveBayesClassifier::classify(Attribute a, const FaceFeatures& feats, bool plain) const {
  const Model& m = models_[int(a)];
  auto p = m.probabilities(scores(a, feats), feats.quality, plain);
  const double floor = 1e-4;
  for (double& x : p) x = (x + floor) / (1 + floor * double(p.size()));
  return Distribution{m.labels, p};
}

}  // namespace strata::perception
