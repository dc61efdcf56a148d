// SPDX-License-Identifier: GPL-3.0-or-later
//
// catageo camera: what a calibration says, and project/lift of points.
#include "cli_common.hpp"
#include "commands.hpp"

#include <catageo/calibration.hpp>
#include <catageo/camera.hpp>
#include <catageo/error.hpp>

#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

namespace catageo::cli {
namespace {

struct CameraOptions {
  Common common;
  CalibrationArgs calib;
  std::vector<std::string> lift;
  std::vector<std::string> project;
  std::string stdin_mode;
  std::string write_calib;
  bool overwrite = false;
};

nlohmann::json describe(const UnifiedCamera& cam, CalibrationFormat format) {
  const CameraParameters& p = cam.parameters();
  nlohmann::json j;
  j["format"] = toString(format);
  j["mirror"] = toString(cam.mirrorType());
  j["image_width"] = p.image_size.width;
  j["image_height"] = p.image_size.height;
  j["xi"] = p.xi;
  j["fx"] = p.fx;
  j["fy"] = p.fy;
  j["cx"] = p.cx;
  j["cy"] = p.cy;
  j["skew"] = p.skew;
  j["distortion"] = {p.distortion[0], p.distortion[1], p.distortion[2], p.distortion[3]};
  j["blind_radius"] = p.blind_radius;
  j["rim_radius"] = p.rim_radius;
  j["effective_rim_radius"] = cam.effectiveRimRadius();
  const double h = cam.horizonRadius();
  j["horizon_radius"] = std::isfinite(h) ? nlohmann::json(h) : nlohmann::json(nullptr);
  j["floor_height"] = p.floor_height;
  return j;
}

std::string fmt(double v) {
  if (!std::isfinite(v)) return "nan";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return buf;
}

void printSummary(const nlohmann::json& j) {
  std::ostringstream os;
  os << "format        " << j["format"].get<std::string>() << "\n"
     << "mirror        " << j["mirror"].get<std::string>()
     << (j["mirror"] == "none" ? ": xi = " + fmt(j["xi"]) + " > 1 fits no central mirror (the unified model of a lens, a fisheye)"
                               : std::string())
     << "\n"
     << "image         " << j["image_width"] << " x " << j["image_height"] << " px\n"
     << "xi            " << fmt(j["xi"]) << "\n"
     << "fx, fy        " << fmt(j["fx"]) << ", " << fmt(j["fy"]) << " px\n"
     << "cx, cy        " << fmt(j["cx"]) << ", " << fmt(j["cy"]) << " px\n"
     << "skew          " << fmt(j["skew"]) << "\n"
     << "distortion    " << fmt(j["distortion"][0]) << " " << fmt(j["distortion"][1]) << " "
     << fmt(j["distortion"][2]) << " " << fmt(j["distortion"][3]) << " (k1 k2 p1 p2)\n"
     << "blind radius  " << fmt(j["blind_radius"]) << " px\n"
     << "rim radius    " << fmt(j["effective_rim_radius"]) << " px"
     << (j["rim_radius"].get<double>() > 0 ? "" : " (none given: largest circle in the image)")
     << "\n"
     << "horizon       "
     << (j["horizon_radius"].is_null() ? std::string("not in the image plane")
                                       : fmt(j["horizon_radius"]) + " px along +x")
     << "\n"
     << "floor height  "
     << (j["floor_height"].get<double>() > 0 ? fmt(j["floor_height"]) + " m" : "unknown") << "\n";
  std::cout << os.str();
}

// One point request: lift (2 numbers) or project (3 numbers).
struct Result {
  std::vector<double> in, out;
  bool valid;
};

Result liftOne(const UnifiedCamera& cam, const std::vector<double>& u) {
  cv::Vec3d s;
  const bool lifted = cam.lift(cv::Vec2d(u[0], u[1]), s);
  return {u, lifted ? std::vector<double>{s[0], s[1], s[2]} : std::vector<double>(3, NAN), lifted};
}

Result projectOne(const UnifiedCamera& cam, const std::vector<double>& X) {
  cv::Vec2d u;
  const bool ok = cam.project(cv::Vec3d(X[0], X[1], X[2]), u);
  return {X, ok ? std::vector<double>{u[0], u[1]} : std::vector<double>(2, NAN), ok};
}

int run(const CameraOptions& o) {
  CalibrationFormat format{};
  const UnifiedCamera cam = loadCamera(o.calib, &format);

  if (!o.write_calib.empty()) {
    writeCalibration(o.write_calib, cam, o.overwrite);
    info(o.common, "camera", "wrote " + o.write_calib);
  }

  std::vector<Result> lifted, projected;
  for (const auto& t : o.lift) lifted.push_back(liftOne(cam, parseTuple(t, 2, "--lift")));
  for (const auto& t : o.project) projected.push_back(projectOne(cam, parseTuple(t, 3, "--project")));
  if (!o.stdin_mode.empty()) {
    const size_t n = o.stdin_mode == "lift" ? 2 : 3;
    std::string line;
    int lineno = 0;
    while (std::getline(std::cin, line)) {
      ++lineno;
      const auto first = line.find_first_not_of(" \t\r");
      if (first == std::string::npos || line[first] == '#') continue;
      std::string clean;
      for (char c : line)
        if (c != ' ' && c != '\t' && c != '\r') clean += c;
      std::vector<double> v;
      try {
        v = parseTuple(clean, n, "stdin");
      } catch (const CLI::ValidationError&) {
        if (lineno == 1) continue;  // a header line
        throw DataError("stdin", "", "line " + std::to_string(lineno) + ": expected " +
                                         std::to_string(n) + " comma-separated numbers, got '" +
                                         line + "'");
      }
      (n == 2 ? lifted : projected).push_back(n == 2 ? liftOne(cam, v) : projectOne(cam, v));
    }
  }

  const bool points = !lifted.empty() || !projected.empty();
  if (o.common.json) {
    nlohmann::json j;
    j["camera"] = describe(cam, format);
    auto list = [](const std::vector<Result>& rs, const char* in, const char* out) {
      nlohmann::json a = nlohmann::json::array();
      for (const auto& r : rs) {
        nlohmann::json e;
        e[in] = r.in;
        e[out] = r.valid ? nlohmann::json(r.out) : nlohmann::json(nullptr);
        e["valid"] = r.valid;
        a.push_back(e);
      }
      return a;
    };
    if (!lifted.empty()) j["lift"] = list(lifted, "pixel", "sphere");
    if (!projected.empty()) j["project"] = list(projected, "point", "pixel");
    std::cout << j.dump(2) << "\n";
  } else if (points) {
    if (!lifted.empty()) {
      std::cout << "u,v,sx,sy,sz,valid\n";
      for (const auto& r : lifted)
        std::cout << fmt(r.in[0]) << "," << fmt(r.in[1]) << "," << fmt(r.out[0]) << ","
                  << fmt(r.out[1]) << "," << fmt(r.out[2]) << "," << (r.valid ? 1 : 0) << "\n";
    }
    if (!projected.empty()) {
      std::cout << "X,Y,Z,u,v,valid\n";
      for (const auto& r : projected)
        std::cout << fmt(r.in[0]) << "," << fmt(r.in[1]) << "," << fmt(r.in[2]) << ","
                  << fmt(r.out[0]) << "," << fmt(r.out[1]) << "," << (r.valid ? 1 : 0) << "\n";
    }
  } else {
    printSummary(describe(cam, format));
  }
  return kOk;
}

}  // namespace

void addCameraCommand(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<CameraOptions>();
  CLI::App* sub = app.add_subcommand("camera", "Show a calibration; project and lift points");
  sub->footer(
      "Prints the calibration (mirror type, horizon, rim and blind-spot radii), or projects "
      "and lifts points. Points come from --lift/--project or as CSV lines on stdin "
      "(--stdin); results are CSV on stdout (u,v,sx,sy,sz,valid for lift; X,Y,Z,u,v,valid "
      "for project), or JSON with --json. Reads catageo, OpenCV omnidir and Kalibr "
      "calibrations (--camera names the camera of a camchain with several).");
  addCalibrationOptions(*sub, o->calib);
  sub->add_option("--lift", o->lift, "Lift pixel U,V to the unit sphere (repeatable)")
      ->check(tupleValidator(2));
  sub->add_option("--project", o->project, "Project point X,Y,Z of the sphere frame (repeatable)")
      ->check(tupleValidator(3));
  sub->add_option("--stdin", o->stdin_mode, "Read CSV points from stdin: 'lift' (u,v) or "
                                            "'project' (X,Y,Z)")
      ->check(CLI::IsMember({"lift", "project"}));
  sub->add_option("--write-calib", o->write_calib,
                  "Write the calibration in catageo's own format to this file");
  sub->add_flag("--overwrite", o->overwrite, "Replace an existing --write-calib file");
  addCommonOptions(*sub, o->common);
  sub->callback([o, &exit_code] { exit_code = guarded("camera", [o] { return run(*o); }); });
}

}  // namespace catageo::cli
