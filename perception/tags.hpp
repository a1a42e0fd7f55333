// Internal: the tag36h11 family and the cell images of its codes (shared by renderer and detector).
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace strata::perception::detail {

/// Number of codes of tag36h11 (587).
int tag_count();
/// The 10x10 cell image (CV_8UC1, 0 or 255, 1-cell white border) of code `id` with the data bits
/// listed in `flip` inverted (near-miss patterns).
cv::Mat tag_cells(int id, const std::vector<int>& flip = {});
/// Number of data bits (36).
int tag_bits();

}  // namespace strata::perception::detail
