// SPDX-License-Identifier: GPL-3.0-or-later
#include "pipeline.hpp"

#include <catageo/error.hpp>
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

PathMetric pathMetricOf(const std::string& name, const UnifiedCamera& camera) {
  if (name == "sphere") return PathMetric::Sphere;
  if (name == "floor") return PathMetric::Floor;
  if (name == "euclidean") return PathMetric::Euclidean;
  return camera.parameters().floor_height > 0.0 ? PathMetric::Floor : PathMetric::Sphere;
}

nlohmann::json freeSpaceJson(const FreeSpace& fs) {
  return {{"free_pixels", cv::countNonZero(fs.mask)},
          {"outlines", fs.outlines.size()},
          {"holes", fs.holes.size()},
          {"threshold", fs.threshold},
          {"threshold_method", toString(fs.threshold_method)},
          {"confidence", fs.confidence},
          {"warnings", fs.warnings}};
}

PlannedPath planBetween(const PathPlanner& planner, const PlanPoint& start, const PlanPoint& goal,
                        cv::OutputArray potential) {
  try {
    return planner.plan(start.pixel, goal.pixel, potential);
  } catch (const PlanningError& e) {
    using R = PlanningError::Reason;
    const std::string what = e.what();
    const bool about_start = e.reason() == R::StartNotFree || (e.reason() == R::BeyondHorizon && what.rfind("start", 0) == 0);
    const bool about_goal = e.reason() == R::GoalNotFree || (e.reason() == R::BeyondHorizon && what.rfind("goal", 0) == 0);
    const PlanPoint* p = about_start ? &start : about_goal ? &goal : nullptr;
    if (p && !p->given.empty()) throw PlanningError(e.reason(), p->given + ": " + what);
    throw;
  }
}

std::string pathCsv(const PlannedPath& p) {
  auto num = [](double v) {
    if (!std::isfinite(v)) return std::string("nan");
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return std::string(buf);
  };
  std::string out = "s_m,x,y,yaw,clearance_m,velocity_mps\n";
  for (size_t i = 0; i < p.path_m.size(); ++i)
    out += num(p.s_m[i]) + "," + num(p.poses[i][0]) + "," + num(p.poses[i][1]) + "," + num(p.poses[i][2]) + "," +
           num(p.clearance_along_m[i]) + "," + num(p.velocity_mps[i]) + "\n";
  return out;
}

nlohmann::json pathJson(const PlannedPath& p, const UnifiedCamera& camera) {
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
  j["saturation_m"] = finite(p.saturation_m);
  if (!p.path_m.empty() || camera.parameters().floor_height > 0.0) {
    j["frame"] = {{"name", "robot"},
                  {"definition", "origin on the floor below the viewpoint, x forward (toward the top of the image, "
                                 "turned by forward_angle), y to the robot's left, z up; metres; yaw counter-clockwise "
                                 "from x, radians"},
                  {"forward_angle_deg", camera.parameters().forward_angle}};
    nlohmann::json xy = nlohmann::json::array(), poses = nlohmann::json::array();
    for (const auto& q : p.path_m) xy.push_back({q[0], q[1]});
    for (const auto& q : p.poses) poses.push_back({q[0], q[1], q[2]});
    j["path_m"] = xy;
    j["poses"] = poses;
    j["s_m"] = p.s_m;
    nlohmann::json c = nlohmann::json::array();
    for (double v : p.clearance_along_m) c.push_back(finite(v));
    j["clearance_along_m"] = c;
    j["velocity_mps"] = p.velocity_mps;
  }
  j["seconds"] = p.seconds;
  return j;
}

nlohmann::json pathSummaryJson(const nlohmann::json& path_json) {
  nlohmann::json s = path_json;
  for (const char* key : {"path", "path_floor_m", "velocity_profile", "path_m", "poses", "s_m", "clearance_along_m",
                          "velocity_mps"})
    s.erase(key);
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
