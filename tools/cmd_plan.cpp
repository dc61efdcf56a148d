// SPDX-License-Identifier: GPL-3.0-or-later
//
// catageo plan: the safest path between two pixels (Fast Marching Square).
#include "cli_common.hpp"
#include "commands.hpp"
#include "pipeline.hpp"

#include <catageo/freespace.hpp>
#include <catageo/io.hpp>
#include <catageo/planning.hpp>

#include <memory>
#include <optional>

namespace catageo::cli {
namespace {

struct PlanCommand {
  Common common;
  CalibrationArgs calib;
  std::string image, mask, output;
  std::string start, goal;
  std::string metric = "riemannian";
  double saturation = 0.0, min_speed = 0.05, max_edge = 4.0;
  bool snap = false, overwrite = false;
};

int run(const PlanCommand& o) {
  refuseJsonOnStdout(o.common, o.output, "-o");
  // The output is refused (exists, not a file) before the work, and
  // appears whole once the path is planned.
  std::optional<AtomicFile> out;
  if (o.output != "-") out.emplace(o.output, o.overwrite);
  const UnifiedCamera cam = loadCamera(o.calib, o.common, "plan");
  cv::Mat free;
  if (!o.mask.empty()) {
    free = readCameraMask(o.mask, cam);
    verbose(o.common, "plan", "read " + o.mask + ": " + std::to_string(cv::countNonZero(free)) + " free pixels");
  } else {
    checkPixelGridFits(cam, o.calib.path);
    const cv::Mat image = readCameraImage(o.image, cam);
    const FreeSpace fs = extractFreeSpace(image, cam);
    free = fs.mask;
    verbose(o.common, "plan", "free space of " + o.image + ": " + std::to_string(cv::countNonZero(free)) +
                                  " pixels, threshold " + std::to_string(fs.threshold) + ", " +
                                  std::to_string(fs.seconds) + " s");
  }
  const auto s = parseTuple(o.start, 2, "--start"), g = parseTuple(o.goal, 2, "--goal");
  PlanningOptions po;
  po.metric = pathMetricOf(o.metric, cam);
  po.saturation = o.saturation;
  po.min_speed = o.min_speed;
  po.mesh.max_edge = o.max_edge;
  po.snap = o.snap;
  const PathPlanner planner(free, cam, po);
  verbose(o.common, "plan", std::string(toString(po.metric)) + " metric, mesh of " +
                                std::to_string(planner.mesh().vertexCount()) + " vertices, F1 and speed in " +
                                std::to_string(planner.setupSeconds()) + " s");
  const PlannedPath path = planner.plan({s[0], s[1]}, {g[0], g[1]});
  const nlohmann::json j = pathJson(path);
  verbose(o.common, "plan", "F2 and backtracking: " + std::to_string(path.pixels.size()) + " points in " +
                                std::to_string(path.seconds) + " s");
  if (!out) {
    printJson(j);
    return kOk;
  }
  out->write(j.dump(2) + "\n");
  out->commit();
  info(o.common, "plan", "wrote " + o.output + ": " + std::to_string(path.pixels.size()) + " points, " +
                             std::to_string(path.length_px) + " px, min clearance " +
                             std::to_string(path.min_clearance) + " " + j["clearance"]["unit"].get<std::string>());
  if (o.common.json) printJson(pathSummaryJson(j));
  return kOk;
}

}  // namespace

void addPlanCommand(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<PlanCommand>();
  CLI::App* sub = app.add_subcommand("plan", "Safest path between two pixels (Fast Marching Square)");
  sub->footer("Plans in the free space of IMAGE (extracted as by 'catageo freespace') or of --mask. "
              "--metric riemannian uses the floor metric when the calibration has floor_height, "
              "else the sphere metric. Writes JSON: path ([[x, y], ...] in pixels), path_floor_m, "
              "lengths (px, rad, m), clearance (min, mean; in the metric's unit and in metres), "
              "velocity_profile. Exit code 3 when no path exists (start or goal not free, or not "
              "connected). --json prints the same without the per-point arrays.\n\n"
              "Examples:\n"
              "  $ catageo plan frame.png --calib C.yaml --start 558,190 --goal 213,276 -o path.json\n"
              "  $ catageo plan --mask free.png --calib C.yaml --start 558,190 --goal 213,276 --metric sphere -o -");
  sub->add_option("image", o->image, "Colour image");
  sub->add_option("--mask", o->mask, "Free-space mask (8-bit, 255 = free) instead of an image");
  addCalibrationOptions(*sub, o->calib);
  sub->add_option("--start", o->start, "Start pixel X,Y")->required()->check(tupleValidator(2));
  sub->add_option("--goal", o->goal, "Goal pixel X,Y")->required()->check(tupleValidator(2));
  sub->add_option("--metric", o->metric, "riemannian, sphere, floor or euclidean")
      ->check(CLI::IsMember({"riemannian", "sphere", "floor", "euclidean"}))
      ->capture_default_str();
  sub->add_option("--saturation", o->saturation, "F1_sat in the metric's units (0 = the largest F1)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--min-speed", o->min_speed, "Floor of the speed, in (0, 1]")->check(CLI::Range(1e-6, 1.0))
      ->capture_default_str();
  sub->add_option("--max-edge", o->max_edge, "Mesh size criterion [px]")->check(CLI::Range(0.5, 1000.0))
      ->capture_default_str();
  sub->add_flag("--snap", o->snap, "Move a start or goal outside the free space to the nearest free point");
  sub->add_option("-o,--output", o->output, "Output JSON (- for stdout)")->required();
  sub->add_flag("--overwrite", o->overwrite, "Replace an existing output");
  addCommonOptions(*sub, o->common);
  sub->callback([o, &exit_code] {
    if (o->image.empty() == o->mask.empty()) {
      error("plan", "give an IMAGE or --mask MASK.png, not both");
      exit_code = kUsage;
      return;
    }
    exit_code = guarded("plan", [o] { return run(*o); });
  });
}

}  // namespace catageo::cli
