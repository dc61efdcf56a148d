// SPDX-License-Identifier: GPL-3.0-or-later
//
// Occupancy grids against analytic scenes (a disc of free floor of known
// radius), against the ray-traced labels of the bundled samples and the
// floor geometry in their JSON, and the map_server files byte for byte.
#include "footprint.hpp"
#include "test_cameras.hpp"

#include <catageo/calibration.hpp>
#include <catageo/error.hpp>
#include <catageo/io.hpp>
#include <catageo/occupancy.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <fstream>
#include <queue>

#include <unistd.h>

using namespace catageo;

namespace {

const std::string kScenes = std::string(CATAGEO_SAMPLE_DATA) + "/scenes/";

// The floor size [m] of one pixel at floor point xy of the robot frame: the
// larger of its radial and tangential sizes, by finite differences.
double pixelSize(const UnifiedCamera& cam, const FloorPlane& floor, const cv::Vec2d& xy) {
  const double rho = cv::norm(xy), h = 1e-3;
  const cv::Vec2d radial = rho > 1e-9 ? xy / rho : cv::Vec2d(1, 0), tangential(-radial[1], radial[0]);
  cv::Vec2d u0, u1, u2;
  if (!robotToPixel(cam, floor, xy, u0) || !robotToPixel(cam, floor, xy + h * radial, u1) ||
      !robotToPixel(cam, floor, xy + h * tangential, u2))
    return INFINITY;
  return h / std::min(cv::norm(u1 - u0), cv::norm(u2 - u0));
}

signed char cell(const OccupancyGrid& g, int i, int j) { return g.cells.at<signed char>(i, j); }

// Cells reachable from the robot's cell through cells that are not occupied
// (4-connected).
cv::Mat reachableFromRobot(const OccupancyGrid& g) {
  cv::Mat seen = cv::Mat::zeros(g.cells.size(), CV_8U);
  int r0, c0;
  if (!g.cellOf({0.0, 0.0}, r0, c0)) return seen;
  std::queue<cv::Point> q;
  q.push({c0, r0});
  seen.at<uchar>(r0, c0) = 1;
  while (!q.empty()) {
    const cv::Point p = q.front();
    q.pop();
    for (const cv::Point& d : {cv::Point(1, 0), cv::Point(-1, 0), cv::Point(0, 1), cv::Point(0, -1)}) {
      const cv::Point n = p + d;
      if (n.x < 0 || n.y < 0 || n.x >= g.cells.cols || n.y >= g.cells.rows) continue;
      if (seen.at<uchar>(n) || g.cells.at<signed char>(n) == OccupancyGrid::kOccupied) continue;
      seen.at<uchar>(n) = 1;
      q.push(n);
    }
  }
  return seen;
}

// Whether an occupied cell has its centre within `dist` of xy.
bool occupiedNear(const OccupancyGrid& g, const cv::Point2d& xy, double dist) {
  for (int i = 0; i < g.cells.rows; ++i)
    for (int j = 0; j < g.cells.cols; ++j)
      if (cell(g, i, j) == OccupancyGrid::kOccupied && cv::norm(g.cellCentre(i, j) - xy) <= dist) return true;
  return false;
}

}  // namespace

