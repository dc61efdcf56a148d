// SPDX-License-Identifier: GPL-3.0-or-later
//
// Fast-marching speed: one solve on the 800x600 pixel grid and on CGAL
// meshes, vertices per second and the error of the solve, with one
// scikit-fmm solve on the same grid timed in the same run as a reference
// (when Python has scikit-fmm).
//
//   build/bench/catageo_bench_eikonal --benchmark_repetitions=5
#include "accuracy.hpp"
#include "scikit_fmm.hpp"
#include "timing.hpp"

#include <catageo/calibration.hpp>
#include <catageo/eikonal.hpp>

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>
#include <map>
#include <string>

using namespace catageo;

namespace {

const std::string kCalib = std::string(CATAGEO_SAMPLE_DATA) + "/calib/";

struct Case {
  UnifiedCamera camera;
  TriangleMesh mesh;
  std::unique_ptr<FastMarching> solver;
};

// Meshes and solvers are set up once per case, outside the timing.
Case& sphereCase(const std::string& calib, bool whole_image) {
  static std::map<std::string, std::unique_ptr<Case>> cases;
  const std::string key = calib + (whole_image ? "/whole" : "/annulus");
  auto& c = cases[key];
  if (!c) {
    const UnifiedCamera cam = readCalibration(kCalib + calib);
    TriangleMesh mesh = whole_image ? gridMesh(cam.imageSize()) : gridMesh(cam.imageSize(), cam.domainMask());
    c = std::make_unique<Case>(Case{cam, std::move(mesh), nullptr});
    c->solver = std::make_unique<FastMarching>(c->mesh, MetricField::sphere(cam));
  }
  return *c;
}

void solveAndReport(benchmark::State& state, Case& c, const cv::Point2d& source,
                    const std::function<double(const cv::Point2d&)>& exact,
                    const std::function<bool(const cv::Point2d&)>& include) {
  c.solver->clearSources();
  c.solver->addSourcePoint(source);
  FastMarchingSummary s;
  for (auto _ : state) {
    s = c.solver->solve();
    benchmark::DoNotOptimize(c.solver->distances().data());
  }
  state.counters["vertices"] = static_cast<double>(s.accepted);
  state.counters["vertices/s"] =
      benchmark::Counter(static_cast<double>(s.accepted), benchmark::Counter::kIsIterationInvariantRate);
  const auto st = accuracy::compare(c.mesh, c.solver->distances(), exact, {source}, 3.0, include, 11);
  state.counters["mean_err_%"] = 100.0 * st.mean_relative;
  state.counters["max_err_%"] = 100.0 * st.max_relative;
}

void BM_SphereGrid(benchmark::State& state, const std::string& calib, bool whole) {
  Case& c = sphereCase(calib, whole);
  const cv::Point2d source(500.0, 300.0);
  solveAndReport(
      state, c, source, [&](const cv::Point2d& u) { return sphereAngle(c.camera, source, u); },
      [&](const cv::Point2d& u) { return c.camera.inMirror(u) && accuracy::greatCircleInside(c.camera, source, u); });
}

void BM_FloorGrid(benchmark::State& state, const std::string& calib) {
  static std::unique_ptr<Case> c;
  const UnifiedCamera cam = readCalibration(kCalib + calib);
  const FloorPlane floor = FloorPlane::of(cam, 5.0);
  if (!c) {
    c = std::make_unique<Case>(Case{cam, gridMesh(cam.imageSize(), cam.domainMask()), nullptr});
    c->solver = std::make_unique<FastMarching>(c->mesh, MetricField::floor(cam, floor));
  }
  const cv::Point2d source(500.0, 300.0);
  solveAndReport(
      state, *c, source, [&](const cv::Point2d& u) { return floorDistance(cam, floor, source, u); },
      [&](const cv::Point2d& u) { return accuracy::floorSegmentInside(cam, floor, source, u); });
}

void BM_SphereCdt(benchmark::State& state, const std::string& calib) {
  static std::map<int64_t, std::unique_ptr<Case>> cases;
  auto& c = cases[state.range(0)];
  const UnifiedCamera cam = readCalibration(kCalib + calib);
  if (!c) {
    CdtOptions o;
    o.max_edge = static_cast<double>(state.range(0));
    c = std::make_unique<Case>(Case{cam, meshAnnulus(cam, o), nullptr});
    c->solver = std::make_unique<FastMarching>(c->mesh, MetricField::sphere(cam));
  }
  const cv::Point2d source(500.0, 300.0);
  solveAndReport(
      state, *c, source, [&](const cv::Point2d& u) { return sphereAngle(cam, source, u); },
      [&](const cv::Point2d& u) { return accuracy::greatCircleInside(cam, source, u); });
}

// The pixel lattice: the metric sampled once per camera (outside the
// timing, as a camera loop would), then solves.
struct GridCase {
  UnifiedCamera camera;
  cv::Mat domain;
  GridMetric metric;
  std::unique_ptr<GridFastMarching> solver;
};

GridCase& gridCase(const std::string& calib, bool whole_image, bool floor_metric) {
  static std::map<std::string, std::unique_ptr<GridCase>> cases;
  const std::string key = calib + (whole_image ? "/whole" : "/annulus") + (floor_metric ? "/floor" : "/sphere");
  auto& c = cases[key];
  if (!c) {
    const UnifiedCamera cam = readCalibration(kCalib + calib);
    const cv::Mat domain = whole_image ? cv::Mat(cam.imageSize(), CV_8U, cv::Scalar(255)) : cam.domainMask();
    const MetricField G =
        floor_metric ? MetricField::floor(cam, FloorPlane::of(cam, 5.0)) : MetricField::sphere(cam);
    c = std::make_unique<GridCase>(GridCase{cam, domain, GridMetric(G, cam.imageSize(), domain), nullptr});
    c->solver = std::make_unique<GridFastMarching>(c->metric);
  }
  return *c;
}

void gridSolveAndReport(benchmark::State& state, GridCase& c, const cv::Point2d& source,
                        const std::function<double(const cv::Point2d&)>& exact,
                        const std::function<bool(const cv::Point2d&)>& include) {
  FastMarchingSummary s;
  for (auto _ : state) {
    // Sources are part of each solve: a new goal per plan.
    c.solver->clearSources();
    c.solver->addSourcePoint(source);
    s = c.solver->solve();
    benchmark::DoNotOptimize(c.solver->distance().data);
  }
  state.counters["vertices"] = static_cast<double>(s.accepted);
  state.counters["vertices/s"] =
      benchmark::Counter(static_cast<double>(s.accepted), benchmark::Counter::kIsIterationInvariantRate);
  const auto st = accuracy::compareRaster(c.solver->distance(), c.domain, exact, {source}, 3.0, include, 11);
  state.counters["mean_err_%"] = 100.0 * st.mean_relative;
  state.counters["max_err_%"] = 100.0 * st.max_relative;
  state.counters["bytes/vertex"] =
      static_cast<double>(c.solver->memoryBytes() + c.metric.memoryBytes()) / c.camera.imageSize().area();
}

void BM_GridSphere(benchmark::State& state, const std::string& calib, bool whole) {
  GridCase& c = gridCase(calib, whole, false);
  const cv::Point2d source(500.0, 300.0);
  gridSolveAndReport(
      state, c, source, [&](const cv::Point2d& u) { return sphereAngle(c.camera, source, u); },
      [&](const cv::Point2d& u) { return c.camera.inMirror(u) && accuracy::greatCircleInside(c.camera, source, u); });
}

void BM_GridFloor(benchmark::State& state, const std::string& calib) {
  GridCase& c = gridCase(calib, false, true);
  const FloorPlane floor = FloorPlane::of(c.camera, 5.0);
  const cv::Point2d source(500.0, 300.0);
  gridSolveAndReport(
      state, c, source, [&](const cv::Point2d& u) { return floorDistance(c.camera, floor, source, u); },
      [&](const cv::Point2d& u) { return accuracy::floorSegmentInside(c.camera, floor, source, u); });
}

// What a camera costs once: the sphere metric sampled on the whole grid.
void BM_GridMetricSphere(benchmark::State& state) {
  const UnifiedCamera cam = readCalibration(kCalib + "hyperbolic_800x600.yaml");
  const MetricField Gs = MetricField::sphere(cam);
  for (auto _ : state) {
    GridMetric g(Gs, cam.imageSize());
    benchmark::DoNotOptimize(&g);
  }
}

void BM_SetupSphereGrid(benchmark::State& state) {
  const UnifiedCamera cam = readCalibration(kCalib + "hyperbolic_800x600.yaml");
  const TriangleMesh mesh = gridMesh(cam.imageSize());
  const MetricField Gs = MetricField::sphere(cam);
  for (auto _ : state) {
    FastMarching fm(mesh, Gs);
    benchmark::DoNotOptimize(&fm);
  }
  state.counters["vertices"] = static_cast<double>(mesh.vertexCount());
}

}  // namespace

