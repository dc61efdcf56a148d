// SPDX-License-Identifier: GPL-3.0-or-later
//
// Python exception types for the catageo::Error family. error.cpp creates
// the base ones; headers with their own exception (eikonal.hpp,
// planning.hpp) create and translate theirs in their binding file.
#pragma once

#include <pybind11/pybind11.h>

#include <exception>
#include <initializer_list>
#include <utility>

namespace catageo::python {

namespace py = pybind11;

/// A new exception class catageo.NAME with these bases, set on the module.
/// The reference is kept for the life of the process (as the module's).
PyObject* newErrorType(py::module_& m, const char* name, std::initializer_list<PyObject*> bases,
                       const char* doc);

/// catageo.Error, the base of them all (after bindError).
PyObject* errorType();

/// Raises `type`(e.what()) with these attributes set on the instance.
void raise(PyObject* type, const std::exception& e,
           std::initializer_list<std::pair<const char*, py::object>> attributes = {});

}  // namespace catageo::python
