// SPDX-License-Identifier: GPL-3.0-or-later
#include <catageo/metric.hpp>
#include <catageo/planning.hpp>

#include "footprint.hpp"
#include "nearest.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <mutex>
#include <cmath>
#include <sstream>

namespace catageo {

const char* toString(PathMetric metric) {
  switch (metric) {
    case PathMetric::Riemannian: return "riemannian";
    case PathMetric::Sphere: return "sphere";
    case PathMetric::Floor: return "floor";
    case PathMetric::Euclidean: return "euclidean";
  }
  return "unknown";
}

PlanningError::PlanningError(Reason reason, const std::string& what) : Error(what), reason_(reason) {}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string describe(const cv::Point2d& p) {
  std::ostringstream os;
  os << "(" << p.x << ", " << p.y << ")";
  return os.str();
}

double sampleMax(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v)
    if (std::isfinite(x)) m = std::max(m, x);
  return m;
}

int metricIndex(PathMetric m) { return static_cast<int>(m); }

// The length of a polyline of unit rays: the sum of its great-circle arcs.
double sphereLength(const std::vector<cv::Vec3d>& rays) {
  double total = 0.0;
  for (size_t i = 1; i < rays.size(); ++i) {
    const cv::Vec3d& a = rays[i - 1];
    const cv::Vec3d& b = rays[i];
    const double arc = std::atan2(cv::norm(a.cross(b)), a.dot(b));  // accurate for small angles
    if (!std::isfinite(arc)) return INFINITY;
    total += arc;
  }
  return total;
}

// The length of a polyline of floor points [m].
double floorLength(const std::vector<cv::Vec3d>& points) {
  double total = 0.0;
  for (size_t i = 1; i < points.size(); ++i) {
    const double step = cv::norm(points[i] - points[i - 1]);
    if (!std::isfinite(step)) return INFINITY;
    total += step;
  }
  return total;
}

}  // namespace

// --- FreeSpaceMesh ------------------------------------------------------------

struct FreeSpaceMesh::Impl {
  UnifiedCamera camera;
  double floor_radius;
  bool has_floor;
  TriangleMesh mesh;
  double mesh_seconds = 0.0;
  // Per metric (indexed by PathMetric), made on first use.
  struct PerMetric {
    std::once_flag once;
    std::unique_ptr<FastMarching> solver;
    std::vector<double> clearance;
    // The boundary samples in the metric's ambient space (pixels, floor
    // metres, unit rays), for exact clearance at any point.
    detail::NearestPoints<2> plane;
    detail::NearestPoints<3> rays;
  };
  mutable PerMetric per[4];
  std::vector<cv::Point2d> boundary;  // the mesh's boundary edges sampled every half pixel

  // The ambient point of pixel u in metric m: false where there is none.
  bool ambient(PathMetric m, const cv::Point2d& u, std::array<double, 3>& a) const {
    if (m == PathMetric::Euclidean) {
      a = {u.x, u.y, 0.0};
      return true;
    }
    cv::Vec3d X;
    if (m == PathMetric::Floor) {
      if (!floorPoint(camera, floor_plane, {u.x, u.y}, X)) return false;
    } else if (!camera.lift({u.x, u.y}, X)) {
      return false;
    }
    a = {X[0], X[1], X[2]};
    return true;
  }
  FloorPlane floor_plane;

  Impl(const UnifiedCamera& c, double r) : camera(c), floor_radius(r), has_floor(c.parameters().floor_height > 0.0) {}

  MetricField metricOf(PathMetric m) const {
    switch (m) {
      case PathMetric::Sphere: return MetricField::sphere(camera);
      case PathMetric::Floor: return MetricField::floor(camera, FloorPlane::of(camera, floor_radius));
      default: return MetricField::euclidean();
    }
  }

