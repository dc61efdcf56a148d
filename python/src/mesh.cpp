// SPDX-License-Identifier: GPL-3.0-or-later
//
// catageo/mesh.hpp: triangle meshes of image regions.
#include "bindings.hpp"
#include "ndarray.hpp"
#include "options.hpp"

#include <catageo/error.hpp>
#include <catageo/mesh.hpp>

#include <pybind11/stl.h>

#include <sstream>

namespace catageo::python {

namespace {

std::vector<cv::Vec3i> trianglesArg(py::handle obj, const char* name) {
  auto a = py::array_t<int, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a || a.ndim() != 2 || a.shape(1) != 3)
    throw InvalidArgument(std::string(name) + ": expected vertex indices of shape (M, 3)" +
                          (a ? ", got shape " + shapeOfArray(a) : std::string()));
  std::vector<cv::Vec3i> out(static_cast<size_t>(a.shape(0)));
  std::copy(a.data(), a.data() + a.size(), reinterpret_cast<int*>(out.data()));
  return out;
}

py::array trianglesView(const std::vector<cv::Vec3i>& t, py::handle base) {
  return readOnlyView<int>(t.empty() ? nullptr : &t[0][0], {static_cast<py::ssize_t>(t.size()), 3}, base);
}

int checkIndex(long long i, size_t n, const char* what) {
  if (i < 0 || static_cast<size_t>(i) >= n)
    throw py::index_error(std::string(what) + " " + std::to_string(i) + " out of range [0, " + std::to_string(n) + ")");
  return static_cast<int>(i);
}

CdtOptionsPy cdtFrom(const py::object& options, const py::kwargs& kwargs, const char* function) {
  return optionsFrom<CdtOptionsPy>(options, kwargs, function);
}

}  // namespace

