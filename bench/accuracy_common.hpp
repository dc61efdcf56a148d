// SPDX-License-Identifier: GPL-3.0-or-later
//
// Error of fast-marching distances against exact ones, shared by the
// accuracy tests and the benchmark tables.
#pragma once

#include <catageo/eikonal.hpp>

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

/// Relative error of per-vertex distances against exact(vertex) over the
/// vertices farther than `exclusion` px from every source point and where
/// `include` holds.
inline ErrorStats compare(const TriangleMesh& mesh, const std::vector<double>& D,
                          const std::function<double(const cv::Point2d&)>& exact,
                          const std::vector<cv::Point2d>& sources, double exclusion,
                          const std::function<bool(const cv::Point2d&)>& include = nullptr) {
  ErrorStats s;
  double sum = 0.0;
  const auto& X = mesh.vertices();
  for (size_t v = 0; v < X.size(); ++v) {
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

}  // namespace catageo::accuracy
