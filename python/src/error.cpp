// SPDX-License-Identifier: GPL-3.0-or-later
//
// catageo/error.hpp: the catageo::Error family as Python exceptions.
#include "bindings.hpp"
#include "exceptions.hpp"

#include <catageo/error.hpp>

namespace catageo::python {

namespace {
// The types, for the translator (a plain function: it cannot capture).
PyObject* g_error = nullptr;
PyObject* g_invalid = nullptr;
PyObject* g_data = nullptr;
PyObject* g_size = nullptr;
PyObject* g_io = nullptr;
}

PyObject* newErrorType(py::module_& m, const char* name, std::initializer_list<PyObject*> bases,
                       const char* doc) {
  py::tuple b(bases.size());
  size_t i = 0;
  for (PyObject* base : bases) b[i++] = py::reinterpret_borrow<py::object>(base);
  const std::string full = std::string("catageo.") + name;
  PyObject* type = PyErr_NewExceptionWithDoc(full.c_str(), doc, b.ptr(), nullptr);
  if (!type) throw py::error_already_set();
  m.attr(name) = py::reinterpret_borrow<py::object>(type);
  return type;  // the new reference is kept: the module lives as long
}

PyObject* errorType() { return g_error; }

void raise(PyObject* type, const std::exception& e,
           std::initializer_list<std::pair<const char*, py::object>> attributes) {
  try {
    py::object exc = py::reinterpret_borrow<py::object>(type)(e.what());
    for (const auto& [name, value] : attributes) exc.attr(name) = value;
    PyErr_SetObject(type, exc.ptr());
  } catch (py::error_already_set& failed) {
    failed.restore();  // the exception could not be made: raise that instead
  }
}

void bindError(py::module_& m) {
  g_error = newErrorType(m, "Error", {PyExc_Exception},
                         "Base of every exception libcatageo raises (catageo::Error).");
  g_invalid = newErrorType(
      m, "InvalidArgument", {g_error, PyExc_ValueError},
      "An argument is out of its documented range, or an array has the wrong dtype or shape.\n"
      "Also a ValueError.");
  g_data = newErrorType(
      m, "DataError", {g_error, PyExc_ValueError},
      "Input data (an image, a mask, a calibration) is malformed or inconsistent. Also a\n"
      "ValueError. Attributes: source (the file or argument), field (the offending field, or '').");
  g_size = newErrorType(
      m, "SizeLimitError", {g_data},
      "Input beyond a documented size limit (an image's pixels, a mesh's vertices), refused\n"
      "before the memory is allocated; the message says how to raise it. Attribute: limit.");
  g_io = newErrorType(
      m, "IoError", {g_error, PyExc_OSError},
      "A file could not be opened, read or written. Also an OSError. Attributes: path,\n"
      "operation ('read' or 'write').");

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const SizeLimitError& e) {
      raise(g_size, e, {{"source", py::str(e.source())}, {"field", py::str(e.field())}, {"limit", py::int_(e.limit())}});
    } catch (const DataError& e) {
      raise(g_data, e, {{"source", py::str(e.source())}, {"field", py::str(e.field())}});
    } catch (const IoError& e) {
      raise(g_io, e, {{"path", py::str(e.path())},
                    {"operation", py::str(e.operation() == IoError::Operation::Read ? "read" : "write")}});
    } catch (const InvalidArgument& e) {
      raise(g_invalid, e);
    } catch (const Error& e) {
      raise(g_error, e);
    }
  });
}

}  // namespace catageo::python
