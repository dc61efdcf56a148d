// SPDX-License-Identifier: GPL-3.0-or-later
//
// Metric fields against independent truths: numerical pullbacks, great-circle
// angles, floor distances and analytic image gradients.
#include "test_cameras.hpp"

#include <catageo/error.hpp>
#include <catageo/metric.hpp>

#include <gtest/gtest.h>
#include <opencv2/ccalib/omnidir.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <random>

using namespace catageo;
using catageo::test::allCameras;
using catageo::test::domainGrid;

namespace {

// J^T J of a map's central-difference Jacobian: an independent pullback.
template <class Map>
cv::Matx22d numericalPullback(const Map& f, const cv::Point2d& u, double h) {
  cv::Vec3d xp, xm, yp, ym;
  EXPECT_TRUE(f(cv::Vec2d(u.x + h, u.y), xp) && f(cv::Vec2d(u.x - h, u.y), xm) &&
              f(cv::Vec2d(u.x, u.y + h), yp) && f(cv::Vec2d(u.x, u.y - h), ym));
  const cv::Vec3d jx = (xp - xm) / (2 * h), jy = (yp - ym) / (2 * h);
  return {jx.dot(jx), jx.dot(jy), jx.dot(jy), jy.dot(jy)};
}

double relativeDifference(const cv::Matx22d& a, const cv::Matx22d& b) {
  return cv::norm(a - b, cv::NORM_L2) / cv::norm(b, cv::NORM_L2);
}

// Pixels of n + 1 points along the great circle from direction a to b, by
// cv::omnidir (an independent projection).
std::vector<cv::Point2d> greatCircleImage(const UnifiedCamera& cam, const cv::Vec3d& a,
                                          const cv::Vec3d& b, int n) {
  const double omega = std::acos(a.dot(b));
  cv::Mat X(n + 1, 1, CV_64FC3);
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    X.at<cv::Vec3d>(i) = (std::sin((1 - t) * omega) * a + std::sin(t * omega) * b) / std::sin(omega);
  }
  const CameraParameters& p = cam.parameters();
  cv::Mat uv;
  cv::omnidir::projectPoints(X, uv, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cv::Mat(cam.cameraMatrix()),
                             p.xi, cv::Mat(p.distortion).reshape(1, 1));
  std::vector<cv::Point2d> out;
  for (int i = 0; i <= n; ++i) out.emplace_back(uv.at<cv::Vec2d>(i)[0], uv.at<cv::Vec2d>(i)[1]);
  return out;
}

}  // namespace

TEST(SphereMetric, EqualsNumericalPullbackOfTheLifting) {
  for (const auto& [name, cam] : allCameras()) {
    const MetricField Gs = MetricField::sphere(cam);
    auto lift = [&cam](const cv::Vec2d& u, cv::Vec3d& s) { return cam.lift(u, s); };
    double worst = 0.0;
    for (const auto& u : domainGrid(cam, 17.0)) {
      if (!cam.inMirror({u.x + 0.01, u.y}) || !cam.inMirror({u.x - 0.01, u.y}) ||
          !cam.inMirror({u.x, u.y + 0.01}) || !cam.inMirror({u.x, u.y - 0.01}))
        continue;
      cv::Matx22d G;
      ASSERT_TRUE(Gs.evaluate(u, G));
      worst = std::max(worst, relativeDifference(G, numericalPullback(lift, u, 1e-3)));
    }
    EXPECT_LT(worst, 1e-6) << name;
  }
}

TEST(SphereMetric, ParabolicIsConformal) {
  const UnifiedCamera cam(catageo::test::baseParameters(1.0));
  const MetricField Gs = MetricField::sphere(cam);
  for (const auto& u : domainGrid(cam, 41.0)) {
    const cv::Matx22d G = Gs.at(u);
    const double r2 = (std::pow(u.x - 399.5, 2) + std::pow(u.y - 299.5, 2)) / (250.0 * 250.0);
    const double expected = 4.0 / std::pow(1.0 + r2, 2) / (250.0 * 250.0);
    EXPECT_NEAR(G(0, 0), expected, 1e-12 * expected * 1e3);
    EXPECT_NEAR(G(1, 1), expected, 1e-12 * expected * 1e3);
    EXPECT_NEAR(G(0, 1), 0.0, 1e-15);
  }
}

