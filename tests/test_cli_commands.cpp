// SPDX-License-Identifier: GPL-3.0-or-later
//
// The command line as a new user meets it: usage errors in one line naming
// the word, one JSON object from every --json, data on stdout that is
// never lost silently, outputs that keep their values, points from stdin,
// help with examples, and what -v says.
#include "cli_fixture.hpp"

#include <catageo/calibration.hpp>
#include <catageo/io.hpp>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <sys/stat.h>

#include <algorithm>

using namespace catageo;

namespace {

const std::string kScene = kSamples + "/scenes/obstacles_indoor_parabolic";
const std::string kSmall = " --calib " + kSmallCamera;
const std::vector<std::string> kCommands = {"camera", "distance", "freespace", "plan", "birdseye", "panorama", "view", "map", "run"};

size_t lines(const std::string& s) { return static_cast<size_t>(std::count(s.begin(), s.end(), '\n')); }

}  // namespace

TEST_F(Cli, UsageErrorsNameTheWordInOneLineWithTheCommand) {
  struct Case {
    std::string args, message;
  };
  for (const Case& c : {
           Case{"foo", "catageo: unknown command 'foo' (commands: camera, distance, freespace, plan, birdseye, panorama, "
                       "view, map, run); see 'catageo --help'\n"},
           Case{"", "catageo: no command given (camera, distance, freespace, plan, birdseye, panorama, view, map, run); see "
                    "'catageo --help'\n"},
           Case{"plan --mask m.png --metrc floor" + kSmall + kSmallStartGoal + " -o p.json",
                "catageo plan: unknown option '--metrc' (did you mean --metric?); see 'catageo plan --help'\n"},
           Case{"plan --mask m.png --start 1,2 --goal 3,4 -o p.json",
                "catageo plan: --calib is required; see 'catageo plan --help'\n"},
           Case{"run --calib c.yaml --start 1,2 --goal 3,4 --outdir o",
                "catageo run: inputs is required; see 'catageo run --help'\n"},
           Case{"distance" + kSmall + " --source 1 -o d.tiff",
                "catageo distance: --source: '1' is not 2 comma-separated numbers; see 'catageo distance --help'\n"},
       }) {
    const Outcome r = run(c.args);
    EXPECT_EQ(r.code, 64) << c.args;
    EXPECT_EQ(r.err, c.message) << c.args;
    EXPECT_TRUE(r.out.empty()) << c.args;
  }
  // --version anywhere, before the required options are missed.
  for (const std::string& sub : kCommands) {
    const Outcome r = run(sub + " --version");
    EXPECT_EQ(r.code, 0) << sub << ": " << r.err;
    EXPECT_EQ(r.out.rfind("catageo 0.", 0), 0u) << sub << ": " << r.out;
  }
}

