// SPDX-License-Identifier: GPL-3.0-or-later
#include "pipeline.hpp"

#include <catageo/error.hpp>
#include <catageo/freespace.hpp>
#include <catageo/io.hpp>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <cstdio>

#include <fcntl.h>
#include <unistd.h>

namespace catageo::cli {

const cv::Scalar kRiemannianColour(40, 40, 230), kEuclideanColour(230, 120, 30);

namespace {

nlohmann::json finite(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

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

nlohmann::json pathJson(const PlannedPath& p, const UnifiedCamera& camera, bool points) {
  nlohmann::json j;
  j["metric"] = toString(p.metric);
  j["start"] = {p.start.x, p.start.y};
  j["goal"] = {p.goal.x, p.goal.y};
  if (points) {
    nlohmann::json px = nlohmann::json::array(), fl = nlohmann::json::array();
    for (const auto& q : p.pixels) px.push_back({q.x, q.y});
    for (const auto& X : p.floor) fl.push_back(std::isfinite(X[0]) ? nlohmann::json({X[0], X[1]}) : nlohmann::json(nullptr));
    j["path"] = px;
    if (!p.floor.empty()) j["path_floor_m"] = fl;
  }
  j["length_px"] = p.length_px;
  j["length_rad"] = p.length_rad;
  j["length_m"] = finite(p.length_m);
  const char* unit = metricUnit(p.metric);
  j["clearance"] = {{"unit", unit}, {"min", finite(p.min_clearance)}, {"mean", finite(p.mean_clearance)}};
  j["clearance_m"] = {{"min", finite(p.min_clearance_m)}, {"mean", finite(p.mean_clearance_m)}};
  if (points) {
    nlohmann::json profile = nlohmann::json::array();
    for (size_t i = 0; i < p.pixels.size(); ++i) {
      nlohmann::json e = {{"s", p.arc_length[i]}, {"speed", p.speed[i]}, {"clearance", finite(p.clearance[i])}};
      if (!p.clearance_m.empty()) e["clearance_m"] = finite(p.clearance_m[i]);
      profile.push_back(e);
    }
    j["velocity_profile"] = profile;
  }
  j["saturation"] = p.saturation;
  j["saturation_m"] = finite(p.saturation_m);
  const bool robot_frame = !p.path_m.empty() || camera.parameters().floor_height > 0.0;
  if (robot_frame) {
    j["frame"] = {{"name", "robot"},
                  {"definition", "origin on the floor below the viewpoint, x forward (toward the top of the image, "
                                 "turned by forward_angle), y to the robot's left, z up; metres; yaw counter-clockwise "
                                 "from x, radians"},
                  {"forward_angle_deg", camera.parameters().forward_angle}};
  }
  if (points && robot_frame) {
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

namespace {

using Pieces = std::vector<std::vector<cv::Point2d>>;

cv::Point fixed(const cv::Point2d& q) { return {cvRound(q.x * 16), cvRound(q.y * 16)}; }  // 4 fractional bits

// The size of a picture's decorations: 1 up to 400 px, growing with it.
double unitOf(const cv::Mat& m) { return std::max(1.0, std::min(m.cols, m.rows) / 400.0); }

cv::Mat toColour(const cv::Mat& image) {
  cv::Mat out;
  if (image.channels() == 1) cv::cvtColor(image, out, cv::COLOR_GRAY2BGR);
  else out = image.clone();
  return out;
}

const char* labelOf(const cv::Scalar& colour) {
  if (colour == kRiemannianColour) return "Riemannian";
  if (colour == kEuclideanColour) return "Euclidean";
  return nullptr;
}

void startMarker(cv::Mat& out, const cv::Point2d& p, double u) {
  const int r = cvRound(5 * u);
  cv::circle(out, fixed(p), (r + 2) * 16, cv::Scalar(0, 0, 0), cv::FILLED, cv::LINE_AA, 4);
  cv::circle(out, fixed(p), r * 16, kStartColour, cv::FILLED, cv::LINE_AA, 4);
}

void goalMarker(cv::Mat& out, const cv::Point2d& p, double u) {
  const int r = cvRound(5 * u);
  const cv::Point c(cvRound(p.x), cvRound(p.y));
  cv::rectangle(out, c - cv::Point(r + 2, r + 2), c + cv::Point(r + 2, r + 2), cv::Scalar(0, 0, 0), cv::FILLED);
  cv::rectangle(out, c - cv::Point(r, r), c + cv::Point(r, r), kGoalColour, cv::FILLED);
}

const int kFont = cv::FONT_HERSHEY_SIMPLEX;

// A box of text lines, each with a symbol drawn left of it, on a white
// background in the top-left corner.
void legend(cv::Mat& out, const std::vector<std::pair<std::string, std::function<void(cv::Mat&, cv::Point2d)>>>& rows,
            double u) {
  if (rows.empty()) return;
  const double scale = 0.45 * u;
  const int thick = std::max(1, cvRound(u)), line = cvRound(18 * u), pad = cvRound(5 * u), symbol = cvRound(24 * u);
  int width = 0;
  for (const auto& r : rows) {
    int base = 0;
    width = std::max(width, cv::getTextSize(r.first, kFont, scale, thick, &base).width);
  }
  const cv::Rect box(pad, pad, 3 * pad + symbol + width, 2 * pad + line * static_cast<int>(rows.size()));
  cv::Mat roi = out(box & cv::Rect(0, 0, out.cols, out.rows));
  roi = 0.25 * roi + 0.75 * cv::Scalar(255, 255, 255);
  cv::rectangle(out, box, cv::Scalar(80, 80, 80), 1);
  for (size_t i = 0; i < rows.size(); ++i) {
    const int y = box.y + pad + line * static_cast<int>(i) + line / 2;
    rows[i].second(out, cv::Point2d(box.x + 2 * pad + symbol / 2.0, y));
    cv::putText(out, rows[i].first, cv::Point(box.x + 2 * pad + symbol + pad / 2, y + cvRound(5 * u)), kFont, scale,
                cv::Scalar(0, 0, 0), thick, cv::LINE_AA);
  }
}

cv::Mat draw(const cv::Mat& image, const std::vector<Pieces>& paths, const std::vector<cv::Scalar>& colours) {
  cv::Mat out = toColour(image);
  const double u = unitOf(out);
  const int thick = std::max(2, cvRound(2 * u));
  std::vector<cv::Point2d> starts, goals;
  std::vector<std::pair<std::string, std::function<void(cv::Mat&, cv::Point2d)>>> rows;
  for (size_t i = 0; i < paths.size(); ++i) {
    const cv::Scalar colour = colours[i % colours.size()];
    bool drawn = false;
    for (const auto& piece : paths[i]) {
      if (piece.size() < 2) continue;
      std::vector<cv::Point> pts;
      for (const auto& q : piece) pts.push_back(fixed(q));
      cv::polylines(out, pts, false, colour, thick, cv::LINE_AA, 4);
      drawn = true;
    }
    if (!drawn) continue;
    const auto first = std::find_if(paths[i].begin(), paths[i].end(), [](const auto& p) { return !p.empty(); });
    const auto last = std::find_if(paths[i].rbegin(), paths[i].rend(), [](const auto& p) { return !p.empty(); });
    starts.push_back(first->front());
    goals.push_back(last->back());
    const char* label = labelOf(colour);
    if (label && std::none_of(rows.begin(), rows.end(), [&](const auto& r) { return r.first == label; }))
      rows.emplace_back(label, [colour, thick, u](cv::Mat& m, cv::Point2d c) {
        cv::line(m, fixed(c - cv::Point2d(10 * u, 0)), fixed(c + cv::Point2d(10 * u, 0)), colour, thick + 1, cv::LINE_8, 4);
      });
  }
  for (const auto& p : starts) startMarker(out, p, u);
  for (const auto& p : goals) goalMarker(out, p, u);
  if (starts.empty()) return out;
  rows.emplace_back("start", [u](cv::Mat& m, cv::Point2d c) { startMarker(m, c, u); });
  rows.emplace_back("goal", [u](cv::Mat& m, cv::Point2d c) { goalMarker(m, c, u); });
  legend(out, rows, u);
  return out;
}

// "0.25", "12.3", "1.2e+03": three significant digits.
std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", v);
  return text;
}

}  // namespace

const cv::Scalar kStartColour(60, 200, 60), kGoalColour(220, 40, 220);

const char* metricUnit(PathMetric metric) {
  return metric == PathMetric::Sphere ? "rad" : metric == PathMetric::Floor ? "m" : "px";
}

std::string clearanceLabel(PathMetric metric) { return std::string("clearance F1 [") + metricUnit(metric) + "]"; }

std::string potentialLabel(PathMetric metric) {
  return std::string("weighted distance F2 [") + metricUnit(metric) + "]";
}

cv::Mat drawPaths(const cv::Mat& image, const std::vector<std::vector<cv::Point2d>>& paths,
                  const std::vector<cv::Scalar>& colours) {
  std::vector<Pieces> pieces;
  for (const auto& p : paths) pieces.push_back({p});
  return draw(image, pieces, colours);
}

cv::Mat drawPaths(const cv::Mat& image, const std::vector<Pieces>& paths, const std::vector<cv::Scalar>& colours) {
  return draw(image, paths, colours);
}

cv::Mat colourMap(const cv::Mat& map, const std::vector<std::vector<cv::Point2d>>& paths,
                  const std::vector<cv::Scalar>& colours, const std::string& label) {
  const cv::Mat valid = map == map;  // not NaN
  double lo = 0, hi = 1;
  cv::minMaxIdx(map, &lo, &hi, nullptr, nullptr, valid);
  if (!(hi > lo)) hi = lo + 1;  // a constant map: its one colour at the bar's bottom
  cv::Mat grey;
  map.convertTo(grey, CV_8U, 255.0 / (hi - lo), -lo * 255.0 / (hi - lo));
  cv::Mat coloured;
  cv::applyColorMap(grey, coloured, cv::COLORMAP_VIRIDIS);
  coloured.setTo(cv::Scalar(0, 0, 0), ~valid);
  const cv::Mat drawn = drawPaths(coloured, paths, colours);

  // The bar: a strip on the right, the top value at the top, the label
  // written upwards beside it.
  const double u = unitOf(drawn);
  const double scale = 0.45 * u;
  const int thick = std::max(1, cvRound(u)), pad = cvRound(8 * u), bar = cvRound(16 * u);
  int base = 0;
  const cv::Size top = cv::getTextSize(number(hi), kFont, scale, thick, &base),
                 bottom = cv::getTextSize(number(lo), kFont, scale, thick, &base),
                 name = cv::getTextSize(label, kFont, scale, thick, &base);
  const int width = pad + bar + pad / 2 + std::max(top.width, bottom.width) + pad + name.height + 2 * pad;
  cv::Mat out(drawn.rows, drawn.cols + width, CV_8UC3, cv::Scalar(255, 255, 255));
  drawn.copyTo(out(cv::Rect(0, 0, drawn.cols, drawn.rows)));
  const int y0 = 2 * pad, y1 = drawn.rows - 2 * pad, x0 = drawn.cols + pad;
  if (y1 > y0) {
    cv::Mat ramp(y1 - y0, 1, CV_8U);
    for (int y = 0; y < ramp.rows; ++y)
      ramp.at<uchar>(y) = cv::saturate_cast<uchar>(255.0 * (ramp.rows - 1 - y) / std::max(1, ramp.rows - 1));
    cv::Mat rgb;
    cv::applyColorMap(ramp, rgb, cv::COLORMAP_VIRIDIS);
    cv::resize(rgb, out(cv::Rect(x0, y0, bar, ramp.rows)), cv::Size(bar, ramp.rows), 0, 0, cv::INTER_NEAREST);
    cv::rectangle(out, cv::Rect(x0 - 1, y0 - 1, bar + 2, ramp.rows + 2), cv::Scalar(0, 0, 0), 1);
    const int tx = x0 + bar + pad / 2;
    cv::putText(out, number(hi), cv::Point(tx, y0 + top.height), kFont, scale, cv::Scalar(0, 0, 0), thick, cv::LINE_AA);
    cv::putText(out, number(lo), cv::Point(tx, y1), kFont, scale, cv::Scalar(0, 0, 0), thick, cv::LINE_AA);
    // The label, rotated a quarter turn, centred on the bar.
    cv::Mat text(name.height + 2 * base, name.width + 2, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::putText(text, label, cv::Point(1, name.height), kFont, scale, cv::Scalar(0, 0, 0), thick, cv::LINE_AA);
    cv::rotate(text, text, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int lx = tx + std::max(top.width, bottom.width) + pad, ly = std::max(0, (drawn.rows - text.rows) / 2);
    const cv::Rect at = cv::Rect(lx, ly, text.cols, text.rows) & cv::Rect(0, 0, out.cols, out.rows);
    text(cv::Rect(0, 0, at.width, at.height)).copyTo(out(at));
  }
  return out;
}

cv::Mat withScaleBar(const cv::Mat& picture, double px_per_m) {
  cv::Mat out = toColour(picture);
  const double u = unitOf(out);
  // The longest of 1, 2, 5 x 10^k metres within a fifth of the width.
  const double target = out.cols / 5.0 / px_per_m;
  double metres = std::pow(10.0, std::floor(std::log10(target)));
  for (const double m : {5.0, 2.0, 1.0})
    if (m * metres <= target) {
      metres *= m;
      break;
    }
  const int length = cvRound(metres * px_per_m), pad = cvRound(8 * u), thick = std::max(2, cvRound(3 * u));
  const std::string label = number(metres) + " m";
  const double scale = 0.45 * u;
  int base = 0;
  const cv::Size text = cv::getTextSize(label, kFont, scale, std::max(1, cvRound(u)), &base);
  const cv::Rect box(pad, out.rows - pad - (3 * pad + text.height + thick), std::max(length, text.width) + 2 * pad,
                     3 * pad + text.height + thick);
  cv::Mat roi = out(box & cv::Rect(0, 0, out.cols, out.rows));
  roi = 0.25 * roi + 0.75 * cv::Scalar(255, 255, 255);
  const int y = box.y + box.height - pad - thick / 2;
  cv::rectangle(out, cv::Point(box.x + pad, y - thick / 2), cv::Point(box.x + pad + length - 1, y + thick / 2),
                cv::Scalar(0, 0, 0), cv::FILLED);
  for (const int x : {box.x + pad, box.x + pad + length - 1})
    cv::line(out, cv::Point(x, y - pad), cv::Point(x, y + thick / 2), cv::Scalar(0, 0, 0), std::max(1, cvRound(u)));
  cv::putText(out, label, cv::Point(box.x + pad, box.y + pad + text.height), kFont, scale, cv::Scalar(0, 0, 0),
              std::max(1, cvRound(u)), cv::LINE_AA);
  return out;
}

}  // namespace catageo::cli
