#include "tags.hpp"

#include <mutex>

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>

namespace strata::perception::detail {

namespace {
// A read-only family for drawing (the detector has its own per-detector families).
apriltag_family_t* family() {
  static apriltag_family_t* fam = tag36h11_create();
  return fam;
}
}  // namespace

int tag_count() { return int(family()->ncodes); }
int tag_bits() { return int(family()->nbits); }

cv::Mat tag_cells(int id, const std::vector<int>& flip) {
  apriltag_family_t* fam = family();
  const int tw = fam->total_width, start = (fam->total_width - fam->width_at_border) / 2;
  cv::Mat m(tw, tw, CV_8UC1, cv::Scalar(0));
  // As apriltag_to_image: a white ring just outside the black border, then the data bits.
  const int wb = fam->width_at_border + (fam->reversed_border ? 0 : 2);
  const int ws = (tw - wb) / 2;
  for (int i = 0; i < wb; ++i) {
    m.at<uint8_t>(ws, ws + i) = 255;
    m.at<uint8_t>(ws + wb - 1, ws + i) = 255;
    m.at<uint8_t>(ws + i, ws) = 255;
    m.at<uint8_t>(ws + i, ws + wb - 1) = 255;
  }
  const uint64_t code = fam->codes[id];
  for (uint32_t i = 0; i < fam->nbits; ++i) {
    bool on = (code >> (fam->nbits - i - 1)) & 1u;
    for (int f : flip)
      if (f == int(i)) on = !on;
    m.at<uint8_t>(int(fam->bit_y[i]) + start, int(fam->bit_x[i]) + start) = on ? 255 : 0;
  }
  return m;
}

}  // namespace strata::perception::detail
