// SPDX-License-Identifier: GPL-3.0-or-later
//
// The whole method on the 800x600 samples, images in, paths out, without
// writing pictures: per-stage times (free space, Riemannian planner set-up
// and plan, Euclidean planner set-up and plan).
//
//   build/bench/catageo_bench_run --benchmark_repetitions=3
#include <catageo/calibration.hpp>
#include <catageo/freespace.hpp>
#include <catageo/planning.hpp>

#include <benchmark/benchmark.h>
#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <fstream>
#include <regex>

using namespace catageo;

namespace {

const std::string kScenes = std::string(CATAGEO_SAMPLE_DATA) + "/scenes/";
using Clock = std::chrono::steady_clock;

cv::Point2d scenePixel(const UnifiedCamera& cam, const std::string& name, const std::string& key) {
  std::ifstream in(kScenes + name + ".json");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::smatch m;
  std::regex_search(text, m, std::regex("\"" + key + "\": \\[\\s*([-0-9.e]+),\\s*([-0-9.e]+)\\s*\\]"));
  cv::Vec2d u;
  cam.project(cv::Vec3d(std::stod(m[1]), std::stod(m[2]), 0.70), u);
  return {u[0], u[1]};
}

void BM_Method(benchmark::State& state, const std::string& name) {
  const UnifiedCamera cam = readCalibration(kScenes + name + ".yaml");
  const cv::Mat image = cv::imread(kScenes + name + ".png");
  const cv::Point2d start = scenePixel(cam, name, "start"), goal = scenePixel(cam, name, "goal");
  double t_free = 0, t_riem = 0, t_eucl = 0;
  for (auto _ : state) {
    auto t = Clock::now();
    const FreeSpace fs = extractFreeSpace(image, cam);
    t_free += std::chrono::duration<double>(Clock::now() - t).count();
    t = Clock::now();
    PlanningOptions ro;
    ro.metric = PathMetric::Floor;
    const PlannedPath pr = PathPlanner(fs.mask, cam, ro).plan(start, goal);
    t_riem += std::chrono::duration<double>(Clock::now() - t).count();
    t = Clock::now();
    PlanningOptions eo;
    eo.metric = PathMetric::Euclidean;
    const PlannedPath pe = PathPlanner(fs.mask, cam, eo).plan(start, goal);
    t_eucl += std::chrono::duration<double>(Clock::now() - t).count();
    benchmark::DoNotOptimize(pr.pixels.data());
    benchmark::DoNotOptimize(pe.pixels.data());
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["freespace_ms"] = 1e3 * t_free / n;
  state.counters["fm2_riemannian_ms"] = 1e3 * t_riem / n;
  state.counters["fm2_euclidean_ms"] = 1e3 * t_eucl / n;
}

}  // namespace

BENCHMARK_CAPTURE(BM_Method, corridor_indoor_hyperbolic, "corridor_indoor_hyperbolic")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Method, crossroads_outdoor_parabolic, "crossroads_outdoor_parabolic")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Method, obstacles_indoor_parabolic, "obstacles_indoor_parabolic")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Method, obstacles_outdoor_hyperbolic, "obstacles_outdoor_hyperbolic")->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
