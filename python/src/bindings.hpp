// SPDX-License-Identifier: GPL-3.0-or-later
//
// One binding function per public header of the library, each in the file
// of the same name (camera.cpp binds catageo/camera.hpp, ...), called in
// this order by module.cpp: a header's bindings use those of the headers it
// includes.
#pragma once

#include <pybind11/pybind11.h>

namespace catageo::python {

void bindError(pybind11::module_& m);
void bindCamera(pybind11::module_& m);
void bindCalibration(pybind11::module_& m);
void bindMetric(pybind11::module_& m);
void bindMesh(pybind11::module_& m);
void bindEikonal(pybind11::module_& m);
void bindFreeSpace(pybind11::module_& m);
void bindPlanning(pybind11::module_& m);
void bindNavigator(pybind11::module_& m);
void bindViews(pybind11::module_& m);
void bindOccupancy(pybind11::module_& m);
void bindIo(pybind11::module_& m);

}  // namespace catageo::python
