// SPDX-License-Identifier: GPL-3.0-or-later
//
// Fast Marching Square on the ray-traced samples: paths inside the labelled
// free space, ending on the goal, and the paper's claim that the Riemannian
// path keeps more clearance (in metres on the floor) than the Euclidean one.
#include "accuracy.hpp"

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
    const cv::Mat footprint = cam.robotFootprint();  // free for planning: the robot stands there
    for (const cv::Point2d& q : p.pixels) {
      ASSERT_TRUE(label.at<uchar>(cvRound(q.y), cvRound(q.x)) > 127 || footprint.at<uchar>(cvRound(q.y), cvRound(q.x)))
          << name << " " << toString(metric) << " at " << q;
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
  EXPECT_NO_THROW(planner.plan({399.5, 299.5}, goal));  // the blind spot is the robot: free
  EXPECT_EQ(reasonOf({-3, 10}, goal), PlanningError::Reason::StartNotFree);  // outside the image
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
  // Along a path (a spiral in quarter-pixel steps, out of the disc and
  // beyond the floor's horizon): the batch gives exactly the single values.
  std::vector<cv::Point2d> path;
  for (int i = 0; i < 2400; ++i) {
    const double t = i / 2400.0, a = 12.0 * CV_PI * t;
    path.push_back(c + (0.2 + 80.0 * t) * cv::Point2d(std::cos(a), std::sin(a)));
  }
  path.push_back({399.5, 299.5 - 590});
  for (PathMetric m : {PathMetric::Euclidean, PathMetric::Floor, PathMetric::Sphere, PathMetric::Riemannian}) {
    const std::vector<double> along = space.clearanceAlong(path, m);
    ASSERT_EQ(along.size(), path.size());
    for (size_t i = 0; i < path.size(); ++i) {
      const double one = space.clearanceAt(path[i], m);
      if (std::isnan(one))
        EXPECT_TRUE(std::isnan(along[i])) << toString(m) << " at " << path[i];
      else
        ASSERT_EQ(along[i], one) << toString(m) << " at " << path[i];
    }
  }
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

TEST(PlanningFromTheRobot, StartsAtTheRobotAndMeasuresClearanceToObstaclesOnly) {
  const std::string name = "obstacles_indoor_parabolic";
  const UnifiedCamera cam = readCalibration(kScenes + name + ".yaml");
  const cv::Mat label = cv::imread(kScenes + name + "_label.png", cv::IMREAD_GRAYSCALE);
  const FloorPlane floor = FloorPlane::of(cam, 10.0);
  const cv::Point2d robot = robotPixel(cam, floor);
  EXPECT_LT(cv::norm(robot - cam.principalPoint()), 1e-9);  // the floor below the viewpoint
  const cv::Point2d goal = pixelOf(cam, scenePoint(name, "goal"));
  const PlannedPath p = planPath(label, cam, robot, goal);
  ASSERT_GT(p.pixels.size(), 10u);
  EXPECT_EQ(p.pixels.front(), robot);
  // At the robot the clearance is the distance to the nearest obstacle of
  // the scene's JSON (the box over x 0.9..1.5, y -0.4..0.5: 0.9 m; the
  // pillars are 1.33 and 2.2 m away, the walls 3.5 m), not 0 at the blind
  // spot's edge.
  EXPECT_NEAR(p.clearance_m.front(), 0.9, 0.05);
  EXPECT_GT(p.min_clearance_m, 0.25);
}

TEST(PlanningFromTheRobot, PathsForControllersInTheRobotFrame) {
  const std::string name = "obstacles_indoor_parabolic";
  const UnifiedCamera cam = readCalibration(kScenes + name + ".yaml");
  const cv::Mat label = cv::imread(kScenes + name + "_label.png", cv::IMREAD_GRAYSCALE);
  const FloorPlane floor = FloorPlane::of(cam, 10.0);
  const RobotFrame frame = RobotFrame::of(cam, floor);
  const cv::Vec3d start_s = scenePoint(name, "start"), goal_s = scenePoint(name, "goal");
  PlanningOptions o;
  o.step_m = 0.05;
  o.max_speed = 0.8;
  const PlannedPath p = planPath(label, cam, pixelOf(cam, start_s), pixelOf(cam, goal_s), o);
  ASSERT_GT(p.path_m.size(), 20u);
  ASSERT_EQ(p.poses.size(), p.path_m.size());
  ASSERT_EQ(p.s_m.size(), p.path_m.size());
  ASSERT_EQ(p.velocity_mps.size(), p.path_m.size());
  // The ends in the robot frame, from the scene's own metres.
  const cv::Vec3d a = frame.toRobot(start_s), b = frame.toRobot(goal_s);
  EXPECT_LT(cv::norm(p.path_m.front() - cv::Vec2d(a[0], a[1])), 1e-6);
  EXPECT_LT(cv::norm(p.path_m.back() - cv::Vec2d(b[0], b[1])), 0.02);
  for (size_t i = 1; i < p.path_m.size(); ++i) {
    const double step = cv::norm(p.path_m[i] - p.path_m[i - 1]);
    EXPECT_LE(step, 0.05 + 1e-9) << i;
    if (i + 1 < p.path_m.size()) {
      EXPECT_GT(step, 0.04) << i;  // chords of 5 cm of path
      const cv::Vec2d dir = p.path_m[i + 1] - p.path_m[i];
      EXPECT_NEAR(p.poses[i][2], std::atan2(dir[1], dir[0]), 1e-9);
    }
    EXPECT_NEAR(p.s_m[i] - p.s_m[i - 1], 0.05, i + 1 == p.path_m.size() ? 0.05 : 1e-9);
  }
  EXPECT_NEAR(p.s_m.back(), p.length_m, 0.02 * p.length_m);
  // Speed in m/s: the top speed times W, W from the floor clearance
  // saturated at 1 m.
  EXPECT_EQ(p.saturation_m, 1.0);
  for (size_t i = 0; i < p.path_m.size(); ++i) {
    const double w = std::clamp(p.clearance_along_m[i] / 1.0, 0.05, 1.0);
    EXPECT_NEAR(p.velocity_mps[i], 0.8 * w, 1e-9) << i;
  }
}

TEST(PlanningFromTheRobot, PointsBeyondTheFloorHorizonAreSaidSo) {
  const std::string name = "obstacles_indoor_parabolic";
  const UnifiedCamera cam = readCalibration(kScenes + name + ".yaml");
  const cv::Mat domain = cam.domainMask();
  const PathPlanner planner(domain, cam);
  const cv::Point2d beyond(cam.principalPoint().x + 270.0, cam.principalPoint().y);  // above the horizon (250 px)
  try {
    planner.plan(beyond, pixelOf(cam, scenePoint(name, "goal")));
    FAIL();
  } catch (const PlanningError& e) {
    EXPECT_EQ(e.reason(), PlanningError::Reason::BeyondHorizon);
    EXPECT_NE(std::string(e.what()).find("beyond the floor horizon"), std::string::npos) << e.what();
  }
}

TEST(Backtracking, PureGeodesicsAcrossTheMirrorFollowTheGreatCircle) {
  // Speed 1 everywhere (min_speed 1): the path is the sphere geodesic, the
  // great circle, on both sample mirrors; the robot's footprint is free.
  // Within a pixel on a mesh of 0.8 px edges (0.88 px measured): the error
  // grows with the edge length, about one edge (1.07 px at 1 px, 1.6 px
  // at 1.5 px, 2 px at 2 px, 4-5 px at the default 6 px).
  for (const char* calib : {"hyperbolic_800x600.yaml", "parabolic_800x600.yaml"}) {
    const UnifiedCamera cam = readCalibration(std::string(CATAGEO_SAMPLE_DATA) + "/calib/" + calib);
    PlanningOptions o;
    o.metric = PathMetric::Sphere;
    o.min_speed = 1.0;
    o.mesh.max_edge = 0.8;
    const PathPlanner planner(cam.domainMask(), cam, o);
    for (const auto& [s, g] : {std::pair<cv::Point2d, cv::Point2d>{{250, 300}, {550, 300}},
                               {{300, 200}, {520, 420}}, {{480, 180}, {300, 380}}}) {
      const PlannedPath p = planner.plan(s, g);
      EXPECT_LE(accuracy::greatCircleDeviation(cam, g, s, p.pixels), 1.0) << calib << " " << s << " " << g;
    }
  }
}

TEST(Backtracking, AShortestPathHugsAnObstacleInItsWay) {
  // An obstacle disc right on the straight route: the geodesic wraps it,
  // sliding along its outline, and still reaches the goal.
  const UnifiedCamera cam = readCalibration(std::string(CATAGEO_SAMPLE_DATA) + "/calib/hyperbolic_800x600.yaml");
  cv::Mat mask = cam.domainMask();
  cv::circle(mask, {400, 170}, 40, cv::Scalar(0), -1);
  PlanningOptions o;
  o.metric = PathMetric::Sphere;
  o.min_speed = 1.0;
  const PathPlanner planner(mask, cam, o);
  for (const auto& [s, g] : {std::pair<cv::Point2d, cv::Point2d>{{330, 170}, {470, 170}}, {{400, 100}, {400, 240}}}) {
    const PlannedPath p = planner.plan(s, g);
    ASSERT_GT(p.pixels.size(), 10u);
    EXPECT_LT(cv::norm(p.pixels.back() - g), 1.0);
    for (const cv::Point2d& q : p.pixels) EXPECT_GE(std::hypot(q.x - 400, q.y - 170), 40.0 - 1.5) << q;
    EXPECT_GT(p.length_rad, sphereAngle(cam, s, g));  // around, so longer than the great circle
  }
}

TEST(Backtracking, EndsOnTheGoalFromAllAroundOnTheDefaultMesh) {
  // The default planning mesh is coarse (6 px edges): near the goal the
  // interpolated F2 has shallow valleys between the seeded ball's
  // triangles, where a descent used to zigzag until "the distance stopped
  // decreasing" a few pixels short. Inside the ball the distances are the
  // straight segment's: every path ends on the goal.
  // The mask is the free space extracted from the scene's render, where a
  // robot's plan failed so.
  const std::string name = "obstacles_outdoor_hyperbolic";
  const UnifiedCamera cam = readCalibration(kScenes + name + ".yaml");
  const cv::Mat free = cv::imread(std::string(CATAGEO_TEST_DATA) + "/masks/obstacles_outdoor_hyperbolic_free.png",
                                  cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(free.empty());
  const PathPlanner planner(free, cam);
  EXPECT_NO_THROW(planner.plan(pixelOf(cam, scenePoint(name, "start")), pixelOf(cam, scenePoint(name, "goal"))));
  int planned = 0;
  for (const cv::Point2d goal : {pixelOf(cam, scenePoint(name, "goal")), pixelOf(cam, scenePoint(name, "start"))})
    for (int k = 0; k < 24; ++k)
      for (const double r : {12.0, 40.0, 90.0}) {
        const cv::Point2d s = goal + r * cv::Point2d(std::cos(k * CV_PI / 12), std::sin(k * CV_PI / 12));
        if (s.x < 1 || s.y < 1 || s.x > free.cols - 2 || s.y > free.rows - 2) continue;
        cv::Mat ring(free.size(), CV_8U, cv::Scalar(0));
        cv::circle(ring, cv::Point(cvRound(s.x), cvRound(s.y)), 3, cv::Scalar(255), -1);
        if (cv::countNonZero(ring & free) < cv::countNonZero(ring)) continue;  // next to an obstacle
        PlannedPath p;
        ASSERT_NO_THROW(p = planner.plan(s, goal)) << "from " << s << " to " << goal;
        EXPECT_LT(cv::norm(p.pixels.back() - goal), 1e-9) << "from " << s;
        ++planned;
      }
  EXPECT_GT(planned, 80);
}
