// SPDX-License-Identifier: GPL-3.0-or-later
//
// The unified camera model against truths that do not come from it:
// round trips, finite differences, OpenCV's own cv::omnidir implementation,
// the mirror table and the paper's geometric construction.
#include "test_cameras.hpp"

#include <catageo/camera.hpp>
#include <catageo/metric.hpp>
#include <catageo/error.hpp>

#include <gtest/gtest.h>
#include <opencv2/ccalib/omnidir.hpp>

#include <cmath>
#include <random>

using namespace catageo;
using catageo::test::allCameras;
using catageo::test::domainGrid;

namespace {

// Random directions that the camera sees inside its mirror rim.
std::vector<cv::Vec3d> visibleDirections(const UnifiedCamera& cam, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> len(0.1, 20.0);
  std::vector<cv::Vec3d> out;
  while (static_cast<int>(out.size()) < count) {
    cv::Vec3d X(g(rng), g(rng), g(rng));
    X *= len(rng) / cv::norm(X);
    cv::Vec2d u;
    if (cam.project(X, u) && cam.inMirror({u[0], u[1]})) out.push_back(X);
  }
  return out;
}

}  // namespace

TEST(Camera, XiAboveOneIsNoMirror) {
  // No central mirror gives xi > 1: the model is then a lens's.
  CameraParameters p = catageo::test::baseParameters(1.44);
  EXPECT_EQ(UnifiedCamera(p).mirrorType(), MirrorType::None);
  EXPECT_STREQ(toString(MirrorType::None), "none");
  p = catageo::test::baseParameters(0.5);
  EXPECT_EQ(UnifiedCamera(p).mirrorType(), MirrorType::Hyperbolic);
  EXPECT_THROW(mirrorParameters({MirrorType::None, 0.1, 0.1}), InvalidArgument);
}

TEST(Camera, ProjectOfLiftIsIdentityOverTheDomain) {
  for (const auto& [name, cam] : allCameras()) {
    const auto grid = domainGrid(cam, 5.0);
    ASSERT_GT(grid.size(), 3000u) << name;
    double worst = 0.0;
    for (const auto& u : grid) {
      cv::Vec3d s;
      ASSERT_TRUE(cam.lift({u.x, u.y}, s)) << name << " at " << u;
      EXPECT_NEAR(cv::norm(s), 1.0, 1e-12);
      cv::Vec2d back;
      ASSERT_TRUE(cam.project(s, back)) << name << " at " << u;
      worst = std::max(worst, std::hypot(back[0] - u.x, back[1] - u.y));
    }
    EXPECT_LT(worst, 1e-9) << name;
  }
}

TEST(Camera, LiftOfProjectIsTheUnitRay) {
  for (const auto& [name, cam] : allCameras()) {
    double worst = 0.0;
    for (const auto& X : visibleDirections(cam, 2000, 7)) {
      cv::Vec2d u;
      ASSERT_TRUE(cam.project(X, u));
      cv::Vec3d s;
      ASSERT_TRUE(cam.lift(u, s)) << name;
      worst = std::max(worst, cv::norm(s - X / cv::norm(X)));
    }
    EXPECT_LT(worst, 1e-9) << name;
  }
}