TEST(Occupancy, DiscOfFreeFloorGivesAnOccupiedRingAtItsRadius) {
  // The free floor is the disc |xy| < R of the robot frame, drawn into the
  // image through the camera: the grid must be free inside, occupied on a
  // closed ring at R, unknown outside, whatever the mirror and distortion.
  for (const auto& nc : test::allCameras()) {
    SCOPED_TRACE(nc.name);
    const UnifiedCamera& cam = nc.camera;
    const FloorPlane floor = FloorPlane::of(cam);
    const cv::Point2d c = cam.principalPoint();
    cv::Vec2d edge;
    ASSERT_TRUE(pixelToRobot(cam, floor, {c.x + 0.8 * std::min(cam.effectiveRimRadius(), cam.horizonRadius()), c.y}, edge));
    const double R = std::min(2.0, 0.6 * cv::norm(edge));
    cv::Mat mask = cv::Mat::zeros(cam.imageSize(), CV_8U);
    for (int y = 0; y < mask.rows; ++y)
      for (int x = 0; x < mask.cols; ++x) {
        cv::Vec2d xy;
        if (pixelToRobot(cam, floor, {double(x), double(y)}, xy) && cv::norm(xy) < R) mask.at<uchar>(y, x) = 255;
      }
    const double r = R > 1.0 ? 0.05 : 0.02;
    const OccupancyGrid g = occupancyGrid(mask, cam, floor, {r, {int(3 * R / r), int(2.6 * R / r)}});
    ASSERT_EQ(g.cells.type(), CV_8S);
    ASSERT_EQ(g.cells.size(), cv::Size(int(3 * R / r), int(2.6 * R / r)));
    // The ring's pixels are at most e from R on the floor (nearest-pixel
    // sampling of a mask drawn at pixel centres).
    double e = 0.0;
    for (int k = 0; k < 16; ++k)
      e = std::max(e, 1.5 * pixelSize(cam, floor, R * cv::Vec2d(std::cos(k * CV_PI / 8), std::sin(k * CV_PI / 8))));
    const double half = r / std::sqrt(2.0);  // a cell's half-diagonal
    int occupied = 0;
    for (int i = 0; i < g.cells.rows; ++i)
      for (int j = 0; j < g.cells.cols; ++j) {
        const double rho = cv::norm(g.cellCentre(i, j));
        const signed char v = cell(g, i, j);
        if (v == OccupancyGrid::kOccupied) {
          ++occupied;
          EXPECT_LE(std::abs(rho - R), half + e) << i << "," << j;
        }
        if (v == OccupancyGrid::kFree) EXPECT_LE(rho, R + half + e) << i << "," << j;
        if (rho + half < R - e) EXPECT_EQ(v, OccupancyGrid::kFree) << i << "," << j;  // the footprint too
        if (rho - half > R + e) EXPECT_EQ(v, OccupancyGrid::kUnknown) << i << "," << j;
      }
    EXPECT_GT(occupied, 0.9 * 2 * CV_PI * R / r);
    // The ring is closed: nothing beyond it is reached from the robot
    // without crossing an occupied cell.
    const cv::Mat reach = reachableFromRobot(g);
    for (int i = 0; i < g.cells.rows; ++i)
      for (int j = 0; j < g.cells.cols; ++j)
        if (reach.at<uchar>(i, j)) ASSERT_LE(cv::norm(g.cellCentre(i, j)), R + half + e) << i << "," << j;
  }
}

TEST(Occupancy, TheWholeMirrorFreeHasNoObstacle) {
  // A free-space mask is free on the camera's domain and nowhere else (the
  // blind spot is a hole of it): no ray meets an obstacle, the footprint
  // and the floor seen out to the rim are free, the rest unknown.
  for (const auto& nc : test::allCameras()) {
    SCOPED_TRACE(nc.name);
    const UnifiedCamera& cam = nc.camera;
    const FloorPlane floor = FloorPlane::of(cam, 3.0);
    const OccupancyGrid g = occupancyGrid(cam.domainMask(), cam, floor, {0.05, {160, 160}});
    EXPECT_EQ(g.count(OccupancyGrid::kOccupied), 0);
    for (int i = 0; i < g.cells.rows; ++i)
      for (int j = 0; j < g.cells.cols; ++j) {
        const cv::Point2d c = g.cellCentre(i, j);
        cv::Vec2d u;
        // Well inside the floor the camera sees: free; beyond it: unknown.
        const bool seen = robotToPixel(cam, floor, {c.x, c.y}, u) && cam.radius({u[0], u[1]}) < cam.effectiveRimRadius() - 3 &&
                          cv::norm(c) < 3.0 - 0.05;
        if (seen) EXPECT_EQ(cell(g, i, j), OccupancyGrid::kFree) << i << "," << j;
        if (cv::norm(c) > 3.0 + 0.05) EXPECT_EQ(cell(g, i, j), OccupancyGrid::kUnknown) << i << "," << j;
      }
  }
}