TEST(SphereMetric, PolylineLengthConvergesToTheGreatCircleAngle) {
  std::mt19937 rng(42);
  for (const auto& [name, cam] : allCameras()) {
    const MetricField Gs = MetricField::sphere(cam);
    const auto grid = domainGrid(cam, 9.0);
    std::uniform_int_distribution<size_t> pick(0, grid.size() - 1);
    int tested = 0;
    while (tested < 10) {
      cv::Vec3d a, b;
      ASSERT_TRUE(cam.lift({grid[pick(rng)].x, grid[pick(rng)].y}, a));
      ASSERT_TRUE(cam.lift({grid[pick(rng)].x, grid[pick(rng)].y}, b));
      const double angle = std::acos(std::clamp(a.dot(b), -1.0, 1.0));
      if (angle < 0.2 || angle > 2.5) continue;
      // The whole arc must be seen by the camera.
      auto fine = greatCircleImage(cam, a, b, 1000);
      bool inside = true;
      for (const auto& u : fine) inside = inside && cam.inMirror(u);
      if (!inside) continue;
      double previous = INFINITY;
      for (int n : {20, 80, 320}) {
        const double err = std::abs(metricLength(Gs, greatCircleImage(cam, a, b, n)) - angle) / angle;
        // Perspective images show great circles as straight lines: exact.
        if (cam.xi() > 0) EXPECT_LT(err, previous) << name;
        previous = err;
      }
      EXPECT_LT(previous, 1e-5) << name;
      ++tested;
    }
  }
}

TEST(SphereMetric, SphereAngleIsTheGreatCircleAngle) {
  for (const auto& [name, cam] : allCameras()) {
    const auto arc = greatCircleImage(cam, cv::Vec3d(0.3, 0.1, 1) / cv::norm(cv::Vec3d(0.3, 0.1, 1)),
                                      cv::Vec3d(-0.2, 0.4, 1) / cv::norm(cv::Vec3d(-0.2, 0.4, 1)), 1);
    const double ref = std::acos(cv::Vec3d(0.3, 0.1, 1).dot(cv::Vec3d(-0.2, 0.4, 1)) /
                                 cv::norm(cv::Vec3d(0.3, 0.1, 1)) / cv::norm(cv::Vec3d(-0.2, 0.4, 1)));
    EXPECT_NEAR(sphereAngle(cam, arc[0], arc[1]), ref, 1e-9) << name;
  }
}

TEST(FloorMetric, EqualsNumericalPullbackOfTheFloorPoint) {
  for (const auto& [name, cam] : allCameras()) {
    const FloorPlane floor = FloorPlane::of(cam, 5.0);
    const MetricField Gf = MetricField::floor(cam, floor);
    auto X = [&](const cv::Vec2d& u, cv::Vec3d& P) { return floorPoint(cam, floor, u, P); };
    int n = 0;
    for (const auto& u : domainGrid(cam, 19.0)) {
      cv::Matx22d G;
      if (!Gf.evaluate(u, G)) continue;
      cv::Vec3d P;
      if (!X(cv::Vec2d(u.x + 2e-3, u.y + 2e-3), P) || !X(cv::Vec2d(u.x - 2e-3, u.y - 2e-3), P)) continue;
      EXPECT_LT(relativeDifference(G, numericalPullback(X, u, 1e-3)), 1e-5) << name << " at " << u;
      ++n;
    }
    EXPECT_GT(n, 100) << name;
  }
}

TEST(FloorMetric, PolylineLengthConvergesToTheFloorDistance) {
  for (const auto& [name, cam] : allCameras()) {
    const FloorPlane floor = FloorPlane::of(cam, 5.0);
    const MetricField Gf = MetricField::floor(cam, floor);
    // Straight floor segments, projected independently by cv::omnidir: the
    // image of a straight floor line is a conic, not a straight line.
    const std::vector<std::pair<cv::Vec3d, cv::Vec3d>> segments = {
        {{0.5, 0.1, 0.7}, {-0.3, 0.6, 0.7}}, {{1.2, -0.4, 0.7}, {0.9, 0.9, 0.7}},
        {{-0.4, -0.4, 0.7}, {0.3, -0.5, 0.7}}};
    for (const auto& [A, B] : segments) {
      auto image = [&](int n) {
        cv::Mat X(n + 1, 1, CV_64FC3);
        for (int i = 0; i <= n; ++i) X.at<cv::Vec3d>(i) = A + (B - A) * (static_cast<double>(i) / n);
        cv::Mat uv;
        const CameraParameters& p = cam.parameters();
        cv::omnidir::projectPoints(X, uv, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0),
                                   cv::Mat(cam.cameraMatrix()), p.xi, cv::Mat(p.distortion).reshape(1, 1));
        return uv;
      };
      bool seen = true;
      const cv::Mat fine = image(200);
      for (int i = 0; i < fine.rows; ++i)
        seen = seen && cam.inMirror({fine.at<cv::Vec2d>(i)[0], fine.at<cv::Vec2d>(i)[1]});
      if (!seen) continue;
      const double truth = cv::norm(B - A);
      double previous = INFINITY;
      for (int n : {20, 80, 320}) {
        const double err = std::abs(metricLength(Gf, image(n)) - truth) / truth;
        // Perspective images show floor lines as straight lines: exact.
        if (cam.xi() > 0) EXPECT_LT(err, previous) << name;
        previous = err;
      }
      EXPECT_LT(previous, 1e-6) << name;
      const cv::Mat ends = image(1);
      EXPECT_NEAR(floorDistance(cam, floor, {ends.at<cv::Vec2d>(0)[0], ends.at<cv::Vec2d>(0)[1]},
                                {ends.at<cv::Vec2d>(1)[0], ends.at<cv::Vec2d>(1)[1]}),
                  truth, 1e-9);
    }
  }
}