TEST(Camera, AgreesWithOpenCVOmnidir) {
  // cv::omnidir is an independent implementation of the same model.
  for (const auto& [name, cam] : allCameras()) {
    const CameraParameters& p = cam.parameters();
    const auto dirs = visibleDirections(cam, 500, 11);
    cv::Mat X(static_cast<int>(dirs.size()), 1, CV_64FC3);
    for (int i = 0; i < X.rows; ++i) X.at<cv::Vec3d>(i) = dirs[i];
    cv::Mat K(cam.cameraMatrix()), D(cv::Mat(p.distortion).reshape(1, 1));
    cv::Mat ref;
    cv::omnidir::projectPoints(X, ref, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, p.xi, D);
    cv::Mat ours, valid;
    cam.projectPoints(X, ours, valid);
    ASSERT_EQ(ours.rows, X.rows);
    for (int i = 0; i < X.rows; ++i) {
      ASSERT_EQ(valid.at<uchar>(i), 255);
      const cv::Vec2d a = ours.at<cv::Vec2d>(i), b = ref.at<cv::Vec2d>(i);
      EXPECT_LT(cv::norm(a - b), 1e-8) << name << " point " << dirs[i];
    }
    // cv::omnidir::undistortPoints returns the lifted ray divided by sz.
    cv::Mat und;
    cv::omnidir::undistortPoints(ref, und, K, D, cv::Mat(1, 1, CV_64F, cv::Scalar(p.xi)),
                                 cv::Matx33d::eye());
    cv::Mat s;
    cam.liftPoints(ref, s);
    for (int i = 0; i < X.rows; ++i) {
      const cv::Vec3d si = s.at<cv::Vec3d>(i);
      if (si[2] < 0.2) continue;  // the ratio is ill-conditioned near the horizon
      const cv::Vec2d r = und.at<cv::Vec2d>(i);
      // OpenCV's undistortion iterates a fixed number of times: its own error
      // bounds this comparison, not ours (ours is checked by the round trips).
      EXPECT_NEAR(si[0] / si[2], r[0], 1e-5) << name;
      EXPECT_NEAR(si[1] / si[2], r[1], 1e-5) << name;
    }
  }
}

TEST(Camera, ProjectJacobianMatchesFiniteDifferences) {
  for (const auto& [name, cam] : allCameras()) {
    for (const auto& X : visibleDirections(cam, 200, 3)) {
      cv::Vec2d u;
      cv::Matx23d J;
      ASSERT_TRUE(cam.project(X, u, &J));
      const double h = 1e-6 * cv::norm(X);
      for (int k = 0; k < 3; ++k) {
        cv::Vec3d d(0, 0, 0);
        d[k] = h;
        cv::Vec2d up, um;
        ASSERT_TRUE(cam.project(X + d, up) && cam.project(X - d, um));
        const cv::Vec2d fd = (up - um) / (2 * h);
        const double scale = 1.0 + cv::norm(cv::Vec2d(J(0, k), J(1, k)));
        EXPECT_NEAR(J(0, k), fd[0], 1e-5 * scale) << name;
        EXPECT_NEAR(J(1, k), fd[1], 1e-5 * scale) << name;
      }
    }
  }
}

TEST(Camera, LiftJacobianMatchesFiniteDifferences) {
  for (const auto& [name, cam] : allCameras()) {
    for (const auto& u : domainGrid(cam, 37.0)) {
      cv::Vec3d s;
      cv::Matx32d J;
      ASSERT_TRUE(cam.lift({u.x, u.y}, s, &J));
      const double h = 1e-3;
      for (int k = 0; k < 2; ++k) {
        cv::Vec2d d(0, 0);
        d[k] = h;
        cv::Vec3d sp, sm;
        ASSERT_TRUE(cam.lift(cv::Vec2d(u.x, u.y) + d, sp) && cam.lift(cv::Vec2d(u.x, u.y) - d, sm));
        const cv::Vec3d fd = (sp - sm) / (2 * h);
        for (int r = 0; r < 3; ++r) EXPECT_NEAR(J(r, k), fd[r], 1e-9) << name << " at " << u;
      }
    }
  }
}

TEST(Camera, RejectsPointsItCannotSee) {
  for (const auto& [name, cam] : allCameras()) {
    cv::Vec2d u(-1, -1);
    EXPECT_FALSE(cam.project(cv::Vec3d(0, 0, 0), u)) << name;
    EXPECT_FALSE(cam.project(cv::Vec3d(0, 0, -1), u)) << name;  // straight behind
    EXPECT_FALSE(cam.project(cv::Vec3d(NAN, 0, 1), u)) << name;
    EXPECT_EQ(u, cv::Vec2d(-1, -1)) << "u must be untouched";
  }
  // xi = 0 sees only the front half-space; xi = 0.5 down to sz > -0.5.
  const UnifiedCamera persp(catageo::test::baseParameters(0.0));
  cv::Vec2d u;
  EXPECT_FALSE(persp.project(cv::Vec3d(1, 0, 0), u));
  const UnifiedCamera half(catageo::test::baseParameters(0.5));
  EXPECT_TRUE(half.project(cv::Vec3d(std::sqrt(1 - 0.49 * 0.49), 0, -0.49), u));
  EXPECT_FALSE(half.project(cv::Vec3d(std::sqrt(1 - 0.51 * 0.51), 0, -0.51), u));
}

