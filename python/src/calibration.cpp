// SPDX-License-Identifier: GPL-3.0-or-later
//
// catageo/calibration.hpp: calibration files (catageo, cv::omnidir, Kalibr).
#include "bindings.hpp"
#include "ndarray.hpp"

#include <catageo/calibration.hpp>

#include <sstream>

namespace catageo::python {

namespace {

py::object withFormat(UnifiedCamera camera, CalibrationFormat format, bool return_format) {
  if (!return_format) return py::cast(std::move(camera));
  return py::make_tuple(std::move(camera), format);
}

}  // namespace

void bindCalibration(py::module_& m) {
  py::enum_<CalibrationFormat>(m, "CalibrationFormat", "The format a calibration file was read in.")
      .value("catageo", CalibrationFormat::Catageo)
      .value("opencv_omnidir", CalibrationFormat::OpenCVOmnidir)
      .value("kalibr", CalibrationFormat::Kalibr);

  py::class_<CalibrationOptions>(m, "CalibrationOptions",
                                 "Which camera of a calibration file to read (keywords: the fields).")
      .def(py::init([](const py::kwargs& kwargs) {
        py::object o = py::cast(CalibrationOptions{});
        applyKeywords(o, kwargs, "CalibrationOptions");
        return o.cast<CalibrationOptions>();
      }))
      .def_readwrite("camera", &CalibrationOptions::camera,
                     "the camera of a Kalibr camchain ('cam0', 'cam1', ...): needed when the file has\n"
                     "several, refused for the other formats (one camera each); '' = the only one")
      .def("__repr__", [](const CalibrationOptions& o) {
        return "CalibrationOptions(camera=" + py::repr(py::str(o.camera)).cast<std::string>() + ")";
      });

  m.def(
      "read_calibration",
      [](PathLike path, bool return_format, const py::object& options, const py::kwargs& kwargs) {
        const std::string p = pathArg(path);
        const CalibrationOptions o = optionsFrom<CalibrationOptions>(options, kwargs, "read_calibration");
        CalibrationFormat format{};
        UnifiedCamera camera = released([&] { return readCalibration(p, o, &format); });
        return withFormat(std::move(camera), format, return_format);
      },
      py::arg("path"), py::arg("return_format") = false, py::arg("options") = py::none(),
      "Reads a calibration file: catageo's YAML, OpenCV cv::omnidir YAML/XML or a Kalibr camchain,\n"
      "detected from its fields. Returns a Camera, or (Camera, CalibrationFormat) with\n"
      "return_format=True. camera='cam1' (or options=CalibrationOptions(camera=...)) names the\n"
      "camera of a camchain with several. Raises IoError when the file cannot be read and\n"
      "DataError naming the file, the field and what is wrong when it is malformed, or when its\n"
      "parameters make no usable camera. Files over 1 MiB are refused unread.");
  m.def(
      "parse_calibration",
      [](const std::string& text, const std::string& source, bool return_format, const py::object& options,
         const py::kwargs& kwargs) {
        const CalibrationOptions o = optionsFrom<CalibrationOptions>(options, kwargs, "parse_calibration");
        CalibrationFormat format{};
        UnifiedCamera camera = released([&] { return parseCalibration(text, source, o, &format); });
        return withFormat(std::move(camera), format, return_format);
      },
      py::arg("text"), py::arg("source") = "<string>", py::arg("return_format") = false,
      py::arg("options") = py::none(),
      "read_calibration from text; `source` names it in error messages.");
  m.def("format_calibration", &formatCalibration, py::arg("camera"),
        "The camera in catageo's own YAML format (a str).");
  m.def(
      "write_calibration",
      [](PathLike path, const UnifiedCamera& camera, bool overwrite) {
        const std::string p = pathArg(path);
        py::gil_scoped_release release;
        writeCalibration(p, camera, overwrite);
      },
      py::arg("path"), py::arg("camera"), py::arg("overwrite") = true,
      "Writes the camera in catageo's own format, atomically (temporary file and rename). With\n"
      "overwrite=False an existing file is an IoError and is left alone.");

  py::class_<MirrorFit>(m, "MirrorFit",
                        "The mirror's circles as an image shows them: the rim (the mirror's outer edge) and the\n"
                        "central blind spot (the camera's own reflection), about one centre.")
      .def_readonly("centre", &MirrorFit::centre, "the rim's centre (x, y) [px]")
      .def_readonly("rim_radius", &MirrorFit::rim_radius, "[px]")
      .def_readonly("blind_radius", &MirrorFit::blind_radius, "[px], 0 when no blind spot stands out")
      .def_readonly("rim_support", &MirrorFit::rim_support,
                    "share of the rim's circumference with an edge on it, in [0, 1]")
      .def_readonly("blind_contrast", &MirrorFit::blind_contrast,
                    "the blind spot's edge strength against the mean edge strength")
      .def("__repr__", [](const MirrorFit& f) {
        std::ostringstream s;
        s << "MirrorFit(centre=(" << f.centre.x << ", " << f.centre.y << "), rim_radius=" << f.rim_radius
          << ", blind_radius=" << f.blind_radius << ", rim_support=" << f.rim_support
          << ", blind_contrast=" << f.blind_contrast << ")";
        return s.str();
      });

  m.def(
      "fit_mirror",
      [](ArrayLike image) {
        const MatArg img = matArg(image, "image", imageSpec());
        return released([&] { return fitMirror(img.mat); });
      },
      py::arg("image"),
      "Fits the rim circle (strong edges on a large circle, which may run off the image) and the\n"
      "blind spot (the strongest circular edge about the rim's centre within 45 % of its radius)\n"
      "of a catadioptric image (H x W or H x W x 3|4, uint8, uint16 or float32): a MirrorFit, for\n"
      "calibrations that carry no radii (OpenCV omnidir, Kalibr) and for checking a principal\n"
      "point. Raises DataError when the image shows no circle it can trust. Releases the GIL.");
}

}  // namespace catageo::python
