// SPDX-License-Identifier: GPL-3.0-or-later
//
// Bird's-eye and panoramic views against independent geometry.
#include "test_cameras.hpp"

#include <catageo/calibration.hpp>
#include <catageo/error.hpp>
#include <catageo/views.hpp>

#include <gtest/gtest.h>
#include <opencv2/ccalib/omnidir.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <array>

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

// --- Perspective, cylindrical and longitude-latitude views -----------------

namespace {

constexpr double kDeg = CV_PI / 180.0;

// Rotations about the robot's z (up) and y axes by angle a [rad].
cv::Matx33d rotZ(double a) { return {std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1}; }
cv::Matx33d rotY(double a) { return {std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a)}; }

// The closed forms each view should follow, written independently of the
// library: a direction d of the robot frame and its view pixel.
struct ClosedForm {
  ViewOptions o;
  double top = 0, bottom = 0;  // elevations [rad]

  // The pinhole's frame: world turned so that the optical axis is +x, then
  // image right = -y, image down = -z, depth = x.
  cv::Matx33d camFromRobot() const {
    const cv::Matx33d axes(0, -1, 0, 0, 0, -1, 1, 0, 0);
    return axes * rotY(o.pitch * kDeg) * rotZ(-o.yaw * kDeg);
  }
  double focal() const { return 0.5 * o.size.width / std::tan(0.5 * o.fov * kDeg); }
  double column(double psi) const {
    const double rel = std::remainder(psi - o.yaw * kDeg, 2 * CV_PI);
    return (0.5 * o.fov * kDeg - rel) / (o.fov * kDeg) * o.size.width - 0.5;
  }

  bool pixel(const cv::Vec3d& d, cv::Point2d& px) const {
    if (o.projection == ViewProjection::Perspective) {
      const cv::Vec3d c = camFromRobot() * d;
      if (c[2] <= 0) return false;
      px = {(o.size.width - 1) / 2.0 + focal() * c[0] / c[2], (o.size.height - 1) / 2.0 + focal() * c[1] / c[2]};
      return true;
    }
    const double horizontal = std::hypot(d[0], d[1]);
    const double e = std::atan2(d[2], horizontal);
    double v;
    if (o.projection == ViewProjection::Cylindrical)
      v = (std::tan(top) - d[2] / horizontal) / (std::tan(top) - std::tan(bottom)) * o.size.height - 0.5;
    else
      v = (top - e) / (top - bottom) * o.size.height - 0.5;
    px = {column(std::atan2(d[1], d[0])), v};
    return true;
  }
  cv::Vec3d direction(double x, double y) const {
    if (o.projection == ViewProjection::Perspective) {
      const cv::Vec3d c((x - (o.size.width - 1) / 2.0) / focal(), (y - (o.size.height - 1) / 2.0) / focal(), 1);
      return camFromRobot().t() * c;
    }
    const double psi = o.yaw * kDeg + 0.5 * o.fov * kDeg - (x + 0.5) / o.size.width * o.fov * kDeg;
    const double t = (y + 0.5) / o.size.height;
    if (o.projection == ViewProjection::Cylindrical) {
      const double h = std::tan(top) - t * (std::tan(top) - std::tan(bottom));
      return {std::cos(psi), std::sin(psi), h};
    }
    const double e = top - t * (top - bottom);
    return {std::cos(e) * std::cos(psi), std::cos(e) * std::sin(psi), std::sin(e)};
  }
};

std::vector<ViewOptions> sampleViews() {
  std::vector<ViewOptions> out;
  ViewOptions p;
  p.size = {161, 121};
  for (auto [yaw, pitch, fov] : {std::array<double, 3>{0, 0, 90}, {35, -40, 70}, {-120, -75, 100}, {200, -20, 40}}) {
    p.yaw = yaw, p.pitch = pitch, p.fov = fov;
    out.push_back(p);
  }
  ViewOptions c;
  c.size = {240, 60};
  for (auto proj : {ViewProjection::Cylindrical, ViewProjection::LonLat}) {
    c.projection = proj;
    c.yaw = 0, c.fov = 360, c.elevation_top = 5, c.elevation_bottom = -60;
    out.push_back(c);
    c.yaw = 100, c.fov = 120, c.elevation_top = -10, c.elevation_bottom = -50;
    out.push_back(c);
  }
  return out;
}

std::string describe(const ViewOptions& o) {
  return std::string(toString(o.projection)) + " yaw " + std::to_string(o.yaw) + " pitch " + std::to_string(o.pitch) +
         " fov " + std::to_string(o.fov);
}

