// SPDX-License-Identifier: GPL-3.0-or-later
//
// catageo/freespace.hpp: the free space of a colour image.
#include "bindings.hpp"
#include "ndarray.hpp"

#include <catageo/freespace.hpp>

#include <pybind11/stl.h>

#include <memory>
#include <mutex>
#include <sstream>

namespace catageo::python {

namespace {

py::list polylines(const std::vector<std::vector<cv::Point2d>>& p) {
  return listOfPolylines(std::vector<std::vector<cv::Point2d>>(p));
}

// catageo.FreeSpaceExtractor: one thread at a time, as in C++.
struct Extractor {
  Extractor(const UnifiedCamera& camera, const FreeSpaceOptions& options) : fx(camera, options) {}
  FreeSpaceExtractor fx;
  std::mutex mutex;
};

FreeSpace extract(ArrayLike image, const UnifiedCamera& camera, const py::object& options, const py::kwargs& kwargs,
                  const char* function) {
  const MatArg img = matArg(image, "image", imageSpec());
  const FreeSpaceOptions o = optionsFrom<FreeSpaceOptions>(options, kwargs, function);
  py::gil_scoped_release release;
  return extractFreeSpace(img.mat, camera, o);
}

const char* const kExtractDoc =
    "The free space of a colour (or grey) image seen by `camera`: a colour structure-tensor\n"
    "fast-marching front from a ring around the blind spot, thresholded at the first valley of\n"
    "the colour distance's histogram. image: H x W or H x W x 3|4 (BGR, as OpenCV reads it),\n"
    "uint8, uint16 or float32, any strides, the calibration's size (else DataError). Options\n"
    "as a FreeSpaceOptions or its fields' keywords (threshold=..., hybrid_lambda=...).\n"
    "Returns a FreeSpace. Releases the GIL.";

}  // namespace

void bindFreeSpace(py::module_& m) {
  py::enum_<ColourMetric>(m, "ColourMetric", "The edge metric of free space.")
      .value("paper", ColourMetric::Paper, "Di Zenzo's tensor of the channels, as in the paper")
      .value("quasi_invariant", ColourMetric::QuasiInvariant,
             "photometric quasi-invariant derivatives (shadow-shading variant damped)");

  py::class_<FreeSpaceOptions>(m, "FreeSpaceOptions", "Options of free_space (keywords: the fields).")
      .def(py::init([](const py::kwargs& kwargs) {
        py::object o = py::cast(FreeSpaceOptions{});
        applyKeywords(o, kwargs, "FreeSpaceOptions");
        return o.cast<FreeSpaceOptions>();
      }))
      .def_readwrite("colour", &FreeSpaceOptions::colour,
                     "ColourMetricOptions of Gc (default: sigmas 1.5, epsilon 1e-8, scale 1, max_anisotropy 3)")
      .def_readwrite("colour_metric", &FreeSpaceOptions::colour_metric, "ColourMetric (quasi_invariant)")
      .def_readwrite("intensity_weight", &FreeSpaceOptions::intensity_weight,
                     "share of the shadow-shading direction in the quasi-invariant tensor (0.3)")
      .def_readwrite("appearance_weight", &FreeSpaceOptions::appearance_weight,
                     "cost per pixel of crossing what does not look like floor; < 0 automatic (-1)")
      .def_readwrite("appearance_scale", &FreeSpaceOptions::appearance_scale,
                     "scale of the floor likelihood's blur [px] (2)")
      .def_readwrite("texture_damping", &FreeSpaceOptions::texture_damping,
                     "edges between two floor-like sides cost this share of an edge (0.1)")
      .def_readwrite("non_floor_likelihood", &FreeSpaceOptions::non_floor_likelihood,
                     "below this floor likelihood pixels start the non-floor front too (0.05)")
      .def_readwrite("non_floor_appearance", &FreeSpaceOptions::non_floor_appearance,
                     "the non-floor front's share of appearance_weight (0)")
      .def_readwrite("competing_limit", &FreeSpaceOptions::competing_limit,
                     "with the competing front, the floor front also stops here (Dc units): what costs more to\n"
                     "reach is not free, even where no non-floor front got first (0.3)")
      .def_readwrite("median_size", &FreeSpaceOptions::median_size,
                     "median filter before the edges [px, odd]; 0 or 1 = none (5)")
      .def_readwrite("competing_front", &FreeSpaceOptions::competing_front,
                     "a non-floor front from above the horizon: 1 on, 0 off, -1 automatic (-1)")
      .def_readwrite("margin", &FreeSpaceOptions::margin, "free space ends this far inside the boundary [px] (1)")
      .def_readwrite("working_scale", &FreeSpaceOptions::working_scale,
                     "the fronts run on the image scaled by this, in (0, 1], distances interpolated back to\n"
                     "full resolution for the outline; 0 = automatic: the mirror's radius at about 160 px (0)")
      .def_readwrite("first_pass_scale", &FreeSpaceOptions::first_pass_scale,
                     "with the floor model, the first pass (which teaches the model) runs at this share of the\n"
                     "working resolution, in (0, 1]; 1 = the working resolution (0.5)")
      .def_readwrite("floor_likelihood_map", &FreeSpaceOptions::floor_likelihood_map,
                     "hand out FreeSpace.floor_likelihood at full resolution; False leaves it None, for\n"
                     "callers that never read it: the free space is the same (True)")
      .def_readwrite("hybrid_lambda", &FreeSpaceOptions::hybrid_lambda,
                     "> 0: the hybrid metric Gs + lambda T instead of Gc (0)")
      .def_readwrite("seed_margin", &FreeSpaceOptions::seed_margin, "seed ring radius beyond the blind spot [px] (4)")
      .def_readwrite("threshold", &FreeSpaceOptions::threshold, "Dc threshold; 0 = automatic (0)")
      .def_readwrite("max_distance", &FreeSpaceOptions::max_distance,
                     "the front stops here (Dc units); the rest is not free (3)")
      .def_readwrite("morphology_radius", &FreeSpaceOptions::morphology_radius,
                     "opening and closing radius [px]; 0 = none (2)")
      .def_readwrite("min_hole_area", &FreeSpaceOptions::min_hole_area, "smaller holes are filled [px^2] (30)")
      .def_readwrite("polygon_tolerance", &FreeSpaceOptions::polygon_tolerance,
                     "simplification of the outlines [px], <= 1 (0.5)")
      .def("__repr__", [](const FreeSpaceOptions& o) {
        std::ostringstream s;
        s << "FreeSpaceOptions(colour_metric=" << toString(o.colour_metric) << ", hybrid_lambda=" << o.hybrid_lambda << ", seed_margin=" << o.seed_margin
          << ", threshold=" << o.threshold << ", max_distance=" << o.max_distance
          << ", morphology_radius=" << o.morphology_radius << ", min_hole_area=" << o.min_hole_area
          << ", polygon_tolerance=" << o.polygon_tolerance << ", margin=" << o.margin
          << ", working_scale=" << o.working_scale << ", first_pass_scale=" << o.first_pass_scale
          << ", floor_likelihood_map=" << (o.floor_likelihood_map ? "True" : "False") << ")";
        return s.str();
      });

  py::enum_<ThresholdMethod>(m, "ThresholdMethod", "How the free-space threshold was chosen.")
      .value("given", ThresholdMethod::Given, "FreeSpaceOptions.threshold")
      .value("valley", ThresholdMethod::Valley, "the first valley of the Dc histogram after the floor's peak")
      .value("otsu", ThresholdMethod::Otsu, "no valley: Otsu's split of the reached distances")
      .value("competing_fronts", ThresholdMethod::CompetingFronts,
             "no threshold: each pixel to the first of the floor and non-floor fronts");

  py::class_<ThresholdChoice>(m, "ThresholdChoice", "A threshold of Dc and how it was found.")
      .def_readonly("threshold", &ThresholdChoice::threshold, "the threshold")
      .def_readonly("method", &ThresholdChoice::method, "ThresholdMethod")
      .def_readonly("confidence", &ThresholdChoice::confidence,
                    "how clearly it separates floor from the rest, in [0, 1]")
      .def("__repr__", [](const ThresholdChoice& c) {
        std::ostringstream s;
        s << "ThresholdChoice(threshold=" << c.threshold << ", method=" << toString(c.method)
          << ", confidence=" << c.confidence << ")";
        return s.str();
      });

  py::class_<FreeSpace>(m, "FreeSpace", "The free space of one image (mask and distance share the result's memory).")
      .def_property_readonly(
          "mask", [](const FreeSpace& f) { return arrayFromMat(f.mask); }, "H x W uint8, 255 = free")
      .def_property_readonly(
          "distance", [](const FreeSpace& f) { return arrayFromMat(f.distance); },
          "H x W float32 colour distance Dc, NaN where not computed")
      .def_readonly("threshold", &FreeSpace::threshold, "the Dc threshold used")
      .def_readonly("threshold_method", &FreeSpace::threshold_method, "ThresholdMethod: how it was chosen")
      .def_readonly("confidence", &FreeSpace::confidence,
                    "how clearly the threshold separates floor from the rest, in [0, 1]")
      .def_readonly("warnings", &FreeSpace::warnings, "what a user should know (a list of str)")
      .def_property_readonly(
          "floor_likelihood",
          [](const FreeSpace& f) -> py::object {
            if (f.floor_likelihood.empty()) return py::none();
            return arrayFromMat(f.floor_likelihood);
          },
          "H x W float32 floor likelihood in [0, 1] when the appearance model is on, else None")
      .def_property_readonly(
          "non_floor_distance",
          [](const FreeSpace& f) -> py::object {
            if (f.non_floor_distance.empty()) return py::none();
            return arrayFromMat(f.non_floor_distance);
          },
          "H x W float32 distance of the non-floor front (NaN where not computed) when on, else None")
      .def_readonly("seeds_used", &FreeSpace::seeds_used, "seed-ring pixels used")
      .def_readonly("seeds_dropped", &FreeSpace::seeds_dropped, "seed-ring pixels dropped as not floor-like")
      .def_property_readonly(
          "outlines", [](const FreeSpace& f) { return polylines(f.outlines); },
          "outer boundaries: a list of N x 2 arrays [px]")
      .def_property_readonly(
          "holes", [](const FreeSpace& f) { return polylines(f.holes); },
          "obstacles inside them: a list of N x 2 arrays [px]")
      .def_readonly("seconds", &FreeSpace::seconds, "wall time of the extraction")
      .def("__repr__", [](const FreeSpace& f) {
        std::ostringstream s;
        s << "FreeSpace(" << cv::countNonZero(f.mask) << " free pixels, threshold=" << f.threshold << ", "
          << f.outlines.size() << " outlines, " << f.holes.size() << " holes)";
        return s.str();
      });

  py::class_<Extractor>(m, "FreeSpaceExtractor",
                        "Free space frame after frame for one camera: the domain, the seed ring and the\n"
                        "solver's buffers are made once. Calls on one extractor are serialised; one per\n"
                        "thread for parallel frames.")
      .def(py::init([](const UnifiedCamera& camera, const py::object& options, const py::kwargs& kwargs) {
             const FreeSpaceOptions o = optionsFrom<FreeSpaceOptions>(options, kwargs, "FreeSpaceExtractor");
             return released([&] { return std::make_unique<Extractor>(camera, o); });
           }),
           py::arg("camera"), py::arg("options") = py::none(),
           "Options as a FreeSpaceOptions or its fields' keywords; InvalidArgument for bad ones.")
      .def_property_readonly(
          "camera", [](const Extractor& e) { return e.fx.camera(); }, "The camera (a copy).")
      .def_property_readonly(
          "options", [](const Extractor& e) { return e.fx.options(); }, "The FreeSpaceOptions (a copy).")
      .def(
          "extract",
          [](Extractor& e, ArrayLike image) {
            const MatArg img = matArg(image, "image", imageSpec());
            return released([&] {
              std::lock_guard<std::mutex> lock(e.mutex);
              return e.fx.extract(img.mat);
            });
          },
          py::arg("image"),
          "The free space of an image (as for free_space) of the calibration's size. Releases the GIL.");

  m.def(
      "free_space",
      [](ArrayLike image, const UnifiedCamera& camera, const py::object& options, const py::kwargs& kwargs) {
        return extract(image, camera, options, kwargs, "free_space");
      },
      py::arg("image"), py::arg("camera"), py::arg("options") = py::none(), kExtractDoc);
  m.def(
      "extract_free_space",
      [](ArrayLike image, const UnifiedCamera& camera, const py::object& options, const py::kwargs& kwargs) {
        return extract(image, camera, options, kwargs, "extract_free_space");
      },
      py::arg("image"), py::arg("camera"), py::arg("options") = py::none(), "free_space under its C++ name.");
  m.def(
      "choose_threshold",
      [](ArrayLike distance, double max_distance) {
        const MatArg d = matArg(distance, "distance", floatMapSpec());
        return released([&] { return chooseThreshold(d.mat, max_distance); });
      },
      py::arg("distance"), py::arg("max_distance"),
      "The automatic threshold of the finite values of Dc up to max_distance, and how it was\n"
      "found: the first valley of their histogram after its main peak, or Otsu's split.");
  m.def(
      "automatic_threshold",
      [](ArrayLike distance, double max_distance) {
        const MatArg d = matArg(distance, "distance", floatMapSpec());
        py::gil_scoped_release release;
        return automaticThreshold(d.mat, max_distance);
      },
      py::arg("distance"), py::arg("max_distance"),
      "choose_threshold(distance, max_distance).threshold.");
  m.def(
      "mask_iou",
      [](ArrayLike a, ArrayLike b, ArrayLike domain) {
        const MatArg ma = matArg(a, "a", maskSpec()), mb = matArg(b, "b", maskSpec());
        const MatArg md = optionalMatArg(domain, "domain", maskSpec());
        py::gil_scoped_release release;
        if (md.mat.empty()) return maskIoU(ma.mat, mb.mat);
        return maskIoU(ma.mat, mb.mat, md.mat);
      },
      py::arg("a"), py::arg("b"), py::arg("domain") = py::none(),
      "Intersection over union of two masks (non-zero = in), over `domain` when given.");
}

}  // namespace catageo::python
