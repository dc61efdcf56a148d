// SPDX-License-Identifier: GPL-3.0-or-later
#include <catageo/camera.hpp>
#include <catageo/error.hpp>
#include <catageo/io.hpp>

#include "arrays.hpp"
#include "limits.hpp"
#include "text.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <sstream>
#include <vector>

namespace catageo {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using detail::num;

void require(bool ok, const std::string& what) {
  if (!ok) throw InvalidArgument("camera parameters: " + what);
}

bool finite(double v) { return std::isfinite(v); }

// N x 3 (or N x 2) CV_64F view of a point array given in any of the usual forms.
cv::Mat asRows(cv::InputArray in, int dims, const char* name) { return detail::pointRows(in, dims, name); }

}  // namespace

const char* toString(MirrorType type) {
  switch (type) {
    case MirrorType::Planar: return "planar";
    case MirrorType::Parabolic: return "parabolic";
    case MirrorType::Hyperbolic: return "hyperbolic";
    case MirrorType::Elliptic: return "elliptic";
    case MirrorType::None: return "none";
  }
  return "unknown";
}

MirrorParameters mirrorParameters(const MirrorGeometry& mirror) {
  const double d = mirror.focal_distance;
  const double p = mirror.latus_rectum / 4.0;
  if (mirror.type == MirrorType::None) throw InvalidArgument("mirror: MirrorType::None is no mirror");
  if (mirror.type == MirrorType::Planar) return {0.0, 1.0};
  if (!(finite(p) && p > 0.0))
    throw InvalidArgument("mirror: latus rectum must be a positive number of metres (got " +
                          num(mirror.latus_rectum) + ")");
  if (mirror.type == MirrorType::Parabolic) return {1.0, 1.0 + 2.0 * p};
  if (!(finite(d) && d > 0.0))
    throw InvalidArgument("mirror: focal distance must be a positive number of metres (got " +
                          num(d) + ")");
  const double n = std::sqrt(d * d + 4.0 * p * p);
  if (mirror.type == MirrorType::Hyperbolic) return {d / n, (d + 2.0 * p) / n};
  return {d / n, (d - 2.0 * p) / n};  // elliptic
}

struct UnifiedCamera::Masks {
  std::once_flag domain_once, footprint_once, core_once, robot_once;
  cv::Mat domain, footprint, robot;
  double core = 0.0;
};

UnifiedCamera::UnifiedCamera(const CameraParameters& p) : p_(p) {
  require(p.image_size.width > 0 && p.image_size.height > 0,
          "image size must be positive (got " + std::to_string(p.image_size.width) + "x" +
              std::to_string(p.image_size.height) + ")");
  if (static_cast<long long>(p.image_size.width) * p.image_size.height > maxImagePixels())
    detail::throwOverPixelLimit("camera", "the image size " + std::to_string(p.image_size.width) + "x" +
                                              std::to_string(p.image_size.height) + " is");
  require(finite(p.xi) && p.xi >= 0.0, "xi must be a finite number >= 0 (got " + num(p.xi) + ")");
  require(finite(p.fx) && finite(p.fy) && finite(p.cx) && finite(p.cy) && finite(p.skew),
          "camera matrix entries must be finite");
  require(p.fx > 0.0 && p.fy > 0.0, "singular or flipped camera matrix: fx and fy must be > 0 "
                                    "(got fx = " + num(p.fx) + ", fy = " + num(p.fy) + ")");
  for (int i = 0; i < 4; ++i) require(finite(p.distortion[i]), "distortion must be finite");
  require(finite(p.blind_radius) && p.blind_radius >= 0.0,
          "blind_radius must be >= 0 (got " + num(p.blind_radius) + ")");
  require(finite(p.rim_radius) && p.rim_radius >= 0.0,
          "rim_radius must be >= 0 (got " + num(p.rim_radius) + ")");
  require(p.rim_radius == 0.0 || p.blind_radius < p.rim_radius,
          "blind_radius (" + num(p.blind_radius) + ") must be smaller than rim_radius (" +
              num(p.rim_radius) + ")");
  require(finite(p.floor_height) && p.floor_height >= 0.0,
          "floor_height must be >= 0 (got " + num(p.floor_height) + ")");
  require(p.body_mask.empty() || (p.body_mask.type() == CV_8U && p.body_mask.size() == p.image_size),
          "the body mask must be 8-bit, one channel, of the image's size " + std::to_string(p.image_size.width) +
              "x" + std::to_string(p.image_size.height) + " (got " + std::to_string(p.body_mask.cols) + "x" +
              std::to_string(p.body_mask.rows) + ", " + std::to_string(p.body_mask.channels()) + " channels)");
  require(finite(p.forward_angle) && std::abs(p.forward_angle) <= 360.0,
          "forward_angle must be in [-360, 360] degrees (got " + num(p.forward_angle) + ")");
  // The camera's own copy, 0/255: nobody else can change it afterwards.
  if (!p.body_mask.empty()) p_.body_mask = p.body_mask != 0;
  masks_ = std::make_shared<Masks>();
}

