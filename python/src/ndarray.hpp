// SPDX-License-Identifier: GPL-3.0-or-later
//
// numpy <-> OpenCV and small-value conversions shared by every binding file.
//
// In: images, masks and point arrays are taken as cv::Mat views of the
// array's memory when OpenCV can address it (any row stride, packed pixels
// and channels, native byte order, aligned), else of a C-contiguous copy.
// Wrong dtypes and shapes are catageo.InvalidArgument, a ValueError, naming
// the argument.
//
// Out: matrices and vectors the library returns by value become numpy
// arrays over the same memory (no copy); the array owns it through a
// capsule. Arrays over an object's own memory (a mesh's vertices) are
// read-only views that keep the object alive.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <opencv2/core.hpp>

#include <algorithm>
#include <initializer_list>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace catageo::python {

namespace py = pybind11;

// --- In --------------------------------------------------------------------

inline bool anyObject(PyObject*) { return true; }

/// Any object, named numpy.typing.ArrayLike in signatures: arguments taken
/// as arrays (converted by matArg, pointsArg, ...).
class ArrayLike : public py::object {
 public:
  PYBIND11_OBJECT_DEFAULT(ArrayLike, object, anyObject)
};

/// Any object, named os.PathLike in signatures: file paths (see pathArg).
class PathLike : public py::object {
 public:
  PYBIND11_OBJECT_DEFAULT(PathLike, object, anyObject)
};

/// What an image-like argument accepts.
struct ArraySpec {
  std::vector<int> depths;    ///< CV_8U, CV_16U, ...
  std::vector<int> channels;  ///< channel counts; an (H, W) array has 1
  bool bool_as_u8 = false;    ///< bool arrays read as CV_8U (0 / 1): masks
  int min_size = 1;           ///< smallest width and height
};

/// Images: uint8, uint16 or float32, grey or 1 to 4 channels.
const ArraySpec& imageSpec();
/// Masks: uint8 or bool, one channel, non-zero = in.
const ArraySpec& maskSpec();
/// Single-channel float32 or float64 maps.
const ArraySpec& floatMapSpec();

/// An array argument seen as a cv::Mat; `owner` keeps the memory alive (the
/// caller's array, or the copy made for OpenCV). Hold it while `mat` is used.
struct MatArg {
  py::object owner;
  cv::Mat mat;
};

/// An image-like argument ((H, W) or (H, W, C)). Throws InvalidArgument
/// ("NAME: expected ..., got ...") for other dtypes and shapes, TypeError for None.
MatArg matArg(py::handle obj, const std::string& name, const ArraySpec& spec);
/// The same for an optional argument: an empty Mat for None.
MatArg optionalMatArg(py::handle obj, const std::string& name, const ArraySpec& spec);

/// Points: an (N, dim) array-like of numbers, or one point of shape (dim,).
/// `mat` is N x dim CV_64F; `single` is true for one point.
struct PointsArg {
  py::object owner;
  cv::Mat mat;
  bool single = false;
};
PointsArg pointsArg(py::handle obj, const std::string& name, int dim);

/// (N, 2) points (or one point) as a vector.
std::vector<cv::Point2d> points2d(py::handle obj, const std::string& name);
/// The same, from points already read (an (N, 2) pointsArg).
std::vector<cv::Point2d> points2d(const PointsArg& p);

/// One value per vertex: a 1-D float array of length n.
std::vector<double> vertexValues(py::handle obj, const std::string& name, size_t n);

/// "(2, 3)": an array's shape as Python prints it.
std::string shapeOfArray(const py::array& a);

/// A file-system path: str or os.PathLike.
std::string pathArg(py::handle obj);

// --- Calls -----------------------------------------------------------------

/// f() with the GIL released: f must not touch Python objects. A reference
/// f returns is returned as such.
template <class F>
decltype(auto) released(F f) {
  py::gil_scoped_release release;
  return f();
}

// --- Out -------------------------------------------------------------------

