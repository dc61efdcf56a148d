// SPDX-License-Identifier: GPL-3.0-or-later
#include "cli_common.hpp"

#include <catageo/error.hpp>
#include <catageo/planning.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>

namespace catageo::cli {

void addCommonOptions(CLI::App& app, Common& common) {
  app.add_flag("--json", common.json, "Print a machine-readable JSON summary on stdout");
  app.add_flag("-q,--quiet", common.quiet, "Print nothing but errors on stderr");
  app.add_flag("-v,--verbose", common.verbose, "More messages on stderr (repeat for more)");
}

void addCalibrationOptions(CLI::App& app, CalibrationArgs& args) {
  app.add_option("--calib", args.path, "Calibration file (catageo, OpenCV omnidir or Kalibr)")->required();
  app.add_option("--camera", args.camera, "The camera of a Kalibr camchain with several (cam0, cam1, ...)");
}

UnifiedCamera loadCamera(const CalibrationArgs& args, CalibrationFormat* format) {
  return readCalibration(args.path, CalibrationOptions{args.camera}, format);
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
  if (out.size() != n)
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

void error(const std::string& sub, const std::string& message) {
  std::cerr << "catageo " << sub << ": " << message << std::endl;
}

void info(const Common& c, const std::string& sub, const std::string& message) {
  if (!c.quiet) std::cerr << "catageo " << sub << ": " << message << std::endl;
}

int guarded(const std::string& sub, const Action& action) {
  try {
    return action();
  } catch (const catageo::IoError& e) {
    error(sub, e.what());
    return e.operation() == catageo::IoError::Operation::Read ? kNoInput : kCannotCreate;
  } catch (const catageo::PlanningError& e) {
    error(sub, e.what());
    return kNoPath;
  } catch (const catageo::DataError& e) {
    error(sub, e.what());
    return kDataError;
  } catch (const catageo::InvalidArgument& e) {
    error(sub, e.what());
    return kUsage;
  } catch (const catageo::Error& e) {
    error(sub, e.what());
    return kDataError;
  } catch (const std::bad_alloc&) {
    error(sub, "out of memory");
    return kInternal;
  } catch (const std::exception& e) {
    error(sub, std::string("internal error: ") + e.what());
    return kInternal;
  }
}

}  // namespace catageo::cli
