// SPDX-License-Identifier: GPL-3.0-or-later
//
// catageo/planning.hpp: Riemannian Fast Marching Square, and catageo.plan().
#include "bindings.hpp"
#include "exceptions.hpp"
#include "ndarray.hpp"
#include "options.hpp"
#include "solvers.hpp"

#include <catageo/planning.hpp>

#include <pybind11/stl.h>

#include <memory>
#include <sstream>

namespace catageo::python {

namespace {

PyObject* g_planning_error = nullptr;

PathMetric metricArg(const py::handle& metric) {
  if (py::isinstance<py::str>(metric)) {
    const std::string name = metric.cast<std::string>();
    if (name == "riemannian") return PathMetric::Riemannian;
    if (name == "sphere") return PathMetric::Sphere;
    if (name == "floor") return PathMetric::Floor;
    if (name == "euclidean") return PathMetric::Euclidean;
    throw InvalidArgument("metric must be 'riemannian', 'sphere', 'floor' or 'euclidean' (or a PathMetric), not '" +
                          name + "'");
  }
  if (!py::isinstance<PathMetric>(metric))
    throw py::type_error("metric must be a str or a PathMetric, not " +
                         std::string(py::str(metric.get_type().attr("__name__"))));
  return metric.cast<PathMetric>();
}

// The arrays of a path are read-only views of the Path object's vectors.
template <class T>
py::array pathArray(py::object self, const std::vector<T>& v, py::ssize_t width) {
  const double* data = v.empty() ? nullptr : reinterpret_cast<const double*>(v.data());
  const auto n = static_cast<py::ssize_t>(v.size());
  return width == 0 ? readOnlyView<double>(data, {n}, self) : readOnlyView<double>(data, {n, width}, self);
}

template <class T>
auto pathField(std::vector<T> PlannedPath::*field, py::ssize_t width) {
  return [field, width](py::object self) { return pathArray(self, self.cast<const PlannedPath&>().*field, width); };
}

class Planner {
 public:
  Planner(const cv::Mat& mask, const UnifiedCamera& camera, const PlanningOptionsPy& options)
      : options_(options), planner_(mask, camera, options_.get()) {}
  Planner(std::shared_ptr<const FreeSpaceMesh> space, const PlanningOptionsPy& options)
      : options_(options), planner_(std::move(space), options_.get()) {}
  const PathPlanner& get() const { return planner_; }

