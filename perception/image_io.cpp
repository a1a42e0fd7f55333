// Image files without OpenCV's codecs (image_io.hpp): PNG through libpng, JPEG through libjpeg,
// BMP and PNM parsed here. The PNG and JPEG settings are the ones OpenCV 4's PngDecoder/Encoder
// and JpegDecoder/Encoder use for IMREAD_COLOR and default imwrite parameters, so pixels (and
// written bytes) are what cv::imdecode / cv::imencode gave.
#include "strata/perception/image_io.hpp"

#include <algorithm>
#include <cctype>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include <jpeglib.h>
#include <png.h>
#include <zlib.h>

#include <opencv2/core.hpp>

#include "strata/perception/world.hpp"

namespace strata::perception {

namespace {

// ---------------------------------------------------------------- PNG

struct PngReadState {
  const uint8_t* data;
  size_t size, pos;
  char error[200];
};

void png_read_mem(png_structp png, png_bytep out, png_size_t n) {
  auto* s = static_cast<PngReadState*>(png_get_io_ptr(png));
  if (n > s->size - s->pos) png_error(png, "truncated data");
  std::memcpy(out, s->data + s->pos, n);
  s->pos += n;
}

void png_error_fn(png_structp png, png_const_charp msg) {
  auto* s = static_cast<PngReadState*>(png_get_error_ptr(png));
  std::snprintf(s->error, sizeof s->error, "%s", msg);
  png_longjmp(png, 1);
}
void png_write_error_fn(png_structp png, png_const_charp msg);
void png_warning_fn(png_structp, png_const_charp) {}

// Decodes into `img` (allocated here once the header is read); false with s.error on failure.
// No C++ object with a destructor lives in this frame across setjmp.
bool png_decode(PngReadState& s, cv::Mat& img) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &s, png_error_fn, png_warning_fn);
  if (!png) {
    std::snprintf(s.error, sizeof s.error, "out of memory");
    return false;
  }
  png_infop info = png_create_info_struct(png);
  png_bytep* volatile rows = nullptr;  // (volatile: read after a longjmp)
  if (!info || setjmp(png_jmpbuf(png))) {
    std::free(rows);
    png_destroy_read_struct(&png, info ? &info : nullptr, nullptr);
    if (!s.error[0]) std::snprintf(s.error, sizeof s.error, "corrupt PNG");
    return false;
  }
  png_set_read_fn(png, &s, png_read_mem);
  png_read_info(png, info);
  png_uint_32 w = 0, h = 0;
  int depth = 0, type = 0;
  png_get_IHDR(png, info, &w, &h, &depth, &type, nullptr, nullptr, nullptr);
  if (depth == 16) png_set_strip_16(png);
  png_set_strip_alpha(png);
  if (type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if ((type & PNG_COLOR_MASK_COLOR) == 0 && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (type & PNG_COLOR_MASK_COLOR) png_set_bgr(png);
  else png_set_gray_to_rgb(png);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  if (png_get_rowbytes(png, info) != size_t(w) * 3) png_error(png, "unexpected row layout");
  img.create(int(h), int(w), CV_8UC3);
  rows = static_cast<png_bytep*>(std::malloc(sizeof(png_bytep) * h));
  if (!rows) png_error(png, "out of memory");
  for (png_uint_32 y = 0; y < h; ++y) rows[y] = img.ptr<uint8_t>(int(y));
  png_read_image(png, rows);
  png_read_end(png, nullptr);
  std::free(rows);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

struct PngWriteState {
  std::vector<uint8_t>* out;
  char error[200];
};

void png_write_error_fn(png_structp png, png_const_charp msg) {
  auto* s = static_cast<PngWriteState*>(png_get_error_ptr(png));
  std::snprintf(s->error, sizeof s->error, "%s", msg);
  png_longjmp(png, 1);
}

void png_write_mem(png_structp png, png_bytep data, png_size_t n) {
  auto* s = static_cast<PngWriteState*>(png_get_io_ptr(png));
  s->out->insert(s->out->end(), data, data + n);
}
void png_flush_mem(png_structp) {}

bool png_encode(PngWriteState& s, const cv::Mat& img) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &s, png_write_error_fn, png_warning_fn);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  png_bytep* volatile rows = nullptr;
  if (!info || setjmp(png_jmpbuf(png))) {
    std::free(rows);
    png_destroy_write_struct(&png, info ? &info : nullptr);
    return false;
  }
  png_set_write_fn(png, &s, png_write_mem, png_flush_mem);
  // OpenCV's defaults (no IMWRITE_PNG_COMPRESSION given): tuned for speed
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  png_set_compression_level(png, Z_BEST_SPEED);
  png_set_compression_strategy(png, Z_RLE);
  const int ch = img.channels();
  png_set_IHDR(png, info, png_uint_32(img.cols), png_uint_32(img.rows), 8,
               ch == 1 ? PNG_COLOR_TYPE_GRAY : ch == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_RGBA,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_set_bgr(png);
  rows = static_cast<png_bytep*>(std::malloc(sizeof(png_bytep) * size_t(img.rows)));
  if (!rows) png_error(png, "out of memory");
  for (int y = 0; y < img.rows; ++y) rows[y] = const_cast<png_bytep>(img.ptr<uint8_t>(y));
  png_write_image(png, rows);
  png_write_end(png, info);
  std::free(rows);
  png_destroy_write_struct(&png, &info);
  return true;
}

// ---------------------------------------------------------------- JPEG

struct JpegError {
  jpeg_error_mgr mgr;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX];
};

void jpeg_error_exit(j_common_ptr c) {
  auto* e = reinterpret_cast<JpegError*>(c->err);
  (*c->err->format_message)(c, e->message);
  std::longjmp(e->jump, 1);
}
void jpeg_quiet(j_common_ptr, int) {}

// The EXIF orientation (1-8) in an APP1 marker, or 0.
int exif_orientation(const uint8_t* d, size_t n) {
  if (n < 14 || std::memcmp(d, "Exif\0\0", 6) != 0) return 0;
  const uint8_t* t = d + 6;
  size_t m = n - 6;
  bool le = t[0] == 'I' && t[1] == 'I';
  if (!le && !(t[0] == 'M' && t[1] == 'M')) return 0;
  auto u16 = [&](size_t i) -> unsigned { return le ? unsigned(t[i]) | unsigned(t[i + 1]) << 8 : unsigned(t[i]) << 8 | t[i + 1]; };
  auto u32 = [&](size_t i) -> size_t {
    return le ? size_t(t[i]) | size_t(t[i + 1]) << 8 | size_t(t[i + 2]) << 16 | size_t(t[i + 3]) << 24
              : size_t(t[i]) << 24 | size_t(t[i + 1]) << 16 | size_t(t[i + 2]) << 8 | size_t(t[i + 3]);
  };
  size_t ifd = u32(4);
  if (ifd + 2 > m) return 0;
  unsigned count = u16(ifd);
  for (unsigned k = 0; k < count; ++k) {
    size_t e = ifd + 2 + size_t(k) * 12;
    if (e + 12 > m) return 0;
    if (u16(e) == 0x0112) {
      unsigned v = u16(e + 8);
      return v >= 1 && v <= 8 ? int(v) : 0;
    }
  }
  return 0;
}

// As OpenCV's ApplyExifOrientation.
void apply_orientation(int o, cv::Mat& img) {
  switch (o) {
    case 2: cv::flip(img, img, 1); break;
    case 3: cv::flip(img, img, -1); break;
    case 4: cv::flip(img, img, 0); break;
    case 5: cv::transpose(img, img); break;
    case 6: cv::transpose(img, img); cv::flip(img, img, 1); break;
    case 7: cv::transpose(img, img); cv::flip(img, img, -1); break;
    case 8: cv::transpose(img, img); cv::flip(img, img, 0); break;
    default: break;
  }
}

// Decodes into `img`; false with the message in err.message. `orientation` gets the EXIF one.
bool jpeg_decode(const uint8_t* data, size_t size, cv::Mat& img, JpegError& err, int& orientation) {
  jpeg_decompress_struct c;
  c.err = jpeg_std_error(&err.mgr);
  err.mgr.error_exit = jpeg_error_exit;
  err.mgr.emit_message = jpeg_quiet;
  err.message[0] = 0;
  uint8_t* volatile cmyk_row = nullptr;  // (volatile: read after a longjmp)
  if (setjmp(err.jump)) {
    std::free(cmyk_row);
    jpeg_destroy_decompress(&c);
    return false;
  }
  jpeg_create_decompress(&c);
  jpeg_mem_src(&c, data, static_cast<unsigned long>(size));
  jpeg_save_markers(&c, JPEG_APP0 + 1, 0xFFFF);
  jpeg_read_header(&c, TRUE);
  orientation = 0;
  for (jpeg_saved_marker_ptr mk = c.marker_list; mk; mk = mk->next)
    if (mk->marker == JPEG_APP0 + 1 && !orientation) orientation = exif_orientation(mk->data, mk->data_length);
  const bool cmyk = c.num_components == 4;
  if (cmyk) {
    c.out_color_space = JCS_CMYK;
    c.out_color_components = 4;
  } else {
    c.out_color_space = JCS_EXT_BGR;
    c.out_color_components = 3;
  }
  jpeg_start_decompress(&c);
  img.create(int(c.output_height), int(c.output_width), CV_8UC3);
  if (cmyk) {
    cmyk_row = static_cast<uint8_t*>(std::malloc(size_t(c.output_width) * 4));
    if (!cmyk_row) {
      std::snprintf(err.message, sizeof err.message, "out of memory");
      std::longjmp(err.jump, 1);
    }
  }
  while (c.output_scanline < c.output_height) {
    uint8_t* row = img.ptr<uint8_t>(int(c.output_scanline));
    uint8_t* cr = cmyk_row;
    JSAMPROW r = cmyk ? cr : row;
    jpeg_read_scanlines(&c, &r, 1);
    if (cmyk)  // as OpenCV's icvCvt_CMYK2BGR_8u_C4C3R (Adobe's inverted CMYK)
      for (JDIMENSION x = 0; x < c.output_width; ++x) {
        int cc = cr[4 * x], m = cr[4 * x + 1], y = cr[4 * x + 2], k = cr[4 * x + 3];
        row[3 * x + 2] = uint8_t(k - ((255 - cc) * k >> 8));
        row[3 * x + 1] = uint8_t(k - ((255 - m) * k >> 8));
        row[3 * x + 0] = uint8_t(k - ((255 - y) * k >> 8));
      }
  }
  jpeg_finish_decompress(&c);
  std::free(cmyk_row);
  jpeg_destroy_decompress(&c);
  return true;
}

bool jpeg_encode(const cv::Mat& img, int quality, unsigned char** buf, unsigned long* len, JpegError& err) {
  jpeg_compress_struct c;
  c.err = jpeg_std_error(&err.mgr);
  err.mgr.error_exit = jpeg_error_exit;
  err.mgr.emit_message = jpeg_quiet;
  err.message[0] = 0;
  if (setjmp(err.jump)) {
    jpeg_destroy_compress(&c);
    return false;
  }
  jpeg_create_compress(&c);
  jpeg_mem_dest(&c, buf, len);
  c.image_width = JDIMENSION(img.cols);
  c.image_height = JDIMENSION(img.rows);
  const bool colour = img.channels() > 1;
  c.input_components = colour ? 3 : 1;
  c.in_color_space = colour ? JCS_EXT_BGR : JCS_GRAYSCALE;
  jpeg_set_defaults(&c);
  c.restart_interval = 0;
  jpeg_set_quality(&c, quality, TRUE);  // limited to baseline values, as OpenCV does
  jpeg_start_compress(&c, TRUE);
  while (c.next_scanline < c.image_height) {
    JSAMPROW r = const_cast<JSAMPROW>(img.ptr<uint8_t>(int(c.next_scanline)));
    jpeg_write_scanlines(&c, &r, 1);
  }
  jpeg_finish_compress(&c);
  jpeg_destroy_compress(&c);
  return true;
}

// ---------------------------------------------------------------- BMP

cv::Mat bmp_decode(const uint8_t* d, size_t n, const std::string& what) {
  auto bad = [&](const std::string& why) { return PerceptionError(what, "cannot decode BMP: " + why); };
  auto le16 = [&](size_t i) { return unsigned(d[i]) | unsigned(d[i + 1]) << 8; };
  auto le32 = [&](size_t i) { return uint32_t(d[i]) | uint32_t(d[i + 1]) << 8 | uint32_t(d[i + 2]) << 16 | uint32_t(d[i + 3]) << 24; };
  if (n < 26) throw bad("truncated header");
  const uint32_t offset = le32(10), dib = le32(14);
  int64_t w = 0, h = 0;
  unsigned bits = 0, compression = 0, colours = 0;
  if (dib == 12) {  // OS/2 BITMAPCOREHEADER
    w = le16(18), h = int16_t(le16(20)), bits = le16(24);
  } else if (dib >= 40 && n >= 54) {
    w = int32_t(le32(18)), h = int32_t(le32(22)), bits = le16(28), compression = le32(30), colours = le32(46);
  } else {
    throw bad("unknown header of " + std::to_string(dib) + " bytes");
  }
  if (w <= 0 || h == 0 || w > 65535 || h > 65535 || h < -65535) throw bad("bad size");
  const bool top_down = h < 0;
  const int rows = int(top_down ? -h : h), cols = int(w);
  if (!(compression == 0 || (compression == 3 && (bits == 32 || bits == 16))))
    throw bad("compression " + std::to_string(compression) + " is not read (uncompressed BMPs only)");
  if (bits != 1 && bits != 4 && bits != 8 && bits != 16 && bits != 24 && bits != 32)
    throw bad(std::to_string(bits) + " bits per pixel");
  // the palette (BGR0 quads; BGR triples in OS/2 files)
  std::vector<cv::Vec3b> palette;
  if (bits <= 8) {
    size_t entries = colours ? colours : (size_t(1) << bits);
    if (entries > 256) throw bad("palette of " + std::to_string(entries) + " colours");
    size_t at = 14 + dib, step = dib == 12 ? 3 : 4;
    if (at + entries * step > n) throw bad("truncated palette");
    for (size_t i = 0; i < entries; ++i) palette.push_back({d[at + i * step], d[at + i * step + 1], d[at + i * step + 2]});
  }
  // 16 and 32 bits: masks (BI_BITFIELDS after the 40-byte header, or in a V4/V5 header)
  uint32_t mask[3] = {0, 0, 0};
  if (bits == 16 || bits == 32) {
    if (compression == 3) {
      size_t at = dib >= 52 ? 14 + 40 : 14 + dib;
      if (at + 12 > n) throw bad("truncated bit fields");
      mask[0] = le32(at), mask[1] = le32(at + 4), mask[2] = le32(at + 8);
    } else if (bits == 16) {
      mask[0] = 0x7C00, mask[1] = 0x03E0, mask[2] = 0x001F;
    } else {
      mask[0] = 0xFF0000, mask[1] = 0x00FF00, mask[2] = 0x0000FF;
    }
  }
  auto channel = [](uint32_t v, uint32_t m) -> uint8_t {
    if (!m) return 0;
    int shift = 0;
    while (!((m >> shift) & 1)) ++shift;
    uint32_t max = m >> shift, x = (v & m) >> shift;
    return uint8_t((x * 255 + max / 2) / max);
  };
  const size_t stride = ((size_t(cols) * bits + 31) / 32) * 4;
  if (offset > n || stride * size_t(rows) > n - offset) throw bad("truncated pixel data");
  cv::Mat img(rows, cols, CV_8UC3);
  for (int y = 0; y < rows; ++y) {
    const uint8_t* src = d + offset + stride * size_t(top_down ? y : rows - 1 - y);
    auto* dst = img.ptr<cv::Vec3b>(y);
    for (int x = 0; x < cols; ++x) {
      if (bits <= 8) {
        unsigned idx = bits == 8 ? src[x] : bits == 4 ? (src[x / 2] >> (x % 2 ? 0 : 4)) & 15 : (src[x / 8] >> (7 - x % 8)) & 1;
        dst[x] = idx < palette.size() ? palette[idx] : cv::Vec3b(0, 0, 0);
      } else if (bits == 24) {
        dst[x] = {src[3 * x], src[3 * x + 1], src[3 * x + 2]};
      } else {
        uint32_t v = bits == 16 ? le16(size_t(src - d) + 2 * size_t(x)) : le32(size_t(src - d) + 4 * size_t(x));
        dst[x] = {channel(v, mask[2]), channel(v, mask[1]), channel(v, mask[0])};
      }
    }
  }
  return img;
}

// ---------------------------------------------------------------- PNM (PBM, PGM, PPM)

cv::Mat pnm_decode(const uint8_t* d, size_t n, const std::string& what) {
  auto bad = [&](const std::string& why) { return PerceptionError(what, "cannot decode PNM: " + why); };
  const char kind = char(d[1]);
  size_t i = 2;
  auto skip = [&] {  // whitespace and # comments
    while (i < n) {
      if (d[i] == '#') {
        while (i < n && d[i] != '\n') ++i;
      } else if (std::isspace(d[i])) {
        ++i;
      } else {
        break;
      }
    }
  };
  auto number = [&](uint64_t max) -> uint64_t {
    skip();
    if (i >= n || !std::isdigit(d[i])) throw bad("bad header or data");
    uint64_t v = 0;
    while (i < n && std::isdigit(d[i])) {
      v = v * 10 + unsigned(d[i++] - '0');
      if (v > max) throw bad("number too large");
    }
    return v;
  };
  const uint64_t w = number(65535), h = number(65535);
  const bool bitmap = kind == '1' || kind == '4';
  const uint64_t maxval = bitmap ? 1 : number(65535);
  if (w == 0 || h == 0 || maxval == 0) throw bad("zero size or maximum");
  const bool ascii = kind == '1' || kind == '2' || kind == '3';
  const int ch = kind == '3' || kind == '6' ? 3 : 1;
  if (!ascii) ++i;  // the one whitespace byte before binary data
  const size_t bytes = maxval > 255 ? 2 : 1;
  if (!ascii) {
    size_t need = bitmap ? (w + 7) / 8 * h : w * h * size_t(ch) * bytes;
    if (i > n || need > n - i) throw bad("truncated pixel data");
  }
  cv::Mat img(int(h), int(w), CV_8UC3);
  auto scale = [&](uint64_t v) -> uint8_t { return uint8_t(maxval > 255 ? std::min<uint64_t>(v, 65535) >> 8 : std::min<uint64_t>(v, 255)); };
  for (int y = 0; y < int(h); ++y) {
    auto* dst = img.ptr<cv::Vec3b>(y);
    for (int x = 0; x < int(w); ++x) {
      uint8_t px[3] = {0, 0, 0};
      if (bitmap) {
        unsigned bit = ascii ? unsigned(number(1)) : (d[i + size_t(y) * ((w + 7) / 8) + size_t(x) / 8] >> (7 - x % 8)) & 1;
        px[0] = px[1] = px[2] = bit ? 0 : 255;  // 1 is black
      } else {
        for (int c = 0; c < ch; ++c) {
          uint64_t v;
          if (ascii) {
            v = number(65535);
          } else {
            v = d[i];
            if (bytes == 2) v = v << 8 | d[i + 1];
            i += bytes;
          }
          px[c] = scale(v);
        }
        if (ch == 1) px[1] = px[2] = px[0];
      }
      dst[x] = ch == 3 ? cv::Vec3b(px[2], px[1], px[0]) : cv::Vec3b(px[0], px[0], px[0]);
    }
  }
  return img;
}

std::string lower_extension(const std::string& path) {
  auto dot = path.find_last_of('.');
  auto slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string e = path.substr(dot);
  for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

}  // namespace

cv::Mat decode_image(const uint8_t* data, size_t size, const std::string& what) {
  if (size == 0) throw PerceptionError(what, "empty image data");
  if (size >= 8 && std::memcmp(data, "\x89PNG\r\n\x1a\n", 8) == 0) {
    PngReadState s{data, size, 0, {0}};
    cv::Mat img;
    if (!png_decode(s, img)) throw PerceptionError(what, std::string("cannot decode PNG: ") + s.error);
    return img;
  }
  if (size >= 3 && data[0] == 0xFF && data[1] == 0xD8 && data[2] == 0xFF) {
    JpegError err;
    cv::Mat img;
    int orientation = 0;
    if (!jpeg_decode(data, size, img, err, orientation))
      throw PerceptionError(what, std::string("cannot decode JPEG: ") + (err.message[0] ? err.message : "corrupt data"));
    apply_orientation(orientation, img);
    return img;
  }
  if (size >= 2 && data[0] == 'B' && data[1] == 'M') return bmp_decode(data, size, what);
  if (size >= 3 && data[0] == 'P' && data[1] >= '1' && data[1] <= '6' && std::isspace(data[2]))
    return pnm_decode(data, size, what);
  throw PerceptionError(what, "not a PNG, JPEG, BMP, PGM or PPM image");
}

cv::Mat read_image_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw PerceptionError(path, "cannot open file");
  if (!std::filesystem::is_regular_file(path, ec)) throw PerceptionError(path, "not a regular file");
  std::ifstream in(path, std::ios::binary | std::ios::ate);  // (ate: the size first, then one read)
  if (!in) throw PerceptionError(path, "cannot open file");
  const std::streamoff size = in.tellg();
  if (size < 0) throw PerceptionError(path, "cannot tell the file's size");
  std::vector<uint8_t> bytes(static_cast<size_t>(size));
  in.seekg(0);
  if (!in.read(reinterpret_cast<char*>(bytes.data()), size)) throw PerceptionError(path, "read error");
  return decode_image(bytes, path);
}