TEST(Camera, MirrorTable) {
  // A hyperbolic mirror with d = 0.10 m and latus rectum 4p = 0.10667 m.
  MirrorParameters h = mirrorParameters({MirrorType::Hyperbolic, 0.10, 0.10667});
  EXPECT_NEAR(h.xi, 15.0 / 17.0, 5e-5);
  EXPECT_NEAR(h.psi, 23.0 / 17.0, 5e-5);
  h = mirrorParameters({MirrorType::Hyperbolic, 0.10, 0.32 / 3.0});  // 4p exactly
  EXPECT_NEAR(h.xi, 15.0 / 17.0, 1e-14);
  EXPECT_NEAR(h.psi, 23.0 / 17.0, 1e-14);
  const MirrorParameters par = mirrorParameters({MirrorType::Parabolic, 0.0, 0.04});
  EXPECT_EQ(par.xi, 1.0);
  EXPECT_NEAR(par.psi, 1.0 + 2 * 0.01, 1e-15);
  const MirrorParameters ell = mirrorParameters({MirrorType::Elliptic, 0.10, 0.32 / 3.0});
  EXPECT_NEAR(ell.xi, 15.0 / 17.0, 1e-14);
  EXPECT_NEAR(ell.psi, 7.0 / 17.0, 1e-14);
  const MirrorParameters pl = mirrorParameters({MirrorType::Planar, 0, 0});
  EXPECT_EQ(pl.xi, 0.0);
  EXPECT_EQ(pl.psi, 1.0);
  EXPECT_THROW(mirrorParameters({MirrorType::Hyperbolic, 0.1, -1}), InvalidArgument);
  EXPECT_THROW(mirrorParameters({MirrorType::Hyperbolic, 0.0, 0.1}), InvalidArgument);

  // The accuracy-table cameras from their mirrors: f = 420 px gives
  // gamma = 420 * 8/17 = 197.647; a paraboloid with 4p = 0.05 m seen at
  // 10000 px/m gives gamma = 2 p s = 250 px.
  const UnifiedCamera hyp = UnifiedCamera::fromMirror({MirrorType::Hyperbolic, 0.10, 0.32 / 3.0},
                                                      420.0, {800, 600}, {399.5, 299.5}, 48, 287);
  EXPECT_NEAR(hyp.parameters().fx, 197.647, 1e-3);
  EXPECT_EQ(hyp.mirrorType(), MirrorType::Hyperbolic);
  const UnifiedCamera para = UnifiedCamera::fromMirror({MirrorType::Parabolic, 0.0, 0.05}, 10000.0,
                                                       {800, 600}, {399.5, 299.5}, 56, 285);
  EXPECT_NEAR(para.parameters().fx, 250.0, 1e-9);
  EXPECT_EQ(para.mirrorType(), MirrorType::Parabolic);
}

TEST(Camera, PaperNotationIsTheGeometricConstruction) {
  // N = (0, 0, n), image plane z = v: the ray from N through the sphere
  // point meets the plane at U = N + t (Ps - N), t = (v - n) / (zs - n).
  const double n = -0.8, v = 0.7, f = 150.0;
  const UnifiedCamera cam = UnifiedCamera::fromPaperNotation(n, v, f, f, {399.5, 299.5}, {800, 600});
  EXPECT_DOUBLE_EQ(cam.xi(), 0.8);
  for (const auto& X : visibleDirections(cam, 100, 5)) {
    const cv::Vec3d s = X / cv::norm(X);
    const double t = (v - n) / (s[2] - n);
    const cv::Vec2d ref(f * t * s[0] + 399.5, f * t * s[1] + 299.5);
    cv::Vec2d u;
    ASSERT_TRUE(cam.project(X, u));
    EXPECT_LT(cv::norm(u - ref), 1e-9);
  }
  EXPECT_THROW(UnifiedCamera::fromPaperNotation(0.5, 0.2, f, f, {0, 0}, {10, 10}), InvalidArgument);
}

