// The whole chain: detect, locate, classify attributes, calibrate, observe sites, ground.
#include <array>
#include <cmath>
#include <filesystem>

#include <opencv2/imgproc.hpp>

#include "strata/perception/perception.hpp"
#include "strata/world/task.hpp"

namespace strata::perception {

std::string task_folder(const std::string& dir) {
  std::error_code ec;
  if (std::filesystem::exists(std::filesystem::path(dir) / "world.json", ec)) return dir;
  return dir + "/block_assembly";
}

namespace {
// The task folder's predicates for the atoms (its task.json facts), when it has a task.json.
PerceiveOptions with_task_predicates(const std::string& folder, PerceiveOptions opts) {
  std::error_code ec;
  if (!std::filesystem::exists(std::filesystem::path(folder) / "task.json", ec)) return opts;
  try {
    const world::TaskSpec spec = world::TaskSpec::load(folder);
    opts.object_predicate = spec.object_pred;
    opts.blocked_predicate = spec.blocked_pred;
  } catch (const world::WorldError& e) {
    throw PerceptionError(e.path, e.what());
  }
  return opts;
}
}  // namespace

Perceiver::Perceiver(const std::string& dir, const std::string& calibration_path, PerceiveOptions opts)
    : Perceiver(Table::load(task_folder(dir) + "/world.json"), Catalogue::load(task_folder(dir) + "/catalogue.json"),
                Calibration::load(calibration_path.empty() ? task_folder(dir) + "/calibration.json" : calibration_path),
                with_task_predicates(task_folder(dir), opts)) {}

Perceiver::Perceiver(Table world, Catalogue cat, Calibration cal, PerceiveOptions opts)
    : world_(std::move(world)), cat_(std::move(cat)), cal_(std::move(cal)), opts_(opts),
      det_(std::make_unique<Detector>(world_, cat_, opts.detector)) {}

Population parse_population(const std::string& text) {
  if (text == "spares") return Population::spares;
  if (text == "plain") return Population::plain;
  throw std::invalid_argument("unknown population '" + text + "' (spares or plain)");
}

namespace {
// Each detection's face in image pixels: the face's corners (the world's face layout around the
// tag, tag_fraction and tag_center) through the tag's homography; a degenerate one is left out.
std::vector<std::array<cv::Point2d, 4>> face_quads(const Table& world, const std::vector<Detection>& dets) {
  std::vector<std::array<cv::Point2d, 4>> faces;
  const double h = 0.4 * world.tag_fraction;
  for (const Detection& d : dets) {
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
  return faces;
}
}  // namespace

std::optional<double> site_marker_fraction(const Table& world, const cv::Mat& image, const Camera& cam,
                                           const std::string& site) {
  auto v = site_view(world, image, cam, site, {});
  if (!v) return std::nullopt;
  return v->marker_fraction;
}

std::optional<SiteView> site_view(const Table& world, const cv::Mat& image, const Camera& cam, const std::string& site,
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
  // The detected blocks' faces, once for the covered mask here and the registration below.
  const std::vector<std::array<cv::Point2d, 4>> faces = face_quads(world, occluders);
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

Camera register_on_sites(const Table& world, const cv::Mat& image, const Camera& cam,
                         const std::vector<Detection>& occluders) {
  if (image.type() != CV_8UC3 || world.sites.empty()) return cam;
  const double sx = double(image.cols) / cam.width, sy = double(image.rows) / cam.height;
  // The detected faces over the image, once (as site_view sees them).
  cv::Mat covered(image.size(), CV_8UC1, cv::Scalar(0));
  for (const auto& f : face_quads(world, occluders)) {
    std::vector<cv::Point> q;
    for (const cv::Point2d& c : f) q.emplace_back(int(std::lround(c.x)), int(std::lround(c.y)));
    cv::fillConvexPoly(covered, q, cv::Scalar(255));
  }
  // Grey levels: computed where sampled for the first check; the whole image is converted only
  // when a search follows.
  cv::Mat grey;
  const uint8_t* grey_data = nullptr;  // set once converted
  size_t grey_step = 0;
  auto pix = [&](int x, int y) -> double {
    if (grey_data) return grey_data[size_t(y) * grey_step + size_t(x)];
    const uint8_t* p = image.ptr<uint8_t>(y) + 3 * x;
    return 0.114 * p[0] + 0.587 * p[1] + 0.299 * p[2];
  };
  // Per edge point of every site (as site_view's registration): three table points on the
  // outline and one on the table outside it; projected through a camera, then shifted.
  using P2 = std::array<double, 2>;
  struct Edge {
    std::array<P2, 3> line;
    P2 out;
  };
  std::vector<Edge> edges;
  const double half = world.site_size / 2;
  for (const Site& s : world.sites)
    for (int e = 0; e < 4; ++e)
      for (int k = 0; k < 9; ++k) {
        const double t = (k - 4) / 10.0 * world.site_size;
        const double nx = e == 0 ? 1 : e == 1 ? -1 : 0, ny = e == 2 ? 1 : e == 3 ? -1 : 0;
        const double x0 = s.center[0] + (nx != 0 ? 0 : t), y0 = s.center[1] + (ny != 0 ? 0 : t);
        Edge ed;
        ed.out = {x0 + nx * half * 1.25, y0 + ny * half * 1.25};
        int j = 0;
        for (double off : {0.96, 1.0, 1.04}) ed.line[size_t(j++)] = {x0 + nx * half * off, y0 + ny * half * off};
        edges.push_back(ed);
      }
  struct Px {
    std::array<cv::Point2d, 3> line;
    cv::Point2d out;
    bool ok;
  };
  // Camera::project's arithmetic with the extrinsics computed once per camera.
  auto project = [&](const Camera& c) {
    double R[9], t[3];
    c.extrinsics(R, t);
    auto one = [&](const P2& p, cv::Point2d& out) {
      double q[3];
      for (int r = 0; r < 3; ++r) q[r] = R[3 * r] * p[0] + R[3 * r + 1] * p[1] + R[3 * r + 2] * 0.0 + t[r];
      if (q[2] <= 1e-6) return false;
      out = {(c.fx * q[0] / q[2] + c.cx) * sx, (c.fy * q[1] / q[2] + c.cy) * sy};
      return true;
    };
    std::vector<Px> v(edges.size());
    for (size_t i = 0; i < edges.size(); ++i) {
      bool ok = one(edges[i].out, v[i].out);
      for (size_t j = 0; j < 3; ++j) ok = one(edges[i].line[j], v[i].line[j]) && ok;
      v[i].ok = ok;
    }
    return v;
  };
  auto at = [&](const cv::Point2d& p, double dx, double dy, double& g) {
    const double u = p.x + dx, v = p.y + dy;
    if (!(u >= 0 && v >= 0 && u <= image.cols - 2 && v <= image.rows - 2)) return false;
    const int x0 = int(u), y0 = int(v);
    if (covered.at<uint8_t>(y0, x0)) return false;
    const double fx = u - x0, fy = v - y0;
    g = (1 - fy) * ((1 - fx) * pix(x0, y0) + fx * pix(x0 + 1, y0)) + fy * ((1 - fx) * pix(x0, y0 + 1) + fx * pix(x0 + 1, y0 + 1));
    return true;
  };
  // The mean registration of every `stride`-th edge point seen at a shift; -1 when fewer than
  // 24 / stride are seen.
  auto score = [&](const std::vector<Px>& pts, double dx, double dy, size_t stride) {
    double sum = 0;
    int n = 0;
    for (size_t i = 0; i < pts.size(); i += stride) {
      const Px& e = pts[i];
      double out, g, best = 1e9;
      if (!e.ok || !at(e.out, dx, dy, out)) continue;
      for (const cv::Point2d& l : e.line)
        if (at(l, dx, dy, g)) best = std::min(best, g);
      if (best > 1e8) continue;
      sum += (out - best) / (out + 1), ++n;
    }
    return n >= int(24 / stride) ? sum / n : -1.0;
  };
  // The share of the outline points seen that register at least half as well as the best tenth
  // of them (-1 when fewer than 24 are seen): near 1 when the whole grid lines up, whatever the
  // image's contrast; low when only part of it does.
  auto whole = [&](const std::vector<Px>& pts) {
    std::vector<double> vals;
    for (const Px& e : pts) {
      double out, g, b = 1e9;
      if (!e.ok || !at(e.out, 0, 0, out)) continue;
      for (const cv::Point2d& l : e.line)
        if (at(l, 0, 0, g)) b = std::min(b, g);
      if (b > 1e8) continue;
      vals.push_back((out - b) / (out + 1));
    }
    if (vals.size() < 24) return -1.0;
    std::vector<double> sorted = vals;
    std::nth_element(sorted.begin(), sorted.begin() + long(sorted.size() * 9 / 10), sorted.end());
    const double q90 = sorted[sorted.size() * 9 / 10];
    if (!(q90 > 0)) return 0.0;
    size_t on = 0;
    for (double v : vals) on += v >= 0.5 * q90;
    return double(on) / double(vals.size());
  };
  const std::vector<Px> base = project(cam);
  if (whole(base) >= 0.8) return cam;  // the grid lines up where it is believed to be
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  grey_data = grey.data, grey_step = grey.step;
  const double r0 = score(base, 0, 0, 1);
  // The grid's centre on the table, and one site's size in pixels there: the translations searched.
  double gx = 0, gy = 0;
  for (const Site& s : world.sites) gx += s.center[0] / double(world.sites.size()), gy += s.center[1] / double(world.sites.size());
  double range = 0;
  {
    double u0, v0, u1, v1;
    if (!cam.project({gx - half, gy, 0}, u0, v0) || !cam.project({gx + half, gy, 0}, u1, v1)) return cam;
    range = std::hypot((u1 - u0) * sx, (v1 - v0) * sy);
  }
  if (range < 4) return cam;
  // 1. A focal length k * fx (a zoom about the principal point) and an image translation: k from
  // 1 down to 0.64 in steps of 0.06, translations within one site's size in steps of 3 pixels on
  // every sixth outline point (a shift by a whole site would line up only the sites the grid has
  // in common with itself), then the best k within 0.03 by 0.01 and translations by a pixel.
  const cv::Point2d pp{cam.cx * sx, cam.cy * sy};
  auto zoom = [&](double k) {
    std::vector<Px> v = base;
    for (Px& e : v) {
      e.out = pp + k * (e.out - pp);
      for (cv::Point2d& l : e.line) l = pp + k * (l - pp);
    }
    return v;
  };
  // The coarse search keeps its eight best candidates at least 6 pixels or one k step apart: the
  // right one need not be the coarse best (a few points, coarse steps).
  struct Cand {
    double r, k, x, y;
  };
  std::vector<Cand> cands;
  for (double k = 1.0; k > 0.61; k -= 0.06) {
    const std::vector<Px> v = zoom(k);
    for (double dy = -range; dy <= range + 1e-9; dy += 3)
      for (double dx = -range; dx <= range + 1e-9; dx += 3) {
        const double r = score(v, dx, dy, 6);
        if (cands.size() == 8 && r <= cands.back().r) continue;
        bool merged = false;
        for (Cand& c : cands)
          if (std::abs(c.k - k) < 0.03 && std::hypot(c.x - dx, c.y - dy) < 6) {
            if (r > c.r) c = {r, k, dx, dy};
            merged = true;
            break;
          }
        if (!merged) cands.push_back({r, k, dx, dy});
        std::sort(cands.begin(), cands.end(), [](const Cand& a, const Cand& b) { return a.r > b.r; });
        if (cands.size() > 8) cands.pop_back();
      }
  }
  double best = -2, bk = 1, bx = 0, by = 0;
  for (const Cand& c : cands) {
    const std::vector<Px> v = zoom(c.k);
    for (double dy = c.y - 3; dy <= c.y + 3 + 1e-9; dy += 1)
      for (double dx = c.x - 3; dx <= c.x + 3 + 1e-9; dx += 1)
        if (double r = score(v, dx, dy, 1); r > best) best = r, bk = c.k, bx = dx, by = dy;
  }
  {
    const double k0 = bk, x0 = bx, y0 = by;
    for (double k = k0 - 0.03; k <= k0 + 0.03 + 1e-9; k += 0.01) {
      const std::vector<Px> v = zoom(k);
      for (double dy = y0 - 2; dy <= y0 + 2 + 1e-9; dy += 1)
        for (double dx = x0 - 2; dx <= x0 + 2 + 1e-9; dx += 1)
          if (double r = score(v, dx, dy, 1); r > best) best = r, bk = k, bx = dx, by = dy;
    }
  }
  Camera best_cam = cam;
  best_cam.fx *= bk, best_cam.fy *= bk;
  best_cam.cx += bx / sx, best_cam.cy += by / sy;
  // 2. The translation as a turn of the (zoomed) camera instead, its look-at point moved on the
  // table, which also turns and foreshortens the grid as a panned or tilted camera's image does:
  // the move that shifts the grid's centre by the translation found, then steps of about a pixel
  // around it.
  {
    Camera z = cam;
    z.fx *= bk, z.fy *= bk;
    auto centre = [&](const Camera& c, cv::Point2d& p) {
      double u, v;
      if (!c.project({gx, gy, 0}, u, v)) return false;
      p = {u * sx, v * sy};
      return true;
    };
    const double eps = 0.01;
    Camera ax = z, ay = z;
    ax.look_at[0] += eps, ay.look_at[1] += eps;
    cv::Point2d c0, px, py;
    if (centre(z, c0) && centre(ax, px) && centre(ay, py)) {
      const double j00 = (px.x - c0.x) / eps, j10 = (px.y - c0.y) / eps, j01 = (py.x - c0.x) / eps, j11 = (py.y - c0.y) / eps;
      const double det = j00 * j11 - j01 * j10;
      if (std::abs(det) > 1e-9) {
        const double lx = (j11 * bx - j01 * by) / det, ly = (-j10 * bx + j00 * by) / det;
        const double hx = 1 / std::max(1e-9, std::hypot(j00, j10)), hy = 1 / std::max(1e-9, std::hypot(j01, j11));
        Camera centre_cam = z;
        centre_cam.look_at[0] += lx, centre_cam.look_at[1] += ly;
        for (int round = 0; round < 2; ++round) {
          const Camera from = round == 0 ? centre_cam : best_cam;
          for (int i = -3; i <= 3; ++i)
            for (int j = -3; j <= 3; ++j) {
              Camera c = from;
              c.cx = cam.cx, c.cy = cam.cy;
              c.look_at[0] += i * hx, c.look_at[1] += j * hy;
              if (double r = score(project(c), 0, 0, 1); r > best) best = r, best_cam = c;
            }
          if (round == 0 && best_cam.cx != cam.cx) break;  // the translation camera stayed best
        }
      }
    }
  }
  // 3. Kept when it registers the outlines clearly better and the whole grid lines up.
  if (!(best > r0 + 0.05) || whole(project(best_cam)) < 0.8) return cam;
  return best_cam;
}

std::vector<SiteObservation> Perceiver::observe_sites(const cv::Mat& image, const Camera& cam,
                                                      const std::vector<Detection>& dets) const {
  return observe_sites(image, cam, dets, dets);
}

std::vector<SiteObservation> Perceiver::observe_sites(const cv::Mat& image, const Camera& cam,
                                                      const std::vector<Detection>& dets,
                                                      const std::vector<Detection>& occluders) const {
  std::vector<SiteObservation> out;
  const Camera reg = register_on_sites(world_, image, cam, occluders);
  for (const Site& s : world_.sites) {
    SiteObservation o{s.name, false, cal_.blocked_prior};
    if (auto v = site_view(world_, image, reg, s.name, occluders)) {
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
  go.object_predicate = opts_.object_predicate;
  go.blocked_predicate = opts_.blocked_predicate;
  go.levels = world_.levels;
  r.grounding = ground(r.blocks, r.sites, go);
  return r;
}

SceneResult Perceiver::perceive(const cv::Mat& image, const Camera& cam) const {
  auto dets = det_->detect(image, cam);
  return perceive_detections(image, cam, std::move(dets));
}

}  // namespace strata::perception
