// SPDX-License-Identifier: GPL-3.0-or-later
//
// How the mesher hands a triangulation to TriangleMesh with its adjacency,
// which the public constructors would search for again. Internal.
#pragma once

#include <catageo/mesh.hpp>

#include <vector>

namespace catageo::detail {

struct TriangleMeshAccess {
  /// The mesh of `triangles`, counter-clockwise, with neighbours[3 t + e]
  /// the triangle across edge e of t or -1 (a triangulation's own
  /// adjacency). A triangle that is not counter-clockwise in double
  /// arithmetic (a sliver on which CGAL's exact orientation and the rounded
  /// cross product disagree) would be flipped, which the neighbours do not
  /// follow: then the public constructor builds the mesh.
  static TriangleMesh fromTriangulation(std::vector<cv::Point2d> vertices, std::vector<cv::Vec3i> triangles,
                                        std::vector<int> neighbours);
};

}  // namespace catageo::detail
