// SPDX-License-Identifier: GPL-3.0-or-later
//
// Fast marching against exact distances: great-circle angles (sphere
// metric), Euclidean floor distances (floor metric), |x - s|_G (constant
// anisotropic metrics); backtracked geodesics against exact great circles.
#include "accuracy.hpp"
#include "test_cameras.hpp"

#include <catageo/calibration.hpp>
#include <catageo/eikonal.hpp>
#include <catageo/error.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>

using namespace catageo;
using accuracy::compare;

namespace {

const std::string kSamples = CATAGEO_SAMPLE_DATA;

// Point sources spread across the annulus of an 800x600 camera.
const std::vector<cv::Point2d> kSources = {
    {500.0, 300.0}, {399.5, 150.2}, {620.3, 420.7}, {300.0, 400.0}, {450.0, 520.0}, {250.4, 210.9}};

void expectSphereAccuracy(const std::string& calib) {
  const UnifiedCamera cam = readCalibration(kSamples + "/calib/" + calib);
  const TriangleMesh mesh = gridMesh(cam.imageSize(), cam.domainMask());
  FastMarching fm(mesh, MetricField::sphere(cam));
  for (const cv::Point2d& s : kSources) {
    fm.clearSources();
    fm.addSourcePoint(s);
    const FastMarchingSummary sum = fm.solve();
    EXPECT_EQ(sum.reason, StopReason::Exhausted);
    EXPECT_EQ(sum.unreached, 0u) << sum.briefReport();
    const auto st = compare(
        mesh, fm.distances(), [&](const cv::Point2d& u) { return sphereAngle(cam, s, u); }, {s}, 3.0,
        [&](const cv::Point2d& u) { return accuracy::greatCircleInside(cam, s, u); }, 7);
    EXPECT_GT(st.compared, 20000u);
    EXPECT_EQ(st.unreached, 0u);
    EXPECT_LE(st.mean_relative, 0.005) << calib << " source " << s;
    EXPECT_LE(st.max_relative, 0.02) << calib << " source " << s;
  }
}

cv::Mat discMask(int size, double radius) {
  cv::Mat m(size, size, CV_8U, cv::Scalar(0));
  cv::circle(m, {size / 2, size / 2}, static_cast<int>(radius), cv::Scalar(255), -1);
  return m;
}

}  // namespace

TEST(Eikonal, SphereMetricOnTheGridMatchesGreatCircleAnglesHyperbolic) {
  expectSphereAccuracy("hyperbolic_800x600.yaml");
}

TEST(Eikonal, SphereMetricOnTheGridMatchesGreatCircleAnglesParabolic) {
  expectSphereAccuracy("parabolic_800x600.yaml");
}

TEST(Eikonal, FloorMetricOnTheGridMatchesFloorDistances) {
  for (const char* calib : {"hyperbolic_800x600.yaml", "parabolic_800x600.yaml"}) {
    const UnifiedCamera cam = readCalibration(kSamples + "/calib/" + calib);
    const FloorPlane floor = FloorPlane::of(cam, 5.0);
    const MetricField Gf = MetricField::floor(cam, floor);
    const TriangleMesh mesh = gridMesh(cam.imageSize(), cam.domainMask());
    FastMarching fm(mesh, Gf);
    // Sources on the floor within 2 m of the robot.
    for (const cv::Point2d& s : {cv::Point2d(500, 300), cv::Point2d(399.5, 150.2), cv::Point2d(300, 400),
                                 cv::Point2d(480.7, 380.2), cv::Point2d(330.1, 250.6)}) {
      fm.clearSources();
      fm.addSourcePoint(s);
      fm.solve();
      const auto st = compare(
          mesh, fm.distances(), [&](const cv::Point2d& u) { return floorDistance(cam, floor, s, u); }, {s},
          3.0, [&](const cv::Point2d& u) { return accuracy::floorSegmentInside(cam, floor, s, u); }, 5);
      EXPECT_GT(st.compared, 5000u) << calib;
      EXPECT_LE(st.mean_relative, 0.005) << calib << " source " << s;
      EXPECT_LE(st.max_relative, 0.02) << calib << " source " << s;
    }
  }
}

