// The scene renderer: front panels of blocks with tags, colours, textures and outlines, by painter's
// algorithm on a supersampled canvas, then the optical and sensor degradations.
#include "strata/perception/render.hpp"
#include "strata/perception/image_io.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "tags.hpp"

namespace strata::perception {

namespace {

constexpr double kPi = 3.14159265358979323846;
using Vec3 = std::array<double, 3>;

struct KnobRef {
  const char* name;
  double Noise::*field;
};
const KnobRef kKnobs[] = {{"pixel", &Noise::pixel},         {"defocus", &Noise::defocus}, {"motion", &Noise::motion},
                          {"contrast", &Noise::contrast},   {"occlusion", &Noise::occlusion}, {"jpeg", &Noise::jpeg},
                          {"jitter", &Noise::jitter},       {"tagsize", &Noise::tagsize},  {"clutter", &Noise::clutter}};

// A panel standing on the table (a block's front face or a clutter card), facing the camera.
struct Panel {
  Vec3 center;  // of the face
  Vec3 u, n;    // face right and outward normal (horizontal)
  double size;
  cv::Mat face;   // CV_8UC3
  cv::Mat alpha;  // CV_8UC1
  double depth = 0;
};

Vec3 add(Vec3 a, Vec3 b, double s = 1) { return {a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]}; }

// Face point (fu, fv) in [0,1]^2, origin top-left, to the table frame.
Vec3 face_point(const Panel& p, double fu, double fv) {
  Vec3 q = add(p.center, p.u, (fu - 0.5) * p.size);
  q[2] += (0.5 - fv) * p.size;
  return q;
}

cv::Scalar bgr(const std::array<int, 3>& rgb, double k = 1.0) {
  return cv::Scalar(std::clamp(rgb[2] * k, 0.0, 255.0), std::clamp(rgb[1] * k, 0.0, 255.0),
                    std::clamp(rgb[0] * k, 0.0, 255.0));
}

// The outline of a shape in face pixels (side fs): cube square, cylinder rounded, prism cut corners.
std::vector<cv::Point> outline(const std::string& shape, int fs, double cut) {
  std::vector<cv::Point> pts;
  const double c = cut * fs, e = fs - 1;
  if (shape == "cylinder") {
    auto arc = [&](double cx, double cy, double a0) {
      for (int k = 0; k <= 8; ++k) {
        double a = a0 + k * kPi / 16;
        pts.emplace_back(int(std::lround(cx + c * std::cos(a))), int(std::lround(cy - c * std::sin(a))));
      }
    };
    arc(e - c, c, 0);
    arc(c, c, kPi / 2);
    arc(c, e - c, kPi);
    arc(e - c, e - c, 3 * kPi / 2);
  } else if (shape == "prism") {
    const double t = 1.3 * c;  // gable: the top corners cut, the bottom square
    pts = {{int(t), 0}, {int(e - t), 0}, {int(e), int(t)}, {int(e), int(e)}, {0, int(e)}, {0, int(t)}};
  } else {
    pts = {{0, 0}, {int(e), 0}, {int(e), int(e)}, {0, int(e)}};
  }
  return pts;
}

void texture(cv::Mat& face, const std::string& material, cv::RNG& rng) {
  const int fs = face.rows;
  if (material == "stone") {
    cv::Mat n(fs, fs, CV_32F);
    rng.fill(n, cv::RNG::NORMAL, 0, 1);
    cv::GaussianBlur(n, n, cv::Size(0, 0), 1.6);
    cv::normalize(n, n, -1, 1, cv::NORM_MINMAX);
    for (int y = 0; y < fs; ++y)
      for (int x = 0; x < fs; ++x) {
        double k = 1 + 0.33 * n.at<float>(y, x);
        auto& px = face.at<cv::Vec3b>(y, x);
        for (int c = 0; c < 3; ++c) px[c] = cv::saturate_cast<uint8_t>(px[c] * k);
      }
  } else if (material == "brick") {
    const int rowh = fs / 4, joint = std::max(2, fs / 28), off = int(rng.uniform(0, fs / 3));
    for (int r = 0; r < 4; ++r) {
      int y0 = r * rowh;
      cv::rectangle(face, {0, y0}, {fs, y0 + joint - 1}, cv::Scalar(205, 205, 205), cv::FILLED);
      for (int x = (off + (r % 2) * fs / 6) % (fs / 3); x < fs; x += fs / 3)
        cv::rectangle(face, {x, y0}, {x + joint - 1, y0 + rowh}, cv::Scalar(205, 205, 205), cv::FILLED);
    }
  } else if (material == "glass") {
    cv::Mat white(face.size(), face.type(), cv::Scalar(250, 250, 250));
    cv::addWeighted(face, 0.45, white, 0.55, 0, face);
    double p0 = rng.uniform(0.1, 0.4) * fs;
    for (double p : {p0, p0 + 0.35 * fs}) {
      std::vector<cv::Point> band = {{int(p), 0}, {int(p + fs / 10), 0}, {int(p + fs / 10 - fs), fs}, {int(p - fs), fs}};
      cv::Mat hl = face.clone();
      cv::fillPoly(hl, std::vector<std::vector<cv::Point>>{band}, cv::Scalar(255, 255, 255));
      cv::addWeighted(face, 0.45, hl, 0.55, 0, face);
    }
  } else if (material == "wood") {
    double ph = rng.uniform(0.0, 2 * kPi), wav = rng.uniform(0.2, 0.4);
    for (int y = 0; y < fs; ++y)
      for (int x = 0; x < fs; ++x) {
        double k = 0.82 + 0.2 * std::sin(2 * kPi * (y / (fs / 9.0) + wav * std::sin(x / (fs / 4.0))) + ph);
        auto& px = face.at<cv::Vec3b>(y, x);
        for (int c = 0; c < 3; ++c) px[c] = cv::saturate_cast<uint8_t>(px[c] * k);
      }
  }
}

// Draws the tag cells into the face (nearest neighbour) over the square at `tc` of side `tf`.
void draw_tag(cv::Mat& face, const cv::Mat& cells, std::array<double, 2> tc, double tf) {
  const int fs = face.rows;
  const double side = tf * fs, x0 = tc[0] * fs - side / 2, y0 = tc[1] * fs - side / 2;
  const int n = cells.rows;
  for (int y = int(std::floor(y0)); y < int(std::ceil(y0 + side)); ++y)
    for (int x = int(std::floor(x0)); x < int(std::ceil(x0 + side)); ++x) {
      if (x < 0 || y < 0 || x >= fs || y >= fs) continue;
      int cx = int(std::floor((x + 0.5 - x0) / side * n)), cy = int(std::floor((y + 0.5 - y0) / side * n));
      if (cx < 0 || cy < 0 || cx >= n || cy >= n) continue;
      uint8_t v = cells.at<uint8_t>(cy, cx) ? 245 : 18;
      face.at<cv::Vec3b>(y, x) = cv::Vec3b(v, v, v);
    }
}

struct Projector {
  double R[9], t[3], fx, fy, cx, cy;
  explicit Projector(const Camera& c, double s) {
    c.extrinsics(R, t);
    fx = c.fx * s;
    fy = c.fy * s;
    cx = (c.cx + 0.5) * s - 0.5;
    cy = (c.cy + 0.5) * s - 0.5;
  }
  cv::Point2f operator()(const Vec3& p, double* depth = nullptr) const {
    double c[3];
    for (int r = 0; r < 3; ++r) c[r] = R[3 * r] * p[0] + R[3 * r + 1] * p[1] + R[3 * r + 2] * p[2] + t[r];
    if (depth) *depth = c[2];
    double z = std::max(c[2], 1e-6);
    return {float(fx * c[0] / z + cx), float(fy * c[1] / z + cy)};
  }
};

void draw_panel(cv::Mat& canvas, const Panel& p, const Projector& proj) {
  const int fs = p.face.rows;
  cv::Point2f src[4] = {{0, 0}, {float(fs), 0}, {float(fs), float(fs)}, {0, float(fs)}};
  cv::Point2f dst[4] = {proj(face_point(p, 0, 0)), proj(face_point(p, 1, 0)), proj(face_point(p, 1, 1)),
                        proj(face_point(p, 0, 1))};
  float x0 = dst[0].x, x1 = dst[0].x, y0 = dst[0].y, y1 = dst[0].y;
  for (auto& d : dst) {
    x0 = std::min(x0, d.x), x1 = std::max(x1, d.x), y0 = std::min(y0, d.y), y1 = std::max(y1, d.y);
  }
  cv::Rect roi(cv::Point(int(std::floor(x0)) - 1, int(std::floor(y0)) - 1), cv::Point(int(std::ceil(x1)) + 2, int(std::ceil(y1)) + 2));
  roi &= cv::Rect(0, 0, canvas.cols, canvas.rows);
  if (roi.empty()) return;
  for (auto& d : dst) d -= cv::Point2f(float(roi.x), float(roi.y));
  cv::Mat H = cv::getPerspectiveTransform(src, dst);
  cv::Mat face, alpha;
  cv::warpPerspective(p.face, face, H, roi.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  cv::warpPerspective(p.alpha, alpha, H, roi.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  cv::Mat dstroi = canvas(roi);
  for (int y = 0; y < roi.height; ++y)
    for (int x = 0; x < roi.width; ++x) {
      int a = alpha.at<uint8_t>(y, x);
      if (!a) continue;
      auto& o = dstroi.at<cv::Vec3b>(y, x);
      const auto& f = face.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c) o[c] = uint8_t((f[c] * a + o[c] * (255 - a) + 127) / 255);
    }
}

std::string fmt(double x) {
  std::ostringstream o;
  o << x;
  return o.str();
}

}  // namespace

const std::vector<std::string>& noise_knobs() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (auto& k : kKnobs) v.push_back(k.name);
    return v;
  }();
  return names;
}