TEST(Camera, ImageDomain) {
  const UnifiedCamera cam(catageo::test::baseParameters(15.0 / 17.0));
  EXPECT_FALSE(cam.inMirror({399.5, 299.5}));         // the blind spot
  EXPECT_FALSE(cam.inMirror({399.5 + 47.9, 299.5}));  // just inside it
  EXPECT_TRUE(cam.inMirror({399.5 + 48.1, 299.5}));
  EXPECT_TRUE(cam.inMirror({399.5, 299.5 - 286.9}));
  EXPECT_FALSE(cam.inMirror({399.5, 299.5 - 287.1}));  // beyond the rim
  EXPECT_FALSE(cam.inMirror({-0.5, 299.5}));
  // The horizon sz = 0 is at normalised radius 1/xi: fx / xi pixels.
  EXPECT_NEAR(cam.horizonRadius(), cam.parameters().fx * 17.0 / 15.0, 1e-9);
  cv::Vec3d s;
  ASSERT_TRUE(cam.lift({399.5 + cam.horizonRadius(), 299.5}, s));
  EXPECT_NEAR(s[2], 0.0, 1e-12);
  EXPECT_TRUE(std::isinf(UnifiedCamera(catageo::test::baseParameters(0.0)).horizonRadius()));
  const cv::Mat mask = cam.domainMask();
  // The annulus area, to within its pixelised boundary.
  const double area = CV_PI * (287.0 * 287.0 - 48.0 * 48.0);
  EXPECT_NEAR(cv::countNonZero(mask), area, 2 * CV_PI * (287 + 48) * 1.0);
}

TEST(Camera, BatchAgreesWithSinglePointsAndMarksInvalid) {
  const UnifiedCamera cam(catageo::test::baseParameters(1.0));
  std::vector<cv::Point3d> X = {{0.1, 0.2, 1.0}, {0, 0, -1}, {1, -1, 0.5}};
  cv::Mat uv, valid;
  cam.projectPoints(X, uv, valid);
  ASSERT_EQ(uv.rows, 3);
  EXPECT_EQ(valid.at<uchar>(0), 255);
  EXPECT_EQ(valid.at<uchar>(1), 0);
  EXPECT_TRUE(std::isnan(uv.at<cv::Vec2d>(1)[0]));
  cv::Vec2d u;
  ASSERT_TRUE(cam.project(cv::Vec3d(1, -1, 0.5), u));
  EXPECT_EQ(uv.at<cv::Vec2d>(2), u);
  cv::Mat s;
  std::vector<cv::Point2f> pts = {{400.f, 300.f}, {500.f, 250.f}};
  cam.liftPoints(pts, s, valid);
  cv::Vec3d s1;
  ASSERT_TRUE(cam.lift(cv::Vec2d(500, 250), s1));
  EXPECT_LT(cv::norm(s.at<cv::Vec3d>(1) - s1), 1e-15);
  EXPECT_THROW(cam.projectPoints(cv::Mat(3, 2, CV_64F), uv), InvalidArgument);
}

TEST(Camera, RejectsInvalidParameters) {
  CameraParameters p = catageo::test::baseParameters(0.5);
  auto bad = [](CameraParameters q) { EXPECT_THROW(UnifiedCamera{q}, InvalidArgument); };
  CameraParameters q = p; q.xi = -0.1; bad(q);
  q = p; q.xi = NAN; bad(q);
  q = p; q.fx = 0; bad(q);
  q = p; q.fy = INFINITY; bad(q);
  q = p; q.image_size = {0, 600}; bad(q);
  q = p; q.blind_radius = 300; bad(q);
  q = p; q.rim_radius = -1; bad(q);
  q = p; q.distortion[1] = NAN; bad(q);
  // Beyond the pixel limit (images of that size would be refused too).
  q = p; q.image_size = {100000, 100000};
  EXPECT_THROW(UnifiedCamera{q}, SizeLimitError);
}

