// SPDX-License-Identifier: GPL-3.0-or-later
//
// Step 3a of the method: triangle meshes of image regions, in pixel
// coordinates. A CGAL constrained Delaunay triangulation of a free-space mask
// (its boundary and holes as constraints, refined by CGAL's Delaunay mesher),
// of the mirror annulus, or the regular pixel grid split into triangles.
// No CGAL type appears here: meshes are plain vertex and triangle arrays.
#pragma once

#include <catageo/camera.hpp>
#include <catageo/export.hpp>
#include <catageo/metric.hpp>

#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace catageo {

namespace detail {
struct TriangleMeshAccess;  // the mesher's way in (src/mesh.cpp)
}

/// Where a point falls in a mesh: a triangle and barycentric weights.
struct MeshLocation {
  int triangle = -1;                ///< -1 outside the mesh
  cv::Vec3d weights{0.0, 0.0, 0.0};  ///< barycentric, sum 1
  bool inside() const noexcept { return triangle >= 0; }
};

/// A planar triangle mesh: vertices in pixels, triangles counter-clockwise
/// in the image's (x right, y down) coordinates, i.e. positive signed area.
/// Immutable once built; topology (neighbours, boundary, point location) is
/// derived at construction.
class CATAGEO_EXPORT TriangleMesh {
 public:
  TriangleMesh() = default;
  /// Throws InvalidArgument on out-of-range indices, degenerate triangles or
  /// an edge shared by more than two triangles. Triangles are reoriented to
  /// positive area.
  TriangleMesh(std::vector<cv::Point2d> vertices, std::vector<cv::Vec3i> triangles);
  /// The same, with extra stencil triangles: triangles over the mesh's
  /// vertices that lie inside it but are not faces (the pixel grid's other
  /// diagonals). Fast marching uses them as additional updates, which makes
  /// its stencil the 8-neighbourhood on the grid.
  TriangleMesh(std::vector<cv::Point2d> vertices, std::vector<cv::Vec3i> triangles,
               std::vector<cv::Vec3i> stencil_triangles);

  const std::vector<cv::Point2d>& vertices() const noexcept { return vertices_; }
  const std::vector<cv::Vec3i>& triangles() const noexcept { return triangles_; }
  const std::vector<cv::Vec3i>& stencilTriangles() const noexcept { return stencil_; }
  size_t vertexCount() const noexcept { return vertices_.size(); }
  size_t triangleCount() const noexcept { return triangles_.size(); }
  bool empty() const noexcept { return triangles_.empty(); }

  /// The triangle across edge e (0: v0v1, 1: v1v2, 2: v2v0) of triangle t, or -1.
  int neighbour(int t, int e) const { return neighbours_[3 * t + e]; }
  /// Triangles incident to vertex v.
  const int* incidentBegin(int v) const { return incident_.data() + incident_offset_[v]; }
  const int* incidentEnd(int v) const { return incident_.data() + incident_offset_[v + 1]; }
  /// True for vertices on the mesh boundary (an edge with one triangle).
  bool isBoundaryVertex(int v) const { return boundary_[v] != 0; }
  /// Vertices on the boundary.
  std::vector<int> boundaryVertices() const;

  /// The triangle containing p, with barycentric weights (ties resolved to
  /// one triangle; points within 1e-9 px of the mesh count as inside).
  MeshLocation locate(const cv::Point2d& p) const;
  /// Linear interpolation of a per-vertex field at p; NaN outside the mesh
  /// or where a weighted vertex value is not finite.
  double interpolate(const std::vector<double>& values, const cv::Point2d& p) const;
  /// Barycentric rasterisation of a per-vertex field to a CV_32F image,
  /// evaluated at pixel centres; NaN outside the mesh.
  cv::Mat rasterize(const std::vector<double>& values, cv::Size size) const;

  /// Signed area of triangle t [px^2] (positive).
  double area(int t) const;

 private:
  friend struct detail::TriangleMeshAccess;
  void buildTopology();
  void buildLocator();

