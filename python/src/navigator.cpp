// SPDX-License-Identifier: GPL-3.0-or-later
//
// catageo/navigator.hpp: the whole method, frame after frame, for one camera.
#include "bindings.hpp"
#include "exceptions.hpp"
#include "ndarray.hpp"
#include "options.hpp"

#include <catageo/navigator.hpp>

#include <memory>
#include <mutex>
#include <sstream>

namespace catageo::python {

namespace {

// catageo.NavigatorOptions: NavigatorOptions with its planners' and mesh's
// options as the Python option classes (which hold the size metrics).
struct NavigatorOptionsPy {
  NavigatorOptionsPy() {
    const NavigatorOptions o;
    free_space = o.free_space;
    compare_euclidean = o.compare_euclidean;
    mesh.options = o.mesh;
  }
  FreeSpaceOptions free_space;
  PlanningOptionsPy riemannian, euclidean;
  bool compare_euclidean = true;
  CdtOptionsPy mesh;
  /// Valid while this object lives and is not moved (the size metrics).
  NavigatorOptions get() const {
    NavigatorOptions o;
    o.free_space = free_space;
    o.riemannian = riemannian.get();
    o.euclidean = euclidean.get();
    o.compare_euclidean = compare_euclidean;
    o.mesh = mesh.get();
    return o;
  }
};

// catageo.Navigator: one thread at a time, as in C++ (calls are serialised).
struct Nav {
  Nav(const UnifiedCamera& camera, const NavigatorOptionsPy& o) : options(o), navigator(camera, options.get()) {}
  NavigatorOptionsPy options;  // owns the size metrics while the navigator lives
  Navigator navigator;
  std::mutex mutex;
};

template <class F>
auto lockedNav(Nav& n, F f) {
  py::gil_scoped_release release;
  std::lock_guard<std::mutex> lock(n.mutex);
  return f(n.navigator);
}

py::object spaceOf(const NavigationFrame& f) {
  if (!f.space) return py::none();
  return py::cast(std::const_pointer_cast<FreeSpaceMesh>(f.space));
}

}  // namespace

void bindNavigator(py::module_& m) {
  py::class_<NavigatorOptionsPy>(m, "NavigatorOptions", "Options of the Navigator (keywords: the fields).")
      .def(py::init([](const py::kwargs& kwargs) {
        py::object o = py::cast(NavigatorOptionsPy{});
        applyKeywords(o, kwargs, "NavigatorOptions");
        return o.cast<NavigatorOptionsPy>();
      }))
      .def_readwrite("free_space", &NavigatorOptionsPy::free_space, "FreeSpaceOptions of each frame's free space")
      .def_readwrite("riemannian", &NavigatorOptionsPy::riemannian,
                     "PlanningOptions of the Riemannian planner (the floor metric when the calibration has\n"
                     "floor_height, else the sphere metric); its floor_radius is also the shared mesh's, its\n"
                     "mesh is unused (see mesh)")
      .def_readwrite("euclidean", &NavigatorOptionsPy::euclidean,
                     "PlanningOptions of the Euclidean planner of the paper's comparison (its metric is set\n"
                     "to euclidean); it shares the Riemannian planner's mesh")
      .def_readwrite("compare_euclidean", &NavigatorOptionsPy::compare_euclidean,
                     "plan the Euclidean path too (True)")
      .def_readwrite("mesh", &NavigatorOptionsPy::mesh,
                     "CdtOptions of the free space's mesh that both planners share (max_edge 8, lattice seeds)")
      .def("__repr__", [](const NavigatorOptionsPy& o) {
        std::ostringstream s;
        s << "NavigatorOptions(riemannian.metric=" << toString(o.riemannian.options.metric)
          << ", compare_euclidean=" << (o.compare_euclidean ? "True" : "False")
          << ", mesh.max_edge=" << o.mesh.options.max_edge << ")";
        return s.str();
      });

  py::class_<NavigationFrame> frame(m, "NavigationFrame",
                                    "What one frame gave: its free space, the mesh of it and both paths. The\n"
                                    "members are views of the frame (they keep it alive).");
  py::class_<NavigationFrame::Seconds>(frame, "Seconds", "Wall times of a frame's steps [s].")
      .def_readonly("free_space", &NavigationFrame::Seconds::free_space, "free space")
      .def_readonly("mesh", &NavigationFrame::Seconds::mesh, "the CGAL mesh of the free space")
      .def_readonly("riemannian", &NavigationFrame::Seconds::riemannian, "the Riemannian planner")
      .def_readonly("euclidean", &NavigationFrame::Seconds::euclidean, "the Euclidean planner (0 when off)")
      .def_readonly("total", &NavigationFrame::Seconds::total, "the whole frame")
      .def("__repr__", [](const NavigationFrame::Seconds& t) {
        std::ostringstream s;
        s << "NavigationFrame.Seconds(free_space=" << t.free_space << ", mesh=" << t.mesh
          << ", riemannian=" << t.riemannian << ", euclidean=" << t.euclidean << ", total=" << t.total << ")";
        return s.str();
      });
  frame.def_readonly("free_space", &NavigationFrame::free_space, "The frame's FreeSpace.")
      .def_property_readonly("space", &spaceOf,
                             "The FreeSpaceMesh both planners planned on (its mesh and clearances), None when\n"
                             "the free space could not be meshed.")
      .def_readonly("riemannian", &NavigationFrame::riemannian, "The Riemannian Path.")
      .def_readonly("euclidean", &NavigationFrame::euclidean,
                    "The Euclidean Path; without points when compare_euclidean is off.")
      .def_readonly("seconds", &NavigationFrame::seconds, "NavigationFrame.Seconds: the steps' wall times.")
      .def("__repr__", [](const NavigationFrame& f) {
        std::ostringstream s;
        s << "NavigationFrame(" << cv::countNonZero(f.free_space.mask) << " free pixels, riemannian "
          << f.riemannian.pixels.size() << " points, euclidean " << f.euclidean.pixels.size()
          << " points, total " << f.seconds.total << " s)";
        return s.str();
      });

  // A PlanningError raised by Navigator.process carries the frame so far.
  py::reinterpret_borrow<py::object>(planningErrorType()).attr("frame") = py::none();

  py::class_<Nav>(m, "Navigator",
                  "The whole method, frame after frame, for one camera: free space, one CGAL mesh of it,\n"
                  "Riemannian and Euclidean Fast Marching Square, both paths. What depends on the camera\n"
                  "alone (the image domain, the seed ring, what lies above the horizon, the working\n"
                  "resolution, the solvers' buffers) is made once, in the constructor. Calls on one\n"
                  "navigator are serialised; one navigator per thread for frames in parallel.")
      .def(py::init([](const UnifiedCamera& camera, const py::object& options, const py::kwargs& kwargs) {
             const NavigatorOptionsPy o = optionsFrom<NavigatorOptionsPy>(options, kwargs, "Navigator");
             return released([&] { return std::make_unique<Nav>(camera, o); });
           }),
           py::arg("camera"), py::arg("options") = py::none(),
           "Options as a NavigatorOptions or its fields' keywords. Raises InvalidArgument for bad\n"
           "options, DataError when the camera leaves no seed ring around its footprint. Releases\n"
           "the GIL.")
      .def_property_readonly(
          "camera", [](const Nav& n) { return n.navigator.camera(); }, "The camera (a copy).")
      .def_property_readonly(
          "options",
          [](const Nav& n) {
            NavigatorOptionsPy o = n.options;
            o.euclidean.options.metric = n.navigator.options().euclidean.metric;
            return o;
          },
          "The NavigatorOptions (a copy; the Euclidean planner's metric is euclidean).")
      .def(
          "free_space",
          [](Nav& n, ArrayLike image) {
            const MatArg img = matArg(image, "image", imageSpec());
            return lockedNav(n, [&](Navigator& nav) { return nav.freeSpace(img.mat); });
          },
          py::arg("image"), "The free space of one frame (as FreeSpaceExtractor.extract). Releases the GIL.")
      .def(
          "process",
          [](Nav& n, ArrayLike image, const cv::Point2d& start, const cv::Point2d& goal) {
            const MatArg img = matArg(image, "image", imageSpec());
            auto frame = std::make_unique<NavigationFrame>();
            try {
              lockedNav(n, [&](Navigator& nav) { nav.process(img.mat, start, goal, *frame); });
            } catch (const PlanningError& e) {
              raise(planningErrorType(), e, {{"reason", py::cast(e.reason())}, {"frame", py::cast(std::move(frame))}});
              throw py::error_already_set();
            }
            return frame;
          },
          py::arg("image"), py::arg("start"), py::arg("goal"),
          "The whole method on one frame (image as for free_space, start and goal pixels (x, y); a\n"
          "plan may start at robot_pixel(camera)): a NavigationFrame. Raises DataError for an image\n"
          "that does not match the calibration, and PlanningError when there is no path; that\n"
          "error's `frame` is the NavigationFrame so far: its free_space (and its space, unless the\n"
          "free space was empty) are filled, the paths are not. Releases the GIL.");
}

}  // namespace catageo::python
