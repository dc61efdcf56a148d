// SPDX-License-Identifier: GPL-3.0-or-later
//
// Broken images and requests given to the catageo binary: each ends with its
// documented exit code, one message naming the input, and no output file.
#include "bad_calibrations.hpp"
#include "cli_fixture.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <csignal>
#include <thread>

namespace {

const std::string kBad = CATAGEO_TEST_DATA "/bad_images/";
const std::string kCalib = kSamples + "/scenes/corridor_indoor_hyperbolic.yaml";

struct BadImage {
  const char* file;
  int code;
  const char* words;  // in the message
};

class BadImages : public Cli, public ::testing::WithParamInterface<BadImage> {};

}  // namespace

TEST_P(BadImages, EndWithTheirCodeAndNoOutput) {
  const BadImage b = GetParam();
  const std::string out = path("free.png");
  const Outcome r = run("freespace " + kBad + b.file + " --calib " + kCalib + " -o " + out);
  EXPECT_EQ(r.code, b.code) << b.file << ": " << r.err;
  EXPECT_NE(r.err.find(b.file), std::string::npos) << "the message names the file: " << r.err;
  EXPECT_NE(r.err.find(b.words), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one message: " << r.err;
  EXPECT_FALSE(fs::exists(out)) << b.file;
}

INSTANTIATE_TEST_SUITE_P(
    Corpus, BadImages,
    ::testing::Values(BadImage{"truncated.png", 65, "not an image"}, BadImage{"corrupt.png", 65, "not an image"},
                      BadImage{"text.png", 65, "not an image"}, BadImage{"empty.png", 65, "empty file"},
                      BadImage{"truncated.jpg", 65, "truncated"}, BadImage{"one_pixel.png", 65, "1x1"},
                      BadImage{"zero.png", 65, "0x0"}, BadImage{"huge.png", 65, "CATAGEO_MAX_PIXELS"}),
    [](const ::testing::TestParamInfo<BadImage>& i) {
      std::string n = i.param.file;
      std::replace(n.begin(), n.end(), '.', '_');
      return n;
    });

TEST_F(Cli, DamagedJpegDataDecodesAsLibjpegRecovers) {
  // Valid markers around damaged entropy-coded data: libjpeg decodes it (with
  // grey where data is missing), so it is an image, if a poor one.
  const Outcome r = run("freespace " + kBad + "corrupt.jpg --calib " + kCalib + " -o " + path("free.png") + " -q");
  EXPECT_EQ(r.code, 0) << r.err;
}

TEST_F(Cli, GreySixteenBitAndAlphaImagesAreAccepted) {
  const cv::Mat colour = cv::imread(kSamples + "/scenes/corridor_indoor_hyperbolic.png");
  cv::Mat grey, deep, alpha;
  cv::cvtColor(colour, grey, cv::COLOR_BGR2GRAY);
  colour.convertTo(deep, CV_16UC3, 257.0);
  cv::cvtColor(colour, alpha, cv::COLOR_BGR2BGRA);
  for (const auto& [name, img] : {std::pair<std::string, cv::Mat>{"grey.png", grey}, {"deep.png", deep}, {"alpha.png", alpha}}) {
    ASSERT_TRUE(cv::imwrite(path(name), img));
    const Outcome r = run("freespace " + path(name) + " --calib " + kCalib + " -o " + path("free_" + name) + " -q");
    EXPECT_EQ(r.code, 0) << name << ": " << r.err;
    const cv::Mat m = cv::imread(path("free_" + name), cv::IMREAD_UNCHANGED);
    EXPECT_EQ(m.type(), CV_8U) << name;
    EXPECT_GT(cv::countNonZero(m), 10000) << name;
  }
}

TEST_F(Cli, InterruptLeavesNoPartialOutput) {
  // SIGINT in the middle of a run: the process ends as the signal does and
  // leaves no temporary file behind (finished outputs may stay; they are
  // complete). The signal goes once the first frame's outputs exist, while
  // twenty more frames remain: not after a fixed delay, which a fast or a
  // loaded machine would miss.
  const std::string scene = kSamples + "/scenes/obstacles_indoor_parabolic";
  fs::create_directories(path("in"));
  std::string inputs;
  for (int i = 0; i < 24; ++i) {
    const std::string frame = path("in/f" + std::to_string(100 + i) + ".png");
    fs::create_symlink(scene + ".png", frame);
    inputs += " " + frame;
  }
  const std::string cmd = kBinary + " run" + inputs + " --calib " + scene +
                          ".yaml --start 558.8,190.9 --goal 213.0,276.2 -q --outdir " + path("out");
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  const auto some_output = [&] {
    std::error_code ec;
    for (fs::recursive_directory_iterator it(path("out"), ec), end; !ec && it != end; it.increment(ec))
      if (it->is_regular_file(ec) && it->path().filename().string().find(".tmp-") == std::string::npos) return true;
    return false;
  };
  int status = 0;
  bool exited = false;
  for (int waited_ms = 0; waited_ms < 120000 && !some_output(); waited_ms += 5)
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      exited = true;
      break;
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  ASSERT_FALSE(exited) << "run ended before its first output, status " << status;
  ::kill(pid, SIGINT);
  ::waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGINT) << "status " << status;
  for (const auto& e : fs::recursive_directory_iterator(path("out")))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
}