UnifiedCamera UnifiedCamera::fromMirror(const MirrorGeometry& mirror, double lens_scale,
                                        cv::Size image_size, cv::Point2d principal_point,
                                        double blind_radius, double rim_radius) {
  if (!(finite(lens_scale) && lens_scale > 0.0))
    throw InvalidArgument("mirror: lens focal length / scale must be > 0");
  const MirrorParameters mp = mirrorParameters(mirror);
  CameraParameters p;
  p.image_size = image_size;
  p.xi = mp.xi;
  const double gamma = mirror.type == MirrorType::Parabolic
                           ? 2.0 * (mirror.latus_rectum / 4.0) * lens_scale
                           : lens_scale * (mp.psi - mp.xi);
  p.fx = p.fy = gamma;
  p.cx = principal_point.x;
  p.cy = principal_point.y;
  p.blind_radius = blind_radius;
  p.rim_radius = rim_radius;
  return UnifiedCamera(p);
}

UnifiedCamera UnifiedCamera::fromPaperNotation(double n, double v, double fx, double fy,
                                               cv::Point2d principal_point, cv::Size image_size) {
  if (!(finite(n) && finite(v) && v - n > 0.0))
    throw InvalidArgument("paper notation: need the image plane beyond the projection centre "
                          "(v - n > 0; got n = " + num(n) + ", v = " + num(v) + ")");
  CameraParameters p;
  p.image_size = image_size;
  p.xi = -n;
  p.fx = fx * (v - n);
  p.fy = fy * (v - n);
  p.cx = principal_point.x;
  p.cy = principal_point.y;
  return UnifiedCamera(p);
}

cv::Matx33d UnifiedCamera::cameraMatrix() const {
  return {p_.fx, p_.skew, p_.cx, 0.0, p_.fy, p_.cy, 0.0, 0.0, 1.0};
}

bool UnifiedCamera::hasDistortion() const noexcept {
  return p_.distortion != cv::Vec4d(0, 0, 0, 0);
}

MirrorType UnifiedCamera::mirrorType() const noexcept {
  if (p_.xi == 0.0) return MirrorType::Planar;
  if (std::abs(p_.xi - 1.0) < 1e-12) return MirrorType::Parabolic;
  return p_.xi < 1.0 ? MirrorType::Hyperbolic : MirrorType::None;
}