// Runs `check` on every sample camera (those with xi > 0 only, unless
// `with_perspective_camera`) and every sample view, with the view's maps
// and closed form and the camera's robot_R_sphere.
template <class Check>
void forEachCameraAndView(bool with_perspective_camera, Check check) {
  for (const auto& nc : test::allCameras()) {
    if (!with_perspective_camera && nc.camera.xi() == 0.0) continue;
    const cv::Matx33d robot_R_sphere = RobotFrame::of(nc.camera, FloorPlane::of(nc.camera)).robot_R_sphere;
    for (const ViewOptions& o : sampleViews()) {
      SCOPED_TRACE(nc.name + " " + describe(o));
      const ClosedForm cf{o, o.elevation_top * kDeg, o.elevation_bottom * kDeg};
      cv::Mat mx, my;
      viewMaps(nc.camera, o, mx, my);
      check(nc.camera, o, cf, mx, my, robot_R_sphere);
    }
  }
}

}  // namespace

TEST(Views, KnownPointsLandWhereTheClosedFormsSay) {
  // 3-D points of the robot frame, seen in the image where the camera
  // projects them, land in each view where the closed-form pinhole,
  // cylinder or lon-lat projection says: through the maps (the view pixel
  // of the closed form maps back to the point's image pixel) and through
  // pathToView. (A perspective camera, xi = 0, sees only the hemisphere
  // below: it is left out.)
  forEachCameraAndView(false, [](const UnifiedCamera& cam, const ViewOptions& o, const ClosedForm& cf,
                               const cv::Mat& mx, const cv::Mat& my, const cv::Matx33d& robot_R_sphere) {
    const cv::Matx33d sphere_R_robot = robot_R_sphere.t();
    int checked = 0;
    for (int j = 0; j < o.size.height; j += 6)
      for (int i = 0; i < o.size.width; i += 6) {
        if (mx.at<float>(j, i) < 0) continue;
        // The point 3 m away along the closed form's ray of pixel (i, j).
        const cv::Vec3d d = cf.direction(i, j);
        const cv::Vec3d X = d * (3.0 / cv::norm(d));
        cv::Vec2d u;
        ASSERT_TRUE(cam.project(sphere_R_robot * X, u));
        EXPECT_NEAR(mx.at<float>(j, i), u[0], 2e-3) << i << "," << j;
        EXPECT_NEAR(my.at<float>(j, i), u[1], 2e-3) << i << "," << j;
        const ViewPath path = pathToView({{u[0], u[1]}}, cam, o);
        ASSERT_EQ(path.size(), 1u);
        ASSERT_EQ(path[0].size(), 1u);
        cv::Point2d px;
        ASSERT_TRUE(cf.pixel(X, px));
        EXPECT_NEAR(path[0][0].x, px.x, 1e-6);
        EXPECT_NEAR(path[0][0].y, px.y, 1e-6);
        EXPECT_NEAR(px.x, i, 1e-9);
        EXPECT_NEAR(px.y, j, 1e-9);
        ++checked;
      }
    EXPECT_GT(checked, 20);
  });
}
TEST(Views, MapsRoundTripWithLift) {
  // Every pixel a map says is seen lifts, through the camera, to the
  // direction whose closed-form view pixel is that pixel; pixels it calls
  // unseen do not project into the mirror.
  forEachCameraAndView(true, [](const UnifiedCamera& cam, const ViewOptions& o, const ClosedForm& cf,
                              const cv::Mat& mx, const cv::Mat& my, const cv::Matx33d& robot_R_sphere) {
    double worst = 0.0;
    int seen = 0, unseen = 0;
    for (int j = 0; j < o.size.height; ++j)
      for (int i = 0; i < o.size.width; ++i) {
        const cv::Point2d u(mx.at<float>(j, i), my.at<float>(j, i));
        if (u.x < 0) {
          cv::Vec2d v;
          const bool projects = cam.project(robot_R_sphere.t() * cf.direction(i, j), v);
          EXPECT_FALSE(projects && cam.inMirror({v[0], v[1]})) << i << "," << j;
          ++unseen;
          continue;
        }
        cv::Vec3d s;
        ASSERT_TRUE(cam.lift({u.x, u.y}, s));
        cv::Point2d px;
        ASSERT_TRUE(cf.pixel(robot_R_sphere * s, px));
        worst = std::max(worst, cv::norm(px - cv::Point2d(i, j)));
        ++seen;
      }
    // A perspective camera (xi = 0) sees only 45 deg about the nadir:
    // nothing of the horizontal views.
    if (cam.xi() > 0.0 || o.pitch < -50) EXPECT_GT(seen, 0);
    EXPECT_LT(worst, 0.02);  // float maps
  });
}

