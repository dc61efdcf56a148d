// SPDX-License-Identifier: GPL-3.0-or-later
//
// catageo camera: what a calibration says, and project/lift of points.
#include "cli_common.hpp"
#include "commands.hpp"
#include "pipeline.hpp"

#include <catageo/calibration.hpp>
#include <catageo/camera.hpp>
#include <catageo/error.hpp>

#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

#include <algorithm>
#include <cctype>
#include <cmath>

namespace catageo::cli {
namespace {

struct CameraOptions {
  Common common;
  CalibrationArgs calib;
  std::vector<std::string> lift;
  std::vector<std::string> project;
  std::string stdin_mode;
  std::string write_calib;
  std::string fit;
  double blind_radius = -1.0, rim_radius = -1.0;  // < 0: not given
  double blind_margin = 3.0;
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
  j["forward_angle"] = p.forward_angle;
  j["body_mask"] = cam.hasBodyMask() ? nlohmann::json(p.body_mask_file) : nlohmann::json(nullptr);
  j["body_mask_pixels"] = cam.hasBodyMask() ? cv::countNonZero(p.body_mask) : 0;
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
     << (j["floor_height"].get<double>() > 0 ? fmt(j["floor_height"]) + " m" : "unknown") << "\n"
     << "forward       " << fmt(j["forward_angle"]) << " deg counter-clockwise from the top of the image\n"
     << "body mask     "
     << (j["body_mask"].is_null() ? std::string("none")
                                  : j["body_mask"].get<std::string>() + " (" + std::to_string(j["body_mask_pixels"].get<int>()) +
                                        " px)")
     << "\n";
  printOut(os.str());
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

// The fields of one line of points: comma-separated (spaces around them
// allowed), or separated by spaces when the line has no comma.
std::vector<std::string> fieldsOf(const std::string& line) {
  std::vector<std::string> fields;
  const bool commas = line.find(',') != std::string::npos;
  std::string field;
  std::istringstream in(line);
  if (commas) {
    while (std::getline(in, field, ',')) {
      const auto a = field.find_first_not_of(" \t"), b = field.find_last_not_of(" \t");
      fields.push_back(a == std::string::npos ? "" : field.substr(a, b - a + 1));
    }
    if (line.back() == ',') fields.push_back("");
  } else {
    while (in >> field) fields.push_back(field);
  }
  return fields;
}

bool isNumber(const std::string& f, double& v) {
  char* end = nullptr;
  v = std::strtod(f.c_str(), &end);
  return !f.empty() && end != f.c_str() && *end == '\0' && std::isfinite(v);
}

bool isName(const std::string& f) {
  return !f.empty() && std::isalpha(static_cast<unsigned char>(f[0])) &&
         std::all_of(f.begin(), f.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

// Points from stdin, one per line: n numbers. Blank lines and # comments
// are skipped, and a first line of n names (u,v or X,Y,Z) is a header;
// anything else is an error naming its line.
std::vector<std::vector<double>> readPoints(std::istream& in, size_t n) {
  std::vector<std::vector<double>> points;
  std::string line;
  bool first = true;
  for (int lineno = 1; std::getline(in, line); ++lineno) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto start = line.find_first_not_of(" \t");
    if (start == std::string::npos || line[start] == '#') continue;
    const std::vector<std::string> fields = fieldsOf(line.substr(start));
    std::vector<double> v(fields.size());
    bool numbers = fields.size() == n;
    for (size_t i = 0; numbers && i < n; ++i) numbers = isNumber(fields[i], v[i]);
    if (numbers) {
      points.push_back(v);
    } else if (!(first && fields.size() == n && std::all_of(fields.begin(), fields.end(), isName))) {
      std::string shown = line.size() > 60 ? line.substr(0, 60) + "..." : line;
      for (char& c : shown)
        if (static_cast<unsigned char>(c) < 0x20) c = '?';
      throw DataError("stdin", "", "line " + std::to_string(lineno) + ": expected " + std::to_string(n) +
                                       (n == 2 ? " numbers u,v" : " numbers X,Y,Z") + ", got '" + shown + "'");
    }
    first = false;
  }
  if (in.bad()) throw IoError("stdin", IoError::Operation::Read, "read failed");
  if (points.empty())
    throw DataError("stdin", "", std::string("no point given: expected lines of ") + (n == 2 ? "u,v" : "X,Y,Z"));
  return points;
}

// The mirror's circles fitted on an image, and the radii about the
// principal point that they give: the largest circle about (cx, cy) inside
// the rim, the smallest about it that covers the blind spot, plus a margin
// (its edge is blurred).
struct Fit {
  MirrorFit circles;
  double offset = 0.0;  // the fitted centre's distance from (cx, cy) [px]
  double blind_radius = 0.0, rim_radius = 0.0;
};

Fit fitImage(const std::string& path, const UnifiedCamera* cam, double margin) {
  const cv::Mat image = readImageQuietly(path, cv::IMREAD_UNCHANGED);
  if (cam) checkImageSize(image, path, *cam);
  Fit f;
  try {
    f.circles = fitMirror(image);
  } catch (const DataError& e) {
    std::string why = e.what();  // "image: why"
    if (why.rfind(e.source() + ": ", 0) == 0) why = why.substr(e.source().size() + 2);
    throw DataError(path, "", "no mirror found: " + why);
  }
  const cv::Point2d c = f.circles.centre;
  const cv::Point2d pp = cam ? cam->principalPoint() : c;
  f.offset = std::hypot(c.x - pp.x, c.y - pp.y);
  f.rim_radius = f.circles.rim_radius - f.offset;
  f.blind_radius = f.circles.blind_radius > 0.0 ? f.circles.blind_radius + f.offset + margin : 0.0;
  return f;
}

nlohmann::json fitJson(const Fit& f, const std::string& image, bool calibrated) {
  nlohmann::json j = {{"image", image},
                      {"centre", {f.circles.centre.x, f.circles.centre.y}},
                      {"rim_radius", f.circles.rim_radius},
                      {"blind_radius", f.circles.blind_radius},
                      {"rim_support", f.circles.rim_support},
                      {"blind_contrast", f.circles.blind_contrast}};
  if (calibrated) {
    j["centre_offset"] = f.offset;
    j["calibration_rim_radius"] = f.rim_radius;
    j["calibration_blind_radius"] = f.blind_radius;
  }
  return j;
}

std::string fitText(const nlohmann::json& j, double margin) {
  std::ostringstream os;
  os << "fitted on     " << j["image"].get<std::string>() << "\n"
     << "centre        " << fmt(j["centre"][0]) << ", " << fmt(j["centre"][1]) << " px";
  if (j.contains("centre_offset")) os << " (" << fmt(j["centre_offset"]) << " px from cx, cy)";
  os << "\n"
     << "rim           " << fmt(j["rim_radius"]) << " px, support " << fmt(j["rim_support"])
     << " (share of the circle with an edge on it)\n"
     << "blind spot    " << fmt(j["blind_radius"]) << " px, contrast " << fmt(j["blind_contrast"])
     << " (its edge against the mean edge)\n";
  if (j.contains("centre_offset"))
    os << "about cx, cy  rim_radius " << fmt(j["calibration_rim_radius"]) << " px, blind_radius "
       << fmt(j["calibration_blind_radius"]) << " px (the blind spot's edge + " << fmt(margin) << " px)\n";
  return os.str();
}

int run(const CameraOptions& o) {
  const bool to_stdout = o.write_calib == "-";
  if (to_stdout && (o.common.json || !o.lift.empty() || !o.project.empty() || !o.stdin_mode.empty()))
    throw InvalidArgument("--write-calib - prints the calibration on stdout: it goes with no --json, --lift, "
                          "--project or --stdin");
  const bool sets_radii = !o.fit.empty() || o.blind_radius >= 0.0 || o.rim_radius >= 0.0;
  if (o.calib.path.empty()) {
    // The fit alone: the circles the image shows.
    if (o.fit.empty()) throw InvalidArgument("--calib is required (only --fit IMAGE goes without it)");
    if (!o.write_calib.empty() || !o.lift.empty() || !o.project.empty() || !o.stdin_mode.empty() ||
        o.blind_radius >= 0.0 || o.rim_radius >= 0.0)
      throw InvalidArgument("--write-calib, --lift, --project, --stdin, --blind-radius and --rim-radius need --calib");
    const nlohmann::json j = fitJson(fitImage(o.fit, nullptr, o.blind_margin), o.fit, false);
    if (o.common.json) printJson({{"fit", j}});
    else printOut(fitText(j, o.blind_margin));
    return kOk;
  }
  CalibrationFormat format{};
  UnifiedCamera cam = loadCamera(o.calib, o.common, "camera", &format, !sets_radii);
  nlohmann::json fit;
  if (sets_radii) {
    CameraParameters p = cam.parameters();
    if (!o.fit.empty()) {
      const Fit f = fitImage(o.fit, &cam, o.blind_margin);
      fit = fitJson(f, o.fit, true);
      p.rim_radius = f.rim_radius;
      p.blind_radius = f.blind_radius;
      verbose(o.common, "camera", "fitted the mirror on " + o.fit + ": rim " + fmt(f.rim_radius) + " px, blind spot " +
                                      fmt(f.blind_radius) + " px about cx, cy");
    }
    if (o.blind_radius >= 0.0) p.blind_radius = o.blind_radius;
    if (o.rim_radius >= 0.0) p.rim_radius = o.rim_radius;
    try {
      cam = UnifiedCamera(p);
    } catch (const InvalidArgument& e) {
      throw DataError(o.fit.empty() ? "--blind-radius/--rim-radius" : o.fit, "", e.what());
    }
  }

  if (to_stdout) {
    printOut(formatCalibration(cam));
    return kOk;
  }
  if (!o.write_calib.empty()) {
    writeCalibration(o.write_calib, cam, o.overwrite);
    info(o.common, "camera", "wrote " + o.write_calib);
  }

  std::vector<Result> lifted, projected;
  for (const auto& t : o.lift) lifted.push_back(liftOne(cam, parseTuple(t, 2, "--lift")));
  for (const auto& t : o.project) projected.push_back(projectOne(cam, parseTuple(t, 3, "--project")));
  if (!o.stdin_mode.empty()) {
    const bool lift = o.stdin_mode == "lift";
    for (const auto& v : readPoints(std::cin, lift ? 2 : 3))
      (lift ? lifted : projected).push_back(lift ? liftOne(cam, v) : projectOne(cam, v));
    verbose(o.common, "camera", "read " + std::to_string(lift ? lifted.size() : projected.size()) + " points from stdin");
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
    if (!fit.is_null()) j["fit"] = fit;
    printJson(j);
  } else if (points) {
    std::ostringstream out;
    if (!lifted.empty()) {
      out << "u,v,sx,sy,sz,valid\n";
      for (const auto& r : lifted)
        out << fmt(r.in[0]) << "," << fmt(r.in[1]) << "," << fmt(r.out[0]) << "," << fmt(r.out[1]) << ","
            << fmt(r.out[2]) << "," << (r.valid ? 1 : 0) << "\n";
    }
    if (!projected.empty()) {
      out << "X,Y,Z,u,v,valid\n";
      for (const auto& r : projected)
        out << fmt(r.in[0]) << "," << fmt(r.in[1]) << "," << fmt(r.in[2]) << "," << fmt(r.out[0]) << ","
            << fmt(r.out[1]) << "," << (r.valid ? 1 : 0) << "\n";
    }
    printOut(out.str());
  } else if (!fit.is_null()) {  // the fit, then the calibration it gives (unless written)
    printOut(fitText(fit, o.blind_margin));
    if (o.write_calib.empty()) printSummary(describe(cam, format));
  } else if (o.write_calib.empty()) {  // nothing else asked for: what the calibration says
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
      "for project), or JSON with --json. Lines on stdin hold the numbers separated by commas "
      "(or by spaces alone); blank lines, # comments and a first line of names (u,v or X,Y,Z) are "
      "skipped, any other line is an error naming its number. Reads catageo, OpenCV omnidir and "
      "Kalibr calibrations (--camera names the camera of a camchain with several). --fit IMAGE "
      "finds the mirror's rim and blind spot in an image and prints them; with --calib it sets the "
      "calibration's radii about (cx, cy) from them (blind spot + --blind-margin), to print or to "
      "--write-calib. --blind-radius and --rim-radius set them by hand. OpenCV omnidir and Kalibr "
      "files carry no radii: a warning says so unless they are set.\n\n"
      "Examples:\n"
      "  $ catageo camera --calib C.yaml\n"
      "  $ catageo camera --calib C.yaml --lift 500,300 --project 1,0,0.7\n"
      "  $ printf 'X,Y,Z\\n1,0,0\\n' | catageo camera --calib C.yaml --stdin project --json\n"
      "  $ catageo camera --calib camchain.yaml --camera cam1 --write-calib C.yaml\n"
      "  $ catageo camera --calib omnidir.yaml --fit frame.png --write-calib C.yaml");
  addCalibrationOptions(*sub, o->calib, false);
  sub->add_option("--fit", o->fit,
                  "Fit the mirror's rim and blind spot on this image; with --calib, set the calibration's radii "
                  "from them");
  sub->add_option("--blind-margin", o->blind_margin, "Margin added to the fitted blind spot's edge [px]")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  sub->add_option("--blind-radius", o->blind_radius, "Set the blind spot's radius about cx, cy [px]")
      ->check(CLI::Range(0.0, 1e6));
  sub->add_option("--rim-radius", o->rim_radius, "Set the mirror rim's radius about cx, cy [px] (0 = none)")
      ->check(CLI::Range(0.0, 1e6));
  sub->add_option("--lift", o->lift, "Lift pixel U,V to the unit sphere (repeatable)")
      ->check(tupleValidator(2));
  sub->add_option("--project", o->project, "Project point X,Y,Z of the sphere frame (repeatable)")
      ->check(tupleValidator(3));
  sub->add_option("--stdin", o->stdin_mode, "Read CSV points from stdin: 'lift' (u,v) or "
                                            "'project' (X,Y,Z)")
      ->check(CLI::IsMember({"lift", "project"}));
  sub->add_option("--write-calib", o->write_calib,
                  "Write the calibration in catageo's own format to this file (- for stdout)");
  sub->add_flag("--overwrite", o->overwrite, "Replace an existing --write-calib file");
  addCommonOptions(*sub, o->common);
  sub->callback([o, &exit_code] { exit_code = guarded("camera", [o] { return run(*o); }); });
}

}  // namespace catageo::cli