/// The matrix as (rows, cols) or (rows, cols, channels), over its memory.
/// Matrices that do not own their data are copied first.
py::array arrayFromMat(cv::Mat m);
/// An N x 1 C-channel (or N x C) matrix as (N, C); as (C,) when `single`.
py::array rowsFromMat(cv::Mat m, bool single);

/// A vector moved into a capsule and seen as an array of `shape` (its
/// element type is `T`, or `T` is a fixed block of `Scalar`s).
template <class Scalar, class T>
py::array arrayFromVector(std::vector<T>&& v, std::vector<py::ssize_t> shape) {
  static_assert(sizeof(T) % sizeof(Scalar) == 0, "T must be a block of Scalars");
  auto* owned = new std::vector<T>(std::move(v));
  py::capsule base(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<Scalar>(std::move(shape), reinterpret_cast<const Scalar*>(owned->data()), base);
}

/// N points as (N, 2), N rays or floor points as (N, 3), N values as (N,).
py::array arrayFromPoints(std::vector<cv::Point2d>&& v);
py::array arrayFromVec3(std::vector<cv::Vec3d>&& v);
py::array arrayFromValues(std::vector<double>&& v);

/// A read-only view of memory that `base` owns (it is kept alive).
template <class Scalar>
py::array readOnlyView(const Scalar* data, std::vector<py::ssize_t> shape, py::handle base) {
  py::array_t<Scalar> a(std::move(shape), data, base);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return std::move(a);
}

/// A list of (N, 2) arrays.
py::list listOfPolylines(std::vector<std::vector<cv::Point2d>>&& polylines);

// --- Points in, arrays out -------------------------------------------------

/// Maps points of `In` coordinates to `Out` values each (seen as an array of
/// `item_shape`, by default (Out,)), and optionally to the Out x In Jacobian,
/// with f(in, out, jac) -> false where undefined (NaN there; jac is null
/// unless asked for). One point in, one item out; (N, In) in, (N, ...) out.
/// The GIL is released while f runs: f must not touch Python.
template <int In, int Out, class F>
py::object mapPoints(py::handle points, const std::string& name, F f, bool jacobian = false,
                     std::vector<py::ssize_t> item_shape = {Out}) {
  const PointsArg p = pointsArg(points, name, In);
  const py::ssize_t n = p.mat.rows;
  item_shape.insert(item_shape.begin(), n);
  py::array_t<double> values(item_shape);
  py::array_t<double> jac(jacobian ? std::vector<py::ssize_t>{n, Out, In} : std::vector<py::ssize_t>{0});
  double* v = values.mutable_data();
  double* J = jacobian ? jac.mutable_data() : nullptr;
  const double* x = p.mat.ptr<double>();
  {
    py::gil_scoped_release release;
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    for (py::ssize_t i = 0; i < n; ++i) {
      double* vi = v + i * Out;
      double* Ji = J ? J + i * Out * In : nullptr;
      if (!f(x + i * In, vi, Ji)) {
        std::fill(vi, vi + Out, nan);
        if (Ji) std::fill(Ji, Ji + Out * In, nan);
      }
    }
  }
  py::object out = p.single ? py::object(values[py::int_(0)]) : py::object(values);
  if (!jacobian) return out;
  return py::make_tuple(out, p.single ? py::object(jac[py::int_(0)]) : py::object(jac));
}

/// A value of type T per pixel: a scalar for one (x, y), (N,) for (N, 2).
/// The GIL is released while f runs.
template <class T, class F>
py::object mapPixels(py::handle points, const std::string& name, F f) {
  const PointsArg p = pointsArg(points, name, 2);
  py::array_t<T> out(p.mat.rows);
  T* o = out.mutable_data();
  const double* x = p.mat.ptr<double>();
  {
    py::gil_scoped_release release;
    for (int i = 0; i < p.mat.rows; ++i) o[i] = f(cv::Point2d(x[2 * i], x[2 * i + 1]));
  }
  return p.single ? py::object(out[py::int_(0)]) : py::object(out);
}

// --- Keyword options -------------------------------------------------------

/// Sets each keyword argument as an attribute of an options object; an
/// unknown keyword is a TypeError naming the function, as Python's own.
void applyKeywords(py::object options, const py::kwargs& kwargs, const char* function);

/// `options` (an object of type T or None) copied, then the keywords applied.
template <class T>
T optionsFrom(const py::object& options, const py::kwargs& kwargs, const char* function) {
  if (!options.is_none() && !py::isinstance<T>(options))
    throw py::type_error(std::string(function) + "(): options must be a " +
                         std::string(py::str(py::type::of<T>().attr("__name__"))) + " or None, got " +
                         std::string(py::str(options.get_type().attr("__name__"))));
  py::object o = options.is_none() ? py::cast(T{}) : py::cast(options.cast<T>());
  applyKeywords(o, kwargs, function);
  return o.cast<T>();
}

}  // namespace catageo::python