void bindMesh(py::module_& m) {
  py::class_<MeshLocation>(m, "MeshLocation", "Where a point falls in a mesh: a triangle and barycentric weights.")
      .def_readonly("triangle", &MeshLocation::triangle, "triangle index; -1 outside the mesh")
      .def_readonly("weights", &MeshLocation::weights, "barycentric weights, sum 1")
      .def_property_readonly("inside", &MeshLocation::inside, "In the mesh.")
      .def("__repr__", [](const MeshLocation& l) {
        std::ostringstream s;
        s << "MeshLocation(triangle=" << l.triangle << ", weights=(" << l.weights[0] << ", " << l.weights[1]
          << ", " << l.weights[2] << "))";
        return s.str();
      });

  py::class_<TriangleMesh>(m, "TriangleMesh",
                           "A planar triangle mesh in pixels: triangles counter-clockwise in the image's (x right,\n"
                           "y down) coordinates. Immutable; topology and point location are derived at construction.\n"
                           "vertices, triangles and stencil_triangles are read-only views of the mesh's memory.")
      .def(py::init([](ArrayLike vertices, ArrayLike triangles, ArrayLike stencil) {
             std::vector<cv::Point2d> v = points2d(vertices, "vertices");
             std::vector<cv::Vec3i> t = trianglesArg(triangles, "triangles");
             if (stencil.is_none()) return TriangleMesh(std::move(v), std::move(t));
             return TriangleMesh(std::move(v), std::move(t), trianglesArg(stencil, "stencil_triangles"));
           }),
           py::arg("vertices"), py::arg("triangles"), py::arg("stencil_triangles") = py::none(),
           "From N x 2 vertices and M x 3 vertex indices (reoriented to positive area), and optional\n"
           "stencil triangles: extra fast-marching updates over the mesh's vertices inside it. Raises\n"
           "InvalidArgument on bad indices, degenerate triangles or an edge in more than two triangles.")
      .def_property_readonly(
          "vertices",
          [](py::object self) {
            const auto& v = self.cast<const TriangleMesh&>().vertices();
            return readOnlyView<double>(v.empty() ? nullptr : &v[0].x, {static_cast<py::ssize_t>(v.size()), 2}, self);
          },
          "N x 2 float64 vertex positions [px] (a read-only view).")
      .def_property_readonly(
          "triangles", [](py::object self) { return trianglesView(self.cast<const TriangleMesh&>().triangles(), self); },
          "M x 3 int32 vertex indices (a read-only view).")
      .def_property_readonly(
          "stencil_triangles",
          [](py::object self) { return trianglesView(self.cast<const TriangleMesh&>().stencilTriangles(), self); },
          "K x 3 int32 stencil triangles (a read-only view).")
      .def_property_readonly("vertex_count", &TriangleMesh::vertexCount, "Number of vertices.")
      .def_property_readonly("triangle_count", &TriangleMesh::triangleCount, "Number of triangles.")
      .def_property_readonly("empty", &TriangleMesh::empty, "No triangle.")
      .def(
          "neighbour",
          [](const TriangleMesh& mesh, long long t, long long e) {
            return mesh.neighbour(checkIndex(t, mesh.triangleCount(), "triangle"), checkIndex(e, 3, "edge"));
          },
          py::arg("t"), py::arg("e"), "The triangle across edge e (0: v0v1, 1: v1v2, 2: v2v0) of triangle t, or -1.")
      .def(
          "incident",
          [](const TriangleMesh& mesh, long long v) {
            const int i = checkIndex(v, mesh.vertexCount(), "vertex");
            return std::vector<int>(mesh.incidentBegin(i), mesh.incidentEnd(i));
          },
          py::arg("v"), "The triangles incident to vertex v (a list).")
      .def(
          "is_boundary_vertex",
          [](const TriangleMesh& mesh, long long v) {
            return mesh.isBoundaryVertex(checkIndex(v, mesh.vertexCount(), "vertex"));
          },
          py::arg("v"), "Vertex v is on the mesh boundary (an edge with one triangle).")
      .def(
          "boundary_vertices",
          [](const TriangleMesh& mesh) {
            std::vector<int> b = mesh.boundaryVertices();
            const auto n = static_cast<py::ssize_t>(b.size());
            return arrayFromVector<int>(std::move(b), {n});
          },
          "The vertices on the boundary (int32 array).")
      .def("locate", &TriangleMesh::locate, py::arg("p"),
           "The triangle containing p = (x, y), with barycentric weights (points within 1e-9 px of\n"
           "the mesh count as inside).")
      .def(
          "interpolate",
          [](const TriangleMesh& mesh, ArrayLike values, ArrayLike p) {
            const std::vector<double> v = vertexValues(values, "values", mesh.vertexCount());
            return mapPixels<double>(p, "p", [&](const cv::Point2d& q) { return mesh.interpolate(v, q); });
          },
          py::arg("values"), py::arg("p"),
          "Linear interpolation of a per-vertex field at points (one (x, y) or N x 2); NaN outside\n"
          "the mesh or where a weighted vertex value is not finite.")
      .def(
          "rasterize",
          [](const TriangleMesh& mesh, ArrayLike values, cv::Size size) {
            const std::vector<double> v = vertexValues(values, "values", mesh.vertexCount());
            return arrayFromMat(released([&] { return mesh.rasterize(v, size); }));
          },
          py::arg("values"), py::arg("size"),
          "Barycentric rasterisation of a per-vertex field to an H x W float32 image of size\n"
          "(width, height), at pixel centres; NaN outside the mesh.")
      .def(
          "area",
          [](const TriangleMesh& mesh, long long t) { return mesh.area(checkIndex(t, mesh.triangleCount(), "triangle")); },
          py::arg("t"), "Area of triangle t [px^2].")
      .def("__repr__", [](const TriangleMesh& mesh) {
        return "TriangleMesh(" + std::to_string(mesh.vertexCount()) + " vertices, " +
               std::to_string(mesh.triangleCount()) + " triangles)";
      });

  m.def("max_mesh_vertices", &maxMeshVertices,
        "The largest mesh the meshers build, in vertices: 2^24, or CATAGEO_MAX_MESH_VERTICES.");

  py::class_<CdtOptionsPy>(m, "CdtOptions", "Options of the constrained Delaunay mesher (keywords: the fields).")
      .def(py::init([](const py::kwargs& kwargs) {
             py::object o = py::cast(CdtOptionsPy{});
             applyKeywords(o, kwargs, "CdtOptions");
             return o.cast<CdtOptionsPy>();
           }))
      .def_property(
          "simplify_tolerance", [](const CdtOptionsPy& o) { return o.options.simplify_tolerance; },
          [](CdtOptionsPy& o, double v) { o.options.simplify_tolerance = v; },
          "boundary simplification [px], <= 1; none where it would make boundaries cross (1.0)")
      .def_property(
          "max_edge", [](const CdtOptionsPy& o) { return o.options.max_edge; },
          [](CdtOptionsPy& o, double v) { o.options.max_edge = v; }, "CGAL size criterion: longest edge [px]; 0 = none (8.0)")
      .def_property(
          "shape_bound", [](const CdtOptionsPy& o) { return o.options.shape_bound; },
          [](CdtOptionsPy& o, double v) { o.options.shape_bound = v; },
          "CGAL shape bound B = 1/(4 sin^2 a): 0.125 = 20.7 deg (0.125)")
      .def_property(
          "min_region_area", [](const CdtOptionsPy& o) { return o.options.min_region_area; },
          [](CdtOptionsPy& o, double v) { o.options.min_region_area = v; },
          "drop components and holes smaller than this [px^2] (4.0)")
      .def_readwrite("size_metric", &CdtOptionsPy::size_metric,
                     "MetricField or None: edges at most max_edge in its units at their midpoint")
      .def_property(
          "metric_scale", [](const CdtOptionsPy& o) { return o.options.metric_scale; },
          [](CdtOptionsPy& o, double v) { o.options.metric_scale = v; }, "scales size_metric (1.0)")
      .def_property(
          "max_vertices", [](const CdtOptionsPy& o) { return o.options.max_vertices; },
          [](CdtOptionsPy& o, long long v) { o.options.max_vertices = v; },
          "the most vertices the mesh may have; 0 = max_mesh_vertices()")
      .def_property(
          "lattice_seeds", [](const CdtOptionsPy& o) { return o.options.lattice_seeds; },
          [](CdtOptionsPy& o, bool v) { o.options.lattice_seeds = v; },
          "seed vertices on a triangular lattice of spacing max_edge first: nearly the same mesh, faster")
      .def("__repr__", [](const CdtOptionsPy& p) {
        const CdtOptions& o = p.options;
        std::ostringstream s;
        s << "CdtOptions(simplify_tolerance=" << o.simplify_tolerance << ", max_edge=" << o.max_edge
          << ", shape_bound=" << o.shape_bound << ", min_region_area=" << o.min_region_area
          << ", size_metric=" << (p.size_metric ? "MetricField" : "None") << ", metric_scale=" << o.metric_scale
          << ", max_vertices=" << o.max_vertices << ", lattice_seeds=" << (o.lattice_seeds ? "True" : "False")
          << ")";
        return s.str();
      });

  m.def(
      "mesh_from_mask",
      [](ArrayLike mask, const py::object& options, const py::kwargs& kwargs) {
        const MatArg mk = matArg(mask, "mask", maskSpec());
        const CdtOptionsPy o = cdtFrom(options, kwargs, "mesh_from_mask");
        py::gil_scoped_release release;
        return meshFromMask(mk.mat, o.get());
      },
      py::arg("mask"), py::arg("options") = py::none(),
      "The CGAL constrained Delaunay mesh of a mask (H x W uint8 or bool, non-zero = inside):\n"
      "boundaries and holes traced, simplified, constrained, refined. Options as a CdtOptions or\n"
      "as its fields' keywords. Raises DataError when no region is large enough or the mesh would\n"
      "exceed the vertex limit. Releases the GIL.");
  m.def(
      "mesh_annulus",
      [](const UnifiedCamera& camera, const py::object& options, const py::kwargs& kwargs) {
        const CdtOptionsPy o = cdtFrom(options, kwargs, "mesh_annulus");
        py::gil_scoped_release release;
        return meshAnnulus(camera, o.get());
      },
      py::arg("camera"), py::arg("options") = py::none(),
      "The mesh of the mirror annulus of a camera (rim and blind-spot circles). Releases the GIL.");
  m.def(
      "grid_mesh",
      [](cv::Size size, ArrayLike mask) {
        const MatArg mk = optionalMatArg(mask, "mask", maskSpec());
        py::gil_scoped_release release;
        return gridMesh(size, mk.mat);
      },
      py::arg("size"), py::arg("mask") = py::none(),
      "The regular pixel grid of an image of size (width, height): a vertex at every pixel centre\n"
      "where the mask is non-zero (every pixel without a mask), 2x2 blocks split along\n"
      "alternating diagonals, the other diagonals as stencil triangles.");

  py::class_<MeshStatistics>(m, "MeshStatistics", "Mesh quality figures.")
      .def_readonly("vertices", &MeshStatistics::vertices, "vertex count")
      .def_readonly("triangles", &MeshStatistics::triangles, "triangle count")
      .def_readonly("min_angle_deg", &MeshStatistics::min_angle_deg, "smallest Euclidean angle")
      .def_readonly("max_angle_deg", &MeshStatistics::max_angle_deg, "largest Euclidean angle")
      .def_readonly("obtuse_share", &MeshStatistics::obtuse_share,
                    "share of triangles with an angle > 90 deg in the metric")
      .def("brief_report", &MeshStatistics::briefReport, "One line of figures.")
      .def("__repr__", [](const MeshStatistics& s) { return "MeshStatistics(" + s.briefReport() + ")"; });

  m.def(
      "mesh_statistics",
      [](const TriangleMesh& mesh, const std::optional<MetricField>& metric) {
        py::gil_scoped_release release;
        return meshStatistics(mesh, metric.value_or(MetricField::euclidean()));
      },
      py::arg("mesh"), py::arg("metric") = py::none(),
      "Statistics of a mesh; obtuse_share measured in `metric` (Euclidean by default) at each\n"
      "triangle's centroid.");
}

}  // namespace catageo::python
