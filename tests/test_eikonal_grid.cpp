// SPDX-License-Identifier: GPL-3.0-or-later
//
// Fast marching on the pixel lattice against exact distances: great-circle
// angles (sphere metric), floor distances (floor metric), |x - s|_G for
// constant anisotropic metrics up to anisotropy 10 (obtuse stencil
// triangles split), speed fields, regions, boundary sources, stopping, and
// backtracked geodesics against exact great circles.
#include "accuracy.hpp"
#include "grid_access.hpp"

#include <catageo/calibration.hpp>
#include <catageo/eikonal.hpp>
#include <catageo/error.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>

using namespace catageo;
using accuracy::compareRaster;

namespace {

const std::string kSamples = CATAGEO_SAMPLE_DATA;

const std::vector<cv::Point2d> kSources = {
    {500.0, 300.0}, {399.5, 150.2}, {620.3, 420.7}, {300.0, 400.0}, {450.0, 520.0}, {250.4, 210.9}};

cv::Mat discMask(int size, double radius) {
  cv::Mat m(size, size, CV_8U, cv::Scalar(0));
  cv::circle(m, {size / 2, size / 2}, static_cast<int>(radius), cv::Scalar(255), -1);
  return m;
}

cv::Matx22d rotatedMetric(double ratio, double angle_deg) {
  const double a = angle_deg * CV_PI / 180.0;
  const cv::Matx22d R(std::cos(a), -std::sin(a), std::sin(a), std::cos(a));
  return R * cv::Matx22d(ratio * ratio, 0, 0, 1) * R.t();
}

}  // namespace

TEST(GridEikonal, SphereMetricMatchesGreatCircleAngles) {
  for (const char* calib : {"hyperbolic_800x600.yaml", "parabolic_800x600.yaml"}) {
    const UnifiedCamera cam = readCalibration(kSamples + "/calib/" + calib);
    const cv::Mat domain = cam.domainMask();
    const GridMetric Gs(MetricField::sphere(cam), cam.imageSize(), domain);
    EXPECT_EQ(Gs.definedPixels(), static_cast<size_t>(cv::countNonZero(domain)));
    EXPECT_EQ(Gs.obtuseTriangles(), 0u);  // anisotropy below 1 + sqrt(2)
    GridFastMarching fm(Gs);
    for (const cv::Point2d& s : kSources) {
      fm.clearSources();
      fm.addSourcePoint(s);
      const FastMarchingSummary sum = fm.solve();
      EXPECT_EQ(sum.reason, StopReason::Exhausted);
      EXPECT_EQ(sum.unreached, 0u) << sum.briefReport();
      const auto st = compareRaster(
          fm.distance(), domain, [&](const cv::Point2d& u) { return sphereAngle(cam, s, u); }, {s}, 3.0,
          [&](const cv::Point2d& u) { return accuracy::greatCircleInside(cam, s, u); }, 7);
      EXPECT_GT(st.compared, 20000u);
      EXPECT_EQ(st.unreached, 0u);
      EXPECT_LE(st.mean_relative, 0.005) << calib << " source " << s;
      EXPECT_LE(st.max_relative, 0.02) << calib << " source " << s;
    }
  }
}

TEST(GridEikonal, FloorMetricMatchesFloorDistances) {
  for (const char* calib : {"hyperbolic_800x600.yaml", "parabolic_800x600.yaml"}) {
    const UnifiedCamera cam = readCalibration(kSamples + "/calib/" + calib);
    const FloorPlane floor = FloorPlane::of(cam, 5.0);
    const cv::Mat domain = cam.domainMask();
    GridFastMarching fm(GridMetric(MetricField::floor(cam, floor), cam.imageSize(), domain));
    for (const cv::Point2d& s : {cv::Point2d(500, 300), cv::Point2d(399.5, 150.2), cv::Point2d(300, 400),
                                 cv::Point2d(480.7, 380.2), cv::Point2d(330.1, 250.6)}) {
      fm.clearSources();
      fm.addSourcePoint(s);
      fm.solve();
      const auto st = compareRaster(
          fm.distance(), domain, [&](const cv::Point2d& u) { return floorDistance(cam, floor, s, u); }, {s},
          3.0, [&](const cv::Point2d& u) { return accuracy::floorSegmentInside(cam, floor, s, u); }, 5);
      EXPECT_GT(st.compared, 5000u) << calib;
      EXPECT_LE(st.mean_relative, 0.005) << calib << " source " << s;
      EXPECT_LE(st.max_relative, 0.02) << calib << " source " << s;
    }
  }
}