  PerMetric& of(PathMetric m) const {
    PerMetric& p = per[metricIndex(m)];
    std::call_once(p.once, [&] {
      if (m == PathMetric::Floor && !has_floor)
        throw DataError("calibration", "floor_height", "missing: the floor metric needs the viewpoint's height");
      auto fm = std::make_unique<FastMarching>(mesh, metricOf(m));
      // The boundary where the metric is defined (for the floor: what lies
      // on the floor); with none of it, nothing to keep clear of.
      FastMarching f1(*fm);
      f1.addBoundarySources();
      try {
        f1.solve();
        p.clearance = f1.distances();
      } catch (const InvalidArgument&) {
        p.clearance.assign(mesh.vertexCount(), std::numeric_limits<double>::infinity());
      }
      p.solver = std::move(fm);
      std::vector<std::array<double, 2>> plane;
      std::vector<std::array<double, 3>> rays;
      for (const cv::Point2d& b : boundary) {
        std::array<double, 3> a;
        if (!ambient(m, b, a)) continue;
        if (m == PathMetric::Sphere)
          rays.push_back(a);
        else
          plane.push_back({a[0], a[1]});
      }
      p.plane = detail::NearestPoints<2>(std::move(plane));
      p.rays = detail::NearestPoints<3>(std::move(rays));
    });
    return p;
  }

  // The distance from u to the nearest boundary sample in metric m (the
  // shortest path to the complement is a straight segment, or a great
  // circle, that stays inside the free space until it gets there).
  double exactClearance(PathMetric m, const cv::Point2d& u) const {
    const PerMetric& p = of(m);
    std::array<double, 3> a;
    if (!ambient(m, u, a)) return kNaN;
    if (m == PathMetric::Sphere) return p.rays.empty() ? kNaN : fromSquared(m, p.rays.nearestSquared(a));
    return p.plane.empty() ? kNaN : fromSquared(m, p.plane.nearestSquared({a[0], a[1]}));
  }
  // The clearance from the squared ambient distance: on the sphere the
  // chord's angle, elsewhere the distance itself.
  static double fromSquared(PathMetric m, double squared) {
    return m == PathMetric::Sphere ? 2.0 * std::asin(std::min(1.0, 0.5 * std::sqrt(squared))) : std::sqrt(squared);
  }
  // exactClearance at each of `points`, the same values; consecutive
  // points near each other (a path) share their candidate boundary samples.
  std::vector<double> exactClearanceAlong(PathMetric m, const std::vector<cv::Point2d>& points) const {
    const PerMetric& p = of(m);
    std::vector<double> out(points.size(), kNaN);
    std::vector<size_t> at;  // the points with an ambient point
    std::vector<std::array<double, 2>> plane;
    std::vector<std::array<double, 3>> rays;
    for (size_t i = 0; i < points.size(); ++i) {
      std::array<double, 3> a;
      if (!ambient(m, points[i], a)) continue;
      at.push_back(i);
      if (m == PathMetric::Sphere)
        rays.push_back(a);
      else
        plane.push_back({a[0], a[1]});
    }
    std::vector<double> squared;
    if (m == PathMetric::Sphere) {
      if (p.rays.empty()) return out;
      p.rays.nearestSquaredAlong(rays, squared);
    } else {
      if (p.plane.empty()) return out;
      p.plane.nearestSquaredAlong(plane, squared);
    }
    for (size_t k = 0; k < at.size(); ++k) out[at[k]] = fromSquared(m, squared[k]);
    return out;
  }
};

