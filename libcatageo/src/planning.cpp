// SPDX-License-Identifier: GPL-3.0-or-later
#include <catageo/metric.hpp>
#include <catageo/planning.hpp>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <mutex>
#include <cmath>
#include <sstream>

namespace catageo {

const char* toString(PathMetric metric) {
  switch (metric) {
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

MetricField metricOf(PathMetric m, const UnifiedCamera& cam, double floor_radius) {
  switch (m) {
    case PathMetric::Sphere: return MetricField::sphere(cam);
    case PathMetric::Floor: return MetricField::floor(cam, FloorPlane::of(cam, floor_radius));
    case PathMetric::Euclidean: break;
  }
  return MetricField::euclidean();
}

double sampleMax(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v)
    if (std::isfinite(x)) m = std::max(m, x);
  return m;
}

}  // namespace

struct PathPlanner::Impl {
  UnifiedCamera camera;
  PlanningOptions options;
  TriangleMesh mesh;
  std::vector<double> f1;        // planning metric
  std::vector<double> f1_floor;  // metres, empty without floor
  cv::Mat speed;                 // CV_64F per pixel
  std::unique_ptr<FastMarching> f2;  // solver of G / W^2, one goal at a time
  mutable std::mutex f2_mutex;       // plan() is const and may be called concurrently
  double saturation = 0.0;
  double setup_seconds = 0.0;
  bool has_floor = false;

  Impl(const UnifiedCamera& c, const PlanningOptions& o) : camera(c), options(o) {}

  // The free point nearest to p (a vertex with positive clearance).
  cv::Point2d snap(const cv::Point2d& p) const {
    double best = INFINITY;
    cv::Point2d out = p;
    const auto& X = mesh.vertices();
    for (size_t v = 0; v < X.size(); ++v) {
      if (!(f1[v] > 0.0)) continue;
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
    const cv::Size s = camera.imageSize();
    if (!(p.x >= 0 && p.y >= 0 && p.x <= s.width - 1.0 && p.y <= s.height - 1.0) && !options.snap)
      throw PlanningError(reason, what + " is outside the image");
    if (camera.radius(p) <= camera.parameters().blind_radius && !options.snap)
      throw PlanningError(reason, what + " is in the central blind spot");
    const MeshLocation loc = mesh.locate(p);
    if (loc.inside()) return p;
    if (options.snap) return snap(p);
    if (!camera.inMirror(p)) throw PlanningError(reason, what + " is outside the mirror");
    throw PlanningError(reason, what + " is not in the free space (an obstacle)");
  }
};

PathPlanner::PathPlanner(cv::InputArray free_mask, const UnifiedCamera& camera, const PlanningOptions& o)
    : impl_(std::make_unique<Impl>(camera, o)) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!(o.min_speed > 0.0 && o.min_speed <= 1.0))
    throw InvalidArgument("planning: min_speed must be in (0, 1]");
  if (!(o.saturation >= 0.0) || !std::isfinite(o.saturation))
    throw InvalidArgument("planning: saturation must be >= 0 (0 = automatic)");
  const cv::Mat m = free_mask.getMat();
  if (m.empty() || m.type() != CV_8U) throw DataError("mask", "", "the free-space mask must be CV_8U");
  if (m.size() != camera.imageSize())
    throw DataError("mask", "", "the mask size differs from the calibration's image size");
  Impl& d = *impl_;
  d.has_floor = camera.parameters().floor_height > 0.0;
  if (o.metric == PathMetric::Floor && !d.has_floor)
    throw DataError("calibration", "floor_height", "missing: the floor metric needs the viewpoint's height");
  const cv::Mat free = (m != 0) & camera.domainMask();
  if (cv::countNonZero(free) == 0) throw PlanningError(PlanningError::Reason::EmptyFreeSpace, "the free space is empty");
  try {
    d.mesh = meshFromMask(free, o.mesh);
  } catch (const SizeLimitError&) {
    throw;  // not a free-space problem
  } catch (const DataError&) {
    throw PlanningError(PlanningError::Reason::EmptyFreeSpace, "the free space has no region large enough to plan in");
  }

  // F1: the distance from the free-space boundary.
  const MetricField G = metricOf(o.metric, camera, o.floor_radius);
  {
    FastMarching fm(d.mesh, G);
    fm.addBoundarySources();
    fm.solve();
    d.f1 = fm.distances();
  }
  if (d.has_floor) {
    if (o.metric == PathMetric::Floor) {
      d.f1_floor = d.f1;
    } else {
      FastMarching fm(d.mesh, metricOf(PathMetric::Floor, camera, o.floor_radius));
      fm.addBoundarySources();
      fm.solve();
      d.f1_floor = fm.distances();
    }
  }
  d.saturation = o.saturation > 0.0 ? o.saturation : sampleMax(d.f1);
  if (!(d.saturation > 0.0))
    throw PlanningError(PlanningError::Reason::EmptyFreeSpace, "the free space has no interior");

