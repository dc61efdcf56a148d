// SPDX-License-Identifier: GPL-3.0-or-later
//
// The whole method, frame after frame, for one camera: free space, one CGAL
// mesh of it, Riemannian and Euclidean Fast Marching Square, both paths.
// What depends on the camera alone (the image domain, the seed ring, what
// lies above the horizon, the working resolution, the solvers' buffers) is
// made once, in the constructor.
//
//   catageo::Navigator nav(camera);
//   for (const cv::Mat& frame : frames) {
//     const catageo::NavigationFrame f = nav.process(frame, start, goal);
//     // f.riemannian.pixels, f.riemannian.min_clearance_m, f.seconds.total ...
//   }
//
// Thread rules: a Navigator keeps buffers from frame to frame, so one
// thread uses it at a time; frames in parallel take one Navigator each
// (they share nothing mutable). A frame's FreeSpaceMesh and paths are
// values the caller may keep and share.
#pragma once

#include <catageo/camera.hpp>
#include <catageo/export.hpp>
#include <catageo/freespace.hpp>
#include <catageo/planning.hpp>

#include <opencv2/core.hpp>

#include <memory>

namespace catageo {

struct NavigatorOptions {
  FreeSpaceOptions free_space;
  /// The Riemannian planner (the floor metric when the calibration has
  /// floor_height, else the sphere metric).
  PlanningOptions riemannian;
  /// The Euclidean planner of the paper's comparison (its metric is set to
  /// Euclidean); it shares the Riemannian planner's mesh.
  PlanningOptions euclidean;
  bool compare_euclidean = true;
  /// The mesh of the free space that both planners share.
  CdtOptions mesh = PlanningOptions::defaultMeshOptions();
};

/// What one frame gave.
struct NavigationFrame {
  FreeSpace free_space;
  std::shared_ptr<const FreeSpaceMesh> space;  ///< the free space's mesh and clearances
  PlannedPath riemannian;
  PlannedPath euclidean;  ///< empty pixels when compare_euclidean is off
  struct Seconds {
    double free_space = 0.0, mesh = 0.0, riemannian = 0.0, euclidean = 0.0, total = 0.0;
  } seconds;
};

class CATAGEO_EXPORT Navigator {
 public:
  /// Throws InvalidArgument for bad options, DataError when the camera
  /// leaves no seed ring around its footprint.
  explicit Navigator(const UnifiedCamera& camera, const NavigatorOptions& options = {});
  ~Navigator();
  Navigator(Navigator&&) noexcept;
  Navigator& operator=(Navigator&&) noexcept;

  const UnifiedCamera& camera() const;
  const NavigatorOptions& options() const;

  /// The free space of one frame.
  FreeSpace freeSpace(cv::InputArray image);
  /// The whole method on one frame. Throws DataError for an image that
  /// does not match the calibration and PlanningError when there is no
  /// path.
  NavigationFrame process(cv::InputArray image, const cv::Point2d& start, const cv::Point2d& goal);
  /// The same into `frame`, whose free space (and mesh) are filled before
  /// planning: they are there even when planning throws.
  void process(cv::InputArray image, const cv::Point2d& start, const cv::Point2d& goal, NavigationFrame& frame);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace catageo
