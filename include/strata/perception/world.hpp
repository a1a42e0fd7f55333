// strata/perception/world.hpp — the table geometry and the camera model (and, from the world
// vocabulary, the block catalogue and the task).
//
// All numbers live in data files (datasets/block_assembly/catalogue.json and world.json); this
// header only gives them types. Example:
//   auto cat = Catalogue::load(std::string(dir) + "/catalogue.json");   // world::Catalogue
//   auto table = Table::load(std::string(dir) + "/world.json");
//   const Block* b = cat.find(17);       // b->constant == "b17", b->material == "brick"
//   Camera cam = table.camera;           // 640x480 pinhole, looking at the grid
#pragma once

#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "strata/logic/error.hpp"
#include "strata/world/vocabulary.hpp"

namespace strata::perception {

/// Every failure of the perception layer: `path` names the file (or "" for in-memory input).
struct PerceptionError : Error {
  PerceptionError(std::string path, const std::string& reason)
      : Error(path.empty() ? reason : path + ": " + reason), path(std::move(path)) {}
  std::string path;
};

// The catalogue, its blocks and the task are the world vocabulary's (strata/world/vocabulary.hpp),
// shared with the domain and the planner.
using world::Block;
using world::Catalogue;
using world::Task;

/// A pinhole camera: intrinsics in pixels and a pose given as a position and a look-at point in the
/// table frame (z up). `extrinsics` gives X_cam = R * X_table + t (OpenCV axes: x right, y down).
struct Camera {
  int width = 640, height = 480;
  double fx = 820, fy = 820, cx = 320, cy = 240;
  std::array<double, 3> position{0, -0.8, 0.6}, look_at{0, 0, 0};

  void extrinsics(double R[9], double t[3]) const;
  /// Projects a table-frame point; returns false when it is behind the camera.
  bool project(const std::array<double, 3>& p, double& u, double& v) const;
  /// The same camera for an image of another size (intrinsics scaled, pixel centres kept).
  Camera scaled_to(int image_width, int image_height) const;
};

struct Site {
  std::string name;  ///< "s<row><col>"
  int row = 0, col = 0;
  std::array<double, 2> center{};
};

/// The table: the geometry of its sites, blocks and staging area, the faces' layout and colours,
/// and the nominal camera (world.json).
struct Table {
  double block_size = 0.06, level_height = 0.06, site_pitch = 0.15, site_size = 0.1;
  std::vector<std::string> levels;  ///< "z1".."z4"
  std::string anchor;
  std::vector<Site> sites;
  std::array<double, 2> staging_origin{}, staging_step{};
  int staging_per_row = 6;
  double tag_fraction = 0.55;                 ///< tag side (with its white border) / face side
  std::array<double, 2> tag_center{0.5, 0.575};  ///< in face units, origin top-left
  double corner_cut = 0.3;                    ///< corner size of the shape outlines, face units
  std::vector<std::pair<std::string, std::array<int, 3>>> colors_rgb;
  std::array<int, 3> table_rgb{150, 130, 110}, marker_rgb{255, 120, 0};
  Camera camera;
  Task default_task;

  /// Reads world.json; throws PerceptionError.
  static Table load(const std::string& path);
  /// Side of a tag's black square in metres (the size apriltag's pose estimation wants).
  double tag_black_size() const { return block_size * tag_fraction * 0.8; }
  const Site* find_site(const std::string& name) const;
  /// The site whose square (site_pitch/2 around its centre) holds (x, y), or nullptr.
  const Site* site_at(double x, double y) const;
  std::array<int, 3> rgb(const std::string& color) const;
};

/// Reads / writes a camera as JSON ({"width",..,"position","look_at"}); throws PerceptionError.
Camera load_camera(const std::string& path);
std::string camera_to_json(const Camera& cam);

}  // namespace strata::perception