  std::vector<cv::Point2d> vertices_;
  std::vector<cv::Vec3i> triangles_;
  std::vector<cv::Vec3i> stencil_;
  std::vector<int> neighbours_;        // 3 per triangle
  std::vector<int> incident_offset_;   // CSR: vertex -> triangles
  std::vector<int> incident_;
  std::vector<uint8_t> boundary_;
  // Point location: a uniform grid of buckets listing overlapping triangles.
  cv::Point2d grid_origin_;
  double grid_cell_ = 1.0;
  int grid_cols_ = 0, grid_rows_ = 0;
  std::vector<int> bucket_offset_, bucket_;
};

/// The largest mesh the meshers build, in vertices: 2^24 (about 16.8
/// million; fast marching needs a few hundred bytes per vertex), or the
/// value of the environment variable CATAGEO_MAX_MESH_VERTICES (at most
/// 2^31 - 1: vertex indices are ints).
CATAGEO_EXPORT long long maxMeshVertices();

/// Options of the constrained Delaunay mesher.
struct CdtOptions {
  double simplify_tolerance = 1.0;  ///< boundary simplification [px], <= 1; none where it would make boundaries cross
  double max_edge = 8.0;            ///< CGAL size criterion: longest edge [px]; 0 = none
  double shape_bound = 0.125;       ///< CGAL shape bound B = 1/(4 sin^2 a): 0.125 = 20.7 deg
  double min_region_area = 4.0;     ///< drop components and holes smaller than this [px^2]
  /// Optional: the size follows the metric, edges at most max_edge in the
  /// metric's units measured at their midpoint (scaled by metric_scale).
  const MetricField* size_metric = nullptr;
  double metric_scale = 1.0;
  /// The most vertices the mesh may have; 0 = maxMeshVertices(). Refused
  /// before refinement when the area and max_edge imply more, and during
  /// refinement when it reaches the limit.
  long long max_vertices = 0;
  /// Insert vertices on a triangular lattice of spacing just under max_edge
  /// inside the region before refining (each moved by at most a thousandth
  /// of an edge, the same way every time): nearly the same mesh, built
  /// several times faster.
  bool lattice_seeds = false;
};

/// The triangle mesh of a binary mask (8-bit, non-zero = inside): outer
/// boundaries and holes traced, simplified within simplify_tolerance, used as
/// constraints of a CGAL constrained Delaunay triangulation, refined by
/// CGAL's Delaunay mesher; only faces inside the region are kept. Throws
/// DataError when the mask has no region large enough, or when the mesh
/// would exceed the vertex limit (the message says how to raise it).
CATAGEO_EXPORT TriangleMesh meshFromMask(cv::InputArray mask, const CdtOptions& options = {});

/// The mesh of the mirror annulus of a camera (rim and blind-spot circles).
CATAGEO_EXPORT TriangleMesh meshAnnulus(const UnifiedCamera& camera, const CdtOptions& options = {});

/// The regular pixel grid: a vertex at every pixel centre where the mask is
/// non-zero (every pixel when the mask is empty), each 2x2 block of inside
/// vertices split into two triangles along alternating diagonals; the
/// triangles of the other diagonals are its stencil triangles. Throws
/// DataError, before allocating, beyond maxMeshVertices() vertices.
CATAGEO_EXPORT TriangleMesh gridMesh(cv::Size size, cv::InputArray mask = cv::noArray());

/// Mesh quality figures.
struct CATAGEO_EXPORT MeshStatistics {
  size_t vertices = 0;
  size_t triangles = 0;
  double min_angle_deg = 0.0;  ///< smallest Euclidean angle
  double max_angle_deg = 0.0;  ///< largest Euclidean angle
  double obtuse_share = 0.0;   ///< share of triangles with an angle > 90 deg in the metric
  std::string briefReport() const;
};

/// Statistics of a mesh; obtuse_share is measured in `metric` (the
/// Euclidean one by default), at each triangle's centroid.
CATAGEO_EXPORT MeshStatistics meshStatistics(const TriangleMesh& mesh,
                                             const MetricField& metric = MetricField::euclidean());

}  // namespace catageo
