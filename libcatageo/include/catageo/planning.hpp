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
  Sphere,    ///< the sphere metric Gs: radians of view angle (the paper's)
  Floor,     ///< the floor metric Gf: metres on the floor (needs floor_height)
  Euclidean  ///< pixels: the Euclidean FM2 the paper compares with
};

CATAGEO_EXPORT const char* toString(PathMetric metric);

struct PlanningOptions {
  PathMetric metric = PathMetric::Sphere;
  /// F1_sat, in the metric's units (rad, m or px): beyond it the robot stops
  /// caring about obstacles. 0 = the largest F1, so that the speed grows all
  /// the way to the medial axis.
  double saturation = 0.0;
  /// w_min, the floor of the speed in (0, 1]: keeps narrow passages reachable.
  double min_speed = 0.05;
  CdtOptions mesh{1.0, 4.0};  ///< the CGAL mesh of the free space
  /// Snap a start or goal outside the free space to the nearest free point
  /// (else it is a PlanningError).
  bool snap = false;
  double floor_radius = 10.0;  ///< largest floor radius of the floor metric [m]
  BacktrackOptions backtrack;
};

/// Why planning failed.
class CATAGEO_EXPORT PlanningError : public Error {
 public:
  enum class Reason {
    EmptyFreeSpace,  ///< nothing to plan in
    StartNotFree,    ///< the start is outside the image, mirror or free space, or in the blind spot
    GoalNotFree,     ///< the same for the goal
    NotConnected,    ///< start and goal lie in different parts of the free space
    PathFailed       ///< backtracking did not reach the goal
  };
  PlanningError(Reason reason, const std::string& what);
  Reason reason() const noexcept { return reason_; }

 private:
  Reason reason_;
};

/// A planned path and what it is worth.
struct PlannedPath {
  PathMetric metric = PathMetric::Sphere;
  cv::Point2d start, goal;              ///< as used (after snapping)
  std::vector<cv::Point2d> pixels;      ///< start to goal
  std::vector<cv::Vec3d> sphere;        ///< unit rays of the path's points
  std::vector<cv::Vec3d> floor;         ///< floor points [m]; empty without floor_height
  double length_px = 0.0, length_rad = 0.0;
  double length_m = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> arc_length;       ///< normalised to [0, 1] along the path (pixels)
  std::vector<double> clearance;        ///< F1 along the path, in the metric's units
  double min_clearance = 0.0, mean_clearance = 0.0;
  std::vector<double> clearance_m;      ///< floor-metric F1 along the path [m]; empty without floor
  double min_clearance_m = std::numeric_limits<double>::quiet_NaN();
  double mean_clearance_m = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> speed;            ///< safe velocity profile W in [min_speed, 1]
  double saturation = 0.0;              ///< F1_sat used
  double seconds = 0.0;                 ///< F2, backtracking and evaluation
};

/// Fast Marching Square on one free space: the mesh, F1 and the speed are
/// computed once; plan() then solves F2 from each goal.
class CATAGEO_EXPORT PathPlanner {
 public:
  /// free_mask: CV_8U, non-zero = free, the size of the camera's image (it is
  /// intersected with the mirror domain). Throws PlanningError
  /// (EmptyFreeSpace) or DataError.
  PathPlanner(cv::InputArray free_mask, const UnifiedCamera& camera, const PlanningOptions& options = {});
  ~PathPlanner();
  PathPlanner(PathPlanner&&) noexcept;
  PathPlanner& operator=(PathPlanner&&) noexcept;

  /// The safest path from start to goal; `potential` (optional) receives F2
  /// as an image (CV_32F). Throws PlanningError. Safe to call from several
  /// threads at once.
  PlannedPath plan(const cv::Point2d& start, const cv::Point2d& goal,
                   cv::OutputArray potential = cv::noArray()) const;

  const TriangleMesh& mesh() const;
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