TEST_F(Cli, EveryJsonIsOneObject) {
  const std::string img = " " + kSmallImage;
  ASSERT_EQ(run("freespace" + img + kSmall + " -o free.png -q").code, 0);
  for (const std::string& args :
       {"camera" + kSmall, "camera" + kSmall + " --lift 120,70", "distance" + kSmall + " --source 120,70 -o d.tiff",
        "freespace" + img + kSmall + " -o f.png", "plan --mask free.png" + kSmall + kSmallStartGoal + " -o p.json",
        "birdseye" + img + kSmall + " --size 100x80 -o b.png", "panorama" + img + kSmall + " --size 120x40 -o q.png",
        "run" + img + kSmall + kSmallStartGoal + " --outdir one --outputs report",
        "run" + img + img + kSmall + kSmallStartGoal + " --outdir two --outputs report"}) {
    const Outcome r = run(args + " --json -q");
    ASSERT_EQ(r.code, 0) << args << ": " << r.err;
    nlohmann::json j;
    ASSERT_NO_THROW(j = nlohmann::json::parse(r.out)) << args << ": " << r.out;
    EXPECT_TRUE(j.is_object()) << args;
  }
  // --json and -o - both want stdout.
  for (const std::string& args : {"distance" + kSmall + " --source 120,70", "freespace" + img + kSmall,
                                  "plan --mask free.png" + kSmall + kSmallStartGoal, "birdseye" + img + kSmall}) {
    const Outcome r = run(args + " -o - --json");
    EXPECT_EQ(r.code, 64) << args;
    EXPECT_NE(r.err.find("--json and -o - both print on stdout"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << args;
  }
}

TEST_F(Cli, StdoutThatCannotBeWrittenExitsWith73) {
  const std::string img = " " + kSmallImage;
  ASSERT_EQ(run("freespace" + img + kSmall + " -o free.png -q").code, 0);
  for (const std::string& args :
       {"plan --mask free.png" + kSmall + kSmallStartGoal + " -o -", "camera" + kSmall + " --lift 120,70",
        "camera" + kSmall, "camera" + kSmall + " --write-calib -", "distance" + kSmall + " --source 120,70 -o -",
        "freespace" + img + kSmall + " -o free2.png --json",
        "run" + img + kSmall + kSmallStartGoal + " --outdir o --outputs report --json"}) {
    const Outcome r = runWith(args + " -q", "", "/dev/full");
    EXPECT_EQ(r.code, 73) << args << ": " << r.err;
    EXPECT_NE(r.err.find("stdout"), std::string::npos) << args << ": " << r.err;
    EXPECT_EQ(lines(r.err), 1u) << args << ": " << r.err;
  }
}

TEST_F(Cli, FloatMapsAreNeverRoundedTo8Bits) {
  // distance to .png: refused before the solve, no file.
  Outcome r = run("distance" + kSmall + " --source 120,70 -o d.png");
  EXPECT_EQ(r.code, 64);
  EXPECT_NE(r.err.find("d.png: .png cannot keep the values of a 32-bit float image"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("d.png")));
  r = run("freespace " + kSmallImage + kSmall + " -o f.png --distance dc.png");
  EXPECT_EQ(r.code, 64) << r.err;
  EXPECT_FALSE(fs::exists(path("f.png")));
  // A float map's views stay float: TIFF files, and TIFF on stdout.
  ASSERT_EQ(run("distance" + kSmall + " --source 120,70 -o d.tiff -q").code, 0);
  r = run("birdseye d.tiff" + kSmall + " --size 60x50 -o b.png");
  EXPECT_EQ(r.code, 64);
  EXPECT_NE(r.err.find("write a .tiff"), std::string::npos) << r.err;
  r = runWith("panorama d.tiff" + kSmall + " --size 90x30 -o -", "", path("p.out"));
  ASSERT_EQ(r.code, 0) << r.err;
  const cv::Mat pano = cv::imread(path("p.out"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(pano.type(), CV_32F);
  ASSERT_EQ(pano.size(), cv::Size(90, 30));
  // The values are the distances' own: within the map's range, not 0-3.
  double lo = 0, hi = 0;
  cv::minMaxIdx(pano, &lo, &hi, nullptr, nullptr, pano == pano);
  const cv::Mat d = cv::imread(path("d.tiff"), cv::IMREAD_UNCHANGED);
  double dlo = 0, dhi = 0;
  cv::minMaxIdx(d, &dlo, &dhi, nullptr, nullptr, d == d);
  EXPECT_GE(lo, dlo - 1e-6);
  EXPECT_LE(hi, dhi + 1e-6);
  EXPECT_GT(hi - lo, 0.1 * (dhi - dlo));
  EXPECT_NE(hi, std::round(hi));
}

TEST_F(Cli, WriteCalibDashPrintsTheCalibration) {
  const Outcome r = run("camera --calib " + kScene + ".yaml --write-calib -");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::exists(path("-")));
  const CameraParameters a = parseCalibration(r.out, "stdout").parameters();
  const CameraParameters b = readCalibration(kScene + ".yaml").parameters();
  EXPECT_EQ(a.xi, b.xi);
  EXPECT_EQ(a.fx, b.fx);
  EXPECT_EQ(a.cx, b.cx);
  EXPECT_EQ(a.floor_height, b.floor_height);
  const Outcome both = run("camera --calib " + kScene + ".yaml --write-calib - --json");
  EXPECT_EQ(both.code, 64);
  EXPECT_TRUE(both.out.empty());
}

TEST_F(Cli, PointsOnStdinAreNumbersOrAnErrorNamingTheLine) {
  const std::string cmd = "camera --calib " + std::string(CATAGEO_TEST_DATA) + "/hyperbolic.yaml --stdin project";
  // A header of names, commas or spaces, comments and blank lines.
  Outcome r = runWith(cmd, "X, Y, Z\n1,0,0\n\n# a comment\n0 0 -1\n", "");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "X,Y,Z,u,v,valid\n1,0,0,623.5,299.5,1\n0,0,-1,nan,nan,0\n");
  struct Bad {
    std::string input, message;
  };
  for (const Bad& b : {Bad{"1,0\n", "line 1: expected 3 numbers X,Y,Z, got '1,0'"},
                       Bad{"X,Y,Z\n1,0,0\n1,0\n", "line 3: expected 3 numbers X,Y,Z, got '1,0'"},
                       Bad{"u,v\n1,0,0\n", "line 1: expected 3 numbers X,Y,Z, got 'u,v'"},
                       Bad{"1,0,0\nX,Y,Z\n", "line 2"}, Bad{"1;0;0\n", "line 1"}, Bad{"1,0,nan\n", "line 1"},
                       Bad{"", "no point given: expected lines of X,Y,Z"},
                       Bad{"# only a comment\n\n", "no point given"}}) {
    r = runWith(cmd, b.input, "");
    EXPECT_EQ(r.code, 65) << b.input;
    EXPECT_NE(r.err.find("stdin: " + b.message), std::string::npos) << b.input << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << b.input << ": " << r.out;
  }
}

TEST_F(Cli, CameraNamesWhatTheModelIs) {
  // xi = 1.2743: no central mirror has it.
  Outcome r = run("camera --calib " + std::string(CATAGEO_TEST_DATA) + "/omnidir.yaml");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("mirror        none: xi = 1.2743 > 1 fits no central mirror"), std::string::npos) << r.out;
  r = run("camera --calib " + std::string(CATAGEO_TEST_DATA) + "/omnidir.yaml --json");
  EXPECT_EQ(nlohmann::json::parse(r.out)["camera"]["mirror"], "none");
  r = run("camera --calib " + kHyperbolic);
  EXPECT_NE(r.out.find("mirror        hyperbolic\n"), std::string::npos) << r.out;
}

TEST_F(Cli, KalibrCamerasAreNamed) {
  const std::string chain = std::string(CATAGEO_TEST_DATA) + "/kalibr_camchain.yaml";
  Outcome r = run("camera --calib " + chain);
  EXPECT_EQ(r.code, 65);
  EXPECT_NE(r.err.find("a Kalibr file with 2 cameras (cam0, cam1): name the one to read (--camera"), std::string::npos)
      << r.err;
  r = run("camera --calib " + chain + " --camera cam1 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["camera"]["cx"], 370.2);
}

TEST_F(Cli, VerboseSaysWhatEachStepDid) {
  ASSERT_EQ(run("freespace " + kSmallImage + kSmall + " -o free.png -q").code, 0);
  struct Case {
    std::string args;
    std::vector<std::string> words;
  };
  for (const Case& c : {Case{"camera" + kSmall, {"read " + kSmallCamera + ": catageo, 200x150"}},
                        Case{"freespace " + kSmallImage + kSmall + " -o f.png --overwrite",
                             {"read " + kSmallImage, "colour front and threshold", "wrote f.png"}},
                        Case{"plan --mask free.png" + kSmall + kSmallStartGoal + " -o p.json",
                             {"read free.png", "floor metric, mesh of", "F2 and backtracking"}},
                        Case{"distance" + kSmall + " --source 120,70 -o d.tiff", {"mesh (grid):"}},
                        Case{"birdseye " + kSmallImage + kSmall + " --size 60x50 -o b.png", {"an image"}},
                        Case{"run " + kSmallImage + kSmall + kSmallStartGoal + " --outdir o --outputs report",
                             {"1 inputs, outputs report", "free pixels, riemannian"}}}) {
    const Outcome quiet = run(c.args + " --overwrite");
    ASSERT_EQ(quiet.code, 0) << c.args << ": " << quiet.err;
    const Outcome loud = run(c.args + " --overwrite -v");
    ASSERT_EQ(loud.code, 0) << c.args << ": " << loud.err;
    for (const std::string& w : c.words) {
      EXPECT_NE(loud.err.find(w), std::string::npos) << c.args << ": " << loud.err;
      EXPECT_EQ(quiet.err.find(w), std::string::npos) << c.args << ": " << quiet.err;
    }
  }
}

TEST_F(Cli, HelpHasExamples) {
  // help2man makes them the man pages' EXAMPLES sections.
  for (const std::string& sub : kCommands) {
    const Outcome r = run(sub + " --help");
    ASSERT_EQ(r.code, 0) << sub;
    const size_t examples = r.out.find("\nExamples:\n");
    ASSERT_NE(examples, std::string::npos) << sub << ": " << r.out;
    EXPECT_NE(r.out.find("  $ catageo " + sub + " ", examples), std::string::npos) << sub;
  }
  EXPECT_NE(run("--help").out.find("Exit codes: 0 success, 3 no path"), std::string::npos);
}

TEST_F(Cli, OverwriteReplacesRegularFilesOnly) {
  ASSERT_EQ(::mkfifo(path("out.tiff").c_str(), 0600), 0);
  ASSERT_EQ(::symlink(path("elsewhere.tiff").c_str(), path("link.tiff").c_str()), 0);
  for (const char* out : {"out.tiff", "link.tiff"}) {
    const Outcome r = run("distance" + kSmall + " --source 120,70 --overwrite -o " + out);
    EXPECT_EQ(r.code, 73) << out;
    EXPECT_NE(r.err.find("only regular files are replaced"), std::string::npos) << r.err;
  }
  struct stat st {};
  ASSERT_EQ(::lstat(path("out.tiff").c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  EXPECT_FALSE(fs::exists(path("elsewhere.tiff")));
}

TEST_F(Cli, OfTwoConcurrentWritersExactlyOneSucceeds) {
  // Pairs of processes writing the same calibration without --overwrite (46
  // of 100 pairs both succeeded when the check came before the rename).
  const std::string cmd = kBinary + " camera --calib " + kSmallCamera + " --write-calib \"$f\" -q";
  const std::string script = "for i in $(seq 25); do f=race_$i.yaml; (" + cmd + "; echo $? >a_$i) & (" + cmd +
                             "; echo $? >b_$i) & wait; done 2>/dev/null";
  ASSERT_EQ(std::system(("cd '" + dir_.string() + "' && sh -c '" + script + "'").c_str()), 0);
  for (int i = 1; i <= 25; ++i) {
    const std::string a = slurp(path("a_" + std::to_string(i))), b = slurp(path("b_" + std::to_string(i)));
    EXPECT_TRUE((a == "0\n" && b == "73\n") || (a == "73\n" && b == "0\n")) << "pair " << i << ": " << a << b;
  }
}

TEST_F(Cli, GridsBeyondTheMeshLimitAreRefusedBeforeReadingTheImage) {
  // 8000x6000 fits the pixel limit, but its domain's pixel grid does not fit
  // the mesh limit: refused from the calibration, before the (here broken
  // and wrong-sized) image is even read.
  std::ofstream(path("big.yaml")) << "model: unified\nimage_width: 8000\nimage_height: 6000\nxi: 1\nfx: 2500\n"
                                     "fy: 2500\ncx: 3999.5\ncy: 2999.5\nblind_radius: 400\nrim_radius: 2900\n"
                                     "floor_height: 0.7\n";
  std::ofstream(path("frame.png")) << "not even an image";
  for (const std::string& args : {"freespace frame.png --calib big.yaml -o f.png",
                                  "plan frame.png --calib big.yaml --start 5000,3000 --goal 3000,3000 -o p.json",
                                  "run frame.png --calib big.yaml --start 5000,3000 --goal 3000,3000 --outdir o",
                                  "distance --calib big.yaml --source 5000,3000 -o d.tiff"}) {
    const Outcome r = run(args);
    EXPECT_EQ(r.code, 65) << args;
    EXPECT_NE(r.err.find("big.yaml: the image domain of the 8000x6000 calibration has about"), std::string::npos)
        << args << ": " << r.err;
    EXPECT_NE(r.err.find("CATAGEO_MAX_MESH_VERTICES"), std::string::npos) << r.err;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
  }
  EXPECT_FALSE(fs::exists(path("o")));
}

TEST_F(Cli, AnInvalidLimitInTheEnvironmentIsAUsageError) {
  for (const char* value : {"abc", "1e9"}) {
    ::setenv("CATAGEO_MAX_PIXELS", value, 1);
    const Outcome r = run("freespace " + kSmallImage + kSmall + " -o f.png");
    ::unsetenv("CATAGEO_MAX_PIXELS");
    EXPECT_EQ(r.code, 64) << value;
    EXPECT_NE(r.err.find(std::string("CATAGEO_MAX_PIXELS=") + value + ": must be a positive integer"), std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(path("f.png")));
  }
}

TEST_F(Cli, OutputNamesUpToNameMaxAreWritten) {
  const std::string name = std::string(250, 'p') + ".json";
  const Outcome r = run("plan --mask " + kScene + "_label.png --calib " + kScene +
                        ".yaml --start 558.8,190.9 --goal 213.0,276.2 -q -o " + name);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(path(name)));
}
