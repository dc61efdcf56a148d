// SPDX-License-Identifier: GPL-3.0-or-later
//
// catageo/calibration.hpp: calibration files (catageo, cv::omnidir, Kalibr).
#include "bindings.hpp"
#include "ndarray.hpp"

#include <catageo/calibration.hpp>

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

  m.def(
      "read_calibration",
      [](PathLike path, bool return_format) {
        const std::string p = pathArg(path);
        CalibrationFormat format{};
        UnifiedCamera camera = [&] {
          py::gil_scoped_release release;
          return readCalibration(p, &format);
        }();
        return withFormat(std::move(camera), format, return_format);
      },
      py::arg("path"), py::arg("return_format") = false,
      "Reads a calibration file: catageo's YAML, OpenCV cv::omnidir YAML/XML or a Kalibr camchain,\n"
      "detected from its fields. Returns a Camera, or (Camera, CalibrationFormat) with\n"
      "return_format=True. Raises IoError when the file cannot be read and DataError naming the\n"
      "file, the field and what is wrong when it is malformed.");
  m.def(
      "parse_calibration",
      [](const std::string& text, const std::string& source, bool return_format) {
        CalibrationFormat format{};
        UnifiedCamera camera = parseCalibration(text, source, &format);
        return withFormat(std::move(camera), format, return_format);
      },
      py::arg("text"), py::arg("source") = "<string>", py::arg("return_format") = false,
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
}

}  // namespace catageo::python
