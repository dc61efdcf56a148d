// SPDX-License-Identifier: GPL-3.0-or-later
#include "ndarray.hpp"

#include <catageo/error.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace catageo::python {

std::string shapeOfArray(const py::array& a);

namespace {

const char* dtypeName(int depth) {
  switch (depth) {
    case CV_8U: return "uint8";
    case CV_8S: return "int8";
    case CV_16U: return "uint16";
    case CV_16S: return "int16";
    case CV_32S: return "int32";
    case CV_32F: return "float32";
    case CV_64F: return "float64";
    case CV_16F: return "float16";
    default: return "?";
  }
}

// The OpenCV depth of a numpy dtype, or -1.
int depthOf(const py::dtype& dt, bool bool_as_u8) {
  const size_t size = static_cast<size_t>(dt.itemsize());
  switch (dt.kind()) {
    case 'b': return bool_as_u8 ? CV_8U : -1;
    case 'u': return size == 1 ? CV_8U : size == 2 ? CV_16U : -1;
    case 'i': return size == 1 ? CV_8S : size == 2 ? CV_16S : size == 4 ? CV_32S : -1;
    case 'f': return size == 2 ? CV_16F : size == 4 ? CV_32F : size == 8 ? CV_64F : -1;
    default: return -1;
  }
}

py::dtype dtypeOfDepth(int depth) {
  switch (depth) {
    case CV_8U: return py::dtype::of<uint8_t>();
    case CV_8S: return py::dtype::of<int8_t>();
    case CV_16U: return py::dtype::of<uint16_t>();
    case CV_16S: return py::dtype::of<int16_t>();
    case CV_32S: return py::dtype::of<int32_t>();
    case CV_32F: return py::dtype::of<float>();
    case CV_64F: return py::dtype::of<double>();
    case CV_16F: return py::dtype("float16");
    default: throw std::logic_error("arrayFromMat: unsupported depth");
  }
}

std::string describe(const py::array& a) {
  return std::string(py::str(a.dtype())) + " array of shape " + shapeOfArray(a);
}

std::string expected(const ArraySpec& spec) {
  std::string dtypes;
  for (size_t i = 0; i < spec.depths.size(); ++i)
    dtypes += std::string(i == 0 ? "" : i + 1 == spec.depths.size() ? " or " : ", ") + dtypeName(spec.depths[i]);
  if (spec.bool_as_u8) dtypes += " (or bool)";
  std::string shapes = "(H, W)";
  std::string cs;
  for (int c : spec.channels)
    if (c > 1) cs += (cs.empty() ? "" : "|") + std::to_string(c);
  if (!cs.empty()) shapes += " or (H, W, " + cs + ")";
  return "a " + dtypes + " array of shape " + shapes;
}

bool contains(const std::vector<int>& v, int x) { return std::find(v.begin(), v.end(), x) != v.end(); }

// A cv::Mat over the array's memory, or an empty Mat when OpenCV cannot
// address it as it is laid out.
cv::Mat viewOf(const py::array& a, int depth, int channels) {
  if (!a.dtype().attr("isnative").cast<bool>()) return {};
  const py::ssize_t rows = a.shape(0), cols = a.shape(1);
  const py::ssize_t e1 = a.itemsize(), esz = e1 * channels;
  if (reinterpret_cast<uintptr_t>(a.data()) % static_cast<uintptr_t>(e1) != 0) return {};
  if (a.ndim() == 3 && channels > 1 && a.strides(2) != e1) return {};
  if (cols > 1 && a.strides(1) != esz) return {};
  py::ssize_t step = a.strides(0);
  if (rows == 1) step = cols * esz;
  if (step < cols * esz || step % e1 != 0) return {};
  return cv::Mat(static_cast<int>(rows), static_cast<int>(cols), CV_MAKETYPE(depth, channels),
                 const_cast<void*>(a.data()), static_cast<size_t>(step));
}

}  // namespace

std::string shapeOfArray(const py::array& a) {
  std::ostringstream s;
  s << "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s << (i ? ", " : "") << a.shape(i);
  s << (a.ndim() == 1 ? ",)" : ")");
  return s.str();
}

const ArraySpec& imageSpec() {
  static const ArraySpec spec{{CV_8U, CV_16U, CV_32F}, {1, 3, 4}, false, 1};
  return spec;
}