TEST(Views, MapsEqualCvOmnidirWhereItsMapsFit) {
  // cv::omnidir::initUndistortRectifyMap computes the same three views
  // given the rotation R from the sphere frame to its own frame and the
  // matrix P of its output: ours must equal its maps wherever ours are
  // seen (omnidir's have no "unseen").
  forEachCameraAndView(false, [](const UnifiedCamera& cam, const ViewOptions& o, const ClosedForm& cf,
                               const cv::Mat& mx, const cv::Mat& my, const cv::Matx33d& robot_R_sphere) {
    const CameraParameters& cp = cam.parameters();
    const cv::Mat K(cam.cameraMatrix()), D = (cv::Mat_<double>(1, 4) << cp.distortion[0], cp.distortion[1],
                                                cp.distortion[2], cp.distortion[3]);
    const cv::Mat xi = (cv::Mat_<double>(1, 1) << cam.xi());
    cv::Matx33d R, P;
    int flag;
    const double dpsi = o.fov * kDeg / o.size.width, psi0 = (o.yaw + 0.5 * o.fov) * kDeg;
    if (o.projection == ViewProjection::Perspective) {
      flag = cv::omnidir::RECTIFY_PERSPECTIVE;
      R = cf.camFromRobot() * robot_R_sphere;
      P = cv::Matx33d(cf.focal(), 0, (o.size.width - 1) / 2.0, 0, cf.focal(), (o.size.height - 1) / 2.0, 0, 0, 1);
    } else if (o.projection == ViewProjection::Cylindrical) {
      // omnidir: (theta, h) = P^-1 (x, y, 1), ray (cos theta, sin theta, h)
      // in its frame; here its frame is the robot's, theta = psi, h = tan e.
      flag = cv::omnidir::RECTIFY_CYLINDRICAL;
      R = robot_R_sphere;
      const double t0 = std::tan(cf.top), dt = (t0 - std::tan(cf.bottom)) / o.size.height;
      P = cv::Matx33d(-1 / dpsi, 0, psi0 / dpsi - 0.5, 0, -1 / dt, t0 / dt - 0.5, 0, 0, 1);
    } else {
      // omnidir: ray (-cos theta, -sin theta cos h, sin theta sin h): with
      // its axes (-z, -x, y) of the robot frame, theta = 90 deg - e (from
      // the row) and h = psi (from the column).
      flag = cv::omnidir::RECTIFY_LONGLATI;
      R = cv::Matx33d(0, 0, -1, -1, 0, 0, 0, 1, 0) * robot_R_sphere;
      const double de = (cf.top - cf.bottom) / o.size.height;
      const cv::Matx33d iP(0, de, CV_PI / 2 - cf.top + 0.5 * de, -dpsi, 0, psi0 - 0.5 * dpsi, 0, 0, 1);
      P = iP.inv();
    }
    cv::Mat ox, oy;
    cv::omnidir::initUndistortRectifyMap(K, D, xi, cv::Mat(R), cv::Mat(P), o.size, CV_32FC1, ox, oy, flag);
    double worst = 0.0;
    int n = 0;
    for (int j = 0; j < o.size.height; ++j)
      for (int i = 0; i < o.size.width; ++i) {
        if (mx.at<float>(j, i) < 0) continue;
        worst = std::max(worst, std::hypot(double(mx.at<float>(j, i)) - ox.at<float>(j, i),
                                           double(my.at<float>(j, i)) - oy.at<float>(j, i)));
        ++n;
      }
    EXPECT_GT(n, 100);
    EXPECT_LT(worst, 2e-3);
  });
}

TEST(Views, TheMirrorsElevationsByDefault) {
  // Without elevations a lon-lat view spans the mirror: its top row is just
  // inside the rim and its bottom row just outside the blind spot, so the
  // whole ring shows and every column sees something.
  const UnifiedCamera cam = readCalibration(kScenes + "crossroads_outdoor_parabolic.yaml");
  ViewOptions o;
  o.projection = ViewProjection::LonLat;
  o.fov = 360;
  o.size = {720, 120};
  cv::Mat mx, my;
  viewMaps(cam, o, mx, my);
  const cv::Point2d c = cam.principalPoint();
  for (int i = 0; i < o.size.width; i += 30) {
    ASSERT_GE(mx.at<float>(0, i), 0.f) << i;
    ASSERT_GE(mx.at<float>(o.size.height - 1, i), 0.f) << i;
    EXPECT_GT(cam.radius({mx.at<float>(0, i), my.at<float>(0, i)}), cam.effectiveRimRadius() - 3);
    EXPECT_LT(cam.radius({mx.at<float>(o.size.height - 1, i), my.at<float>(o.size.height - 1, i)}),
              cam.parameters().blind_radius + 3);
  }
  // The view's centre column looks forward: the image's top.
  const float x = mx.at<float>(60, 359), y = my.at<float>(60, 359);
  EXPECT_NEAR(std::atan2(c.y - y, x - c.x), CV_PI / 2, 0.01);
}