TEST(Occupancy, LayoutFollowsTheRobotFrame) {
  // Free floor only ahead of the robot (x > 0.3 m, |y| < 0.2 m) and to its
  // left (y > 0.3 m, |x| < 0.2 m): cells of larger column are ahead, cells
  // of larger row to the left, and the robot is at the grid's centre.
  const UnifiedCamera cam(test::baseParameters(1.0));
  const FloorPlane floor = FloorPlane::of(cam);
  cv::Mat mask = cv::Mat::zeros(cam.imageSize(), CV_8U);
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x) {
      cv::Vec2d p;
      if (!pixelToRobot(cam, floor, {double(x), double(y)}, p)) continue;
      const bool ahead = p[0] > 0.3 && p[0] < 1.5 && std::abs(p[1]) < 0.2;
      const bool left = p[1] > 0.3 && p[1] < 1.5 && std::abs(p[0]) < 0.2;
      if (ahead || left) mask.at<uchar>(y, x) = 255;
    }
  const OccupancyGrid g = occupancyGrid(mask, cam, floor, {0.1, {40, 30}});
  EXPECT_DOUBLE_EQ(g.origin.x, -2.0);
  EXPECT_DOUBLE_EQ(g.origin.y, -1.5);
  EXPECT_NEAR(g.cellCentre(15, 20).x, 0.05, 1e-12);
  EXPECT_NEAR(g.cellCentre(15, 20).y, 0.05, 1e-12);
  // (x, y) = (1.05, 0.05) is ahead, (0.05, 1.05) to the left, both free;
  // behind and to the right the first seen floor point is not free.
  EXPECT_EQ(cell(g, 15, 30), OccupancyGrid::kFree);
  EXPECT_EQ(cell(g, 25, 20), OccupancyGrid::kFree);
  EXPECT_EQ(cell(g, 15, 10), OccupancyGrid::kUnknown);
  EXPECT_EQ(cell(g, 5, 20), OccupancyGrid::kUnknown);
  // The footprint is free: the blind spot's 56 px at f = 250 px is the
  // floor disc of radius 0.7 tan(2 atan(56 / 250)) = 0.330 m. Behind the
  // robot the floor next to it is not free: its foot, in the cell
  // x in [-0.4, -0.3), is occupied.
  EXPECT_EQ(cell(g, 15, 20), OccupancyGrid::kFree);
  EXPECT_EQ(cell(g, 15, 16), OccupancyGrid::kOccupied);
  EXPECT_EQ(cell(g, 15, 17), OccupancyGrid::kFree);
}

TEST(Occupancy, TheBodyIsFootprintNextToTheRobotAndHidesTheFloorBeyond) {
  // All the floor is free, and the camera's body mask covers a sector next
  // to the blind spot (toward the image's right: the robot's -y) and a blob
  // further out ahead: the sector is free floor of the footprint, not an
  // obstacle; the floor hidden behind the blob is unknown, not occupied.
  const CameraParameters params = test::baseParameters(15.0 / 17.0);
  const UnifiedCamera plain_cam(params);
  const FloorPlane floor = FloorPlane::of(plain_cam);
  const cv::Mat mask(plain_cam.imageSize(), CV_8U, cv::Scalar(255));
  cv::Mat body = cv::Mat::zeros(plain_cam.imageSize(), CV_8U);
  for (int y = 0; y < body.rows; ++y)
    for (int x = 0; x < body.cols; ++x) {
      cv::Vec2d p;
      if (!pixelToRobot(plain_cam, floor, {double(x), double(y)}, p)) continue;
      if (p[1] < -0.2 && std::abs(p[0]) < 0.3 && p[1] > -0.9) body.at<uchar>(y, x) = 255;  // beside the robot
      if (std::hypot(p[0] - 1.5, p[1]) < 0.2) body.at<uchar>(y, x) = 255;                  // a mast ahead
    }
  CameraParameters with_body = params;
  with_body.body_mask = body;
  const UnifiedCamera cam(with_body);
  const OccupancyGrid g = occupancyGrid(mask, cam, floor, {0.05, {120, 120}});
  int row, col;
  ASSERT_TRUE(g.cellOf({0.0, -0.7}, row, col));
  EXPECT_EQ(cell(g, row, col), OccupancyGrid::kFree);
  ASSERT_TRUE(g.cellOf({0.0, -1.2}, row, col));  // seen floor beyond the sector
  EXPECT_EQ(cell(g, row, col), OccupancyGrid::kFree);
  ASSERT_TRUE(g.cellOf({1.5, 0.0}, row, col));
  EXPECT_EQ(cell(g, row, col), OccupancyGrid::kUnknown);
  ASSERT_TRUE(g.cellOf({2.2, 0.0}, row, col));  // in the blob's shadow
  EXPECT_EQ(cell(g, row, col), OccupancyGrid::kUnknown);
  EXPECT_EQ(g.count(OccupancyGrid::kOccupied), 0);
  // The same pixels called not free in the mask, without a body mask, are
  // obstacles: the feet of the sector and of the blob are occupied.
  cv::Mat masked = mask.clone();
  masked.setTo(0, body);
  const OccupancyGrid hit = occupancyGrid(masked, plain_cam, floor, {0.05, {120, 120}});
  EXPECT_TRUE(occupiedNear(hit, {1.3, 0.0}, 0.08));
  EXPECT_TRUE(occupiedNear(hit, {0.0, -0.35}, 0.1));
  EXPECT_FALSE(occupiedNear(hit, {0.0, 0.35}, 0.1));
}

