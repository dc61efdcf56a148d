// SPDX-License-Identifier: GPL-3.0-or-later
//
// catageo map: the map_server files of a disc of free floor of known radius,
// drawn into the image through the closed-form unified model (free inside,
// an occupied ring at the radius, unknown behind), read back as map_server
// reads them; and bad input refused with one line and its exit code, with
// nothing written.
#include "cli_fixture.hpp"

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cctype>
#include <cmath>
#include <cstring>
#include <regex>

namespace {

// The 800x600 hyperbolic sample camera (data/calib/hyperbolic_800x600.yaml):
// no distortion, no skew, the floor 0.70 m below the viewpoint.
const double kXi = 15.0 / 17.0, kF = 420.0 * (23.0 / 17.0 - 15.0 / 17.0), kCx = 399.5, kCy = 299.5, kH = 0.70;

// The robot-frame floor point (x forward = image up, y left = image left)
// that pixel (u, v) sees; false above the horizon.
bool floorOfPixel(double u, double v, cv::Vec2d& xy) {
  const double x = (u - kCx) / kF, y = (v - kCy) / kF, r2 = x * x + y * y;
  const double a = (kXi + std::sqrt(1 + (1 - kXi * kXi) * r2)) / (1 + r2);
  const double sx = a * x, sy = a * y, sz = a - kXi;
  if (!(sz > 0)) return false;
  xy = {-kH * sy / sz, -kH * sx / sz};
  return true;
}

// The pixel of robot-frame floor point xy.
cv::Vec2d pixelOfFloor(const cv::Vec2d& xy) {
  const cv::Vec3d X(-xy[1], -xy[0], kH), s = X / cv::norm(X);
  return {kF * s[0] / (s[2] + kXi) + kCx, kF * s[1] / (s[2] + kXi) + kCy};
}

// The floor size [m] of one pixel at xy: the larger of its radial and
// tangential sizes, by finite differences of the projection.
double pixelSize(const cv::Vec2d& xy) {
  const double h = 1e-3;
  const cv::Vec2d radial = xy / cv::norm(xy), tangential(-radial[1], radial[0]);
  const cv::Vec2d u0 = pixelOfFloor(xy);
  return h / std::min(cv::norm(pixelOfFloor(xy + h * radial) - u0), cv::norm(pixelOfFloor(xy + h * tangential) - u0));
}

// A binary PGM (P5, maxval 255) as netpbm defines it: four header tokens,
// '#' comments to the end of their line, one whitespace, the pixels.
cv::Mat readPgm(const std::string& data) {
  std::vector<std::string> tokens;
  size_t k = 0;
  while (tokens.size() < 4 && k < data.size()) {
    if (data[k] == '#') {
      k = data.find('\n', k);
      if (k == std::string::npos) break;
    } else if (std::isspace(static_cast<unsigned char>(data[k]))) {
      ++k;
    } else {
      const size_t start = k;
      while (k < data.size() && !std::isspace(static_cast<unsigned char>(data[k]))) ++k;
      tokens.push_back(data.substr(start, k - start));
    }
  }
  if (tokens.size() < 4 || k >= data.size()) {
    ADD_FAILURE() << "not a PGM";
    return {};
  }
  EXPECT_EQ(tokens[0], "P5");
  EXPECT_EQ(tokens[3], "255");
  const int w = std::stoi(tokens[1]), h = std::stoi(tokens[2]);
  ++k;  // the single whitespace before the pixels
  EXPECT_EQ(data.size() - k, static_cast<size_t>(w) * h);
  if (data.size() - k != static_cast<size_t>(w) * h) return {};
  cv::Mat m(h, w, CV_8U);
  std::memcpy(m.data, data.data() + k, data.size() - k);
  return m;
}

std::string yamlField(const std::string& yaml, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(yaml, m, std::regex("(^|\n)" + key + ": ([^\n]*)"))) return "";
  return m[2];
}

}  // namespace

