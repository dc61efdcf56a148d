// SPDX-License-Identifier: GPL-3.0-or-later
//
// Step 4 of the method: Riemannian Fast Marching Square (after Valero-Gómez
// et al.), on a CGAL mesh of the free space.
//
//   1. F1 = distance from the free-space boundary (sphere, floor or
//      Euclidean metric): zero on obstacles, largest on the medial axis.
//   2. Speed W = clamp(F1 / F1_sat, w_min, 1); second metric G2 = G / W^2.
//   3. F2 = distance from the goal under G2.
//   4. The path descends F2 from the start along -G2^{-1} grad F2.
//
//   catageo::PlannedPath p = catageo::planPath(free_mask, camera, start, goal);
//   // p.pixels, p.length_m, p.min_clearance_m, p.speed ...
//
//   // Both planners of the paper's comparison on one mesh of the free space
//   auto space = std::make_shared<catageo::FreeSpaceMesh>(free_mask, camera);
//   catageo::PathPlanner riemannian(space), euclidean(space, {catageo::PathMetric::Euclidean});
#pragma once

#include <catageo/camera.hpp>
#include <catageo/eikonal.hpp>
#include <catageo/error.hpp>
#include <catageo/export.hpp>
#include <catageo/mesh.hpp>

#include <opencv2/core.hpp>

#include <limits>
#include <memory>
#include <vector>

namespace catageo {

/// The metric the planner measures clearance and path cost in.
enum class PathMetric {
  Riemannian,  ///< the floor metric when the calibration has floor_height, else the sphere metric
  Sphere,      ///< the sphere metric Gs: radians of view angle (the paper's)
  Floor,       ///< the floor metric Gf: metres on the floor (needs floor_height)
  Euclidean    ///< pixels: the Euclidean FM2 the paper compares with
};

CATAGEO_EXPORT const char* toString(PathMetric metric);

struct PlanningOptions {
  PathMetric metric = PathMetric::Riemannian;
  /// F1_sat in metres on the floor: beyond this clearance the robot stops
  /// caring about obstacles. Used by the floor metric (the Riemannian
  /// planner of a camera with floor_height); 0 = `saturation`.
  double saturation_m = 1.0;
  /// F1_sat in the metric's units (rad, m or px), when saturation_m does
  /// not apply: 0 = the largest F1, so that the speed grows all the way to
  /// the medial axis (the paper's choice, and the Euclidean planner's).
  double saturation = 0.0;
  /// w_min, the floor of the speed W in (0, 1]: a narrow passage (F1 near
  /// 0) is crawled through at min_speed times the top speed rather than
  /// closed. Documented default: 5 %.
  double min_speed = 0.05;
  /// The robot's top speed [m/s]: the velocity profile is max_speed * W.
  double max_speed = 1.0;
  /// Spacing of the resampled path for controllers (path_m, poses) [m].
  double step_m = 0.05;
  /// The CGAL mesh of the free space (when the planner meshes it itself).
  CdtOptions mesh = defaultMeshOptions();
  /// Snap a start or goal outside the free space to the nearest free point
  /// (else it is a PlanningError).
  bool snap = false;
  double floor_radius = 10.0;  ///< largest floor radius of the floor metric [m]
  BacktrackOptions backtrack;

  /// Boundaries within 1 px, edges of at most 8 px, lattice seeds (F1 is
  /// smooth: bench/mesh_resolution.py measures what coarser edges change).
  static CdtOptions defaultMeshOptions() {
    CdtOptions o;
    o.simplify_tolerance = 1.0;
    o.max_edge = 8.0;
    o.lattice_seeds = true;
    return o;
  }
};

/// Why planning failed.
class CATAGEO_EXPORT PlanningError : public Error {
 public:
  enum class Reason {
    EmptyFreeSpace,  ///< nothing to plan in
    StartNotFree,    ///< the start is outside the image, mirror or free space (the robot's footprint is free)
    GoalNotFree,     ///< the same for the goal
    NotConnected,    ///< start and goal lie in different parts of the free space
    PathFailed,      ///< backtracking did not reach the goal
    BeyondHorizon    ///< a start or goal beyond the floor's horizon: the floor metric is undefined there
  };
  PlanningError(Reason reason, const std::string& what);
  Reason reason() const noexcept { return reason_; }

 private:
  Reason reason_;
};

/// A planned path and what it is worth.
struct PlannedPath {
  PathMetric metric = PathMetric::Riemannian;  ///< as planned in (Riemannian resolved)
  cv::Point2d start, goal;              ///< as used (after snapping)
  std::vector<cv::Point2d> pixels;      ///< start to goal
  std::vector<cv::Vec3d> sphere;        ///< unit rays of the path's points
  std::vector<cv::Vec3d> floor;         ///< floor points [m]; empty without floor_height
  /// Lengths in pixels, in radians on the sphere (the arcs between the
  /// `sphere` rays) and in metres on the floor (between the `floor` points).
  double length_px = 0.0, length_rad = 0.0;
  double length_m = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> arc_length;       ///< normalised to [0, 1] along the path (pixels)
  std::vector<double> clearance;        ///< F1 along the path, in the metric's units (FreeSpaceMesh::clearanceAt)
  double min_clearance = 0.0, mean_clearance = 0.0;
  std::vector<double> clearance_m;      ///< floor-metric F1 along the path [m]; empty without floor
  double min_clearance_m = std::numeric_limits<double>::quiet_NaN();
  double mean_clearance_m = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> speed;            ///< safe velocity profile W in [min_speed, 1]
  double saturation = 0.0;              ///< F1_sat used, in the metric's units
  double saturation_m = std::numeric_limits<double>::quiet_NaN();  ///< F1_sat [m] when saturation_m applied