FreeSpaceMesh::FreeSpaceMesh(cv::InputArray free_mask, const UnifiedCamera& camera, const CdtOptions& options,
                             double floor_radius)
    : impl_(std::make_unique<Impl>(camera, floor_radius)) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!(floor_radius > 0.0) || !std::isfinite(floor_radius))
    throw InvalidArgument("planning: floor_radius must be > 0 m");
  const cv::Mat m = free_mask.getMat();
  if (m.empty() || m.type() != CV_8U) throw DataError("mask", "", "the free-space mask must be CV_8U");
  if (m.size() != camera.imageSize())
    throw DataError("mask", "", "the mask size differs from the calibration's image size");
  // The robot's own footprint is free: the robot stands there, and a plan
  // from the robot starts inside it. Clearance is measured to the outline
  // of the whole, so never to the footprint.
  const cv::Mat extracted = (m != 0) & camera.domainMask();
  if (cv::countNonZero(extracted) == 0)
    throw PlanningError(PlanningError::Reason::EmptyFreeSpace, "the free space is empty");
  const cv::Mat free = detail::joinFootprint(extracted, camera.robotFootprint());
  try {
    impl_->mesh = meshFromMask(free, options);
  } catch (const SizeLimitError&) {
    throw;  // not a free-space problem
  } catch (const DataError&) {
    throw PlanningError(PlanningError::Reason::EmptyFreeSpace, "the free space has no region large enough to plan in");
  }
  if (impl_->has_floor) impl_->floor_plane = FloorPlane::of(camera, floor_radius);
  // The boundary edges (one triangle), sampled every half pixel.
  const TriangleMesh& mesh = impl_->mesh;
  for (int t = 0; t < static_cast<int>(mesh.triangleCount()); ++t)
    for (int e = 0; e < 3; ++e) {
      if (mesh.neighbour(t, e) >= 0) continue;
      const cv::Point2d a = mesh.vertices()[mesh.triangles()[t][e]];
      const cv::Point2d b = mesh.vertices()[mesh.triangles()[t][(e + 1) % 3]];
      const int n = std::max(1, static_cast<int>(std::ceil(2.0 * std::hypot(b.x - a.x, b.y - a.y))));
      for (int i = 0; i < n; ++i) impl_->boundary.push_back(a + (b - a) * (static_cast<double>(i) / n));
    }
  impl_->mesh_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

FreeSpaceMesh::~FreeSpaceMesh() = default;

const TriangleMesh& FreeSpaceMesh::mesh() const { return impl_->mesh; }
const UnifiedCamera& FreeSpaceMesh::camera() const { return impl_->camera; }
double FreeSpaceMesh::floorRadius() const { return impl_->floor_radius; }
bool FreeSpaceMesh::hasFloor() const { return impl_->has_floor; }
double FreeSpaceMesh::meshSeconds() const { return impl_->mesh_seconds; }

PathMetric FreeSpaceMesh::resolve(PathMetric metric) const {
  if (metric == PathMetric::Riemannian) return impl_->has_floor ? PathMetric::Floor : PathMetric::Sphere;
  return metric;
}

const std::vector<double>& FreeSpaceMesh::clearance(PathMetric metric) const {
  return impl_->of(resolve(metric)).clearance;
}

const FastMarching& FreeSpaceMesh::solver(PathMetric metric) const { return *impl_->of(resolve(metric)).solver; }

double FreeSpaceMesh::clearanceAt(const cv::Point2d& p, PathMetric metric) const {
  return impl_->exactClearance(resolve(metric), p);
}

std::vector<double> FreeSpaceMesh::clearanceAlong(const std::vector<cv::Point2d>& points, PathMetric metric) const {
  return impl_->exactClearanceAlong(resolve(metric), points);
}

// --- PathPlanner -------------------------------------------------------------

struct PathPlanner::Impl {
  std::shared_ptr<const FreeSpaceMesh> space;
  PlanningOptions options;
  PathMetric metric;
  const std::vector<double>* f1 = nullptr;        // planning metric
  const std::vector<double>* f1_floor = nullptr;  // metres, null without floor
  std::unique_ptr<FastMarching> f2;  // set up in G with speed W; plan() copies it
  double saturation = 0.0;
  bool uses_saturation_m = false;
  double setup_seconds = 0.0;

  const UnifiedCamera& camera() const { return space->camera(); }
  const TriangleMesh& mesh() const { return space->mesh(); }

  // The free point nearest to p (a vertex with positive clearance).
  cv::Point2d snap(const cv::Point2d& p) const {
    double best = INFINITY;
    cv::Point2d out = p;
    const auto& X = mesh().vertices();
    for (size_t v = 0; v < X.size(); ++v) {
      if (!((*f1)[v] > 0.0)) continue;
      const double d = std::hypot(X[v].x - p.x, X[v].y - p.y);
      if (d < best) {
        best = d;
        out = X[v];
      }
    }
    return out;
  }

