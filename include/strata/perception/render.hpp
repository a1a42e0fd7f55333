// strata/perception/render.hpp — synthetic scenes of the block world with ground truth.
//
// A pinhole camera sees the 3x3 grid of sites on a table. Every block is a box whose front face
// (turned towards the camera) carries its tag36h11 tag (id = catalogue id, 1-cell white border),
// its colour, its material texture (distractors are plain) and its shape as the face's outline
// (cube: square corners, cylinder: rounded, prism: cut). Clutter: cards with unused tag ids and
// with near-miss codes (a catalogue code with 1-3 bits flipped). Rendering is deterministic: the
// same spec and seed give byte-identical images. Example:
//   SceneSpec spec;                       // workspace scene of world.default_task, no noise
//   spec.noise = parse_noise("pixel=2,blur=1");
//   RenderedScene s = render_scene(world, catalogue, spec, 42);
//   cv::imwrite("scene.png", s.image);    // s.truth_json() is the sidecar
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "strata/perception/world.hpp"

namespace strata::perception {

enum class SceneKind { workspace, state };

/// Noise knobs, each a level in [0, 3] (0 = off; fractional levels allowed).
struct Noise {
  double pixel = 0;      ///< additive Gaussian noise, sigma = 4 * level grey values
  double defocus = 0;    ///< Gaussian blur, sigma = 0.5 * level px
  double motion = 0;     ///< linear motion blur, length 1 + round(1.2 * level) px, random direction
  double contrast = 0;   ///< contrast scaled by 1 - 0.22 * level, exposure shifted +-15 * level
  double occlusion = 0;  ///< per tag, probability 0.2 * level of an occluder over up to 12% * level of it
  double jpeg = 0;       ///< JPEG round trip at quality 95 - 25 * level (level > 0)
  double jitter = 0;     ///< camera pose jitter: 0.6 deg * level rotation, 6 mm * level translation
  double tagsize = 0;    ///< focal length scaled by 1 - 0.18 * level (smaller tags in the image)
  double clutter = 1;    ///< number of clutter cards = 2 * level (near-miss and unused ids)
};

/// Parses "pixel=2,blur=1.5,..." (knob names as in Noise; "blur" = defocus); throws
/// std::invalid_argument naming a bad knob or level.
Noise parse_noise(const std::string& text);
std::string noise_to_string(const Noise& n);
const std::vector<std::string>& noise_knobs();
/// Sets knob `name` of `n` to `level`; a mixture `K1+K2+...` sets each of its knobs to `level`.
/// Throws std::invalid_argument for an unknown name.
void set_noise(Noise& n, const std::string& name, double level);

struct SceneSpec {
  SceneKind kind = SceneKind::workspace;
  Task task;  ///< empty blocks: the world's default task
  Noise noise;
  int supersample = 2;  ///< render at this factor and downsample (antialiasing)
  /// The predicates of the scene's true atoms: an object's, a blocked place's (a task folder's
  /// task.json facts.object and facts.blocked).
  std::string object_predicate = "block", blocked_predicate = "blocked";
};

/// Ground truth of one block in a rendered scene.
struct TrueBlock {
  int id = 0;
  std::string constant;  ///< its catalogue constant
  std::string site;  ///< "" when on the staging area
  int level = 0;     ///< 1.. on a site, 0 on the staging area
  std::array<double, 3> center{};  ///< table frame
  double yaw = 0;                  ///< radians, about z
  std::array<std::array<double, 2>, 4> tag_corners{};  ///< image px of the tag's black square
  double tag_visible = 1;  ///< fraction of the tag not covered by an occluder
  bool distractor = false;
};

/// A clutter card: a tag-like pattern lying or standing near the grid.
struct TrueClutter {
  int code_of = -1;  ///< the tag id whose code it derives from
  int flipped = 0;   ///< bits flipped from that code (0 = an unused id shown as is)
  std::array<double, 2> center_px{};
};

struct RenderedScene {
  cv::Mat image;  ///< CV_8UC3, BGR
  Camera camera;  ///< the camera actually used (with jitter and tag-size scaling)
  Camera nominal_camera;
  SceneKind kind = SceneKind::workspace;
  uint64_t seed = 0;
  Noise noise;
  std::vector<TrueBlock> blocks;
  std::vector<TrueClutter> clutter;
  std::vector<std::string> blocked;
  std::vector<Task::LookAlike> lookalikes;  ///< the task's look-alike distractors
  std::vector<Task::Marker> markers;        ///< the task's faint or partly hidden markers
  std::vector<std::string> true_atoms;  ///< Gamma(x): block/1, material/2, color/2, shape/2, blocked/1, at/3

  /// The ground-truth sidecar as JSON text (blocks, poses, sites, true atoms, camera, noise).
  std::string truth_json() const;
};

/// Renders one scene; throws PerceptionError for a task naming ids or sites that do not exist.
RenderedScene render_scene(const Table& world, const Catalogue& cat, const SceneSpec& spec, uint64_t seed);

}  // namespace strata::perception