TEST(GridEikonal, ConstantAnisotropicMetricsUpToTenAreAccurate) {
  // |x - s|_G is exact for a constant metric on a convex domain. Beyond
  // anisotropy 1 + sqrt(2) the 45-degree triangles turn obtuse and are split.
  const cv::Mat mask = discMask(241, 115);
  const cv::Point2d s(120.3, 119.6);
  for (double ratio : {1.0, 2.0, 4.0, 10.0}) {
    for (double angle_deg : {0.0, 30.0, 70.0}) {
      const cv::Matx22d G = rotatedMetric(ratio, angle_deg);
      const GridMetric metric(MetricField::constant(G), mask.size(), mask);
      // Axis-aligned metrics keep every 45-degree angle acute.
      if (ratio > 2.5 && angle_deg > 0.0) EXPECT_GT(metric.obtuseTriangles(), 0u) << ratio << " " << angle_deg;
      EXPECT_EQ(metric.unsplitTriangles(), 0u) << ratio << " " << angle_deg;
      GridFastMarching fm(metric);
      fm.addSourcePoint(s);
      const FastMarchingSummary sum = fm.solve();
      EXPECT_EQ(sum.unreached, 0u);
      const auto st = compareRaster(
          fm.distance(), mask,
          [&](const cv::Point2d& x) {
            const cv::Vec2d d(x.x - s.x, x.y - s.y);
            return std::sqrt(d.dot(G * d));
          },
          {s}, 10.0);
      // The mesh solver on CGAL meshes of edge 2 px: 0.5 % mean, 10 % max
      // at ratio 10 (docs/eikonal.md).
      EXPECT_LT(st.mean_relative, ratio > 5 ? 0.01 : 0.005) << "ratio " << ratio << " angle " << angle_deg;
      EXPECT_LT(st.max_relative, ratio > 5 ? 0.05 : 0.02) << "ratio " << ratio << " angle " << angle_deg;
    }
  }
}

TEST(GridEikonal, ACorridorWithNoRoomForSplitsIsStillExact) {
  // An anisotropy-10 metric in a one-pixel-wide corridor: the splits' far
  // vertices lie outside the domain, so only edge updates remain, which
  // are exact along a straight corridor.
  cv::Mat mask(60, 200, CV_8U, cv::Scalar(0));
  mask.row(30).setTo(255);
  const cv::Matx22d G = rotatedMetric(10.0, 30.0);
  GridFastMarching fm(GridMetric(MetricField::constant(G), mask.size(), mask));
  fm.addSourcePixel({10, 30});
  const FastMarchingSummary sum = fm.solve();
  EXPECT_EQ(sum.accepted, 200u);
  const cv::Mat D = fm.distance();
  for (int x = 0; x < 200; ++x) {
    const cv::Vec2d d(x - 10.0, 0.0);
    EXPECT_NEAR(D.at<float>(30, x), std::sqrt(d.dot(G * d)), 1e-3 * std::abs(x - 10.0) + 1e-4) << x;
  }
}

