// SPDX-License-Identifier: GPL-3.0-or-later
//
// Free space against the ray-traced labels of the bundled scenes.
#include <catageo/calibration.hpp>
#include <catageo/error.hpp>
#include <catageo/freespace.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

using namespace catageo;

namespace {
const std::string kScenes = std::string(CATAGEO_SAMPLE_DATA) + "/scenes/";
}

class FreeSpaceOnSample : public ::testing::TestWithParam<const char*> {};

TEST_P(FreeSpaceOnSample, MatchesTheLabel) {
  const std::string base = kScenes + GetParam();
  const UnifiedCamera cam = readCalibration(base + ".yaml");
  const cv::Mat image = cv::imread(base + ".png", cv::IMREAD_COLOR);
  const cv::Mat label = cv::imread(base + "_label.png", cv::IMREAD_GRAYSCALE) > 127;
  ASSERT_FALSE(image.empty());
  ASSERT_FALSE(label.empty());
  const FreeSpace fs = extractFreeSpace(image, cam);
  const double iou = maskIoU(fs.mask, label, cam.domainMask());
  EXPECT_GE(iou, 0.95) << GetParam() << " threshold " << fs.threshold;
  EXPECT_EQ(fs.mask.type(), CV_8U);
  EXPECT_EQ(cv::countNonZero(fs.mask & ~cam.domainMask()), 0) << "free space only inside the mirror";
  ASSERT_FALSE(fs.outlines.empty());
  // The outline encloses the free area (less its holes).
  double area = 0.0;
  for (const auto& p : fs.outlines) area += std::abs(cv::contourArea(std::vector<cv::Point2f>(p.begin(), p.end())));
  for (const auto& p : fs.holes) area -= std::abs(cv::contourArea(std::vector<cv::Point2f>(p.begin(), p.end())));
  EXPECT_NEAR(area, cv::countNonZero(fs.mask), 0.05 * cv::countNonZero(fs.mask));
}

INSTANTIATE_TEST_SUITE_P(Scenes, FreeSpaceOnSample,
                         ::testing::Values("corridor_indoor_hyperbolic", "crossroads_outdoor_parabolic",
                                           "obstacles_indoor_parabolic", "obstacles_outdoor_hyperbolic"));

TEST(FreeSpace, AGivenThresholdIsUsed) {
  const std::string base = kScenes + "corridor_indoor_hyperbolic";
  const UnifiedCamera cam = readCalibration(base + ".yaml");
  const cv::Mat image = cv::imread(base + ".png");
  FreeSpaceOptions o;
  o.threshold = 0.05;
  const FreeSpace tight = extractFreeSpace(image, cam, o);
  EXPECT_EQ(tight.threshold, 0.05);
  const FreeSpace automatic = extractFreeSpace(image, cam);
  EXPECT_LT(cv::countNonZero(tight.mask), cv::countNonZero(automatic.mask));
}

TEST(FreeSpace, ThresholdIsTheHistogramValley) {
  // Two plateaus: 0.0-0.1 (floor) and 0.5-0.6 (beyond an edge).
  cv::Mat D(100, 100, CV_32F);
  cv::RNG rng(1);
  for (int y = 0; y < 100; ++y)
    for (int x = 0; x < 100; ++x) D.at<float>(y, x) = x < 50 ? rng.uniform(0.f, 0.1f) : rng.uniform(0.5f, 0.6f);
  const double t = automaticThreshold(D, 3.0);
  EXPECT_GT(t, 0.1);
  EXPECT_LT(t, 0.5);
}

TEST(FreeSpace, WithoutAValleyTheThresholdIsOtsusAndSaysSo) {
  // A ramp of distances with no valley, then a gap: Otsu splits at the gap.
  cv::Mat D(100, 100, CV_32F);
  for (int y = 0; y < 100; ++y)
    for (int x = 0; x < 100; ++x) D.at<float>(y, x) = x < 60 ? 0.01f * (x % 30) : 2.0f + 0.005f * (x - 60);
  const ThresholdChoice valley = chooseThreshold(D, 3.0);
  EXPECT_EQ(valley.method, ThresholdMethod::Valley);  // the gap is a valley
  // Uniform distances: no valley anywhere.
  for (int y = 0; y < 100; ++y)
    for (int x = 0; x < 100; ++x) D.at<float>(y, x) = 0.0003f * (y * 100 + x);
  const ThresholdChoice flat = chooseThreshold(D, 3.0);
  EXPECT_EQ(flat.method, ThresholdMethod::Otsu);
  EXPECT_NEAR(flat.threshold, 1.5, 0.05);  // Otsu halves a uniform distribution
  EXPECT_GT(flat.confidence, 0.7);         // 3/4 of a uniform's variance lies between its halves
  EXPECT_LT(flat.confidence, 0.8);
}

TEST(FreeSpace, TheFrontStopsAtTheThresholdWithoutChangingTheMask) {
  const std::string base = kScenes + "obstacles_indoor_parabolic";
  const UnifiedCamera cam = readCalibration(base + ".yaml");
  const cv::Mat image = cv::imread(base + ".png");
  FreeSpaceExtractor extractor(cam);
  const FreeSpace automatic = extractor.extract(image);
  EXPECT_EQ(automatic.threshold_method, ThresholdMethod::Valley);
  EXPECT_GT(automatic.confidence, 0.5);
  EXPECT_TRUE(automatic.warnings.empty());
  // Dc was computed only a little beyond the threshold...
  double reached = 0.0;
  cv::minMaxLoc(automatic.distance, nullptr, &reached, nullptr, nullptr, cam.domainMask());
  EXPECT_LT(reached, automatic.threshold + 0.1);
  // ... and the threshold and mask are those of the full histogram.
  FreeSpaceOptions full;
  full.threshold = automatic.threshold;
  EXPECT_EQ(cv::countNonZero(extractFreeSpace(image, cam, full).mask != automatic.mask), 0);
  // The extractor gives the same again on a second frame.
  EXPECT_EQ(cv::countNonZero(extractor.extract(image).mask != automatic.mask), 0);
}

TEST(FreeSpace, ImageOfTheWrongSizeIsADataError) {
  const UnifiedCamera cam = readCalibration(kScenes + "corridor_indoor_hyperbolic.yaml");
  EXPECT_THROW(extractFreeSpace(cv::Mat(100, 100, CV_8UC3, cv::Scalar(0)), cam), DataError);
  EXPECT_THROW(extractFreeSpace(cv::Mat(), cam), DataError);
}