TEST_F(Cli, MapOfADiscOfFreeFloorIsFreeInsideOccupiedAtItsRadiusUnknownBehind) {
  const double R = 2.0, r = 0.05;
  const int W = 120, H = 104;
  cv::Mat mask = cv::Mat::zeros(600, 800, CV_8U);
  for (int v = 0; v < mask.rows; ++v)
    for (int u = 0; u < mask.cols; ++u) {
      cv::Vec2d xy;
      if (floorOfPixel(u, v, xy) && cv::norm(xy) < R) mask.at<uchar>(v, u) = 255;
    }
  ASSERT_TRUE(cv::imwrite(path("disc.png"), mask));
  const Outcome o = run("map --mask disc.png --calib " + kHyperbolic + " --resolution 0.05 --size 120x104 -o map.yaml --json -q");
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_EQ(o.err, "");

  // The YAML: map_server's fields, the robot at the map's centre.
  const std::string yaml = slurp(path("map.yaml"));
  EXPECT_EQ(yamlField(yaml, "image"), "map.pgm");
  EXPECT_EQ(yamlField(yaml, "mode"), "trinary");
  EXPECT_EQ(yamlField(yaml, "negate"), "0");
  EXPECT_DOUBLE_EQ(std::stod(yamlField(yaml, "resolution")), r);
  EXPECT_DOUBLE_EQ(std::stod(yamlField(yaml, "occupied_thresh")), 0.65);
  EXPECT_DOUBLE_EQ(std::stod(yamlField(yaml, "free_thresh")), 0.196);
  double ox = NAN, oy = NAN, oz = NAN;
  ASSERT_EQ(std::sscanf(yamlField(yaml, "origin").c_str(), "[%lf, %lf, %lf]", &ox, &oy, &oz), 3) << yaml;
  EXPECT_NEAR(ox, -W * r / 2, 1e-12);
  EXPECT_NEAR(oy, -H * r / 2, 1e-12);
  EXPECT_EQ(oz, 0.0);

  // The PGM: its lower-left corner at the origin, so image row k is the
  // map's row H-1-k, at y = oy + (H-1-k + 1/2) r.
  const cv::Mat pgm = readPgm(slurp(path("map.pgm")));
  ASSERT_EQ(pgm.size(), cv::Size(W, H));
  double e = 0.0;  // the ring's pixels lie within e of R on the floor
  for (int k = 0; k < 16; ++k) e = std::max(e, 1.5 * pixelSize(R * cv::Vec2d(std::cos(k * CV_PI / 8), std::sin(k * CV_PI / 8))));
  const double half = r / std::sqrt(2.0);
  int free = 0, occupied = 0, unknown = 0;
  for (int k = 0; k < H; ++k)
    for (int j = 0; j < W; ++j) {
      const double x = ox + (j + 0.5) * r, y = oy + (H - 1 - k + 0.5) * r, rho = std::hypot(x, y);
      const int v = pgm.at<uchar>(k, j);
      ASSERT_TRUE(v == 254 || v == 0 || v == 205) << v;
      free += v == 254, occupied += v == 0, unknown += v == 205;
      if (v == 0) EXPECT_LE(std::abs(rho - R), half + e) << k << "," << j;
      if (v == 254) EXPECT_LE(rho, R + half + e) << k << "," << j;
      if (rho + half < R - e) EXPECT_EQ(v, 254) << k << "," << j;  // the footprint too
      if (rho - half > R + e) EXPECT_EQ(v, 205) << k << "," << j;
    }
  EXPECT_GT(occupied, 0.9 * 2 * CV_PI * R / r);  // the ring goes round

  const nlohmann::json j = nlohmann::json::parse(o.out);
  EXPECT_EQ(j["map"], "map.yaml");
  EXPECT_EQ(j["image"], "map.pgm");
  EXPECT_EQ(j["width"], W);
  EXPECT_EQ(j["height"], H);
  EXPECT_EQ(j["resolution"], r);
  EXPECT_NEAR(j["origin_m"][0].get<double>(), ox, 1e-12);
  EXPECT_NEAR(j["origin_m"][1].get<double>(), oy, 1e-12);
  EXPECT_EQ(j["free_cells"], free);
  EXPECT_EQ(j["occupied_cells"], occupied);
  EXPECT_EQ(j["unknown_cells"], unknown);

  // --footprint unknown: the cells round the robot that no ray sees
  // (the blind spot's floor) are unknown, the rest of the map unchanged.
  ASSERT_EQ(run("map --mask disc.png --calib " + kHyperbolic +
                " --resolution 0.05 --size 120x104 --footprint unknown -o foot.yaml -q")
                .code,
            0);
  const cv::Mat foot = readPgm(slurp(path("foot.pgm")));
  EXPECT_EQ(foot.at<uchar>(H / 2, W / 2), 205);  // the robot stands on unseen floor
  EXPECT_EQ(pgm.at<uchar>(H / 2, W / 2), 254);
  cv::Mat changed = foot != pgm;
  for (int k = 0; k < H; ++k)
    for (int jj = 0; jj < W; ++jj)
      if (changed.at<uchar>(k, jj)) {
        EXPECT_EQ(foot.at<uchar>(k, jj), 205);
        EXPECT_EQ(pgm.at<uchar>(k, jj), 254);
      }
}

