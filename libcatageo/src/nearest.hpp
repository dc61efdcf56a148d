// SPDX-License-Identifier: GPL-3.0-or-later
//
// Exact nearest-point queries in a fixed point set of 2 or 3 dimensions, on
// a dense uniform grid searched in growing shells of cells. Sized for the
// sets the library has (boundary samples of a free space: thousands of
// points lying on a curve in the plane or on the unit sphere). Internal.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

namespace catageo::detail {

template <int D>
class NearestPoints {
 public:
  using Point = std::array<double, D>;

  NearestPoints() = default;
  explicit NearestPoints(const std::vector<Point>& points) {
    if (points.empty()) return;
    lo_ = hi_ = points[0];
    for (const Point& p : points)
      for (int k = 0; k < D; ++k) {
        lo_[k] = std::min(lo_[k], p[k]);
        hi_[k] = std::max(hi_[k], p[k]);
      }
    // Cells 4x the side that would hold one point each if the points
    // filled the box's two widest extents: they lie on curves, so most
    // cells are empty and a query far from them crosses many shells; at 4x
    // a query costs about half (3-D: a sixth) of that at 1x, measured on
    // free-space boundaries.
    std::array<double, D> ext;
    for (int k = 0; k < D; ++k) ext[k] = hi_[k] - lo_[k];
    std::sort(ext.begin(), ext.end());
    const double area = std::max(ext[D - 1] * (D > 1 ? std::max(ext[D - 2], ext[D - 1] * 1e-3) : 1.0), 1e-12);
    cell_ = std::max(4.0 * std::sqrt(area / static_cast<double>(points.size())), 1e-9);
    size_t cells = 1;
    for (int k = 0; k < D; ++k) {
      dims_[k] = std::max(1, static_cast<int>(std::ceil((hi_[k] - lo_[k]) / cell_)) + 1);
      cells *= static_cast<size_t>(dims_[k]);
    }
    // Counting sort of the points into their cells.
    offset_.assign(cells + 1, 0);
    std::vector<size_t> of(points.size());
    for (size_t i = 0; i < points.size(); ++i) {
      of[i] = cellIndex(cellOf(points[i]));
      ++offset_[of[i] + 1];
    }
    for (size_t c = 0; c < cells; ++c) offset_[c + 1] += offset_[c];
    order_.resize(points.size());
    std::vector<size_t> fill(offset_.begin(), offset_.end() - 1);
    for (size_t i = 0; i < points.size(); ++i) order_[fill[of[i]]++] = static_cast<int>(i);
    // The points in cell order: a cell's points are read in a row.
    sorted_.resize(points.size());
    for (size_t j = 0; j < order_.size(); ++j) sorted_[j] = points[order_[j]];
  }

  bool empty() const { return sorted_.empty(); }
  size_t size() const { return sorted_.size(); }

  /// The squared Euclidean distance from q to the nearest point (+inf when
  /// the set is empty), and its index in `nearest` when given.
  double nearestSquared(const Point& q, int* nearest = nullptr) const {
    double best = std::numeric_limits<double>::infinity();
    if (sorted_.empty()) return best;
    // Search from q's projection q' onto the grid's box: for any point p
    // in the box |p - q|^2 >= |p - q'|^2 + |q - q'|^2, and points beyond
    // shell r around q''s cell are at least r cells from q'. (Also keeps
    // the cell indices of far queries within int.)
    std::array<int, D> c;
    double off2 = 0.0;
    int reach = 0;
    for (int k = 0; k < D; ++k) {
      const double qk = std::clamp(q[k], lo_[k], lo_[k] + dims_[k] * cell_);
      off2 += (q[k] - qk) * (q[k] - qk);
      c[k] = std::clamp(static_cast<int>(std::floor((qk - lo_[k]) / cell_)), 0, dims_[k] - 1);
      reach = std::max({reach, c[k] + 1, dims_[k] - c[k]});
    }
    for (int r = 0; r <= reach; ++r) {
      visitShell(c, r, [&](size_t cell) {
        for (size_t i = offset_[cell]; i < offset_[cell + 1]; ++i) {
          const Point& p = sorted_[i];
          const double s = squared(p, q);
          if (s < best) {
            best = s;
            if (nearest) *nearest = order_[i];
          }
        }
      });
      const double bound = r * cell_;
      if (best <= bound * bound + off2) break;
    }
    return best;
  }

  /// nearestSquared() of each query in turn, the same values, into `out`;
  /// fast when consecutive queries are close (the points of a path). The
  /// distance to the set is 1-Lipschitz: for q within `slack` of an anchor
  /// query a whose nearest point is at d(a), q's nearest point lies within
  /// d(a) + 2 slack of a. Those points are gathered once per anchor and
  /// each query near it takes the least of their distances, which is the
  /// full search's least (the same points, the same arithmetic).
  void nearestSquaredAlong(const std::vector<Point>& queries, std::vector<double>& out) const {
    out.clear();
    out.reserve(queries.size());
    std::vector<Point> near;  // the anchor's candidates, in a row
    Point anchor{};
    double slack = -1.0;  // no anchor yet
    for (const Point& q : queries) {
      if (sorted_.empty()) {
        out.push_back(std::numeric_limits<double>::infinity());
        continue;
      }
      if (slack >= 0.0 && squared(q, anchor) <= slack * slack) {
        out.push_back(leastSquared(near, q));
        continue;
      }
      const double best = nearestSquared(q);
      out.push_back(best);
      if (!std::isfinite(best)) {  // a query of NaN: no anchor
        slack = -1.0;
        continue;
      }
      // A twentieth of the distance (at least a tenth of a cell): a small
      // disc of candidates, and an anchor still serves several 1/4-px
      // steps of a path (measured on the samples' paths: 3-4x faster than
      // one query at a time; a quarter of the distance gathers too many).
      anchor = q;
      const double d = std::sqrt(best);
      slack = std::max(0.05 * d, 0.1 * cell_);
      // Rounding in d and in the distances tested: a margin far below any
      // gap between points.
      const double reach = (d + 2.0 * slack) * (1.0 + 1e-9) + 1e-12 * cell_;
      gather(q, reach, near);
    }
  }