void set_noise(Noise& n, const std::string& name, double level) {
  if (const size_t plus = name.find('+'); plus != std::string::npos) {
    set_noise(n, name.substr(0, plus), level);
    set_noise(n, name.substr(plus + 1), level);
    return;
  }
  std::string key = name == "blur" ? "defocus" : name;
  for (auto& k : kKnobs)
    if (key == k.name) {
      n.*k.field = level;
      return;
    }
  throw std::invalid_argument("unknown noise knob '" + name + "'");
}

Noise parse_noise(const std::string& text) {
  Noise n;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    auto eq = item.find('=');
    if (eq == std::string::npos) throw std::invalid_argument("noise '" + item + "' needs KNOB=LEVEL");
    std::string lv = item.substr(eq + 1);
    char* end = nullptr;
    double level = std::strtod(lv.c_str(), &end);
    if (lv.empty() || *end || !(level >= 0 && level <= 10))
      throw std::invalid_argument("noise level '" + lv + "' must be a number in [0, 10]");
    set_noise(n, item.substr(0, eq), level);
  }
  return n;
}

std::string noise_to_string(const Noise& n) {
  std::string s;
  for (auto& k : kKnobs) {
    double v = n.*k.field;
    if (std::string(k.name) == "clutter" ? v == 1 : v == 0) continue;
    s.append(s.empty() ? "" : ",").append(k.name).append("=").append(fmt(v));
  }
  return s;
}

