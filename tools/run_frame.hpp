// SPDX-License-Identifier: GPL-3.0-or-later
//
// The whole method on one colour image, as `catageo run` does it, without
// writing anything: free space, Riemannian and Euclidean Fast Marching
// Square, the maps and pictures, the paths' JSON and the report. The
// command writes the result; the fuzzer of the image path checks it.
#pragma once

#include <catageo/camera.hpp>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <chrono>
#include <string>
#include <utility>
#include <vector>

namespace catageo::cli {

struct FrameSettings {
  cv::Point2d start, goal;              ///< pixels
  std::string metric = "riemannian";    ///< the Riemannian planner's: riemannian, sphere or floor
  double birdseye_scale = 100.0;        ///< bird's-eye pixels per metre
  cv::Size birdseye_size{800, 800};
  cv::Size panorama_size{1440, 240};
};

struct FrameResult {
  std::vector<std::pair<std::string, cv::Mat>> images;  ///< output file name, image or float map
  nlohmann::json path_riemannian, path_euclidean;        ///< pathJson of both plans
  nlohmann::json report;  ///< comparison, free space, per-stage seconds (without writing)
};

using Clock = std::chrono::steady_clock;
/// Wall time since t [s], for the report's per-stage timings.
inline double secondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// Throws catageo::Error (PlanningError when there is no path).
FrameResult processFrame(const UnifiedCamera& camera, const cv::Mat& image, const FrameSettings& settings);

}  // namespace catageo::cli