TEST(Eikonal, ConstantAnisotropicMetricsConvergeUnderRefinement) {
  // |x - s|_G is exact for a constant metric on a convex domain.
  const cv::Mat mask = discMask(241, 115);
  const cv::Point2d s(120.3, 119.6);
  for (double ratio : {1.0, 2.0, 4.0, 10.0}) {
    for (double angle_deg : {0.0, 30.0, 70.0}) {
      const double a = angle_deg * CV_PI / 180.0;
      const cv::Matx22d R(std::cos(a), -std::sin(a), std::sin(a), std::cos(a));
      const cv::Matx22d G = R * cv::Matx22d(ratio * ratio, 0, 0, 1) * R.t();
      auto exact = [&](const cv::Point2d& x) {
        const cv::Vec2d d(x.x - s.x, x.y - s.y);
        return std::sqrt(d.dot(G * d));
      };
      // First order: the mean error about halves with the edge length.
      double previous = INFINITY;
      for (double size : {16.0, 8.0, 4.0, 2.0}) {
        const TriangleMesh mesh = meshFromMask(mask, {1.0, size});
        FastMarching fm(mesh, MetricField::constant(G));
        fm.addSourcePoint(s);
        fm.solve();
        const auto st = compare(mesh, fm.distances(), exact, {s}, 10.0);
        EXPECT_LT(st.mean_relative, 0.8 * previous) << "ratio " << ratio << " angle " << angle_deg << " size " << size;
        previous = st.mean_relative;
      }
      EXPECT_LT(previous, 0.006) << "ratio " << ratio << " angle " << angle_deg;
    }
  }
}

TEST(Eikonal, UnfoldingSplitsObtuseAngles) {
  // Anisotropy 10 makes many CGAL angles obtuse; unfolding must split them.
  const TriangleMesh mesh = meshFromMask(discMask(241, 115), {1.0, 8.0});
  FastMarching fm(mesh, MetricField::constant({100.0, 0.0, 0.0, 1.0}));
  EXPECT_GT(fm.setup().obtuse_angles, mesh.triangleCount() / 10);
  // The rest lie next to the boundary, where the walk runs out of mesh.
  EXPECT_GT(fm.setup().unfolded, 0.8 * fm.setup().obtuse_angles);
}

TEST(Eikonal, MaxDistanceComputesOnlyTheNearPart) {
  const TriangleMesh mesh = gridMesh({200, 200});
  FastMarching fm(mesh, MetricField::euclidean());
  fm.addSourcePoint({100, 100});
  FastMarchingOptions o;
  o.max_distance = 40.0;
  const FastMarchingSummary s = fm.solve(o);
  EXPECT_EQ(s.reason, StopReason::MaxDistance);
  EXPECT_GT(s.unreached, 0u);
  const auto& X = mesh.vertices();
  size_t accepted = 0;
  for (size_t v = 0; v < X.size(); ++v) {
    const double r = std::hypot(X[v].x - 100, X[v].y - 100);
    if (std::isfinite(fm.distances()[v])) {
      ++accepted;
      EXPECT_LE(fm.distances()[v], 40.0);
      EXPECT_LT(r, 40.5);
    } else {
      EXPECT_GT(r, 39.0);
    }
  }
  EXPECT_EQ(accepted, s.accepted);
  EXPECT_NEAR(accepted, CV_PI * 40 * 40, 0.05 * CV_PI * 40 * 40);
}

TEST(Eikonal, TargetStopsTheMarchEarly) {
  const TriangleMesh mesh = gridMesh({200, 200});
  FastMarching fm(mesh, MetricField::euclidean());
  fm.addSourcePoint({20, 20});
  FastMarchingOptions o;
  o.target = cv::Point2d(50.5, 20.5);
  const FastMarchingSummary s = fm.solve(o);
  EXPECT_EQ(s.reason, StopReason::TargetReached);
  EXPECT_NEAR(fm.distanceAt(*o.target), std::hypot(30.5, 0.5), 0.2);
  EXPECT_LT(s.accepted, mesh.vertexCount() / 5);
}