void UnifiedCamera::distort(const cv::Vec2d& m, cv::Vec2d& md, cv::Matx22d* J) const {
  const double k1 = p_.distortion[0], k2 = p_.distortion[1];
  const double p1 = p_.distortion[2], p2 = p_.distortion[3];
  const double x = m[0], y = m[1];
  const double r2 = x * x + y * y;
  const double L = 1.0 + k1 * r2 + k2 * r2 * r2;
  md[0] = x * L + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
  md[1] = y * L + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
  if (J) {
    const double dL = 2.0 * (k1 + 2.0 * k2 * r2);  // dL/dx = dL * x
    (*J)(0, 0) = L + dL * x * x + 2.0 * p1 * y + 6.0 * p2 * x;
    (*J)(0, 1) = dL * x * y + 2.0 * p1 * x + 2.0 * p2 * y;
    (*J)(1, 0) = dL * x * y + 2.0 * p1 * x + 2.0 * p2 * y;
    (*J)(1, 1) = L + dL * y * y + 6.0 * p1 * y + 2.0 * p2 * x;
  }
}

bool UnifiedCamera::undistort(const cv::Vec2d& md, cv::Vec2d& m) const {
  if (!hasDistortion()) {
    m = md;
    return true;
  }
  // Newton on distort(m) = md from m = md; quadratic convergence, so a few
  // steps reach round-off. The inverse must stay on the branch of the
  // identity, where the Jacobian's determinant and trace are positive:
  // beyond a fold (k1 < 0) distort(m) meets md again, turned inside out.
  cv::Vec2d x = md;
  const double tol = 1e-15 * (1.0 + cv::norm(md));
  for (int it = 0; it < 60; ++it) {
    cv::Vec2d f;
    cv::Matx22d J;
    distort(x, f, &J);
    const cv::Vec2d r = f - md;
    const double det = J(0, 0) * J(1, 1) - J(0, 1) * J(1, 0);
    if (!(det > 1e-12) || !(J(0, 0) + J(1, 1) > 0.0)) return false;
    const cv::Vec2d step((J(1, 1) * r[0] - J(0, 1) * r[1]) / det,
                         (-J(1, 0) * r[0] + J(0, 0) * r[1]) / det);
    x -= step;
    if (!finite(x[0]) || !finite(x[1])) return false;
    if (cv::norm(step) <= tol) {
      m = x;
      return true;
    }
  }
  cv::Vec2d f;
  distort(x, f, nullptr);
  if (cv::norm(f - md) > 1e-12 * (1.0 + cv::norm(md))) return false;
  m = x;
  return true;
}

bool UnifiedCamera::project(const cv::Vec3d& X, cv::Vec2d& u, cv::Matx23d* du_dX) const {
  const double n = cv::norm(X);
  if (!(n > 0.0) || !finite(n)) return false;
  const cv::Vec3d s = X / n;
  const double xi = p_.xi;
  const double limit = xi == 0.0 ? 0.0 : -std::min(xi, 1.0 / xi);
  if (!(s[2] > limit)) return false;
  const double w = s[2] + xi;
  const cv::Vec2d m(s[0] / w, s[1] / w);
  cv::Vec2d md;
  cv::Matx22d dmd_dm;
  distort(m, md, du_dX ? &dmd_dm : nullptr);
  u = cv::Vec2d(p_.fx * md[0] + p_.skew * md[1] + p_.cx, p_.fy * md[1] + p_.cy);
  if (du_dX) {
    const cv::Matx33d ds_dX = (cv::Matx33d::eye() - s * s.t()) * (1.0 / n);
    const cv::Matx23d dm_ds(1.0 / w, 0.0, -s[0] / (w * w), 0.0, 1.0 / w, -s[1] / (w * w));
    const cv::Matx22d A(p_.fx, p_.skew, 0.0, p_.fy);
    *du_dX = A * dmd_dm * dm_ds * ds_dX;
  }
  return true;
}

bool UnifiedCamera::pixelToNormalised(const cv::Vec2d& u, cv::Vec2d& m,
                                      cv::Matx22d* dm_du) const {
  const double yd = (u[1] - p_.cy) / p_.fy;
  const double xd = (u[0] - p_.cx - p_.skew * yd) / p_.fx;
  if (!undistort(cv::Vec2d(xd, yd), m)) return false;
  if (dm_du) {
    const cv::Matx22d Ainv(1.0 / p_.fx, -p_.skew / (p_.fx * p_.fy), 0.0, 1.0 / p_.fy);
    if (hasDistortion()) {
      cv::Vec2d md;
      cv::Matx22d J;
      distort(m, md, &J);
      *dm_du = J.inv() * Ainv;
    } else {
      *dm_du = Ainv;
    }
  }
  return true;
}

