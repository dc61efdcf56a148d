// SPDX-License-Identifier: GPL-3.0-or-later
#include "map_output.hpp"

#include <catageo/error.hpp>
#include <catageo/io.hpp>
#include <catageo/occupancy.hpp>

namespace catageo::cli {

void checkMapOutput(const std::string& yaml_path, bool overwrite) {
  if (yaml_path == "-")
    throw InvalidArgument("-o: a map is two files (YAML and PGM): give a file name, not -");
  // AtomicFile refuses what its commit would refuse, and removes its
  // temporary file when it goes out of scope uncommitted.
  const AtomicFile pgm(occupancyImagePath(yaml_path), overwrite);
  const AtomicFile yaml(yaml_path, overwrite);
}

nlohmann::json writeFrameMap(const std::string& yaml_path, const cv::Mat& free_mask, const UnifiedCamera& camera,
                             const MapSettings& s, bool overwrite) {
  const FloorPlane floor = FloorPlane::of(camera, s.max_range_m);
  OccupancyOptions options;
  options.resolution = s.resolution;
  options.size = s.size;
  options.footprint = s.footprint_unknown ? OccupancyGrid::kUnknown : OccupancyGrid::kFree;
  const OccupancyGrid grid = occupancyGrid(free_mask, camera, floor, options);
  writeOccupancyMap(yaml_path, grid, overwrite);
  return {{"map", yaml_path},
          {"image", occupancyImagePath(yaml_path)},
          {"resolution", grid.resolution},
          {"width", grid.cells.cols},
          {"height", grid.cells.rows},
          {"origin_m", {grid.origin.x, grid.origin.y}},
          {"free_cells", grid.count(OccupancyGrid::kFree)},
          {"occupied_cells", grid.count(OccupancyGrid::kOccupied)},
          {"unknown_cells", grid.count(OccupancyGrid::kUnknown)}};
}

}  // namespace catageo::cli