TEST(GridEikonal, SpeedDividesTheCost) {
  const cv::Size size(120, 100);
  GridFastMarching fm(GridMetric(MetricField::euclidean(), size));
  fm.addSourcePoint({30.2, 50.1});
  fm.solve();
  const double at50 = fm.distanceAt({50, 50.1}), at100 = fm.distanceAt({100, 50.1});
  // W = 0.5 on the right half: crossing x = 60 the cost doubles.
  cv::Mat W(size, CV_32F, cv::Scalar(1.0f));
  W(cv::Rect(60, 0, 60, 100)).setTo(0.5f);
  fm.setSpeed(W);
  fm.solve();
  EXPECT_NEAR(fm.distanceAt({50, 50.1}), at50, 1e-4);
  // Straight along the row: 29.8 px at speed 1, then 40 px at speed 0.5
  // (the step between pixels 59 and 60 is where the speed changes).
  EXPECT_NEAR(fm.distanceAt({100, 50.1}), 29.8 + 2.0 * 40.0, 1.0);
  fm.setSpeed(cv::noArray());
  fm.solve();
  EXPECT_EQ(fm.distanceAt({100, 50.1}), at100);
  // Zero speed: unreachable.
  W.setTo(0.0f);
  W(cv::Rect(0, 0, 60, 100)).setTo(1.0f);
  fm.setSpeed(W);
  const FastMarchingSummary s = fm.solve();
  EXPECT_EQ(s.reason, StopReason::Exhausted);
  EXPECT_EQ(s.accepted, 60u * 100u);
  EXPECT_TRUE(std::isnan(fm.distanceAt({80, 50})));
}

TEST(GridEikonal, BoundarySourcesOfARegionGiveTheDistanceTransform) {
  const double R = 100.0;
  const cv::Mat mask = discMask(241, R);
  GridFastMarching fm(GridMetric(MetricField::euclidean(), mask.size()));
  fm.setRegion(mask);
  fm.addBoundarySources();
  const FastMarchingSummary s = fm.solve();
  EXPECT_EQ(s.vertices, static_cast<size_t>(cv::countNonZero(mask)));
  EXPECT_EQ(s.unreached, 0u);
  for (const cv::Point2d p : {cv::Point2d(120, 120), cv::Point2d(150.5, 110.2), cv::Point2d(60, 190)})
    EXPECT_NEAR(fm.distanceAt(p), R - std::hypot(p.x - 120, p.y - 120), 0.01 * R + 1.0) << p;
  EXPECT_TRUE(std::isnan(fm.distance().at<float>(5, 5)));  // outside the region
}

TEST(GridEikonal, ACeilingStopsTheFrontAndItGoesAroundIt) {
  // A wall of ceiling 0 across a Euclidean plane, open through a gap: the
  // pixels behind it are reached around its end, at the distance through
  // the gap (|s - g| + |g - p|); a finite ceiling elsewhere cuts the front
  // off where the distance exceeds it, and NaN is no ceiling.
  const cv::Size size(200, 160);
  GridFastMarching fm(GridMetric(MetricField::euclidean(), size));
  cv::Mat ceiling(size, CV_32F, cv::Scalar(NAN));
  for (int y = 40; y < size.height; ++y) ceiling.at<float>(y, 100) = 0.0f;  // the wall, open for y < 40
  for (int y = 0; y < size.height; ++y)
    for (int x = 180; x < size.width; ++x) ceiling.at<float>(y, x) = 150.0f;  // a cap on the far side
  fm.setCeiling(ceiling);
  fm.addSourcePixel({50, 120});
  const FastMarchingSummary s = fm.solve();
  const cv::Mat D = fm.distance();
  const cv::Point2d src(50, 120), gap(100, 39);
  for (const cv::Point p : {cv::Point(150, 120), cv::Point(130, 150), cv::Point(170, 60)}) {
    const double through = cv::norm(gap - src) + cv::norm(cv::Point2d(p) - gap);
    EXPECT_NEAR(D.at<float>(p), through, 0.02 * through + 1.0) << p;
    EXPECT_GT(D.at<float>(p), cv::norm(cv::Point2d(p) - src) + 10.0) << p;  // not straight through the wall
  }
  for (int y = 40; y < size.height; ++y) EXPECT_TRUE(std::isnan(D.at<float>(y, 100))) << y;
  size_t capped = 0;
  for (int y = 0; y < size.height; ++y)
    for (int x = 180; x < size.width; ++x) {
      const float d = D.at<float>(y, x);
      EXPECT_TRUE(std::isnan(d) || d <= 150.0f) << x << "," << y;
      capped += std::isnan(d);
    }
  EXPECT_GT(capped, 0u);
  EXPECT_GT(s.unreached, capped);  // the wall too
  // Cleared: straight through again.
  fm.setCeiling(cv::Mat());
  fm.solve();
  EXPECT_NEAR(fm.distance().at<float>(120, 150), 100.0, 1.5);
  EXPECT_THROW(fm.setCeiling(cv::Mat(size, CV_64F)), InvalidArgument);
  EXPECT_THROW(fm.setCeiling(cv::Mat(10, 10, CV_32F)), InvalidArgument);
}

