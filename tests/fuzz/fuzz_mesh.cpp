// SPDX-License-Identifier: GPL-3.0-or-later
//
// libFuzzer target: mesh building and fast marching on arbitrary masks.
// The input is a mask (up to 64x64, one bit per pixel) and a few option
// bytes; the CGAL mesher and the pixel grid mesh it, anisotropic fast
// marching solves from its boundary and from a point, and a geodesic is
// traced back. Anything but a catageo::Error or a wrong result is a finding.
#include <catageo/eikonal.hpp>
#include <catageo/error.hpp>
#include <catageo/mesh.hpp>
#include <catageo/metric.hpp>

#include <cmath>
#include <cstdint>
#include <cstdlib>

namespace {

using namespace catageo;

// The distance field's invariants: no NaN, nothing negative, sources at 0.
void check(const FastMarching& fm, const FastMarchingSummary& summary, bool boundary) {
  const std::vector<double>& d = fm.distances();
  if (d.size() != fm.mesh().vertexCount() || summary.vertices != d.size()) std::abort();
  size_t unreached = 0;
  for (size_t v = 0; v < d.size(); ++v) {
    if (std::isnan(d[v]) || d[v] < 0.0) std::abort();
    if (std::isinf(d[v])) ++unreached;
    if (boundary && fm.mesh().isBoundaryVertex(static_cast<int>(v)) && d[v] != 0.0) std::abort();
  }
  if (unreached != summary.unreached) std::abort();
}

void solve(const TriangleMesh& mesh, const MetricField& metric, const cv::Point2d& p) {
  FastMarching fm(mesh, metric);
  fm.addBoundarySources();
  check(fm, fm.solve(), true);
  if (!mesh.locate(p).inside()) return;
  fm.clearSources();
  fm.addSourcePoint(p);
  check(fm, fm.solve(), false);
  // Back from the farthest reached vertex to the point.
  const std::vector<double>& d = fm.distances();
  int far = -1;
  for (size_t v = 0; v < d.size(); ++v)
    if (std::isfinite(d[v]) && (far < 0 || d[v] > d[far])) far = static_cast<int>(v);
  if (far < 0) return;
  try {
    const std::vector<cv::Point2d> path = fm.backtrack(mesh.vertices()[far]);
    if (path.empty()) std::abort();
  } catch (const GeodesicError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 6) return 0;
  const int w = 2 + data[0] % 63, h = 2 + data[1] % 63;
  const uint8_t options = data[2], anisotropy = data[3];
  const cv::Point2d p(data[4] * w / 256.0, data[5] * h / 256.0);
  cv::Mat mask(h, w, CV_8U, cv::Scalar(0));
  for (int i = 0; i < w * h; ++i) {
    const size_t byte = 6 + static_cast<size_t>(i) / 8;
    if (byte < size && (data[byte] >> (i % 8)) & 1) mask.at<uint8_t>(i / w, i % w) = 255;
  }
  // A constant metric, isotropic up to ratio 16, at any angle.
  const double ratio = 1.0 + (anisotropy & 15), angle = (anisotropy >> 4) * CV_PI / 16.0;
  const double c = std::cos(angle), s = std::sin(angle);
  const cv::Matx22d R(c, -s, s, c);
  const cv::Matx22d G = R * cv::Matx22d(1.0, 0.0, 0.0, ratio * ratio) * R.t();
  const MetricField metric = MetricField::constant(0.5 * (G + G.t()));  // exactly symmetric
  try {
    CdtOptions o;
    static const double kEdges[] = {0.0, 1.0, 2.0, 4.0, 8.0};
    static const double kTolerances[] = {0.0, 0.5, 1.0};
    o.max_edge = kEdges[options % 5];
    o.simplify_tolerance = kTolerances[(options / 5) % 3];
    o.min_region_area = (options / 15) % 2 ? 0.0 : 4.0;
    solve(meshFromMask(mask, o), metric, p);
  } catch (const Error&) {
  }
  try {
    solve(gridMesh(mask.size(), mask), metric, p);
  } catch (const Error&) {
  }
  return 0;
}
