// The command line's one image-loading path (image.hpp): header check, then decoding.
#include "image.hpp"

#include <cstring>
#include <fstream>
#include <vector>


#include "cli.hpp"
#include "strata/perception/image_io.hpp"
#include "strata/perception/world.hpp"

namespace strata::cli {

namespace sp = strata::perception;

// Image dimensions from the file header (PNG, JPEG, BMP, PGM/PPM), without decoding.
bool header_dims(const std::vector<uint8_t>& b, uint64_t& w, uint64_t& h) {
  auto be32 = [&](size_t i) { return uint64_t(b[i]) << 24 | uint64_t(b[i + 1]) << 16 | uint64_t(b[i + 2]) << 8 | b[i + 3]; };
  if (b.size() >= 24 && std::memcmp(b.data(), "\x89PNG\r\n\x1a\n", 8) == 0 && std::memcmp(&b[12], "IHDR", 4) == 0) {
    w = be32(16), h = be32(20);
    return true;
  }
  if (b.size() >= 4 && b[0] == 0xFF && b[1] == 0xD8) {
    size_t i = 2;
    while (i + 9 < b.size()) {
      if (b[i] != 0xFF) return false;
      uint8_t m = b[i + 1];
      if (m == 0xFF) { ++i; continue; }
      size_t len = size_t(b[i + 2]) << 8 | b[i + 3];
      if ((m >= 0xC0 && m <= 0xCF) && m != 0xC4 && m != 0xC8 && m != 0xCC) {
        h = uint64_t(b[i + 5]) << 8 | b[i + 6];
        w = uint64_t(b[i + 7]) << 8 | b[i + 8];
        return true;
      }
      if (m == 0xD8 || (m >= 0xD0 && m <= 0xD7)) { i += 2; continue; }
      i += 2 + len;
    }
    return false;
  }
  if (b.size() >= 26 && b[0] == 'B' && b[1] == 'M') {
    auto le32 = [&](size_t i) { return int64_t(int32_t(uint32_t(b[i]) | uint32_t(b[i + 1]) << 8 | uint32_t(b[i + 2]) << 16 | uint32_t(b[i + 3]) << 24)); };
    w = uint64_t(std::llabs(le32(18))), h = uint64_t(std::llabs(le32(22)));
    return true;
  }
  if (b.size() >= 3 && b[0] == 'P' && b[1] >= '1' && b[1] <= '6') {
    std::string head(b.begin(), b.begin() + long(std::min<size_t>(b.size(), 512)));
    std::istringstream in(head.substr(2));
    std::string tok;
    std::vector<uint64_t> v;
    while (v.size() < 2 && in >> tok) {
      if (tok[0] == '#') { std::getline(in, tok); continue; }
      try { v.push_back(std::stoull(tok)); } catch (...) { return false; }
    }
    if (v.size() < 2) return false;
    w = v[0], h = v[1];
    return true;
  }
  return false;
}

cv::Mat read_image(const std::string& path, uint64_t max_pixels) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw sp::PerceptionError(path, "cannot open file");
  // The header first (the dimensions of a JPEG may follow up to a few hundred KB of metadata);
  // the rest of the file is read only when the image is within the pixel limit.
  const size_t head = 1 << 20;
  std::vector<uint8_t> buf(head);
  in.read(reinterpret_cast<char*>(buf.data()), std::streamsize(head));
  buf.resize(size_t(in.gcount()));
  bool more = buf.size() == head && in.peek() != std::char_traits<char>::eof();
  auto read_rest = [&] {
    std::vector<uint8_t> chunk(1 << 20);
    while (in) {
      in.read(reinterpret_cast<char*>(chunk.data()), std::streamsize(chunk.size()));
      buf.insert(buf.end(), chunk.begin(), chunk.begin() + in.gcount());
      if (buf.size() > kMaxImageFileBytes)
        throw sp::PerceptionError(path, "file is larger than " + std::to_string(kMaxImageFileBytes >> 20) + " MB");
    }
    if (in.bad()) throw sp::PerceptionError(path, "read error");
    more = false;
  };
  if (buf.empty()) throw sp::PerceptionError(path, "empty file");
  uint64_t w = 0, h = 0;
  bool dims = header_dims(buf, w, h);
  if (!dims && more) {
    read_rest();
    dims = header_dims(buf, w, h);
  }
  if (!dims) throw sp::PerceptionError(path, "not a PNG, JPEG, BMP, PGM or PPM image (unreadable header)");
  if (w == 0 || h == 0) throw sp::PerceptionError(path, "image header gives zero width or height");
  if (w * h > max_pixels)
    throw sp::PerceptionError(path, "image is " + std::to_string(w) + "x" + std::to_string(h) + ", over --max-pixels " +
                                        std::to_string(max_pixels));
  if (more) read_rest();
  return sp::decode_image(buf, path);  // PerceptionError(path, "cannot decode PNG: ...") and the like
}

sp::Population population_option(const std::string& text) {
  try {
    return sp::parse_population(text);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--population: ") + e.what());
  }
}

}  // namespace strata::cli
