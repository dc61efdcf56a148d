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

  Outcome run(const std::string& args) const {
    const std::string out = path("stdout.txt"), err = path("stderr.txt");
    const int status = std::system((kBinary + " " + args + " >" + out + " 2>" + err + " </dev/null").c_str());
    auto slurp = [](const std::string& p) {
      std::ifstream in(p);
      std::stringstream ss;
      ss << in.rdbuf();
      return ss.str();
    };
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
  }

  fs::path dir_;
};

}  // namespace clitest

using clitest::Cli;
using clitest::Outcome;
using clitest::kBinary;
using clitest::kHyperbolic;
using clitest::kSamples;
