// SPDX-License-Identifier: GPL-3.0-or-later
#include "cli_common.hpp"

#include <catageo/error.hpp>
#include <catageo/freespace.hpp>
#include <catageo/mesh.hpp>
#include <catageo/planning.hpp>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <sstream>

namespace catageo::cli {

const char* const kExitCodes =
    "0 success, 3 no path (start or goal not free or beyond the floor horizon, or not connected), 64 usage, "
    "65 bad data, "
    "66 no input, 70 internal error, 73 cannot create or write an output (stdout included)";

void addCommonOptions(CLI::App& app, Common& common) {
  app.add_flag("--json", common.json, "Print one JSON object summing up what was done on stdout");
  app.add_flag("-q,--quiet", common.quiet, "Print nothing but errors on stderr");
  app.add_flag("-v,--verbose", common.verbose, "Say what each step did on stderr (repeat for more)");
}

void addCalibrationOptions(CLI::App& app, CalibrationArgs& args, bool required) {
  app.add_option("--calib", args.path, "Calibration file (catageo, OpenCV omnidir or Kalibr)")->required(required);
  app.add_option("--camera", args.camera, "The camera of a Kalibr camchain with several (cam0, cam1, ...)");
}

UnifiedCamera loadCamera(const CalibrationArgs& args, const Common& common, const std::string& sub,
                         CalibrationFormat* format, bool warn_radii) {
  CalibrationFormat f{};
  const UnifiedCamera cam = readCalibration(args.path, CalibrationOptions{args.camera}, &f);
  if (format) *format = f;
  const CameraParameters& p = cam.parameters();
  if (warn_radii && f != CalibrationFormat::Catageo)
    warn(common, sub,
         args.path + ": blind_radius and rim_radius are unset (" +
             (f == CalibrationFormat::Kalibr ? "a Kalibr" : "an OpenCV omnidir") +
             " calibration carries none): no blind spot, and the rim is the largest circle in the image; set them "
             "with 'catageo camera --calib " + args.path + (args.camera.empty() ? "" : " --camera " + args.camera) +
             " --fit IMAGE --write-calib OUT.yaml', or --blind-radius R --rim-radius R instead of --fit");
  verbose(common, sub,
          "read " + args.path + (args.camera.empty() ? "" : " (" + args.camera + ")") + ": " + toString(f) + ", " +
              std::to_string(p.image_size.width) + "x" + std::to_string(p.image_size.height) + ", xi " +
              std::to_string(p.xi) + ", mirror " + toString(cam.mirrorType()) +
              (p.floor_height > 0 ? ", floor " + std::to_string(p.floor_height) + " m below" : ", no floor height"));
  return cam;
}

std::vector<double> parseTuple(const std::string& text, size_t n, const std::string& what) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || end == item.c_str() || *end != '\0' || !std::isfinite(v))
      throw CLI::ValidationError(what, "'" + text + "' is not " + std::to_string(n) +
                                           " comma-separated numbers");
    out.push_back(v);
  }
  if (out.size() != n || (!text.empty() && text.back() == ','))
    throw CLI::ValidationError(what, "'" + text + "' is not " + std::to_string(n) +
                                         " comma-separated numbers");
  return out;
}

cv::Size parseSize(const std::string& s, const std::string& what) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(s.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') || w < 1 || h < 1 ||
      w > 16384 || h > 16384)
    throw catageo::InvalidArgument(what + " " + s + ": expected WxH, 1 to 16384 pixels each");
  return {w, h};
}

CLI::Validator tupleValidator(size_t n) {
  return CLI::Validator(
      [n](std::string& s) -> std::string {
        try {
          parseTuple(s, n, "");
        } catch (const CLI::ValidationError&) {
          return "'" + s + "' is not " + std::to_string(n) + " comma-separated numbers";
        }
        return "";
      },
      n == 2 ? "X,Y" : "X,Y,Z");
}

void addPlanPointOptions(CLI::App& app, std::string& start, std::string& start_m, std::string& goal,
                         std::string& goal_m) {
  const CLI::Validator tuple = tupleValidator(2);
  CLI::Option* s = app.add_option("--start", start, "Start pixel X,Y, or 'robot': the floor below the viewpoint")
                       ->check(CLI::IsMember({"robot"}) | tuple);
  CLI::Option* sm = app.add_option("--start-m", start_m, "Start X,Y on the floor in the robot frame [m]")->check(tuple);
  CLI::Option* g = app.add_option("--goal", goal, "Goal pixel X,Y")->check(tuple);
  CLI::Option* gm = app.add_option("--goal-m", goal_m, "Goal X,Y on the floor in the robot frame [m]")->check(tuple);
  s->excludes(sm);
  g->excludes(gm);
}

CLI::Option* addRobotPlanningOptions(CLI::App& app, double& saturation_m, double& max_speed, double& step_m) {
  CLI::Option* sat = app.add_option("--saturation-m", saturation_m,
                                    "F1_sat of the floor metric [m]: clearance beyond it does not slow the robot")
                         ->check(CLI::Range(1e-6, 1e6))
                         ->capture_default_str();
  app.add_option("--max-speed", max_speed, "Top speed of the velocity profile [m/s]")
      ->check(CLI::Range(1e-6, 1e6))
      ->capture_default_str();
  app.add_option("--step-m", step_m, "Spacing of path_m and poses [m]")->check(CLI::Range(1e-4, 1e3))->capture_default_str();
  return sat;
}

void error(const std::string& sub, const std::string& message) {
  std::cerr << "catageo " << sub << ": " << message << std::endl;
}

