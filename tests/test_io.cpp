// SPDX-License-Identifier: GPL-3.0-or-later
//
// Image decoding: every accepted format round-trips an image OpenCV's own
// encoder wrote; a header that declares more than the pixel limit is
// refused before decoding, whatever the format; other formats and broken
// headers are refused with a message.
#include "endless_fifo.hpp"
#include "error_message.hpp"

#include <catageo/error.hpp>
#include <catageo/io.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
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

namespace {

std::string scratch(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("catageo_io_" + std::to_string(::getpid()) + "_" + name)).string();
}

const auto errorOf = catageo::test::messageOf<Error>;

// An image whose left half is dark and right half bright: a rotation shows.
cv::Mat halves() {
  cv::Mat m(32, 32, CV_8UC3, cv::Scalar(20, 20, 20));
  m(cv::Rect(16, 0, 16, 32)).setTo(cv::Scalar(230, 230, 230));
  return m;
}

}  // namespace

TEST(ReadImage, ReadsStopAtTheBoundOfTheHeader) {
  // /dev/urandom or /dev/zero as an image: refused after its first bytes.
  const std::string fifo = scratch("fifo");
  {
    catageo::test::EndlessFifo feed(fifo, "");
    EXPECT_NE(errorOf([&] { readImage(fifo, cv::IMREAD_COLOR); }).find("not an image in a format catageo reads"),
              std::string::npos);
    EXPECT_LE(feed.written(), (size_t{64} << 10) + catageo::test::EndlessFifo::kPipeSlack);
  }
  // A PNG header of 37x53 and then no end: no more than such an image can take.
  const std::string png = encode(".png", testImage());
  {
    catageo::test::EndlessFifo feed(fifo, png.substr(0, 33));
    const std::string msg = errorOf([&] { readImage(fifo, cv::IMREAD_COLOR); });
    EXPECT_NE(msg.find("the file is larger than a 53x37 image can be"), std::string::npos) << msg;
    EXPECT_LE(feed.written(), 53 * 37 * 32 + (size_t{16} << 20) + 1 + catageo::test::EndlessFifo::kPipeSlack);
  }
}

TEST(ReadImage, TheHeaderIsCheckedAgainstTheExpectedSizeBeforeDecoding) {
  const std::string file = scratch("small.png");
  writeFileAtomically(file, encode(".png", testImage()));
  EXPECT_EQ(readImage(file, cv::IMREAD_COLOR, cv::Size(53, 37)).size(), cv::Size(53, 37));
  const std::string msg = errorOf([&] { readImage(file, cv::IMREAD_COLOR, cv::Size(800, 600)); });
  EXPECT_NE(msg.find("the image is 53x37 but the camera's images are 800x600"), std::string::npos) << msg;
  EXPECT_TRUE(isImageFile(file));
  writeFileAtomically(file, "hello");
  EXPECT_FALSE(isImageFile(file));
  EXPECT_FALSE(isImageFile(scratch("none")));
  std::filesystem::remove(file);
}

TEST(DecodeImage, TiffSizeTagsGivenTwiceAreRefused) {
  // libtiff keeps the first of duplicate tags: a header check that read
  // the last one let a 100000-pixel-wide image through.
  std::string tiff = encode(".tiff", testImage());
  const size_t width = tiffEntry(tiff, 256), height = tiffEntry(tiff, 257);
  ASSERT_GT(width, 0u);
  ASSERT_EQ(height, width + 12);
  const std::string duplicate = tiff.substr(width, 12);
  tiff[width + 2] = 4, tiff[width + 3] = 0;  // LONG
  putLe32(tiff, width + 8, 100000);
  tiff.replace(height + 12, 12, duplicate);  // the entry after ImageLength: ImageWidth again, 53
  expectRefused(tiff, "TIFF header is truncated or malformed");
}

TEST(DecodeImage, JpegMarkersWithoutLengthAreSkippedAsLibjpegSkipsThem) {
  // TEM (FF 01) has no length: read as if it had one, the walk lost the
  // real frame header.
  const cv::Mat m = testImage();
  std::string jpeg = encode(".jpg", m);
  jpeg.insert(2, "\xFF\x01", 2);
  EXPECT_EQ(decodeImage(jpeg, "tem.jpg", cv::IMREAD_COLOR).size(), m.size());
  const size_t sof = jpeg.find("\xFF\xC0");
  ASSERT_NE(sof, std::string::npos);
  jpeg[sof + 5] = 0x1F, jpeg[sof + 6] = 0x40;  // height 8000
  jpeg[sof + 7] = 0x23, jpeg[sof + 8] = 0x28;  // width 9000
  expectRefused(jpeg, "declares 9000x8000 pixels");
}

TEST(DecodeImage, AnInvalidPixelLimitIsAnError) {
  for (const char* bad : {"abc", "1e9", "0", "-5", " 100", "100px"}) {
    ::setenv("CATAGEO_MAX_PIXELS", bad, 1);
    try {
      maxImagePixels();
      ADD_FAILURE() << bad << " accepted";
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("CATAGEO_MAX_PIXELS=") + bad + ": must be a positive integer"),
                std::string::npos) << e.what();
    }
    EXPECT_THROW(decodeImage(encode(".png", testImage()), "x.png", cv::IMREAD_COLOR), InvalidArgument) << bad;
  }
  ::unsetenv("CATAGEO_MAX_PIXELS");
  EXPECT_EQ(maxImagePixels(), 64LL * 1024 * 1024);
}

