// SPDX-License-Identifier: GPL-3.0-or-later
//
// What the benchmarks report of repeated timings: medians, as the
// machines are shared and a mean would carry every other job's noise.
#pragma once

#include <algorithm>
#include <vector>

namespace catageo::bench {

/// The median of v (the upper one of an even count); 0 when v is empty.
inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

}  // namespace catageo::bench
