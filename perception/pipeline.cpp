// The whole chain: detect, locate, classify attributes, calibrate, observe sites, ground.
#include <array>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "strata/perception/perception.hpp"

namespace strata::perception {

Perceiver::Perceiver(const std::string& data_dir, const std::string& calibration_path, PerceiveOptions opts)
    : Perceiver(World::load(data_dir + "/block_assembly/world.json"),
                Catalogue::load(data_dir + "/block_assembly/catalogue.json"),
                Calibration::load(calibration_path.empty() ? data_dir + "/block_assembly/calibration.json"
                                                           : calibration_path),
                opts) {}

Perceiver::Perceiver(World world, Catalogue cat, Calibration cal, PerceiveOptions opts)
    : world_(std::move(world)), cat_(std::move(cat)), cal_(std::move(cal)), opts_(opts),
      det_(std::make_unique<Detector>(world_, cat_, opts.detector)) {}

Population parse_population(const std::string& text) {
  if (text == "spares") return Population::spares;
  if (text == "plain") return Population::plain;
  throw std::invalid_argument("unknown population '" + text + "' (spares or plain)");
}

std::optional<double> site_marker_fraction(const World& world, const cv::Mat& image, const Camera& cam,
                                           const std::string& site) {
  auto v = site_view(world, image, cam, site, {});
  if (!v) return std::nullopt;
  return v->marker_fraction;
}

std::optional<SiteView> site_view(const World& world, const cv::Mat& image, const Camera& cam, const std::string& site,
                                  const std::vector<Detection>& occluders) {
  const Site* s = nullptr;
  for (const Site& x : world.sites)
    if (x.name == site) s = &x;
  if (!s || image.type() != CV_8UC3) return std::nullopt;
  cv::Mat rgbm(1, 1, CV_8UC3, cv::Scalar(world.marker_rgb[2], world.marker_rgb[1], world.marker_rgb[0])), mh;
  cv::cvtColor(rgbm, mh, cv::COLOR_BGR2HSV);
  const int marker_hue = mh.at<cv::Vec3b>(0, 0)[0];
  const double sx = double(image.cols) / cam.width, sy = double(image.rows) / cam.height;
  std::vector<cv::Point> poly;
  int inside = 0;
  for (int k = 0; k < 24; ++k) {
    double a = 2 * 3.14159265358979 * k / 24, u, v;
    if (!cam.project({s->center[0] + 0.4 * world.site_size * std::cos(a), s->center[1] + 0.4 * world.site_size * std::sin(a), 0},
                     u, v))
      continue;
    u *= sx, v *= sy;
    inside += u >= 0 && v >= 0 && u < image.cols && v < image.rows;
    poly.emplace_back(int(std::lround(u)), int(std::lround(v)));
  }
  const cv::Rect bb = poly.empty() ? cv::Rect() : cv::boundingRect(poly) & cv::Rect(0, 0, image.cols, image.rows);
  if (inside < 16 || bb.area() <= 0) return std::nullopt;
  // Only the site's region is converted and masked.
  cv::Mat hsv, mask(bb.size(), CV_8UC1, cv::Scalar(0));
  cv::cvtColor(image(bb), hsv, cv::COLOR_BGR2HSV);
  for (cv::Point& p : poly) p -= bb.tl();
  cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(255));
  // The detected blocks' faces (face corners through each tag's homography, in image pixels),
  // once for the covered mask here and the registration below; a degenerate one is left out.
  std::vector<std::array<cv::Point2d, 4>> faces;
  const double h = 0.4 * world.tag_fraction;
  for (const Detection& d : occluders) {
    std::array<cv::Point2d, 4> q;
    int k = 0;
    for (auto [u, v] : {std::pair{0.0, 0.0}, {1.0, 0.0}, {1.0, 1.0}, {0.0, 1.0}}) {
      const double tx = (u - world.tag_center[0]) / h, ty = (v - world.tag_center[1]) / h;
      const double w = d.H[6] * tx + d.H[7] * ty + d.H[8];
      if (!(std::abs(w) > 1e-12)) break;
      q[size_t(k++)] = {(d.H[0] * tx + d.H[1] * ty + d.H[2]) / w, (d.H[3] * tx + d.H[4] * ty + d.H[5]) / w};
    }
    if (k == 4) faces.push_back(q);
  }
  // The faces over the region.
  cv::Mat covered(bb.size(), CV_8UC1, cv::Scalar(0));
  for (const auto& f : faces) {
    std::vector<cv::Point> q;
    for (const cv::Point2d& c : f) q.emplace_back(int(std::lround(c.x)) - bb.x, int(std::lround(c.y)) - bb.y);
    cv::fillConvexPoly(covered, q, cv::Scalar(255));
  }
  // A marker pixel has the marker's hue and a chroma (max - min channel) well above the table's
  // around the site: above the geometric mean of the table's and the marker's as the world's
  // colours would give them at the table's observed chroma. Chroma, unlike saturation, does not
  // move with the exposure, and the ratio does not move with the contrast.
  auto chroma = [](const cv::Vec3b& p) { return std::max({p[0], p[1], p[2]}) - std::min({p[0], p[1], p[2]}); };
  double ratio = 1;
  {
    const auto& m = world.marker_rgb;
    const auto& t = world.table_rgb;
    const double cm = std::max({m[0], m[1], m[2]}) - std::min({m[0], m[1], m[2]});
    const double ct = std::max({t[0], t[1], t[2]}) - std::min({t[0], t[1], t[2]});
    ratio = std::sqrt(std::max(cm, 1.0) / std::max(ct, 1.0));
  }
  std::vector<int> around;
  {
    const cv::Rect rb = cv::Rect(bb.x - bb.width / 2, bb.y - bb.height / 2, 2 * bb.width, 2 * bb.height) &
                        cv::Rect(0, 0, image.cols, image.rows);
    for (int y = rb.y; y < rb.y + rb.height; ++y)
      for (int x = rb.x; x < rb.x + rb.width; ++x) {
        const int bx = x - bb.x, by = y - bb.y;
        if (bx >= 0 && by >= 0 && bx < bb.width && by < bb.height && mask.at<uint8_t>(by, bx)) continue;
        around.push_back(chroma(image.at<cv::Vec3b>(y, x)));
      }
  }
  double table_chroma = 1;
  if (!around.empty()) {
    std::nth_element(around.begin(), around.begin() + long(around.size() / 2), around.end());
    table_chroma = std::max(1, around[around.size() / 2]);
  }
  const double min_chroma = table_chroma * ratio;
  int n = 0, hit = 0, seen = 0;
  for (int y = 0; y < bb.height; ++y)
    for (int x = 0; x < bb.width; ++x) {
      if (!mask.at<uint8_t>(y, x)) continue;
      ++n;
      seen += !covered.at<uint8_t>(y, x);
      auto p = hsv.at<cv::Vec3b>(y, x);
      hit += std::abs(int(p[0]) - marker_hue) <= 5 && chroma(image(bb).at<cv::Vec3b>(y, x)) > min_chroma;
    }
  if (n <= 20) return std::nullopt;
  // Tint: the uncovered disc's median red-blue difference against the site square's corners'
  // (outside the disc), over what a plain marker would add in the world's colours.
  double tint = 0;
  {
    // Medians, so that an object that is not a detected face (a card, a block whose tag was
    // missed) over part of the site moves it only when it covers most of it.
    auto rb = [](const cv::Vec3b& p) { return int(p[2]) - int(p[0]); };
    auto median = [](std::vector<int>& v) {
      std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
      return double(v[v.size() / 2]);
    };
    std::vector<int> dv, cvv;
    for (int y = 0; y < bb.height; ++y)
      for (int x = 0; x < bb.width; ++x)
        if (mask.at<uint8_t>(y, x) && !covered.at<uint8_t>(y, x)) dv.push_back(rb(image(bb).at<cv::Vec3b>(y, x)));
    for (int k = 0; k < 4; ++k) {
      const double a = 3.14159265358979 / 4 + k * 3.14159265358979 / 2;
      for (double rr : {0.56, 0.62})
        for (double da : {-0.12, 0.0, 0.12}) {
          double u, v;
          if (!cam.project({s->center[0] + rr * world.site_size * std::cos(a + da),
                            s->center[1] + rr * world.site_size * std::sin(a + da), 0},
                           u, v))
            continue;
          const int px = int(std::lround(u * sx)), py = int(std::lround(v * sy));
          if (px < 0 || py < 0 || px >= image.cols || py >= image.rows) continue;
          bool in_face = false;
          for (const auto& f : faces) {
            std::vector<cv::Point2f> q;
            for (const cv::Point2d& c : f) q.emplace_back(float(c.x), float(c.y));
            in_face = in_face || cv::pointPolygonTest(q, cv::Point2f(float(px), float(py)), false) >= 0;
          }
          if (in_face) continue;
          cvv.push_back(rb(image.at<cv::Vec3b>(py, px)));
        }
    }
    const auto& m = world.marker_rgb;
    const auto& t = world.table_rgb;
    const double excess = (m[0] - m[2]) - 1.18 * (t[0] - t[2]);
    if (dv.size() > 20 && cvv.size() >= 6 && excess > 1) tint = (median(dv) - median(cvv)) / excess;
  }
  // Registration: where the camera is what it is believed to be, the site's dark outline lies
  // where its square projects. Points along the four edges (darkest of three offsets around
  // the edge, for a pixel's error) against the table just outside them, where no face covers.
  auto grey_at = [&](int x, int y) {
    const cv::Vec3b& p = image.at<cv::Vec3b>(y, x);
    return 0.114 * p[0] + 0.587 * p[1] + 0.299 * p[2];
  };
  std::vector<std::vector<cv::Point2f>> quads;
  std::vector<cv::Rect2f> boxes;
  for (const auto& f : faces) {
    std::vector<cv::Point2f> q;
    for (const cv::Point2d& c : f) q.emplace_back(float(c.x), float(c.y));
    boxes.push_back(cv::Rect2f(cv::boundingRect(q)));
    quads.push_back(std::move(q));
  }
  auto sample = [&](double x, double y, double& g) {
    double u, v;
    if (!cam.project({x, y, 0}, u, v)) return false;
    u *= sx, v *= sy;
    if (u < 0 || v < 0 || u > image.cols - 2 || v > image.rows - 2) return false;
    const cv::Point2f pt{float(u), float(v)};
    for (size_t k = 0; k < quads.size(); ++k)
      if (pt.x >= boxes[k].x && pt.y >= boxes[k].y && pt.x <= boxes[k].x + boxes[k].width &&
          pt.y <= boxes[k].y + boxes[k].height && cv::pointPolygonTest(quads[k], pt, false) >= 0)
        return false;
    const int x0 = int(u), y0 = int(v);
    const double fx = u - x0, fy = v - y0;
    g = (1 - fy) * ((1 - fx) * grey_at(x0, y0) + fx * grey_at(x0 + 1, y0)) +
        fy * ((1 - fx) * grey_at(x0, y0 + 1) + fx * grey_at(x0 + 1, y0 + 1));
    return true;
  };
  double line = 0, table = 0;
  int pairs = 0;
  const double half = world.site_size / 2;
  for (int e = 0; e < 4; ++e)
    for (int k = 0; k < 9; ++k) {
      const double t = (k - 4) / 10.0 * world.site_size;
      const double nx = e == 0 ? 1 : e == 1 ? -1 : 0, ny = e == 2 ? 1 : e == 3 ? -1 : 0;
      const double px = s->center[0] + (nx != 0 ? 0 : t), py = s->center[1] + (ny != 0 ? 0 : t);
      double best = 1e9, g = 0, out = 0;
      for (double off : {0.96, 1.0, 1.04})
        if (sample(px + nx * half * off, py + ny * half * off, g)) best = std::min(best, g);
      if (best > 1e8 || !sample(px + nx * half * 1.25, py + ny * half * 1.25, out)) continue;
      line += best, table += out, ++pairs;
    }
  const double registered = pairs >= 8 ? (table - line) / (table + 1) : 0;
  return SiteView{double(hit) / n, double(seen) / n, registered, tint};
}

