// SPDX-License-Identifier: GPL-3.0-or-later
//
// The whole method on one colour image, as `catageo run` does it, without
// writing anything: free space, Riemannian and Euclidean Fast Marching
// Square, then only the outputs asked for (maps, pictures, views), the
// paths' JSON and the report. The command writes the result; the fuzzer of
// the image path checks it.
#pragma once

#include <catageo/camera.hpp>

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
  kPaths = 1u << 1,     ///< path_riemannian.json, path_euclidean.json
  kMaps = 1u << 2,      ///< mask.png and the float TIFFs (colour distance, F1, F2)
  kPictures = 1u << 3,  ///< colour PNGs of the maps with the paths, paths.png
  kViews = 1u << 4,     ///< birdseye.png, birdseye_clearance.png, panorama.png
};
constexpr unsigned kAllOutputs = kReport | kPaths | kMaps | kPictures | kViews;

/// "report,paths,..." to Output bits; throws InvalidArgument naming an
/// unknown word.
unsigned parseOutputs(const std::string& list);
/// The names of the bits set, in the order of the help ("report", ...).
std::vector<std::string> outputNames(unsigned outputs);

struct FrameSettings {
  cv::Point2d start, goal;              ///< pixels
  std::string metric = "riemannian";    ///< the Riemannian planner's: riemannian, sphere or floor
  double birdseye_scale = 100.0;        ///< bird's-eye pixels per metre
  cv::Size birdseye_size{800, 800};
  cv::Size panorama_size{1440, 240};
  unsigned outputs = kAllOutputs;       ///< Output bits: what to make besides the plans
};

struct FrameResult {
  std::vector<std::pair<std::string, cv::Mat>> images;  ///< output file name, image or float map (those asked for)
  nlohmann::json path_riemannian, path_euclidean;        ///< pathJson of both plans
  nlohmann::json report;  ///< comparison, free space, per-stage seconds (without writing)
};

/// The files of one frame that `catageo run` writes with these settings for
/// this camera (images, paths' JSON, report.json): for checking them before
/// the work.
std::vector<std::string> frameOutputFiles(const FrameSettings& settings, const UnifiedCamera& camera);

using Clock = std::chrono::steady_clock;
/// Wall time since t [s], for the report's per-stage timings.
inline double secondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// Throws catageo::Error (PlanningError when there is no path).
FrameResult processFrame(const UnifiedCamera& camera, const cv::Mat& image, const FrameSettings& settings);

}  // namespace catageo::cli