TEST(GridEikonal, MaxDistanceTargetAndCallbackStopTheMarch) {
  GridFastMarching fm(GridMetric(MetricField::euclidean(), {200, 200}));
  fm.addSourcePoint({100, 100});
  FastMarchingOptions o;
  o.max_distance = 40.0;
  FastMarchingSummary s = fm.solve(o);
  EXPECT_EQ(s.reason, StopReason::MaxDistance);
  size_t finite = 0;
  const cv::Mat D = fm.distance();
  for (int y = 0; y < 200; ++y)
    for (int x = 0; x < 200; ++x) {
      const float d = D.at<float>(y, x);
      const double r = std::hypot(x - 100.0, y - 100.0);
      if (std::isfinite(d)) {
        ++finite;
        EXPECT_LE(d, 40.0f);
        EXPECT_LT(r, 40.5);
      } else {
        EXPECT_GT(r, 39.0);
      }
    }
  EXPECT_EQ(finite, s.accepted);
  EXPECT_NEAR(finite, CV_PI * 40 * 40, 0.05 * CV_PI * 40 * 40);

  fm.clearSources();
  fm.addSourcePoint({20, 20});
  FastMarchingOptions t;
  t.target = cv::Point2d(50.5, 20.5);
  s = fm.solve(t);
  EXPECT_EQ(s.reason, StopReason::TargetReached);
  EXPECT_NEAR(fm.distanceAt(*t.target), std::hypot(30.5, 0.5), 0.2);
  EXPECT_LT(s.accepted, 200u * 200u / 5);

  FastMarchingOptions c;
  size_t calls = 0;
  double last = 0.0;
  bool increasing = true;
  c.stop_when = [&](double d) {
    increasing = increasing && d >= last;
    last = d;
    return ++calls == 500;
  };
  s = fm.solve(c);
  EXPECT_EQ(s.reason, StopReason::Callback);
  EXPECT_EQ(s.accepted, 500u);
  EXPECT_TRUE(increasing);
}

TEST(GridEikonal, MemoryStaysSmallPerPixel) {
  const UnifiedCamera cam = readCalibration(kSamples + "/calib/hyperbolic_800x600.yaml");
  const GridMetric Gs(MetricField::sphere(cam), cam.imageSize(), cam.domainMask());
  GridFastMarching fm(Gs);
  fm.addSourcePoint({500, 300});
  fm.solve();
  const double pixels = cam.imageSize().area();
  EXPECT_LT(Gs.memoryBytes() / pixels, 16.0);
  EXPECT_LT(fm.memoryBytes() / pixels, 20.0);
}

