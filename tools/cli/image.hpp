// The command line's one image-loading path (perceive, batch, plan --atoms IMAGE), and the
// perception option those commands share.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "strata/perception/perception.hpp"

namespace strata::cli {

/// --max-pixels' default: 40 megapixels (an 8-bit colour image of 120 MB once decoded).
inline constexpr uint64_t kDefaultMaxPixels = 40'000'000;
/// Image files are not read beyond this size.
inline constexpr uint64_t kMaxImageFileBytes = uint64_t(512) << 20;

/// The dimensions in an image file's header (PNG, JPEG, BMP, PGM/PPM), without decoding; false
/// when `bytes` (the file's start) holds no header it knows.
bool header_dims(const std::vector<uint8_t>& bytes, uint64_t& w, uint64_t& h);

/// Reads and decodes an image file (PNG, JPEG, BMP, PGM/PPM), refusing it from its header --
/// before decoding, so a small file claiming 20000x20000 pixels costs nothing -- when it has more
/// than `max_pixels`. Throws perception::PerceptionError naming the file and the reason (cannot
/// open, empty, unreadable header, zero size, over --max-pixels, too large, cannot decode).
cv::Mat read_image(const std::string& path, uint64_t max_pixels);

/// --population's value (perception::parse_population: spares or plain); a UsageError otherwise.
perception::Population population_option(const std::string& text);

}  // namespace strata::cli