TEST_F(Cli, MapOfAnImageExtractsItsFreeSpaceFirst) {
  const Outcome o = run("map " + kSmallImage + " --calib " + kSmallCamera + " --resolution 0.1 --size 60x50 -o m.yaml");
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_EQ(o.err.rfind("catageo map: wrote m.yaml and m.pgm: 60x50 cells, ", 0), 0u) << o.err;
  const cv::Mat pgm = readPgm(slurp(path("m.pgm")));
  ASSERT_EQ(pgm.size(), cv::Size(60, 50));
  EXPECT_EQ(pgm.at<uchar>(25, 30), 254);  // the robot's cell
  EXPECT_GT(cv::countNonZero(pgm == 0), 0);    // the hall's walls and boxes
  EXPECT_GT(cv::countNonZero(pgm == 205), 0);  // behind them
}

TEST_F(Cli, MapRefusesBadInputWithOneLineAndWritesNothing) {
  ASSERT_TRUE(cv::imwrite(path("mask.png"), cv::Mat(600, 800, CV_8U, cv::Scalar(255))));
  ASSERT_TRUE(cv::imwrite(path("small.png"), cv::Mat(60, 80, CV_8U, cv::Scalar(255))));
  {
    std::ifstream in(kHyperbolic);
    std::ofstream out(path("nofloor.yaml"));
    for (std::string line; std::getline(in, line);)
      if (line.rfind("floor_height", 0) != 0) out << line << "\n";
  }
  const std::string calib = " --calib " + kHyperbolic;
  struct Case {
    std::string args;
    int code;
    std::string message;
  };
  for (const Case& c : {
           Case{"map mask.png --mask mask.png" + calib + " -o m.yaml", 64,
                "catageo map: give an IMAGE or --mask MASK.png, not both\n"},
           Case{"map" + calib + " -o m.yaml", 64, "catageo map: give an IMAGE or --mask MASK.png, not both\n"},
           Case{"map --mask mask.png" + calib + " -o -", 64,
                "catageo map: -o: a map is two files (YAML and PGM): give a file name, not -\n"},
           Case{"map --mask mask.png" + calib + " --size 0x10 -o m.yaml", 64, "catageo map: --size 0x10: expected WxH, 1 to 16384 pixels each\n"},
           Case{"map --mask mask.png" + calib + " --resolution 0 -o m.yaml", 64, "catageo map: --resolution: Value 0 not in range 0.001000 to 100.000000; see 'catageo map --help'\n"},
           Case{"map --mask mask.png" + calib + " --footprint maybe -o m.yaml", 64, "catageo map: --footprint: maybe not in {free,unknown}; see 'catageo map --help'\n"},
           Case{"map --mask mask.png --calib nofloor.yaml -o m.yaml", 65, "catageo map: calibration: field 'floor_height': missing: the floor metric, floor distances and "
                "bird's-eye views need the viewpoint's height above the floor\n"},
           Case{"map --mask small.png" + calib + " -o m.yaml", 65, "catageo map: small.png: the image is 80x60 but the camera's images are 800x600\n"},
           Case{"map --mask missing.png" + calib + " -o m.yaml", 66, "catageo map: missing.png: cannot open: No such file or directory\n"},
           Case{"map --mask mask.png" + calib + " -o nodir/m.yaml", 73, "catageo map: nodir/m.pgm: cannot create a file in its directory: No such file or directory\n"},
       }) {
    const Outcome r = run(c.args);
    EXPECT_EQ(r.code, c.code) << c.args << ": " << r.err;
    EXPECT_EQ(r.err, c.message) << c.args;
    EXPECT_EQ(r.out, "") << c.args;
    EXPECT_FALSE(fs::exists(path("m.yaml")) || fs::exists(path("m.pgm"))) << c.args;
  }
  // An existing YAML or PGM is kept without --overwrite, and neither file
  // is written; with --overwrite both are.
  for (const std::string& existing : {"m.yaml", "m.pgm"}) {
    fs::remove(path("m.yaml")), fs::remove(path("m.pgm"));
    std::ofstream(path(existing)) << "keep";
    const Outcome r = run("map --mask mask.png" + calib + " -o m.yaml");
    EXPECT_EQ(r.code, 73) << existing;
    EXPECT_EQ(r.err, "catageo map: " + existing + ": exists (use --overwrite to replace it)\n");
    EXPECT_EQ(slurp(path(existing)), "keep");
    EXPECT_EQ(fs::exists(path("m.yaml")) + fs::exists(path("m.pgm")), 1) << existing;
    const Outcome w = run("map --mask mask.png" + calib + " -o m.yaml --overwrite -q");
    EXPECT_EQ(w.code, 0) << w.err;
    EXPECT_EQ(slurp(path("m.pgm")).rfind("P5", 0), 0u);
    EXPECT_EQ(yamlField(slurp(path("m.yaml")), "image"), "m.pgm");
  }
}