TEST(Eikonal, DisconnectedPartsStayUnreachedAndAreReported) {
  cv::Mat mask(100, 100, CV_8U, cv::Scalar(0));
  mask(cv::Rect(5, 5, 30, 30)).setTo(255);
  mask(cv::Rect(60, 60, 30, 30)).setTo(255);
  const TriangleMesh mesh = gridMesh(mask.size(), mask);
  FastMarching fm(mesh, MetricField::euclidean());
  fm.addSourcePoint({10, 10});
  const FastMarchingSummary s = fm.solve();
  EXPECT_EQ(s.accepted, 900u);
  EXPECT_EQ(s.unreached, 900u);
  const MeshLocation far = mesh.locate({70, 70});
  ASSERT_TRUE(far.inside());
  for (int k = 0; k < 3; ++k) EXPECT_TRUE(std::isinf(fm.distances()[mesh.triangles()[far.triangle][k]]));
  EXPECT_TRUE(std::isnan(fm.distanceAt({70, 70})));
  const cv::Mat r = fm.raster(mask.size());
  EXPECT_TRUE(std::isnan(r.at<float>(70, 70)));
  EXPECT_FALSE(std::isnan(r.at<float>(20, 20)));
  EXPECT_THROW(fm.backtrack({70, 70}), GeodesicError);
}

TEST(Eikonal, BoundarySourcesGiveTheDistanceTransform) {
  // Inside a disc of radius R the distance to the boundary is R - |x - c|.
  const double R = 100.0;
  cv::Mat mask(241, 241, CV_8U, cv::Scalar(0));
  cv::circle(mask, {120, 120}, static_cast<int>(R), cv::Scalar(255), -1);
  for (bool cdt : {false, true}) {
    const TriangleMesh mesh = cdt ? meshFromMask(mask, {1.0, 4.0}) : gridMesh(mask.size(), mask);
    FastMarching fm(mesh, MetricField::euclidean());
    fm.addBoundarySources();
    fm.solve();
    for (const cv::Point2d p : {cv::Point2d(120, 120), cv::Point2d(150.5, 110.2), cv::Point2d(60, 190)}) {
      const double exact = R - std::hypot(p.x - 120, p.y - 120);
      // Boundary pixels sit up to a pixel inside the drawn circle.
      EXPECT_NEAR(fm.distanceAt(p), exact, 0.01 * R + 1.0) << (cdt ? "cdt " : "grid ") << p;
    }
  }
}

TEST(Eikonal, PolylineSources) {
  const TriangleMesh mesh = gridMesh({120, 120});
  FastMarching fm(mesh, MetricField::euclidean());
  fm.addSourcePolyline(std::vector<cv::Point2d>{{20.3, 60.0}, {100.7, 60.0}});
  fm.solve();
  EXPECT_NEAR(fm.distanceAt({60, 20}), 40.0, 0.2);
  EXPECT_NEAR(fm.distanceAt({60, 100}), 40.0, 0.2);
  EXPECT_NEAR(fm.distanceAt({110.7, 60}), 10.0, 0.2);
}

TEST(Eikonal, BadSourcesAreRejected) {
  const TriangleMesh mesh = gridMesh({50, 50});
  FastMarching fm(mesh, MetricField::euclidean());
  EXPECT_THROW(fm.solve(), InvalidArgument);
  EXPECT_THROW(fm.addSourcePoint({-5, 10}), InvalidArgument);
  EXPECT_THROW(fm.addSourceVertex(100000), InvalidArgument);
  EXPECT_THROW(fm.addSourceVertex(3, -1.0), InvalidArgument);
  EXPECT_THROW(fm.backtrack({10, 10}), InvalidArgument);  // before solve
}

TEST(Backtrack, ParabolicGeodesicsAreCirclesInTheImage) {
  // In a para-catadioptric image the sphere geodesics are images of great
  // circles: circles. The backtracked path must stay within 1 px of the
  // exact arc, sampled densely and projected.
  const UnifiedCamera cam = readCalibration(kSamples + "/calib/parabolic_800x600.yaml");
  const TriangleMesh mesh = gridMesh(cam.imageSize(), cam.domainMask());
  FastMarching fm(mesh, MetricField::sphere(cam));
  const std::vector<std::pair<cv::Point2d, cv::Point2d>> pairs = {
      {{500, 300}, {650, 200}}, {{300.5, 200.5}, {250, 420}}, {{450, 520}, {600, 400}}, {{399.5, 150.2}, {200, 300}}};
  for (const auto& [source, start] : pairs) {
    ASSERT_TRUE(accuracy::greatCircleInside(cam, source, start));
    fm.clearSources();
    fm.addSourcePoint(source);
    fm.solve();
    const std::vector<cv::Point2d> path = fm.backtrack(start);
    ASSERT_GT(path.size(), 10u);
    EXPECT_EQ(path.front(), start);
    EXPECT_LT(std::hypot(path.back().x - source.x, path.back().y - source.y), 1e-9);
    double omega = 0.0;
    const double worst = accuracy::greatCircleDeviation(cam, source, start, path, &omega);
    EXPECT_LE(worst, 1.0) << "source " << source << " start " << start;
    // Its sphere length is the great-circle angle.
    EXPECT_NEAR(metricLength(MetricField::sphere(cam), path), omega, 0.01 * omega);
  }
}