TEST(GridEikonal, BadInputIsRejected) {
  GridFastMarching fm(GridMetric(MetricField::euclidean(), {50, 40}));
  EXPECT_THROW(fm.solve(), InvalidArgument);
  EXPECT_THROW(fm.addSourcePoint({-5, 10}), InvalidArgument);
  EXPECT_THROW(fm.addSourcePixel({50, 10}), InvalidArgument);
  EXPECT_THROW(fm.addSourcePixel({3, 3}, -1.0), InvalidArgument);
  EXPECT_THROW(fm.backtrack({10, 10}), InvalidArgument);  // before solve
  EXPECT_THROW(fm.setSpeed(cv::Mat(10, 10, CV_32F)), InvalidArgument);
  EXPECT_THROW(fm.setRegion(cv::Mat(40, 50, CV_32F)), InvalidArgument);
  EXPECT_THROW(GridFastMarching{GridMetric{}}, InvalidArgument);
  EXPECT_THROW(GridMetric::fromSamples(cv::Mat(10, 10, CV_32FC2)), InvalidArgument);
  // Samples that are not positive definite are outside.
  cv::Mat t(10, 10, CV_32FC3, cv::Scalar(1, 0, 1));
  t.at<cv::Vec3f>(2, 2) = cv::Vec3f(1, 2, 1);
  t.at<cv::Vec3f>(3, 3) = cv::Vec3f(NAN, 0, 1);
  EXPECT_EQ(GridMetric::fromSamples(t).definedPixels(), 98u);
  GridFastMarching only(GridMetric::fromSamples(t));
  only.addSourcePixel({2, 2});
  EXPECT_THROW(only.solve(), InvalidArgument);  // every source outside
}

TEST(GridBacktrack, ParabolicGeodesicsAreCirclesInTheImage) {
  const UnifiedCamera cam = readCalibration(kSamples + "/calib/parabolic_800x600.yaml");
  GridFastMarching fm(GridMetric(MetricField::sphere(cam), cam.imageSize(), cam.domainMask()));
  const std::vector<std::pair<cv::Point2d, cv::Point2d>> pairs = {
      {{500, 300}, {650, 200}}, {{300.5, 200.5}, {250, 420}}, {{450, 520}, {600, 400}}, {{399.5, 150.2}, {200, 300}}};
  for (const auto& [source, start] : pairs) {
    ASSERT_TRUE(accuracy::greatCircleInside(cam, source, start));
    fm.clearSources();
    fm.addSourcePoint(source);
    FastMarchingOptions o;
    o.target = start;  // stopping at the start is enough to backtrack from it
    fm.solve(o);
    const std::vector<cv::Point2d> path = fm.backtrack(start);
    ASSERT_GT(path.size(), 10u);
    EXPECT_EQ(path.front(), start);
    EXPECT_LT(std::hypot(path.back().x - source.x, path.back().y - source.y), 1e-9);
    double omega = 0.0;
    EXPECT_LE(accuracy::greatCircleDeviation(cam, source, start, path, &omega), 1.0)
        << "source " << source << " start " << start;
    EXPECT_NEAR(metricLength(MetricField::sphere(cam), path), omega, 0.01 * omega);
  }
}

TEST(GridBacktrack, FromTheBoundaryDistanceReachesTheNearestBoundary) {
  cv::Mat mask(200, 200, CV_8U, cv::Scalar(0));
  mask(cv::Rect(20, 40, 160, 120)).setTo(255);
  GridFastMarching fm(GridMetric(MetricField::euclidean(), mask.size(), mask));
  fm.addBoundarySources();
  fm.solve();
  const auto path = fm.backtrack({60.3, 70.2});
  EXPECT_NEAR(path.back().y, 40.0, 1.0);
  EXPECT_NEAR(path.back().x, 60.3, 2.0);
}