namespace {

// Signed distances [m] in the sphere frame's floor coordinates (x, y).
double sdBox(const cv::Vec2d& p, double x0, double y0, double x1, double y1) {
  const double dx = std::max(x0 - p[0], p[0] - x1), dy = std::max(y0 - p[1], p[1] - y1);
  if (dx <= 0 && dy <= 0) return std::max(dx, dy);
  return std::hypot(std::max(dx, 0.0), std::max(dy, 0.0));
}

// An obstacle's footprint on the floor: a disc, or a polygon (boxes are
// four-cornered polygons).
struct Footprint {
  bool disc = false;
  cv::Vec2d centre;
  double radius = 0.0;
  std::vector<cv::Vec2d> corners;

  static Footprint of(const nlohmann::json& o) {
    Footprint f;
    if (o[0] == "disc") {
      f.disc = true;
      f.centre = {o[1].get<double>(), o[2].get<double>()};
      f.radius = o[3];
    } else if (o[0] == "box") {
      const double x0 = o[1], y0 = o[2], x1 = o[3], y1 = o[4];
      f.corners = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
    } else {
      for (const auto& q : o[1]) f.corners.emplace_back(q[0].get<double>(), q[1].get<double>());
    }
    return f;
  }
  // Signed distance [m]: negative inside.
  double sd(const cv::Vec2d& p) const {
    if (disc) return cv::norm(p - centre) - radius;
    double best = INFINITY;
    bool in = false;
    for (size_t k = 0, n = corners.size(); k < n; ++k) {
      const cv::Vec2d a = corners[k], b = corners[(k + 1) % n], ab = b - a;
      const double t = std::clamp((p - a).dot(ab) / ab.dot(ab), 0.0, 1.0);
      best = std::min(best, cv::norm(p - (a + t * ab)));
      if ((a[1] > p[1]) != (b[1] > p[1]) && p[0] < a[0] + (p[1] - a[1]) / (b[1] - a[1]) * ab[0]) in = !in;
    }
    return in ? -best : best;
  }
  // The points where the half-lines from the origin that graze it touch it.
  std::vector<cv::Vec2d> grazingPoints() const {
    if (disc) {
      const double dist = cv::norm(centre), half = std::asin(radius / dist);
      const double tangent = std::sqrt(dist * dist - radius * radius), bearing = std::atan2(centre[1], centre[0]);
      return {tangent * cv::Vec2d(std::cos(bearing - half), std::sin(bearing - half)),
              tangent * cv::Vec2d(std::cos(bearing + half), std::sin(bearing + half))};
    }
    cv::Vec2d mean(0, 0);
    for (const auto& q : corners) mean += q * (1.0 / corners.size());
    const double centre_bearing = std::atan2(mean[1], mean[0]);
    cv::Vec2d lo, hi;
    double a_lo = INFINITY, a_hi = -INFINITY;
    for (const cv::Vec2d& q : corners) {
      const double a = std::remainder(std::atan2(q[1], q[0]) - centre_bearing, 2 * CV_PI);
      if (a < a_lo) a_lo = a, lo = q;
      if (a > a_hi) a_hi = a, hi = q;
    }
    return {lo, hi};
  }
};

// A scene's floor from its JSON, in the sphere frame's floor coordinates.
struct SceneFloor {
  std::vector<std::array<double, 4>> free_rects;
  std::vector<Footprint> obstacles;