bool UnifiedCamera::lift(const cv::Vec2d& u, cv::Vec3d& s, cv::Matx32d* ds_du) const {
  cv::Vec2d m;
  cv::Matx22d dm_du;
  if (!pixelToNormalised(u, m, ds_du ? &dm_du : nullptr)) return false;
  const double xi = p_.xi;
  const double x = m[0], y = m[1];
  const double r2 = x * x + y * y;
  const double disc = 1.0 + (1.0 - xi * xi) * r2;
  if (!(disc >= 0.0) || !finite(r2)) return false;
  const double root = std::sqrt(disc);
  const double a = (xi + root) / (1.0 + r2);
  s = cv::Vec3d(a * x, a * y, a - xi);
  if (ds_du) {
    if (!(root > 0.0)) return false;  // on the model's fold: no derivative
    const double da_dr2 =
        ((1.0 - xi * xi) / (2.0 * root) * (1.0 + r2) - (xi + root)) / ((1.0 + r2) * (1.0 + r2));
    const double dax = da_dr2 * 2.0 * x, day = da_dr2 * 2.0 * y;
    const cv::Matx32d ds_dm(a + x * dax, x * day,  //
                            y * dax, a + y * day,  //
                            dax, day);
    *ds_du = ds_dm * dm_du;
  }
  return true;
}

void UnifiedCamera::projectPoints(cv::InputArray Xin, cv::OutputArray uv,
                                  cv::OutputArray valid) const {
  const cv::Mat X = asRows(Xin, 3, "projectPoints: X");
  const int n = X.rows;
  uv.create(n, 1, CV_64FC2);
  cv::Mat out = uv.getMat();
  cv::Mat ok;
  if (valid.needed()) {
    valid.create(n, 1, CV_8U);
    ok = valid.getMat();
  }
  for (int i = 0; i < n; ++i) {
    const double* r = X.ptr<double>(i);
    cv::Vec2d u(kNaN, kNaN);
    const bool good = project(cv::Vec3d(r[0], r[1], r[2]), u);
    out.at<cv::Vec2d>(i) = good ? u : cv::Vec2d(kNaN, kNaN);
    if (!ok.empty()) ok.at<uchar>(i) = good ? 255 : 0;
  }
}

void UnifiedCamera::liftPoints(cv::InputArray uvin, cv::OutputArray sout,
                               cv::OutputArray valid) const {
  const cv::Mat U = asRows(uvin, 2, "liftPoints: uv");
  const int n = U.rows;
  sout.create(n, 1, CV_64FC3);
  cv::Mat out = sout.getMat();
  cv::Mat ok;
  if (valid.needed()) {
    valid.create(n, 1, CV_8U);
    ok = valid.getMat();
  }
  for (int i = 0; i < n; ++i) {
    const double* r = U.ptr<double>(i);
    cv::Vec3d s;
    const bool good = lift(cv::Vec2d(r[0], r[1]), s);
    out.at<cv::Vec3d>(i) = good ? s : cv::Vec3d(kNaN, kNaN, kNaN);
    if (!ok.empty()) ok.at<uchar>(i) = good ? 255 : 0;
  }
}

double UnifiedCamera::radius(const cv::Point2d& u) const noexcept {
  return std::hypot(u.x - p_.cx, u.y - p_.cy);
}

double UnifiedCamera::effectiveRimRadius() const noexcept {
  if (p_.rim_radius > 0.0) return p_.rim_radius;
  const double w = p_.image_size.width - 1.0, h = p_.image_size.height - 1.0;
  return std::max(0.0, std::min({p_.cx, w - p_.cx, p_.cy, h - p_.cy}));
}