  cv::Point2d checkFree(const cv::Point2d& p, bool is_start) const {
    const auto reason = is_start ? PlanningError::Reason::StartNotFree : PlanningError::Reason::GoalNotFree;
    const std::string what = std::string(is_start ? "start " : "goal ") + describe(p);
    const cv::Size s = camera().imageSize();
    if (!(p.x >= 0 && p.y >= 0 && p.x <= s.width - 1.0 && p.y <= s.height - 1.0) && !options.snap)
      throw PlanningError(reason, what + " is outside the image");
    const MeshLocation loc = mesh().locate(p);
    if (!loc.inside() && !options.snap && !camera().inMirror(p))
      throw PlanningError(reason, what + " is outside the mirror");
    if (metric == PathMetric::Floor && !options.snap) {
      cv::Vec3d X;
      if (!floorPoint(camera(), FloorPlane::of(camera(), space->floorRadius()), {p.x, p.y}, X))
        throw PlanningError(PlanningError::Reason::BeyondHorizon,
                            what + " is beyond the floor horizon: the floor metric is undefined there");
    }
    if (loc.inside()) return p;
    if (options.snap) return snap(p);
    throw PlanningError(reason, what + " is not in the free space (an obstacle)");
  }
};

PathPlanner::PathPlanner(cv::InputArray free_mask, const UnifiedCamera& camera, const PlanningOptions& o)
    : PathPlanner(std::make_shared<const FreeSpaceMesh>(free_mask, camera, o.mesh, o.floor_radius), o) {}

PathPlanner::PathPlanner(std::shared_ptr<const FreeSpaceMesh> space, const PlanningOptions& o)
    : impl_(std::make_unique<Impl>()) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!space) throw InvalidArgument("planning: no free-space mesh");
  if (!(o.min_speed > 0.0 && o.min_speed <= 1.0))
    throw InvalidArgument("planning: min_speed must be in (0, 1]");
  if (!(o.saturation >= 0.0) || !std::isfinite(o.saturation))
    throw InvalidArgument("planning: saturation must be >= 0 (0 = automatic)");
  Impl& d = *impl_;
  d.space = std::move(space);
  d.options = o;
  d.metric = d.space->resolve(o.metric);
  if (d.metric == PathMetric::Floor && !d.space->hasFloor())
    throw DataError("calibration", "floor_height", "missing: the floor metric needs the viewpoint's height");

  // F1: the distance from the free-space boundary.
  d.f1 = &d.space->clearance(d.metric);
  if (d.space->hasFloor()) d.f1_floor = &d.space->clearance(PathMetric::Floor);
  if (!(o.saturation_m >= 0.0) || !std::isfinite(o.saturation_m))
    throw InvalidArgument("planning: saturation_m must be >= 0 m (0 = saturation)");
  if (!(o.max_speed > 0.0) || !std::isfinite(o.max_speed)) throw InvalidArgument("planning: max_speed must be > 0 m/s");
  if (!(o.step_m > 0.0) || !std::isfinite(o.step_m)) throw InvalidArgument("planning: step_m must be > 0 m");
  d.uses_saturation_m = d.metric == PathMetric::Floor && o.saturation_m > 0.0;
  d.saturation = d.uses_saturation_m ? o.saturation_m : o.saturation > 0.0 ? o.saturation : sampleMax(*d.f1);
  if (!(d.saturation > 0.0))
    throw PlanningError(PlanningError::Reason::EmptyFreeSpace, "the free space has no interior");

  // W = clamp(F1 / F1_sat, w_min, 1) per vertex, and G2 = G / W^2.
  std::vector<double> speed(d.f1->size());
  for (size_t v = 0; v < speed.size(); ++v) {
    const double f = (*d.f1)[v];
    speed[v] = std::isfinite(f) ? std::clamp(f / d.saturation, o.min_speed, 1.0) : o.min_speed;
  }
  d.f2 = std::make_unique<FastMarching>(d.space->solver(d.metric));
  d.f2->setVertexSpeed(speed);
  d.setup_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