TEST(Backtrack, FromTheBoundaryDistanceTransformReachesTheBoundary) {
  cv::Mat mask(200, 200, CV_8U, cv::Scalar(0));
  mask(cv::Rect(20, 40, 160, 120)).setTo(255);
  const TriangleMesh mesh = meshFromMask(mask, {1.0, 4.0});
  FastMarching fm(mesh, MetricField::euclidean());
  fm.addBoundarySources();
  fm.solve();
  const auto path = fm.backtrack({60.3, 70.2});
  // The nearest boundary is the top edge y = 40, straight up.
  EXPECT_NEAR(path.back().y, 40.0, 1.0);
  EXPECT_NEAR(path.back().x, 60.3, 2.0);
}

TEST(Eikonal, CopiesShareTheSetUpAndSolveOnTheirOwn) {
  const TriangleMesh mesh = meshFromMask(discMask(241, 115), {1.0, 4.0});
  FastMarching a(mesh, MetricField::euclidean());
  FastMarching b(a);
  a.addSourcePoint({120.3, 119.6});
  b.addSourcePoint({60.2, 110.4});
  a.solve();
  b.solve();
  // First-order errors on a 4 px CGAL mesh: about 1 %.
  EXPECT_NEAR(a.distanceAt({160.0, 120.0}), std::hypot(160.0 - 120.3, 120.0 - 119.6), 0.8);
  EXPECT_NEAR(b.distanceAt({160.0, 120.0}), std::hypot(160.0 - 60.2, 120.0 - 110.4), 2.0);
  EXPECT_EQ(&a.setup(), &b.setup());  // one set-up
}

TEST(Eikonal, AVertexSpeedDividesTheCost) {
  const TriangleMesh mesh = meshFromMask(discMask(241, 115), {1.0, 4.0});
  FastMarching fm(mesh, MetricField::euclidean());
  fm.addSourcePoint({120.3, 119.6});
  fm.solve();
  const std::vector<double> unit = fm.distances();
  fm.setVertexSpeed(std::vector<double>(mesh.vertexCount(), 0.25));
  fm.clearSources();
  fm.addSourcePoint({120.3, 119.6});
  fm.solve();
  for (size_t v = 0; v < unit.size(); v += 37) EXPECT_NEAR(fm.distances()[v], 4.0 * unit[v], 1e-9 * (1 + unit[v]));
  // Zero speed: never reached.
  std::vector<double> w(mesh.vertexCount(), 1.0);
  const auto& X = mesh.vertices();
  for (size_t v = 0; v < w.size(); ++v)
    if (X[v].x > 150.0) w[v] = 0.0;
  fm.setVertexSpeed(w);
  fm.solve();
  for (size_t v = 0; v < w.size(); ++v)
    if (X[v].x > 151.0) EXPECT_TRUE(std::isinf(fm.distances()[v])) << X[v];
  EXPECT_THROW(fm.setVertexSpeed(std::vector<double>(3, 1.0)), InvalidArgument);
}

TEST(Eikonal, TheTargetStopLeavesEnoughToBacktrack) {
  // Stopped at the target, the geodesic from it is the one of a full solve.
  const TriangleMesh mesh = meshFromMask(discMask(241, 115), {1.0, 4.0});
  FastMarching full(mesh, MetricField::euclidean());
  full.addSourcePoint({60.2, 110.4});
  FastMarching part(full);
  full.solve();
  FastMarchingOptions o;
  o.target = cv::Point2d(170.5, 140.2);
  const FastMarchingSummary s = part.solve(o);
  EXPECT_EQ(s.reason, StopReason::TargetReached);
  EXPECT_LT(s.accepted, mesh.vertexCount());
  const auto a = full.backtrack(*o.target), b = part.backtrack(*o.target);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_LT(cv::norm(a[i] - b[i]), 1e-9);
}
