// strata's image files (image_io.hpp) against OpenCV's codecs: every format and pixel layout
// cv::imencode writes decodes to the pixels cv::imdecode(IMREAD_COLOR) gives, strata's PNG and
// JPEG encoders write the bytes cv::imencode writes with its defaults, and bad data is an error
// naming the source.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "strata/perception/image_io.hpp"
#include "strata/perception/render.hpp"
#include "strata/perception/world.hpp"

namespace sp = strata::perception;

namespace {

// A textured test image: a gradient, a circle and noise (seeded), 8-bit BGR.
cv::Mat test_image(int w = 97, int h = 61) {
  cv::Mat m(h, w, CV_8UC3);
  cv::RNG rng(7);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      m.at<cv::Vec3b>(y, x) = {uint8_t(x * 255 / w), uint8_t(y * 255 / h), uint8_t(rng.uniform(0, 256))};
  cv::circle(m, {w / 2, h / 2}, h / 3, {20, 200, 90}, -1);
  return m;
}

std::vector<uint8_t> cv_encode(const std::string& ext, const cv::Mat& m, const std::vector<int>& params = {}) {
  std::vector<uint8_t> buf;
  EXPECT_TRUE(cv::imencode(ext, m, buf, params)) << ext;
  return buf;
}

void expect_same_pixels(const std::vector<uint8_t>& bytes, const std::string& what) {
  cv::Mat ref = cv::imdecode(bytes, cv::IMREAD_COLOR);
  ASSERT_FALSE(ref.empty()) << what;
  cv::Mat ours = sp::decode_image(bytes, what);
  ASSERT_EQ(ours.type(), CV_8UC3) << what;
  ASSERT_EQ(ours.size(), ref.size()) << what;
  EXPECT_EQ(cv::norm(ours, ref, cv::NORM_INF), 0) << what;
}

}  // namespace

TEST(ImageIo, DecodesWhatOpenCvEncodesAsOpenCvDoes) {
  const cv::Mat bgr = test_image();
  cv::Mat grey, bgra, grey16, bgr16;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(bgr, bgra, cv::COLOR_BGR2BGRA);
  grey.convertTo(grey16, CV_16U, 257);
  bgr.convertTo(bgr16, CV_16U, 257, 3);
  expect_same_pixels(cv_encode(".png", bgr), "png bgr");
  expect_same_pixels(cv_encode(".png", grey), "png grey");
  expect_same_pixels(cv_encode(".png", bgra), "png bgra");
  expect_same_pixels(cv_encode(".png", grey16), "png grey16");
  expect_same_pixels(cv_encode(".png", bgr16), "png bgr16");
  expect_same_pixels(cv_encode(".png", grey > 128, {cv::IMWRITE_PNG_BILEVEL, 1}), "png 1-bit");
  for (int q : {95, 50, 10}) {
    expect_same_pixels(cv_encode(".jpg", bgr, {cv::IMWRITE_JPEG_QUALITY, q}), "jpeg q" + std::to_string(q));
    expect_same_pixels(cv_encode(".jpg", grey, {cv::IMWRITE_JPEG_QUALITY, q}), "jpeg grey q" + std::to_string(q));
  }
  expect_same_pixels(cv_encode(".jpg", bgr, {cv::IMWRITE_JPEG_PROGRESSIVE, 1}), "jpeg progressive");
  expect_same_pixels(cv_encode(".bmp", bgr), "bmp 24");
  expect_same_pixels(cv_encode(".bmp", grey), "bmp 8 (palette)");
  expect_same_pixels(cv_encode(".bmp", bgra), "bmp 32");
  expect_same_pixels(cv_encode(".ppm", bgr), "ppm binary");
  expect_same_pixels(cv_encode(".pgm", grey), "pgm binary");
  expect_same_pixels(cv_encode(".ppm", bgr, {cv::IMWRITE_PXM_BINARY, 0}), "ppm ascii");
  expect_same_pixels(cv_encode(".pgm", grey, {cv::IMWRITE_PXM_BINARY, 0}), "pgm ascii");
}

TEST(ImageIo, EncodesTheBytesOpenCvWritesByDefault) {
  const cv::Mat bgr = test_image(131, 77);
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  EXPECT_EQ(sp::encode_png(bgr), cv_encode(".png", bgr));
  EXPECT_EQ(sp::encode_png(grey), cv_encode(".png", grey));
  for (int q : {95, 70, 20, 5}) {
    EXPECT_EQ(sp::encode_jpeg(bgr, q), cv_encode(".jpg", bgr, {cv::IMWRITE_JPEG_QUALITY, q})) << q;
    EXPECT_EQ(sp::encode_jpeg(grey, q), cv_encode(".jpg", grey, {cv::IMWRITE_JPEG_QUALITY, q})) << q;
  }
  // a rendered scene round-trips through PNG unchanged
  const std::string data = std::string(STRATA_SOURCE_DIR) + "/datasets/block_assembly";
  sp::SceneSpec spec;
  spec.noise = sp::parse_noise("pixel=1,jpeg=1");
  auto s = sp::render_scene(sp::Table::load(data + "/world.json"), sp::Catalogue::load(data + "/catalogue.json"), spec, 3);
  cv::Mat back = sp::decode_image(sp::encode_png(s.image));
  EXPECT_EQ(cv::norm(back, s.image, cv::NORM_INF), 0);
}