PathPlanner::~PathPlanner() = default;
PathPlanner::PathPlanner(PathPlanner&&) noexcept = default;
PathPlanner& PathPlanner::operator=(PathPlanner&&) noexcept = default;

const TriangleMesh& PathPlanner::mesh() const { return impl_->mesh(); }
const std::shared_ptr<const FreeSpaceMesh>& PathPlanner::space() const { return impl_->space; }
PathMetric PathPlanner::metric() const { return impl_->metric; }
double PathPlanner::saturation() const { return impl_->saturation; }
double PathPlanner::setupSeconds() const { return impl_->setup_seconds; }

cv::Mat PathPlanner::clearanceMap() const { return impl_->mesh().rasterize(*impl_->f1, impl_->camera().imageSize()); }

cv::Mat PathPlanner::floorClearanceMap() const {
  if (!impl_->f1_floor) return {};
  return impl_->mesh().rasterize(*impl_->f1_floor, impl_->camera().imageSize());
}

namespace {

// The path in the robot frame, resampled every step_m metres of floor,
// with poses, clearance and speed at each sample.
template <class Impl, class SpeedOf>
void resampleForControllers(PlannedPath& out, const Impl& d, const FloorPlane& floor, SpeedOf speedOf) {
  const UnifiedCamera& cam = d.camera();
  const RobotFrame frame = RobotFrame::of(cam, floor);
  // The path's points with a floor point, and their distance along it.
  std::vector<cv::Point2d> px;
  std::vector<cv::Vec2d> xy;
  std::vector<double> s;
  for (size_t i = 0; i < out.pixels.size(); ++i) {
    if (!std::isfinite(out.floor[i][0])) continue;
    const cv::Vec3d r = frame.toRobot(out.floor[i]);
    const cv::Vec2d q(r[0], r[1]);
    s.push_back(xy.empty() ? 0.0 : s.back() + cv::norm(q - xy.back()));
    xy.push_back(q);
    px.push_back(out.pixels[i]);
  }
  if (xy.size() < 2) return;
  const double total = s.back(), step = d.options.step_m;
  const int n = std::max(1, static_cast<int>(std::ceil(total / step - 1e-9)));
  size_t k = 0;
  std::vector<cv::Point2d> samples;
  for (int i = 0; i <= n; ++i) {
    const double si = std::min(total, i * step);
    while (k + 2 < s.size() && s[k + 1] < si) ++k;
    const double span = s[k + 1] - s[k];
    const double t = span > 0.0 ? std::clamp((si - s[k]) / span, 0.0, 1.0) : 0.0;
    out.path_m.push_back(xy[k] + (xy[k + 1] - xy[k]) * t);
    samples.push_back(px[k] + (px[k + 1] - px[k]) * t);
    out.s_m.push_back(si);
  }
  out.clearance_along_m = d.space->clearanceAlong(samples, PathMetric::Floor);
  const std::vector<double> c =
      d.metric == PathMetric::Floor ? out.clearance_along_m : d.space->clearanceAlong(samples, d.metric);
  for (double ci : c) out.velocity_mps.push_back(d.options.max_speed * speedOf(ci));
  for (size_t i = 0; i < out.path_m.size(); ++i) {
    const cv::Vec2d a = out.path_m[i > 0 && i + 1 == out.path_m.size() ? i - 1 : i];
    const cv::Vec2d b = out.path_m[i > 0 && i + 1 == out.path_m.size() ? i : i + 1];
    const double yaw = out.path_m.size() > 1 ? std::atan2(b[1] - a[1], b[0] - a[0]) : 0.0;
    out.poses.emplace_back(out.path_m[i][0], out.path_m[i][1], yaw);
  }
}

}  // namespace

