// SPDX-License-Identifier: GPL-3.0-or-later
//
// catageo/io.hpp: atomic writes and images read within the size limits.
// installInterruptCleanup is not bound: it replaces the SIGINT handler
// through which Python raises KeyboardInterrupt.
#include "bindings.hpp"
#include "ndarray.hpp"

#include <catageo/error.hpp>
#include <catageo/io.hpp>

#include <opencv2/imgcodecs.hpp>

#include <pybind11/stl.h>

#include <memory>
#include <optional>

namespace catageo::python {

namespace {

const ArraySpec& writableImageSpec() {
  static const ArraySpec spec{{CV_8U, CV_16U, CV_32F, CV_64F}, {1, 3, 4}, true, 1};
  return spec;
}

// The OpenCV depth of a numpy dtype (bool as uint8, as write_image takes it).
int depthOf(const py::object& dtype) {
  const py::dtype d = py::dtype::from_args(dtype);
  const char kind = d.kind();
  const auto size = d.itemsize();
  if (kind == 'b' || (kind == 'u' && size == 1)) return CV_8U;
  if (kind == 'u' && size == 2) return CV_16U;
  if (kind == 'i' && size == 1) return CV_8S;
  if (kind == 'i' && size == 2) return CV_16S;
  if (kind == 'i' && size == 4) return CV_32S;
  if (kind == 'f' && size == 4) return CV_32F;
  if (kind == 'f' && size == 8) return CV_64F;
  throw InvalidArgument("dtype: expected a dtype OpenCV has (uint8, int8, uint16, int16, int32, float32, float64, "
                        "bool), got " + py::str(static_cast<const py::handle&>(d)).cast<std::string>());
}

// catageo.AtomicFile: the C++ object, destroyed (its temporary file
// removed) by discard() or when the Python object goes.
struct AtomicFilePy {
  AtomicFilePy(const std::string& p, bool overwrite) : path(p), file(std::make_unique<AtomicFile>(p, overwrite)) {}
  std::string path;
  std::unique_ptr<AtomicFile> file;
  /// f(the file) with the GIL released; a failed write or commit has
  /// discarded the temporary file, so the object is spent after it.
  template <class F>
  void run(F f) {
    if (!file) throw IoError(path, IoError::Operation::Write, "already written or discarded");
    try {
      released([&] { f(*file); });
    } catch (...) {
      file.reset();
      throw;
    }
  }
  void commit() {
    run([](AtomicFile& a) { a.commit(); });
    file.reset();
  }
};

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
      [](PathLike path, int flags, const std::optional<cv::Size>& expected) {
        const std::string p = pathArg(path);
        return arrayFromMat(released([&] { return expected ? readImage(p, flags, *expected) : readImage(p, flags); }));
      },
      py::arg("path"), py::arg("flags") = static_cast<int>(cv::IMREAD_COLOR), py::arg("expected") = py::none(),
      "decode_image of a file ('-' reads stdin), read in pieces: no more is read than an image of\n"
      "the declared size can take. H x W x 3 uint8 BGR by default. expected=(width, height) refuses,\n"
      "from the header and before decoding, an image of another size (DataError naming both).\n"
      "IoError when the file cannot be read.");
  m.def(
      "is_image_file",
      [](PathLike path) {
        const std::string p = pathArg(path);
        return released([&] { return isImageFile(p); });
      },
      py::arg("path"),
      "Whether the file starts with the signature of a format read_image reads (it may still be\n"
      "truncated or corrupt). False for unreadable files.");
  m.def(
      "read_mask",
      [](PathLike path, const std::optional<cv::Size>& expected) {
        const std::string p = pathArg(path);
        return arrayFromMat(released([&] { return expected ? readMask(p, *expected) : readMask(p); }));
      },
      py::arg("path"), py::arg("expected") = py::none(),
      "A free-space mask: an 8-bit grey image, H x W uint8, non-zero = free (grey stored as RGB is\n"
      "accepted; colour images are a DataError). expected=(width, height) refuses, before\n"
      "decoding, a mask of another size.");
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
      "overrides it) and writes it atomically. A format that cannot keep the image's depth is\n"
      "refused (InvalidArgument) rather than converted: float maps go to TIFF only, 16-bit images\n"
      "to PNG, TIFF or PNM. IoError, or InvalidArgument for an unknown format.");
  m.def(
      "check_image_output",
      [](PathLike path, const py::object& dtype, int channels, bool overwrite, const std::string& format) {
        const std::string p = pathArg(path);
        if (channels < 1 || channels > 4) throw InvalidArgument("channels: expected 1 to 4, got " + std::to_string(channels));
        const int type = CV_MAKETYPE(depthOf(dtype), channels);
        released([&] { checkImageOutput(p, type, overwrite, format); });
      },
      py::arg("path"), py::arg("dtype"), py::arg("channels") = 1, py::arg("overwrite") = true,
      py::arg("format") = "",
      "Raises what write_image(path, an image of this dtype and channel count, overwrite, format)\n"
      "would raise, before writing anything: a format that cannot keep the type, an existing file\n"
      "without overwrite, a path that is not a regular file. For checking outputs before the work\n"
      "that makes them.");

  py::class_<AtomicFilePy>(m, "AtomicFile",
                           "A file written in pieces that appears whole or not at all, with the rules of\n"
                           "write_file_atomically: the pieces go to a temporary file beside `path`; commit()\n"
                           "renames it over `path`. Discarded without commit() (discard(), or the object\n"
                           "collected) it removes the temporary file. As a context manager it commits when the\n"
                           "block ends normally and discards on an exception:\n"
                           "\n"
                           "    with catageo.AtomicFile('out.csv') as f:\n"
                           "        f.write('x,y\\n')")
      .def(py::init([](PathLike path, bool overwrite) {
             const std::string p = pathArg(path);
             return released([&] { return std::make_unique<AtomicFilePy>(p, overwrite); });
           }),
           py::arg("path"), py::arg("overwrite") = true,
           "Refuses at once what commit() would refuse (IoError): an existing file without\n"
           "overwrite, a path that is not a regular file, a directory it cannot write in.")
      .def_property_readonly(
          "path", [](const AtomicFilePy& f) { return f.path; }, "The target path.")
      .def_property_readonly(
          "pending", [](const AtomicFilePy& f) { return f.file != nullptr; },
          "Neither committed nor discarded yet.")
      .def(
          "write",
          [](AtomicFilePy& f, const std::string& data) { f.run([&](AtomicFile& a) { a.write(data); }); },
          py::arg("data"), "Appends data (bytes, or a str as UTF-8) to the temporary file. IoError.")
      .def(
          "commit",
          [](AtomicFilePy& f) { f.commit(); },
          "Flushes to disk and renames over the path; afterwards the object is spent. IoError.")
      .def(
          "discard", [](AtomicFilePy& f) { f.file.reset(); },
          "Removes the temporary file (the target is left as it was); afterwards the object is spent.")
      .def(
          "__enter__", [](py::object self) { return self; }, "The file itself.")
      .def(
          "__exit__",
          [](AtomicFilePy& f, const py::object& type, const py::object&, const py::object&) {
            if (type.is_none() && f.file) f.commit();
            f.file.reset();
            return false;
          },
          py::arg("type"), py::arg("value"), py::arg("traceback"),
          "Commits when the block ended normally, else discards; the exception, if any, goes on.");
}

}  // namespace catageo::python
