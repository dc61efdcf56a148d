// SPDX-License-Identifier: GPL-3.0-or-later
//
// Image decoding: every accepted format round-trips an image OpenCV's own
// encoder wrote; a header that declares more than the pixel limit is
// refused before decoding, whatever the format; other formats and broken
// headers are refused with a message.
#include <catageo/error.hpp>
#include <catageo/io.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cstdint>
#include <string>
#include <vector>

using namespace catageo;

namespace {

// Smooth colour ramps: lossy JPEG stays within a few grey levels of them.
cv::Mat testImage() {
  cv::Mat m(37, 53, CV_8UC3);
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) m.at<cv::Vec3b>(y, x) = cv::Vec3b(4 * x, 6 * y, 2 * (x + y));
  return m;
}

std::string encode(const std::string& ext, const cv::Mat& m) {
  std::vector<uchar> buf;
  const std::vector<int> lossless = ext == ".webp" ? std::vector<int>{cv::IMWRITE_WEBP_QUALITY, 101} : std::vector<int>{};
  if (!cv::imencode(ext, m, buf, lossless)) return {};
  return std::string(buf.begin(), buf.end());
}

void putLe32(std::string& b, size_t i, uint32_t v) {
  for (int k = 0; k < 4; ++k) b[i + k] = static_cast<char>((v >> (8 * k)) & 0xFF);
}
void putBe32(std::string& b, size_t i, uint32_t v) {
  for (int k = 0; k < 4; ++k) b[i + k] = static_cast<char>((v >> (24 - 8 * k)) & 0xFF);
}

// The first directory entry of a little-endian TIFF with this tag.
size_t tiffEntry(const std::string& b, uint16_t tag) {
  auto u16 = [&](size_t i) { return static_cast<unsigned>(static_cast<uint8_t>(b[i]) | (static_cast<uint8_t>(b[i + 1]) << 8)); };
  const size_t ifd = u16(4) | (u16(6) << 16);
  for (size_t k = 0, n = u16(ifd); k < n; ++k)
    if (u16(ifd + 2 + 12 * k) == tag) return ifd + 2 + 12 * k;
  return 0;
}

void expectRefused(const std::string& bytes, const std::string& words) {
  try {
    decodeImage(bytes, "input.img", cv::IMREAD_COLOR);
    FAIL() << "accepted; expected: " << words;
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("input.img"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(DecodeImage, EveryAcceptedFormatRoundTrips) {
  const cv::Mat m = testImage();
  for (const std::string ext : {".png", ".bmp", ".ppm", ".pam", ".tiff", ".webp", ".jpg"}) {
    const std::string bytes = encode(ext, m);
    ASSERT_FALSE(bytes.empty()) << ext;
    const cv::Mat d = decodeImage(bytes, "x" + ext, cv::IMREAD_COLOR);
    ASSERT_EQ(d.size(), m.size()) << ext;
    // Lossless formats give the pixels back; JPEG stays close.
    if (ext == ".jpg")
      EXPECT_LT(cv::norm(d, m, cv::NORM_L1) / static_cast<double>(m.total() * 3), 3.0) << ext;
    else
      EXPECT_EQ(cv::norm(d, m, cv::NORM_INF), 0.0) << ext;
  }
  cv::Mat grey(11, 7, CV_8U, cv::Scalar(9));
  EXPECT_EQ(decodeImage(encode(".pgm", grey), "g.pgm", cv::IMREAD_UNCHANGED).size(), grey.size());
}

TEST(DecodeImage, DeclaredSizesBeyondTheLimitAreRefusedInEveryFormat) {
  const cv::Mat m = testImage();
  const std::string limit = "CATAGEO_MAX_PIXELS";
  std::string png = encode(".png", m);
  putBe32(png, 16, 100000), putBe32(png, 20, 100000);
  expectRefused(png, limit);
  std::string bmp = encode(".bmp", m);
  putLe32(bmp, 18, 100000), putLe32(bmp, 22, static_cast<uint32_t>(-100000));  // top-down
  expectRefused(bmp, limit);
  expectRefused("P6\n# a comment\n100000 100000\n255\n" + std::string(64, '\0'), limit);
  expectRefused("P7\nWIDTH 100000\nHEIGHT 100000\nDEPTH 3\nMAXVAL 255\nTUPLTYPE RGB\nENDHDR\n", limit);
  std::string tiff = encode(".tiff", m);
  ASSERT_EQ(tiff.substr(0, 2), "II");
  for (uint16_t tag : {256, 257}) {
    const size_t e = tiffEntry(tiff, tag);
    ASSERT_GT(e, 0u);
    tiff[e + 2] = 4, tiff[e + 3] = 0;  // LONG
    putLe32(tiff, e + 8, 100000);
  }
  expectRefused(tiff, limit);
  // WebP extended header: 24-bit canvas sizes minus one.
  std::string webp = "RIFF" + std::string(4, '\0') + "WEBPVP8X" + std::string(18, '\0');
  webp[24] = webp[25] = static_cast<char>(0xFF), webp[26] = 0x3F;
  webp[27] = webp[28] = static_cast<char>(0xFF), webp[29] = 0x3F;
  expectRefused(webp, limit);
  // A JPEG start of frame of 65535 x 65535.
  std::string jpeg = encode(".jpg", m);
  const size_t sof = jpeg.find("\xFF\xC0");
  ASSERT_NE(sof, std::string::npos);
  jpeg[sof + 5] = jpeg[sof + 6] = jpeg[sof + 7] = jpeg[sof + 8] = static_cast<char>(0xFF);
  expectRefused(jpeg, limit);
}

TEST(DecodeImage, TheLimitCanBeRaised) {
  const cv::Mat m = testImage();
  ::setenv("CATAGEO_MAX_PIXELS", "100", 1);
  expectRefused(encode(".png", m), "over the limit of 100 pixels");
  ::setenv("CATAGEO_MAX_PIXELS", std::to_string(m.total()).c_str(), 1);
  EXPECT_EQ(decodeImage(encode(".png", m), "x.png", cv::IMREAD_COLOR).size(), m.size());
  ::unsetenv("CATAGEO_MAX_PIXELS");
}

TEST(DecodeImage, OtherFormatsAndBrokenHeadersAreRefused) {
  expectRefused("", "empty file");
  expectRefused("GIF89a\x01\0\x01\0", "not an image in a format catageo reads");
  expectRefused("hello, world\n", "not an image in a format catageo reads");
  expectRefused("P6\n12", "header is truncated or malformed");
  expectRefused("P6\n0 12\n255\n", "size of 0x12");
  expectRefused(std::string("II*\0\xff\xff\xff\x7f", 8), "header is truncated or malformed");
  expectRefused("BM" + std::string(10, '\0'), "header is truncated or malformed");
  std::string png = encode(".png", testImage());
  expectRefused(png.substr(0, 20), "header is truncated or malformed");
  expectRefused(png.substr(0, png.size() / 2), "not an image OpenCV can decode");
}