PlannedPath PathPlanner::plan(const cv::Point2d& startIn, const cv::Point2d& goalIn,
                              cv::OutputArray potential) const {
  const Impl& d = *impl_;
  const auto t0 = std::chrono::steady_clock::now();
  PlannedPath out;
  out.metric = d.metric;
  out.saturation = d.saturation;
  out.start = d.checkFree(startIn, true);
  out.goal = d.checkFree(goalIn, false);
  const UnifiedCamera& cam = d.camera();

  // F2 from the goal, in this call's own solver (the set-up is shared);
  // only as far as the start unless the whole potential is wanted.
  FastMarching f2(*d.f2);
  f2.addSourcePoint(out.goal);
  FastMarchingOptions fo;
  if (!potential.needed()) fo.target = out.start;
  f2.solve(fo);
  if (!std::isfinite(f2.distanceAt(out.start)))
    throw PlanningError(PlanningError::Reason::NotConnected,
                        "start " + describe(out.start) + " and goal " + describe(out.goal) +
                            " are in parts of the free space that do not connect");
  if (potential.needed()) f2.raster(cam.imageSize()).copyTo(potential);
  std::vector<cv::Point2d> path;
  try {
    path = f2.backtrack(out.start, d.options.backtrack);
  } catch (const GeodesicError& e) {
    throw PlanningError(PlanningError::Reason::PathFailed, e.what());
  }
  out.pixels = path;

  // Evaluation along the path.
  const size_t n = path.size();
  out.arc_length.assign(n, 0.0);
  for (size_t i = 1; i < n; ++i)
    out.arc_length[i] = out.arc_length[i - 1] + std::hypot(path[i].x - path[i - 1].x, path[i].y - path[i - 1].y);
  out.length_px = n ? out.arc_length.back() : 0.0;
  if (out.length_px > 0)
    for (double& a : out.arc_length) a /= out.length_px;
  const bool has_floor = d.space->hasFloor();
  const FloorPlane floor = has_floor ? FloorPlane::of(cam, d.space->floorRadius()) : FloorPlane{};
  for (const cv::Point2d& p : path) {
    cv::Vec3d s, X;
    out.sphere.push_back(cam.lift({p.x, p.y}, s) ? s : cv::Vec3d(kNaN, kNaN, kNaN));
    if (has_floor) out.floor.push_back(floorPoint(cam, floor, {p.x, p.y}, X) ? X : cv::Vec3d(kNaN, kNaN, kNaN));
  }
  // Lengths from the lifted points: the sphere's and the floor's own
  // distances between consecutive points (the path's points are a pixel
  // or less apart, where chord and arc agree to about 1e-6), at no metric
  // evaluation. A point without a ray or floor point makes it infinite, as
  // metricLength does.
  out.length_rad = sphereLength(out.sphere);
  if (has_floor) out.length_m = floorLength(out.floor);

  auto along = [&](PathMetric m, std::vector<double>& values, double& lo, double& mean) {
    values = d.space->clearanceAlong(path, m);
    double sum = 0.0;
    size_t k = 0;
    lo = INFINITY;
    for (const double v : values) {
      if (std::isfinite(v)) {
        lo = std::min(lo, v);
        sum += v;
        ++k;
      }
    }
    mean = k ? sum / k : kNaN;
    if (!k) lo = kNaN;
  };
  along(d.metric, out.clearance, out.min_clearance, out.mean_clearance);
  if (d.f1_floor && d.metric == PathMetric::Floor) {  // the same queries
    out.clearance_m = out.clearance;
    out.min_clearance_m = out.min_clearance;
    out.mean_clearance_m = out.mean_clearance;
  } else if (d.f1_floor) {
    along(PathMetric::Floor, out.clearance_m, out.min_clearance_m, out.mean_clearance_m);
  }
  auto speedOf = [&](double c) {
    return std::isfinite(c) ? std::clamp(c / d.saturation, d.options.min_speed, 1.0) : d.options.min_speed;
  };
  for (double c : out.clearance) out.speed.push_back(speedOf(c));
  if (d.uses_saturation_m) out.saturation_m = d.saturation;
  if (has_floor) resampleForControllers(out, d, floor, speedOf);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

PlannedPath planPath(cv::InputArray free_mask, const UnifiedCamera& camera, const cv::Point2d& start,
                     const cv::Point2d& goal, const PlanningOptions& options) {
  return PathPlanner(free_mask, camera, options).plan(start, goal);
}

}  // namespace catageo