const ArraySpec& maskSpec() {
  static const ArraySpec spec{{CV_8U}, {1}, true, 1};
  return spec;
}

const ArraySpec& floatMapSpec() {
  static const ArraySpec spec{{CV_32F, CV_64F}, {1}, false, 1};
  return spec;
}

MatArg matArg(py::handle obj, const std::string& name, const ArraySpec& spec) {
  if (obj.is_none()) throw py::type_error(name + ": expected a numpy array, got None");
  py::array a = py::array::ensure(obj);
  if (!a) throw py::type_error(name + ": expected a numpy array, got " + std::string(py::str(obj.get_type())));
  const int depth = depthOf(a.dtype(), spec.bool_as_u8);
  const int channels = a.ndim() == 2 ? 1 : a.ndim() == 3 ? static_cast<int>(a.shape(2)) : 0;
  if (depth < 0 || !contains(spec.depths, depth) || channels == 0 || !contains(spec.channels, channels))
    throw InvalidArgument(name + ": expected " + expected(spec) + ", got a " + describe(a));
  if (a.shape(0) < spec.min_size || a.shape(1) < spec.min_size)
    throw InvalidArgument(name + ": expected at least " + std::to_string(spec.min_size) + "x" +
                          std::to_string(spec.min_size) + " pixels, got a " + describe(a));
  if (a.shape(0) > std::numeric_limits<int>::max() || a.shape(1) > std::numeric_limits<int>::max())
    throw InvalidArgument(name + ": too large for OpenCV, got a " + describe(a));
  MatArg out{py::reinterpret_borrow<py::object>(a), viewOf(a, depth, channels)};
  if (out.mat.empty()) {  // strided, byte-swapped or unaligned: a C-contiguous native copy
    const py::object native = a.dtype().attr("newbyteorder")("=");
    py::array c = py::module_::import("numpy").attr("ascontiguousarray")(a, native);
    out = {c, viewOf(c, depth, channels)};
  }
  return out;
}

MatArg optionalMatArg(py::handle obj, const std::string& name, const ArraySpec& spec) {
  if (obj.is_none()) return {py::none(), cv::Mat()};
  return matArg(obj, name, spec);
}

PointsArg pointsArg(py::handle obj, const std::string& name, int dim) {
  const std::string shape = "(N, " + std::to_string(dim) + ") or (" + std::to_string(dim) + ",)";
  if (obj.is_none()) throw py::type_error(name + ": expected points of shape " + shape + ", got None");
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a)
    throw InvalidArgument(name + ": expected numbers of shape " + shape + ", got " +
                          std::string(py::str(obj.get_type())));
  const bool single = a.ndim() == 1 && a.shape(0) == dim;
  if (!single && !(a.ndim() == 2 && a.shape(1) == dim))
    throw InvalidArgument(name + ": expected points of shape " + shape + ", got shape " + shapeOfArray(a));
  const int n = single ? 1 : static_cast<int>(a.shape(0));
  return {a, cv::Mat(n, dim, CV_64F, const_cast<double*>(a.data())), single};
}

std::vector<cv::Point2d> points2d(py::handle obj, const std::string& name) { return points2d(pointsArg(obj, name, 2)); }

std::vector<cv::Point2d> points2d(const PointsArg& p) {
  std::vector<cv::Point2d> out(static_cast<size_t>(p.mat.rows));
  for (int i = 0; i < p.mat.rows; ++i) out[i] = {p.mat.at<double>(i, 0), p.mat.at<double>(i, 1)};
  return out;
}

std::vector<double> vertexValues(py::handle obj, const std::string& name, size_t n) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a || a.ndim() != 1 || static_cast<size_t>(a.shape(0)) != n)
    throw InvalidArgument(name + ": expected " + std::to_string(n) + " numbers, one per vertex" +
                          (a ? ", got shape " + shapeOfArray(a) : std::string()));
  return {a.data(), a.data() + n};
}

std::string pathArg(py::handle obj) {
  return py::module_::import("os").attr("fspath")(obj).cast<std::string>();
}

