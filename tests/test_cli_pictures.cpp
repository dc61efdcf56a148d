// SPDX-License-Identifier: GPL-3.0-or-later
//
// Pictures read at a glance: the legend and the colour bar present, a path
// crossing the panorama's seam drawn as two pieces, and catageo view
// putting a known direction where the closed-form pinhole says.
#include "cli_fixture.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>

namespace {

// The 800x600 hyperbolic sample camera (no distortion, no skew).
const double kXi = 15.0 / 17.0, kF = 420.0 * (23.0 / 17.0 - 15.0 / 17.0), kCx = 399.5, kCy = 299.5;

// The pixel of direction d of the robot frame (x toward the image's top,
// y toward its left, z up): the sphere frame has x right, y down, z down.
cv::Point2d pixelOf(const cv::Vec3d& d) {
  const cv::Vec3d s = cv::Vec3d(-d[1], -d[0], -d[2]) / cv::norm(d);
  return {kF * s[0] / (s[2] + kXi) + kCx, kF * s[1] / (s[2] + kXi) + kCy};
}

int countColour(const cv::Mat& m, const cv::Rect& r, const cv::Scalar& bgr) {
  cv::Mat hit;
  cv::inRange(m(r), bgr, bgr, hit);
  return cv::countNonZero(hit);
}

void writePlan(const std::string& file, const std::vector<cv::Point2d>& pixels) {
  std::ofstream out(file);
  out << "{\"metric\": \"floor\", \"path\": [";
  for (size_t i = 0; i < pixels.size(); ++i) out << (i ? ", " : "") << "[" << pixels[i].x << ", " << pixels[i].y << "]";
  out << "]}";
}

}  // namespace

