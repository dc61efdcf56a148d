// SPDX-License-Identifier: GPL-3.0-or-later
//
// catageo/eikonal.hpp: Kimmel-Sethian fast marching and geodesics, and
// catageo.distance(), the distance map of `catageo distance`.
#include "bindings.hpp"
#include "exceptions.hpp"
#include "ndarray.hpp"
#include "options.hpp"
#include "solvers.hpp"

#include <catageo/eikonal.hpp>
#include <catageo/error.hpp>

#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <mutex>
#include <sstream>

namespace catageo::python {

namespace {

PyObject* g_geodesic_error = nullptr;


const ArraySpec& speedSpec() {
  static const ArraySpec spec{{CV_32F, CV_64F}, {1}, false, 1};
  return spec;
}

const ArraySpec& tensorSamplesSpec() {
  static const ArraySpec spec{{CV_32F, CV_64F}, {3}, false, 1};
  return spec;
}

std::string summaryRepr(const FastMarchingSummary& s) { return "FastMarchingSummary(" + s.briefReport() + ")"; }

MetricField distanceMetric(const UnifiedCamera& camera, const std::string& metric, double floor_radius) {
  if (metric == "sphere") return MetricField::sphere(camera);
  if (metric == "euclidean") return MetricField::euclidean();
  if (metric == "floor") {
    if (!(camera.parameters().floor_height > 0.0))
      throw DataError("camera", "floor_height", "missing: the floor metric needs the viewpoint's height");
    return MetricField::floor(camera, FloorPlane::of(camera, floor_radius));
  }
  throw InvalidArgument("distance: metric must be 'sphere', 'floor' or 'euclidean', not '" + metric + "'");
}

// catageo distance: a grid (or CDT) mesh of the mirror domain, or of the
// mask's free pixels in it; point sources, or the mask's boundary.
py::object distanceMap(const UnifiedCamera& camera, const py::object& sources, const std::string& metric_name,
                       const py::object& mask, const std::optional<double>& max_distance, const std::string& mesh_kind,
                       double max_edge, double floor_radius, bool return_summary) {
  const bool has_sources = !sources.is_none(), has_mask = !mask.is_none();
  if (has_sources == has_mask)
    throw InvalidArgument("distance: give sources=[(x, y), ...] or mask= (the distance from its boundary), not " +
                          std::string(has_sources ? "both" : "neither"));
  if (mesh_kind != "grid" && mesh_kind != "cdt")
    throw InvalidArgument("distance: mesh must be 'grid' or 'cdt', not '" + mesh_kind + "'");
  const std::vector<cv::Point2d> points = has_sources ? points2d(sources, "sources") : std::vector<cv::Point2d>{};
  if (has_sources && points.empty()) throw InvalidArgument("distance: sources is empty");
  const MatArg mk = optionalMatArg(mask, "mask", maskSpec());
  const MetricField metric = distanceMetric(camera, metric_name, floor_radius);
  const cv::Size size = camera.imageSize();
  if (has_mask && mk.mat.size() != size)
    throw DataError("mask", "", "the mask is " + std::to_string(mk.mat.cols) + "x" + std::to_string(mk.mat.rows) +
                                    " but the calibration is " + std::to_string(size.width) + "x" +
                                    std::to_string(size.height));
  cv::Mat D;
  FastMarchingSummary summary;
  {
    py::gil_scoped_release release;
    cv::Mat domain = camera.domainMask();
    if (has_mask) {
      domain &= (mk.mat != 0);
      if (cv::countNonZero(domain) == 0) throw DataError("mask", "", "no free pixel inside the mirror");
    }
    TriangleMesh mesh;
    if (mesh_kind == "grid") {
      mesh = gridMesh(size, domain);
    } else {
      CdtOptions co;
      co.max_edge = max_edge;
      mesh = has_mask ? meshFromMask(domain, co) : meshAnnulus(camera, co);
    }
    FastMarching fm(mesh, metric);
    if (has_mask) {
      fm.addBoundarySources();
    } else {
      for (const cv::Point2d& p : points) {
        if (!mesh.locate(p).inside()) {
          std::ostringstream s;
          s << "distance: source (" << p.x << ", " << p.y << ") is outside the mirror domain (blind spot, rim or image)";
          throw InvalidArgument(s.str());
        }
        fm.addSourcePoint(p);
      }
    }
    FastMarchingOptions fo;
    if (max_distance) fo.max_distance = *max_distance;
    summary = fm.solve(fo);
    D = fm.raster(size);
  }
  py::array out = arrayFromMat(std::move(D));
  if (!return_summary) return std::move(out);
  return py::make_tuple(out, summary);
}

// The calls both solvers have, with the same names and meaning; calls on
// one solver are serialised, and the long ones release the GIL.
template <class S>
void bindCommonCalls(py::class_<S>& cls) {
  using FM = decltype(S::fm);
  cls.def(
         "clear_sources", [](S& s) { locked(s, [](FM& fm) { fm.clearSources(); }); },
         "Removes all sources and the last solution.")
      .def(
          "add_source_point",
          [](S& s, const cv::Point2d& p, double radius) { locked(s, [&](FM& fm) { fm.addSourcePoint(p, radius); }); },
          py::arg("p"), py::arg("radius") = FastMarching::kDefaultSourceRadius,
          "A point source (x, y): the vertices (pixels) of a metric ball around p spanning `radius`\n"
          "px (on a mesh also p's triangle and their one-ring) start at the metric length of the\n"
          "straight segment from p, their exact local distance. InvalidArgument outside the mesh or\n"
          "where the metric is undefined.")
      .def(
          "add_boundary_sources", [](S& s) { locked(s, [](FM& fm) { fm.addBoundarySources(); }); },
          "Every boundary vertex (pixel) of the domain starts at 0: the distance from its boundary.")
      .def(
          "solve",
          [](S& s, const py::object& options, const py::kwargs& kwargs) {
            const FastMarchingOptions o = optionsFrom<FastMarchingOptions>(options, kwargs, "solve");
            return locked(s, [&](FM& fm) { return fm.solve(o); });
          },
          py::arg("options") = py::none(),
          "Marches from the sources; options as a FastMarchingOptions or keywords (max_distance,\n"
          "target, stop_when, bucket_width). Returns a FastMarchingSummary. InvalidArgument without sources.\n"
          "Releases the GIL.")
      .def(
          "distance_at",
          [](S& s, ArrayLike p) {
            return mapPixels<double>(p, "p", [&](const cv::Point2d& q) {
              std::lock_guard<std::mutex> lock(s.mutex);
              return s.fm.distanceAt(q);
            });
          },
          py::arg("p"), "The distance interpolated at points (one (x, y) or N x 2); NaN where not computed.")
      .def(
          "backtrack",
          [](S& s, const cv::Point2d& p, const py::object& options, const py::kwargs& kwargs) {
            const BacktrackOptions o = optionsFrom<BacktrackOptions>(options, kwargs, "backtrack");
            return arrayFromPoints(locked(s, [&](FM& fm) { return fm.backtrack(p, o); }));
          },
          py::arg("p"), py::arg("options") = py::none(),
          "The geodesic from p to the nearest source along -G^-1 grad D (Heun's method), as N x 2\n"
          "points from p to a source. Options as a BacktrackOptions or keywords (step, max_steps).\n"
          "GeodesicError when it cannot get there. Releases the GIL.");
}

}  // namespace

void bindEikonal(py::module_& m) {
  g_geodesic_error = newErrorType(m, "GeodesicError", {errorType()},
                                    "Backtracking could not reach a source (it started outside the mesh or in an\n"
                                    "unreached part, left the mesh, or stopped descending).");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const GeodesicError& e) {
      raise(g_geodesic_error, e);
    }
  });

  py::enum_<StopReason>(m, "StopReason", "Why a solve stopped.")
      .value("exhausted", StopReason::Exhausted, "every vertex reachable from the sources was accepted")
      .value("max_distance", StopReason::MaxDistance, "the front passed max_distance")
      .value("target_reached", StopReason::TargetReached, "the target's triangle was accepted")
      .value("callback", StopReason::Callback, "FastMarchingOptions.stop_when said so");

  py::class_<FastMarchingOptions>(m, "FastMarchingOptions", "Options of FastMarching.solve (keywords: the fields).")
      .def(py::init([](double max_distance, std::optional<cv::Point2d> target,
                       std::function<bool(double)> stop_when, double bucket_width) {
             FastMarchingOptions o;
             o.max_distance = max_distance;
             o.target = target;
             o.stop_when = std::move(stop_when);
             o.bucket_width = bucket_width;
             return o;
           }),
           py::arg("max_distance") = std::numeric_limits<double>::infinity(), py::arg("target") = py::none(),
           py::arg("stop_when") = py::none(), py::arg("bucket_width") = 0.0)
      .def_readwrite("max_distance", &FastMarchingOptions::max_distance,
                     "stop once the front passes this distance; beyond it stays inf")
      .def_readwrite("target", &FastMarchingOptions::target,
                     "(x, y) or None: stop once the triangle containing it (and its vertices' one-ring) is accepted")
      .def_readwrite("stop_when", &FastMarchingOptions::stop_when,
                     "f(distance) -> bool or None: called with each accepted distance, in increasing order;\n"
                     "True stops the march (StopReason.callback). Called with the GIL: slow")
      .def_readwrite("bucket_width", &FastMarchingOptions::bucket_width,
                     "> 0: the lattice solver orders its front in buckets this wide (an untidy queue, O(1) per\n"
                     "pixel, distances off by up to about twice the width) when max_distance is finite (at most\n"
                     "2^20 widths) and stop_when is None; 0 = the exact order of a heap (the mesh solver's always)")
      .def("__repr__", [](const FastMarchingOptions& o) {
        std::ostringstream s;
        s << "FastMarchingOptions(max_distance=" << o.max_distance << ", target=";
        if (o.target) s << "(" << o.target->x << ", " << o.target->y << ")";
        else s << "None";
        s << ", bucket_width=" << o.bucket_width << ")";
        return s.str();
      });

  py::class_<FastMarchingSummary>(m, "FastMarchingSummary", "What a solve did.")
      .def_readonly("vertices", &FastMarchingSummary::vertices, "vertices of the mesh")
      .def_readonly("accepted", &FastMarchingSummary::accepted, "vertices with a final distance")
      .def_readonly("unreached", &FastMarchingSummary::unreached,
                    "vertices left at inf (outside the metric, cut off, or stopped)")
      .def_readonly("sources", &FastMarchingSummary::sources, "vertices initialised by the sources")
      .def_readonly("seconds", &FastMarchingSummary::seconds, "wall time of the marching itself")
      .def_readonly("reason", &FastMarchingSummary::reason, "StopReason")
      .def("brief_report", &FastMarchingSummary::briefReport, "One line: the figures above.")
      .def("__repr__", &summaryRepr);

  py::class_<FastMarchingSetup>(m, "FastMarchingSetup", "How a solver was set up on its mesh and metric.")
      .def_readonly("virtual_triangles", &FastMarchingSetup::virtual_triangles, "triangle updates, after splitting")
      .def_readonly("obtuse_angles", &FastMarchingSetup::obtuse_angles, "angles obtuse in the metric")
      .def_readonly("unfolded", &FastMarchingSetup::unfolded, "obtuse angles split by unfolding")
      .def_readonly("unsplit", &FastMarchingSetup::unsplit, "obtuse angles left to edge updates")
      .def_readonly("redundant", &FastMarchingSetup::redundant, "updates dropped: split by two finer triangles")
      .def_readonly("invalid_vertices", &FastMarchingSetup::invalid_vertices, "vertices where the metric is undefined")
      .def_readonly("seconds", &FastMarchingSetup::seconds, "wall time of the setup")
      .def("__repr__", [](const FastMarchingSetup& s) {
        std::ostringstream o;
        o << "FastMarchingSetup(virtual_triangles=" << s.virtual_triangles << ", obtuse_angles=" << s.obtuse_angles
          << ", unfolded=" << s.unfolded << ", unsplit=" << s.unsplit << ", redundant=" << s.redundant
          << ", invalid_vertices=" << s.invalid_vertices << ", seconds=" << s.seconds << ")";
        return o.str();
      });

  py::class_<BacktrackOptions>(m, "BacktrackOptions", "Backtracking: a geodesic traced from a point to the sources.")
      .def(py::init([](double step, size_t max_steps) { return BacktrackOptions{step, max_steps}; }),
           py::arg("step") = 0.25, py::arg("max_steps") = 200000)
      .def_readwrite("step", &BacktrackOptions::step, "integration step [px]")
      .def_readwrite("max_steps", &BacktrackOptions::max_steps, "hard limit; exceeding it is a GeodesicError")
      .def("__repr__", [](const BacktrackOptions& o) {
        std::ostringstream s;
        s << "BacktrackOptions(step=" << o.step << ", max_steps=" << o.max_steps << ")";
        return s.str();
      });

  py::class_<Solver> solver(m, "FastMarching",
                     "Kimmel-Sethian fast marching on a fixed mesh and metric: construct (samples the metric\n"
                     "and unfolds obtuse angles), add sources, solve, read back. Repeated solves reuse the\n"
                     "setup. Construction and solve() release the GIL: solvers in different threads run in\n"
                     "parallel; calls on one solver are serialised.");
  solver.attr("DEFAULT_SOURCE_RADIUS") = FastMarching::kDefaultSourceRadius;  // [px], of point sources
  bindCommonCalls(solver);
  solver
      .def(py::init([](const TriangleMesh& mesh, const MetricField& metric) {
             py::gil_scoped_release release;
             return std::make_unique<Solver>(mesh, metric);
           }),
           py::arg("mesh"), py::arg("metric"))
      .def_property_readonly(
          "mesh", [](Solver& s) -> const TriangleMesh& { return s.fm.mesh(); }, py::return_value_policy::reference_internal,
          "The solver's mesh (a copy of the one given).")
      .def_property_readonly(
          "setup", [](Solver& s) { return s.fm.setup(); }, "FastMarchingSetup")
      .def(
          "copy",
          [](Solver& s) { return locked(s, [](FastMarching& fm) { return std::make_unique<Solver>(fm); }); },
          "A solver sharing this one's set-up (read-only) and speed, with a copy of its sources and\n"
          "no solution: copies of one solver run concurrently.")
      .def("__copy__", [](Solver& s) { return locked(s, [](FastMarching& fm) { return std::make_unique<Solver>(fm); }); },
           "The same as the method copy.")
      .def(
          "set_vertex_speed",
          [](Solver& s, ArrayLike speed) {
            const std::vector<double> w =
                py::len(speed) == 0 ? std::vector<double>{} : vertexValues(speed, "speed", s.fm.mesh().vertexCount());
            locked(s, [&](FastMarching& fm) { fm.setVertexSpeed(w); });
          },
          py::arg("speed"),
          "A speed W per vertex (> 0 where used): the next solves march in G / W^2 (Fast Marching\n"
          "Square); an empty array is 1 everywhere.")
      .def(
          "add_source_vertex",
          [](Solver& s, int v, double d0) { locked(s, [&](FastMarching& fm) { fm.addSourceVertex(v, d0); }); },
          py::arg("v"), py::arg("d0") = 0.0, "Vertex v starts at distance d0 >= 0.")
      .def(
          "add_source_polyline",
          [](Solver& s, ArrayLike polyline) {
            const PointsArg p = pointsArg(polyline, "polyline", 2);
            locked(s, [&](FastMarching& fm) { fm.addSourcePolyline(p.mat); });
          },
          py::arg("polyline"), "A polyline source (N x 2 points), sampled every half pixel.")
      .def(
          "distances",
          [](Solver& s) { return arrayFromValues(locked(s, [](FastMarching& fm) { return fm.distances(); })); },
          "Distance per vertex after solve() (a copy); inf where unreached.")
      .def(
          "raster",
          [](Solver& s, cv::Size size) { return arrayFromMat(locked(s, [&](FastMarching& fm) { return fm.raster(size); })); },
          py::arg("size"), "The distance as an H x W float32 image of size (width, height), NaN where not computed.");


  py::class_<GridMetric>(m, "GridMetric",
                         "A metric sampled at the pixel centres of an image, with what lattice fast marching\n"
                         "derives from it alone. Sample the camera's metric once per camera: immutable, cheap to\n"
                         "copy, safe to share between threads.")
      .def(py::init<>(), "An empty metric.")
      .def(py::init([](const MetricField& metric, cv::Size size, ArrayLike domain) {
             const MatArg d = optionalMatArg(domain, "domain", maskSpec());
             return released([&] { return GridMetric(metric, size, d.mat); });
           }),
           py::arg("metric"), py::arg("size"), py::arg("domain") = py::none(),
           "G at every pixel centre of an image of size (width, height) where domain (H x W uint8\n"
           "or bool, optional) is non-zero and G is defined and positive definite. Releases the GIL.")
      .def_static(
          "from_samples",
          [](ArrayLike tensors, ArrayLike domain) {
            const MatArg t = matArg(tensors, "tensors", tensorSamplesSpec());
            const MatArg d = optionalMatArg(domain, "domain", maskSpec());
            return released([&] { return GridMetric::fromSamples(t.mat, d.mat); });
          },
          py::arg("tensors"), py::arg("domain") = py::none(),
          "From H x W x 3 samples (g11, g12, g22), float32 or float64 (NaN or not positive definite =\n"
          "outside), optionally restricted to domain.")
      .def_property_readonly("empty", &GridMetric::empty, "No pixel.")
      .def_property_readonly("size", &GridMetric::size, "(width, height)")
      .def_property_readonly("defined_pixels", &GridMetric::definedPixels, "Pixels where the metric is defined.")
      .def(
          "domain", [](const GridMetric& g) { return arrayFromMat(g.domain()); },
          "H x W uint8, 255 where the metric is defined.")
      .def(
          "samples", [](const GridMetric& g) { return arrayFromMat(g.samples()); },
          "The samples, H x W x 3 float32 (g11, g12, g22), NaN outside.")
      .def_property_readonly("obtuse_triangles", &GridMetric::obtuseTriangles,
                             "Stencil triangles obtuse in the metric.")
      .def_property_readonly("unsplit_triangles", &GridMetric::unsplitTriangles,
                             "Obtuse stencil triangles that could not be split into acute ones.")
      .def_property_readonly("memory_bytes", &GridMetric::memoryBytes, "Memory held [bytes].")
      .def("__repr__", [](const GridMetric& g) {
        return "GridMetric(" + std::to_string(g.size().width) + "x" + std::to_string(g.size().height) + ", " +
               std::to_string(g.definedPixels()) + " pixels defined)";
      });

  py::class_<GridSolver> grid_solver(m, "GridFastMarching",
                         "Kimmel-Sethian fast marching on the pixel lattice (the scheme of FastMarching on\n"
                         "grid_mesh(), without a mesh): construct on a GridMetric, add sources, solve, read\n"
                         "back. solve() and backtrack() release the GIL; calls on one solver are serialised.");
  bindCommonCalls(grid_solver);
  grid_solver
      .def(py::init([](const GridMetric& metric) { return released([&] { return std::make_unique<GridSolver>(metric); }); }),
           py::arg("metric"))
      .def_property_readonly(
          "metric", [](GridSolver& s) { return locked(s, [](GridFastMarching& fm) { return fm.metric(); }); },
          "The GridMetric marched in.")
      .def_property_readonly(
          "size", [](GridSolver& s) { return locked(s, [](GridFastMarching& fm) { return fm.size(); }); },
          "(width, height)")
      .def(
          "set_metric",
          [](GridSolver& s, const GridMetric& metric) { locked(s, [&](GridFastMarching& fm) { fm.setMetric(metric); }); },
          py::arg("metric"), "Marches in another metric from now on; removes the sources.")
      .def(
          "set_metric_samples",
          [](GridSolver& s, ArrayLike tensors, ArrayLike domain) {
            const MatArg t = matArg(tensors, "tensors", tensorSamplesSpec());
            const MatArg d = optionalMatArg(domain, "domain", maskSpec());
            locked(s, [&](GridFastMarching& fm) { fm.setMetricSamples(t.mat, d.mat); });
          },
          py::arg("tensors"), py::arg("domain") = py::none(),
          "Marches in GridMetric.from_samples(tensors, domain) from now on, reusing the buffers.")
      .def(
          "set_speed",
          [](GridSolver& s, ArrayLike speed) {
            const MatArg w = optionalMatArg(speed, "speed", speedSpec());
            locked(s, [&](GridFastMarching& fm) { fm.setSpeed(w.mat); });
          },
          py::arg("speed"),
          "A speed W per pixel (H x W float32 or float64, > 0 where used; None = 1): the next\n"
          "solves march in G / W^2.")
      .def(
          "set_ceiling",
          [](GridSolver& s, ArrayLike ceiling) {
            const MatArg c = optionalMatArg(ceiling, "ceiling", speedSpec());
            cv::Mat c32;
            if (!c.mat.empty()) c.mat.convertTo(c32, CV_32F);
            locked(s, [&](GridFastMarching& fm) { fm.setCeiling(c32); });
          },
          py::arg("ceiling"),
          "A ceiling per pixel (H x W float32 or float64; NaN or inf = none; None = none at all):\n"
          "a pixel whose distance would exceed it is left unreached, and the front does not pass\n"
          "through it.")
      .def(
          "set_region",
          [](GridSolver& s, ArrayLike region) {
            const MatArg r = optionalMatArg(region, "region", maskSpec());
            locked(s, [&](GridFastMarching& fm) { fm.setRegion(r.mat); });
          },
          py::arg("region"), "Restricts the next solves to region != 0 (H x W uint8 or bool; None = all).")
      .def(
          "add_source_pixel",
          [](GridSolver& s, const cv::Point& p, double d0) {
            locked(s, [&](GridFastMarching& fm) { fm.addSourcePixel(p, d0); });
          },
          py::arg("p"), py::arg("d0") = 0.0, "Pixel p = (x, y) starts at distance d0 >= 0.")
      .def(
          "add_source_mask",
          [](GridSolver& s, ArrayLike mask) {
            const MatArg mk = matArg(mask, "mask", maskSpec());
            locked(s, [&](GridFastMarching& fm) { fm.addSourceMask(mk.mat); });
          },
          py::arg("mask"), "Every non-zero pixel of mask (H x W uint8 or bool) starts at 0.")
      .def(
          "distance",
          [](GridSolver& s) { return arrayFromMat(locked(s, [](GridFastMarching& fm) { return fm.distance().clone(); })); },
          "The distance per pixel after solve(): an H x W float32 copy, NaN where not computed.")
      .def_property_readonly(
          "memory_bytes", [](GridSolver& s) { return locked(s, [](GridFastMarching& fm) { return fm.memoryBytes(); }); },
          "Memory held by this solver, not counting the shared metric [bytes].");

  m.def(
      "fast_marching_distance",
      [](const TriangleMesh& mesh, const MetricField& metric, ArrayLike sources, const py::object& options,
         bool return_summary, const py::kwargs& kwargs) -> py::object {
        const std::vector<cv::Point2d> s = points2d(sources, "sources");
        const FastMarchingOptions o = optionsFrom<FastMarchingOptions>(options, kwargs, "fast_marching_distance");
        FastMarchingSummary summary;
        std::vector<double> D;
        {
          py::gil_scoped_release release;
          D = fastMarchingDistance(mesh, metric, s, o, &summary);
        }
        py::array out = arrayFromValues(std::move(D));
        if (!return_summary) return std::move(out);
        return py::make_tuple(out, summary);
      },
      py::arg("mesh"), py::arg("metric"), py::arg("sources"), py::arg("options") = py::none(),
      py::arg("return_summary") = false,
      "One-off solve from point sources (N x 2): the distance per vertex, or (distances,\n"
      "FastMarchingSummary) with return_summary=True. Releases the GIL.");

  m.def("distance", &distanceMap, py::arg("camera"), py::arg("sources") = py::none(), py::arg("metric") = "sphere",
        py::arg("mask") = py::none(), py::arg("max_distance") = py::none(), py::arg("mesh") = "grid",
        py::arg("max_edge") = 4.0, py::arg("floor_radius") = 10.0, py::arg("return_summary") = false,
        "The Riemannian distance map of `catageo distance`: an H x W float32 array of radians\n"
        "(metric='sphere'), metres ('floor') or pixels ('euclidean'), NaN where nothing was computed.\n"
        "From point sources [(x, y), ...] in the mirror domain, or, with mask (H x W uint8 or bool,\n"
        "non-zero = free), from the boundary of the mask's free pixels in it: the distance transform.\n"
        "mesh: 'grid' (every pixel) or 'cdt' (CGAL, edges up to max_edge px); max_distance stops\n"
        "the front; floor_radius bounds the floor metric [m]. With return_summary=True returns\n"
        "(map, FastMarchingSummary). Releases the GIL.");
}

}  // namespace catageo::python