TEST(FloorMetric, UndefinedAboveTheHorizonAndBeyondMaxRadius) {
  const UnifiedCamera cam(catageo::test::baseParameters(15.0 / 17.0));
  const MetricField Gf = MetricField::floor(cam, FloorPlane::of(cam, 3.0));
  cv::Vec2d u;
  ASSERT_TRUE(cam.project(cv::Vec3d(2.9, 0, 0.7), u));
  EXPECT_TRUE(std::isfinite(Gf.at({u[0], u[1]})(0, 0)));
  ASSERT_TRUE(cam.project(cv::Vec3d(3.1, 0, 0.7), u));
  EXPECT_TRUE(std::isnan(Gf.at({u[0], u[1]})(0, 0)));
  ASSERT_TRUE(cam.project(cv::Vec3d(1, 0, -0.1), u));
  EXPECT_TRUE(std::isnan(Gf.at({u[0], u[1]})(0, 0)));
}

TEST(MetricField, EuclideanSpeedAndSums) {
  const MetricField E = MetricField::euclidean();
  std::vector<cv::Point2d> line = {{0, 0}, {3, 4}, {3, 10}};
  EXPECT_NEAR(metricLength(E, line), 11.0, 1e-12);
  // Speed 2 everywhere halves lengths: G / W^2.
  const MetricField slow = E.scaledBySpeed(cv::Mat(20, 20, CV_32F, cv::Scalar(2.0)));
  EXPECT_NEAR(metricLength(slow, line), 5.5, 1e-12);
  EXPECT_EQ(metricLength(slow, std::vector<cv::Point2d>{{0, 0}, {25, 0}}), INFINITY);
  // A speed ramp W = 1 + x / 10 along x: length = ∫ 10 / (10 + x) dx.
  cv::Mat ramp(5, 50, CV_64F);
  for (int x = 0; x < 50; ++x) ramp.col(x).setTo(1.0 + x / 10.0);
  const double L = metricLength(E.scaledBySpeed(ramp), std::vector<cv::Point2d>{{0, 2}, {40, 2}});
  EXPECT_NEAR(L, 10.0 * std::log(50.0 / 10.0), 1e-3);  // piecewise-linear W, Gauss quadrature
  const MetricField sum = E + MetricField::constant({3, 1, 1, 2});
  EXPECT_EQ(sum.at({5, 5}), cv::Matx22d(4, 1, 1, 3));
  EXPECT_EQ(E.scaled(4.0).at({1, 1}), cv::Matx22d(4, 0, 0, 4));
  EXPECT_THROW(MetricField::constant({1, 2, 2, 1}), InvalidArgument);
  EXPECT_THROW(E.scaled(-1.0), InvalidArgument);
}

TEST(MetricField, SampledFieldInterpolatesBilinearly) {
  cv::Mat t(2, 2, CV_64FC3);
  t.at<cv::Vec3d>(0, 0) = {1, 0, 1};
  t.at<cv::Vec3d>(0, 1) = {3, 1, 1};
  t.at<cv::Vec3d>(1, 0) = {1, 0, 5};
  t.at<cv::Vec3d>(1, 1) = {3, 1, 5};
  const MetricField f = MetricField::fromSamples(t);
  EXPECT_EQ(f.at({0.5, 0.5}), cv::Matx22d(2, 0.5, 0.5, 3));
  EXPECT_EQ(f.at({1, 1}), cv::Matx22d(3, 1, 1, 5));
  EXPECT_TRUE(std::isnan(f.at({1.01, 0})(0, 0)));
  const cv::Mat s = f.sample({2, 2});
  EXPECT_EQ(s.at<cv::Vec3d>(1, 0), cv::Vec3d(1, 0, 5));
}

