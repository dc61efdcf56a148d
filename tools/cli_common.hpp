// SPDX-License-Identifier: GPL-3.0-or-later
//
// What every catageo subcommand shares: exit codes, messages, stdout,
// argument parsing helpers, the calibration options.
#pragma once

#include <catageo/calibration.hpp>
#include <catageo/error.hpp>

#include "pipeline.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <opencv2/core.hpp>

#include <functional>
#include <string>
#include <vector>

namespace catageo::cli {

/// Exit codes (sysexits.h where one fits). Documented in docs/cli.md.
enum Exit : int {
  kOk = 0,
  kNoPath = 3,        // planning failed: start or goal not free, not connected, no path
  kUsage = 64,        // bad command line
  kDataError = 65,    // input data malformed (image, calibration, mask)
  kNoInput = 66,      // an input file does not exist or cannot be read
  kInternal = 70,     // a bug: please report it
  kCannotCreate = 73, // an output file cannot be created or written (stdout included)
  kIoError = 74,      // other read/write failure
};

/// The exit codes as the man pages and --help list them.
extern const char* const kExitCodes;

/// Options shared by all subcommands.
struct Common {
  bool json = false;
  bool quiet = false;
  int verbose = 0;
};

void addCommonOptions(CLI::App& app, Common& common);

/// --calib FILE and --camera NAME (a Kalibr camchain's camera).
struct CalibrationArgs {
  std::string path, camera;
};

/// `required` = false: a command that can do without (camera --fit).
void addCalibrationOptions(CLI::App& app, CalibrationArgs& args, bool required = true);

/// Reads the calibration; with -v says what it is. A calibration that
/// carries no radii (OpenCV omnidir, Kalibr) gets a warning saying how to
/// set them, unless `warn_radii` is false (the command sets them).
UnifiedCamera loadCamera(const CalibrationArgs& args, const Common& common, const std::string& sub,
                         CalibrationFormat* format = nullptr, bool warn_radii = true);

/// A subcommand: registers its options, returns the action to run.
using Action = std::function<int()>;

/// Parses "X,Y" (or "X,Y,Z" with n = 3) into numbers.
std::vector<double> parseTuple(const std::string& text, size_t n, const std::string& what);

/// The pixel of --NAME (X,Y, or "robot" for the start) or --NAME-m X,Y
/// (one of them, the other empty). A floor point needs the calibration's
/// floor_height (DataError naming `calib`); one the camera does not see is
/// a PlanningError (BeyondHorizon).
PlanPoint planPoint(const std::string& name, const std::string& pixel, const std::string& metres,
                    const UnifiedCamera& camera, const std::string& calib);

/// --start X,Y|robot, --start-m X,Y, --goal X,Y, --goal-m X,Y (planPoint
/// resolves them).
void addPlanPointOptions(CLI::App& app, std::string& start, std::string& start_m, std::string& goal,
                         std::string& goal_m);

/// --saturation-m, --max-speed, --step-m; returns --saturation-m.
CLI::Option* addRobotPlanningOptions(CLI::App& app, double& saturation_m, double& max_speed, double& step_m);

/// Parses "WxH" (1 to 16384 pixels each); `what` names the option.
cv::Size parseSize(const std::string& text, const std::string& what);

/// A CLI11 validator that accepts "X,Y" (n = 2) or "X,Y,Z" (n = 3).
CLI::Validator tupleValidator(size_t n);

/// Prints a message to stderr as "catageo SUB: message".
void error(const std::string& sub, const std::string& message);
/// The same unless -q.
void info(const Common& c, const std::string& sub, const std::string& message);
/// The free-space mask of a command's input: `mask` read as by
/// readCameraMask, or else the free space extracted from `image`, its
/// warnings printed; -v says which. `sub` names the command in messages.
cv::Mat readFreeSpaceMask(const std::string& image, const std::string& mask, const UnifiedCamera& camera,
                          const CalibrationArgs& calib, const Common& common, const std::string& sub);

/// "catageo SUB: warning: message", unless -q: what a user should know
/// even without -v (a fallback rule, a calibration missing something).
void warn(const Common& c, const std::string& sub, const std::string& message);
/// The same with -v (and not -q): what a step did.
void verbose(const Common& c, const std::string& sub, const std::string& message);

/// Writes to stdout and flushes; throws IoError ("stdout", exit 73) when
/// the write fails (a full disk, a closed pipe): data is never lost silently.
void printOut(const std::string& text);
/// printOut of one JSON object (the --json summaries).
void printJson(const nlohmann::json& j);

/// Throws InvalidArgument (exit 64) when --json and an output of "-" would
/// both print on stdout.
void refuseJsonOnStdout(const Common& c, const std::string& output, const std::string& option);

/// Throws SizeLimitError (exit 65) unless the pixel grid of the camera's
/// image domain (one vertex per pixel) fits maxMeshVertices(): commands
/// that mesh the whole domain check this before they read any image. The
/// domain is counted on a coarse lattice for large images, so the check
/// costs milliseconds.
void checkPixelGridFits(const UnifiedCamera& camera, const std::string& calib);

/// The exit code of an error: 66 or 73 for IoError (reading, writing), 3
/// for PlanningError, 64 for InvalidArgument, 65 for the rest.
int exitCodeOf(const catageo::Error& e);

/// Runs a subcommand's action, mapping the catageo::Error family and other
/// exceptions to exit codes with one message on stderr.
int guarded(const std::string& sub, const Action& action);

}  // namespace catageo::cli