bool UnifiedCamera::inMirror(const cv::Point2d& u) const {
  if (!(u.x >= 0.0 && u.y >= 0.0 && u.x <= p_.image_size.width - 1.0 &&
        u.y <= p_.image_size.height - 1.0))
    return false;
  const double r = radius(u);
  if (r <= p_.blind_radius) return false;
  if (p_.rim_radius > 0.0 && r > p_.rim_radius) return false;
  cv::Vec3d s;
  return lift(cv::Vec2d(u.x, u.y), s);
}

double UnifiedCamera::horizonRadius() const {
  cv::Vec2d u;
  if (p_.xi == 0.0 || !project(cv::Vec3d(1.0, 0.0, 0.0), u))
    return std::numeric_limits<double>::infinity();
  return radius(cv::Point2d(u[0], u[1]));
}

// The masks are made once per camera (a frame loop asks for them every
// frame) and handed out as copies, which callers may change.
cv::Mat UnifiedCamera::domainMask() const {
  std::call_once(masks_->domain_once, [&] {
    cv::Mat mask(p_.image_size, CV_8U);
    for (int y = 0; y < mask.rows; ++y) {
      uchar* row = mask.ptr<uchar>(y);
      for (int x = 0; x < mask.cols; ++x) row[x] = inMirror(cv::Point2d(x, y)) ? 255 : 0;
    }
    masks_->domain = mask;
  });
  return masks_->domain.clone();
}

cv::Mat UnifiedCamera::footprintMask() const {
  std::call_once(masks_->footprint_once, [&] {
    cv::Mat mask(p_.image_size, CV_8U, cv::Scalar(0));
    if (p_.blind_radius > 0.0)
      for (int y = 0; y < mask.rows; ++y) {
        uchar* row = mask.ptr<uchar>(y);
        for (int x = 0; x < mask.cols; ++x) row[x] = radius(cv::Point2d(x, y)) <= p_.blind_radius ? 255 : 0;
      }
    if (!p_.body_mask.empty()) mask.setTo(255, p_.body_mask != 0);
    masks_->footprint = mask;
  });
  return masks_->footprint.clone();
}

namespace {

// The radius out to which the footprint covers a quarter of each circle.
double coreRadiusOf(const UnifiedCamera& camera) {
  const CameraParameters& p = camera.parameters();
  if (p.body_mask.empty()) return p.blind_radius;
  const cv::Mat footprint = camera.footprintMask();
  const int rmax = static_cast<int>(std::ceil(camera.effectiveRimRadius()));
  std::vector<int> all(rmax + 2, 0), on(rmax + 2, 0);
  for (int y = 0; y < footprint.rows; ++y)
    for (int x = 0; x < footprint.cols; ++x) {
      const int r = static_cast<int>(camera.radius(cv::Point2d(x, y)));
      if (r > rmax) continue;
      ++all[r];
      on[r] += footprint.at<uchar>(y, x) != 0;
    }
  double core = p.blind_radius;
  for (int r = static_cast<int>(p.blind_radius) + 1; r <= rmax; ++r) {
    if (all[r] > 0 && on[r] < 0.25 * all[r]) break;
    core = r;
  }
  return core;
}

}  // namespace

double UnifiedCamera::footprintCoreRadius() const {
  std::call_once(masks_->core_once, [&] { masks_->core = coreRadiusOf(*this); });
  return masks_->core;
}

cv::Mat UnifiedCamera::robotFootprint() const {
  std::call_once(masks_->robot_once, [&] {
    cv::Mat mask = footprintMask();
    if (!p_.body_mask.empty()) {
      const double core = footprintCoreRadius() + 1.0;
      for (int y = 0; y < mask.rows; ++y) {
        uchar* row = mask.ptr<uchar>(y);
        for (int x = 0; x < mask.cols; ++x)
          if (row[x] && radius(cv::Point2d(x, y)) > core) row[x] = 0;
      }
    }
    masks_->robot = mask;
  });
  return masks_->robot.clone();
}

