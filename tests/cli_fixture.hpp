// SPDX-License-Identifier: GPL-3.0-or-later
//
// A test fixture that runs the catageo binary in a scratch folder.
#pragma once

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

// One fixture type for every file of the CLI tests (a suite needs one).
namespace clitest {

inline const std::string kBinary = CATAGEO_CLI;
inline const std::string kSamples = CATAGEO_SAMPLE_DATA;
inline const std::string kHyperbolic = kSamples + "/calib/hyperbolic_800x600.yaml";
// A quarter-size camera and image of the obstacles_indoor_parabolic sample
// (the image-path fuzzer's): the whole method in a fraction of a second.
inline const std::string kSmallCamera = CATAGEO_SMALL_CAMERA;
inline const std::string kSmallImage = CATAGEO_SMALL_IMAGE;
inline const std::string kSmallStartGoal = " --start 139.325,47.35 --goal 52.875,68.675";

struct Outcome {
  int code;
  std::string out, err;
};

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("catageo_cli_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  /// Runs catageo with `args` in the scratch folder, stdin empty.
  Outcome run(const std::string& args) const { return runWith(args, "", ""); }

  /// The same with `input` on stdin and stdout into `stdout_path` (empty:
  /// a file of the scratch folder, returned as Outcome::out).
  Outcome runWith(const std::string& args, const std::string& input, const std::string& stdout_path) const {
    const std::string in = path("stdin.txt"), err = path("stderr.txt");
    const std::string out = stdout_path.empty() ? path("stdout.txt") : stdout_path;
    std::ofstream(in, std::ios::binary) << input;
    const int status = std::system(("cd '" + dir_.string() + "' && " + kBinary + " " + args + " >" + out + " 2>" +
                                    err + " <" + in).c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, stdout_path.empty() ? slurp(out) : "", slurp(err)};
  }

  static std::string slurp(const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

  fs::path dir_;
};

}  // namespace clitest

using clitest::Cli;
using clitest::Outcome;
using clitest::kBinary;
using clitest::kHyperbolic;
using clitest::kSamples;
using clitest::kSmallCamera;
using clitest::kSmallImage;
using clitest::kSmallStartGoal;
