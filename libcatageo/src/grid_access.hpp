// SPDX-License-Identifier: GPL-3.0-or-later
//
// Ways into the lattice solver that the public API does not offer. How
// the free-space fronts write a front's metric straight into the solver's
// own samples, instead of into an image that setMetricSamples then copies:
// the metric is rewritten for every front, and the copy was a whole-image
// pass of writes and reads per front. And, for the tests, the scalar
// neighbour update. Internal (exported for the tests alone, as the data it
// reaches is private to eikonal_grid.cpp).
#pragma once

#include <catageo/eikonal.hpp>
#include <catageo/export.hpp>

namespace catageo::detail {

struct GridFastMarchingAccess {
  /// A CV_32FC3 header (g11, g12, g22) on the samples of the solver's own
  /// metric, of the solver's size, to be written and then handed to
  /// setMetricSamples, which reads them in place. Null when the metric is
  /// shared (another GridMetric or solver sees it): then write an image
  /// of one's own.
  CATAGEO_EXPORT static cv::Mat samplesToWrite(GridFastMarching& solver);
  /// The neighbours of an accepted pixel updated one at a time, as where
  /// there is no SSE2, instead of four to a register: the same floats, and
  /// the tests check that they are.
  CATAGEO_EXPORT static void setScalarRing(GridFastMarching& solver, bool scalar);
};

}  // namespace catageo::detail