FloorPlane FloorPlane::of(const UnifiedCamera& camera, double max_radius) {
  const double h = camera.parameters().floor_height;
  if (!(h > 0.0))
    throw DataError("calibration", "floor_height",
                    "missing: the floor metric, floor distances and bird's-eye views need the viewpoint's "
                    "height above the floor");
  FloorPlane f;
  f.height = h;
  f.max_radius = max_radius;
  return f;
}

bool floorPoint(const UnifiedCamera& camera, const FloorPlane& floor, const cv::Vec2d& u,
                cv::Vec3d& X, cv::Matx32d* dX_du) {
  cv::Vec3d s;
  cv::Matx32d ds_du;
  if (!camera.lift(u, s, dX_du ? &ds_du : nullptr)) return false;
  const cv::Vec3d& n = floor.normal;
  const double ns = n.dot(s);
  if (!(ns > 0.0)) return false;  // at or above the horizon
  const cv::Vec3d P = s * (floor.height / ns);
  // The radius about the foot of the viewpoint, h n.
  if (cv::norm(P - n * floor.height) > floor.max_radius) return false;
  X = P;
  if (dX_du) {
    // X = h s / (n.s):  dX/ds = h (I / (n.s) - s n^T / (n.s)^2)
    const cv::Matx33d dX_ds =
        (cv::Matx33d::eye() * (1.0 / ns) - s * n.t() * (1.0 / (ns * ns))) * floor.height;
    *dX_du = dX_ds * ds_du;
  }
  return true;
}

RobotFrame RobotFrame::of(const UnifiedCamera& camera, const FloorPlane& floor) {
  const cv::Vec3d n = floor.normal * (1.0 / cv::norm(floor.normal));
  const cv::Vec3d z = -n;
  // The image's up direction (-y of the sphere frame) laid onto the floor.
  cv::Vec3d up(0.0, -1.0, 0.0);
  up -= n * n.dot(up);
  if (cv::norm(up) < 1e-9) up = cv::Vec3d(-1.0, 0.0, 0.0) - n * n.dot(cv::Vec3d(-1.0, 0.0, 0.0));
  const cv::Vec3d x0 = up * (1.0 / cv::norm(up));
  const cv::Vec3d y0 = z.cross(x0);
  const double a = camera.parameters().forward_angle * CV_PI / 180.0;
  const cv::Vec3d x = x0 * std::cos(a) + y0 * std::sin(a), y = y0 * std::cos(a) - x0 * std::sin(a);
  RobotFrame f;
  f.robot_R_sphere = cv::Matx33d(x[0], x[1], x[2], y[0], y[1], y[2], z[0], z[1], z[2]);
  f.origin = n * floor.height;
  return f;
}

bool pixelToRobot(const UnifiedCamera& camera, const FloorPlane& floor, const cv::Vec2d& u, cv::Vec2d& xy) {
  cv::Vec3d X;
  if (!floorPoint(camera, floor, u, X)) return false;
  const cv::Vec3d r = RobotFrame::of(camera, floor).toRobot(X);
  xy = cv::Vec2d(r[0], r[1]);
  return true;
}

cv::Point2d robotPixel(const UnifiedCamera& camera, const FloorPlane& floor) {
  cv::Vec2d u;
  if (!camera.project(floor.normal, u)) return camera.principalPoint();
  return {u[0], u[1]};
}

bool robotToPixel(const UnifiedCamera& camera, const FloorPlane& floor, const cv::Vec2d& xy, cv::Vec2d& u) {
  const cv::Vec3d X = RobotFrame::of(camera, floor).toSphere(cv::Vec3d(xy[0], xy[1], 0.0));
  if (!(floor.normal.dot(X) > 0.0)) return false;
  return camera.project(X, u);
}

}  // namespace catageo