TEST_F(Cli, BadRequests) {
  const std::string scene = kSamples + "/scenes/obstacles_indoor_parabolic";
  const std::string base = "plan --mask " + scene + "_label.png --calib " + scene + ".yaml -o " + path("p.json");
  struct Case {
    std::string args;
    int code;
    const char* words;
  };
  for (const Case& c : {Case{" --start -5,10 --goal 213,276", 3, "outside the image"},
                        Case{" --start 558.8,190.9 --goal 543.1,299.5", 3, "not in the free space"},
                        Case{" --start 10,10 --goal 213,276", 3, "outside the mirror"},
                        Case{" --start 558.8 --goal 213,276", 64, "--start"},
                        Case{" --start nan,1 --goal 213,276", 64, "--start"}}) {
    const Outcome r = run(base + c.args);
    EXPECT_EQ(r.code, c.code) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.words), std::string::npos) << c.args << ": " << r.err;
    EXPECT_FALSE(fs::exists(path("p.json"))) << c.args;
  }
  // Start and goal in parts of the free space that do not connect.
  cv::Mat mask(600, 800, CV_8U, cv::Scalar(0));
  cv::circle(mask, {520, 300}, 40, cv::Scalar(255), -1);
  cv::circle(mask, {280, 300}, 40, cv::Scalar(255), -1);
  cv::imwrite(path("two.png"), mask);
  Outcome r = run("plan --mask " + path("two.png") + " --calib " + scene + ".yaml --start 520,300 --goal 280,300 -o " +
                  path("p.json"));
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("do not connect"), std::string::npos) << r.err;
  // An empty free space.
  cv::imwrite(path("none.png"), cv::Mat(600, 800, CV_8U, cv::Scalar(0)));
  r = run("plan --mask " + path("none.png") + " --calib " + scene + ".yaml --start 520,300 --goal 280,300 -o " +
          path("p.json"));
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("empty"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("p.json")));
}

namespace {

class BadCalibrations : public Cli, public ::testing::WithParamInterface<catageo::test::BadCalibration> {};

}  // namespace

TEST_P(BadCalibrations, EndWithCode65AndNoOutput) {
  // Through a command that writes: the calibration is refused before any output.
  const catageo::test::BadCalibration c = GetParam();
  const std::string out = path("free.png");
  const Outcome r = run("freespace " + kSamples + "/scenes/corridor_indoor_hyperbolic.png --calib " +
                        std::string(CATAGEO_TEST_DATA) + "/bad/" + c.file + " -o " + out);
  EXPECT_EQ(r.code, 65) << r.err;
  EXPECT_NE(r.err.find(c.file), std::string::npos) << "names the file: " << r.err;
  if (*c.field) EXPECT_NE(r.err.find(std::string("field '") + c.field + "'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(c.words), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one message: " << r.err;
  EXPECT_FALSE(fs::exists(out));
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadCalibrations, ::testing::ValuesIn(catageo::test::badCalibrations()),
                         catageo::test::badCalibrationName);

TEST_F(Cli, MeshesBeyondTheLimitEndWithCode65AndNoOutput) {
  const std::string scene = kSamples + "/scenes/obstacles_indoor_parabolic";
  const std::string cmd = "plan --mask " + scene + "_label.png --calib " + scene +
                          ".yaml --start 558.8,190.9 --goal 213.0,276.2 --max-edge 0.5 -o " + path("p.json");
  ::setenv("CATAGEO_MAX_MESH_VERTICES", "20000", 1);
  const Outcome r = run(cmd);
  ::unsetenv("CATAGEO_MAX_MESH_VERTICES");
  EXPECT_EQ(r.code, 65) << r.err;
  EXPECT_NE(r.err.find("over the limit of 20000 vertices"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("CATAGEO_MAX_MESH_VERTICES"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("p.json")));
}