TEST_F(Cli, RunWritesTheMapOfEachFrameAsMapDoes) {
  // `run --outputs map`: the same files as `catageo map` of the frame (the
  // disc test above checks what they say), their figures in the report.
  Outcome o = run("map " + kSmallImage + " --calib " + kSmallCamera + " --resolution 0.1 --size 60x50 -o m.yaml");
  ASSERT_EQ(o.code, 0) << o.err;
  o = run("run " + kSmallImage + " --calib " + kSmallCamera + kSmallStartGoal +
          " --outputs report,map --map-resolution 0.1 --map-size 60x50 --outdir out -q");
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_EQ(slurp(path("out/map.pgm")), slurp(path("m.pgm")));
  const std::string yaml = slurp(path("out/map.yaml"));
  EXPECT_NE(yaml.find("image: map.pgm"), std::string::npos) << yaml;
  EXPECT_EQ(yaml.substr(yaml.find("resolution")), slurp(path("m.yaml")).substr(slurp(path("m.yaml")).find("resolution")));
  const nlohmann::json report = nlohmann::json::parse(slurp(path("out/report.json")));
  const nlohmann::json& frame = report.contains("frames") ? report["frames"][0] : report;
  EXPECT_EQ(frame["map"]["width"], 60);
  EXPECT_EQ(frame["map"]["free_cells"].get<int>() + frame["map"]["occupied_cells"].get<int>() +
                frame["map"]["unknown_cells"].get<int>(),
            60 * 50);
  // An existing map is found before the work, and nothing else is written.
  o = run("run " + kSmallImage + " --calib " + kSmallCamera + kSmallStartGoal + " --outputs map --outdir out");
  EXPECT_EQ(o.code, 73) << o.err;
  EXPECT_NE(o.err.find("out/map.yaml: exists (use --overwrite to replace it)"), std::string::npos) << o.err;
  // Without floor_height there are no metres to lay the map in.
  std::string calib = slurp(kSmallCamera);
  calib = std::regex_replace(calib, std::regex("floor_height:[^\n]*\n"), "");
  std::ofstream(path("nofloor.yaml")) << calib;
  o = run("run " + kSmallImage + " --calib nofloor.yaml" + kSmallStartGoal + " --outputs report,map --outdir out2");
  EXPECT_EQ(o.code, 65) << o.err;
  EXPECT_NE(o.err.find("field 'floor_height': missing: the map output"), std::string::npos) << o.err;
  EXPECT_FALSE(fs::exists(path("out2/map.yaml")));
}