void info(const Common& c, const std::string& sub, const std::string& message) {
  if (!c.quiet) error(sub, message);
}

void warn(const Common& c, const std::string& sub, const std::string& message) {
  if (!c.quiet) error(sub, "warning: " + message);
}

void verbose(const Common& c, const std::string& sub, const std::string& message) {
  if (c.verbose > 0 && !c.quiet) error(sub, message);
}

void printOut(const std::string& text) {
  errno = 0;
  std::cout << text << std::flush;
  if (!std::cout) {
    const int e = errno;
    std::cout.clear();
    throw IoError("stdout", IoError::Operation::Write,
                  std::string("write failed") + (e ? std::string(": ") + std::strerror(e) : std::string()));
  }
}

void printJson(const nlohmann::json& j) { printOut(j.dump(2) + "\n"); }

void refuseJsonOnStdout(const Common& c, const std::string& output, const std::string& option) {
  if (c.json && output == "-")
    throw InvalidArgument("--json and " + option + " - both print on stdout: write the output to a file");
}

void checkPixelGridFits(const UnifiedCamera& camera, const std::string& calib) {
  const cv::Size size = camera.imageSize();
  const double pixels = static_cast<double>(size.width) * size.height;
  const long long limit = maxMeshVertices();
  if (pixels <= static_cast<double>(limit)) return;
  // The domain counted every s pixels, s chosen for about 2^20 samples.
  const int s = std::max(1, static_cast<int>(std::ceil(std::sqrt(pixels / (1 << 20)))));
  long long count = 0;
  for (int y = 0; y < size.height; y += s)
    for (int x = 0; x < size.width; x += s) count += camera.inMirror(cv::Point2d(x, y));
  const double estimate = static_cast<double>(count) * s * s;
  if (estimate > 1.02 * static_cast<double>(limit))  // beyond what counting every s pixels can miss
    throw SizeLimitError(calib, "the image domain of the " + std::to_string(size.width) + "x" +
                                    std::to_string(size.height) + " calibration has about " +
                                    std::to_string(static_cast<long long>(estimate)) +
                                    " pixels, a pixel grid over the limit of " + std::to_string(limit) +
                                    " vertices; set CATAGEO_MAX_MESH_VERTICES to raise it",
                         limit);
}

PlanPoint planPoint(const std::string& name, const std::string& pixel, const std::string& metres,
                    const UnifiedCamera& camera, const std::string& calib) {
  if (pixel.empty() == metres.empty())
    throw InvalidArgument("give --" + name + " X,Y" + (name == "start" ? ", --start robot" : std::string()) + " or --" +
                          name + "-m X,Y (one of them)");
  const bool floor = camera.parameters().floor_height > 0.0;
  if (pixel == "robot") {
    if (name != "start") throw InvalidArgument("--" + name + " robot: only the start can be the robot");
    return {robotPixel(camera, floor ? FloorPlane::of(camera) : FloorPlane{}), "--start robot"};
  }
  if (!pixel.empty()) {
    const auto v = parseTuple(pixel, 2, "--" + name);
    return {{v[0], v[1]}, ""};
  }
  const std::string option = "--" + name + "-m " + metres;
  const auto v = parseTuple(metres, 2, "--" + name + "-m");
  if (!floor)
    throw DataError(calib, "floor_height",
                    "missing: " + option + " is a point on the floor in metres, which needs the viewpoint's height "
                    "above the floor");
  cv::Vec2d u;
  if (!robotToPixel(camera, FloorPlane::of(camera), {v[0], v[1]}, u))
    throw PlanningError(PlanningError::Reason::BeyondHorizon,
                        option + ": " + name + " " + metres + " m is beyond the floor horizon: the floor metric is undefined there");
  return {{u[0], u[1]}, option};
}

int exitCodeOf(const catageo::Error& e) {
  if (const auto* io = dynamic_cast<const IoError*>(&e))
    return io->operation() == IoError::Operation::Read ? kNoInput : kCannotCreate;
  if (dynamic_cast<const PlanningError*>(&e)) return kNoPath;
  if (dynamic_cast<const InvalidArgument*>(&e)) return kUsage;
  return kDataError;  // DataError, SizeLimitError and the rest
}

int guarded(const std::string& sub, const Action& action) {
  try {
    return action();
  } catch (const catageo::Error& e) {
    error(sub, e.what());
    return exitCodeOf(e);
  } catch (const CLI::ValidationError& e) {
    error(sub, e.what());
    return kUsage;
  } catch (const std::bad_alloc&) {
    error(sub, "out of memory");
    return kInternal;
  } catch (const std::exception& e) {
    error(sub, std::string("internal error: ") + e.what());
    return kInternal;
  }
}

cv::Mat readFreeSpaceMask(const std::string& image, const std::string& mask, const UnifiedCamera& camera,
                          const CalibrationArgs& calib, const Common& common, const std::string& sub) {
  if (!mask.empty()) {
    const cv::Mat free = readCameraMask(mask, camera);
    verbose(common, sub, "read " + mask + ": " + std::to_string(cv::countNonZero(free)) + " free pixels");
    return free;
  }
  checkPixelGridFits(camera, calib.path);
  const FreeSpace fs = extractFreeSpace(readCameraImage(image, camera), camera);
  for (const std::string& w : fs.warnings) warn(common, sub, w);
  verbose(common, sub, "free space of " + image + ": " + std::to_string(cv::countNonZero(fs.mask)) +
                           " pixels, threshold " + std::to_string(fs.threshold) + " (" +
                           toString(fs.threshold_method) + "), " + std::to_string(fs.seconds) + " s");
  return fs.mask;
}

}  // namespace catageo::cli