 private:
  PlanningOptionsPy options_;  // owns the mesh's size metric while the planner lives
  PathPlanner planner_;
};

std::unique_ptr<Planner> makePlanner(ArrayLike mask, const UnifiedCamera& camera, const PlanningOptionsPy& o) {
  const MatArg mk = matArg(mask, "mask", maskSpec());
  py::gil_scoped_release release;
  return std::make_unique<Planner>(mk.mat, camera, o);
}

const char* const kPlanDoc =
    "The safest path from start to goal (pixels (x, y)) in the free space of `mask` (H x W uint8\n"
    "or bool, non-zero = free, the calibration's size), by Riemannian Fast Marching Square.\n"
    "metric: 'riemannian' (the floor metric when the camera has floor_height, else the sphere\n"
    "metric), 'sphere', 'floor', 'euclidean' or a PathMetric; it overrides options.metric unless\n"
    "None. Other options as a PlanningOptions or its fields' keywords (saturation_m=,\n"
    "saturation=, min_speed=, max_speed=, step_m=, snap=, mesh=CdtOptions(...), floor_radius=,\n"
    "backtrack=). The robot's footprint is free: a plan may start at robot_pixel(camera).\n"
    "Returns a Path.\n"
    "Raises PlanningError (see its reason) when there is no path. Releases the GIL.";

}  // namespace

PyObject* planningErrorType() { return g_planning_error; }

void bindPlanning(py::module_& m) {
  py::enum_<PathMetric>(m, "PathMetric", "The metric the planner measures clearance and path cost in.")
      .value("riemannian", PathMetric::Riemannian,
             "the floor metric when the calibration has floor_height, else the sphere metric")
      .value("sphere", PathMetric::Sphere, "the sphere metric Gs: radians of view angle (the paper's)")
      .value("floor", PathMetric::Floor, "the floor metric Gf: metres on the floor (needs floor_height)")
      .value("euclidean", PathMetric::Euclidean, "pixels: the Euclidean FM2 the paper compares with");

  auto reason = py::enum_<PlanningError::Reason>(m, "PlanningErrorReason", "Why planning failed.")
                    .value("empty_free_space", PlanningError::Reason::EmptyFreeSpace, "nothing to plan in")
                    .value("start_not_free", PlanningError::Reason::StartNotFree,
                           "the start is outside the image, mirror or free space (the robot's footprint is free)")
                    .value("goal_not_free", PlanningError::Reason::GoalNotFree, "the same for the goal")
                    .value("not_connected", PlanningError::Reason::NotConnected,
                           "start and goal lie in different parts of the free space")
                    .value("path_failed", PlanningError::Reason::PathFailed, "backtracking did not reach the goal")
                    .value("beyond_horizon", PlanningError::Reason::BeyondHorizon,
                           "a start or goal beyond the floor's horizon: the floor metric is undefined there");
  g_planning_error = newErrorType(m, "PlanningError", {errorType()},
                                    "No path: attribute reason, a PlanningErrorReason (also PlanningError.Reason).");
  py::reinterpret_borrow<py::object>(g_planning_error).attr("Reason") = reason;
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const PlanningError& e) {
      raise(g_planning_error, e, {{"reason", py::cast(e.reason())}});
    }
  });

  py::class_<PlanningOptionsPy>(m, "PlanningOptions", "Options of the planner (keywords: the fields).")
      .def(py::init([](const py::kwargs& kwargs) {
        py::object o = py::cast(PlanningOptionsPy{});
        applyKeywords(o, kwargs, "PlanningOptions");
        return o.cast<PlanningOptionsPy>();
      }))
      .def_property(
          "metric", [](const PlanningOptionsPy& o) { return o.options.metric; },
          [](PlanningOptionsPy& o, py::handle v) { o.options.metric = metricArg(v); },
          "PathMetric (or 'riemannian', 'sphere', 'floor', 'euclidean'); riemannian by default")
      .def_property(
          "saturation_m", [](const PlanningOptionsPy& o) { return o.options.saturation_m; },
          [](PlanningOptionsPy& o, double v) { o.options.saturation_m = v; },
          "F1_sat in metres on the floor, used by the floor metric (the riemannian planner of a camera\n"
          "with floor_height): beyond this clearance the robot stops caring about obstacles; 0 =\n"
          "`saturation` (1)")
      .def_property(
          "saturation", [](const PlanningOptionsPy& o) { return o.options.saturation; },
          [](PlanningOptionsPy& o, double v) { o.options.saturation = v; },
          "F1_sat in the metric's units where saturation_m does not apply; 0 = the largest F1 (0)")
      .def_property(
          "min_speed", [](const PlanningOptionsPy& o) { return o.options.min_speed; },
          [](PlanningOptionsPy& o, double v) { o.options.min_speed = v; },
          "w_min, the floor of the speed W, in (0, 1]: narrow passages are crawled through at this\n"
          "share of max_speed (0.05)")
      .def_property(
          "max_speed", [](const PlanningOptionsPy& o) { return o.options.max_speed; },
          [](PlanningOptionsPy& o, double v) { o.options.max_speed = v; },
          "the robot's top speed [m/s]: the velocity profile is max_speed * W (1)")
      .def_property(
          "step_m", [](const PlanningOptionsPy& o) { return o.options.step_m; },
          [](PlanningOptionsPy& o, double v) { o.options.step_m = v; },
          "spacing of the resampled path for controllers (path_m, poses) [m] (0.05)")
      .def_readwrite("mesh", &PlanningOptionsPy::mesh,
                     "CdtOptions of the free space's mesh when the planner makes it (max_edge 8, lattice seeds)")
      .def_property(
          "snap", [](const PlanningOptionsPy& o) { return o.options.snap; },
          [](PlanningOptionsPy& o, bool v) { o.options.snap = v; },
          "move a start or goal outside the free space to the nearest free point (False)")
      .def_property(
          "floor_radius", [](const PlanningOptionsPy& o) { return o.options.floor_radius; },
          [](PlanningOptionsPy& o, double v) { o.options.floor_radius = v; },
          "largest floor radius of the floor metric [m] (10)")
      .def_property(
          "backtrack", [](PlanningOptionsPy& o) -> BacktrackOptions& { return o.options.backtrack; },
          [](PlanningOptionsPy& o, const BacktrackOptions& v) { o.options.backtrack = v; },
          py::return_value_policy::reference_internal, "BacktrackOptions of the path's descent")
      .def("__repr__", [](const PlanningOptionsPy& p) {
        const PlanningOptions& o = p.options;
        std::ostringstream s;
        s << "PlanningOptions(metric=" << toString(o.metric) << ", saturation_m=" << o.saturation_m
          << ", saturation=" << o.saturation << ", min_speed=" << o.min_speed << ", max_speed=" << o.max_speed
          << ", step_m=" << o.step_m << ", snap=" << (o.snap ? "True" : "False")
          << ", floor_radius=" << o.floor_radius << ", mesh.max_edge=" << p.mesh.options.max_edge << ")";
        return s.str();
      });

  py::class_<PlannedPath> path(m, "Path",
                               "A planned path (catageo::PlannedPath) and what it is worth. The arrays are\n"
                               "read-only views of the path's memory; len(path) is its number of points.");
  path.def_readonly("metric", &PlannedPath::metric, "PathMetric planned in")
      .def_readonly("start", &PlannedPath::start, "(x, y) as used (after snapping)")
      .def_readonly("goal", &PlannedPath::goal, "(x, y) as used (after snapping)")
      .def_property_readonly("pixels", pathField(&PlannedPath::pixels, 2), "N x 2 pixels, start to goal")
      .def_property_readonly("sphere", pathField(&PlannedPath::sphere, 3), "N x 3 unit rays of the points")
      .def_property_readonly("floor", pathField(&PlannedPath::floor, 3),
                             "N x 3 floor points [m]; 0 x 3 without floor_height")
      .def_readonly("length_px", &PlannedPath::length_px, "length in pixels")
      .def_readonly("length_rad", &PlannedPath::length_rad, "length in the sphere metric [rad]")
      .def_readonly("length_m", &PlannedPath::length_m, "length on the floor [m]; NaN without floor_height")
      .def_property_readonly("arc_length", pathField(&PlannedPath::arc_length, 0),
                             "(N,) normalised to [0, 1] along the path (pixels)")
      .def_property_readonly("clearance", pathField(&PlannedPath::clearance, 0), "(N,) F1 in the metric's units")
      .def_readonly("min_clearance", &PlannedPath::min_clearance, "smallest F1 along the path, in the metric's units")
      .def_readonly("mean_clearance", &PlannedPath::mean_clearance, "mean F1 along the path, in the metric's units")
      .def_property_readonly("clearance_m", pathField(&PlannedPath::clearance_m, 0),
                             "(N,) floor-metric F1 [m]; empty without floor_height")
      .def_readonly("min_clearance_m", &PlannedPath::min_clearance_m, "[m], NaN without floor_height")
      .def_readonly("mean_clearance_m", &PlannedPath::mean_clearance_m, "[m], NaN without floor_height")
      .def_property_readonly("speed", pathField(&PlannedPath::speed, 0), "(N,) safe velocity profile W in [min_speed, 1]")
      .def_readonly("saturation", &PlannedPath::saturation, "F1_sat used, in the metric's units")
      .def_readonly("saturation_m", &PlannedPath::saturation_m, "F1_sat [m] when saturation_m applied, else NaN")
      .def_property_readonly("path_m", pathField(&PlannedPath::path_m, 2),
                             "M x 2 for a controller: the path resampled every step_m metres in the robot frame\n"
                             "(x forward, y left) [m], start to goal; 0 x 2 without floor_height")
      .def_property_readonly("poses", pathField(&PlannedPath::poses, 3),
                             "M x 3 (x, y, yaw) along path_m: yaw [rad] the heading, counter-clockwise from x")
      .def_property_readonly("s_m", pathField(&PlannedPath::s_m, 0), "(M,) distance along path_m [m]")
      .def_property_readonly("clearance_along_m", pathField(&PlannedPath::clearance_along_m, 0),
                             "(M,) floor clearance at the points of path_m [m]")
      .def_property_readonly("velocity_mps", pathField(&PlannedPath::velocity_mps, 0),
                             "(M,) the safe speed at the points of path_m [m/s]: max_speed * W")
      .def_readonly("seconds", &PlannedPath::seconds, "F2, backtracking and evaluation")
      .def("__len__", [](const PlannedPath& p) { return p.pixels.size(); }, "The number of points.")
      .def("__repr__", [](const PlannedPath& p) {
        std::ostringstream s;
        s << "Path(" << toString(p.metric) << ", " << p.pixels.size() << " points, length_px=" << p.length_px
          << ", length_m=" << p.length_m << ", min_clearance=" << p.min_clearance
          << ", min_clearance_m=" << p.min_clearance_m << ")";
        return s.str();
      });
  m.attr("PlannedPath") = path;

  py::class_<FreeSpaceMesh, std::shared_ptr<FreeSpaceMesh>>(
      m, "FreeSpaceMesh",
      "The free space of one frame as planners see it: its CGAL mesh and, per metric, the\n"
      "fast-marching set-up and the clearance F1, each computed on first use. Planners in several\n"
      "metrics share one (PathPlanner(space, metric=...)). Safe to share between threads.")
      .def(py::init([](ArrayLike mask, const UnifiedCamera& camera, const py::object& mesh, double floor_radius) {
             const MatArg mk = matArg(mask, "mask", maskSpec());
             CdtOptionsPy o;
             o.options = PlanningOptions::defaultMeshOptions();
             if (!mesh.is_none()) o = optionsFrom<CdtOptionsPy>(mesh, py::kwargs(), "FreeSpaceMesh");
             return released([&] { return std::make_shared<FreeSpaceMesh>(mk.mat, camera, o.get(), floor_radius); });
           }),
           py::arg("mask"), py::arg("camera"), py::arg("mesh") = py::none(), py::arg("floor_radius") = 10.0,
           "mask: H x W uint8 or bool, non-zero = free, the camera's image size; mesh: CdtOptions\n"
           "(None: the planner's defaults). Raises PlanningError (empty_free_space), DataError or\n"
           "SizeLimitError. Releases the GIL.")
      .def_property_readonly(
          "mesh", [](const FreeSpaceMesh& f) -> const TriangleMesh& { return f.mesh(); },
          py::return_value_policy::reference_internal, "The CGAL mesh of the free space.")
      .def_property_readonly(
          "camera", [](const FreeSpaceMesh& f) { return f.camera(); }, "The camera (a copy).")
      .def_property_readonly("floor_radius", &FreeSpaceMesh::floorRadius, "Largest floor radius [m].")
      .def_property_readonly("has_floor", &FreeSpaceMesh::hasFloor, "The camera has floor_height.")
      .def(
          "resolve", [](const FreeSpaceMesh& f, const py::object& metric) { return f.resolve(metricArg(metric)); },
          py::arg("metric"), "The metric riemannian stands for with this camera (others as they are).")
      .def(
          "clearance",
          [](py::object self, const py::object& metric) {
            const FreeSpaceMesh& f = self.cast<const FreeSpaceMesh&>();
            const PathMetric pm = metricArg(metric);
            const std::vector<double>& c = released([&]() -> const std::vector<double>& { return f.clearance(pm); });
            return readOnlyView<double>(c.data(), {static_cast<py::ssize_t>(c.size())}, self);
          },
          py::arg("metric"),
          "F1 per vertex in `metric` (rad, m or px; 0 on the boundary), a read-only view. The first\n"
          "call per metric solves it (GIL released).")
      .def(
          "solver",
          [](const FreeSpaceMesh& f, const py::object& metric) {
            const PathMetric pm = metricArg(metric);
            return released([&] { return std::make_unique<Solver>(f.solver(pm)); });
          },
          py::arg("metric"), "A FastMarching set up on the mesh in `metric` (a copy sharing the set-up).")
      .def(
          "clearance_at",
          [](const FreeSpaceMesh& f, ArrayLike p, const py::object& metric) {
            const PathMetric pm = metricArg(metric);
            // One clearanceAlong() call: the points of a path share their search.
            const PointsArg a = pointsArg(p, "p", 2);
            const std::vector<cv::Point2d> points = points2d(a);
            std::vector<double> c = released([&] { return f.clearanceAlong(points, pm); });
            py::array_t<double> out(static_cast<py::ssize_t>(c.size()));
            std::copy(c.begin(), c.end(), out.mutable_data());
            return a.single ? py::object(out[py::int_(0)]) : py::object(out);
          },
          py::arg("p"), py::arg("metric"),
          "The exact clearance at points (one (x, y) or N x 2): the distance in `metric` to the\n"
          "nearest point of the mesh's boundary; NaN beyond the floor's horizon. Points in path\n"
          "order (near each other) are answered several times faster than scattered ones.")
      .def_property_readonly("mesh_seconds", &FreeSpaceMesh::meshSeconds, "Time to mesh [s].");

  py::class_<Planner>(m, "PathPlanner",
                      "Fast Marching Square on one free space: the mesh, F1 and the speed are computed once\n"
                      "(in the constructor, GIL released); plan() then solves F2 from each goal. plan() may be\n"
                      "called from several threads (the C++ planner serialises the plans).")
      .def(py::init([](std::shared_ptr<FreeSpaceMesh> space, const py::object& options, const py::kwargs& kwargs) {
             const PlanningOptionsPy o = optionsFrom<PlanningOptionsPy>(options, kwargs, "PathPlanner");
             return released([&] { return std::make_unique<Planner>(std::move(space), o); });
           }),
           py::arg("space"), py::arg("options") = py::none(),
           "On a FreeSpaceMesh shared with other planners (options.mesh unused).")
      .def(py::init([](ArrayLike mask, const UnifiedCamera& camera, const py::object& options,
                       const py::kwargs& kwargs) {
             return makePlanner(mask, camera, optionsFrom<PlanningOptionsPy>(options, kwargs, "PathPlanner"));
           }),
           py::arg("mask"), py::arg("camera"), py::arg("options") = py::none(),
           "mask: H x W uint8 or bool, non-zero = free, the camera's image size (it is intersected\n"
           "with the mirror domain). Options as a PlanningOptions or keywords. Raises PlanningError\n"
           "(empty_free_space) or DataError.")
      .def(
          "plan",
          [](const Planner& p, const cv::Point2d& start, const cv::Point2d& goal, bool potential) -> py::object {
            cv::Mat F2;
            PlannedPath path = [&] {
              py::gil_scoped_release release;
              return potential ? p.get().plan(start, goal, F2) : p.get().plan(start, goal);
            }();
            if (!potential) return py::cast(std::move(path));
            return py::make_tuple(std::move(path), arrayFromMat(std::move(F2)));
          },
          py::arg("start"), py::arg("goal"), py::arg("potential") = false,
          "The safest path from start to goal (pixels): a Path, or (Path, F2) with potential=True,\n"
          "F2 an H x W float32 image. Raises PlanningError. Releases the GIL.")
      .def_property_readonly(
          "mesh", [](const Planner& p) -> const TriangleMesh& { return p.get().mesh(); },
          py::return_value_policy::reference_internal, "The mesh of the free space.")
      .def(
          "clearance_map",
          [](const Planner& p) {
            return arrayFromMat(released([&] { return p.get().clearanceMap(); }));
          },
          "F1 as an H x W float32 image (metric units, NaN outside the free space).")
      .def(
          "floor_clearance_map",
          [](const Planner& p) -> py::object {
            cv::Mat c;
            {
              py::gil_scoped_release release;
              c = p.get().floorClearanceMap();
            }
            if (c.empty()) return py::none();
            return arrayFromMat(std::move(c));
          },
          "The floor clearance in metres (H x W float32), None without floor_height.")
      .def_property_readonly(
          "space", [](const Planner& p) { return std::const_pointer_cast<FreeSpaceMesh>(p.get().space()); },
          "The FreeSpaceMesh planned on.")
      .def_property_readonly(
          "metric", [](const Planner& p) { return p.get().metric(); }, "The metric planned in (riemannian resolved).")
      .def_property_readonly(
          "saturation", [](const Planner& p) { return p.get().saturation(); }, "F1_sat used")
      .def_property_readonly(
          "setup_seconds", [](const Planner& p) { return p.get().setupSeconds(); }, "mesh, F1 and speed [s]");

  m.def(
      "plan_path",
      [](ArrayLike mask, const UnifiedCamera& camera, const cv::Point2d& start, const cv::Point2d& goal,
         const py::object& options, const py::kwargs& kwargs) {
        const MatArg mk = matArg(mask, "mask", maskSpec());
        const PlanningOptionsPy o = optionsFrom<PlanningOptionsPy>(options, kwargs, "plan_path");
        py::gil_scoped_release release;
        return planPath(mk.mat, camera, start, goal, o.get());
      },
      py::arg("mask"), py::arg("camera"), py::arg("start"), py::arg("goal"), py::arg("options") = py::none(),
      "One call: PathPlanner(mask, camera, options).plan(start, goal) (the C++ planPath; metric\n"
      "from the options, riemannian by default). Releases the GIL.");
  m.def(
      "plan",
      [](ArrayLike mask, const UnifiedCamera& camera, const cv::Point2d& start, const cv::Point2d& goal,
         const py::object& metric, const py::object& options, const py::kwargs& kwargs) {
        const MatArg mk = matArg(mask, "mask", maskSpec());
        PlanningOptionsPy o = optionsFrom<PlanningOptionsPy>(options, kwargs, "plan");
        if (!metric.is_none()) o.options.metric = metricArg(metric);
        py::gil_scoped_release release;
        return planPath(mk.mat, camera, start, goal, o.get());
      },
      py::arg("mask"), py::arg("camera"), py::arg("start"), py::arg("goal"), py::arg("metric") = "riemannian",
      py::arg("options") = py::none(), kPlanDoc);
}

}  // namespace catageo::python