std::string RenderedScene::truth_json() const {
  using nlohmann::json;
  json j;
  j["kind"] = kind == SceneKind::workspace ? "workspace" : "state";
  j["seed"] = seed;
  j["noise"] = noise_to_string(noise);
  j["camera"] = json::parse(camera_to_json(camera));
  j["nominal_camera"] = json::parse(camera_to_json(nominal_camera));
  json bs = json::array();
  for (const TrueBlock& b : blocks) {
    json c = json::array();
    for (auto& p : b.tag_corners) c.push_back({p[0], p[1]});
    bs.push_back({{"id", b.id}, {"constant", b.constant},
                  {"site", b.site.empty() ? json(nullptr) : json(b.site)},
                  {"level", b.level ? json(b.level) : json(nullptr)}, {"center", b.center}, {"yaw", b.yaw},
                  {"tag_corners", c}, {"tag_visible", b.tag_visible}, {"distractor", b.distractor}});
  }
  j["blocks"] = bs;
  json cl = json::array();
  for (const TrueClutter& c : clutter)
    cl.push_back({{"code_of", c.code_of}, {"flipped_bits", c.flipped}, {"center_px", c.center_px}});
  j["clutter"] = cl;
  j["blocked"] = blocked;
  if (!lookalikes.empty()) {
    json la = json::array();
    for (const Task::LookAlike& l : lookalikes)
      la.push_back({{"id", l.id}, {"texture_of", l.material}, {"strength", l.strength}});
    j["lookalikes"] = la;
  }
  if (!markers.empty()) {
    json ms = json::array();
    for (const Task::Marker& m : markers)
      ms.push_back({{"site", m.site}, {"alpha", m.alpha}, {"hidden", m.hidden}, {"angle", m.angle}});
    j["markers"] = ms;
  }
  j["true_atoms"] = true_atoms;
  return j.dump(1);
}

