// strata/perception/detect.hpp — AprilTag (tag36h11) detection with Debian's libapriltag.
//
// A Detector owns a pool of apriltag detectors, each with its own family object, and lends one to
// each concurrent call (a shared apriltag detector is not thread-safe). Ids outside the catalogue
// are dropped. Each detection carries the tag's pose from apriltag's estimate_tag_pose, mapped to a
// site and a level of the grid. Example:
//   Detector det(world, catalogue);
//   std::vector<Detection> ds = det.detect(image, world.camera);
//   // ds[i].id, ds[i].hamming, ds[i].margin, ds[i].site ("" when off the grid), ds[i].level
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "strata/perception/world.hpp"

namespace strata::perception {

struct DetectorOptions {
  float decimate = 1.0f;  ///< quad_decimate
  float sigma = 0.0f;     ///< quad_sigma
  bool refine = true;     ///< refine_edges
  int threads = 1;        ///< apriltag's own worker threads per call
  int max_hamming = 2;    ///< bits corrected (apriltag_detector_add_family_bits)
};

struct Detection {
  int id = 0;
  int hamming = 0;
  double margin = 0;  ///< decision margin
  std::array<std::array<double, 2>, 4> corners{};  ///< image px, apriltag's order
  std::array<double, 2> center{};
  double size_px = 0;  ///< apparent size: sqrt of the quad's area
  std::array<double, 9> H{};  ///< homography: tag coords [-1,1]^2 -> image px (row-major)
  std::array<double, 3> tag_position{};  ///< tag centre, table frame (metres)
  std::array<double, 3> block_center{};  ///< block centre, table frame
  double pose_error = 0;  ///< estimate_tag_pose's object-space error
  std::string site;       ///< "" when off the grid
  int level = 0;          ///< 1..levels on a site, 0 when off the grid
  bool located = false;   ///< pose, site and level filled in (by detect or locate)
};

class Detector {
 public:
  Detector(const Table& world, const Catalogue& cat, DetectorOptions opts = {});
  ~Detector();
  Detector(const Detector&) = delete;
  Detector& operator=(const Detector&) = delete;

  /// Detects tags in `image` (CV_8UC1 or CV_8UC3 BGR; any size >= 1x1); `cam` is the camera that
  /// took it (intrinsics and pose, for the pose and the site mapping). Thread-safe. Throws
  /// PerceptionError for an empty image or another type.
  std::vector<Detection> detect(const cv::Mat& image, const Camera& cam) const;
  /// Fills pose, site and level of `d` from its corners (for detections made elsewhere), and sets
  /// d.located.
  void locate(Detection& d, const Camera& cam) const;

 private:
  struct Pool;
  const Table& world_;
  const Catalogue& cat_;
  DetectorOptions opts_;
  std::unique_ptr<Pool> pool_;
};

/// The homography tag coords [-1,1]^2 -> image from four corners in apriltag's order
/// ((-1,1), (1,1), (1,-1), (-1,-1)).
std::array<double, 9> homography_from_corners(const std::array<std::array<double, 2>, 4>& corners);

}  // namespace strata::perception
