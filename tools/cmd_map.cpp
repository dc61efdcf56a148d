// SPDX-License-Identifier: GPL-3.0-or-later
//
// catageo map: a ROS map_server occupancy map (YAML + PGM) of the free
// space of one image or mask, in the robot frame.
#include "cli_common.hpp"
#include "commands.hpp"
#include "map_output.hpp"
#include "pipeline.hpp"

#include <memory>

namespace catageo::cli {
namespace {

struct MapCommand {
  Common common;
  CalibrationArgs calib;
  std::string image, mask, output, size = "200x200", footprint = "free";
  double resolution = 0.05, max_range = 10.0;
  bool overwrite = false;
};

int run(const MapCommand& o) {
  checkMapOutput(o.output, o.overwrite);
  MapSettings settings;
  settings.resolution = o.resolution;
  settings.size = parseSize(o.size, "--size");
  settings.max_range_m = o.max_range;
  settings.footprint_unknown = o.footprint == "unknown";
  const UnifiedCamera cam = loadCamera(o.calib, o.common, "map");
  FloorPlane::of(cam);  // no floor, no map: refused before reading the input
  const cv::Mat free = readFreeSpaceMask(o.image, o.mask, cam, o.calib, o.common, "map");
  const nlohmann::json j = writeFrameMap(o.output, free, cam, settings, o.overwrite);
  info(o.common, "map", "wrote " + o.output + " and " + j["image"].get<std::string>() + ": " +
                            std::to_string(j["width"].get<int>()) + "x" + std::to_string(j["height"].get<int>()) +
                            " cells, " + std::to_string(j["free_cells"].get<int>()) + " free, " +
                            std::to_string(j["occupied_cells"].get<int>()) + " occupied");
  if (o.common.json) printJson(j);
  return kOk;
}

}  // namespace

void addMapCommand(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<MapCommand>();
  CLI::App* sub = app.add_subcommand("map", "Occupancy map (ROS map_server YAML + PGM) of the free space");
  sub->footer("Lays the free space of IMAGE (extracted as by 'catageo freespace') or of --mask on the "
              "floor, in the robot frame (origin below the viewpoint, x toward the top of the image, y "
              "toward its left), the robot at the map's centre. Rays from the robot classify each cell: "
              "free (floor seen free, and the robot's footprint), occupied (the foot of an obstacle: the "
              "first floor point along a ray not seen free), unknown (behind it, beyond the rim, the "
              "horizon or --max-range). Writes OUT.yaml and OUT.pgm beside it (trinary: 254 free, 0 "
              "occupied, 205 unknown; negate 0, occupied_thresh 0.65, free_thresh 0.196). Needs "
              "floor_height in the calibration.\n\n"
              "Examples:\n"
              "  $ catageo map frame.png --calib C.yaml --resolution 0.05 --size 200x200 -o map.yaml\n"
              "  $ catageo map --mask free.png --calib C.yaml --size 400x400 -o maps/hall.yaml --json");
  sub->add_option("image", o->image, "Colour image");
  sub->add_option("--mask", o->mask, "Free-space mask (8-bit, 255 = free) instead of an image");
  addCalibrationOptions(*sub, o->calib);
  sub->add_option("--resolution", o->resolution, "Cell side [m]")->check(CLI::Range(0.001, 100.0))->capture_default_str();
  sub->add_option("--size", o->size, "Map size WxH in cells (W along the robot's x)")->capture_default_str();
  sub->add_option("--max-range", o->max_range, "Rays stop this far from the robot [m]")
      ->check(CLI::Range(0.01, 1000.0))
      ->capture_default_str();
  sub->add_option("--footprint", o->footprint, "The robot's footprint: free or unknown")
      ->check(CLI::IsMember({"free", "unknown"}))
      ->capture_default_str();
  sub->add_option("-o,--output", o->output, "Output YAML; the PGM goes beside it")->required();
  sub->add_flag("--overwrite", o->overwrite, "Replace existing outputs");
  addCommonOptions(*sub, o->common);
  sub->callback([o, &exit_code] {
    if (o->image.empty() == o->mask.empty()) {
      error("map", "give an IMAGE or --mask MASK.png, not both");
      exit_code = kUsage;
      return;
    }
    exit_code = guarded("map", [o] { return run(*o); });
  });
}

}  // namespace catageo::cli