  // Negative on the free floor, 0 on its outline, positive elsewhere; a
  // 1-Lipschitz bound of the exact signed distance, exact on the outline.
  double sdFree(const cv::Vec2d& p) const {
    double in_rects = INFINITY, in_obstacles = INFINITY;
    for (const auto& r : free_rects) in_rects = std::min(in_rects, sdBox(p, r[0], r[1], r[2], r[3]));
    for (const auto& o : obstacles) in_obstacles = std::min(in_obstacles, o.sd(p));
    return std::max(in_rects, -in_obstacles);
  }
  // The distance from p to the edges of the obstacles' shadows: the
  // half-lines from the robot's foot (the origin) that graze an obstacle,
  // from the grazing point outward. A ray that grazes an obstacle meets its
  // image's edge, a pixel wide, anywhere along them.
  double shadowEdgeDistance(const cv::Vec2d& p) const {
    double best = INFINITY;
    for (const auto& o : obstacles)
      for (const cv::Vec2d& from : o.grazingPoints()) {
        const double len = cv::norm(from);
        const cv::Vec2d d = from / len;
        best = std::min(best, cv::norm(p - std::max(len, p.dot(d)) * d));
      }
    return best;
  }
  // Whether an obstacle hides floor point p from the foot of the viewpoint.
  bool hidden(const cv::Vec2d& p) const {
    const int n = std::max(2, int(cv::norm(p) / 0.005));
    for (int k = 1; k < n; ++k)
      for (const auto& o : obstacles)
        if (o.sd(p * (double(k) / n)) < 0) return true;
    return false;
  }
};

}  // namespace

struct LabelScene {
  const char* path;   // below data/scenes, without extension
  double resolution;  // [m]
  bool body;          // NAME_body.png is the camera's body mask
  bool shadows;       // free floor lies hidden behind obstacles
};

void PrintTo(const LabelScene& s, std::ostream* os) { *os << s.path; }

class OccupancyOfLabel : public ::testing::TestWithParam<LabelScene> {};

