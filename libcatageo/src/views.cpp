// SPDX-License-Identifier: GPL-3.0-or-later
#include <catageo/error.hpp>
#include <catageo/views.hpp>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

namespace catageo {
namespace {

// Two unit vectors spanning the floor plane: for the default normal
// (0, 0, 1) they are the sphere frame's x and y, so the view's columns and
// rows follow the image's.
void floorBasis(const FloorPlane& floor, cv::Vec3d& e1, cv::Vec3d& e2) {
  const cv::Vec3d& n = floor.normal;
  e1 = cv::Vec3d(1, 0, 0) - n * n[0];
  if (cv::norm(e1) < 1e-6) e1 = cv::Vec3d(0, 1, 0) - n * n[1];
  e1 /= cv::norm(e1);
  e2 = n.cross(e1);
}

void checkSize(cv::Size size) {
  if (size.width < 1 || size.height < 1 || size.area() > 64 * 1024 * 1024)
    throw InvalidArgument("views: the output size must be between 1x1 and 64 Mpx");
}

// Elevation sin(beta) = sz of the ray at radius r along +x from the centre.
double elevationAt(const UnifiedCamera& cam, double r) {
  cv::Vec3d s;
  const cv::Point2d c = cam.principalPoint();
  if (!cam.lift({c.x + r, c.y}, s)) return std::asin(-1.0);
  return std::asin(std::clamp(s[2], -1.0, 1.0));
}

// The elevations of the panorama's top and bottom rows: just inside the rim
// and just outside the blind spot.
void panoramaRange(const UnifiedCamera& camera, double& top, double& bottom) {
  top = elevationAt(camera, camera.effectiveRimRadius() - 0.5);
  bottom = elevationAt(camera, camera.parameters().blind_radius + 0.5);
}

}  // namespace

void birdseyeMaps(const UnifiedCamera& camera, const FloorPlane& floor, cv::Size size, double scale,
                  cv::OutputArray map_x, cv::OutputArray map_y) {
  checkSize(size);
  if (!(scale > 0.0) || !std::isfinite(scale)) throw InvalidArgument("bird's-eye: the scale must be > 0 px/m");
  if (!(floor.height > 0.0)) throw InvalidArgument("bird's-eye: the floor height must be > 0 m");
  cv::Vec3d e1, e2;
  floorBasis(floor, e1, e2);
  map_x.create(size, CV_32F);
  map_y.create(size, CV_32F);
  cv::Mat mx = map_x.getMat(), my = map_y.getMat();
  for (int j = 0; j < size.height; ++j)
    for (int i = 0; i < size.width; ++i) {
      const double a = (i - (size.width - 1) / 2.0) / scale, b = (j - (size.height - 1) / 2.0) / scale;
      const cv::Vec3d X = floor.normal * floor.height + e1 * a + e2 * b;
      cv::Vec2d u;
      const bool ok = std::hypot(a, b) <= floor.max_radius && camera.project(X, u) && camera.inMirror({u[0], u[1]});
      mx.at<float>(j, i) = ok ? static_cast<float>(u[0]) : -1.f;
      my.at<float>(j, i) = ok ? static_cast<float>(u[1]) : -1.f;
    }
}

void panoramaMaps(const UnifiedCamera& camera, cv::Size size, cv::OutputArray map_x, cv::OutputArray map_y) {
  checkSize(size);
  double top, bottom;
  panoramaRange(camera, top, bottom);
  map_x.create(size, CV_32F);
  map_y.create(size, CV_32F);
  cv::Mat mx = map_x.getMat(), my = map_y.getMat();
  for (int j = 0; j < size.height; ++j) {
    const double beta = top + (bottom - top) * (size.height > 1 ? j / (size.height - 1.0) : 0.5);
    for (int i = 0; i < size.width; ++i) {
      const double phi = 2.0 * CV_PI * i / size.width;
      const cv::Vec3d s(std::cos(beta) * std::cos(phi), std::cos(beta) * std::sin(phi), std::sin(beta));
      cv::Vec2d u;
      const bool ok = camera.project(s, u) && camera.inMirror({u[0], u[1]});
      mx.at<float>(j, i) = ok ? static_cast<float>(u[0]) : -1.f;
      my.at<float>(j, i) = ok ? static_cast<float>(u[1]) : -1.f;
    }
  }
}

cv::Mat remapView(cv::InputArray imageIn, cv::InputArray map_x, cv::InputArray map_y) {
  const cv::Mat image = imageIn.getMat();
  if (image.empty()) throw InvalidArgument("views: the image is empty");
  const bool mask = image.type() == CV_8U;
  const bool real = image.depth() == CV_32F || image.depth() == CV_64F;
  cv::Mat out;
  cv::remap(image, out, map_x, map_y, mask ? cv::INTER_NEAREST : cv::INTER_LINEAR, cv::BORDER_CONSTANT,
            real ? cv::Scalar::all(std::numeric_limits<double>::quiet_NaN()) : cv::Scalar::all(0));
  if (real) {  // where the maps say "not seen", bilinear mixing is not a value
    const cv::Mat mx = map_x.getMat();
    out.setTo(cv::Scalar::all(std::numeric_limits<double>::quiet_NaN()), mx < 0);
  }
  return out;
}

cv::Point2d floorToBirdseye(const cv::Vec3d& X, const FloorPlane& floor, cv::Size size, double scale) {
  cv::Vec3d e1, e2;
  floorBasis(floor, e1, e2);
  return {X.dot(e1) * scale + (size.width - 1) / 2.0, X.dot(e2) * scale + (size.height - 1) / 2.0};
}

std::vector<cv::Point2d> pathToBirdseye(const std::vector<cv::Point2d>& pixels, const UnifiedCamera& camera,
                                        const FloorPlane& floor, cv::Size size, double scale) {
  std::vector<cv::Point2d> out;
  for (const cv::Point2d& p : pixels) {
    cv::Vec3d X;
    if (floorPoint(camera, floor, {p.x, p.y}, X)) out.push_back(floorToBirdseye(X, floor, size, scale));
  }
  return out;
}

namespace {

// The panorama pixel of image pixel p; false where p does not lift.
bool panoramaPoint(const UnifiedCamera& camera, double top, double bottom, cv::Size size, const cv::Point2d& p,
                   cv::Point2d& out) {
  cv::Vec3d s;
  if (!camera.lift({p.x, p.y}, s)) return false;
  double phi = std::atan2(s[1], s[0]);
  if (phi < 0) phi += 2.0 * CV_PI;
  const double beta = std::asin(std::clamp(s[2], -1.0, 1.0));
  out = {phi / (2.0 * CV_PI) * size.width, (beta - top) / (bottom - top) * (size.height - 1)};
  return true;
}

// Points of a view in order, NaN where a point has no pixel, cut into
// pieces: at NaNs, and where consecutive points cross the seam of a view
// that wraps around (x from `seam` to seam + period; a step of more than
// half the period crosses it). At a crossing the piece before ends on its
// edge and the piece after starts on the other, at the interpolated y.
ViewPath splitPieces(const std::vector<cv::Point2d>& points, double seam, double period) {
  ViewPath out;
  std::vector<cv::Point2d> piece;
  const auto close = [&] {
    if (!piece.empty()) out.push_back(std::move(piece));
    piece.clear();
  };
  for (size_t k = 0; k < points.size(); ++k) {
    const cv::Point2d& b = points[k];
    if (!std::isfinite(b.x) || !std::isfinite(b.y)) {
      close();
      continue;
    }
    if (!piece.empty() && std::isfinite(period)) {
      const cv::Point2d a = piece.back();
      const double jump = b.x - a.x;
      if (std::abs(jump) > 0.5 * period) {
        // a's edge, and b unwrapped to a's side of the seam
        const double edge = jump > 0 ? seam : seam + period, bx = jump > 0 ? b.x - period : b.x + period;
        const double t = bx != a.x ? (edge - a.x) / (bx - a.x) : 0.0;
        const double y = a.y + std::clamp(t, 0.0, 1.0) * (b.y - a.y);
        piece.emplace_back(edge, y);
        close();
        piece.emplace_back(jump > 0 ? seam + period : seam, y);
      }
    }
    piece.push_back(b);
  }
  close();
  return out;
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDeg = CV_PI / 180.0;

// A view with its defaults resolved and its geometry precomputed.
struct ResolvedView {
  ViewOptions o;
  cv::Matx33d robot_R_sphere;
  // perspective
  cv::Matx33d cam_R_robot;
  double f = 1.0, cx = 0.0, cy = 0.0;
  // cylindrical and lon-lat [rad]: psi(x) = psi0 - (x + 1/2) dpsi
  double yaw = 0.0, psi0 = 0.0, dpsi = 1.0;
  double top = 0.0, dy = 1.0;  // e_top, de (lon-lat) or tan e_top, d tan e (cylindrical) per row
};

// The robot frame's axes in the sphere frame, for the floor seen at the
// image centre (FloorPlane's default normal): directions need no height.
cv::Matx33d robotRotation(const UnifiedCamera& camera) { return RobotFrame::of(camera, FloorPlane{}).robot_R_sphere; }

// The elevation of the robot frame [rad] seen at radius r along +x.
double robotElevationAt(const UnifiedCamera& camera, const cv::Matx33d& R, double r) {
  cv::Vec3d s;
  const cv::Point2d c = camera.principalPoint();
  if (!camera.lift({c.x + r, c.y}, s)) return -CV_PI / 2;
  return std::asin(std::clamp((R * s)[2], -1.0, 1.0));
}

std::string degrees(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

ResolvedView resolve(const UnifiedCamera& camera, const ViewOptions& o) {
  checkSize(o.size);
  ResolvedView v;
  v.o = o;
  v.robot_R_sphere = robotRotation(camera);
  if (!std::isfinite(o.yaw)) throw InvalidArgument("view: the yaw must be finite");
  if (o.projection == ViewProjection::Perspective) {
    if (!(o.fov > 0.0 && o.fov <= 170.0))
      throw InvalidArgument("view: a perspective field of view must be in (0, 170] degrees, not " + degrees(o.fov));
    if (!(o.pitch >= -90.0 && o.pitch <= 90.0))
      throw InvalidArgument("view: the pitch must be in [-90, 90] degrees, not " + degrees(o.pitch));
    const double y = o.yaw * kDeg, p = o.pitch * kDeg;
    const cv::Vec3d z(std::cos(p) * std::cos(y), std::cos(p) * std::sin(y), std::sin(p));
    const cv::Vec3d x(std::sin(y), -std::cos(y), 0.0);
    const cv::Vec3d yc = z.cross(x);
    v.cam_R_robot = cv::Matx33d(x[0], x[1], x[2], yc[0], yc[1], yc[2], z[0], z[1], z[2]);
    v.f = 0.5 * o.size.width / std::tan(0.5 * o.fov * kDeg);
    v.cx = (o.size.width - 1) / 2.0;
    v.cy = (o.size.height - 1) / 2.0;
    return v;
  }
  if (!(o.fov > 0.0 && o.fov <= 360.0))
    throw InvalidArgument("view: a panoramic field of view must be in (0, 360] degrees, not " + degrees(o.fov));
  const bool cylinder = o.projection == ViewProjection::Cylindrical;
  double top = o.elevation_top, bottom = o.elevation_bottom;
  if (top == 0.0 && bottom == 0.0) {
    top = robotElevationAt(camera, v.robot_R_sphere, camera.effectiveRimRadius() - 0.5) / kDeg;
    bottom = robotElevationAt(camera, v.robot_R_sphere, camera.parameters().blind_radius + 0.5) / kDeg;
    if (cylinder) {
      top = std::clamp(top, -80.0, 80.0);
      bottom = std::clamp(bottom, -80.0, 80.0);
    }
    if (!(top > bottom)) throw InvalidArgument("view: the mirror spans no elevation range; give one");
  }
  const double limit = cylinder ? 90.0 : 90.0 + 1e-9;
  if (!(top > bottom) || !(std::abs(top) < limit) || !(std::abs(bottom) < limit) || (!cylinder && (top > 90 || bottom < -90)))
    throw InvalidArgument(std::string("view: the elevations must have top > bottom, within ") +
                          (cylinder ? "(-90, 90)" : "[-90, 90]") + " degrees, not " + degrees(top) + " and " +
                          degrees(bottom));
  v.yaw = o.yaw * kDeg;
  v.dpsi = o.fov * kDeg / o.size.width;
  v.psi0 = v.yaw + 0.5 * o.fov * kDeg;
  if (cylinder) {
    v.top = std::tan(top * kDeg);
    v.dy = (v.top - std::tan(bottom * kDeg)) / o.size.height;
  } else {
    v.top = top * kDeg;
    v.dy = (top - bottom) * kDeg / o.size.height;
  }
  return v;
}

bool toView(const ResolvedView& v, const cv::Vec3d& d, cv::Point2d& px) {
  if (v.o.projection == ViewProjection::Perspective) {
    const cv::Vec3d c = v.cam_R_robot * d;
    if (!(c[2] > 1e-12 * cv::norm(c))) return false;
    px = {v.cx + v.f * c[0] / c[2], v.cy + v.f * c[1] / c[2]};
    return true;
  }
  const double horizontal = std::hypot(d[0], d[1]);
  if (!(horizontal > 0.0)) return false;  // straight up or down: no azimuth
  const double e = std::atan2(d[2], horizontal);
  const double psi = v.yaw + std::remainder(std::atan2(d[1], d[0]) - v.yaw, 2.0 * CV_PI);
  double y;
  if (v.o.projection == ViewProjection::Cylindrical) {
    if (std::abs(e) > 89.9 * kDeg) return false;
    y = (v.top - d[2] / horizontal) / v.dy - 0.5;
  } else {
    y = (v.top - e) / v.dy - 0.5;
  }
  px = {(v.psi0 - psi) / v.dpsi - 0.5, y};
  return true;
}

cv::Vec3d fromView(const ResolvedView& v, const cv::Point2d& px) {
  if (v.o.projection == ViewProjection::Perspective) {
    const cv::Vec3d c((px.x - v.cx) / v.f, (px.y - v.cy) / v.f, 1.0);
    const cv::Vec3d d = v.cam_R_robot.t() * c;
    return d / cv::norm(d);
  }
  const double psi = v.psi0 - (px.x + 0.5) * v.dpsi, t = v.top - (px.y + 0.5) * v.dy;
  if (v.o.projection == ViewProjection::Cylindrical) {
    const cv::Vec3d d(std::cos(psi), std::sin(psi), t);
    return d / cv::norm(d);
  }
  return {std::cos(t) * std::cos(psi), std::cos(t) * std::sin(psi), std::sin(t)};
}

}  // namespace

std::vector<cv::Point2d> pathToPanorama(const std::vector<cv::Point2d>& pixels, const UnifiedCamera& camera,
                                        cv::Size size) {
  double top, bottom;
  panoramaRange(camera, top, bottom);
  std::vector<cv::Point2d> out;
  cv::Point2d q;
  for (const cv::Point2d& p : pixels)
    if (panoramaPoint(camera, top, bottom, size, p, q)) out.push_back(q);
  return out;
}

ViewPath pathToPanoramaPieces(const std::vector<cv::Point2d>& pixels, const UnifiedCamera& camera, cv::Size size) {
  double top, bottom;
  panoramaRange(camera, top, bottom);
  std::vector<cv::Point2d> points;
  for (const cv::Point2d& p : pixels) {
    cv::Point2d q(kNaN, kNaN);
    panoramaPoint(camera, top, bottom, size, p, q);
    points.push_back(q);
  }
  return splitPieces(points, 0.0, size.width);
}

const char* toString(ViewProjection projection) {
  switch (projection) {
    case ViewProjection::Perspective: return "perspective";
    case ViewProjection::Cylindrical: return "cylindrical";
    case ViewProjection::LonLat: return "lonlat";
  }
  return "?";
}

void viewMaps(const UnifiedCamera& camera, const ViewOptions& view, cv::OutputArray map_x, cv::OutputArray map_y) {
  const ResolvedView v = resolve(camera, view);
  const cv::Matx33d sphere_R_robot = v.robot_R_sphere.t();
  map_x.create(view.size, CV_32F);
  map_y.create(view.size, CV_32F);
  cv::Mat mx = map_x.getMat(), my = map_y.getMat();
  for (int j = 0; j < view.size.height; ++j)
    for (int i = 0; i < view.size.width; ++i) {
      cv::Vec2d u;
      const bool ok = camera.project(sphere_R_robot * fromView(v, {double(i), double(j)}), u) &&
                      camera.inMirror({u[0], u[1]});
      mx.at<float>(j, i) = ok ? static_cast<float>(u[0]) : -1.f;
      my.at<float>(j, i) = ok ? static_cast<float>(u[1]) : -1.f;
    }
}

bool directionToView(const UnifiedCamera& camera, const ViewOptions& view, const cv::Vec3d& d, cv::Point2d& pixel) {
  return toView(resolve(camera, view), d, pixel);
}

cv::Vec3d viewToDirection(const UnifiedCamera& camera, const ViewOptions& view, const cv::Point2d& pixel) {
  return fromView(resolve(camera, view), pixel);
}

ViewPath pathToView(const std::vector<cv::Point2d>& pixels, const UnifiedCamera& camera, const ViewOptions& view) {
  const ResolvedView v = resolve(camera, view);
  std::vector<cv::Point2d> points;
  for (const cv::Point2d& p : pixels) {
    cv::Point2d q(kNaN, kNaN);
    cv::Vec3d s;
    if (camera.lift({p.x, p.y}, s) && !toView(v, v.robot_R_sphere * s, q)) q = {kNaN, kNaN};
    points.push_back(q);
  }
  if (view.projection == ViewProjection::Perspective) return splitPieces(points, 0.0, INFINITY);
  // The seam behind yaw: azimuths yaw + pi (smaller x) and yaw - pi.
  const double period = 2.0 * CV_PI / v.dpsi;
  return splitPieces(points, (v.psi0 - (v.yaw + CV_PI)) / v.dpsi - 0.5, period);
}

}  // namespace catageo