TEST(Views, PathsAreCutAtTheSeamAndBehindTheCamera) {
  const UnifiedCamera cam = readCalibration(kScenes + "crossroads_outdoor_parabolic.yaml");
  const cv::Point2d c = cam.principalPoint();
  // A circle in the image about the principal point, from 151 to 209 deg of
  // azimuth in the robot frame (behind the robot: across the seam of a
  // 360-deg view centred forward). The robot's azimuth psi is at image
  // angle psi + 90 deg (x forward = image up, y left = image left).
  std::vector<cv::Point2d> arc;
  for (double psi = 151; psi <= 209.01; psi += 2)
    arc.emplace_back(c.x + 150 * std::cos((psi + 90) * kDeg), c.y - 150 * std::sin((psi + 90) * kDeg));
  ViewOptions o;
  o.projection = ViewProjection::LonLat;
  o.fov = 360;
  o.size = {720, 120};
  const ViewPath pieces = pathToView(arc, cam, o);
  ASSERT_EQ(pieces.size(), 2u);
  EXPECT_NEAR(pieces[0].back().x, -0.5, 1e-9);  // the left edge (yaw + 180)
  EXPECT_NEAR(pieces[1].front().x, 719.5, 1e-9);  // the right edge (yaw - 180)
  EXPECT_NEAR(pieces[0].back().y, pieces[1].front().y, 1e-9);
  EXPECT_NEAR(pieces[0].back().y, pieces[0].front().y, 0.5);  // a circle about the axis: one elevation
  EXPECT_EQ(pieces[0].size() + pieces[1].size(), arc.size() + 2);
  for (const auto& piece : pieces)
    for (size_t k = 1; k < piece.size(); ++k) EXPECT_LT(std::abs(piece[k].x - piece[k - 1].x), 10.0);
  // The same arc in the sphere-frame panorama: its seam is at the image's
  // right (sphere azimuth 0), crossed by an arc from -30 to 30 deg there.
  std::vector<cv::Point2d> right;
  for (double a = -30; a <= 30.01; a += 2) right.emplace_back(c.x + 150 * std::cos(a * kDeg), c.y + 150 * std::sin(a * kDeg));
  const cv::Size ps(720, 120);
  const auto flat = pathToPanorama(right, cam, ps);
  double widest = 0;
  for (size_t k = 1; k < flat.size(); ++k) widest = std::max(widest, std::abs(flat[k].x - flat[k - 1].x));
  EXPECT_GT(widest, 600);  // drawn as is it would cross the whole width
  const ViewPath pano = pathToPanoramaPieces(right, cam, ps);
  ASSERT_EQ(pano.size(), 2u);
  EXPECT_NEAR(pano[0].back().x, 720.0, 1e-9);
  EXPECT_NEAR(pano[1].front().x, 0.0, 1e-9);
  EXPECT_NEAR(pano[0].back().y, pano[1].front().y, 1e-9);
  for (const auto& piece : pano)
    for (size_t k = 1; k < piece.size(); ++k) EXPECT_LT(std::abs(piece[k].x - piece[k - 1].x), 10.0);
  // A perspective view looking forward and down: a path that goes from
  // ahead of the robot to behind it (image down) and back is cut where it
  // is behind the view's camera.
  ViewOptions p;
  p.pitch = -30;
  std::vector<cv::Point2d> path;
  for (double t : {-120, -110, -100, -90, -80, 80, 90, 100, 110, 120, -80, -90, -100, -110, -120})
    path.emplace_back(c.x + 0.2 * t, c.y + t);
  const ViewPath cut = pathToView(path, cam, p);
  ASSERT_EQ(cut.size(), 2u);
  EXPECT_EQ(cut[0].size(), 5u);
  EXPECT_EQ(cut[1].size(), 5u);
  EXPECT_EQ(cut[0].front(), cut[1].back());
}

TEST(Views, BadOptionsAreRefused) {
  const UnifiedCamera cam = readCalibration(kScenes + "crossroads_outdoor_parabolic.yaml");
  cv::Mat mx, my;
  const auto refused = [&](ViewOptions o) { EXPECT_THROW(viewMaps(cam, o, mx, my), InvalidArgument) << describe(o); };
  ViewOptions o;
  o.fov = 0;
  refused(o);
  o.fov = 179;
  refused(o);
  o.fov = 90;
  o.pitch = 91;
  refused(o);
  o.pitch = 0;
  o.size = {0, 10};
  refused(o);
  o.size = {100, 100};
  o.yaw = NAN;
  refused(o);
  o.yaw = 0;
  o.projection = ViewProjection::LonLat;
  o.fov = 361;
  refused(o);
  o.fov = 360;
  o.elevation_top = -10, o.elevation_bottom = 0;
  refused(o);
  o.elevation_top = 95, o.elevation_bottom = 0;
  refused(o);
  o.projection = ViewProjection::Cylindrical;
  o.elevation_top = 90, o.elevation_bottom = -10;
  refused(o);
}
