// SPDX-License-Identifier: GPL-3.0-or-later
//
// Option structs that hold a pointer in C++ and so need an owner in Python.
#pragma once

#include <catageo/mesh.hpp>
#include <catageo/metric.hpp>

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

}  // namespace catageo::python
