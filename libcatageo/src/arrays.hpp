// SPDX-License-Identifier: GPL-3.0-or-later
//
// Small array helpers the library's steps share: point arrays in any of
// OpenCV's layouts as rows, grouping by a key (counting sort), and the test
// that a 2x2 tensor is a metric. Internal to the library.
#pragma once

#include <catageo/error.hpp>

#include <opencv2/core.hpp>

#include <cmath>
#include <string>
#include <vector>

namespace catageo::detail {

/// An N x dims CV_64F view (or copy) of a point array given as N x dims,
/// N x 1 (or 1 x N) with dims channels, or a std::vector of points, of any
/// numeric depth. Throws InvalidArgument naming `what` otherwise.
inline cv::Mat pointRows(cv::InputArray in, int dims, const std::string& what) {
  cv::Mat m = in.getMat();
  if (m.empty()) return cv::Mat(0, dims, CV_64F);
  if (m.channels() == dims) {
    m = (m.isContinuous() ? m : m.clone()).reshape(1, static_cast<int>(m.total()));
  } else if (!(m.channels() == 1 && m.cols == dims && m.dims == 2)) {
    throw InvalidArgument(what + ": expected N x " + std::to_string(dims) + " or N x 1 with " +
                          std::to_string(dims) + " channels");
  }
  if (m.depth() != CV_64F) {
    cv::Mat d;
    m.convertTo(d, CV_64F);
    m = d;
  }
  return m;
}

/// Reorders `items` so that those of key 0 come first, then key 1, ... up
/// to n-1 (a stable counting sort), and returns the n + 1 offsets of the
/// groups: items of key k are [offset[k], offset[k+1]).
template <class T, class Key>
std::vector<int> groupBy(std::vector<T>& items, int n, Key key) {
  std::vector<int> offset(static_cast<size_t>(n) + 1, 0);
  for (const T& item : items) ++offset[key(item) + 1];
  for (int k = 0; k < n; ++k) offset[k + 1] += offset[k];
  std::vector<T> grouped(items.size());
  std::vector<int> fill(offset.begin(), offset.end() - 1);
  for (const T& item : items) grouped[fill[key(item)]++] = item;
  items.swap(grouped);
  return offset;
}

/// True when (g11, g12, g22) is finite, symmetric positive definite.
inline bool isSpd(double g11, double g12, double g22) {
  return std::isfinite(g11) && std::isfinite(g12) && std::isfinite(g22) && g11 > 0.0 && g11 * g22 - g12 * g12 > 0.0;
}

/// The same for the symmetric part of a 2x2 matrix.
inline bool isSpd(const cv::Matx22d& G) { return isSpd(G(0, 0), 0.5 * (G(0, 1) + G(1, 0)), G(1, 1)); }

}  // namespace catageo::detail
