// SPDX-License-Identifier: GPL-3.0-or-later
//
// Occupancy grids for a navigation stack: the free space of one image laid
// on the floor, in the robot frame, as ROS map_server reads it.
//
//   const catageo::FloorPlane floor = catageo::FloorPlane::of(camera);
//   catageo::OccupancyGrid grid = catageo::occupancyGrid(free.mask, camera, floor, {0.05, {200, 200}});
//   catageo::writeOccupancyMap("map.yaml", grid);   // map.yaml + map.pgm
//
// Each cell is classified by rays cast on the floor from the robot (the
// origin of the robot frame, below the viewpoint), sampled densely enough
// that no cell and no image pixel along a ray is skipped:
//   free      the floor is seen there, and seen free;
//   occupied  the foot of an obstacle: the first floor point along a ray
//             that the camera sees and the mask does not call free;
//   unknown   behind that point, beyond the mirror rim, the floor horizon or
//             floor.max_radius, and wherever else the floor is not seen.
// A cell holding the foot of an obstacle on one ray is occupied even if
// other rays see free floor in it; otherwise a cell any ray sees free is
// free.
//
// The robot's footprint (UnifiedCamera::footprintMask): the floor hidden by
// the central blind spot and by the robot's body (the camera's body_mask,
// the pixels that see the robot itself), along each ray until the ray first
// reaches floor the camera sees, is FREE by default
// (OccupancyOptions::footprint).
// The robot stands there, so nothing else does: marking it occupied would
// put the robot in collision with itself, and marking it unknown would make
// a planner that refuses unknown cells refuse to start from the robot. It is
// not an obstacle either: a ray's first seen point, not the footprint's
// edge, is where an obstacle can start. Where the body hides more floor than
// the robot stands on, kUnknown is the cautious choice. Body pixels met
// after seen floor (struts, cables) hide the floor behind them: unknown.
#pragma once

#include <catageo/camera.hpp>
#include <catageo/export.hpp>

#include <opencv2/core.hpp>

#include <string>

namespace catageo {

/// An occupancy grid in the robot frame, robot at its centre, laid out as
/// nav_msgs/OccupancyGrid: cell (row i, column j) covers
///   x in [origin.x + j r, origin.x + (j + 1) r),  y in [origin.y + i r, origin.y + (i + 1) r),
/// so row 0 is the lowest y (the robot's right) and column 0 the lowest x
/// (behind it); `cells.data` can be copied into the message's data as is.
struct CATAGEO_EXPORT OccupancyGrid {
  static constexpr signed char kUnknown = -1, kFree = 0, kOccupied = 100;  ///< nav_msgs values

  cv::Mat cells;             ///< CV_8S, height x width: kUnknown, kFree or kOccupied
  double resolution = 0.05;  ///< r [m per cell]
  cv::Point2d origin;        ///< corner of cell (0, 0) in the robot frame [m]: (-W r / 2, -H r / 2)

  /// The centre of cell (row, col) in the robot frame [m].
  cv::Point2d cellCentre(int row, int col) const;
  /// The cell holding floor point xy of the robot frame; false outside the grid.
  bool cellOf(const cv::Point2d& xy, int& row, int& col) const;
  /// The number of cells of one value.
  int count(signed char value) const;
};

/// The size and resolution of an occupancy grid, and what its footprint is.
struct OccupancyOptions {
  double resolution = 0.05;  ///< cell side [m], > 0
  cv::Size size{200, 200};   ///< cells: width along the robot's x, height along its y
  /// The value of footprint cells that no ray sees: OccupancyGrid::kFree
  /// (the default, see above) or kUnknown, for a body that hides more floor
  /// than the robot stands on (a camera on a car's roof hides the road
  /// beside the car).
  signed char footprint = OccupancyGrid::kFree;
};

/// The occupancy grid of a free-space mask (CV_8U, the calibration's size,
/// non-zero = free) seen by `camera` over `floor`; the camera's body mask,
/// if it has one, is part of the footprint. Rays go out to the grid's edge
/// or floor.max_radius, whichever is nearer. Throws InvalidArgument for a
/// bad resolution or size (at most 16384 cells a side), and DataError for
/// a mask of the wrong type or size.
CATAGEO_EXPORT OccupancyGrid occupancyGrid(cv::InputArray free_mask, const UnifiedCamera& camera,
                                           const FloorPlane& floor, const OccupancyOptions& options = {});

/// The map_server image of a grid: a binary PGM (P5), its first row the
/// grid's last (map_server puts the image's lower-left corner at `origin`);
/// 254 free, 0 occupied, 205 unknown.
CATAGEO_EXPORT std::string occupancyPgm(const OccupancyGrid& grid);

/// The map_server YAML of a grid whose image is `image` (a path relative to
/// the YAML's folder): mode trinary, negate 0, occupied_thresh 0.65,
/// free_thresh 0.196, origin [origin.x, origin.y, 0] (the robot at the map's
/// centre, its x along the map's x).
CATAGEO_EXPORT std::string occupancyYaml(const OccupancyGrid& grid, const std::string& image);

/// Writes `yaml_path` and, beside it, the PGM (the YAML's name with ".pgm"
/// for its ".yaml" or ".yml", or appended), each atomically; the PGM first,
/// so the YAML never names a missing image. With overwrite = false nothing
/// is written if either exists. Throws IoError naming the file.
CATAGEO_EXPORT void writeOccupancyMap(const std::string& yaml_path, const OccupancyGrid& grid,
                                      bool overwrite = true);

/// The path of the PGM that writeOccupancyMap writes beside `yaml_path`.
CATAGEO_EXPORT std::string occupancyImagePath(const std::string& yaml_path);

}  // namespace catageo
