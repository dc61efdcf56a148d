// SPDX-License-Identifier: GPL-3.0-or-later
//
// The accuracy tables of docs/eikonal.md: fast-marching distances against
// exact ones, as Markdown.
//
//   build/bench/catageo_accuracy_tables > tables.md
#include "accuracy.hpp"

#include <catageo/calibration.hpp>
#include <catageo/eikonal.hpp>

#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <iostream>

using namespace catageo;

namespace {

const std::string kCalib = std::string(CATAGEO_SAMPLE_DATA) + "/calib/";
const std::vector<cv::Point2d> kSources = {
    {500.0, 300.0}, {399.5, 150.2}, {620.3, 420.7}, {300.0, 400.0}, {450.0, 520.0}, {250.4, 210.9}};

void row(const char* label, const accuracy::ErrorStats& s, size_t vertices) {
  std::printf("| %s | %zu | %zu | %.3f | %.3f |\n", label, vertices, s.compared, 100 * s.mean_relative,
              100 * s.max_relative);
}

void sphereGrid(const std::string& calib, double radius) {
  const UnifiedCamera cam = readCalibration(kCalib + calib);
  const TriangleMesh mesh = gridMesh(cam.imageSize(), cam.domainMask());
  FastMarching fm(mesh, MetricField::sphere(cam));
  std::printf("\n**%s, pixel grid, source radius %.0f px**\n\n| source | vertices | compared | mean %% | max %% |\n|---|---|---|---|---|\n",
              calib.c_str(), radius);
  for (const auto& s : kSources) {
    fm.clearSources();
    fm.addSourcePoint(s, radius);
    fm.solve();
    const auto st = accuracy::compare(
        mesh, fm.distances(), [&](const cv::Point2d& u) { return sphereAngle(cam, s, u); }, {s}, 3.0,
        [&](const cv::Point2d& u) { return accuracy::greatCircleInside(cam, s, u); }, 3);
    char label[64];
    std::snprintf(label, sizeof label, "(%.1f, %.1f)", s.x, s.y);
    row(label, st, mesh.vertexCount());
  }
}

void floorGrid(const std::string& calib) {
  const UnifiedCamera cam = readCalibration(kCalib + calib);
  const FloorPlane floor = FloorPlane::of(cam, 5.0);
  const TriangleMesh mesh = gridMesh(cam.imageSize(), cam.domainMask());
  FastMarching fm(mesh, MetricField::floor(cam, floor));
  std::printf("\n**%s, pixel grid, floor metric (h = %.2f m, within 5 m)**\n\n| source | vertices | compared | mean %% | max %% |\n|---|---|---|---|---|\n",
              calib.c_str(), floor.height);
  for (const cv::Point2d s : {cv::Point2d(500, 300), cv::Point2d(399.5, 150.2), cv::Point2d(300, 400),
                              cv::Point2d(480.7, 380.2), cv::Point2d(330.1, 250.6)}) {
    fm.clearSources();
    fm.addSourcePoint(s);
    fm.solve();
    const auto st = accuracy::compare(
        mesh, fm.distances(), [&](const cv::Point2d& u) { return floorDistance(cam, floor, s, u); }, {s}, 3.0,
        [&](const cv::Point2d& u) { return accuracy::floorSegmentInside(cam, floor, s, u); }, 3);
    char label[64];
    std::snprintf(label, sizeof label, "(%.1f, %.1f)", s.x, s.y);
    row(label, st, mesh.vertexCount());
  }
}

void sphereCdt(const std::string& calib) {
  const UnifiedCamera cam = readCalibration(kCalib + calib);
  std::printf("\n**%s, CGAL mesh of the annulus, sphere metric, source (500, 300)**\n\n| max edge px | vertices | compared | mean %% | max %% |\n|---|---|---|---|---|\n",
              calib.c_str());
  const cv::Point2d s(500, 300);
  for (double size : {16.0, 8.0, 4.0, 2.0}) {
    CdtOptions o;
    o.max_edge = size;
    const TriangleMesh mesh = meshAnnulus(cam, o);
    FastMarching fm(mesh, MetricField::sphere(cam));
    fm.addSourcePoint(s);
    fm.solve();
    const auto st = accuracy::compare(
        mesh, fm.distances(), [&](const cv::Point2d& u) { return sphereAngle(cam, s, u); }, {s}, 2.0 * size,
        [&](const cv::Point2d& u) { return accuracy::greatCircleInside(cam, s, u); });
    char label[32];
    std::snprintf(label, sizeof label, "%.0f", size);
    row(label, st, mesh.vertexCount());
  }
}

void constantMetrics() {
  cv::Mat mask(241, 241, CV_8U, cv::Scalar(0));
  cv::circle(mask, {120, 120}, 115, cv::Scalar(255), -1);
  const cv::Point2d s(120.3, 119.6);
  std::printf("\n**Constant metrics on CGAL meshes of a disc (r = 115 px): mean / max relative error %%, beyond 10 px of the source**\n\n");
  std::printf("| ratio | angle | h = 16 | h = 8 | h = 4 | h = 2 |\n|---|---|---|---|---|---|\n");
  for (double ratio : {1.0, 2.0, 4.0, 10.0}) {
    for (double angle : {0.0, 30.0, 70.0}) {
      const double a = angle * CV_PI / 180.0;
      const cv::Matx22d R(std::cos(a), -std::sin(a), std::sin(a), std::cos(a));
      const cv::Matx22d G = R * cv::Matx22d(ratio * ratio, 0, 0, 1) * R.t();
      std::printf("| %.0f | %.0f |", ratio, angle);
      for (double size : {16.0, 8.0, 4.0, 2.0}) {
        const TriangleMesh mesh = meshFromMask(mask, {1.0, size});
        FastMarching fm(mesh, MetricField::constant(G));
        fm.addSourcePoint(s);
        fm.solve();
        const auto st = accuracy::compare(
            mesh, fm.distances(),
            [&](const cv::Point2d& x) {
              const cv::Vec2d d(x.x - s.x, x.y - s.y);
              return std::sqrt(d.dot(G * d));
            },
            {s}, 10.0);
        std::printf(" %.2f / %.1f |", 100 * st.mean_relative, 100 * st.max_relative);
      }
      std::printf("\n");
    }
  }
}

void backtracking() {
  const UnifiedCamera cam = readCalibration(kCalib + "parabolic_800x600.yaml");
  const TriangleMesh mesh = gridMesh(cam.imageSize(), cam.domainMask());
  FastMarching fm(mesh, MetricField::sphere(cam));
  std::printf("\n**Backtracked geodesics against the exact great circle (parabolic: a circle in the image)**\n\n| source | start | points | max deviation px | length error %% |\n|---|---|---|---|---|\n");
  const std::vector<std::pair<cv::Point2d, cv::Point2d>> pairs = {
      {{500, 300}, {650, 200}}, {{300.5, 200.5}, {250, 420}}, {{450, 520}, {600, 400}}, {{399.5, 150.2}, {200, 300}}};
  for (const auto& [source, start] : pairs) {
    fm.clearSources();
    fm.addSourcePoint(source);
    fm.solve();
    const auto path = fm.backtrack(start);
    double omega = 0.0;
    const double worst = accuracy::greatCircleDeviation(cam, source, start, path, &omega);
    const double len = metricLength(MetricField::sphere(cam), path);
    std::printf("| (%.1f, %.1f) | (%.1f, %.1f) | %zu | %.3f | %.3f |\n", source.x, source.y, start.x, start.y,
                path.size(), worst, 100 * std::abs(len - omega) / omega);
  }
}

}  // namespace

int main() {
  std::printf("Relative errors against exact distances (mean and max over the compared vertices,\n"
              "beyond 3 px of the source; a vertex is compared when the exact geodesic stays inside the domain).\n");
  sphereGrid("hyperbolic_800x600.yaml", FastMarching::kDefaultSourceRadius);
  sphereGrid("parabolic_800x600.yaml", FastMarching::kDefaultSourceRadius);
  sphereGrid("hyperbolic_800x600.yaml", 0.0);
  floorGrid("hyperbolic_800x600.yaml");
  floorGrid("parabolic_800x600.yaml");
  sphereCdt("hyperbolic_800x600.yaml");
  sphereCdt("parabolic_800x600.yaml");
  constantMetrics();
  backtracking();
  return 0;
}
