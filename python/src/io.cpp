// SPDX-License-Identifier: GPL-3.0-or-later
//
// catageo/io.hpp: atomic writes and images read within the size limits.
// installInterruptCleanup is not bound: it replaces the SIGINT handler
// through which Python raises KeyboardInterrupt.
#include "bindings.hpp"
#include "ndarray.hpp"

#include <catageo/io.hpp>

#include <opencv2/imgcodecs.hpp>

namespace catageo::python {

namespace {

const ArraySpec& writableImageSpec() {
  static const ArraySpec spec{{CV_8U, CV_16U, CV_32F, CV_64F}, {1, 3, 4}, true, 1};
  return spec;
}

}  // namespace

void bindIo(py::module_& m) {
  m.attr("IMREAD_UNCHANGED") = static_cast<int>(cv::IMREAD_UNCHANGED);
  m.attr("IMREAD_GRAYSCALE") = static_cast<int>(cv::IMREAD_GRAYSCALE);
  m.attr("IMREAD_COLOR") = static_cast<int>(cv::IMREAD_COLOR);
  m.attr("IMREAD_ANYDEPTH") = static_cast<int>(cv::IMREAD_ANYDEPTH);
  m.attr("IMREAD_ANYCOLOR") = static_cast<int>(cv::IMREAD_ANYCOLOR);

  m.def(
      "write_file_atomically",
      [](PathLike path, const std::string& content, bool overwrite) {  // str (as UTF-8) or bytes
        const std::string p = pathArg(path);
        released([&] { writeFileAtomically(p, content, overwrite); });
      },
      py::arg("path"), py::arg("content"), py::arg("overwrite") = true,
      "Writes content (bytes, or a str as UTF-8) to path atomically: a temporary file beside it,\n"
      "flushed and renamed. IoError naming the path; with overwrite=False an existing file is an\n"
      "error and is not touched.");
  m.def(
      "read_file",
      [](PathLike path) {
        const std::string p = pathArg(path);
        return py::bytes(released([&] { return readFile(p); }));
      },
      py::arg("path"), "A whole file as bytes ('-' reads stdin). IoError naming the path.");
  m.def("max_image_pixels", &maxImagePixels,
        "The largest image read_image decodes, in pixels: 64 Mpx, or CATAGEO_MAX_PIXELS.");
  m.def(
      "decode_image",
      [](const py::bytes& data, const std::string& name, int flags) {
        const std::string bytes = data;
        return arrayFromMat(released([&] { return decodeImage(bytes, name, flags); }));
      },
      py::arg("data"), py::arg("name") = "<bytes>", py::arg("flags") = static_cast<int>(cv::IMREAD_COLOR),
      "Decodes an encoded image (PNG, JPEG, TIFF, BMP, PNM/PAM, WebP) held in bytes, with OpenCV's\n"
      "IMREAD_* flags (colour images come out BGR, as in cv2). The size is read from the header\n"
      "and refused beyond max_image_pixels() before anything is allocated; DataError for other\n"
      "formats, malformed headers and truncated data; `name` names the source in errors.");
  m.def(
      "read_image",
      [](PathLike path, int flags) {
        const std::string p = pathArg(path);
        return arrayFromMat(released([&] { return readImage(p, flags); }));
      },
      py::arg("path"), py::arg("flags") = static_cast<int>(cv::IMREAD_COLOR),
      "decode_image of a file ('-' reads stdin): H x W x 3 uint8 BGR by default. IoError when the\n"
      "file cannot be read.");
  m.def(
      "read_mask",
      [](PathLike path) {
        const std::string p = pathArg(path);
        return arrayFromMat(released([&] { return readMask(p); }));
      },
      py::arg("path"),
      "A free-space mask: an 8-bit grey image, H x W uint8, non-zero = free (grey stored as RGB is\n"
      "accepted; colour images are a DataError).");
  m.def(
      "write_image",
      [](PathLike path, ArrayLike image, bool overwrite, const std::string& format) {
        const std::string p = pathArg(path);
        const MatArg img = matArg(image, "image", writableImageSpec());
        py::gil_scoped_release release;
        writeImage(p, img.mat, overwrite, format);
      },
      py::arg("path"), py::arg("image"), py::arg("overwrite") = true, py::arg("format") = "",
      "Encodes an image in the format of the path's extension ('.png', '.tiff', ...; `format`\n"
      "overrides it) and writes it atomically. IoError, or InvalidArgument for an unknown format.");
}

}  // namespace catageo::python