  /// For a controller (empty without floor_height): the path resampled
  /// every step_m metres in the robot frame (RobotFrame), from the start to
  /// the goal, with at each point its distance along the path [m], the
  /// heading yaw [rad] of the robot frame (counter-clockwise from x), the
  /// clearance [m] and the safe speed [m/s] (max_speed * W).
  std::vector<cv::Vec2d> path_m;
  std::vector<cv::Vec3d> poses;         ///< (x, y, yaw)
  std::vector<double> s_m, clearance_along_m, velocity_mps;
  double seconds = 0.0;                 ///< F2, backtracking and evaluation
};

/// The free space of one frame as planners see it: its CGAL mesh and, per
/// metric, the fast-marching set-up and the clearance F1 (the distance from
/// the free space's boundary), each computed on first use. Planners in
/// several metrics share one (the paper's Riemannian and Euclidean
/// comparison). Safe to share between threads.
class CATAGEO_EXPORT FreeSpaceMesh {
 public:
  /// free_mask: CV_8U, non-zero = free, the size of the camera's image (it
  /// is intersected with the mirror domain). Throws PlanningError
  /// (EmptyFreeSpace), DataError or SizeLimitError.
  FreeSpaceMesh(cv::InputArray free_mask, const UnifiedCamera& camera,
                const CdtOptions& mesh = PlanningOptions::defaultMeshOptions(), double floor_radius = 10.0);
  ~FreeSpaceMesh();

  const TriangleMesh& mesh() const;
  const UnifiedCamera& camera() const;
  double floorRadius() const;
  bool hasFloor() const;
  /// The metric Riemannian stands for with this camera.
  PathMetric resolve(PathMetric metric) const;
  /// F1 per vertex in `metric` (rad, m or px; 0 on the boundary).
  const std::vector<double>& clearance(PathMetric metric) const;
  /// A solver set up on the mesh in `metric` (copy it to solve).
  const FastMarching& solver(PathMetric metric) const;
  /// The clearance at p, exactly: the distance in `metric` from p to the
  /// nearest point of the mesh's boundary (sampled every half pixel); NaN
  /// where p has no point in the metric (beyond the floor's horizon).
  double clearanceAt(const cv::Point2d& p, PathMetric metric) const;
  /// clearanceAt() of each point, the same values, in one call: several
  /// times faster along a path, where consecutive points are close.
  std::vector<double> clearanceAlong(const std::vector<cv::Point2d>& points, PathMetric metric) const;
  double meshSeconds() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Fast Marching Square on one free space: the mesh, F1 and the speed are
/// computed once; plan() then solves F2 from each goal.
class CATAGEO_EXPORT PathPlanner {
 public:
  /// free_mask: CV_8U, non-zero = free, the size of the camera's image (it is
  /// intersected with the mirror domain). Throws PlanningError
  /// (EmptyFreeSpace) or DataError.
  PathPlanner(cv::InputArray free_mask, const UnifiedCamera& camera, const PlanningOptions& options = {});
  /// On a mesh of the free space shared with other planners (options.mesh
  /// unused).
  explicit PathPlanner(std::shared_ptr<const FreeSpaceMesh> space, const PlanningOptions& options = {});
  ~PathPlanner();
  PathPlanner(PathPlanner&&) noexcept;
  PathPlanner& operator=(PathPlanner&&) noexcept;

  /// The safest path from start to goal; `potential` (optional) receives F2
  /// as an image (CV_32F; then F2 is computed everywhere, else only as far
  /// as the start). Throws PlanningError. Safe to call from several threads
  /// at once: each call has its own solver state.
  PlannedPath plan(const cv::Point2d& start, const cv::Point2d& goal,
                   cv::OutputArray potential = cv::noArray()) const;

  const TriangleMesh& mesh() const;
  const std::shared_ptr<const FreeSpaceMesh>& space() const;
  /// The metric planned in (Riemannian resolved to floor or sphere).
  PathMetric metric() const;
  /// F1 as an image (CV_32F, metric units, NaN outside the free space).
  cv::Mat clearanceMap() const;
  /// The floor clearance in metres (CV_32F), empty without floor_height.
  cv::Mat floorClearanceMap() const;
  double saturation() const;
  double setupSeconds() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// One call: PathPlanner(free_mask, camera, options).plan(start, goal).
CATAGEO_EXPORT PlannedPath planPath(cv::InputArray free_mask, const UnifiedCamera& camera,
                                    const cv::Point2d& start, const cv::Point2d& goal,
                                    const PlanningOptions& options = {});

}  // namespace catageo