std::vector<uint8_t> encode_png(const cv::Mat& image) {
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3 && image.channels() != 4))
    throw PerceptionError("", "encode_png takes an 8-bit image of 1, 3 or 4 channels");
  std::vector<uint8_t> out;
  PngWriteState s{&out, {0}};
  if (!png_encode(s, image)) throw PerceptionError("", "PNG encoding failed");
  return out;
}

std::vector<uint8_t> encode_jpeg(const cv::Mat& image, int quality) {
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3))
    throw PerceptionError("", "encode_jpeg takes an 8-bit grey or BGR image");
  if (quality < 1 || quality > 100) throw PerceptionError("", "JPEG quality must be 1 to 100");
  unsigned char* buf = nullptr;
  unsigned long len = 0;
  JpegError err;
  bool ok = jpeg_encode(image, quality, &buf, &len, err);
  std::vector<uint8_t> out;
  if (ok) out.assign(buf, buf + len);  // (libjpeg allocated buf with malloc)
  std::free(buf);
  if (!ok) throw PerceptionError("", std::string("JPEG encoding failed: ") + err.message);
  return out;
}

void write_image_file(const std::string& path, const cv::Mat& image) {
  const std::string e = lower_extension(path);
  std::vector<uint8_t> bytes;
  if (e == ".png") {
    bytes = encode_png(image);
  } else if (e == ".jpg" || e == ".jpeg") {
    bytes = encode_jpeg(image, 95);
  } else if (e == ".pgm" || e == ".ppm") {
    if (image.empty() || image.depth() != CV_8U) throw PerceptionError(path, "PNM files take 8-bit images");
    cv::Mat m = image;
    const bool grey = e == ".pgm";
    if (grey && m.channels() != 1) throw PerceptionError(path, ".pgm takes a grey image");
    if (!grey && m.channels() != 3) throw PerceptionError(path, ".ppm takes a BGR image");
    std::string head = std::string(grey ? "P5\n" : "P6\n") + std::to_string(m.cols) + " " + std::to_string(m.rows) + "\n255\n";
    bytes.assign(head.begin(), head.end());
    for (int y = 0; y < m.rows; ++y) {
      const uint8_t* r = m.ptr<uint8_t>(y);
      for (int x = 0; x < m.cols; ++x) {
        if (grey) {
          bytes.push_back(r[x]);
        } else {
          bytes.push_back(r[3 * x + 2]), bytes.push_back(r[3 * x + 1]), bytes.push_back(r[3 * x]);
        }
      }
    }
  } else {
    throw PerceptionError(path, "unknown image extension '" + e + "' (png, jpg, jpeg, pgm, ppm)");
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw PerceptionError(path, "cannot write image");
  out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  out.close();
  if (!out) throw PerceptionError(path, "cannot write image");
}

}  // namespace strata::perception