py::array arrayFromMat(cv::Mat m) {
  if (m.data && !m.u) m = m.clone();  // not OpenCV's memory: it may not outlive the call
  const int depth = m.depth(), channels = m.channels();
  std::vector<py::ssize_t> shape{m.rows, m.cols}, strides;
  strides = {static_cast<py::ssize_t>(m.step[0]), static_cast<py::ssize_t>(m.elemSize())};
  if (channels > 1) {
    shape.push_back(channels);
    strides.push_back(static_cast<py::ssize_t>(m.elemSize1()));
  }
  if (m.empty()) return py::array(dtypeOfDepth(depth), shape);
  auto* owned = new cv::Mat(std::move(m));
  py::capsule base(owned, [](void* p) { delete static_cast<cv::Mat*>(p); });
  return py::array(dtypeOfDepth(depth), shape, strides, owned->data, base);
}

py::array rowsFromMat(cv::Mat m, bool single) {
  const int n = m.rows, c = m.cols * m.channels();
  if (!m.isContinuous()) m = m.clone();
  py::array a = arrayFromMat(n == 0 ? cv::Mat(0, c, m.depth()) : m.reshape(1, n));
  if (n == 0) a = py::array(a.dtype(), std::vector<py::ssize_t>{0, c});
  return single ? py::array(a[py::int_(0)]) : a;
}

py::array arrayFromPoints(std::vector<cv::Point2d>&& v) {
  const auto n = static_cast<py::ssize_t>(v.size());
  return arrayFromVector<double>(std::move(v), {n, 2});
}

py::array arrayFromVec3(std::vector<cv::Vec3d>&& v) {
  const auto n = static_cast<py::ssize_t>(v.size());
  return arrayFromVector<double>(std::move(v), {n, 3});
}

py::array arrayFromValues(std::vector<double>&& v) {
  const auto n = static_cast<py::ssize_t>(v.size());
  return arrayFromVector<double>(std::move(v), {n});
}

py::list listOfPolylines(std::vector<std::vector<cv::Point2d>>&& polylines) {
  py::list out;
  for (auto& p : polylines) out.append(arrayFromPoints(std::move(p)));
  return out;
}

void applyKeywords(py::object options, const py::kwargs& kwargs, const char* function) {
  for (auto item : kwargs) {
    const std::string key = py::str(item.first);
    if (key.empty() || key[0] == '_' || !py::hasattr(options, key.c_str()))
      throw py::type_error(std::string(function) + "() got an unexpected keyword argument '" + key + "'");
    options.attr(key.c_str()) = item.second;
  }
}

}  // namespace catageo::python

namespace pybind11::detail {

bool loadNumbers(handle src, double* out, int rows, int cols, const char* what) {
  if (!src || src.is_none() || isinstance<str>(src) || isinstance<bytes>(src)) return false;
  auto a = array_t<double, array::c_style | array::forcecast>::ensure(src);
  if (!a) return false;
  const bool ok = cols == 0 ? a.ndim() == 1 && a.shape(0) == rows
                            : a.ndim() == 2 && a.shape(0) == rows && a.shape(1) == cols;
  if (!ok) {
    const std::string want = cols == 0 ? "(" + std::to_string(rows) + ",)"
                                       : "(" + std::to_string(rows) + ", " + std::to_string(cols) + ")";
    throw catageo::InvalidArgument(std::string("expected ") + what + " of shape " + want + ", got shape " +
                                   catageo::python::shapeOfArray(a));
  }
  std::copy(a.data(), a.data() + a.size(), out);
  return true;
}

namespace {

// Two whole numbers (>= 0 unless `negative`) into ints.
bool loadInts(handle src, int* out, const char* what, bool negative) {
  double v[2];
  if (!loadNumbers(src, v, 2, 0, what)) return false;
  for (double x : v)
    if (!(x == std::floor(x) && x >= (negative ? std::numeric_limits<int>::min() : 0) &&
          x <= std::numeric_limits<int>::max()))
      throw catageo::InvalidArgument(std::string("expected ") + what + " of whole numbers" +
                                     (negative ? "" : " >= 0") + ", got (" + std::to_string(v[0]) + ", " +
                                     std::to_string(v[1]) + ")");
  out[0] = static_cast<int>(v[0]);
  out[1] = static_cast<int>(v[1]);
  return true;
}

}  // namespace

bool type_caster<cv::Size>::load(handle src, bool) {
  int v[2];
  if (!loadInts(src, v, "a size (width, height)", false)) return false;
  value = {v[0], v[1]};
  return true;
}

bool type_caster<cv::Point>::load(handle src, bool) {
  int v[2];
  if (!loadInts(src, v, "a pixel (x, y)", true)) return false;
  value = {v[0], v[1]};
  return true;
}

}  // namespace pybind11::detail