// --- Small values: tuples and arrays of numbers ----------------------------
//
// cv::Point2d and cv::Vec<double, n> come from any sequence of n numbers and
// go out as tuples; cv::Size is (width, height); cv::Matx<double, m, n> come
// from array-likes and go out as (m, n) arrays.
namespace pybind11::detail {

template <>
struct handle_type_name<catageo::python::ArrayLike> {
  static constexpr auto name = const_name("numpy.typing.ArrayLike");
};

template <>
struct handle_type_name<catageo::python::PathLike> {
  static constexpr auto name = const_name("str | os.PathLike[str]");
};

/// rows x cols numbers (cols = 0: a vector of `rows`) from an array-like;
/// false when it is not one, InvalidArgument for a wrong shape.
bool loadNumbers(handle src, double* out, int rows, int cols, const char* what);

template <>
struct type_caster<cv::Point2d> {
  PYBIND11_TYPE_CASTER(cv::Point2d, _("tuple[float, float]"));
  bool load(handle src, bool) {
    double v[2];
    if (!loadNumbers(src, v, 2, 0, "a point (x, y)")) return false;
    value = {v[0], v[1]};
    return true;
  }
  static handle cast(const cv::Point2d& p, return_value_policy, handle) {
    return make_tuple(p.x, p.y).release();
  }
};

template <>
struct type_caster<cv::Point> {
  PYBIND11_TYPE_CASTER(cv::Point, _("tuple[int, int]"));
  bool load(handle src, bool);
  static handle cast(const cv::Point& p, return_value_policy, handle) { return make_tuple(p.x, p.y).release(); }
};

template <>
struct type_caster<cv::Size> {
  PYBIND11_TYPE_CASTER(cv::Size, _("tuple[int, int]"));
  bool load(handle src, bool);
  static handle cast(const cv::Size& s, return_value_policy, handle) {
    return make_tuple(s.width, s.height).release();
  }
};

template <int n>
struct type_caster<cv::Vec<double, n>> {
  using Vec = cv::Vec<double, n>;
  PYBIND11_TYPE_CASTER(Vec, _("tuple[float, ...]"));
  bool load(handle src, bool) { return loadNumbers(src, value.val, n, 0, "a vector"); }
  static handle cast(const Vec& v, return_value_policy, handle) {
    tuple t(n);
    for (int i = 0; i < n; ++i) t[i] = float_(v[i]);
    return t.release();
  }
};

template <int m, int n>
struct type_caster<cv::Matx<double, m, n>> {
  using Matx = cv::Matx<double, m, n>;
  PYBIND11_TYPE_CASTER(Matx, _("numpy.ndarray"));
  bool load(handle src, bool) { return loadNumbers(src, value.val, m, n, "a matrix"); }
  static handle cast(const Matx& M, return_value_policy, handle) {
    array_t<double> a({m, n});
    std::copy(M.val, M.val + m * n, a.mutable_data());
    return a.release();
  }
};

}  // namespace pybind11::detail
