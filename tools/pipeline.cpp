// SPDX-License-Identifier: GPL-3.0-or-later
#include "pipeline.hpp"

#include <catageo/error.hpp>
#include <catageo/freespace.hpp>
#include <catageo/io.hpp>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>

#include <fcntl.h>
#include <unistd.h>

namespace catageo::cli {

const cv::Scalar kRiemannianColour(40, 40, 230), kEuclideanColour(230, 120, 30);

namespace {

nlohmann::json finite(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::vector<cv::Point> polyline(const std::vector<cv::Point2d>& p) {
  std::vector<cv::Point> out;
  for (const auto& q : p) out.emplace_back(cvRound(q.x * 16), cvRound(q.y * 16));  // 4 fractional bits
  return out;
}

}  // namespace

QuietStderr::QuietStderr() {
  std::fflush(stderr);
  saved_ = ::dup(2);
  const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
  if (saved_ >= 0 && null >= 0) ::dup2(null, 2);
  if (null >= 0) ::close(null);
}

QuietStderr::~QuietStderr() {
  std::fflush(stderr);
  if (saved_ >= 0) {
    ::dup2(saved_, 2);
    ::close(saved_);
  }
}

cv::Mat readImageQuietly(const std::string& path, int flags) {
  const QuietStderr quiet;
  return readImage(path, flags);
}

void checkImageSize(const cv::Mat& m, const std::string& path, const UnifiedCamera& camera) {
  if (m.size() != camera.imageSize())
    throw DataError(path, "", "the image is " + std::to_string(m.cols) + "x" + std::to_string(m.rows) +
                                  " but the calibration is " + std::to_string(camera.imageSize().width) + "x" +
                                  std::to_string(camera.imageSize().height));
}

cv::Mat readCameraImage(const std::string& path, const UnifiedCamera& camera) {
  const QuietStderr quiet;
  return readImage(path, cv::IMREAD_COLOR, camera.imageSize());
}

cv::Mat readCameraMask(const std::string& path, const UnifiedCamera& camera) {
  const QuietStderr quiet;
  return readMask(path, camera.imageSize());
}

cv::Mat readFreeSpaceMask(const std::string& image, const std::string& mask, const UnifiedCamera& camera,
                          const CalibrationArgs& calib, const Common& common, const std::string& sub) {
  if (!mask.empty()) {
    const cv::Mat free = readCameraMask(mask, camera);
    verbose(common, sub, "read " + mask + ": " + std::to_string(cv::countNonZero(free)) + " free pixels");
    return free;
  }
  checkPixelGridFits(camera, calib.path);
  const FreeSpace fs = extractFreeSpace(readCameraImage(image, camera), camera);
  verbose(common, sub, "free space of " + image + ": " + std::to_string(cv::countNonZero(fs.mask)) +
                           " pixels, threshold " + std::to_string(fs.threshold) + ", " + std::to_string(fs.seconds) +
                           " s");
  return fs.mask;
}

PathMetric pathMetricOf(const std::string& name, const UnifiedCamera& camera) {
  if (name == "sphere") return PathMetric::Sphere;
  if (name == "floor") return PathMetric::Floor;
  if (name == "euclidean") return PathMetric::Euclidean;
  return camera.parameters().floor_height > 0.0 ? PathMetric::Floor : PathMetric::Sphere;
}

nlohmann::json pathJson(const PlannedPath& p) {
  nlohmann::json j;
  j["metric"] = toString(p.metric);
  j["start"] = {p.start.x, p.start.y};
  j["goal"] = {p.goal.x, p.goal.y};
  nlohmann::json px = nlohmann::json::array(), fl = nlohmann::json::array();
  for (const auto& q : p.pixels) px.push_back({q.x, q.y});
  for (const auto& X : p.floor) fl.push_back(std::isfinite(X[0]) ? nlohmann::json({X[0], X[1]}) : nlohmann::json(nullptr));
  j["path"] = px;
  if (!p.floor.empty()) j["path_floor_m"] = fl;
  j["length_px"] = p.length_px;
  j["length_rad"] = p.length_rad;
  j["length_m"] = finite(p.length_m);
  const char* unit = p.metric == PathMetric::Sphere ? "rad" : p.metric == PathMetric::Floor ? "m" : "px";
  j["clearance"] = {{"unit", unit}, {"min", finite(p.min_clearance)}, {"mean", finite(p.mean_clearance)}};
  j["clearance_m"] = {{"min", finite(p.min_clearance_m)}, {"mean", finite(p.mean_clearance_m)}};
  nlohmann::json profile = nlohmann::json::array();
  for (size_t i = 0; i < p.pixels.size(); ++i) {
    nlohmann::json e = {{"s", p.arc_length[i]}, {"speed", p.speed[i]}, {"clearance", finite(p.clearance[i])}};
    if (!p.clearance_m.empty()) e["clearance_m"] = finite(p.clearance_m[i]);
    profile.push_back(e);
  }
  j["velocity_profile"] = profile;
  j["saturation"] = p.saturation;
  j["seconds"] = p.seconds;
  return j;
}

nlohmann::json pathSummaryJson(const nlohmann::json& path_json) {
  nlohmann::json s = path_json;
  for (const char* key : {"path", "path_floor_m", "velocity_profile"}) s.erase(key);
  return s;
}

cv::Mat drawPaths(const cv::Mat& image, const std::vector<std::vector<cv::Point2d>>& paths,
                  const std::vector<cv::Scalar>& colours) {
  cv::Mat out;
  if (image.channels() == 1) cv::cvtColor(image, out, cv::COLOR_GRAY2BGR);
  else out = image.clone();
  for (size_t i = 0; i < paths.size(); ++i) {
    if (paths[i].size() < 2) continue;
    cv::polylines(out, polyline(paths[i]), false, colours[i % colours.size()], 2, cv::LINE_AA, 4);
    const auto& b = paths[i].back();
    cv::circle(out, cv::Point(cvRound(b.x * 16), cvRound(b.y * 16)), 5 * 16, colours[i % colours.size()], 2, cv::LINE_AA, 4);
  }
  return out;
}

cv::Mat colourMap(const cv::Mat& map, const std::vector<std::vector<cv::Point2d>>& paths,
                  const std::vector<cv::Scalar>& colours) {
  const cv::Mat valid = map == map;  // not NaN
  double lo = 0, hi = 1;
  cv::minMaxIdx(map, &lo, &hi, nullptr, nullptr, valid);
  cv::Mat grey;
  map.convertTo(grey, CV_8U, hi > lo ? 255.0 / (hi - lo) : 1.0, hi > lo ? -lo * 255.0 / (hi - lo) : 0.0);
  cv::Mat out;
  cv::applyColorMap(grey, out, cv::COLORMAP_VIRIDIS);
  out.setTo(cv::Scalar(0, 0, 0), ~valid);
  return drawPaths(out, paths, colours);
}

}  // namespace catageo::cli
