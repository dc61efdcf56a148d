// SPDX-License-Identifier: GPL-3.0-or-later
//
// Masks that stress the mesher and the solver: single pixels, one-pixel
// corridors, hundreds of holes, a checkerboard, a region touching the rim.
// Each either meshes into a valid mesh on which fast marching and planning
// behave, or is refused with a DataError or PlanningError; nothing crashes.
#include <catageo/calibration.hpp>
#include <catageo/eikonal.hpp>
#include <catageo/error.hpp>
#include <catageo/mesh.hpp>
#include <catageo/planning.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

using namespace catageo;

namespace {

struct StressMask {
  const char* name;
  cv::Mat (*make)();
  bool cdt_meshes, grid_meshes;  // expected: meshed, or refused with a DataError
};

cv::Mat singlePixels() {
  cv::Mat m(200, 200, CV_8U, cv::Scalar(0));
  for (int y = 5; y < 200; y += 7)
    for (int x = 5; x < 200; x += 7) m.at<uchar>(y, x) = 255;
  return m;
}
cv::Mat corridors() {
  cv::Mat m(200, 200, CV_8U, cv::Scalar(0));
  for (int y = 10; y < 190; y += 6) m.row(y).colRange(10, 190).setTo(255);  // one pixel wide
  m.col(100).rowRange(10, 190).setTo(255);
  return m;
}
cv::Mat holes() {
  cv::Mat m(300, 300, CV_8U, cv::Scalar(255));
  for (int y = 8; y < 292; y += 12)
    for (int x = 8; x < 292; x += 12) cv::circle(m, {x, y}, 2 + (x * y) % 3, cv::Scalar(0), -1);
  return m;  // about 600 holes
}
cv::Mat checkerboard() {
  cv::Mat m(120, 120, CV_8U);
  for (int y = 0; y < 120; ++y)
    for (int x = 0; x < 120; ++x) m.at<uchar>(y, x) = ((x + y) % 2) ? 255 : 0;
  return m;
}
cv::Mat touchingTheBorder() {
  cv::Mat m(100, 100, CV_8U, cv::Scalar(0));
  m(cv::Rect(0, 0, 100, 40)).setTo(255);
  return m;
}

class Stress : public ::testing::TestWithParam<StressMask> {};

}  // namespace

TEST_P(Stress, MeshesSolvesOrRefusesCleanly) {
  const cv::Mat mask = GetParam().make();
  for (bool cdt : {true, false}) {
    TriangleMesh mesh;
    const bool expected = cdt ? GetParam().cdt_meshes : GetParam().grid_meshes;
    try {
      mesh = cdt ? meshFromMask(mask, {1.0, 4.0}) : gridMesh(mask.size(), mask);
    } catch (const DataError&) {
      EXPECT_FALSE(expected) << GetParam().name << (cdt ? " cdt" : " grid") << " was refused";
      continue;  // nothing large enough to mesh: a clear refusal
    }
    EXPECT_TRUE(expected) << GetParam().name << (cdt ? " cdt" : " grid") << " was meshed";
    ASSERT_FALSE(mesh.empty());
    for (int t = 0; t < static_cast<int>(mesh.triangleCount()); ++t) ASSERT_GT(mesh.area(t), 0.0);
    FastMarching fm(mesh, MetricField::euclidean());
    fm.addBoundarySources();
    const FastMarchingSummary s = fm.solve();
    EXPECT_EQ(s.accepted + s.unreached, mesh.vertexCount());
    for (double d : fm.distances()) EXPECT_TRUE(d >= 0.0) << GetParam().name;  // finite or +inf, never NaN
    const cv::Mat r = fm.raster(mask.size());
    EXPECT_EQ(r.size(), mask.size());
    // Backtracking from any vertex ends or fails with a GeodesicError.
    const cv::Point2d p = mesh.vertices()[mesh.vertexCount() / 2];
    try {
      const auto path = fm.backtrack(p);
      EXPECT_FALSE(path.empty());
    } catch (const GeodesicError&) {
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Masks, Stress,
                         ::testing::Values(StressMask{"single_pixels", singlePixels, false, false},
                                           StressMask{"corridors", corridors, true, true},
                                           StressMask{"holes", holes, true, true},
                                           StressMask{"checkerboard", checkerboard, true, false},
                                           StressMask{"touching_the_border", touchingTheBorder, true, true}),
                         [](const ::testing::TestParamInfo<StressMask>& i) { return std::string(i.param.name); });

TEST(Stress, PlanningOnStressMasksGivesPathsOrTypedErrors) {
  const UnifiedCamera cam = readCalibration(std::string(CATAGEO_SAMPLE_DATA) + "/scenes/corridor_indoor_hyperbolic.yaml");
  cv::Mat mask(600, 800, CV_8U, cv::Scalar(0));
  // A free annulus touching the mirror rim, riddled with holes, and a
  // one-pixel corridor leading away from it.
  cv::circle(mask, {399, 299}, 300, cv::Scalar(255), -1);
  for (int k = 0; k < 300; ++k) cv::circle(mask, {100 + (k * 37) % 600, 50 + (k * 53) % 500}, 3, cv::Scalar(0), -1);
  for (const auto& [s, g] : {std::pair<cv::Point2d, cv::Point2d>{{520, 300}, {280, 300}}, {{399, 120}, {399, 480}}}) {
    try {
      const PlannedPath p = planPath(mask, cam, s, g);
      EXPECT_LE(std::hypot(p.pixels.back().x - g.x, p.pixels.back().y - g.y), 1.0);
    } catch (const PlanningError& e) {
      SUCCEED() << e.what();
    }
  }
}
