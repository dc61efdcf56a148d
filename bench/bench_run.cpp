// SPDX-License-Identifier: GPL-3.0-or-later
//
// The whole method per frame, as a robot's camera loop runs it: one
// Navigator per camera (made outside the timing), then per frame free
// space, the shared CGAL mesh, Riemannian and Euclidean Fast Marching
// Square and both paths. Medians over repetitions, per stage, beside one
// isotropic scikit-fmm solve of an 800x600 grid timed in the same run (the
// issue's yardstick: the whole frame within a third of it).
//
//   build/bench/catageo_bench_run [--repetitions N] [--opencv-threads N]
//
// One core: OpenCV's own filters run on one thread unless --opencv-threads
// says otherwise (the targets are for one core). Beside the wall
// clock, the frame's CPU time on its thread and scikit-fmm's on its own:
// on a shared machine the wall clock also counts the time the process
// waited for a core. (With more OpenCV threads, the CPU figures leave out
// the worker threads.)
#include "scikit_fmm.hpp"
#include "timing.hpp"

#include <catageo/calibration.hpp>
#include <catageo/navigator.hpp>

#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>

#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using namespace catageo;
using bench::median;

namespace {

const std::string kScenes = std::string(CATAGEO_SAMPLE_DATA) + "/scenes/";

double threadSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// Minor page faults of this thread so far: memory a frame maps afresh
// (and the kernel zeroes) instead of reusing.
double threadPageFaults() {
  rusage u{};
  getrusage(RUSAGE_THREAD, &u);
  return static_cast<double>(u.ru_minflt);
}

struct Scene {
  std::string name, folder;
};

// The scene's start or goal, in metres in the sphere frame, as a pixel.
cv::Point2d scenePixel(const UnifiedCamera& cam, const nlohmann::json& j, const char* key) {
  cv::Vec2d u;
  cam.project(cv::Vec3d(j[key][0].get<double>(), j[key][1].get<double>(), j["floor_height"].get<double>()), u);
  return {u[0], u[1]};
}

}  // namespace

int main(int argc, char** argv) {
  int repetitions = 15, opencv_threads = 1;
  for (int i = 1; i + 1 < argc; ++i) {
    if (!std::strcmp(argv[i], "--repetitions")) repetitions = std::max(1, std::atoi(argv[i + 1]));
    if (!std::strcmp(argv[i], "--opencv-threads")) opencv_threads = std::max(1, std::atoi(argv[i + 1]));
  }
  cv::setNumThreads(opencv_threads);
  const std::vector<Scene> scenes = {{"corridor_indoor_hyperbolic", ""},
                                     {"crossroads_outdoor_parabolic", ""},
                                     {"obstacles_indoor_parabolic", ""},
                                     {"obstacles_outdoor_hyperbolic", ""},
                                     {"warehouse_1280_hyperbolic", "tuning/"}};
  std::printf("| scene | size | free space | mesh | Riemannian FM2 | Euclidean FM2 | frame | frame CPU | page faults | vertices |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  std::vector<double> frame_800, cpu_800;
  double frame_1280 = 0.0, cpu_1280 = 0.0;
  for (const Scene& s : scenes) {
    const std::string base = kScenes + s.folder + s.name;
    std::ifstream in(base + ".json");
    const nlohmann::json j = nlohmann::json::parse(in);
    const UnifiedCamera cam = readCalibration(base + ".yaml");
    // The bundled samples are PNG; the 1280x1024 tuning scene is stored as JPEG.
    const cv::Mat image = cv::imread(base + (std::filesystem::exists(base + ".png") ? ".png" : ".jpg"));
    const cv::Point2d start = scenePixel(cam, j, "start"), goal = scenePixel(cam, j, "goal");
    NavigatorOptions no;
    no.riemannian.snap = no.euclidean.snap = true;  // a start or goal just outside a mask is no benchmark failure
    no.free_space.floor_likelihood_map = false;     // as catageo run: nothing reads it
    Navigator nav(cam, no);
    nav.process(image, start, goal);  // warm up (first-touch page faults)
    std::vector<double> fs, mesh, riem, eucl, total, cpu, faults;
    size_t vertices = 0;
    for (int r = 0; r < repetitions; ++r) {
      const double c0 = threadSeconds(), f0 = threadPageFaults();
      const NavigationFrame f = nav.process(image, start, goal);
      cpu.push_back(threadSeconds() - c0);
      faults.push_back(threadPageFaults() - f0);
      fs.push_back(f.seconds.free_space);
      mesh.push_back(f.seconds.mesh);
      riem.push_back(f.seconds.riemannian);
      eucl.push_back(f.seconds.euclidean);
      total.push_back(f.seconds.total);
      vertices = f.space->mesh().vertexCount();
    }
    const double t = median(total), c = median(cpu);
    if (cam.imageSize() == cv::Size(800, 600)) {
      frame_800.push_back(t);
      cpu_800.push_back(c);
    }
    if (cam.imageSize().width == 1280) frame_1280 = t, cpu_1280 = c;
    std::printf("| %s | %dx%d | %.1f ms | %.1f ms | %.1f ms | %.1f ms | **%.1f ms** | %.1f ms | %.0f | %zu |\n",
                s.name.c_str(), cam.imageSize().width, cam.imageSize().height, 1e3 * median(fs), 1e3 * median(mesh),
                1e3 * median(riem), 1e3 * median(eucl), 1e3 * t, 1e3 * c, median(faults), vertices);
  }
  const double ms800 = 1e3 * median(frame_800), cpu800 = 1e3 * median(cpu_800);
  std::printf("\nOpenCV threads: %d\n", cv::getNumThreads());
  std::printf("whole method per 800x600 frame (median of the scenes' medians, %d repetitions): %.1f ms "
              "(target 33 ms); 1280x1024: %.1f ms (target 90 ms)\n",
              repetitions, ms800, 1e3 * frame_1280);
  std::printf("CPU time of the frame's thread: %.1f ms per 800x600 frame, %.1f ms at 1280x1024\n", cpu800,
              1e3 * cpu_1280);
  const bench::ReferenceTime skfmm = bench::scikitFmm();
  if (std::isnan(skfmm.wall_ms)) {
    std::printf("scikit-fmm reference: not installed (pip install scikit-fmm numpy)\n");
  } else {
    std::printf("scikit-fmm reference: isotropic first-order solve on 800x600: %.1f ms (median of 5); "
                "ratio frame / scikit-fmm = %.2f (target <= 0.33)\n",
                skfmm.wall_ms, ms800 / skfmm.wall_ms);
    std::printf("in CPU time: scikit-fmm %.1f ms, ratio %.2f\n", skfmm.cpu_ms, cpu800 / skfmm.cpu_ms);
  }
  return 0;
}