RenderedScene render_scene(const Table& world, const Catalogue& cat, const SceneSpec& spec, uint64_t seed) {
  const Task& task = spec.task.blocks.empty() ? world.default_task : spec.task;
  const Noise& nz = spec.noise;
  cv::RNG rng(seed * 0x9E3779B97F4A7C15ull + 0x1234567ull);
  RenderedScene out;
  out.kind = spec.kind;
  out.seed = seed;
  out.noise = nz;
  out.nominal_camera = world.camera;
  out.lookalikes = task.lookalikes;
  out.markers = task.markers;
  Camera cam = world.camera;
  if (nz.jitter > 0) {
    double d = 0.006 * nz.jitter, dist = 0;
    for (int i = 0; i < 3; ++i) dist += std::pow(cam.look_at[size_t(i)] - cam.position[size_t(i)], 2);
    double rot = std::sqrt(dist) * std::tan(0.6 * nz.jitter * kPi / 180);
    for (size_t i = 0; i < 3; ++i) {
      cam.position[i] += rng.gaussian(d);
      cam.look_at[i] += rng.gaussian(rot);
    }
  }
  if (nz.tagsize > 0) {
    double k = std::max(0.3, 1 - 0.18 * nz.tagsize);
    cam.fx *= k;
    cam.fy *= k;
  }
  out.camera = cam;
  const int S = std::max(1, spec.supersample);
  Projector proj(cam, S);
  cv::Mat canvas(cam.height * S, cam.width * S, CV_8UC3, bgr(world.table_rgb));
  {  // table texture
    cv::Mat n(canvas.rows / 8 + 1, canvas.cols / 8 + 1, CV_32F);
    rng.fill(n, cv::RNG::NORMAL, 0, 6);
    cv::resize(n, n, canvas.size(), 0, 0, cv::INTER_CUBIC);
    std::vector<cv::Mat> ch;
    cv::split(canvas, ch);
    for (auto& c : ch) {
      cv::Mat f;
      c.convertTo(f, CV_32F);
      f += n;
      f.convertTo(c, CV_8U);
    }
    cv::merge(ch, canvas);
  }
  // Sites and obstacle markers on the table.
  auto poly_at = [&](double cx, double cy, double half, int verts, double phase) {
    std::vector<cv::Point> pts;
    for (int k = 0; k < verts; ++k) {
      double a = phase + 2 * kPi * k / verts;
      cv::Point2f q = proj({cx + half * std::cos(a), cy + half * std::sin(a), 0});
      pts.emplace_back(int(std::lround(q.x)), int(std::lround(q.y)));
    }
    return pts;
  };
  for (const Site& s : world.sites) {
    auto sq = poly_at(s.center[0], s.center[1], world.site_size / std::sqrt(2.0), 4, kPi / 4);
    cv::fillPoly(canvas, std::vector<std::vector<cv::Point>>{sq}, bgr(world.table_rgb, 1.18), cv::LINE_AA);
    cv::polylines(canvas, std::vector<std::vector<cv::Point>>{sq}, true, bgr(world.table_rgb, 0.7), 2 * S, cv::LINE_AA);
  }
  for (const std::string& b : task.blocked) {
    const Site* s = world.find_site(b);
    if (!s) throw PerceptionError("", "task blocks unknown site '" + b + "'");
    auto disc = poly_at(s->center[0], s->center[1], world.site_size * 0.42, 32, 0);
    const Task::Marker* style = task.marker(b);
    const double alpha = style ? std::clamp(style->alpha, 0.0, 1.0) : 1.0;
    // A faint marker is the marker's colour (and its cross) blended into the table's.
    auto blend = [&](const std::array<int, 3>& rgb) {
      if (alpha >= 1) return rgb;
      std::array<int, 3> c{};
      for (size_t k = 0; k < 3; ++k) {
        const double site = std::min(255.0, world.table_rgb[k] * 1.18);  // the site square's colour
        c[k] = int(std::lround(site + alpha * (rgb[k] - site)));
      }
      return c;
    };
    cv::fillPoly(canvas, std::vector<std::vector<cv::Point>>{disc}, bgr(blend(world.marker_rgb)), cv::LINE_AA);
    for (double a : {kPi / 4, 3 * kPi / 4}) {
      double h = world.site_size * 0.3;
      cv::line(canvas, proj({s->center[0] - h * std::cos(a), s->center[1] - h * std::sin(a), 0}),
               proj({s->center[0] + h * std::cos(a), s->center[1] + h * std::sin(a), 0}), bgr(blend({20, 20, 20})), 3 * S,
               cv::LINE_AA);
    }
    if (style && style->hidden > 0) {
      // A pale card lying on the table over the share `hidden` of the disc's diameter.
      const double r = world.site_size * 0.42, d = r * (1 - 2 * std::clamp(style->hidden, 0.0, 1.0));
      const double ux = std::cos(style->angle), uy = std::sin(style->angle), vx = -uy, vy = ux;
      std::vector<cv::Point> card;
      for (auto [a, w] : {std::pair{d, -1.3}, {d, 1.3}, {r * 1.6, 1.3}, {r * 1.6, -1.3}}) {
        cv::Point2f q = proj({s->center[0] + a * ux + w * r * vx, s->center[1] + a * uy + w * r * vy, 0.0005});
        card.emplace_back(int(std::lround(q.x)), int(std::lround(q.y)));
      }
      cv::fillConvexPoly(canvas, card, cv::Scalar(222, 226, 228), cv::LINE_AA);
    }
    out.blocked.push_back(b);
  }
  // Block placements.
  struct Placed {
    int id;
    std::string site;
    int level;
    double x, y;
  };
  std::vector<Placed> placed;
  std::vector<int> staged;
  std::vector<bool> in_tower(cat.blocks.size(), false);
  if (spec.kind == SceneKind::state) {
    for (const Task::Stack& t : task.state) {
      const Site* s = world.find_site(t.site);
      if (!s) throw PerceptionError("", "task places a tower on unknown site '" + t.site + "'");
      for (size_t k = 0; k < t.blocks.size(); ++k) {
        if (!cat.find(t.blocks[k])) throw PerceptionError("", "task names unknown block id " + std::to_string(t.blocks[k]));
        placed.push_back({t.blocks[k], t.site, int(k) + 1, s->center[0], s->center[1]});
        in_tower[size_t(t.blocks[k])] = true;
      }
    }
  }
  for (int id : task.blocks) {
    if (!cat.find(id)) throw PerceptionError("", "task names unknown block id " + std::to_string(id));
    if (!in_tower[size_t(id)]) staged.push_back(id);
  }
  // The staging area's rows; more blocks than two rows hold (tasks with spares) go in three
  // rows of as many as needed, closer together, about the same centre.
  int per_row = world.staging_per_row;
  double dx = world.staging_step[0], dy = world.staging_step[1], x0 = world.staging_origin[0];
  if (int(staged.size()) > 2 * per_row) {
    const double centre = x0 + (per_row - 1) * dx / 2 + 0.35 * dx, span = (per_row - 1) * dx * 1.12;
    per_row = int((staged.size() + 2) / 3);
    dx = std::min(dx, span / std::max(1, per_row - 1));
    dy *= 0.95;
    x0 = centre - (per_row - 1) * dx / 2;
  }
  const int full = int(staged.size()) / per_row * per_row;  // a last, shorter row ends at the right
  for (size_t i = 0; i < staged.size(); ++i) {
    int r = int(i) / per_row, c = int(i) % per_row;
    if (per_row != world.staging_per_row && int(i) >= full) c += per_row - (int(staged.size()) - full);
    placed.push_back({staged[i], "", 0, x0 + c * dx, world.staging_origin[1] + r * dy});
  }
  const int fs = 128;
  const double bs = world.block_size;
  std::vector<Panel> panels;
  std::vector<int> panel_block;  // index into out.blocks, or -1 for clutter
  auto make_panel = [&](double x, double y, double zc, double size) {
    Panel p;
    double nx = cam.position[0] - x, ny = cam.position[1] - y, nn = std::hypot(nx, ny);
    p.n = {nx / nn, ny / nn, 0};
    p.u = {-p.n[1], p.n[0], 0};
    p.size = size;
    p.center = {x + p.n[0] * size / 2, y + p.n[1] * size / 2, zc};
    double depth = 0;
    proj(p.center, &depth);
    p.depth = depth;
    return p;
  };
  for (const Placed& pl : placed) {
    const Block& info = *cat.find(pl.id);
    const bool distractor = task.is_distractor(pl.id);
    double zc = (std::max(pl.level, 1) - 1) * world.level_height + bs / 2;
    Panel p = make_panel(pl.x, pl.y, zc, bs);
    p.face = cv::Mat(fs, fs, CV_8UC3, bgr(world.rgb(info.color)));
    if (!distractor) {
      texture(p.face, cat.texture_pattern(info.material), rng);
    } else if (const Task::LookAlike* la = task.lookalike(pl.id)) {
      // A look-alike: the plain face with a faint texture of another material over it.
      cv::Mat textured = p.face.clone();
      texture(textured, cat.texture_pattern(la->material), rng);
      const double st = std::clamp(la->strength, 0.0, 1.0);
      cv::addWeighted(textured, st, p.face, 1 - st, 0, p.face);
    }
    draw_tag(p.face, detail::tag_cells(pl.id), world.tag_center, world.tag_fraction);
    auto ol = outline(cat.outline_pattern(info.shape), fs, world.corner_cut);
    p.alpha = cv::Mat(fs, fs, CV_8UC1, cv::Scalar(0));
    cv::fillPoly(p.alpha, std::vector<std::vector<cv::Point>>{ol}, cv::Scalar(255), cv::LINE_AA);
    cv::polylines(p.face, std::vector<std::vector<cv::Point>>{ol}, true, bgr(world.rgb(info.color), 0.35), 3, cv::LINE_AA);
    TrueBlock tb;
    tb.id = pl.id;
    tb.constant = info.constant;
    tb.site = pl.site;
    tb.level = pl.level;
    tb.center = {pl.x, pl.y, zc};
    tb.yaw = std::atan2(p.n[1], p.n[0]);
    tb.distractor = distractor;
    const double h = 0.4 * world.tag_fraction;  // half the black square, face units
    const double cu[4][2] = {{-1, 1}, {1, 1}, {1, -1}, {-1, -1}};
    if (nz.occlusion > 0 && rng.uniform(0.0, 1.0) < 0.2 * nz.occlusion) {
      // An occluder (a finger-like strip) over one edge of the tag.
      double f = rng.uniform(0.03, std::max(0.031, 0.12 * nz.occlusion));
      int edge = rng.uniform(0, 4);
      double tx0 = world.tag_center[0] - h, ty0 = world.tag_center[1] - h, side = 2 * h;
      cv::Rect2d r = edge == 0 ? cv::Rect2d(tx0 - 0.05, ty0 - 0.05, side + 0.1, side * f + 0.05)
                   : edge == 1 ? cv::Rect2d(tx0 - 0.05, ty0 + side * (1 - f), side + 0.1, side * f + 0.05)
                   : edge == 2 ? cv::Rect2d(tx0 - 0.05, ty0 - 0.05, side * f + 0.05, side + 0.1)
                               : cv::Rect2d(tx0 + side * (1 - f), ty0 - 0.05, side * f + 0.05, side + 0.1);
      cv::Scalar skin(rng.uniform(90, 140), rng.uniform(120, 170), rng.uniform(170, 220));
      cv::rectangle(p.face, cv::Point(int(r.x * fs), int(r.y * fs)), cv::Point(int((r.x + r.width) * fs), int((r.y + r.height) * fs)),
                    skin, cv::FILLED);
      tb.tag_visible = 1 - f;
    }
    for (int k = 0; k < 4; ++k) {
      cv::Point2f q = proj(face_point(p, world.tag_center[0] + cu[k][0] * h, world.tag_center[1] + cu[k][1] * h));
      tb.tag_corners[size_t(k)] = {(q.x + 0.5) / S - 0.5, (q.y + 0.5) / S - 0.5};
    }
    panels.push_back(std::move(p));
    panel_block.push_back(int(out.blocks.size()));
    out.blocks.push_back(tb);
  }
  // Clutter cards: unused ids and near-miss codes, standing around the grid.
  std::vector<std::array<double, 2>> slots = {{0.33, 0.0},   {0.33, 0.15},  {-0.33, -0.12}, {-0.33, 0.03}, {-0.33, 0.18},
                                              {-0.1, 0.32},  {0.07, 0.32},  {0.22, 0.3},    {-0.36, -0.3}};
  int ncards = std::min<int>(int(slots.size()), int(std::lround(2 * nz.clutter)));
  for (int k = 0; k < ncards; ++k) {
    int pick = rng.uniform(k, int(slots.size()));
    std::swap(slots[size_t(k)], slots[size_t(pick)]);
    TrueClutter tc;
    std::vector<int> flip;
    if (rng.uniform(0, 3) == 0) {
      tc.code_of = rng.uniform(int(cat.blocks.size()), detail::tag_count());
    } else {
      tc.code_of = rng.uniform(0, int(cat.blocks.size()));
      tc.flipped = rng.uniform(1, 4);
      while (int(flip.size()) < tc.flipped) {
        int b = rng.uniform(0, detail::tag_bits());
        if (std::find(flip.begin(), flip.end(), b) == flip.end()) flip.push_back(b);
      }
    }
    double size = bs * rng.uniform(0.8, 1.2);
    Panel p = make_panel(slots[size_t(k)][0], slots[size_t(k)][1], size / 2, size);
    p.face = cv::Mat(fs, fs, CV_8UC3, cv::Scalar(225, 228, 230));
    draw_tag(p.face, detail::tag_cells(tc.code_of, flip), {0.5, 0.5}, 0.7);
    p.alpha = cv::Mat(fs, fs, CV_8UC1, cv::Scalar(255));
    cv::Point2f q = proj(p.center);
    tc.center_px = {(q.x + 0.5) / S - 0.5, (q.y + 0.5) / S - 0.5};
    out.clutter.push_back(tc);
    panels.push_back(std::move(p));
    panel_block.push_back(-1);
  }
  // Painter's algorithm: farthest panel first.
  std::vector<size_t> order(panels.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return panels[a].depth > panels[b].depth; });
  for (size_t i : order) draw_panel(canvas, panels[i], proj);

  cv::Mat img;
  if (S > 1)
    cv::resize(canvas, img, cv::Size(cam.width, cam.height), 0, 0, cv::INTER_AREA);
  else
    img = canvas;
  // Optics, then exposure, then the sensor, then compression.
  if (nz.defocus > 0) cv::GaussianBlur(img, img, cv::Size(0, 0), 0.5 * nz.defocus);
  if (nz.motion > 0) {
    int len = 1 + int(std::lround(1.2 * nz.motion));
    int ks = len | 1;
    cv::Mat k(ks, ks, CV_32F, cv::Scalar(0));
    double a = rng.uniform(0.0, kPi);
    cv::line(k, cv::Point2d(ks / 2.0 - 0.5 - std::cos(a) * len / 2.0, ks / 2.0 - 0.5 - std::sin(a) * len / 2.0),
             cv::Point2d(ks / 2.0 - 0.5 + std::cos(a) * len / 2.0, ks / 2.0 - 0.5 + std::sin(a) * len / 2.0), cv::Scalar(1), 1,
             cv::LINE_AA);
    k /= cv::sum(k)[0];
    cv::filter2D(img, img, -1, k);
  }
  if (nz.contrast > 0) {
    double g = std::max(0.2, 1 - 0.22 * nz.contrast), shift = (rng.uniform(0, 2) ? 1 : -1) * 15 * nz.contrast;
    img.convertTo(img, CV_8U, g, 128 * (1 - g) + shift);
  }
  if (nz.pixel > 0) {
    cv::Mat n(img.size(), CV_16SC3);
    rng.fill(n, cv::RNG::NORMAL, 0, 4 * nz.pixel);
    cv::Mat f;
    img.convertTo(f, CV_16SC3);
    f += n;
    f.convertTo(img, CV_8UC3);
  }
  if (nz.jpeg > 0) {
    int q = std::clamp(int(std::lround(95 - 25 * nz.jpeg)), 5, 100);
    img = decode_image(encode_jpeg(img, q));
  }
  out.image = img;
  // Gamma(x) of the scene: per block its presence, then the attributes drawn as texture, colour
  // and outline (the block world's material, color, shape, in that order), then those not drawn;
  // a withheld one not for a distractor.
  std::vector<size_t> attr_order;
  for (const std::string* name : {&cat.texture_attribute, &cat.colour_attribute, &cat.outline_attribute})
    if (int i = cat.attribute(*name); !name->empty() && i >= 0) attr_order.push_back(size_t(i));
  for (size_t i = 0; i < cat.attributes.size(); ++i)
    if (cat.attributes[i].drawn_as.empty()) attr_order.push_back(i);
  for (const TrueBlock& b : out.blocks) {
    const Block& info = *cat.find(b.id);
    out.true_atoms.push_back(spec.object_predicate + "(" + info.constant + ")");
    for (size_t i : attr_order) {
      if (b.distractor && cat.attributes[i].withheld_for_distractors) continue;
      out.true_atoms.push_back(cat.attributes[i].name + "(" + info.constant + "," + info.values.at(i) + ")");
    }
    if (spec.kind == SceneKind::state && !b.site.empty())
      out.true_atoms.push_back("at(" + info.constant + "," + b.site + "," + world.levels.at(size_t(b.level - 1)) + ")");
  }
  for (const std::string& s : out.blocked) out.true_atoms.push_back(spec.blocked_predicate + "(" + s + ")");
  return out;
}

}  // namespace strata::perception