TEST(GridEikonal, SourcesAtZeroGiveTheDistancesOfSourcesOneByOne) {
  // Sources at distance 0 are accepted together, outside the heap. The same
  // pixels at a distance too small to change any float (1e-30) go through
  // the heap one by one: the distances must agree, on an anisotropic metric
  // with split stencils and a source region of half the image.
  // Anisotropy 5 (in length) along directions that turn across the image.
  const cv::Size size(800, 600);
  cv::Mat t(size, CV_32FC3);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      const double a = 0.01 * x + 0.013 * y, c = std::cos(a), s = std::sin(a);
      t.at<cv::Vec3f>(y, x) = cv::Vec3f(static_cast<float>(c * c + 25 * s * s), static_cast<float>((1 - 25) * c * s),
                                        static_cast<float>(s * s + 25 * c * c));
    }
  const GridMetric Gs = GridMetric::fromSamples(t);
  ASSERT_GT(Gs.obtuseTriangles(), 100000u);
  cv::Mat seeds = cv::Mat::zeros(size, CV_8U);
  cv::rectangle(seeds, cv::Rect(0, 0, 800, 300), cv::Scalar(255), cv::FILLED);
  cv::circle(seeds, {600, 450}, 20, cv::Scalar(255), cv::FILLED);
  GridFastMarching together(Gs), one_by_one(Gs);
  together.addSourceMask(seeds);
  for (int y = 0; y < seeds.rows; ++y)
    for (int x = 0; x < seeds.cols; ++x)
      if (seeds.at<uint8_t>(y, x)) one_by_one.addSourcePixel({x, y}, 1e-30);
  const FastMarchingSummary a = together.solve(), b = one_by_one.solve();
  EXPECT_EQ(a.accepted, b.accepted);
  EXPECT_GT(a.accepted, 200000u);
  const cv::Mat da = together.distance(), db = one_by_one.distance();
  double worst = 0.0;
  int reached = 0;
  for (int y = 0; y < da.rows; ++y)
    for (int x = 0; x < da.cols; ++x) {
      const float p = da.at<float>(y, x), q = db.at<float>(y, x);
      ASSERT_EQ(std::isnan(p), std::isnan(q)) << x << "," << y;
      if (std::isnan(p)) continue;
      ++reached;
      worst = std::max(worst, static_cast<double>(std::abs(p - q)));
    }
  EXPECT_GT(reached, 200000);
  EXPECT_LE(worst, 1e-6);
}

TEST(GridEikonal, AnUntidyQueueStaysWithinAboutItsBucketWidth) {
  // Yatziv et al.'s buckets: first in, first out within a width. On a
  // constant anisotropic metric (some 45-degree triangles obtuse, so the
  // order matters) each distance stays within twice the width of the
  // exact order's, and as close to |x - s|_G.
  const cv::Mat mask = discMask(161, 75);
  const cv::Point2d s(80.3, 79.6);
  const cv::Matx22d G = rotatedMetric(2.0, 30.0);
  const GridMetric metric(MetricField::constant(G), mask.size(), mask);
  FastMarchingOptions exact;
  exact.max_distance = 120.0;
  GridFastMarching fm(metric);
  fm.addSourcePoint(s);
  fm.solve(exact);
  const cv::Mat reference = fm.distance().clone();
  for (double width : {0.05, 0.25, 1.0}) {
    FastMarchingOptions untidy = exact;
    untidy.bucket_width = width;
    EXPECT_EQ(fm.solve(untidy).reason, StopReason::MaxDistance) << width;
    const cv::Mat d = fm.distance();
    // Nothing beyond max_distance, and everything well within it reached.
    double most = 0.0;
    cv::minMaxLoc(d, nullptr, &most, nullptr, nullptr, d == d);
    EXPECT_LE(most, exact.max_distance) << width;
    EXPECT_EQ(cv::countNonZero((reference <= exact.max_distance - 2.0 * width) & (d != d)), 0) << width;
    double worst = 0.0, sum = 0.0, worst_exact = 0.0, worst_untidy = 0.0;
    int n = 0;
    for (int y = 0; y < d.rows; ++y)
      for (int x = 0; x < d.cols; ++x) {
        const double a = d.at<float>(y, x), b = reference.at<float>(y, x);
        if (!std::isfinite(a) || !std::isfinite(b)) continue;
        const cv::Vec2d e(x - s.x, y - s.y);
        const double truth = std::sqrt(e.dot(G * e));
        worst = std::max(worst, std::abs(a - b));
        worst_exact = std::max(worst_exact, std::abs(b - truth));
        worst_untidy = std::max(worst_untidy, std::abs(a - truth));
        sum += std::abs(a - b);
        ++n;
      }
    ASSERT_GT(n, 10000) << width;
    if (width == 1.0) EXPECT_GT(worst, 0.0);  // the buckets did change the order
    EXPECT_LE(worst, 2.0 * width) << width;
    EXPECT_LE(sum / n, 0.25 * width) << width;
    EXPECT_LE(worst_untidy, worst_exact + 2.0 * width) << width;
  }
  // Where the width would not do, the heap's exact order: without a
  // finite max_distance, and with stop_when (which wants the distances in
  // order).
  FastMarchingOptions unbounded;
  unbounded.bucket_width = 0.25;
  fm.solve(unbounded);
  cv::Mat diff;
  cv::absdiff(fm.distance(), reference, diff);
  const cv::Mat within = reference <= 100.0f;
  double most = 0.0;
  cv::minMaxLoc(diff, nullptr, &most, nullptr, nullptr, within);
  EXPECT_EQ(most, 0.0);
  FastMarchingOptions ordered = exact;
  ordered.bucket_width = 0.25;
  double last = -1.0;
  bool increasing = true;
  ordered.stop_when = [&](double dist) {
    increasing = increasing && dist >= last;
    last = dist;
    return false;
  };
  fm.solve(ordered);
  EXPECT_TRUE(increasing);
  FastMarchingOptions bad;
  bad.bucket_width = -1.0;
  EXPECT_THROW(fm.solve(bad), InvalidArgument);
  bad.bucket_width = NAN;
  EXPECT_THROW(fm.solve(bad), InvalidArgument);
}