TEST(DecodeImage, PixelsAreReadAsStoredWhateverTheExifOrientation) {
  // An APP1 Exif segment with Orientation = 6 (rotate 90 degrees) after SOI.
  const cv::Mat m = halves();
  const std::string plain = encode(".jpg", m);
  std::string exif = std::string("\xFF\xE1\x00\x22", 4) + std::string("Exif\0\0", 6) + std::string("II*\0\x08\0\0\0", 8) +
                     std::string("\x01\x00", 2) + std::string("\x12\x01\x03\x00\x01\x00\x00\x00\x06\x00\x00\x00", 12) +
                     std::string(4, '\0');
  ASSERT_EQ(exif.size(), 2u + 0x22u);
  const std::string oriented = plain.substr(0, 2) + exif + plain.substr(2);
  // OpenCV on its own turns it: the orientation is really there.
  const cv::Mat turned = cv::imdecode(std::vector<uchar>(oriented.begin(), oriented.end()), cv::IMREAD_COLOR);
  ASSERT_FALSE(turned.empty());
  EXPECT_GT(cv::norm(turned, decodeImage(plain, "plain.jpg", cv::IMREAD_COLOR), cv::NORM_INF), 100.0);
  EXPECT_EQ(cv::norm(decodeImage(oriented, "exif.jpg", cv::IMREAD_COLOR), decodeImage(plain, "plain.jpg", cv::IMREAD_COLOR),
                     cv::NORM_INF),
            0.0);
}

TEST(WriteFile, OnlyRegularFilesAreReplaced) {
  const std::string fifo = scratch("out.fifo"), link = scratch("out.link"), target = scratch("target");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  writeFileAtomically(target, "kept");
  ASSERT_EQ(::symlink(target.c_str(), link.c_str()), 0);
  for (bool overwrite : {false, true}) {
    EXPECT_NE(errorOf([&] { writeFileAtomically(fifo, "x", overwrite); }).find("is a FIFO: only regular files are replaced"),
              std::string::npos);
    EXPECT_NE(errorOf([&] { writeFileAtomically(link, "x", overwrite); }).find("is a symbolic link"), std::string::npos);
  }
  struct stat st {};
  ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  ASSERT_EQ(::lstat(link.c_str(), &st), 0);
  EXPECT_TRUE(S_ISLNK(st.st_mode));
  EXPECT_EQ(readFile(target), "kept");
  for (const auto& f : {fifo, link, target}) ::unlink(f.c_str());
}

TEST(WriteFile, OfConcurrentWritersWithoutOverwriteExactlyOneSucceeds) {
  // The check and the rename are one step: no second writer slips between.
  for (int pair = 0; pair < 100; ++pair) {
    const std::string out = scratch("race_" + std::to_string(pair));
    std::atomic<int> ready{0}, wins{0};
    std::string winner;
    std::mutex m;
    auto writer = [&](const std::string& content) {
      ++ready;
      while (ready.load() < 2) {
      }
      try {
        writeFileAtomically(out, content, false);
        ++wins;
        const std::lock_guard<std::mutex> lock(m);
        winner = content;
      } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find("exists"), std::string::npos) << e.what();
      }
    };
    std::thread a(writer, "first"), b(writer, "second");
    a.join();
    b.join();
    EXPECT_EQ(wins.load(), 1) << "pair " << pair;
    EXPECT_EQ(readFile(out), winner);
    ::unlink(out.c_str());
  }
}

TEST(WriteFile, NamesUpToNameMaxAreWritten) {
  // The temporary name is shortened, not 12 characters longer.
  const std::string out = scratch(std::string(200, 'n'));
  ASSERT_LE(std::filesystem::path(out).filename().string().size(), 255u);
  const std::string longest = out + std::string(255 - std::filesystem::path(out).filename().string().size(), 'x');
  writeFileAtomically(longest, "long");
  EXPECT_EQ(readFile(longest), "long");
  ::unlink(longest.c_str());
}

TEST(WriteImage, FormatsThatCannotKeepTheValuesAreRefused) {
  const cv::Mat map(4, 5, CV_32F, cv::Scalar(0.25f)), deep(4, 5, CV_16U, cv::Scalar(300));
  const std::string png = scratch("map.png"), jpg = scratch("deep.jpg"), tiff = scratch("map.tiff");
  std::string msg = errorOf([&] { writeImage(png, map); });
  EXPECT_NE(msg.find(".png cannot keep the values of a 32-bit float image (they would become 8-bit): write a .tiff"),
            std::string::npos) << msg;
  msg = errorOf([&] { writeImage(jpg, deep); });
  EXPECT_NE(msg.find(".jpg cannot keep the values of a 16-bit image"), std::string::npos) << msg;
  EXPECT_FALSE(std::filesystem::exists(png));
  EXPECT_FALSE(std::filesystem::exists(jpg));
  writeImage(tiff, map);
  EXPECT_EQ(cv::norm(readImage(tiff, cv::IMREAD_UNCHANGED), map, cv::NORM_INF), 0.0);
  writeImage(png, deep);
  EXPECT_EQ(cv::norm(readImage(png, cv::IMREAD_UNCHANGED), deep, cv::NORM_INF), 0.0);
  for (const auto& f : {png, tiff}) ::unlink(f.c_str());
}
