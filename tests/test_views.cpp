// SPDX-License-Identifier: GPL-3.0-or-later
//
// Bird's-eye and panoramic views against independent geometry.
#include <catageo/calibration.hpp>
#include <catageo/views.hpp>

#include <gtest/gtest.h>
#include <opencv2/ccalib/omnidir.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

using namespace catageo;

namespace {
const std::string kScenes = std::string(CATAGEO_SAMPLE_DATA) + "/scenes/";
}

TEST(Birdseye, MapsProjectTheFloorPointsOfTheirPixels) {
  const UnifiedCamera cam = readCalibration(kScenes + "obstacles_outdoor_hyperbolic.yaml");
  const FloorPlane floor = FloorPlane::of(cam);
  const cv::Size size(301, 201);
  const double s = 50.0;
  cv::Mat mx, my;
  birdseyeMaps(cam, floor, size, s, mx, my);
  int checked = 0;
  for (int j = 0; j < size.height; j += 10)
    for (int i = 0; i < size.width; i += 10) {
      if (mx.at<float>(j, i) < 0) continue;
      // The floor point of the view's pixel, projected by cv::omnidir.
      const cv::Vec3d X((i - 150.0) / s, (j - 100.0) / s, 0.70);
      cv::Mat uv;
      cv::omnidir::projectPoints(cv::Mat(1, 1, CV_64FC3, cv::Scalar(X[0], X[1], X[2])), uv, cv::Vec3d(0, 0, 0),
                                 cv::Vec3d(0, 0, 0), cv::Mat(cam.cameraMatrix()), cam.xi(), cv::Mat::zeros(1, 4, CV_64F));
      EXPECT_NEAR(mx.at<float>(j, i), uv.at<cv::Vec2d>(0)[0], 1e-3);
      EXPECT_NEAR(my.at<float>(j, i), uv.at<cv::Vec2d>(0)[1], 1e-3);
      ++checked;
    }
  EXPECT_GT(checked, 300);
  // The foot of the robot is under the blind spot: not seen.
  EXPECT_LT(mx.at<float>(100, 150), 0.f);
}

struct StraightEdges {
  const char* scene;
  double half_width;  // the free floor is |x| <= half_width [m] ...
  double y_min, y_max;  // ... for y_min <= |y| <= y_max [m]
};

class BirdseyeOfLabel : public ::testing::TestWithParam<StraightEdges> {};

TEST_P(BirdseyeOfLabel, LinesUpWithTheSceneFloorPolygon) {
  // In the bird's-eye view of the exact (ray-traced) label, the free floor's
  // straight side edges lie on the columns +-half_width s + (W-1)/2: the
  // mirror geometry, the calibration derived from it and the views agree.
  const StraightEdges e = GetParam();
  const std::string base = kScenes + e.scene;
  const UnifiedCamera cam = readCalibration(base + ".yaml");
  const cv::Mat label = cv::imread(base + "_label.png", cv::IMREAD_GRAYSCALE);
  const FloorPlane floor = FloorPlane::of(cam);
  const double s = 40.0;
  const cv::Size size(241, 321);
  cv::Mat mx, my;
  birdseyeMaps(cam, floor, size, s, mx, my);
  const cv::Mat view = remapView(label, mx, my);
  double worst = 0.0;
  int rows = 0;
  for (int j = 0; j < size.height; ++j) {
    const double y = (j - 160.0) / s;
    if (std::abs(y) < e.y_min || std::abs(y) > e.y_max) continue;
    for (int side : {-1, 1}) {
      int edge = -1;  // the first non-free column going out from the axis
      for (int i = 120; i >= 0 && i < size.width; i += side)
        if (view.at<uchar>(j, i) < 128) {
          edge = i;
          break;
        }
      ASSERT_GE(edge, 0);
      const double boundary = side * e.half_width * s + 120.0;
      worst = std::max(worst, std::abs(edge - side * 0.5 - boundary));
    }
    ++rows;
  }
  EXPECT_GT(rows, 100);
  EXPECT_LE(worst, 1.0) << e.scene;
}

INSTANTIATE_TEST_SUITE_P(Scenes, BirdseyeOfLabel,
                         ::testing::Values(StraightEdges{"corridor_indoor_hyperbolic", 0.8, 0.6, 3.0},
                                           StraightEdges{"crossroads_outdoor_parabolic", 1.2, 1.6, 3.0}));

TEST(Panorama, ColumnsAreAzimuthAndRowsAreElevation) {
  const UnifiedCamera cam = readCalibration(kScenes + "crossroads_outdoor_parabolic.yaml");
  const cv::Size size(720, 120);
  cv::Mat mx, my;
  panoramaMaps(cam, size, mx, my);
  double previous = -INFINITY;
  for (int j = 0; j < size.height; j += 7) {
    cv::Vec3d s;
    ASSERT_GE(mx.at<float>(j, 90), 0.f) << j;
    ASSERT_TRUE(cam.lift({mx.at<float>(j, 90), my.at<float>(j, 90)}, s));
    EXPECT_NEAR(std::atan2(s[1], s[0]), 2 * CV_PI * 90 / 720, 1e-4);
    EXPECT_GT(s[2], previous);  // lower rows look further down
    previous = s[2];
  }
  // Paths go the same way.
  const std::vector<cv::Point2d> px = {{mx.at<float>(50, 200), my.at<float>(50, 200)}};
  const auto pano = pathToPanorama(px, cam, size);
  ASSERT_EQ(pano.size(), 1u);
  EXPECT_NEAR(pano[0].x, 200.0, 0.05);
  EXPECT_NEAR(pano[0].y, 50.0, 0.05);
}

TEST(Birdseye, PathsLandWhereTheirFloorPointsAre) {
  const UnifiedCamera cam = readCalibration(kScenes + "crossroads_outdoor_parabolic.yaml");
  const FloorPlane floor = FloorPlane::of(cam);
  cv::Vec2d u;
  ASSERT_TRUE(cam.project(cv::Vec3d(1.5, -2.0, 0.7), u));
  const auto p = pathToBirdseye({{u[0], u[1]}}, cam, floor, {501, 401}, 50.0);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NEAR(p[0].x, 1.5 * 50 + 250, 1e-6);
  EXPECT_NEAR(p[0].y, -2.0 * 50 + 200, 1e-6);
}
