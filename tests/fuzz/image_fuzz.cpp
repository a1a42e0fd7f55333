// image_fuzz.cpp — libFuzzer target: image files through the command line's one loading path
// (tools/cli/image.cpp: the header's dimensions against --max-pixels, then decoding). A file
// claiming more than the pixel limit must be refused from its header, before decoding; anything
// else decodes or is a PerceptionError.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "../../tools/cli/image.hpp"
#include "strata/perception/world.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<uint8_t> bytes(data, data + size);
  uint64_t w = 0, h = 0;
  (void)strata::cli::header_dims(bytes, w, h);
  static const std::string path = "/tmp/strata_image_fuzz." + std::to_string(::getpid()) + ".img";
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  const uint64_t max_pixels = 1 << 20;  // a megapixel: large claims are refused from the header
  try {
    cv::Mat img = strata::cli::read_image(path, max_pixels);
    if (uint64_t(img.cols) * uint64_t(img.rows) > max_pixels) __builtin_trap();
  } catch (const strata::perception::PerceptionError&) {
  }
  return 0;
}
