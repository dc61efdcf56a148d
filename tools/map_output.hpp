// SPDX-License-Identifier: GPL-3.0-or-later
//
// The occupancy map of one frame (catageo map; run's map output): the
// free-space mask laid on the floor as a ROS map_server map, YAML + PGM.
#pragma once

#include <catageo/camera.hpp>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <string>

namespace catageo::cli {

/// The grid of a map: cell side, cells, how far rays go, the footprint.
struct MapSettings {
  double resolution = 0.05;      ///< [m per cell]
  cv::Size size{200, 200};       ///< cells, width along the robot's x
  double max_range_m = 10.0;     ///< rays stop there (FloorPlane::max_radius)
  bool footprint_unknown = false;  ///< the footprint unknown rather than free
};

/// Throws what writeFrameMap would throw about its outputs (the YAML and
/// the PGM beside it) before the work that makes them: "-", an existing file
/// without overwrite, a directory, a folder that cannot be written.
void checkMapOutput(const std::string& yaml_path, bool overwrite);

/// Writes the map of a free-space mask (CV_8U, the calibration's size)
/// seen by `camera` to `yaml_path` and the PGM beside it, atomically, and
/// returns its figures as JSON: map, image, resolution, width, height,
/// origin_m, free_cells, occupied_cells, unknown_cells. Throws DataError
/// when the calibration has no floor_height.
nlohmann::json writeFrameMap(const std::string& yaml_path, const cv::Mat& free_mask, const UnifiedCamera& camera,
                             const MapSettings& settings, bool overwrite);

}  // namespace catageo::cli
