// AprilTag detection: a pool of apriltag detectors (one per concurrent call, each with its own
// family), and the tag pose mapped onto the grid.
#include "strata/perception/detect.hpp"

#include <cmath>
#include <cstdlib>
#include <new>
#include <mutex>

#include <apriltag/apriltag.h>
#include <apriltag/apriltag_pose.h>
#include <apriltag/common/matd.h>
#include <apriltag/tag36h11.h>
#include <opencv2/imgproc.hpp>

namespace strata::perception {

namespace {
// libapriltag exports estimate_tag_pose but not the matd_* helpers: its matrices are one calloc'd
// block (header + data), created and freed here as matd_create / matd_destroy do.
matd_t* new_matd(unsigned rows, unsigned cols) {
  auto* m = static_cast<matd_t*>(std::calloc(1, sizeof(matd_t) + sizeof(double) * rows * cols));
  if (!m) throw std::bad_alloc();
  m->nrows = rows;
  m->ncols = cols;
  return m;
}
}  // namespace

struct Detector::Pool {
  struct Entry {
    apriltag_detector_t* td;
    apriltag_family_t* fam;
  };
  std::mutex mu;
  std::vector<Entry> free;
  DetectorOptions opts;

  Entry take() {
    {
      std::lock_guard<std::mutex> lock(mu);
      if (!free.empty()) {
        Entry e = free.back();
        free.pop_back();
        return e;
      }
    }
    Entry e{apriltag_detector_create(), tag36h11_create()};
    apriltag_detector_add_family_bits(e.td, e.fam, opts.max_hamming);
    e.td->quad_decimate = opts.decimate;
    e.td->quad_sigma = opts.sigma;
    e.td->refine_edges = opts.refine;
    e.td->nthreads = std::max(1, opts.threads);
    return e;
  }
  void give(Entry e) {
    std::lock_guard<std::mutex> lock(mu);
    free.push_back(e);
  }
  ~Pool() {
    for (Entry& e : free) {
      apriltag_detector_destroy(e.td);
      tag36h11_destroy(e.fam);
    }
  }
};

Detector::Detector(const Table& world, const Catalogue& cat, DetectorOptions opts)
    : world_(world), cat_(cat), opts_(opts), pool_(std::make_unique<Pool>()) {
  pool_->opts = opts;
}

Detector::~Detector() = default;

std::array<double, 9> homography_from_corners(const std::array<std::array<double, 2>, 4>& c) {
  cv::Point2f src[4] = {{-1, 1}, {1, 1}, {1, -1}, {-1, -1}};
  cv::Point2f dst[4];
  for (int i = 0; i < 4; ++i) dst[i] = {float(c[size_t(i)][0]), float(c[size_t(i)][1])};
  cv::Mat H = cv::getPerspectiveTransform(src, dst);
  std::array<double, 9> h{};
  for (int i = 0; i < 9; ++i) h[size_t(i)] = H.at<double>(i / 3, i % 3);
  return h;
}

void Detector::locate(Detection& d, const Camera& cam) const {
  double area = 0;
  d.center = {0, 0};
  for (int i = 0; i < 4; ++i) {
    const auto& a = d.corners[size_t(i)];
    const auto& b = d.corners[size_t((i + 1) % 4)];
    area += a[0] * b[1] - a[1] * b[0];
    d.center[0] += a[0] / 4;
    d.center[1] += a[1] / 4;
  }
  d.size_px = std::sqrt(std::abs(area) / 2);
  bool have_h = false;
  for (double v : d.H) have_h = have_h || v != 0;
  if (!have_h) d.H = homography_from_corners(d.corners);
  d.site.clear();
  d.level = 0;
  d.located = true;

  apriltag_detection_t det{};
  det.id = d.id;
  det.hamming = d.hamming;
  det.decision_margin = float(d.margin);
  det.H = new_matd(3, 3);
  for (int i = 0; i < 9; ++i) MATD_EL(det.H, i / 3, i % 3) = d.H[size_t(i)];
  for (int i = 0; i < 4; ++i) {
    det.p[i][0] = d.corners[size_t(i)][0];
    det.p[i][1] = d.corners[size_t(i)][1];
  }
  det.c[0] = d.center[0];
  det.c[1] = d.center[1];
  apriltag_detection_info_t info{&det, world_.tag_black_size(), cam.fx, cam.fy, cam.cx, cam.cy};
  apriltag_pose_t pose{nullptr, nullptr};
  d.pose_error = estimate_tag_pose(&info, &pose);
  double tc[3], bc[3];
  for (int r = 0; r < 3; ++r) {
    tc[r] = MATD_EL(pose.t, r, 0);
    bc[r] = tc[r] + MATD_EL(pose.R, r, 2) * world_.block_size / 2;  // the tag's z axis points into the block
  }
  std::free(pose.R);
  std::free(pose.t);
  std::free(det.H);
  double R[9], t[3];
  cam.extrinsics(R, t);
  auto to_table = [&](const double c[3], std::array<double, 3>& out) {
    for (int i = 0; i < 3; ++i)
      out[size_t(i)] = R[i] * (c[0] - t[0]) + R[3 + i] * (c[1] - t[1]) + R[6 + i] * (c[2] - t[2]);
  };
  to_table(tc, d.tag_position);
  to_table(bc, d.block_center);
  const Site* s = world_.site_at(d.block_center[0], d.block_center[1]);
  if (!s) return;
  double lv = (d.block_center[2] - world_.block_size / 2) / world_.level_height;
  int level = int(std::lround(lv)) + 1;
  if (level < 1 || level > int(world_.levels.size()) || std::abs(lv - (level - 1)) > 0.45) return;
  d.site = s->name;
  d.level = level;
}

std::vector<Detection> Detector::detect(const cv::Mat& image, const Camera& cam) const {
  if (image.empty()) throw PerceptionError("", "empty image");
  cv::Mat gray;
  if (image.type() == CV_8UC3)
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  else if (image.type() == CV_8UC4)
    cv::cvtColor(image, gray, cv::COLOR_BGRA2GRAY);
  else if (image.type() == CV_8UC1)
    gray = image.isContinuous() ? image : image.clone();
  else
    throw PerceptionError("", "image type must be 8-bit grey, BGR or BGRA");
  // No tag fits in fewer pixels than its 10 cells (and libapriltag mishandles tiny images).
  if (gray.cols < 10 || gray.rows < 10) return {};
  image_u8_t im{gray.cols, gray.rows, int(gray.step), gray.data};
  Pool::Entry e = pool_->take();
  zarray_t* found = apriltag_detector_detect(e.td, &im);
  pool_->give(e);
  std::vector<Detection> out;
  for (int i = 0; i < zarray_size(found); ++i) {
    apriltag_detection_t* a;
    zarray_get(found, i, &a);
    if (!cat_.find(a->id)) continue;
    Detection d;
    d.id = a->id;
    d.hamming = a->hamming;
    d.margin = a->decision_margin;
    for (int k = 0; k < 4; ++k) d.corners[size_t(k)] = {a->p[k][0], a->p[k][1]};
    for (int k = 0; k < 9; ++k) d.H[size_t(k)] = MATD_EL(a->H, k / 3, k % 3);
    locate(d, cam);
    out.push_back(d);
  }
  apriltag_detections_destroy(found);
  return out;
}

}  // namespace strata::perception