TEST(Floor, FloorPointIsOnTheFloorAndOnTheRay) {
  for (const auto& [name, cam] : allCameras()) {
    const FloorPlane floor = FloorPlane::of(cam);
    for (const auto& u : domainGrid(cam, 23.0)) {
      cv::Vec3d X, s;
      if (!floorPoint(cam, floor, {u.x, u.y}, X)) continue;
      ASSERT_TRUE(cam.lift({u.x, u.y}, s));
      EXPECT_NEAR(X[2], 0.70, 1e-12) << name;
      EXPECT_LT(cv::norm(X / cv::norm(X) - s), 1e-12) << name;
      cv::Vec2d back;
      ASSERT_TRUE(cam.project(X, back));
      EXPECT_LT(std::hypot(back[0] - u.x, back[1] - u.y), 1e-9);
    }
    // Above the horizon there is no floor.
    cv::Vec3d X;
    cv::Vec2d up;
    if (cam.project(cv::Vec3d(1, 0, -0.05), up)) {
      EXPECT_FALSE(floorPoint(cam, floor, up, X)) << name;
    }
  }
  CameraParameters p = catageo::test::baseParameters(1.0);
  p.floor_height = 0.0;
  EXPECT_THROW(FloorPlane::of(UnifiedCamera(p)), DataError);
}

TEST(RobotFrame, AxesFollowTheImageAndTheFloor) {
  // The bundled hyperbolic camera: the top of the image is x (forward), its
  // left y, z up; the foot of the viewpoint is the origin.
  CameraParameters p = catageo::test::baseParameters(15.0 / 17.0);
  p.floor_height = 0.7;
  const UnifiedCamera cam(p);
  const FloorPlane floor = FloorPlane::of(cam, 10.0);
  cv::Vec2d xy, u;
  ASSERT_TRUE(pixelToRobot(cam, floor, {p.cx, p.cy - 100.0}, xy));  // straight up in the image
  EXPECT_GT(xy[0], 0.1);
  EXPECT_NEAR(xy[1], 0.0, 1e-12);
  ASSERT_TRUE(pixelToRobot(cam, floor, {p.cx - 100.0, p.cy}, xy));  // to the left
  EXPECT_NEAR(xy[0], 0.0, 1e-12);
  EXPECT_GT(xy[1], 0.1);
  // Round trip and distances: a rigid transform of the floor points.
  const RobotFrame f = RobotFrame::of(cam, floor);
  EXPECT_NEAR(cv::determinant(f.robot_R_sphere), 1.0, 1e-12);
  EXPECT_NEAR(cv::norm(f.toRobot(f.origin)), 0.0, 1e-12);
  EXPECT_NEAR(f.toRobot(cv::Vec3d(0, 0, 0))[2], 0.7, 1e-12);  // the viewpoint is h above the origin
  for (const cv::Vec2d q : {cv::Vec2d(1.0, 0.5), cv::Vec2d(-2.0, 1.5), cv::Vec2d(0.3, -3.0)}) {
    ASSERT_TRUE(robotToPixel(cam, floor, q, u));
    ASSERT_TRUE(pixelToRobot(cam, floor, u, xy));
    EXPECT_NEAR(cv::norm(xy - q), 0.0, 1e-9) << q;
  }
  cv::Vec2d u1, u2;
  ASSERT_TRUE(robotToPixel(cam, floor, {1.0, 0.5}, u1));
  ASSERT_TRUE(robotToPixel(cam, floor, {-2.0, 1.5}, u2));
  EXPECT_NEAR(floorDistance(cam, floor, {u1[0], u1[1]}, {u2[0], u2[1]}), std::hypot(3.0, 1.0), 1e-9);
  // forward_angle turns forward counter-clockwise as the image is seen: 90
  // degrees make the image's left the robot's forward.
  p.forward_angle = 90.0;
  const UnifiedCamera turned(p);
  ASSERT_TRUE(pixelToRobot(turned, floor, {p.cx - 100.0, p.cy}, xy));
  EXPECT_GT(xy[0], 0.1);
  EXPECT_NEAR(xy[1], 0.0, 1e-9);
  p.forward_angle = 1e9;
  EXPECT_THROW(UnifiedCamera{p}, InvalidArgument);
}
