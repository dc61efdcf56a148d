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
#include <opencv2/imgproc.hpp>

#include <future>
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

TEST(Threads, AFrameReadOnAnotherThreadIsNotWrittenOverByTheNext) {
  // A camera loop that hands each frame's free space to another thread:
  // the extractor keeps its buffers, but writes a handed-out map again
  // only once every copy of it is gone, whichever thread drops it last.
  const std::string base = kScenes + "obstacles_indoor_parabolic";
  const UnifiedCamera cam = readCalibration(base + ".yaml");
  cv::Mat frames[2];
  frames[0] = cv::imread(base + ".png");
  cv::flip(frames[0], frames[1], 1);
  // Where the free pixels are, summed (the flip keeps their count).
  auto signature = [](const cv::Mat& mask) { return cv::moments(mask, true).m10; };
  double expected[2];
  for (int k = 0; k < 2; ++k) expected[k] = signature(extractFreeSpace(frames[k], cam).mask);
  ASSERT_NE(expected[0], expected[1]);
  FreeSpaceExtractor extractor(cam);
  for (int i = 0; i < 4; ++i) {
    FreeSpace handed = extractor.extract(frames[i % 2]);
    double seen = -1.0;
    std::promise<void> next_done;
    std::thread reader([fs = handed, done = next_done.get_future(), &seen, &signature]() mutable {
      done.wait();  // read once the next frame has been extracted
      seen = signature(fs.mask);
      fs = FreeSpace();  // the last copy let go on this thread
    });
    handed = FreeSpace();
    const FreeSpace next = extractor.extract(frames[(i + 1) % 2]);
    next_done.set_value();
    reader.join();
    EXPECT_EQ(seen, expected[i % 2]) << i;
    EXPECT_EQ(signature(next.mask), expected[(i + 1) % 2]) << i;
  }
}
