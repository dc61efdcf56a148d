// SPDX-License-Identifier: GPL-3.0-or-later
//
// The catageo binary end to end: its outputs against exact values, its exit
// codes and messages, and that failures leave no file behind.
#include <catageo/calibration.hpp>
#include <catageo/io.hpp>
#include <catageo/metric.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace catageo;

#include "cli_fixture.hpp"


TEST_F(Cli, VersionAndHelp) {
  const Outcome v = run("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_NE(v.out.find("catageo 0."), std::string::npos);
  const Outcome h = run("distance --help");
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.out.find("--metric"), std::string::npos);
  EXPECT_EQ(run("no-such-command").code, 64);
  EXPECT_EQ(run("").code, 64);
}

TEST_F(Cli, SphereDistanceFromAPointIsTheGreatCircleAngle) {
  const Outcome r = run("distance --calib " + kHyperbolic + " --source 500,300 -o " + path("d.tiff") + " --json -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("\"stop_reason\": \"exhausted\""), std::string::npos) << r.out;
  const cv::Mat D = cv::imread(path("d.tiff"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(D.type(), CV_32F);
  ASSERT_EQ(D.size(), cv::Size(800, 600));
  const UnifiedCamera cam = readCalibration(kHyperbolic);
  for (const cv::Point p : {cv::Point(600, 350), cv::Point(450, 150), cv::Point(520, 480)}) {
    const double exact = sphereAngle(cam, {500, 300}, p);
    EXPECT_NEAR(D.at<float>(p), exact, 0.02 * exact) << p;
  }
  EXPECT_TRUE(std::isnan(D.at<float>(300, 400)));  // the blind spot
  EXPECT_TRUE(std::isnan(D.at<float>(5, 5)));      // beyond the rim
  EXPECT_TRUE(r.err.empty()) << "-q prints nothing: " << r.err;
}

TEST_F(Cli, FloorDistanceIsInMetres) {
  const Outcome r = run("distance --calib " + kHyperbolic + " --metric floor --mesh cdt --max-edge 3 --source 500,300 -o " +
                    path("f.tiff") + " -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const cv::Mat D = cv::imread(path("f.tiff"), cv::IMREAD_UNCHANGED);
  const UnifiedCamera cam = readCalibration(kHyperbolic);
  const FloorPlane floor = FloorPlane::of(cam);
  const double exact = floorDistance(cam, floor, {500, 300}, {560, 340});
  EXPECT_NEAR(D.at<float>(340, 560), exact, 0.03 * exact);
}

TEST_F(Cli, MaskGivesTheDistanceTransformInsideTheFreeSpace) {
  // A free disc of radius 60 px: the Euclidean distance to its boundary.
  cv::Mat mask(600, 800, CV_8U, cv::Scalar(0));
  cv::circle(mask, {550, 300}, 60, cv::Scalar(255), -1);
  ASSERT_TRUE(cv::imwrite(path("mask.png"), mask));
  const Outcome r = run("distance --calib " + kHyperbolic + " --metric euclidean --mask " + path("mask.png") + " -o " +
                    path("dt.tiff") + " -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const cv::Mat D = cv::imread(path("dt.tiff"), cv::IMREAD_UNCHANGED);
  EXPECT_NEAR(D.at<float>(300, 550), 60.0, 1.5);
  EXPECT_NEAR(D.at<float>(300, 580), 30.0, 1.5);
  EXPECT_TRUE(std::isnan(D.at<float>(300, 700)));
}

TEST_F(Cli, ErrorsHaveTheirCodesAndLeaveNoFile) {
  const std::string out = path("never.tiff");
  Outcome r = run("distance --calib " + kHyperbolic + " --source 10,10 -o " + out);
  EXPECT_EQ(r.code, 64);
  EXPECT_NE(r.err.find("--source 10,10"), std::string::npos) << r.err;
  r = run("distance --calib " + kHyperbolic + " -o " + out);
  EXPECT_EQ(r.code, 64);
  r = run("distance --calib " + path("missing.yaml") + " --source 500,300 -o " + out);
  EXPECT_EQ(r.code, 66);
  EXPECT_NE(r.err.find("missing.yaml"), std::string::npos);
  std::ofstream(path("text.png")) << "not a png";
  r = run("distance --calib " + kHyperbolic + " --mask " + path("text.png") + " -o " + out);
  EXPECT_EQ(r.code, 65);
  EXPECT_NE(r.err.find("text.png"), std::string::npos) << r.err;
  cv::imwrite(path("small.png"), cv::Mat(10, 10, CV_8U, cv::Scalar(255)));
  r = run("distance --calib " + kHyperbolic + " --mask " + path("small.png") + " -o " + out);
  EXPECT_EQ(r.code, 65);
  EXPECT_NE(r.err.find("10x10"), std::string::npos) << r.err;  // "the image is 10x10 but the calibration is 800x600"
  r = run("distance --calib " + kHyperbolic + " --source 500,300 -o " + path("no/such/dir/d.tiff"));
  EXPECT_EQ(r.code, 73);
  EXPECT_FALSE(fs::exists(out));
  // Nothing but the test's own files in the folder: no temporary left over.
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
}

TEST_F(Cli, ExistingOutputIsKeptWithoutOverwrite) {
  const std::string out = path("d.tiff");
  writeFileAtomically(out, "precious");
  Outcome r = run("distance --calib " + kHyperbolic + " --source 500,300 -o " + out);
  EXPECT_EQ(r.code, 73);
  EXPECT_NE(r.err.find("--overwrite"), std::string::npos) << r.err;
  EXPECT_EQ(readFile(out), "precious");
  r = run("distance --calib " + kHyperbolic + " --source 500,300 -o " + out + " --overwrite -q");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(readFile(out), "precious");
}

namespace {
const std::string kScene = kSamples + "/scenes/obstacles_indoor_parabolic";
const std::string kSceneArgs = kScene + ".png --calib " + kScene + ".yaml";
const std::string kStartGoal = " --start 558.8,190.9 --goal 213.0,276.2";
}  // namespace

TEST_F(Cli, FreeSpaceMatchesTheLabel) {
  const Outcome r = run("freespace " + kSceneArgs + " -o " + path("free.png") + " --distance " + path("dc.tiff") + " -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const cv::Mat mask = cv::imread(path("free.png"), cv::IMREAD_UNCHANGED);
  const cv::Mat label = cv::imread(kScene + "_label.png", cv::IMREAD_GRAYSCALE);
  ASSERT_EQ(mask.type(), CV_8U);
  const cv::Mat inter = (mask > 127) & (label > 127), uni = (mask > 127) | (label > 127);
  EXPECT_GE(double(cv::countNonZero(inter)) / cv::countNonZero(uni), 0.95);
  EXPECT_EQ(cv::imread(path("dc.tiff"), cv::IMREAD_UNCHANGED).type(), CV_32F);
}

TEST_F(Cli, PlanWritesAPathThatEndsOnTheGoal) {
  const Outcome r = run("plan --mask " + kScene + "_label.png --calib " + kScene + ".yaml" + kStartGoal + " -o " +
                        path("p.json") + " -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(readFile(path("p.json")));
  EXPECT_EQ(j["metric"], "floor");
  for (const char* key : {"length_m", "length_px", "length_rad", "clearance", "clearance_m", "velocity_profile"})
    EXPECT_TRUE(j.contains(key)) << key;
  const auto& last = j["path"].back();
  EXPECT_LE(std::hypot(last[0].get<double>() - 213.0, last[1].get<double>() - 276.2), 1.0);
  EXPECT_EQ(j["velocity_profile"].size(), j["path"].size());
  EXPECT_GT(j["clearance_m"]["min"].get<double>(), 0.0);
}

TEST_F(Cli, UnreachableGoalHasItsOwnExitCode) {
  // The goal on the floor under the brown box: hidden, not free.
  Outcome r = run("plan --mask " + kScene + "_label.png --calib " + kScene + ".yaml --start 558.8,190.9 --goal 543.1,299.5 -o " +
                  path("p.json"));
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("goal"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("p.json")));
  // The blind spot is the robot itself: a plan may start there.
  r = run("plan --mask " + kScene + "_label.png --calib " + kScene + ".yaml --start 399.5,299.5 --goal 213,276 -o " +
          path("p.json"));
  EXPECT_EQ(r.code, 0) << r.err;
}

TEST_F(Cli, ViewsHaveTheRequestedSize) {
  Outcome r = run("birdseye " + kSceneArgs + " --scale 50 --size 300x200 -o " + path("b.png") + " -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(cv::imread(path("b.png")).size(), cv::Size(300, 200));
  r = run("panorama " + kSceneArgs + " --size 720x120 -o " + path("p.png") + " -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(cv::imread(path("p.png")).size(), cv::Size(720, 120));
  r = run("birdseye " + kSceneArgs + " --size 0x5 -o " + path("c.png"));
  EXPECT_EQ(r.code, 64);
}

TEST_F(Cli, RunWritesEverythingAndAReport) {
  const Outcome r = run("run " + kSceneArgs + kStartGoal + " --outdir " + path("out") + " --json -q");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"mask.png", "colour_distance.tiff", "clearance_riemannian.tiff", "clearance_euclidean.png",
                        "potential_riemannian.png", "paths.png", "birdseye.png", "panorama.png", "path_riemannian.json",
                        "path_euclidean.json", "report.json"})
    EXPECT_TRUE(fs::exists(dir_ / "out" / f)) << f;
  const std::string report = readFile(path("out/report.json"));
  EXPECT_NE(report.find("\"riemannian_keeps_more_clearance\": true"), std::string::npos) << report;
  EXPECT_NE(report.find("\"freespace\""), std::string::npos);
  EXPECT_NE(r.out.find("\"comparison\""), std::string::npos);
  // The same shape on stdout and in report.json, for one input as for several.
  const nlohmann::json printed = nlohmann::json::parse(r.out), written = nlohmann::json::parse(report);
  EXPECT_EQ(printed, written);
  ASSERT_EQ(written["frames"].size(), 1u);
  EXPECT_EQ(written["frames"][0]["input"], kScene + ".png");
  EXPECT_EQ(written["frames_processed"], 1);
  EXPECT_EQ(written["frames_failed"], 0);
  // Several images: a folder each (the same file twice: its name, then a
  // number) and a list.
  const Outcome many = run("run " + kScene + ".png " + kScene + ".png --calib " + kScene + ".yaml" + kStartGoal +
                           " --outdir " + path("many") + " -q --overwrite");
  EXPECT_EQ(many.code, 0) << many.err;
  const nlohmann::json list = nlohmann::json::parse(readFile(path("many/report.json")));
  ASSERT_EQ(list["frames"].size(), 2u);
  EXPECT_EQ(list["frames"][0]["outdir"], "obstacles_indoor_parabolic_png");
  EXPECT_EQ(list["frames"][1]["outdir"], "obstacles_indoor_parabolic_png_2");
  EXPECT_TRUE(fs::exists(dir_ / "many" / "obstacles_indoor_parabolic_png" / "paths.png"));
  EXPECT_TRUE(fs::exists(dir_ / "many" / "obstacles_indoor_parabolic_png_2" / "report.json"));
}

TEST_F(Cli, RunTakesAVideo) {
  // Two frames of the sample in an MJPEG AVI (OpenCV's own encoder).
  const cv::Mat frame = cv::imread(kScene + ".png");
  cv::VideoWriter video(path("in.avi"), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 5.0, frame.size());
  ASSERT_TRUE(video.isOpened());
  video.write(frame);
  video.write(frame);
  video.release();
  const Outcome r = run("run " + path("in.avi") + " --calib " + kScene + ".yaml" + kStartGoal + " --outdir " +
                        path("video") + " -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "video" / "frame_00000" / "report.json"));
  EXPECT_TRUE(fs::exists(dir_ / "video" / "frame_00001" / "paths.png"));
  const nlohmann::json all = nlohmann::json::parse(readFile(path("video/report.json")));
  ASSERT_EQ(all["frames"].size(), 2u);
  EXPECT_EQ(all["frames"][1]["input"], path("in.avi") + " frame 1");
  EXPECT_TRUE(all["frames"][1]["comparison"]["riemannian_keeps_more_clearance"].get<bool>());
  EXPECT_EQ(all["videos"][0]["frames_decoded"], 2);
}