TEST_P(OccupancyOfLabel, AgreesWithTheSceneFloor) {
  // The exact label of a ray-traced scene and the floor geometry its JSON
  // gives (free rectangles, obstacle footprints, in metres of the sphere
  // frame): free cells hold free floor, occupied cells the free floor's
  // outline, the first non-free floor point along each ray from the robot
  // is occupied, and free floor hidden behind an obstacle is unknown.
  const LabelScene scene_case = GetParam();
  const std::string name = scene_case.path, base = kScenes + name;
  CameraParameters params = readCalibration(base + ".yaml").parameters();
  if (scene_case.body) {
    params.body_mask = cv::imread(base + "_body.png", cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(params.body_mask.empty());
  }
  const UnifiedCamera cam(params);
  const cv::Mat label = cv::imread(base + "_label.png", cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(label.empty());
  std::ifstream in(base + ".json");
  const nlohmann::json scene = nlohmann::json::parse(in);
  SceneFloor sf;
  for (const auto& r : scene["free_rectangles"]) sf.free_rects.push_back({r[0], r[1], r[2], r[3]});
  for (const auto& o : scene["obstacle_footprints"]) sf.obstacles.push_back(Footprint::of(o));

  const FloorPlane floor = FloorPlane::of(cam, 1e3);
  const RobotFrame frame = RobotFrame::of(cam, floor);
  const double r = scene_case.resolution;
  // The footprint unknown: what is free has been seen free. (The default,
  // free footprint is checked below.)
  OccupancyOptions options{r, {200, 200}, OccupancyGrid::kUnknown};
  const OccupancyGrid g = occupancyGrid(label, cam, floor, options);
  const auto sphereXY = [&](const cv::Point2d& robot) {
    const cv::Vec3d X = frame.toSphere({robot.x, robot.y, 0.0});
    return cv::Vec2d(X[0], X[1]);
  };
  // The label is exact to about a pixel: 2 pixels of floor, plus the cell.
  const auto tolerance = [&](const cv::Point2d& robot) {
    return r / std::sqrt(2.0) + 2.0 * pixelSize(cam, floor, {robot.x, robot.y});
  };
  const double reach = 0.8 * 100 * r;  // well inside the grid
  int n_free = 0, n_occupied = 0, n_shadow = 0;
  for (int i = 0; i < g.cells.rows; ++i)
    for (int j = 0; j < g.cells.cols; ++j) {
      const cv::Point2d c = g.cellCentre(i, j);
      const double sd = sf.sdFree(sphereXY(c)), t = tolerance(c);
      const signed char v = cell(g, i, j);
      if (v == OccupancyGrid::kFree) {
        ++n_free;
        EXPECT_LE(sd, t) << name << " free cell " << i << "," << j;
      } else if (v == OccupancyGrid::kOccupied) {
        ++n_occupied;
        EXPECT_LE(std::min(std::abs(sd), sf.shadowEdgeDistance(sphereXY(c))), t)
            << name << " occupied cell " << i << "," << j;
      }
      // Free floor whose whole cell is hidden behind an obstacle: unknown.
      if (sd < -t && cv::norm(c) < reach) {
        bool all_hidden = true;
        for (const cv::Point2d& d : {cv::Point2d(0, 0), cv::Point2d(-0.5, -0.5), cv::Point2d(0.5, -0.5),
                                     cv::Point2d(-0.5, 0.5), cv::Point2d(0.5, 0.5)})
          all_hidden = all_hidden && sf.hidden(sphereXY(c + d * r));
        if (all_hidden) {
          ++n_shadow;
          EXPECT_EQ(v, OccupancyGrid::kUnknown) << name << " hidden cell " << i << "," << j;
        }
      }
    }
  EXPECT_GT(n_free, 1000);
  EXPECT_GT(n_occupied, 100);
  if (scene_case.shadows) EXPECT_GT(n_shadow, 20);
  // Along each ray from the robot, the first point off the free floor is
  // the foot of an obstacle (or of a wall, or the floor's edge): an
  // occupied cell lies within the tolerance of it, where the camera sees
  // it and nothing of the robot's body is in the way.
  const cv::Mat footprint = cam.footprintMask();
  int rays = 0;
  for (int k = 0; k < 360; ++k) {
    const cv::Point2d d(std::cos(k * CV_PI / 180), std::sin(k * CV_PI / 180));
    bool leaving = true, blocked = false;  // still in the footprint about the robot; the body in the way
    double rho = 0.0;
    cv::Vec2d u;
    for (; rho < reach; rho += r / 25) {
      if (!robotToPixel(cam, floor, {d.x * rho, d.y * rho}, u)) break;
      const int px = cvRound(u[0]), py = cvRound(u[1]);
      const bool foot_px = px >= 0 && py >= 0 && px < footprint.cols && py < footprint.rows && footprint.at<uchar>(py, px);
      if (foot_px) {
        if (!leaving) blocked = true;
        if (blocked) break;
        continue;
      }
      leaving = false;
      if (sf.sdFree(sphereXY(d * rho)) >= 0) break;
    }
    const cv::Point2d foot = d * rho;
    int row, col;
    if (blocked || leaving || rho >= reach || !g.cellOf(foot, row, col) ||
        pixelSize(cam, floor, {foot.x, foot.y}) > 2 * r || !robotToPixel(cam, floor, {foot.x, foot.y}, u) ||
        cam.radius({u[0], u[1]}) > cam.effectiveRimRadius() - 2.0)
      continue;
    ++rays;
    const double t = tolerance(foot) + r / std::sqrt(2.0);
    bool found = false;
    for (int i = 0; i < g.cells.rows && !found; ++i)
      for (int j = 0; j < g.cells.cols && !found; ++j)
        found = cell(g, i, j) == OccupancyGrid::kOccupied && cv::norm(g.cellCentre(i, j) - foot) <= t;
    EXPECT_TRUE(found) << name << " no occupied cell near the foot " << foot << " at " << k << " deg";
  }
  EXPECT_GT(rays, 90);
  // With the footprint free (the default), the cells that change are the
  // footprint's: unknown before, free now, the robot's own among them.
  options.footprint = OccupancyGrid::kFree;
  const OccupancyGrid with_footprint = occupancyGrid(label, cam, floor, options);
  int changed = 0;
  for (int i = 0; i < g.cells.rows; ++i)
    for (int j = 0; j < g.cells.cols; ++j)
      if (cell(g, i, j) != cell(with_footprint, i, j)) {
        ++changed;
        EXPECT_EQ(cell(g, i, j), OccupancyGrid::kUnknown);
        EXPECT_EQ(cell(with_footprint, i, j), OccupancyGrid::kFree);
      }
  int r0, c0;
  ASSERT_TRUE(g.cellOf({0.0, 0.0}, r0, c0));
  EXPECT_EQ(cell(g, r0, c0), OccupancyGrid::kUnknown);
  EXPECT_EQ(cell(with_footprint, r0, c0), OccupancyGrid::kFree);
  EXPECT_GT(changed, 0);
}

INSTANTIATE_TEST_SUITE_P(
    Scenes, OccupancyOfLabel,
    ::testing::Values(LabelScene{"corridor_indoor_hyperbolic", 0.05, false, false},
                      LabelScene{"crossroads_outdoor_parabolic", 0.05, false, false},
                      LabelScene{"obstacles_indoor_parabolic", 0.05, false, true},
                      LabelScene{"obstacles_outdoor_hyperbolic", 0.05, false, true},
                      // with the robot's body: an AGV's chassis, mast and cables; a car's roof and bonnet
                      // (the trees are beyond the road's verges); a table-top robot's rig
                      LabelScene{"evaluation/factory_agv_body", 0.05, true, true},
                      LabelScene{"evaluation/vehicle_body_road", 0.1, true, false},
                      LabelScene{"evaluation/tabletop_felt_grey", 0.01, true, true}),
    [](const ::testing::TestParamInfo<LabelScene>& info) {
      std::string n = info.param.path;
      return n.substr(n.find_last_of('/') + 1);
    });

TEST(OccupancyFiles, MapServerBytes) {
  // A 3 x 2 grid written as map_server reads it: the PGM's first row is
  // the grid's last (map_server puts the image's lower-left corner at the
  // origin), 254 free, 0 occupied, 205 unknown.
  OccupancyGrid g;
  g.resolution = 0.05;
  g.origin = {-0.075, -0.05};
  g.cells = (cv::Mat_<signed char>(2, 3) << 0, 100, -1, -1, 0, 0);
  const std::string pgm = occupancyPgm(g);
  const std::string header = "P5\n# CREATOR: libcatageo 0.05 m/pix\n3 2\n255\n";
  ASSERT_EQ(pgm.size(), header.size() + 6);
  EXPECT_EQ(pgm.substr(0, header.size()), header);
  EXPECT_EQ(pgm.substr(header.size()), std::string("\xCD\xFE\xFE\xFE\x00\xCD", 6));
  EXPECT_EQ(occupancyYaml(g, "map.pgm"),
            "image: map.pgm\nmode: trinary\nresolution: 0.05\norigin: [-0.075, -0.05, 0]\nnegate: 0\n"
            "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  EXPECT_EQ(occupancyYaml(g, "my map: 1.pgm").substr(0, 24), "image: \"my map: 1.pgm\"\nm");
  // map_server's trinary rule, p = (255 - value) / 255: free below
  // free_thresh, occupied above occupied_thresh, unknown between.
  EXPECT_LT((255 - 254) / 255.0, 0.196);
  EXPECT_GT((255 - 0) / 255.0, 0.65);
  EXPECT_GT((255 - 205) / 255.0, 0.196);
  EXPECT_LT((255 - 205) / 255.0, 0.65);
  // OpenCV's PGM reader sees the same picture.
  const cv::Mat img = cv::imdecode(std::vector<uchar>(pgm.begin(), pgm.end()), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(img.size(), cv::Size(3, 2));
  EXPECT_EQ(img.at<uchar>(0, 0), 205);
  EXPECT_EQ(img.at<uchar>(1, 1), 0);
}

TEST(OccupancyFiles, WritesYamlAndPgmBesideIt) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("catageo_occ_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  OccupancyGrid g;
  g.resolution = 0.1;
  g.origin = {-0.1, -0.1};
  g.cells = cv::Mat(2, 2, CV_8S, cv::Scalar(0));
  const std::string yaml = (dir / "m.yaml").string();
  EXPECT_EQ(occupancyImagePath(yaml), (dir / "m.pgm").string());
  EXPECT_EQ(occupancyImagePath("a/b.yml"), "a/b.pgm");
  EXPECT_EQ(occupancyImagePath("map"), "map.pgm");
  writeOccupancyMap(yaml, g, false);
  EXPECT_EQ(readFile(yaml), occupancyYaml(g, "m.pgm"));
  EXPECT_EQ(readFile((dir / "m.pgm").string()), occupancyPgm(g));
  // Without overwrite an existing map is refused and left as it was; with
  // it, both files are replaced.
  OccupancyGrid g2 = g;
  g2.cells = cv::Mat(2, 2, CV_8S, cv::Scalar(100));
  EXPECT_THROW(writeOccupancyMap(yaml, g2, false), IoError);
  EXPECT_EQ(readFile((dir / "m.pgm").string()), occupancyPgm(g));
  std::filesystem::remove(yaml);
  EXPECT_THROW(writeOccupancyMap(yaml, g2, false), IoError);  // the PGM alone is still there
  EXPECT_FALSE(std::filesystem::exists(yaml));
  writeOccupancyMap(yaml, g2, true);
  EXPECT_EQ(readFile((dir / "m.pgm").string()), occupancyPgm(g2));
  EXPECT_THROW(writeOccupancyMap("-", g2), IoError);
  // A YAML that cannot be written leaves no new PGM behind.
  const std::string bad = (dir / "m2.yaml").string();
  std::filesystem::create_directories(bad);  // a directory where the YAML goes
  EXPECT_THROW(writeOccupancyMap(bad, g2), IoError);
  EXPECT_FALSE(std::filesystem::exists(dir / "m2.pgm"));
  std::filesystem::remove_all(dir);
}

TEST(Occupancy, BadInputIsRefused) {
  const UnifiedCamera cam(test::baseParameters(1.0));
  const FloorPlane floor = FloorPlane::of(cam);
  const cv::Mat mask(cam.imageSize(), CV_8U, cv::Scalar(255));
  EXPECT_THROW(occupancyGrid(mask, cam, floor, {0.0, {10, 10}}), InvalidArgument);
  EXPECT_THROW(occupancyGrid(mask, cam, floor, {NAN, {10, 10}}), InvalidArgument);
  EXPECT_THROW(occupancyGrid(mask, cam, floor, {0.05, {0, 10}}), InvalidArgument);
  EXPECT_THROW(occupancyGrid(mask, cam, floor, {0.05, {20000, 10}}), InvalidArgument);
  EXPECT_THROW(occupancyGrid(cv::Mat(10, 10, CV_8U), cam, floor), DataError);
  EXPECT_THROW(occupancyGrid(cv::Mat(cam.imageSize(), CV_8UC3), cam, floor), DataError);
  FloorPlane no_height = floor;
  no_height.height = 0.0;
  EXPECT_THROW(occupancyGrid(mask, cam, no_height), InvalidArgument);
  OccupancyGrid empty;
  EXPECT_THROW(occupancyPgm(empty), InvalidArgument);
}

TEST(Occupancy, TheFootprintJoinsTheFreeSpaceAsAClosingOfTheWholeImageWould) {
  // The join made near the footprint only, against its definition on the
  // whole image: free | footprint, with the closing (disc of radius 3) of
  // that union kept within 6 px of the footprint. Random speckled free
  // space around footprints in the middle, at an edge and in a corner.
  auto reference = [](const cv::Mat& free, const cv::Mat& footprint) {
    cv::Mat region = free | footprint;
    const cv::Mat disc = cv::getStructuringElement(cv::MORPH_ELLIPSE, {7, 7});
    cv::Mat closed, near;
    cv::morphologyEx(region, closed, cv::MORPH_CLOSE, disc, {-1, -1}, 1, cv::BORDER_CONSTANT, 0);
    cv::dilate(footprint, near, disc, {-1, -1}, 2, cv::BORDER_CONSTANT, 0);
    return cv::Mat(region | (closed & near));
  };
  cv::RNG rng(17);
  for (const cv::Point c : {cv::Point(200, 150), cv::Point(3, 140), cv::Point(396, 296), cv::Point(60, 2)}) {
    cv::Mat noise(300, 400, CV_8U), free;
    rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
    free = noise > 150;  // speckle: many gaps of every width
    cv::Mat footprint = cv::Mat::zeros(free.size(), CV_8U);
    cv::ellipse(footprint, c, {25, 14}, 30.0, 0.0, 360.0, cv::Scalar(255), -1);
    const cv::Mat got = catageo::detail::joinFootprint(free, footprint), want = reference(free, footprint);
    EXPECT_EQ(cv::norm(got, want, cv::NORM_INF), 0.0) << "footprint at " << c;
    EXPECT_GT(cv::countNonZero(got), cv::countNonZero(free | footprint)) << "nothing closed at " << c;
  }
  const cv::Mat free = cv::Mat::ones(50, 60, CV_8U) * 255, none = cv::Mat::zeros(50, 60, CV_8U);
  EXPECT_EQ(cv::norm(catageo::detail::joinFootprint(free, none), free, cv::NORM_INF), 0.0);
}
