// SPDX-License-Identifier: GPL-3.0-or-later
//
// Fast Marching Square on the ray-traced samples: paths inside the labelled
// free space, ending on the goal, and the paper's claim that the Riemannian
// path keeps more clearance (in metres on the floor) than the Euclidean one.
#include <catageo/calibration.hpp>
#include <catageo/planning.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <fstream>
#include <regex>

using namespace catageo;

namespace {

const std::string kScenes = std::string(CATAGEO_SAMPLE_DATA) + "/scenes/";

// The scene's start or goal ([x, y] on the floor, metres) from its JSON.
cv::Vec3d scenePoint(const std::string& name, const std::string& key) {
  std::ifstream in(kScenes + name + ".json");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::smatch m;
  const std::regex re("\"" + key + "\": \\[\\s*([-0-9.e]+),\\s*([-0-9.e]+)\\s*\\]");
  EXPECT_TRUE(std::regex_search(text, m, re)) << name << " " << key;
  return {std::stod(m[1]), std::stod(m[2]), 0.70};
}

cv::Point2d pixelOf(const UnifiedCamera& cam, const cv::Vec3d& X) {
  cv::Vec2d u;
  EXPECT_TRUE(cam.project(X, u));
  return {u[0], u[1]};
}

}  // namespace

class PlanningOnSample : public ::testing::TestWithParam<const char*> {};

