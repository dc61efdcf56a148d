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
  std::string image, mask, output, csv;
  std::string start, goal, start_m, goal_m;
  std::string metric = "riemannian";
  double saturation = 0.0, min_speed = 0.05, max_edge = 4.0;
  double saturation_m = 1.0, max_speed = 1.0, step_m = 0.05;
  bool saturation_given = false, saturation_m_given = false;
  bool snap = false, overwrite = false;
};

int run(const PlanCommand& o) {
  refuseJsonOnStdout(o.common, o.output, "-o");
  refuseJsonOnStdout(o.common, o.csv, "--csv");
  if (o.output == "-" && o.csv == "-") throw InvalidArgument("-o - and --csv - both print on stdout: write one to a file");
  // The outputs are refused (exist, not a file) before the work, and
  // appear whole once the path is planned.
  std::optional<AtomicFile> out, csv;
  if (o.output != "-") out.emplace(o.output, o.overwrite);
  if (!o.csv.empty() && o.csv != "-") csv.emplace(o.csv, o.overwrite);
  const UnifiedCamera cam = loadCamera(o.calib, o.common, "plan");
  if (!o.csv.empty() && !(cam.parameters().floor_height > 0.0))
    throw DataError(o.calib.path, "floor_height", "missing: --csv lists the path on the floor in metres, which needs "
                                                  "the viewpoint's height above the floor");
  // Start and goal are checked before the free space is extracted.
  const PlanPoint start = planPoint("start", o.start, o.start_m, cam, o.calib.path);
  const PlanPoint goal = planPoint("goal", o.goal, o.goal_m, cam, o.calib.path);
  const cv::Mat free = readFreeSpaceMask(o.image, o.mask, cam, o.calib, o.common, "plan");
  PlanningOptions po;
  po.metric = pathMetricOf(o.metric, cam);
  po.saturation = o.saturation;
  // --saturation alone sets F1_sat in every metric, the floor's included.
  po.saturation_m = o.saturation_given && !o.saturation_m_given ? 0.0 : o.saturation_m;
  po.max_speed = o.max_speed;
  po.step_m = o.step_m;
  po.min_speed = o.min_speed;
  po.mesh.max_edge = o.max_edge;
  po.snap = o.snap;
  const PathPlanner planner(free, cam, po);
  verbose(o.common, "plan", std::string(toString(po.metric)) + " metric, mesh of " +
                                std::to_string(planner.mesh().vertexCount()) + " vertices, F1 and speed in " +
                                std::to_string(planner.setupSeconds()) + " s");
  const PlannedPath path = planBetween(planner, start, goal);
  const nlohmann::json j = pathJson(path, cam);
  verbose(o.common, "plan", "F2 and backtracking: " + std::to_string(path.pixels.size()) + " points in " +
                                std::to_string(path.seconds) + " s");
  if (!o.csv.empty()) {
    if (csv) {
      csv->write(pathCsv(path));
      csv->commit();
    } else {
      printOut(pathCsv(path));
    }
  }
  if (!out) {
    printJson(j);
    return kOk;
  }
  out->write(j.dump(2) + "\n");
  out->commit();
  info(o.common, "plan", "wrote " + o.output + ": " + std::to_string(path.pixels.size()) + " points, " +
                             std::to_string(path.length_px) + " px, min clearance " +
                             std::to_string(path.min_clearance) + " " + j["clearance"]["unit"].get<std::string>());
  if (o.common.json) printJson(pathJson(path, cam, false));
  return kOk;
}

}  // namespace

void addPlanCommand(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<PlanCommand>();
  CLI::App* sub = app.add_subcommand("plan", "Safest path from the robot or a pixel to a pixel or a floor point (Fast Marching Square)");
  sub->footer("Plans in the free space of IMAGE (extracted as by 'catageo freespace') or of --mask. "
              "Start and goal are pixels, the robot (--start robot: the floor below the viewpoint) or "
              "floor points in metres of the robot frame (--start-m, --goal-m: origin below the viewpoint, "
              "x toward the top of the image turned by forward_angle, y to the left, z up). "
              "--metric riemannian uses the floor metric when the calibration has floor_height, "
              "else the sphere metric. Writes JSON: path ([[x, y], ...] in pixels), path_floor_m, "
              "lengths (px, rad, m), clearance (min, mean; in the metric's unit and in metres), "
              "velocity_profile; with floor_height also the path for a controller in the robot frame, "
              "every --step-m metres: path_m, poses (x, y, yaw), s_m, clearance_along_m, velocity_mps "
              "(--max-speed times the speed), saturation_m; --csv writes those as CSV "
              "(s_m,x,y,yaw,clearance_m,velocity_mps). Exit code 3 when no path exists (start or goal "
              "not free, beyond the floor horizon, or not connected). --json prints the same without "
              "the per-point arrays.\n\n"
              "Examples:\n"
              "  $ catageo plan frame.png --calib C.yaml --start 558,190 --goal 213,276 -o path.json\n"
              "  $ catageo plan frame.png --calib C.yaml --start robot --goal-m 2.4,0.3 -o path.json --csv path.csv\n"
              "  $ catageo plan --mask free.png --calib C.yaml --start 558,190 --goal 213,276 --metric sphere -o -");
  sub->add_option("image", o->image, "Colour image");
  sub->add_option("--mask", o->mask, "Free-space mask (8-bit, 255 = free) instead of an image");
  addCalibrationOptions(*sub, o->calib);
  addPlanPointOptions(*sub, o->start, o->start_m, o->goal, o->goal_m);
  sub->add_option("--metric", o->metric, "riemannian, sphere, floor or euclidean")
      ->check(CLI::IsMember({"riemannian", "sphere", "floor", "euclidean"}))
      ->capture_default_str();
  CLI::Option* saturation = sub->add_option("--saturation", o->saturation,
                                            "F1_sat in the metric's units (0 = the largest F1); alone, it replaces "
                                            "--saturation-m for the floor metric too")
                                ->check(CLI::NonNegativeNumber);
  CLI::Option* saturation_m = addRobotPlanningOptions(*sub, o->saturation_m, o->max_speed, o->step_m);
  sub->add_option("--min-speed", o->min_speed, "Floor of the speed, in (0, 1]")->check(CLI::Range(1e-6, 1.0))
      ->capture_default_str();
  sub->add_option("--max-edge", o->max_edge, "Mesh size criterion [px]")->check(CLI::Range(0.5, 1000.0))
      ->capture_default_str();
  sub->add_flag("--snap", o->snap, "Move a start or goal outside the free space to the nearest free point");
  sub->add_option("-o,--output", o->output, "Output JSON (- for stdout)")->required();
  sub->add_option("--csv", o->csv, "Also write the path for a controller as CSV: s_m,x,y,yaw,clearance_m,velocity_mps "
                                   "(- for stdout)");
  sub->add_flag("--overwrite", o->overwrite, "Replace an existing output");
  addCommonOptions(*sub, o->common);
  sub->callback([o, &exit_code, saturation, saturation_m] {
    o->saturation_given = saturation->count() > 0;
    o->saturation_m_given = saturation_m->count() > 0;
    if (o->image.empty() == o->mask.empty()) {
      error("plan", "give an IMAGE or --mask MASK.png, not both");
      exit_code = kUsage;
      return;
    }
    exit_code = guarded("plan", [o] { return run(*o); });
  });
}

}  // namespace catageo::cli