std::vector<SiteObservation> Perceiver::observe_sites(const cv::Mat& image, const Camera& cam,
                                                      const std::vector<Detection>& dets) const {
  return observe_sites(image, cam, dets, dets);
}

std::vector<SiteObservation> Perceiver::observe_sites(const cv::Mat& image, const Camera& cam,
                                                      const std::vector<Detection>& dets,
                                                      const std::vector<Detection>& occluders) const {
  std::vector<SiteObservation> out;
  for (const Site& s : world_.sites) {
    SiteObservation o{s.name, false, cal_.blocked_prior};
    if (auto v = site_view(world_, image, cam, s.name, occluders)) {
      o.seen = true;
      o.p_blocked = cal_.p_blocked(v->marker_fraction, v->visible, v->registered, v->tint);
      for (const Detection& d : dets)
        if (d.site == s.name) o.p_blocked = std::min(o.p_blocked, 0.02);  // a block stands there
    }
    out.push_back(o);
  }
  return out;
}

SceneResult Perceiver::perceive_detections(const cv::Mat& image, const Camera& cam, std::vector<Detection> dets,
                                           const std::vector<std::array<Distribution, kAttributes>>& dists) const {
  if (!dists.empty() && dists.size() != dets.size())
    throw PerceptionError("", "perceive_detections: one distribution triple per detection is needed");
  SceneResult r;
  const bool classify = dists.empty() && opts_.mode == GroundingMode::perceived && !image.empty() && !cal_.attributes.empty();
  for (size_t i = 0; i < dets.size(); ++i) {
    Detection& d = dets[i];
    if (!cat_.find(d.id)) continue;
    if (!d.located) det_->locate(d, cam);
    PerceivedBlock pb;
    pb.det = d;
    pb.p_correct = cal_.p_correct(d);
    if (!dists.empty()) {
      pb.attrs = dists[i];
    } else if (classify) {
      FaceFeatures f = face_features(extract_face(image, d.H, world_), world_);
      const bool plain = opts_.population == Population::plain;
      for (int a = 0; a < kAttributes; ++a) pb.attrs[size_t(a)] = cal_.attributes.classify(Attribute(a), f, plain);
    }
    r.blocks.push_back(std::move(pb));
  }
  std::vector<Detection> located, faces;
  // A site with a block standing on it has no marker showing; only likely-correct detections count.
  // Any detection is a face in front of what lies behind it.
  for (const PerceivedBlock& b : r.blocks) {
    if (b.p_correct >= 0.5) located.push_back(b.det);
    faces.push_back(b.det);
  }
  if (!image.empty()) r.sites = observe_sites(image, cam, located, faces);
  GroundOptions go;
  go.mode = opts_.mode;
  go.state = opts_.state;
  go.blocked_prior = cal_.blocked_prior;
  go.catalogue = &cat_;
  go.distractors = world_.default_task.distractors;
  r.grounding = ground(r.blocks, r.sites, go);
  return r;
}

SceneResult Perceiver::perceive(const cv::Mat& image, const Camera& cam) const {
  auto dets = det_->detect(image, cam);
  return perceive_detections(image, cam, std::move(dets));
}

}  // namespace strata::perception