TEST_F(Cli, PicturesHaveALegendAndHeatMapsAColourBar) {
  const Outcome r = run("run " + kSmallImage + " --calib " + kSmallCamera + kSmallStartGoal +
                        " --outdir out --outputs pictures -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const cv::Mat image = cv::imread(kSmallImage), paths = cv::imread(path("out/paths.png"));
  ASSERT_EQ(paths.size(), image.size());
  // The legend's box, top-left: a sample of each path's colour and both markers.
  const cv::Rect box(0, 0, paths.cols / 2, paths.rows / 2);
  EXPECT_GT(countColour(paths, box, cv::Scalar(40, 40, 230)), 10);   // Riemannian red
  EXPECT_GT(countColour(paths, box, cv::Scalar(230, 120, 30)), 10);  // Euclidean blue
  EXPECT_GT(countColour(paths, box, cv::Scalar(60, 200, 60)), 10);   // start
  EXPECT_GT(countColour(paths, box, cv::Scalar(220, 40, 220)), 10);  // goal
  // Heat maps: a viridis bar appended on the right, its top the largest
  // value's colour, its bottom the smallest's.
  cv::Mat ends(2, 1, CV_8U), viridis;
  ends.at<uchar>(0) = 255, ends.at<uchar>(1) = 0;
  cv::applyColorMap(ends, viridis, cv::COLORMAP_VIRIDIS);
  for (const char* name : {"clearance_riemannian.png", "potential_euclidean.png", "colour_distance.png"}) {
    const cv::Mat heat = cv::imread(path(std::string("out/") + name));
    ASSERT_GT(heat.cols, image.cols) << name;
    ASSERT_EQ(heat.rows, image.rows) << name;
    bool found = false;
    for (int x = image.cols; x < heat.cols && !found; ++x) {
      int top = -1, bottom = -1;
      for (int y = 0; y < heat.rows; ++y)
        if (heat.at<cv::Vec3b>(y, x) == viridis.at<cv::Vec3b>(0)) {
          if (top < 0) top = y;
        } else if (heat.at<cv::Vec3b>(y, x) == viridis.at<cv::Vec3b>(1)) {
          bottom = y;
        }
      found = top >= 0 && bottom > top + heat.rows / 2;
    }
    EXPECT_TRUE(found) << name;
  }
}

TEST_F(Cli, APathAcrossThePanoramasSeamIsDrawnInTwoPiecesAtItsEdges) {
  // An arc of the image 140 px from the centre across the ray to the
  // image's right: the panorama's azimuth 0 (atan2 of the sphere frame's
  // rows and columns), its seam.
  std::vector<cv::Point2d> arc;
  for (int k = -20; k <= 20; ++k) {
    const double a = k * CV_PI / 180.0;
    arc.emplace_back(kCx + 140 * std::cos(a), kCy + 140 * std::sin(a));
  }
  writePlan(path("plan.json"), arc);
  const cv::Mat grey(600, 800, CV_8UC3, cv::Scalar(128, 128, 128));
  ASSERT_TRUE(cv::imwrite(path("grey.png"), grey));
  const std::string args = "panorama grey.png --calib " + kHyperbolic + " --size 720x120 -q";
  ASSERT_EQ(run(args + " -o plain.png").code, 0);
  const Outcome r = run(args + " --path plan.json -o drawn.png");
  ASSERT_EQ(r.code, 0) << r.err;
  const cv::Mat plain = cv::imread(path("plain.png")), drawn = cv::imread(path("drawn.png"));
  cv::Mat diff;
  cv::absdiff(plain, drawn, diff);
  cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
  const int W = drawn.cols;
  // The middle band is untouched: no line across the width.
  EXPECT_EQ(cv::countNonZero(diff(cv::Rect(W / 4, 0, W / 2, drawn.rows))), 0);
  // Both pieces are drawn, in the path's red, at both edges.
  EXPECT_GT(countColour(drawn, cv::Rect(0, drawn.rows / 3, W / 8, 2 * drawn.rows / 3), cv::Scalar(40, 40, 230)), 5);
  EXPECT_GT(countColour(drawn, cv::Rect(W - W / 8, 0, W / 8, drawn.rows), cv::Scalar(40, 40, 230)), 5);
}

TEST_F(Cli, AViewPutsAKnownDirectionWhereTheClosedFormPinholeSays) {
  // A red dot where the camera sees direction d, on grey.
  const cv::Vec3d d(2.0, 0.5, -0.6);
  cv::Mat image(600, 800, CV_8UC3, cv::Scalar(128, 128, 128));
  const cv::Point2d u = pixelOf(d);
  cv::circle(image, cv::Point(cvRound(u.x * 16), cvRound(u.y * 16)), 3 * 16, cv::Scalar(0, 0, 255), cv::FILLED, cv::LINE_8, 4);
  ASSERT_TRUE(cv::imwrite(path("dot.png"), image));
  const double pitch = -15.0 * CV_PI / 180, fov = 90.0 * CV_PI / 180;
  const int W = 640, H = 480;
  const Outcome r = run("view dot.png --calib " + kHyperbolic + " --yaw 0 --pitch -15 --fov 90 --size 640x480 -o v.png -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const cv::Mat v = cv::imread(path("v.png"));
  ASSERT_EQ(v.size(), cv::Size(W, H));
  // The pinhole: axis a at elevation pitch, image x along -y, image y down.
  const cv::Vec3d a(std::cos(pitch), 0, std::sin(pitch)), right(0, -1, 0), down(std::sin(pitch), 0, -std::cos(pitch));
  const double f = (W / 2.0) / std::tan(fov / 2);
  const cv::Point2d expected((W - 1) / 2.0 + f * d.dot(right) / d.dot(a), (H - 1) / 2.0 + f * d.dot(down) / d.dot(a));
  cv::Mat red;
  cv::inRange(v, cv::Scalar(0, 0, 150), cv::Scalar(90, 90, 255), red);
  const cv::Moments m = cv::moments(red, true);
  ASSERT_GT(m.m00, 4);
  EXPECT_NEAR(m.m10 / m.m00, expected.x, 1.5);
  EXPECT_NEAR(m.m01 / m.m00, expected.y, 1.5);

  // The path drawn: pixels change along the dot's direction drawn as a path.
  writePlan(path("plan.json"), {u, pixelOf(cv::Vec3d(2.0, -0.5, -0.6))});
  ASSERT_EQ(run("view dot.png --calib " + kHyperbolic + " --pitch -15 --path plan.json -o p.png -q").code, 0);
  EXPECT_GT(countColour(cv::imread(path("p.png")), cv::Rect(0, 0, W, H), cv::Scalar(40, 40, 230)), 20);

  // Bad input: one line, its exit code, nothing written.
  struct Case {
    std::string args;
    int code;
  };
  for (const Case& c : {Case{"view dot.png --calib " + kHyperbolic + " --fov 200 -o bad.png", 64},
                        Case{"view dot.png --calib " + kHyperbolic + " --projection fisheye -o bad.png", 64},
                        Case{"view dot.png --calib " + kHyperbolic + " --path missing.json -o bad.png", 66},
                        Case{"view dot.png --calib " + kHyperbolic + " --path dot.png -o bad.png", 65}}) {
    const Outcome b = run(c.args);
    EXPECT_EQ(b.code, c.code) << c.args << ": " << b.err;
    EXPECT_EQ(std::count(b.err.begin(), b.err.end(), '\n'), 1) << b.err;
    EXPECT_EQ(b.err.rfind("catageo view: ", 0), 0u) << b.err;
    EXPECT_FALSE(fs::exists(path("bad.png"))) << c.args;
  }
}
