// SPDX-License-Identifier: GPL-3.0-or-later
//
// The library on several threads at once: solvers on different data, and
// one PathPlanner shared by several threads, give the serial results. Run it
// under ThreadSanitizer to check for races (-fsanitize=thread).
#include <catageo/calibration.hpp>
#include <catageo/eikonal.hpp>
#include <catageo/freespace.hpp>
#include <catageo/planning.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <thread>

using namespace catageo;

namespace {
const std::string kScenes = std::string(CATAGEO_SAMPLE_DATA) + "/scenes/";
}

TEST(Threads, SolversOnDifferentDataMatchTheSerialResults) {
  const UnifiedCamera cam = readCalibration(std::string(CATAGEO_SAMPLE_DATA) + "/calib/parabolic_800x600.yaml");
  const std::vector<cv::Point2d> sources = {{500, 300}, {300, 250}, {420, 450}, {380, 120}};
  auto solve = [&](const cv::Point2d& s) {
    cv::Mat domain = cam.domainMask()(cv::Rect(150, 50, 500, 500)).clone();
    cv::Mat full(cam.imageSize(), CV_8U, cv::Scalar(0));
    domain.copyTo(full(cv::Rect(150, 50, 500, 500)));
    const TriangleMesh mesh = gridMesh(cam.imageSize(), full);
    FastMarching fm(mesh, MetricField::sphere(cam));
    fm.addSourcePoint(s);
    fm.solve();
    return fm.distances();
  };
  std::vector<std::vector<double>> serial, parallel(sources.size());
  for (const auto& s : sources) serial.push_back(solve(s));
  std::vector<std::thread> threads;
  for (size_t i = 0; i < sources.size(); ++i) threads.emplace_back([&, i] { parallel[i] = solve(sources[i]); });
  for (auto& t : threads) t.join();
  for (size_t i = 0; i < sources.size(); ++i) EXPECT_EQ(parallel[i], serial[i]) << i;
}

TEST(Threads, FreeSpaceAndPlanningInParallel) {
  const std::string name = "obstacles_indoor_parabolic";
  const UnifiedCamera cam = readCalibration(kScenes + name + ".yaml");
  const cv::Mat image = cv::imread(kScenes + name + ".png");
  const cv::Mat serial_mask = extractFreeSpace(image, cam).mask;
  const PathPlanner planner(serial_mask, cam);
  const std::vector<std::pair<cv::Point2d, cv::Point2d>> jobs = {
      {{558.8, 190.9}, {213.0, 276.2}}, {{213.0, 276.2}, {558.8, 190.9}}, {{500, 420}, {300, 200}}};
  std::vector<PlannedPath> serial;
  for (const auto& [s, g] : jobs) serial.push_back(planner.plan(s, g));
  std::vector<PlannedPath> parallel(jobs.size());
  std::vector<cv::Mat> masks(2);
  std::vector<std::thread> threads;
  for (size_t i = 0; i < jobs.size(); ++i)
    threads.emplace_back([&, i] { parallel[i] = planner.plan(jobs[i].first, jobs[i].second); });
  for (size_t i = 0; i < masks.size(); ++i) threads.emplace_back([&, i] { masks[i] = extractFreeSpace(image, cam).mask; });
  for (auto& t : threads) t.join();
  for (size_t i = 0; i < jobs.size(); ++i) EXPECT_EQ(parallel[i].pixels, serial[i].pixels) << i;
  for (const cv::Mat& m : masks) EXPECT_EQ(cv::countNonZero(m != serial_mask), 0);
}