TEST(ImageIo, AppliesTheExifOrientationAsOpenCvDoes) {
  const cv::Mat bgr = test_image(40, 24);
  std::vector<uint8_t> jpg = cv_encode(".jpg", bgr, {cv::IMWRITE_JPEG_QUALITY, 100});
  // An APP1 Exif segment (little-endian TIFF, one IFD entry: Orientation = 6) after SOI.
  const std::vector<uint8_t> exif = {0xFF, 0xE1, 0x00, 0x22, 'E', 'x', 'i', 'f', 0, 0, 'I', 'I', 0x2A, 0, 8, 0, 0, 0,
                                     1, 0, 0x12, 0x01, 3, 0, 1, 0, 0, 0, 6, 0, 0, 0, 0, 0, 0, 0};
  jpg.insert(jpg.begin() + 2, exif.begin(), exif.end());
  cv::Mat ours = sp::decode_image(jpg);
  EXPECT_EQ(ours.size(), cv::Size(24, 40));  // rotated
  expect_same_pixels(jpg, "jpeg with Exif orientation 6");
}

TEST(ImageIo, BadDataIsAnErrorNamingTheSource) {
  const cv::Mat bgr = test_image();
  auto message = [](const std::vector<uint8_t>& bytes) {
    try {
      sp::decode_image(bytes, "x.img");
    } catch (const sp::PerceptionError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message({}), "x.img: empty image data");
  EXPECT_EQ(message({'n', 'o', 'p', 'e'}), "x.img: not a PNG, JPEG, BMP, PGM or PPM image");
  for (const char* ext : {".png", ".jpg", ".bmp", ".ppm"}) {
    std::vector<uint8_t> b = cv_encode(ext, bgr);
    for (size_t cut : {size_t(30), b.size() / 2, b.size() - 3}) {
      std::vector<uint8_t> t(b.begin(), b.begin() + long(cut));
      std::string m = message(t);
      // a truncated JPEG may still decode (libjpeg pads the missing data, as OpenCV does)
      if (std::string(ext) != ".jpg" || cut == 30) {
        EXPECT_EQ(m.rfind("x.img: cannot decode", 0), 0u) << ext << " cut at " << cut << ": " << m;
      }
    }
  }
  std::vector<uint8_t> png = cv_encode(".png", bgr);
  png[40] ^= 0xFF;  // a damaged IDAT: its CRC fails
  EXPECT_EQ(message(png).rfind("x.img: cannot decode PNG", 0), 0u) << message(png);
  EXPECT_THROW(sp::read_image_file("/nonexistent/a.png"), sp::PerceptionError);
  EXPECT_THROW(sp::read_image_file(std::filesystem::temp_directory_path().string()), sp::PerceptionError);  // a folder
  EXPECT_THROW(sp::write_image_file("/tmp/strata-image-io.gif", bgr), sp::PerceptionError);
}

TEST(ImageIo, WritesByExtensionAndReadsBack) {
  const cv::Mat bgr = test_image();
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  const auto dir = std::filesystem::temp_directory_path() / "strata-image-io-test";
  std::filesystem::create_directories(dir);
  for (const char* ext : {".png", ".ppm"}) {
    std::string p = (dir / (std::string("a") + ext)).string();
    sp::write_image_file(p, bgr);
    EXPECT_EQ(cv::norm(sp::read_image_file(p), bgr, cv::NORM_INF), 0) << ext;
    EXPECT_EQ(cv::norm(cv::imread(p, cv::IMREAD_COLOR), bgr, cv::NORM_INF), 0) << ext;
  }
  std::string pgm = (dir / "g.pgm").string();
  sp::write_image_file(pgm, grey);
  EXPECT_EQ(cv::norm(cv::imread(pgm, cv::IMREAD_GRAYSCALE), grey, cv::NORM_INF), 0);
  std::string jpg = (dir / "a.jpg").string();
  sp::write_image_file(jpg, bgr);
  EXPECT_EQ(cv::norm(sp::read_image_file(jpg), cv::imread(jpg, cv::IMREAD_COLOR), cv::NORM_INF), 0);
  std::filesystem::remove_all(dir);
}
