// SPDX-License-Identifier: GPL-3.0-or-later
//
// Step 3b of the method: the Riemannian eikonal equation
//     sqrt(∇D^T G^{-1} ∇D) = 1,   D = 0 on the sources,
// solved by Kimmel–Sethian fast marching with a per-vertex metric, on a
// triangle mesh (FastMarching) or on the pixel lattice (GridFastMarching),
// and geodesics traced back along -G^{-1} ∇D.
//
//   // One-off
//   std::vector<double> D = catageo::fastMarchingDistance(mesh, metric, {source});
//   // Repeated solves on the same mesh and metric
//   catageo::FastMarching fm(mesh, metric);
//   fm.addSourcePoint(source);
//   catageo::FastMarchingSummary s = fm.solve();
//   std::vector<cv::Point2d> path = fm.backtrack(target);
//   // The pixel lattice: the metric sampled once per camera, solved per frame
//   const catageo::GridMetric Gs(catageo::MetricField::sphere(camera), camera.imageSize(),
//                                camera.domainMask());
//   catageo::GridFastMarching grid(Gs);
//   grid.addSourcePoint(source);
//   grid.solve();
//   cv::Mat D = grid.distance();   // CV_32F, NaN where not computed
#pragma once

#include <catageo/error.hpp>
#include <catageo/export.hpp>
#include <catageo/mesh.hpp>
#include <catageo/metric.hpp>

#include <opencv2/core.hpp>

#include <functional>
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
  TargetReached, ///< the target's triangle was accepted
  Callback       ///< FastMarchingOptions::stop_when said so
};

CATAGEO_EXPORT const char* toString(StopReason reason);

struct FastMarchingOptions {
  /// Stop once the front passes this distance: only D <= max_distance is
  /// computed, everything beyond stays +inf.
  double max_distance = std::numeric_limits<double>::infinity();
  /// Stop once the triangle containing this point and the one-ring of its
  /// vertices are accepted (on the lattice: the 4x4 pixels around it):
  /// enough to backtrack from it.
  std::optional<cv::Point2d> target;
  /// Called with each accepted distance, in increasing order; returning
  /// true stops the march there (StopReason::Callback). For fronts that
  /// decide online where to stop, such as free space's threshold.
  std::function<bool(double)> stop_when;
  /// > 0: the lattice solver (GridFastMarching) orders its front with an
  /// untidy queue of buckets this wide instead of a heap (Yatziv,
  /// Bartesaghi and Sapiro, "O(N) implementation of the fast marching
  /// algorithm", 2006): first in, first out within a bucket, O(1) per
  /// pixel, each distance off by up to about twice the width. Used with a
  /// finite max_distance of at most 2^20 widths and no stop_when (whose
  /// distances must come in order); otherwise, and by the mesh solver, the
  /// exact order of a heap. 0 = the exact order.
  double bucket_width = 0.0;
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
struct GridMetricData;
struct GridFastMarchingData;
struct GridFastMarchingAccess;  // the free-space fronts' way in (src/grid_access.hpp)
}

/// Kimmel–Sethian fast marching on a fixed mesh and metric. Construction
/// samples the metric at the vertices and splits the angles that are obtuse
/// in the metric by unfolding neighbouring triangles into virtual acute
/// triangles; solves then only march. One object per thread; a copy shares
/// the set-up (read-only) and has its own sources and solution, so copies
/// of one solver run concurrently.
class CATAGEO_EXPORT FastMarching {
 public:
  FastMarching(const TriangleMesh& mesh, const MetricField& metric);
  ~FastMarching();
  /// Shares the set-up and the speed; copies the sources, not the solution.
  FastMarching(const FastMarching& other);
  FastMarching& operator=(const FastMarching& other);
  FastMarching(FastMarching&&) noexcept;
  FastMarching& operator=(FastMarching&&) noexcept;

  const TriangleMesh& mesh() const;
  const FastMarchingSetup& setup() const;

  /// A speed W per vertex (> 0 where used): the next solves march in
  /// G / W^2, the cost of a step divided by the speed (Fast Marching
  /// Square). Unfolding keeps the set-up's, made in G. Empty = 1.
  void setVertexSpeed(const std::vector<double>& speed);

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

/// A metric sampled at the pixel centres of an image, with what fast
/// marching on the lattice derives from it alone (which stencil triangles
/// are obtuse in the metric and how they split). Sample the camera metrics
/// once per camera: immutable, cheap to copy, safe to share between threads.
class CATAGEO_EXPORT GridMetric {
 public:
  GridMetric();
  /// G at every pixel centre of `size` where `domain` (optional CV_8U, the
  /// size of the image) is non-zero and G is defined, finite and positive
  /// definite. The field is kept for the exact lengths of point sources.
  GridMetric(const MetricField& metric, cv::Size size, cv::InputArray domain = cv::noArray());
  /// From samples (g11, g12, g22) per pixel, CV_32FC3 or CV_64FC3 (NaN or
  /// not positive definite = outside), optionally restricted to `domain`.
  static GridMetric fromSamples(cv::InputArray tensors, cv::InputArray domain = cv::noArray());

