// strata/perception/image_io.hpp — reading and writing image files: PNG (libpng), JPEG (libjpeg),
// BMP and PNM (PBM/PGM/PPM), with no OpenCV image codecs.
//
// Decoding gives what cv::imdecode(bytes, cv::IMREAD_COLOR) gives: an 8-bit, 3-channel BGR image
// (grey replicated, alpha dropped, 16 bits to their high byte, palettes expanded; a JPEG's EXIF
// orientation applied). Encoding PNG and JPEG uses the settings cv::imwrite/imencode use by
// default (PNG: fastest compression, SUB filter, RLE strategy; JPEG: baseline at the given
// quality, 4:2:0), so files and pixels are the same as before strata dropped OpenCV's codecs,
// whose ~120 shared libraries (GDAL, GDCM, OpenEXR, ...) cost every process about 0.1 s to load.
//
// Example:
//   cv::Mat img = strata::perception::read_image_file("scene.png");
//   strata::perception::write_image_file("copy.png", img);
//
// Errors: PerceptionError naming the file (or "image" for bytes) and the reason: not an image
// it knows, truncated or corrupt data, a BMP or PNM variant it does not read, a failed write.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace strata::perception {

/// Decodes PNG, JPEG, BMP or PNM bytes into 8-bit BGR; `what` names the source in errors.
cv::Mat decode_image(const uint8_t* data, size_t size, const std::string& what = "image");
inline cv::Mat decode_image(const std::vector<uint8_t>& bytes, const std::string& what = "image") {
  return decode_image(bytes.data(), bytes.size(), what);
}

/// Reads and decodes a whole image file (no size limit: callers that take untrusted files check
/// the header first, as the CLI's --max-pixels does).
cv::Mat read_image_file(const std::string& path);

/// PNG bytes of an 8-bit image with 1 (grey), 3 (BGR) or 4 (BGRA) channels.
std::vector<uint8_t> encode_png(const cv::Mat& image);

/// Baseline JPEG bytes of an 8-bit grey or BGR image at `quality` (1-100).
std::vector<uint8_t> encode_jpeg(const cv::Mat& image, int quality = 95);

/// Writes an image by its extension: .png, .jpg/.jpeg (quality 95), .pgm (grey) or .ppm (BGR as
/// RGB). Throws PerceptionError naming the path on an unknown extension or a failed write.
void write_image_file(const std::string& path, const cv::Mat& image);

}  // namespace strata::perception
