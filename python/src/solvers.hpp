// SPDX-License-Identifier: GPL-3.0-or-later
//
// The solver objects Python holds: a C++ solver belongs to one thread at a
// time, but Python threads may share the object, so every call takes its
// mutex, always with the GIL released (a thread waiting for the mutex while
// holding the GIL would block the solving one forever).
#pragma once

#include <catageo/eikonal.hpp>

#include <pybind11/pybind11.h>

#include <mutex>

namespace catageo::python {

/// catageo.FastMarching.
struct Solver {
  Solver(const TriangleMesh& mesh, const MetricField& metric) : fm(mesh, metric) {}
  explicit Solver(const FastMarching& other) : fm(other) {}  // shares the set-up
  FastMarching fm;
  std::mutex mutex;
};

/// catageo.GridFastMarching.
struct GridSolver {
  explicit GridSolver(const GridMetric& metric) : fm(metric) {}
  GridFastMarching fm;
  std::mutex mutex;
};

/// f(s.fm) with the GIL released and the solver's mutex held.
template <class S, class F>
auto locked(S& s, F f) {
  pybind11::gil_scoped_release release;
  std::lock_guard<std::mutex> lock(s.mutex);
  return f(s.fm);
}

}  // namespace catageo::python
