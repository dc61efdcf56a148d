// SPDX-License-Identifier: GPL-3.0-or-later
//
// Step 3b of the method: the Riemannian eikonal equation
//     sqrt(∇D^T G^{-1} ∇D) = 1,   D = 0 on the sources,
// solved on a triangle mesh by Kimmel–Sethian fast marching with a
// per-vertex metric, and geodesics traced back along -G^{-1} ∇D.
//
//   // One-off
//   std::vector<double> D = catageo::fastMarchingDistance(mesh, metric, {source});
//   // Repeated solves on the same mesh and metric
//   catageo::FastMarching fm(mesh, metric);
//   fm.addSourcePoint(source);
//   catageo::FastMarchingSummary s = fm.solve();
//   std::vector<cv::Point2d> path = fm.backtrack(target);
#pragma once

#include <catageo/error.hpp>
#include <catageo/export.hpp>
#include <catageo/mesh.hpp>
#include <catageo/metric.hpp>

#include <opencv2/core.hpp>

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace catageo {

/// Why a solve stopped.
enum class StopReason {
  Exhausted,     ///< every vertex reachable from the sources was accepted
  MaxDistance,   ///< the front passed FastMarchingOptions::max_distance
  TargetReached  ///< the target's triangle was accepted
};

CATAGEO_EXPORT const char* toString(StopReason reason);

struct FastMarchingOptions {
  /// Stop once the front passes this distance: only D <= max_distance is
  /// computed, everything beyond stays +inf.
  double max_distance = std::numeric_limits<double>::infinity();
  /// Stop once the triangle containing this point is accepted.
  std::optional<cv::Point2d> target;
};

/// What a solve did (Ceres-style report).
struct CATAGEO_EXPORT FastMarchingSummary {
  size_t vertices = 0;    ///< vertices of the mesh
  size_t accepted = 0;    ///< vertices with a final distance
  size_t unreached = 0;   ///< vertices left at +inf (outside the metric, cut off, or stopped)
  size_t sources = 0;     ///< vertices initialised by the sources
  double seconds = 0.0;   ///< wall time of the marching itself
  StopReason reason = StopReason::Exhausted;
  std::string briefReport() const;
};

/// How the solver was set up on its mesh and metric.
struct FastMarchingSetup {
  size_t virtual_triangles = 0;  ///< triangle updates, after splitting
  size_t obtuse_angles = 0;      ///< angles obtuse in the metric
  size_t unfolded = 0;           ///< obtuse angles split by unfolding
  size_t unsplit = 0;            ///< obtuse angles left to edge updates (none found)
  size_t redundant = 0;          ///< updates dropped: split by two finer triangles
  size_t invalid_vertices = 0;   ///< vertices where the metric is undefined
  double seconds = 0.0;
};

/// Backtracking: a geodesic traced from a point to the sources.
struct BacktrackOptions {
  double step = 0.25;        ///< integration step [px]
  size_t max_steps = 200000; ///< hard limit; exceeding it is an error
};

/// Thrown when backtracking cannot reach a source (starts outside the mesh
/// or in an unreached part, leaves the mesh, or stops descending).
class CATAGEO_EXPORT GeodesicError : public Error {
 public:
  explicit GeodesicError(const std::string& what);
};

namespace detail {
struct FastMarchingData;
}

/// Kimmel–Sethian fast marching on a fixed mesh and metric. Construction
/// samples the metric at the vertices and splits the angles that are obtuse
/// in the metric by unfolding neighbouring triangles into virtual acute
/// triangles; solves then only march. One object per thread; different
/// objects may run concurrently.
class CATAGEO_EXPORT FastMarching {
 public:
  FastMarching(const TriangleMesh& mesh, const MetricField& metric);
  ~FastMarching();
  FastMarching(FastMarching&&) noexcept;
  FastMarching& operator=(FastMarching&&) noexcept;

  const TriangleMesh& mesh() const;
  const FastMarchingSetup& setup() const;

  /// Removes all sources and the last solution.
  void clearSources();
  /// Vertex v starts at distance d0 >= 0.
  void addSourceVertex(int v, double d0 = 0.0);
  /// A point source. The vertices of its triangle, their one-ring and the
  /// vertices of a metric ball around p that spans `radius` px across its
  /// narrowest direction (at most 4 radius px long) start at the metric
  /// length of the straight segment from p: the exact local distance.
  /// Throws InvalidArgument outside the mesh.
  void addSourcePoint(const cv::Point2d& p, double radius = kDefaultSourceRadius);
  /// The default initialisation radius of point sources [px].
  static constexpr double kDefaultSourceRadius = 5.0;
  /// A polyline source (N x 2 points), sampled every half pixel.
  void addSourcePolyline(cv::InputArray polyline);
  /// Every boundary vertex of the mesh starts at 0: the distance transform
  /// from the region's boundary.
  void addBoundarySources();

  /// Marches from the sources. Throws InvalidArgument without sources.
  FastMarchingSummary solve(const FastMarchingOptions& options = {});

  /// Distance per vertex after solve(); +inf where unreached.
  const std::vector<double>& distances() const;
  /// The distance interpolated at p; NaN outside the mesh or unreached.
  double distanceAt(const cv::Point2d& p) const;
  /// The distance rasterised to an image (CV_32F, NaN where not computed).
  cv::Mat raster(cv::Size size) const;
  /// The geodesic from p to the nearest source, following -G^{-1} ∇D with
  /// Heun's method on the interpolated field. First point p, last point on
  /// a source. Throws GeodesicError when it cannot get there.
  std::vector<cv::Point2d> backtrack(const cv::Point2d& p,
                                     const BacktrackOptions& options = {}) const;

 private:
  std::unique_ptr<detail::FastMarchingData> d_;
};

/// One-off solve from point sources; summary (optional) says how it went.
CATAGEO_EXPORT std::vector<double> fastMarchingDistance(const TriangleMesh& mesh,
                                                        const MetricField& metric,
                                                        const std::vector<cv::Point2d>& sources,
                                                        const FastMarchingOptions& options = {},
                                                        FastMarchingSummary* summary = nullptr);

}  // namespace catageo
