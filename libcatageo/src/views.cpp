// SPDX-License-Identifier: GPL-3.0-or-later
#include <catageo/error.hpp>
#include <catageo/views.hpp>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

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

std::vector<cv::Point2d> pathToPanorama(const std::vector<cv::Point2d>& pixels, const UnifiedCamera& camera,
                                        cv::Size size) {
  double top, bottom;
  panoramaRange(camera, top, bottom);
  std::vector<cv::Point2d> out;
  for (const cv::Point2d& p : pixels) {
    cv::Vec3d s;
    if (!camera.lift({p.x, p.y}, s)) continue;
    double phi = std::atan2(s[1], s[0]);
    if (phi < 0) phi += 2.0 * CV_PI;
    const double beta = std::asin(std::clamp(s[2], -1.0, 1.0));
    out.emplace_back(phi / (2.0 * CV_PI) * size.width, (beta - top) / (bottom - top) * (size.height - 1));
  }
  return out;
}

}  // namespace catageo
