// SPDX-License-Identifier: GPL-3.0-or-later
//
// The whole method on one colour image, as `catageo run` does it, without
// writing anything: free space, Riemannian and Euclidean Fast Marching
// Square, then only the outputs asked for (maps, pictures, views), the
// paths' JSON and the report. The command writes the result; the fuzzer of
// the image path checks it.
#pragma once

#include <catageo/camera.hpp>
#include <catageo/navigator.hpp>

#include "map_output.hpp"
#include "pipeline.hpp"

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <chrono>
#include <string>
#include <utility>
#include <vector>

namespace catageo::cli {

/// What `catageo run --outputs` selects, as bits. The free space and both
/// plans are always computed: every output needs them.
enum Output : unsigned {
  kReport = 1u << 0,    ///< report.json
  kPaths = 1u << 1,     ///< path_riemannian.json, path_euclidean.json (and .csv with floor_height)
  kMaps = 1u << 2,      ///< mask.png and the float TIFFs (colour distance, F1, F2)
  kPictures = 1u << 3,  ///< colour PNGs of the maps with the paths, paths.png
  kViews = 1u << 4,     ///< birdseye.png, birdseye_clearance.png, panorama.png
  kMap = 1u << 5,       ///< map.yaml and map.pgm: the ROS map_server occupancy map (needs floor_height)
};
/// Everything but the occupancy map, which needs floor_height.
constexpr unsigned kAllOutputs = kReport | kPaths | kMaps | kPictures | kViews;

/// "report,paths,..." to Output bits; throws InvalidArgument naming an
/// unknown word.
unsigned parseOutputs(const std::string& list);
/// The names of the bits set, in the order of the help ("report", ...).
std::vector<std::string> outputNames(unsigned outputs);

struct FrameSettings {
  PlanPoint start, goal;                ///< pixels, and how they were given
  std::string metric = "riemannian";    ///< the Riemannian planner's: riemannian, sphere or floor
  double saturation_m = 1.0;            ///< F1_sat of the floor metric [m]
  double max_speed = 1.0;               ///< velocity profile's top speed [m/s]
  double step_m = 0.05;                 ///< spacing of path_m and poses [m]
  double birdseye_scale = 100.0;        ///< bird's-eye pixels per metre
  cv::Size birdseye_size{800, 800};
  cv::Size panorama_size{1440, 240};
  unsigned outputs = kAllOutputs;       ///< Output bits: what to make besides the plans
  MapSettings map;                      ///< the occupancy map's grid (the map output)
};

struct FrameResult {
  std::vector<std::pair<std::string, cv::Mat>> images;  ///< output file name, image or float map (those asked for)
  nlohmann::json path_riemannian, path_euclidean;        ///< pathJson of both plans
  std::string csv_riemannian, csv_euclidean;             ///< pathCsv of both (with `paths` and floor_height)
  cv::Mat free_mask;                                     ///< the free space (CV_8U, 255 = free)
  nlohmann::json report;  ///< comparison, free space, per-stage seconds (without writing)
};

/// The files of one frame that `catageo run` writes with these settings for
/// this camera (images, paths' JSON, report.json): for checking them before
/// the work.
std::vector<std::string> frameOutputFiles(const FrameSettings& settings, const UnifiedCamera& camera);

using Clock = std::chrono::steady_clock;
/// Wall time since t [s], for the report's per-stage timings.
inline double secondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// The Navigator's options for these settings: its planners' metric,
/// saturation, speed and step.
NavigatorOptions navigatorOptions(const FrameSettings& settings, const UnifiedCamera& camera);

/// One frame through `navigator` (made with navigatorOptions(settings,
/// camera)), which keeps what depends on the camera alone from frame to
/// frame. Throws catageo::Error (PlanningError when there is no path).
FrameResult processFrame(Navigator& navigator, const cv::Mat& image, const FrameSettings& settings);
/// One frame with a Navigator of its own.
FrameResult processFrame(const UnifiedCamera& camera, const cv::Mat& image, const FrameSettings& settings);

}  // namespace catageo::cli