 private:
  static double squared(const Point& a, const Point& b) {
    double s = 0.0;
    for (int k = 0; k < D; ++k) s += (a[k] - b[k]) * (a[k] - b[k]);
    return s;
  }
  // The least squared distance from q to `points` (+inf when empty): four
  // running minima, not one chain of dependent comparisons (the least is
  // the same in any order).
  static double leastSquared(const std::vector<Point>& points, const Point& q) {
    constexpr double inf = std::numeric_limits<double>::infinity();
    double b[4] = {inf, inf, inf, inf};
    const size_t n = points.size();
    size_t i = 0;
    for (; i + 4 <= n; i += 4)
      for (int l = 0; l < 4; ++l) b[l] = std::min(b[l], squared(points[i + l], q));
    for (; i < n; ++i) b[0] = std::min(b[0], squared(points[i], q));
    return std::min(std::min(b[0], b[1]), std::min(b[2], b[3]));
  }
  // The points within `reach` of q.
  void gather(const Point& q, double reach, std::vector<Point>& out) const {
    out.clear();
    std::array<int, D> lo, hi;
    for (int k = 0; k < D; ++k) {
      const double a = std::clamp((q[k] - reach - lo_[k]) / cell_, -1.0, static_cast<double>(dims_[k]));
      const double b = std::clamp((q[k] + reach - lo_[k]) / cell_, -1.0, static_cast<double>(dims_[k]));
      lo[k] = std::max(0, static_cast<int>(std::floor(a)));
      hi[k] = std::min(dims_[k] - 1, static_cast<int>(std::floor(b)));
      if (lo[k] > hi[k]) return;
    }
    const double r2 = reach * reach;
    forEachCell(lo, hi, [&](size_t cell) {
      for (size_t j = offset_[cell]; j < offset_[cell + 1]; ++j)
        if (squared(sorted_[j], q) <= r2) out.push_back(sorted_[j]);
    });
  }
  // Calls f(cell) for the cells of the box lo..hi (inclusive, within the grid).
  template <class F>
  void forEachCell(const std::array<int, D>& lo, const std::array<int, D>& hi, F&& f) const {
    std::array<int, D> i = lo;
    for (;;) {
      f(cellIndex(i));
      int j = 0;
      for (; j < D; ++j) {
        if (++i[j] <= hi[j]) break;
        i[j] = lo[j];
      }
      if (j == D) break;
    }
  }

  std::array<int, D> cellOf(const Point& p) const {
    std::array<int, D> c;
    for (int k = 0; k < D; ++k) c[k] = std::clamp(static_cast<int>(std::floor((p[k] - lo_[k]) / cell_)), 0, dims_[k] - 1);
    return c;
  }
  size_t cellIndex(const std::array<int, D>& c) const {
    size_t i = 0;
    for (int k = D - 1; k >= 0; --k) i = i * static_cast<size_t>(dims_[k]) + static_cast<size_t>(c[k]);
    return i;
  }
  // Calls f(cell) for the cells of the grid at Chebyshev distance exactly r
  // from c (a cell of the grid): the shell's faces, each cell
  // once, so a shell costs O(r^(D-1)) and not the O(r^D) of its cube.
  template <class F>
  void visitShell(const std::array<int, D>& c, int r, F&& f) const {
    if (r == 0) {
      for (int k = 0; k < D; ++k)
        if (c[k] < 0 || c[k] >= dims_[k]) return;
      f(cellIndex(c));
      return;
    }
    for (int k = 0; k < D; ++k)
      for (int side = -1; side <= 1; side += 2) {
        // The face i[k] = c[k] + side r; axes before k leave out their own
        // faces' cells, which those faces visit.
        std::array<int, D> lo, hi;
        bool empty = false;
        for (int j = 0; j < D; ++j) {
          if (j == k) {
            lo[j] = hi[j] = c[k] + side * r;
          } else {
            const int inset = j < k ? 1 : 0;
            lo[j] = std::max(c[j] - r + inset, 0);
            hi[j] = std::min(c[j] + r - inset, dims_[j] - 1);
          }
          empty = empty || lo[j] > hi[j] || lo[j] < 0 || hi[j] >= dims_[j];
        }
        if (empty) continue;
        forEachCell(lo, hi, f);
      }
  }

  std::vector<Point> sorted_;  // the points in cell order: the j-th is point order_[j]
  Point lo_{}, hi_{};
  double cell_ = 1.0;
  std::array<int, D> dims_{};
  std::vector<size_t> offset_;
  std::vector<int> order_;
};

}  // namespace catageo::detail