  // W = clamp(F1 / F1_sat, w_min, 1) as an image, and G2 = G / W^2.
  const cv::Mat f1img = d.mesh.rasterize(d.f1, camera.imageSize());
  d.speed.create(f1img.size(), CV_64F);
  for (int y = 0; y < f1img.rows; ++y)
    for (int x = 0; x < f1img.cols; ++x) {
      const float f = f1img.at<float>(y, x);
      d.speed.at<double>(y, x) =
          std::isfinite(f) ? std::clamp(f / d.saturation, o.min_speed, 1.0) : o.min_speed;
    }
  d.f2 = std::make_unique<FastMarching>(d.mesh, G.scaledBySpeed(d.speed));
  d.setup_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

PathPlanner::~PathPlanner() = default;
PathPlanner::PathPlanner(PathPlanner&&) noexcept = default;
PathPlanner& PathPlanner::operator=(PathPlanner&&) noexcept = default;

const TriangleMesh& PathPlanner::mesh() const { return impl_->mesh; }
double PathPlanner::saturation() const { return impl_->saturation; }
double PathPlanner::setupSeconds() const { return impl_->setup_seconds; }

cv::Mat PathPlanner::clearanceMap() const { return impl_->mesh.rasterize(impl_->f1, impl_->camera.imageSize()); }

cv::Mat PathPlanner::floorClearanceMap() const {
  if (impl_->f1_floor.empty()) return {};
  return impl_->mesh.rasterize(impl_->f1_floor, impl_->camera.imageSize());
}

PlannedPath PathPlanner::plan(const cv::Point2d& startIn, const cv::Point2d& goalIn,
                              cv::OutputArray potential) const {
  const Impl& d = *impl_;
  const auto t0 = std::chrono::steady_clock::now();
  PlannedPath out;
  out.metric = d.options.metric;
  out.saturation = d.saturation;
  out.start = d.checkFree(startIn, true);
  out.goal = d.checkFree(goalIn, false);

  std::vector<cv::Point2d> path;
  {
    std::lock_guard<std::mutex> lock(d.f2_mutex);
    d.f2->clearSources();
    d.f2->addSourcePoint(out.goal);
    d.f2->solve();
    if (!std::isfinite(d.f2->distanceAt(out.start)))
      throw PlanningError(PlanningError::Reason::NotConnected,
                          "start " + describe(out.start) + " and goal " + describe(out.goal) +
                              " are in parts of the free space that do not connect");
    if (potential.needed()) d.f2->raster(d.camera.imageSize()).copyTo(potential);
    try {
      path = d.f2->backtrack(out.start, d.options.backtrack);
    } catch (const GeodesicError& e) {
      throw PlanningError(PlanningError::Reason::PathFailed, e.what());
    }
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
  out.length_rad = metricLength(MetricField::sphere(d.camera), path);
  const FloorPlane floor = d.has_floor ? FloorPlane::of(d.camera, d.options.floor_radius) : FloorPlane{};
  for (const cv::Point2d& p : path) {
    cv::Vec3d s, X;
    out.sphere.push_back(d.camera.lift({p.x, p.y}, s) ? s : cv::Vec3d(kNaN, kNaN, kNaN));
    if (d.has_floor) out.floor.push_back(floorPoint(d.camera, floor, {p.x, p.y}, X) ? X : cv::Vec3d(kNaN, kNaN, kNaN));
  }
  if (d.has_floor) out.length_m = metricLength(MetricField::floor(d.camera, floor), path);

  auto along = [&](const std::vector<double>& f, std::vector<double>& values, double& lo, double& mean) {
    values.clear();
    double sum = 0.0;
    size_t k = 0;
    lo = INFINITY;
    for (const cv::Point2d& p : path) {
      const double v = d.mesh.interpolate(f, p);
      values.push_back(v);
      if (std::isfinite(v)) {
        lo = std::min(lo, v);
        sum += v;
        ++k;
      }
    }
    mean = k ? sum / k : kNaN;
    if (!k) lo = kNaN;
  };
  along(d.f1, out.clearance, out.min_clearance, out.mean_clearance);
  if (d.has_floor) along(d.f1_floor, out.clearance_m, out.min_clearance_m, out.mean_clearance_m);
  for (double c : out.clearance)
    out.speed.push_back(std::isfinite(c) ? std::clamp(c / d.saturation, d.options.min_speed, 1.0) : d.options.min_speed);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

PlannedPath planPath(cv::InputArray free_mask, const UnifiedCamera& camera, const cv::Point2d& start,
                     const cv::Point2d& goal, const PlanningOptions& options) {
  return PathPlanner(free_mask, camera, options).plan(start, goal);
}

}  // namespace catageo
