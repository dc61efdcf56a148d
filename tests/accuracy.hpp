// SPDX-License-Identifier: GPL-3.0-or-later
//
// Error of fast-marching distances against exact ones, shared by the
// accuracy tests and the benchmark tables.
#pragma once

#include <catageo/eikonal.hpp>
#include <catageo/metric.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

namespace catageo::accuracy {

struct ErrorStats {
  double mean_relative = 0.0;
  double max_relative = 0.0;
  size_t compared = 0;
  size_t unreached = 0;
};

/// Relative error of per-vertex distances against exact(vertex) over every
/// `stride`-th vertex farther than `exclusion` px from every source point
/// and where `include` holds.
inline ErrorStats compare(const TriangleMesh& mesh, const std::vector<double>& D,
                          const std::function<double(const cv::Point2d&)>& exact,
                          const std::vector<cv::Point2d>& sources, double exclusion,
                          const std::function<bool(const cv::Point2d&)>& include = nullptr,
                          size_t stride = 1) {
  ErrorStats s;
  double sum = 0.0;
  const auto& X = mesh.vertices();
  for (size_t v = 0; v < X.size(); v += stride) {
    bool near = false;
    for (const auto& p : sources) near = near || std::hypot(X[v].x - p.x, X[v].y - p.y) <= exclusion;
    if (near || (include && !include(X[v]))) continue;
    const double e = exact(X[v]);
    if (!std::isfinite(e) || e <= 0.0) continue;
    if (!std::isfinite(D[v])) {
      ++s.unreached;
      continue;
    }
    const double r = std::abs(D[v] - e) / e;
    sum += r;
    s.max_relative = std::max(s.max_relative, r);
    ++s.compared;
  }
  s.mean_relative = s.compared ? sum / s.compared : 0.0;
  return s;
}

/// The same for a distance raster (CV_32F, one value per pixel centre, NaN
/// where not computed), over every `stride`-th pixel of `domain` (CV_8U).
inline ErrorStats compareRaster(const cv::Mat& D, const cv::Mat& domain,
                                const std::function<double(const cv::Point2d&)>& exact,
                                const std::vector<cv::Point2d>& sources, double exclusion,
                                const std::function<bool(const cv::Point2d&)>& include = nullptr,
                                size_t stride = 1) {
  ErrorStats s;
  double sum = 0.0;
  size_t k = 0;
  for (int y = 0; y < D.rows; ++y)
    for (int x = 0; x < D.cols; ++x) {
      if (!domain.empty() && !domain.at<uint8_t>(y, x)) continue;
      if (k++ % stride) continue;
      const cv::Point2d u(x, y);
      bool near = false;
      for (const auto& p : sources) near = near || std::hypot(u.x - p.x, u.y - p.y) <= exclusion;
      if (near || (include && !include(u))) continue;
      const double e = exact(u);
      if (!std::isfinite(e) || e <= 0.0) continue;
      const double d = D.at<float>(y, x);
      if (!std::isfinite(d)) {
        ++s.unreached;
        continue;
      }
      const double r = std::abs(d - e) / e;
      sum += r;
      s.max_relative = std::max(s.max_relative, r);
      ++s.compared;
    }
  s.mean_relative = s.compared ? sum / s.compared : 0.0;
  return s;
}

/// True when the great-circle arc between the rays of two pixels is seen
/// inside the camera's mirror all along: the sphere geodesic between them is
/// then the arc, and its length the exact distance.
inline bool greatCircleInside(const UnifiedCamera& cam, const cv::Point2d& u1, const cv::Point2d& u2) {
  cv::Vec3d a, b;
  if (!cam.lift({u1.x, u1.y}, a) || !cam.lift({u2.x, u2.y}, b)) return false;
  const double omega = std::atan2(cv::norm(a.cross(b)), a.dot(b));
  if (omega < 1e-9) return true;
  const int n = std::max(2, static_cast<int>(omega * 150));
  for (int i = 1; i < n; ++i) {
    const double t = static_cast<double>(i) / n;
    const cv::Vec3d x = (std::sin((1 - t) * omega) * a + std::sin(t * omega) * b) / std::sin(omega);
    cv::Vec2d u;
    if (!cam.project(x, u) || !cam.inMirror({u[0], u[1]})) return false;
  }
  return true;
}

/// True when the straight floor segment between the floor points of two
/// pixels is seen inside the mirror all along (and within floor.max_radius).
inline bool floorSegmentInside(const UnifiedCamera& cam, const FloorPlane& floor, const cv::Point2d& u1,
                               const cv::Point2d& u2) {
  cv::Vec3d A, B;
  if (!floorPoint(cam, floor, {u1.x, u1.y}, A) || !floorPoint(cam, floor, {u2.x, u2.y}, B)) return false;
  const int n = std::max(2, static_cast<int>(cv::norm(B - A) / 0.005));
  for (int i = 1; i < n; ++i) {
    const cv::Vec3d X = A + (B - A) * (static_cast<double>(i) / n);
    cv::Vec2d u;
    cv::Vec3d back;
    if (!cam.project(X, u) || !cam.inMirror({u[0], u[1]}) || !floorPoint(cam, floor, u, back)) return false;
  }
  return true;
}

/// The largest distance [px] of a path's points from the image of the exact
/// great-circle arc between the rays of two pixels (sampled densely), and
/// the arc's angle [rad].
inline double greatCircleDeviation(const UnifiedCamera& cam, const cv::Point2d& u1, const cv::Point2d& u2,
                                   const std::vector<cv::Point2d>& path, double* angle = nullptr) {
  cv::Vec3d a, b;
  cam.lift({u1.x, u1.y}, a);
  cam.lift({u2.x, u2.y}, b);
  const double omega = std::acos(std::clamp(a.dot(b), -1.0, 1.0));
  if (angle) *angle = omega;
  std::vector<cv::Point2d> arc;
  for (int i = 0; i <= 4000; ++i) {
    const double t = i / 4000.0;
    cv::Vec2d u;
    cam.project((std::sin((1 - t) * omega) * a + std::sin(t * omega) * b) / std::sin(omega), u);
    arc.emplace_back(u[0], u[1]);
  }
  double worst = 0.0;
  for (const cv::Point2d& q : path) {
    double best = INFINITY;
    for (const cv::Point2d& r : arc) best = std::min(best, std::hypot(q.x - r.x, q.y - r.y));
    worst = std::max(worst, best);
  }
  return worst;
}

}  // namespace catageo::accuracy