TEST(GridEikonal, SamplesWrittenInThePlaceOfTheSolversOwnGiveWhatACopyGives) {
  // The free-space fronts write each front's metric straight into the
  // solver's samples (GridFastMarchingAccess) and setMetricSamples then
  // only checks them: the distances are those of the same samples handed
  // over as an image of their own, and a metric shared with another
  // GridMetric is never written through.
  const cv::Mat mask = discMask(121, 55);
  cv::Mat samples(mask.size(), CV_32FC3);
  cv::RNG rng(7);
  for (int y = 0; y < samples.rows; ++y)
    for (int x = 0; x < samples.cols; ++x) {  // SPD, anisotropy up to 2, a few pixels undefined
      const float a = rng.uniform(0.5f, 2.0f), c = rng.uniform(0.5f, 2.0f), b = rng.uniform(-0.4f, 0.4f);
      samples.at<cv::Vec3f>(y, x) = rng.uniform(0, 50) == 0 ? cv::Vec3f(1.0f, 2.0f, 1.0f) : cv::Vec3f(a, b, c);
    }
  GridFastMarching copied(GridMetric::fromSamples(cv::Mat(mask.size(), CV_32FC3, cv::Scalar(1, 0, 1)), mask));
  copied.setMetricSamples(samples, mask);
  copied.addSourcePoint({60.2, 59.7});
  copied.solve();
  GridFastMarching in_place(GridMetric::fromSamples(cv::Mat(mask.size(), CV_32FC3, cv::Scalar(3, 1, 2)), mask));
  cv::Mat view = detail::GridFastMarchingAccess::samplesToWrite(in_place);
  ASSERT_EQ(view.size(), mask.size());
  samples.copyTo(view);
  EXPECT_EQ(view.data, detail::GridFastMarchingAccess::samplesToWrite(in_place).data);  // written in place
  in_place.setMetricSamples(view, mask);
  in_place.addSourcePoint({60.2, 59.7});
  in_place.solve();
  const cv::Mat a = copied.distance(), b = in_place.distance();
  EXPECT_EQ(cv::countNonZero((a == a) != (b == b)), 0);  // reached where the copy's front was
  EXPECT_EQ(cv::countNonZero((a != b) & (a == a)), 0);   // to the bit
  EXPECT_EQ(in_place.metric().definedPixels(), copied.metric().definedPixels());
  EXPECT_LT(in_place.metric().definedPixels(), static_cast<size_t>(cv::countNonZero(mask)));  // the non-SPD ones
  // Shared: nothing to write through.
  const GridMetric shared = in_place.metric();
  EXPECT_TRUE(detail::GridFastMarchingAccess::samplesToWrite(in_place).empty());
}

