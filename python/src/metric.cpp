// SPDX-License-Identifier: GPL-3.0-or-later
//
// catageo/metric.hpp: Riemannian metric fields on the image plane.
#include "bindings.hpp"
#include "ndarray.hpp"

#include <catageo/error.hpp>
#include <catageo/metric.hpp>

#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <memory>
#include <sstream>

namespace catageo::python {

namespace {

// structureTensor takes 8U, 16U, 32F and 64F images of 1 to 4 channels.
const ArraySpec& colourImageSpec() {
  static const ArraySpec spec{{CV_8U, CV_16U, CV_32F, CV_64F}, {1, 2, 3, 4}, false, 1};
  return spec;
}

const ArraySpec& tensorSpec() {
  static const ArraySpec spec{{CV_32F, CV_64F}, {3}, false, 1};
  return spec;
}

// A Python callable f(x, y) -> 2 x 2 matrix or None as a metric. The
// library may evaluate it with the GIL released: each call takes it back.
MetricField metricFromCallable(py::function f) {
  std::shared_ptr<py::function> held(new py::function(std::move(f)), [](py::function* p) {
    py::gil_scoped_acquire gil;
    delete p;
  });
  return MetricField::fromFunction([held](const cv::Point2d& u, cv::Matx22d& G) {
    py::gil_scoped_acquire gil;
    const py::object r = (*held)(u.x, u.y);
    if (r.is_none()) return false;
    if (!py::detail::loadNumbers(r, G.val, 2, 2, "the metric function's result: a 2 x 2 matrix"))
      throw InvalidArgument("MetricField.from_function: f(x, y) must return a 2 x 2 matrix or None");
    return true;
  });
}

}  // namespace

void bindMetric(py::module_& m) {
  py::class_<StructureTensorOptions>(m, "StructureTensorOptions",
                                     "Parameters of the colour structure tensor T = K_rho * sum_i grad I_i grad I_i^T.\n"
                                     "Channels are scaled to [0, 1] (uint8 / 255, uint16 / 65535, floats as they are).")
      .def(py::init([](double g, double i) { return StructureTensorOptions{g, i}; }),
           py::arg("gradient_sigma") = 1.0, py::arg("integration_sigma") = 1.5)
      .def_readwrite("gradient_sigma", &StructureTensorOptions::gradient_sigma,
                     "Gaussian derivative scale [px]; 0 = 3x3 Sobel / 8")
      .def_readwrite("integration_sigma", &StructureTensorOptions::integration_sigma,
                     "K_rho smoothing scale [px]; 0 = none")
      .def("__repr__", [](const StructureTensorOptions& o) {
        std::ostringstream s;
        s << "StructureTensorOptions(gradient_sigma=" << o.gradient_sigma
          << ", integration_sigma=" << o.integration_sigma << ")";
        return s.str();
      });

  py::class_<ColourMetricOptions>(m, "ColourMetricOptions",
                                  "Parameters of the colour metric Gc = scale k1 v1 v1^T + max(epsilon, k1 / a^2) I.")
      .def(py::init([](const StructureTensorOptions& t, double eps, double scale, double a) {
             return ColourMetricOptions{t, eps, scale, a};
           }),
           py::arg("tensor") = StructureTensorOptions{}, py::arg("epsilon") = 1e-4, py::arg("scale") = 1.0,
           py::arg("max_anisotropy") = 0.0)
      .def_readwrite("tensor", &ColourMetricOptions::tensor, "StructureTensorOptions")
      .def_readwrite("epsilon", &ColourMetricOptions::epsilon, "isotropic floor, keeps Gc positive definite")
      .def_readwrite("scale", &ColourMetricOptions::scale, "multiplies k1 (the cost of crossing an edge)")
      .def_readwrite("max_anisotropy", &ColourMetricOptions::max_anisotropy,
                     "largest ratio a of the costs across and along an edge; 0 = no bound")
      .def("__repr__", [](const ColourMetricOptions& o) {
        std::ostringstream s;
        s << "ColourMetricOptions(tensor=StructureTensorOptions(gradient_sigma=" << o.tensor.gradient_sigma
          << ", integration_sigma=" << o.tensor.integration_sigma << "), epsilon=" << o.epsilon
          << ", scale=" << o.scale << ", max_anisotropy=" << o.max_anisotropy << ")";
        return s.str();
      });

  py::class_<MetricField>(m, "MetricField",
                          "A field of symmetric positive-definite 2 x 2 tensors G(u) over the image plane, in\n"
                          "pixel coordinates: a curve c has length integral sqrt(c'^T G(c) c') dt. Immutable\n"
                          "and cheap to copy; combinations are evaluated lazily.")
      .def_static("euclidean", &MetricField::euclidean, "G = I: lengths in pixels, defined everywhere.")
      .def_static("constant", &MetricField::constant, py::arg("G"),
                  "A constant metric G (2 x 2; InvalidArgument unless symmetric positive definite).")
      .def_static("sphere", &MetricField::sphere, py::arg("camera"),
                  "The sphere pullback Gs = J^T J, J = ds/du (closed form, distortion chained in),\n"
                  "defined where the camera lifts; lengths in radians of view angle.")
      .def_static(
          "floor",
          [](const UnifiedCamera& camera, const std::optional<FloorPlane>& floor) {
            return MetricField::floor(camera, floor ? *floor : FloorPlane::of(camera));
          },
          py::arg("camera"), py::arg("floor") = py::none(),
          "The floor metric Gf = J^T J, J = dX/du, defined below the horizon within\n"
          "floor.max_radius (floor: by default FloorPlane.of(camera)); lengths in metres.")
      .def_static(
          "from_samples",
          [](ArrayLike tensors) {
            const MatArg t = matArg(tensors, "tensors", tensorSpec());
            py::gil_scoped_release release;
            return MetricField::fromSamples(t.mat);
          },
          py::arg("tensors"),
          "Per-pixel samples: an H x W x 3 float32 or float64 array of (g11, g12, g22), bilinear\n"
          "between pixel centres, undefined where a sample is NaN or beyond the outer pixel centres.\n"
          "The samples are copied.")
      .def_static("from_function", &metricFromCallable, py::arg("f"),
                  "Any function of the pixel position: f(x, y) returns G as a 2 x 2 matrix, or None\n"
                  "outside its domain. Called once per evaluation (with the GIL): slow, for experiments.")
      .def_static(
          "colour",
          [](ArrayLike image, const std::optional<ColourMetricOptions>& options) {
            const MatArg img = matArg(image, "image", colourImageSpec());
            py::gil_scoped_release release;
            return MetricField::colour(img.mat, options.value_or(ColourMetricOptions{}));
          },
          py::arg("image"), py::arg("options") = py::none(),
          "The colour metric Gc of an image (uint8, uint16, float32 or float64; 1 to 4 channels).")
      .def_static(
          "hybrid",
          [](const UnifiedCamera& camera, ArrayLike image, double lambda,
             const std::optional<StructureTensorOptions>& options) {
            const MatArg img = matArg(image, "image", colourImageSpec());
            py::gil_scoped_release release;
            return MetricField::hybrid(camera, img.mat, lambda, options.value_or(StructureTensorOptions{}));
          },
          py::arg("camera"), py::arg("image"), py::arg("lambda_"), py::arg("options") = py::none(),
          "The hybrid Gs + lambda_ T of the sphere geometry and the raw colour structure tensor T.")
      .def(
          "scaled_by_speed",
          [](const MetricField& g, ArrayLike speed) {
            const MatArg w = matArg(speed, "speed", floatMapSpec());
            py::gil_scoped_release release;
            return g.scaledBySpeed(w.mat);
          },
          py::arg("speed"),
          "G / W^2 for a speed field W (H x W float32 or float64, bilinear, W > 0 where used): a\n"
          "step costs its length divided by the local speed. The speeds are copied.")
      .def("scaled", &MetricField::scaled, py::arg("c"), "c G for c > 0.")
      .def("__add__", &MetricField::operator+, py::arg("other"), "The sum of two metrics, defined where both are.")
      .def(
          "evaluate",
          [](const MetricField& g, const cv::Point2d& u) -> py::object {
            cv::Matx22d G;
            if (!g.evaluate(u, G)) return py::none();
            return py::cast(G);
          },
          py::arg("u"), "G(u) as a 2 x 2 array, or None outside the field's domain.")
      .def(
          "at",
          [](const MetricField& g, ArrayLike uv) {
            return mapPoints<2, 4>(uv, "uv", [&](const double* u, double* G, double*) {
              cv::Matx22d M;
              if (!g.evaluate({u[0], u[1]}, M)) return false;
              std::copy(M.val, M.val + 4, G);
              return true;
            }, false, {2, 2});
          },
          py::arg("uv"), "G at pixels: 2 x 2 for one (x, y), N x 2 x 2 for N x 2; NaN outside the domain.")
      .def(
          "sample",
          [](const MetricField& g, cv::Size size) {
            return arrayFromMat(released([&] { return g.sample(size); }));
          },
          py::arg("size"), "G at every pixel centre of an image of size (width, height): H x W x 3 float64\n"
                           "(g11, g12, g22), NaN outside.");

  m.def(
      "structure_tensor",
      [](ArrayLike image, const std::optional<StructureTensorOptions>& options) {
        const MatArg img = matArg(image, "image", colourImageSpec());
        return arrayFromMat(released([&] { return structureTensor(img.mat, options.value_or(StructureTensorOptions{})); }));
      },
      py::arg("image"), py::arg("options") = py::none(),
      "Di Zenzo's colour structure tensor of an image: H x W x 3 float64 (t11, t12, t22).");
  m.def(
      "colour_metric_from_tensor",
      [](ArrayLike tensor, double epsilon, double scale, double max_anisotropy) {
        MatArg t = matArg(tensor, "tensor", tensorSpec());
        cv::Mat G;
        {
          py::gil_scoped_release release;
          cv::Mat T64;
          t.mat.convertTo(T64, CV_64F);
          G = colourMetricFromTensor(T64, epsilon, scale, max_anisotropy);
        }
        return arrayFromMat(std::move(G));
      },
      py::arg("tensor"), py::arg("epsilon"), py::arg("scale") = 1.0, py::arg("max_anisotropy") = 0.0,
      "Gc = scale k1 v1 v1^T + max(epsilon, scale k1 / a^2) I from a structure tensor (H x W x 3);\n"
      "a = max_anisotropy, 0 = no bound.");
  m.def(
      "metric_length",
      [](const MetricField& metric, ArrayLike polyline) {
        const PointsArg p = pointsArg(polyline, "polyline", 2);
        py::gil_scoped_release release;
        return metricLength(metric, p.mat);
      },
      py::arg("metric"), py::arg("polyline"),
      "The metric length of a polyline (N x 2 pixels), by 3-point Gauss-Legendre on pieces of at\n"
      "most a pixel; inf when any quadrature point is outside the domain.");
  m.def("sphere_angle", &sphereAngle, py::arg("camera"), py::arg("u1"), py::arg("u2"),
        "The great-circle angle [rad] between the rays of two pixels, NaN where either does not\n"
        "lift: the exact sphere-metric distance.");
  m.def("floor_distance", &floorDistance, py::arg("camera"), py::arg("floor"), py::arg("u1"), py::arg("u2"),
        "The Euclidean distance [m] between the floor points of two pixels, NaN where either is not\n"
        "on the floor: the exact floor-metric distance.");
}

}  // namespace catageo::python