TEST_P(PlanningOnSample, PathsAreSafeAndRiemannianKeepsMoreClearance) {
  const std::string name = GetParam();
  const UnifiedCamera cam = readCalibration(kScenes + name + ".yaml");
  const cv::Mat label = cv::imread(kScenes + name + "_label.png", cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(label.empty());
  const cv::Point2d start = pixelOf(cam, scenePoint(name, "start"));
  const cv::Point2d goal = pixelOf(cam, scenePoint(name, "goal"));
  double min_clearance[2];
  int k = 0;
  for (PathMetric metric : {PathMetric::Floor, PathMetric::Euclidean}) {
    PlanningOptions o;
    o.metric = metric;
    const PlannedPath p = planPath(label, cam, start, goal, o);
    ASSERT_GT(p.pixels.size(), 10u);
    EXPECT_EQ(p.pixels.front(), start);
    EXPECT_LE(std::hypot(p.pixels.back().x - goal.x, p.pixels.back().y - goal.y), 1.0) << toString(metric);
    for (const cv::Point2d& q : p.pixels) {
      ASSERT_GT(label.at<uchar>(cvRound(q.y), cvRound(q.x)), 127) << name << " " << toString(metric) << " at " << q;
    }
    ASSERT_EQ(p.clearance_m.size(), p.pixels.size());
    EXPECT_GT(p.min_clearance_m, 0.0);
    EXPECT_GT(p.length_m, 0.0);
    EXPECT_NEAR(p.arc_length.back(), 1.0, 1e-12);
    for (double w : p.speed) {
      EXPECT_GE(w, o.min_speed);
      EXPECT_LE(w, 1.0);
    }
    min_clearance[k++] = p.min_clearance_m;
  }
  EXPECT_GE(min_clearance[0], min_clearance[1] - 1e-9) << name << ": Riemannian " << min_clearance[0]
                                                       << " m, Euclidean " << min_clearance[1] << " m";
}

INSTANTIATE_TEST_SUITE_P(Scenes, PlanningOnSample,
                         ::testing::Values("corridor_indoor_hyperbolic", "crossroads_outdoor_parabolic",
                                           "obstacles_indoor_parabolic", "obstacles_outdoor_hyperbolic"));

TEST(Planning, BadStartsAndGoalsAreTypedErrors) {
  const std::string name = "obstacles_indoor_parabolic";
  const UnifiedCamera cam = readCalibration(kScenes + name + ".yaml");
  const cv::Mat label = cv::imread(kScenes + name + "_label.png", cv::IMREAD_GRAYSCALE);
  const PathPlanner planner(label, cam);
  const cv::Point2d goal = pixelOf(cam, scenePoint(name, "goal"));
  auto reasonOf = [&](const cv::Point2d& s, const cv::Point2d& g) {
    try {
      planner.plan(s, g);
    } catch (const PlanningError& e) {
      return e.reason();
    }
    ADD_FAILURE() << "planned from " << s << " to " << g;
    return PlanningError::Reason::PathFailed;
  };
  EXPECT_EQ(reasonOf({399.5, 299.5}, goal), PlanningError::Reason::StartNotFree);  // blind spot
  EXPECT_EQ(reasonOf({-3, 10}, goal), PlanningError::Reason::StartNotFree);        // outside the image
  EXPECT_EQ(reasonOf(goal, pixelOf(cam, {1.2, 0.0, 0.7})), PlanningError::Reason::GoalNotFree);  // in the box
  // Snapping moves a start inside an obstacle to the nearest free point.
  PlanningOptions o;
  o.snap = true;
  const PlannedPath p = planPath(label, cam, pixelOf(cam, {1.2, 0.0, 0.7}), goal, o);
  EXPECT_GT(label.at<uchar>(cvRound(p.start.y), cvRound(p.start.x)), 127);
}

TEST(Planning, DisconnectedFreeSpaceIsNotConnected) {
  const UnifiedCamera cam = readCalibration(kScenes + "corridor_indoor_hyperbolic.yaml");
  cv::Mat mask(600, 800, CV_8U, cv::Scalar(0));
  cv::circle(mask, {520, 300}, 40, cv::Scalar(255), -1);
  cv::circle(mask, {280, 300}, 40, cv::Scalar(255), -1);
  const PathPlanner planner(mask, cam);
  try {
    planner.plan({520, 300}, {280, 300});
    FAIL();
  } catch (const PlanningError& e) {
    EXPECT_EQ(e.reason(), PlanningError::Reason::NotConnected);
  }
  EXPECT_THROW(PathPlanner(cv::Mat(600, 800, CV_8U, cv::Scalar(0)), cam), PlanningError);
}

TEST(Planning, StraightCorridorPathFollowsTheMedialAxis) {
  // A free band of constant width on the Euclidean metric: the safest path
  // between two points on its axis stays on the axis.
  const UnifiedCamera cam = readCalibration(kScenes + "corridor_indoor_hyperbolic.yaml");
  cv::Mat mask(600, 800, CV_8U, cv::Scalar(0));
  mask(cv::Rect(480, 200, 100, 201)).setTo(255);  // clear of the blind spot and the rim
  PlanningOptions o;
  o.metric = PathMetric::Euclidean;
  const PlannedPath p = planPath(mask, cam, {529.5, 250}, {529.5, 350}, o);
  double worst = 0.0;
  for (const auto& q : p.pixels) worst = std::max(worst, std::abs(q.x - 529.5));
  EXPECT_LT(worst, 1.0);
  EXPECT_NEAR(p.length_px, 100.0, 1.0);
  EXPECT_NEAR(p.min_clearance, 49.5, 2.0);
}

TEST(Planning, ExactClearanceMatchesTheDistanceToTheBoundary) {
  // A disc of radius R: the clearance at distance r from its centre is R - r
  // in pixels; on the floor and the sphere it is the distance to the
  // nearest rim point, computed here from the camera model directly.
  const UnifiedCamera cam = readCalibration(kScenes + "corridor_indoor_hyperbolic.yaml");
  cv::Mat mask(600, 800, CV_8U, cv::Scalar(0));
  const cv::Point2d c(520.0, 300.0);
  const double R = 60.0;
  cv::circle(mask, {520, 300}, static_cast<int>(R), cv::Scalar(255), -1);
  const FreeSpaceMesh space(mask, cam);
  const FloorPlane floor = FloorPlane::of(cam, 10.0);
  for (const cv::Point2d p : {cv::Point2d(520, 300), cv::Point2d(540.5, 310.2), cv::Point2d(490, 280)}) {
    const double r = std::hypot(p.x - c.x, p.y - c.y);
    // The mesh's boundary lies within a pixel of the drawn circle.
    EXPECT_NEAR(space.clearanceAt(p, PathMetric::Euclidean), R - r, 1.0) << p;
    double floor_best = INFINITY, sphere_best = INFINITY;
    for (int i = 0; i < 3600; ++i) {
      const double a = 2.0 * CV_PI * i / 3600;
      const cv::Point2d b(c.x + R * std::cos(a), c.y + R * std::sin(a));
      floor_best = std::min(floor_best, floorDistance(cam, floor, p, b));
      sphere_best = std::min(sphere_best, sphereAngle(cam, p, b));
    }
    const double floor_px = floorDistance(cam, floor, p, p + cv::Point2d(1, 0));  // metres per pixel here
    EXPECT_NEAR(space.clearanceAt(p, PathMetric::Floor), floor_best, 1.5 * floor_px) << p;
    EXPECT_NEAR(space.clearanceAt(p, PathMetric::Riemannian), floor_best, 1.5 * floor_px) << p;
    EXPECT_NEAR(space.clearanceAt(p, PathMetric::Sphere), sphere_best, 1.5 * sphereAngle(cam, p, p + cv::Point2d(1, 0)));
  }
  EXPECT_TRUE(std::isnan(space.clearanceAt({399.5, 299.5 - 590}, PathMetric::Floor)));
}

TEST(Planning, PlannersShareOneMeshAndTheDefaultIsTheFloorMetric) {
  const std::string name = "obstacles_indoor_parabolic";
  const UnifiedCamera cam = readCalibration(kScenes + name + ".yaml");
  const cv::Mat label = cv::imread(kScenes + name + "_label.png", cv::IMREAD_GRAYSCALE);
  auto space = std::make_shared<const FreeSpaceMesh>(label, cam);
  const PathPlanner riemannian(space);
  PlanningOptions eo;
  eo.metric = PathMetric::Euclidean;
  const PathPlanner euclidean(space, eo);
  EXPECT_EQ(&riemannian.mesh(), &euclidean.mesh());
  EXPECT_EQ(riemannian.metric(), PathMetric::Floor);  // floor_height is known
  const cv::Point2d start = pixelOf(cam, scenePoint(name, "start")), goal = pixelOf(cam, scenePoint(name, "goal"));
  const PlannedPath shared = riemannian.plan(start, goal);
  PlanningOptions fo;
  fo.metric = PathMetric::Floor;
  const PlannedPath own = planPath(label, cam, start, goal, fo);
  EXPECT_EQ(shared.metric, PathMetric::Floor);
  ASSERT_EQ(shared.pixels.size(), own.pixels.size());
  EXPECT_DOUBLE_EQ(shared.length_m, own.length_m);
  // Without floor_height the default is the sphere metric.
  CameraParameters p = cam.parameters();
  p.floor_height = 0.0;
  EXPECT_EQ(PathPlanner(label, UnifiedCamera(p)).metric(), PathMetric::Sphere);
}