TEST(GridEikonal, TheNeighboursUpdatedFourToARegisterGetTheScalarUpdatesFloats) {
  // Where there is SSE2 the neighbours of an accepted pixel are updated
  // four to a register (edge, both stencil triangles and the improvement
  // test without a branch on which pixels are accepted); elsewhere one by
  // one. Both must give the same floats, in the same order of the queue,
  // so the same distances to the bit: with random metrics that are all
  // acute and ones with obtuse (split) triangles among them, a speed, a
  // ceiling, a region, point, pixel and mask sources, and both queues.
  const cv::Mat mask = discMask(131, 60);
  cv::RNG rng(11);
  for (const double anisotropy : {2.0, 6.0}) {
    cv::Mat samples(mask.size(), CV_32FC3), speed(mask.size(), CV_32F), ceiling(mask.size(), CV_32F);
    for (int y = 0; y < mask.rows; ++y)
      for (int x = 0; x < mask.cols; ++x) {
        const cv::Matx22d G = rotatedMetric(rng.uniform(1.0, anisotropy), rng.uniform(0.0, 180.0)) * rng.uniform(0.3, 3.0);
        samples.at<cv::Vec3f>(y, x) = rng.uniform(0, 80) == 0 ? cv::Vec3f(1.0f, 2.0f, 1.0f)  // not SPD: undefined
                                                                : cv::Vec3f(G(0, 0), G(0, 1), G(1, 1));
        speed.at<float>(y, x) = rng.uniform(0, 60) == 0 ? 0.0f : rng.uniform(0.2f, 1.5f);
        ceiling.at<float>(y, x) = x > 90 && y > 40 && y < 60 ? 5.0f : NAN;
      }
    const GridMetric metric = GridMetric::fromSamples(samples, mask);
    if (anisotropy > 2.5) EXPECT_GT(metric.obtuseTriangles(), 0u);
    cv::Mat region = mask.clone(), band(mask.size(), CV_8U, cv::Scalar(0));
    cv::rectangle(region, {20, 64}, {110, 66}, cv::Scalar(0), -1);  // a wall with a gap at its ends
    cv::rectangle(band, {10, 100}, {120, 103}, cv::Scalar(255), -1);
    for (int variant = 0; variant < 4; ++variant) {
      auto solve = [&](bool scalar) {
        GridFastMarching fm(metric);
        detail::GridFastMarchingAccess::setScalarRing(fm, scalar);
        FastMarchingOptions o;
        if (variant == 0) {
          fm.addSourcePoint({65.3, 64.8});
        } else if (variant == 1) {
          fm.setSpeed(speed);
          fm.addSourcePixel({40, 30});
          fm.addSourcePixel({90, 100}, 3.5);
          o.bucket_width = 0.05;
          o.max_distance = 200.0;
        } else if (variant == 2) {
          fm.setRegion(region);
          fm.setCeiling(ceiling);
          fm.addSourceMask(band & mask);
          o.bucket_width = 0.2;
          o.max_distance = 1e4;
        } else {
          fm.addBoundarySources();
        }
        fm.solve(o);
        return fm.distance().clone();  // a view of the solver's own, which goes
      };
      const cv::Mat a = solve(true), b = solve(false);
      EXPECT_GT(cv::countNonZero(a == a), 1000) << anisotropy << " " << variant;
      EXPECT_EQ(cv::countNonZero((a == a) != (b == b)), 0) << anisotropy << " " << variant;  // the same pixels reached
      EXPECT_EQ(cv::countNonZero((a != b) & (a == a)), 0) << anisotropy << " " << variant;   // at the same floats
    }
  }
}