BENCHMARK_CAPTURE(BM_SphereGrid, hyperbolic_whole_800x600, "hyperbolic_800x600.yaml", true)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SphereGrid, hyperbolic_annulus, "hyperbolic_800x600.yaml", false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SphereGrid, parabolic_annulus, "parabolic_800x600.yaml", false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_FloorGrid, hyperbolic_annulus_5m, "hyperbolic_800x600.yaml")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SphereCdt, hyperbolic_annulus, "hyperbolic_800x600.yaml")
    ->Arg(8)->Arg(4)->Arg(2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SetupSphereGrid)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_GridSphere, hyperbolic_whole_800x600, "hyperbolic_800x600.yaml", true)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_GridSphere, hyperbolic_annulus, "hyperbolic_800x600.yaml", false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_GridSphere, parabolic_annulus, "parabolic_800x600.yaml", false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_GridFloor, hyperbolic_annulus_5m, "hyperbolic_800x600.yaml")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GridMetricSphere)->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  // The reference ratio, all timed here as medians of 5: the lattice
  // solver (the one the pixel-grid target is for; its set-up is per camera)
  // and the mesh solver on the grid's triangle mesh.
  auto median5 = [](auto& solver) {  // from (500, 300), as scikit-fmm solves
    std::vector<double> ms;
    for (int i = 0; i < 5; ++i) {
      solver.clearSources();
      solver.addSourcePoint({500.0, 300.0});
      ms.push_back(solver.solve().seconds * 1e3);
    }
    return bench::median(ms);
  };
  const double lattice = median5(*gridCase("hyperbolic_800x600.yaml", true, false).solver);
  Case& c = sphereCase("hyperbolic_800x600.yaml", true);
  const double mesh = median5(*c.solver);
  const double ms = bench::scikitFmmMilliseconds();
  const double n = static_cast<double>(c.mesh.vertexCount());
  std::cout << "\ncatageo, sphere metric, whole 800x600 grid (" << c.mesh.vertexCount() << " vertices), medians of 5:\n"
            << "  lattice solver (GridFastMarching): " << lattice << " ms, " << n / lattice / 1e3 << " M vertices/s\n"
            << "  mesh solver (FastMarching on the grid's triangles): " << mesh << " ms, " << n / mesh / 1e3
            << " M vertices/s\n";
  if (std::isnan(ms)) {
    std::cout << "scikit-fmm reference: not installed (pip install scikit-fmm numpy)\n";
  } else {
    std::cout << "scikit-fmm reference: isotropic first-order solve on 800x600: " << ms
              << " ms (median of 5); ratio lattice / scikit-fmm = " << lattice / ms
              << ", mesh / scikit-fmm = " << mesh / ms << "\n";
  }
  return 0;
}
