// SPDX-License-Identifier: GPL-3.0-or-later
//
// What every catageo subcommand shares: exit codes, messages, argument
// parsing helpers.
#pragma once

#include <catageo/calibration.hpp>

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
  kCannotCreate = 73, // an output file cannot be created
  kIoError = 74,      // other read/write failure
};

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

void addCalibrationOptions(CLI::App& app, CalibrationArgs& args);

/// Reads the calibration.
UnifiedCamera loadCamera(const CalibrationArgs& args, CalibrationFormat* format = nullptr);

/// A subcommand: registers its options, returns the action to run.
using Action = std::function<int()>;

/// Parses "X,Y" (or "X,Y,Z" with n = 3) into numbers.
std::vector<double> parseTuple(const std::string& text, size_t n, const std::string& what);

/// Parses "WxH" (1 to 16384 pixels each); `what` names the option.
cv::Size parseSize(const std::string& text, const std::string& what);

/// A CLI11 validator that accepts "X,Y" (n = 2) or "X,Y,Z" (n = 3).
CLI::Validator tupleValidator(size_t n);

/// Prints a message to stderr as "catageo SUB: message".
void error(const std::string& sub, const std::string& message);
void info(const Common& c, const std::string& sub, const std::string& message);

/// Runs a subcommand's action, mapping the catageo::Error family and other
/// exceptions to exit codes with one message on stderr.
int guarded(const std::string& sub, const Action& action);

}  // namespace catageo::cli
