// SPDX-License-Identifier: GPL-3.0-or-later
//
// The extension module catageo._catageo; the package catageo re-exports it.
#include "bindings.hpp"

#include <catageo/version.hpp>

PYBIND11_MODULE(_catageo, m) {
  m.doc() =
      "Geodesics, free space and safe paths in catadioptric (mirror-based omnidirectional) images:\n"
      "the unified sphere camera model, Riemannian metrics, CGAL meshes, anisotropic fast marching,\n"
      "free-space extraction and Riemannian Fast Marching Square planning. Arrays are numpy arrays.";
  m.attr("__version__") = CATAGEO_VERSION_STRING;
  using namespace catageo::python;
  bindError(m);
  bindCamera(m);
  bindCalibration(m);
  bindMetric(m);
  bindMesh(m);
  bindEikonal(m);
  bindFreeSpace(m);
  bindPlanning(m);
  bindNavigator(m);
  bindViews(m);
  bindOccupancy(m);
  bindIo(m);
}
