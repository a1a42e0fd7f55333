// The table geometry and the camera model, read from the data files.
#include "strata/perception/world.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "strata/logic/engine.hpp"
#include "strata/logic/io.hpp"

namespace strata::perception {

using nlohmann::json;

namespace {
json read_json(const std::string& path) {
  std::string text;
  try {
    text = logic::read_file(path, size_t(64) << 20);  // capped: a JSON file of ours is a few KB
  } catch (const logic::IoError& e) {
    throw PerceptionError(path, std::string("cannot read: ") + e.what());
  }
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    throw PerceptionError(path, std::string("malformed JSON: ") + e.what());
  }
}

std::array<double, 3> vec3(const json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }

void normalize(double v[3]) {
  double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  for (int i = 0; i < 3; ++i) v[i] /= n;
}

Camera camera_from(const json& c) {
  Camera cam;
  cam.width = c.at("width").get<int>();
  cam.height = c.at("height").get<int>();
  cam.fx = c.at("fx").get<double>();
  cam.fy = c.at("fy").get<double>();
  cam.cx = c.at("cx").get<double>();
  cam.cy = c.at("cy").get<double>();
  cam.position = vec3(c.at("position"));
  cam.look_at = vec3(c.at("look_at"));
  if (cam.width < 1 || cam.height < 1 || cam.fx <= 0 || cam.fy <= 0) throw std::invalid_argument("bad intrinsics");
  return cam;
}
}  // namespace

Camera Camera::scaled_to(int w, int h) const {
  Camera c = *this;
  if (w != c.width || h != c.height) {
    double kx = double(w) / c.width, ky = double(h) / c.height;
    c.fx *= kx, c.cx = (c.cx + 0.5) * kx - 0.5, c.fy *= ky, c.cy = (c.cy + 0.5) * ky - 0.5;
    c.width = w, c.height = h;
  }
  return c;
}

void Camera::extrinsics(double R[9], double t[3]) const {
  // Rows of R: the camera's x (right), y (down), z (forward) axes in the table frame.
  double z[3] = {look_at[0] - position[0], look_at[1] - position[1], look_at[2] - position[2]};
  normalize(z);
  const double up[3] = {0, 0, 1};
  double x[3] = {z[1] * up[2] - z[2] * up[1], z[2] * up[0] - z[0] * up[2], z[0] * up[1] - z[1] * up[0]};
  normalize(x);
  double y[3] = {z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0]};
  for (int i = 0; i < 3; ++i) {
    R[i] = x[i];
    R[3 + i] = y[i];
    R[6 + i] = z[i];
  }
  for (int r = 0; r < 3; ++r)
    t[r] = -(R[3 * r] * position[0] + R[3 * r + 1] * position[1] + R[3 * r + 2] * position[2]);
}

bool Camera::project(const std::array<double, 3>& p, double& u, double& v) const {
  double R[9], t[3];
  extrinsics(R, t);
  double c[3];
  for (int r = 0; r < 3; ++r) c[r] = R[3 * r] * p[0] + R[3 * r + 1] * p[1] + R[3 * r + 2] * p[2] + t[r];
  if (c[2] <= 1e-6) return false;
  u = fx * c[0] / c[2] + cx;
  v = fy * c[1] / c[2] + cy;
  return true;
}

Table Table::load(const std::string& path) {
  json j = read_json(path);
  Table w;
  try {
    w.block_size = j.at("block_size").get<double>();
    w.level_height = j.at("level_height").get<double>();
    w.site_pitch = j.at("site_pitch").get<double>();
    w.site_size = j.at("site_size").get<double>();
    w.levels = j.at("levels").get<std::vector<std::string>>();
    if (j.contains("anchor")) w.anchor = j.at("anchor").get<std::string>();
    for (const json& s : j.at("sites"))
      w.sites.push_back({s.at("name").get<std::string>(), s.at("row").get<int>(), s.at("col").get<int>(),
                         {s.at("center").at(0).get<double>(), s.at("center").at(1).get<double>()}});
    const json& st = j.at("staging");
    w.staging_origin = {st.at("origin").at(0).get<double>(), st.at("origin").at(1).get<double>()};
    w.staging_step = {st.at("dx").get<double>(), st.at("dy").get<double>()};
    w.staging_per_row = st.at("per_row").get<int>();
    const json& fl = j.at("face_layout");
    w.tag_fraction = fl.at("tag_fraction").get<double>();
    w.tag_center = {fl.at("tag_center").at(0).get<double>(), fl.at("tag_center").at(1).get<double>()};
    w.corner_cut = fl.at("corner_cut").get<double>();
    for (auto& [name, rgb] : j.at("colors_rgb").items())
      w.colors_rgb.push_back({name, {rgb.at(0).get<int>(), rgb.at(1).get<int>(), rgb.at(2).get<int>()}});
    for (int i = 0; i < 3; ++i) {
      w.table_rgb[size_t(i)] = j.at("table_rgb").at(i).get<int>();
      w.marker_rgb[size_t(i)] = j.at("marker_rgb").at(i).get<int>();
    }
    w.camera = camera_from(j.at("camera"));
    if (j.contains("default_task")) {  // optional: a scene to render when none is given
      const json& t = j.at("default_task");
      w.default_task.blocks = t.at("blocks").get<std::vector<int>>();
      w.default_task.distractors = t.at("distractors").get<std::vector<int>>();
      w.default_task.blocked = t.at("blocked").get<std::vector<std::string>>();
      for (const json& tw : t.at("state"))
        w.default_task.state.push_back({tw.at("site").get<std::string>(), tw.at("blocks").get<std::vector<int>>()});
    }
  } catch (const json::exception& e) {
    throw PerceptionError(path, std::string("bad world file: ") + e.what());
  } catch (const std::invalid_argument& e) {
    throw PerceptionError(path, std::string("bad world file: ") + e.what());
  }
  if (w.levels.empty() || w.sites.empty()) throw PerceptionError(path, "bad world file: no sites or levels");
  return w;
}

const Site* Table::find_site(const std::string& name) const {
  for (const Site& s : sites)
    if (s.name == name) return &s;
  return nullptr;
}

const Site* Table::site_at(double x, double y) const {
  for (const Site& s : sites)
    if (std::abs(x - s.center[0]) <= site_pitch / 2 && std::abs(y - s.center[1]) <= site_pitch / 2) return &s;
  return nullptr;
}

std::array<int, 3> Table::rgb(const std::string& color) const {
  for (auto& [n, v] : colors_rgb)
    if (n == color) return v;
  return {128, 128, 128};
}

Camera load_camera(const std::string& path) {
  json j = read_json(path);
  try {
    return camera_from(j.contains("camera") ? j.at("camera") : j);
  } catch (const std::exception& e) {
    throw PerceptionError(path, std::string("bad camera: ") + e.what());
  }
}

std::string camera_to_json(const Camera& c) {
  json j = {{"width", c.width}, {"height", c.height}, {"fx", c.fx}, {"fy", c.fy}, {"cx", c.cx}, {"cy", c.cy},
            {"position", c.position}, {"look_at", c.look_at}};
  return j.dump();
}

}  // namespace strata::perception