TEST(ColourMetric, RampGivesItsAnalyticGradient) {
  // I_c(x, y) = a_c (x cos t + y sin t): the structure tensor is
  // (Σ a_c^2) n n^T with n = (cos t, sin t), whatever the scales.
  const double t = 0.6, a[3] = {0.002, -0.001, 0.003};
  cv::Mat img(80, 90, CV_32FC3);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const double s = x * std::cos(t) + y * std::sin(t);
      img.at<cv::Vec3f>(y, x) = cv::Vec3f(a[0] * s, a[1] * s, a[2] * s);
    }
  const double k = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
  for (double sigma : {0.0, 1.0, 2.0}) {
    const cv::Mat T = structureTensor(img, {sigma, 1.5});
    const cv::Vec3d v = T.at<cv::Vec3d>(40, 45);
    EXPECT_NEAR(v[0], k * std::cos(t) * std::cos(t), 1e-6 * k) << sigma;
    EXPECT_NEAR(v[1], k * std::cos(t) * std::sin(t), 1e-6 * k) << sigma;
    EXPECT_NEAR(v[2], k * std::sin(t) * std::sin(t), 1e-6 * k) << sigma;
  }
  const double eps = 1e-4;
  const MetricField Gc = MetricField::colour(img, {{1.0, 1.5}, eps, 1.0});
  const cv::Matx22d G = Gc.at({45, 40});
  EXPECT_NEAR(G(0, 0), k * std::cos(t) * std::cos(t) + eps, 1e-6 * k);
  EXPECT_NEAR(G(0, 1), k * std::cos(t) * std::sin(t), 1e-6 * k);
  EXPECT_NEAR(G(1, 1), k * std::sin(t) * std::sin(t) + eps, 1e-6 * k);
}

TEST(ColourMetric, HomogeneousRegionCostsEpsilonAndEdgesCostMore) {
  cv::Mat img(60, 60, CV_8UC3, cv::Scalar(90, 140, 60));
  img(cv::Rect(30, 0, 30, 60)).setTo(cv::Scalar(200, 200, 200));  // a vertical edge
  const MetricField Gc = MetricField::colour(img, {{1.0, 1.0}, 1e-4, 1.0});
  const cv::Matx22d flat = Gc.at({10, 30});
  EXPECT_NEAR(flat(0, 0), 1e-4, 1e-12);
  EXPECT_NEAR(flat(1, 1), 1e-4, 1e-12);
  EXPECT_NEAR(flat(0, 1), 0.0, 1e-12);
  // At the edge the cost is across it (x), not along it (y).
  const cv::Matx22d edge = Gc.at({29.5, 30});
  EXPECT_GT(edge(0, 0), 100 * edge(1, 1));
  EXPECT_NEAR(edge(1, 1), 1e-4, 1e-9);
  // Crossing the edge costs far more than the same distance inside a region.
  const double across = metricLength(Gc, std::vector<cv::Point2d>{{20, 30}, {40, 30}});
  const double along = metricLength(Gc, std::vector<cv::Point2d>{{10, 10}, {10, 30}});
  EXPECT_GT(across, 5 * along);  // both 20 px long
}

TEST(HybridMetric, IsSphereMetricPlusLambdaTensor) {
  const UnifiedCamera cam(catageo::test::baseParameters(15.0 / 17.0));
  cv::Mat img(600, 800, CV_8UC3, cv::Scalar(0, 0, 0));
  cv::circle(img, {400, 300}, 150, cv::Scalar(255, 255, 255), -1);
  const double lambda = 0.01;
  const MetricField H = MetricField::hybrid(cam, img, lambda);
  const cv::Mat T = structureTensor(img);
  const MetricField Gs = MetricField::sphere(cam);
  for (const cv::Point2d u : {cv::Point2d(550, 300), cv::Point2d(400, 450), cv::Point2d(480, 380)}) {
    const cv::Vec3d t = T.at<cv::Vec3d>(static_cast<int>(u.y), static_cast<int>(u.x));
    const cv::Matx22d expected = Gs.at(u) + cv::Matx22d(t[0], t[1], t[1], t[2]) * lambda;
    EXPECT_LT(cv::norm(H.at(u) - expected), 1e-12 * (1 + cv::norm(expected)));
  }
  EXPECT_THROW(MetricField::hybrid(cam, cv::Mat(10, 10, CV_8UC3), lambda), InvalidArgument);
}