  bool empty() const noexcept;
  cv::Size size() const noexcept;
  /// Pixels where the metric is defined.
  size_t definedPixels() const noexcept;
  /// CV_8U, 255 where the metric is defined.
  cv::Mat domain() const;
  /// The samples as CV_32FC3 (g11, g12, g22), NaN outside.
  cv::Mat samples() const;
  /// Stencil triangles obtuse in the metric, and of them those split into
  /// acute ones (Kimmel–Sethian unfolding on the lattice).
  size_t obtuseTriangles() const noexcept;
  size_t unsplitTriangles() const noexcept;
  size_t memoryBytes() const noexcept;

 private:
  friend class GridFastMarching;
  friend struct detail::GridFastMarchingAccess;
  explicit GridMetric(std::shared_ptr<detail::GridMetricData> d);
  std::shared_ptr<detail::GridMetricData> d_;  // shared, never changed once shared
};

/// Kimmel–Sethian fast marching on the pixel lattice: the same scheme as
/// FastMarching on gridMesh() (a vertex per pixel centre, the eight
/// 45-degree triangles around each as its stencil), without a mesh:
/// neighbours by index arithmetic, float32 arrays, no allocation per solve.
/// A triangle obtuse in the metric is split through the lattice point
/// between its two edges (recursively, Stern–Brocot), so the update stays
/// causal at any anisotropy. Each vertex is updated with its own metric.
///
/// Construction costs O(pixels) memory (about 13 bytes a pixel) and
/// nothing else; one object per thread, any number on one GridMetric.
class CATAGEO_EXPORT GridFastMarching {
 public:
  explicit GridFastMarching(const GridMetric& metric);
  ~GridFastMarching();
  GridFastMarching(GridFastMarching&&) noexcept;
  GridFastMarching& operator=(GridFastMarching&&) noexcept;

  const GridMetric& metric() const;
  cv::Size size() const;
  /// Marches in another metric from now on (buffers are reused when the
  /// size is the same). Removes the sources.
  void setMetric(const GridMetric& metric);
  /// Marches in GridMetric::fromSamples(tensors, domain) from now on,
  /// rewriting the current metric's buffers in place when this solver is
  /// its only user: a new metric per frame without allocating.
  void setMetricSamples(cv::InputArray tensors, cv::InputArray domain = cv::noArray());
  /// A speed W per pixel (CV_32F or CV_64F, > 0 where used): the next
  /// solves march in G / W^2, the cost of a step divided by the speed.
  /// Empty = 1 everywhere.
  void setSpeed(cv::InputArray speed);
  /// Restricts the next solves to region != 0 (CV_8U), within the metric's
  /// domain. Empty = the whole domain.
  void setRegion(cv::InputArray region);
  /// A ceiling per pixel (CV_32F): a pixel whose distance would exceed its
  /// ceiling is left unreached, and the front does not pass through it.
  /// NaN or +inf: no ceiling there; empty = none. For a front that matters
  /// only where it comes before another one (free space's non-floor front
  /// stops where the floor front came clearly first). Sources keep their
  /// distances. Kept until set again.
  void setCeiling(cv::InputArray ceiling);

  /// Removes all sources and the last solution.
  void clearSources();
  /// Pixel p starts at distance d0 >= 0.
  void addSourcePixel(const cv::Point& p, double d0 = 0.0);
  /// A point source: the pixels of a metric ball around p spanning `radius`
  /// px across its narrowest direction start at the metric length of the
  /// straight segment from p (exact local distances). Throws
  /// InvalidArgument where the metric is undefined at p.
  void addSourcePoint(const cv::Point2d& p, double radius = FastMarching::kDefaultSourceRadius);
  /// Every non-zero pixel of `mask` (CV_8U, the image's size) starts at 0.
  void addSourceMask(cv::InputArray mask);
  /// Every pixel of the marching domain (metric domain ∩ region) with an
  /// 8-neighbour outside it starts at 0: the distance from its boundary.
  void addBoundarySources();

  /// Marches from the sources. Throws InvalidArgument without sources.
  FastMarchingSummary solve(const FastMarchingOptions& options = {});

  /// The distance per pixel after solve() (CV_32F, NaN where not
  /// computed): a view of the solver's buffer, valid until the next solve
  /// or metric change; clone() it to keep it.
  cv::Mat distance() const;
  /// Bilinear interpolation at p; NaN where a weighted pixel is not computed.
  double distanceAt(const cv::Point2d& p) const;
  /// The geodesic from p to the nearest source, along -G^{-1} ∇D (central
  /// differences, bilinear between pixels) with Heun's method. Throws
  /// GeodesicError when it cannot get there.
  std::vector<cv::Point2d> backtrack(const cv::Point2d& p, const BacktrackOptions& options = {}) const;

  /// Memory held by this solver (not counting the shared metric) [bytes].
  size_t memoryBytes() const noexcept;

 private:
  friend struct detail::GridFastMarchingAccess;
  std::unique_ptr<detail::GridFastMarchingData> d_;
};

/// One-off solve from point sources; summary (optional) says how it went.
CATAGEO_EXPORT std::vector<double> fastMarchingDistance(const TriangleMesh& mesh,
                                                        const MetricField& metric,
                                                        const std::vector<cv::Point2d>& sources,
                                                        const FastMarchingOptions& options = {},
                                                        FastMarchingSummary* summary = nullptr);

}  // namespace catageo
