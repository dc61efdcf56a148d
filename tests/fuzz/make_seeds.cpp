// SPDX-License-Identifier: GPL-3.0-or-later
//
// Writes the seed inputs of the mesh and image-path fuzzers:
//   fuzz_make_seeds REPO_ROOT OUT_DIR     (OUT_DIR/mesh, OUT_DIR/run_image)
// The committed corpora started from these (and from the calibration files
// of tests/data and data/); libFuzzer's findings are added beside them.
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

// The mesh fuzzer's input: width-2, height-2, options, anisotropy, point,
// then the mask one bit per pixel, row by row.
void writeMask(const fs::path& file, const cv::Mat& mask, uint8_t options, uint8_t anisotropy, cv::Point p) {
  std::string bytes = {static_cast<char>(mask.cols - 2), static_cast<char>(mask.rows - 2), static_cast<char>(options),
                       static_cast<char>(anisotropy), static_cast<char>(p.x * 256 / mask.cols),
                       static_cast<char>(p.y * 256 / mask.rows)};
  std::string bits((mask.total() + 7) / 8, '\0');
  for (int i = 0; i < static_cast<int>(mask.total()); ++i)
    if (mask.at<uint8_t>(i / mask.cols, i % mask.cols)) bits[i / 8] = static_cast<char>(bits[i / 8] | (1 << (i % 8)));
  std::ofstream(file, std::ios::binary) << bytes << bits;
}

cv::Mat quarter(const fs::path& png) {
  const cv::Mat full = cv::imread(png.string(), cv::IMREAD_COLOR);
  cv::Mat small;
  cv::resize(full, small, cv::Size(200, 150), 0, 0, cv::INTER_AREA);
  return small;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: fuzz_make_seeds REPO_ROOT OUT_DIR\n");
    return 64;
  }
  const fs::path root = argv[1], out = argv[2];
  fs::create_directories(out / "mesh");
  fs::create_directories(out / "run_image");

  cv::Mat disc(40, 40, CV_8U, cv::Scalar(0));
  cv::circle(disc, {20, 20}, 16, cv::Scalar(255), -1);
  writeMask(out / "mesh" / "disc", disc, 3, 0, {20, 20});
  cv::Mat ring = disc.clone();
  cv::circle(ring, {20, 20}, 6, cv::Scalar(0), -1);
  writeMask(out / "mesh" / "ring_anisotropic", ring, 2, 0x59, {30, 20});
  cv::Mat checker(16, 16, CV_8U);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) checker.at<uint8_t>(y, x) = (x + y) % 2 ? 255 : 0;
  writeMask(out / "mesh" / "checkerboard", checker, 16, 3, {8, 8});
  cv::Mat corridor(32, 64, CV_8U, cv::Scalar(0));
  cv::line(corridor, {2, 16}, {61, 16}, cv::Scalar(255), 1);
  cv::rectangle(corridor, {2, 2}, {12, 30}, cv::Scalar(255), -1);
  writeMask(out / "mesh" / "corridor", corridor, 1, 0xF0, {5, 5});
  cv::Mat holes(64, 64, CV_8U, cv::Scalar(255));
  for (int y = 4; y < 64; y += 7)
    for (int x = 4; x < 64; x += 7) cv::circle(holes, {x, y}, 1, cv::Scalar(0), -1);
  writeMask(out / "mesh" / "holes", holes, 4, 0x2F, {33, 33});

  const fs::path scenes = root / "data" / "scenes";
  const cv::Mat hall = quarter(scenes / "obstacles_indoor_parabolic.png");
  for (const char* ext : {".png", ".jpg", ".ppm", ".bmp", ".tiff", ".webp"})
    cv::imwrite((out / "run_image" / (std::string("hall") + ext)).string(), hall);
  cv::Mat grey, deep;
  cv::cvtColor(hall, grey, cv::COLOR_BGR2GRAY);
  cv::imwrite((out / "run_image" / "hall_grey.png").string(), grey);
  hall.convertTo(deep, CV_16UC3, 257.0);
  cv::imwrite((out / "run_image" / "hall_16bit.png").string(), deep);
  for (const char* scene : {"corridor_indoor_hyperbolic", "crossroads_outdoor_parabolic", "obstacles_outdoor_hyperbolic"})
    cv::imwrite((out / "run_image" / (std::string(scene) + ".png")).string(), quarter(scenes / (std::string(scene) + ".png")));
  cv::imwrite((out / "run_image" / "wrong_size.png").string(), hall(cv::Rect(0, 0, 199, 150)));
  return 0;
}
