// SPDX-License-Identifier: GPL-3.0-or-later
//
// Option structs that hold a pointer in C++ and so need an owner in Python.
#pragma once

#include <catageo/mesh.hpp>
#include <catageo/metric.hpp>
#include <catageo/planning.hpp>

#include <optional>

namespace catageo::python {

/// catageo.CdtOptions: catageo::CdtOptions with its size_metric held by
/// value (a MetricField is a cheap shared handle) instead of by pointer.
struct CdtOptionsPy {
  CdtOptions options;  ///< options.size_metric is unused: see get()
  std::optional<MetricField> size_metric;

  /// The C++ options, pointing at this object's size_metric: valid while
  /// this object lives and is not moved.
  CdtOptions get() const {
    CdtOptions o = options;
    o.size_metric = size_metric ? &*size_metric : nullptr;
    return o;
  }
};

/// catageo.PlanningOptions: PlanningOptions with its mesh options as a
/// catageo.CdtOptions (which holds the size metric).
struct PlanningOptionsPy {
  PlanningOptionsPy() { mesh.options = options.mesh; }
  PlanningOptions options;  ///< options.mesh is unused: see get()
  CdtOptionsPy mesh;
  /// Valid while this object lives and is not moved (the mesh's size metric).
  PlanningOptions get() const {
    PlanningOptions o = options;
    o.mesh = mesh.get();
    return o;
  }
};

}  // namespace catageo::python
