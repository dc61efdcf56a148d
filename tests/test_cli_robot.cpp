// SPDX-License-Identifier: GPL-3.0-or-later
//
// The command line from the robot's side: plans from the robot and to floor
// points in metres (the robot frame), paths for controllers (JSON and CSV),
// the free space's threshold rule and warnings, body masks and the mirror
// fitted on an image. Truths come from the scenes' own files (their JSON in
// the sphere frame, their calibrations and body masks), not from the code.
#include "cli_fixture.hpp"

#include <catageo/io.hpp>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

using namespace catageo;

namespace {

const std::string kScenes = kSamples + "/scenes/";
const std::string kHall = kScenes + "obstacles_indoor_parabolic";
const std::string kHallMask = " --mask " + kHall + "_label.png --calib " + kHall + ".yaml";
// The README's example: start and goal pixels.
const std::string kReadmeStart = " --start 558.8,190.9", kReadmeGoal = " --goal 213.0,276.2";

nlohmann::json jsonFile(const std::string& file) { return nlohmann::json::parse(readFile(file)); }

// A scene's start or goal (sphere frame: x = columns, y = rows, z down) in
// the robot frame, from its documented definition: x toward the top of the
// image (-y of the sphere frame), y toward its left (-x), z up.
std::vector<double> robotFrame(const nlohmann::json& sphere_xy) {
  return {-sphere_xy[1].get<double>(), -sphere_xy[0].get<double>()};
}

std::string metres(const std::vector<double>& xy) {
  std::ostringstream os;
  os.precision(17);
  os << xy[0] << "," << xy[1];
  return os.str();
}

std::vector<std::vector<double>> csvRows(const std::string& text, std::string& header) {
  std::istringstream in(text);
  std::getline(in, header);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::istringstream fields(line);
    std::string f;
    while (std::getline(fields, f, ',')) row.push_back(f == "nan" ? NAN : std::stod(f));
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

TEST_F(Cli, AGoalInMetresEndsWhereItsPixelEnds) {
  const nlohmann::json scene = jsonFile(kHall + ".json");
  const std::vector<double> goal = robotFrame(scene["goal"]), start = robotFrame(scene["start"]);
  Outcome r = run("plan" + kHallMask + kReadmeStart + kReadmeGoal + " -o px.json -q");
  ASSERT_EQ(r.code, 0) << r.err;
  r = run("plan" + kHallMask + " --start-m " + metres(start) + " --goal-m " + metres(goal) + " -o m.json -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json px = jsonFile(path("px.json")), m = jsonFile(path("m.json"));
  // The README's pixels are the scene's points rounded to 0.1 px.
  for (const char* end : {"start", "goal"}) {
    const auto& a = px[end];
    const auto& b = m[end];
    EXPECT_LT(std::hypot(a[0].get<double>() - b[0].get<double>(), a[1].get<double>() - b[1].get<double>()), 0.1) << end;
  }
  const auto &a = px["path"].back(), &b = m["path"].back();
  EXPECT_LT(std::hypot(a[0].get<double>() - b[0].get<double>(), a[1].get<double>() - b[1].get<double>()), 0.5);
  // path_m runs from the start to the goal, in metres of the robot frame.
  EXPECT_NEAR(m["path_m"].front()[0].get<double>(), start[0], 1e-6);
  EXPECT_NEAR(m["path_m"].front()[1].get<double>(), start[1], 1e-6);
  EXPECT_NEAR(m["path_m"].back()[0].get<double>(), goal[0], 1e-6);
  EXPECT_NEAR(m["path_m"].back()[1].get<double>(), goal[1], 1e-6);
  EXPECT_EQ(m["frame"]["name"], "robot");
  EXPECT_EQ(m["frame"]["forward_angle_deg"], 0.0);
}

TEST_F(Cli, APlanFromTheRobotIsAPathAControllerCanUse) {
  const Outcome r = run("plan" + kHallMask + " --start robot" + kReadmeGoal +
                        " --max-speed 0.8 --step-m 0.1 --saturation-m 0.5 -o p.json --csv p.csv -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = jsonFile(path("p.json"));
  ASSERT_GT(j["path_m"].size(), 10u);
  EXPECT_NEAR(j["path_m"][0][0].get<double>(), 0.0, 1e-9);  // the floor below the viewpoint
  EXPECT_NEAR(j["path_m"][0][1].get<double>(), 0.0, 1e-9);
  EXPECT_EQ(j["saturation_m"], 0.5);
  const size_t n = j["path_m"].size();
  for (const char* key : {"poses", "s_m", "clearance_along_m", "velocity_mps"}) EXPECT_EQ(j[key].size(), n) << key;
  EXPECT_NEAR(j["s_m"].back().get<double>(), j["length_m"].get<double>(), 1e-6);
  for (size_t i = 0; i + 1 < n; ++i) {
    const auto &p = j["path_m"][i], &q = j["path_m"][i + 1];
    const double dx = q[0].get<double>() - p[0].get<double>(), dy = q[1].get<double>() - p[1].get<double>();
    if (i + 2 < n) EXPECT_NEAR(j["s_m"][i + 1].get<double>() - j["s_m"][i].get<double>(), 0.1, 1e-9) << i;
    // The heading points along the path (counter-clockwise from x).
    EXPECT_NEAR(j["poses"][i][2].get<double>(), std::atan2(dy, dx), 1e-9) << i;
    EXPECT_LE(j["velocity_mps"][i].get<double>(), 0.8 + 1e-12);
    EXPECT_GE(j["velocity_mps"][i].get<double>(), 0.8 * 0.05 - 1e-12);  // the speed floor, 5 %
  }
  // Clearance beyond the saturation does not slow the robot.
  for (size_t i = 0; i < n; ++i)
    if (j["clearance_along_m"][i].get<double>() > 0.5) EXPECT_NEAR(j["velocity_mps"][i].get<double>(), 0.8, 1e-9) << i;
  // The CSV is the JSON, number for number.
  std::string header;
  const auto rows = csvRows(readFile(path("p.csv")), header);
  EXPECT_EQ(header, "s_m,x,y,yaw,clearance_m,velocity_mps");
  ASSERT_EQ(rows.size(), n);
  for (size_t i = 0; i < n; ++i) {
    ASSERT_EQ(rows[i].size(), 6u) << i;
    EXPECT_EQ(rows[i][0], j["s_m"][i].get<double>());
    EXPECT_EQ(rows[i][1], j["poses"][i][0].get<double>());
    EXPECT_EQ(rows[i][2], j["poses"][i][1].get<double>());
    EXPECT_EQ(rows[i][3], j["poses"][i][2].get<double>());
    EXPECT_EQ(rows[i][4], j["clearance_along_m"][i].get<double>());
    EXPECT_EQ(rows[i][5], j["velocity_mps"][i].get<double>());
  }
}

TEST_F(Cli, APointBeyondTheFloorHorizonIsSaidSoOnce) {
  Outcome r = run("plan" + kHallMask + " --start robot --goal-m 30,0 -o p.json --csv p.csv");
  EXPECT_EQ(r.code, 3);
  EXPECT_EQ(r.err.rfind("catageo plan: --goal-m 30,0: goal (", 0), 0u) << r.err;
  const std::string tail = " is beyond the floor horizon: the floor metric is undefined there\n";
  ASSERT_GT(r.err.size(), tail.size());
  EXPECT_EQ(r.err.substr(r.err.size() - tail.size()), tail) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1);
  EXPECT_FALSE(fs::exists(path("p.json")));
  EXPECT_FALSE(fs::exists(path("p.csv")));
  // The same in run.
  r = run("run " + kHall + ".png --calib " + kHall + ".yaml --start robot --goal-m 30,0 --outdir out --outputs report");
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("--goal-m 30,0: goal ("), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(tail), std::string::npos) << r.err;
  // Metres need the floor's height; one start, given once.
  writeFileAtomically(path("nofloor.yaml"), "model: unified\nimage_width: 800\nimage_height: 600\nxi: 1\nfx: 285\n"
                                            "fy: 285\ncx: 399.5\ncy: 299.5\nblind_radius: 62\nrim_radius: 285\n");
  r = run("plan --mask " + kHall + "_label.png --calib nofloor.yaml --start robot --goal-m 1,0 -o p.json");
  EXPECT_EQ(r.code, 65);
  EXPECT_EQ(r.err, "catageo plan: nofloor.yaml: field 'floor_height': missing: --goal-m 1,0 is a point on the floor in "
                   "metres, which needs the viewpoint's height above the floor\n");
  r = run("plan" + kHallMask + kReadmeGoal + " -o p.json");
  EXPECT_EQ(r.code, 64);
  EXPECT_EQ(r.err, "catageo plan: give --start X,Y, --start robot or --start-m X,Y (one of them)\n");
  r = run("plan" + kHallMask + " --start robot --start-m 1,0" + kReadmeGoal + " -o p.json");
  EXPECT_EQ(r.code, 64);
  EXPECT_NE(r.err.find("--start excludes --start-m"), std::string::npos) << r.err;
}

TEST_F(Cli, RunPlansFromTheRobotAndWritesThePathsForControllers) {
  const nlohmann::json scene = jsonFile(kHall + ".json");
  const std::vector<double> goal = robotFrame(scene["goal"]);
  const Outcome r = run("run " + kHall + ".png --calib " + kHall + ".yaml --start robot --goal-m " + metres(goal) +
                        " --saturation-m 0.5 --outdir out --outputs report,paths -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json p = jsonFile(path("out/path_riemannian.json"));
  EXPECT_NEAR(p["path_m"].front()[0].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(p["path_m"].back()[0].get<double>(), goal[0], 1e-6);
  EXPECT_NEAR(p["path_m"].back()[1].get<double>(), goal[1], 1e-6);
  EXPECT_EQ(p["saturation_m"], 0.5);
  std::string header;
  EXPECT_EQ(csvRows(readFile(path("out/path_riemannian.csv")), header).size(), p["path_m"].size());
  const nlohmann::json e = jsonFile(path("out/path_euclidean.json"));
  EXPECT_EQ(csvRows(readFile(path("out/path_euclidean.csv")), header).size(), e["path_m"].size());
  // The report names the threshold's rule and its confidence.
  const nlohmann::json f = jsonFile(path("out/report.json"))["frames"][0]["free_space"];
  EXPECT_TRUE(f["threshold_method"] == "valley" || f["threshold_method"] == "otsu" ||
              f["threshold_method"] == "competing-fronts")
      << f;
  EXPECT_GE(f["confidence"].get<double>(), 0.0);
  EXPECT_LE(f["confidence"].get<double>(), 1.0);
  EXPECT_TRUE(f["warnings"].is_array());
}

TEST_F(Cli, FreeSpaceSaysHowItChoseTheThresholdAndWarnsOnStderr) {
  Outcome r = run("freespace " + kHall + ".png --calib " + kHall + ".yaml -o free.png --json --threshold 0.2 -q");
  ASSERT_EQ(r.code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["threshold_method"], "given");
  EXPECT_EQ(j["threshold"], 0.2);
  EXPECT_EQ(j["confidence"], 1.0);
  // A grey disc over a third of the seed ring: the ring's pixels there do
  // not look like the rest, which the free space says (without -v).
  cv::Mat image = cv::imread(kHall + ".png");
  cv::ellipse(image, {400, 300}, {75, 75}, 0, 0, 120, cv::Scalar(200, 60, 200), 30);
  ASSERT_TRUE(cv::imwrite(path("ring.png"), image));
  r = run("freespace ring.png --calib " + kHall + ".yaml -o free2.png --json");
  ASSERT_EQ(r.code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  ASSERT_FALSE(j["warnings"].empty()) << r.err;
  for (const auto& w : j["warnings"])
    EXPECT_NE(r.err.find("catageo freespace: warning: " + w.get<std::string>() + "\n"), std::string::npos) << r.err;
  r = run("freespace ring.png --calib " + kHall + ".yaml -o free3.png -q");
  EXPECT_EQ(r.err, "");
}

TEST_F(Cli, TheCalibrationsBodyMaskIsReportedKeptAndNeverFree) {
  const std::string base = kScenes + "tuning/tabletop_mat_body";
  const cv::Mat body = cv::imread(base + "_body.png", cv::IMREAD_GRAYSCALE) != 0;
  Outcome r = run("camera --calib " + base + ".yaml");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("body mask     " + base + "_body.png (" + std::to_string(cv::countNonZero(body)) + " px)\n"),
            std::string::npos)
      << r.out;
  // Written elsewhere, it still refers to the same mask.
  r = run("camera --calib " + base + ".yaml --write-calib copy.yaml -q");
  ASSERT_EQ(r.code, 0) << r.err;
  r = run("camera --calib copy.yaml --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["camera"]["body_mask_pixels"], cv::countNonZero(body));
  // Never free; without it (the same calibration less the key) much of it is.
  r = run("freespace " + base + ".png --calib copy.yaml -o with.png -q");
  ASSERT_EQ(r.code, 0) << r.err;
  std::string text = readFile(path("copy.yaml"));
  text = text.substr(0, text.find("body_mask:"));
  writeFileAtomically(path("nobody.yaml"), text);
  r = run("freespace " + base + ".png --calib nobody.yaml -o without.png -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const cv::Mat with = cv::imread(path("with.png"), cv::IMREAD_GRAYSCALE);
  const cv::Mat without = cv::imread(path("without.png"), cv::IMREAD_GRAYSCALE);
  EXPECT_EQ(cv::countNonZero(with & body), 0);
  EXPECT_GT(cv::countNonZero(without & body), 1000);
  // A missing mask: the calibration and the key, exit 65.
  writeFileAtomically(path("missing.yaml"), text + "body_mask: gone.png\n");
  r = run("camera --calib missing.yaml");
  EXPECT_EQ(r.code, 65);
  EXPECT_EQ(r.err.rfind("catageo camera: missing.yaml: field 'body_mask': the body mask cannot be used: gone.png", 0), 0u)
      << r.err;
}

TEST_F(Cli, TheFittedMirrorIsTheRendersCalibration) {
  // The scenes of the library's MirrorFit test: centre, rim and blind
  // radius within 0.5 px of their calibrations (whose blind radius is the
  // reflection's edge plus 3 px, the default --blind-margin). Measured: at
  // most 0.05, 0.17 and 0.41 px.
  for (const char* name : {"obstacles_indoor_parabolic", "obstacles_outdoor_hyperbolic", "tuning/office_doorway_tiles",
                           "tuning/street_sun_parabolic", "tuning/lobby_glossy_grey", "tuning/corridor_crop_carpet",
                           "tuning/warehouse_1280_hyperbolic", "tuning/rover_workshop_planks",
                           "tuning/tabletop_mat_body"}) {
    const std::string base = kScenes + name;
    const std::string image = fs::exists(base + ".png") ? base + ".png" : base + ".jpg";
    const Outcome truth = run("camera --calib " + base + ".yaml --json");
    ASSERT_EQ(truth.code, 0) << truth.err;
    const nlohmann::json c = nlohmann::json::parse(truth.out)["camera"];
    const Outcome r = run("camera --calib " + base + ".yaml --fit " + image + " --json");
    ASSERT_EQ(r.code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    const nlohmann::json& f = j["fit"];
    EXPECT_LT(std::hypot(f["centre"][0].get<double>() - c["cx"].get<double>(),
                         f["centre"][1].get<double>() - c["cy"].get<double>()),
              0.5)
        << name;
    EXPECT_NEAR(f["rim_radius"].get<double>(), c["rim_radius"].get<double>(), 0.5) << name;
    EXPECT_NEAR(j["camera"]["rim_radius"].get<double>(), c["rim_radius"].get<double>(), 0.5) << name;
    EXPECT_NEAR(j["camera"]["blind_radius"].get<double>(), c["blind_radius"].get<double>(), 0.5) << name;
    EXPECT_GT(f["rim_support"].get<double>(), 0.8) << name;
  }
  // An image that shows no mirror.
  ASSERT_TRUE(cv::imwrite(path("grey.png"), cv::Mat(600, 800, CV_8UC3, cv::Scalar(90, 90, 90))));
  const Outcome r = run("camera --fit grey.png");
  EXPECT_EQ(r.code, 65);
  EXPECT_EQ(r.err, "catageo camera: grey.png: no mirror found: too few edges to find the mirror's rim\n");
}

TEST_F(Cli, ACalibrationWithoutRadiiGetsThemFromTheImage) {
  // The hall's calibration less its radii, as an OpenCV omnidir file would
  // be: a warning says so; --fit writes them back.
  const std::string omnidir = "%YAML:1.0\n---\nimage_width: 800\nimage_height: 600\nxi: 1.0\n"
                              "camera_matrix: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n"
                              "  data: [250., 0., 399.5, 0., 250., 299.5, 0., 0., 1.]\n"
                              "distortion_coefficients: !!opencv-matrix\n  rows: 1\n  cols: 4\n  dt: d\n"
                              "  data: [0., 0., 0., 0.]\n";
  writeFileAtomically(path("omni.yaml"), omnidir);
  Outcome r = run("camera --calib omni.yaml --write-calib plain.yaml");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.rfind("catageo camera: warning: omni.yaml: blind_radius and rim_radius are unset (an OpenCV omnidir "
                        "calibration carries none): no blind spot, and the rim is the largest circle in the image; set "
                        "them with 'catageo camera --calib omni.yaml --fit IMAGE --write-calib OUT.yaml', or "
                        "--blind-radius R --rim-radius R instead of --fit\n",
                        0),
            0u)
      << r.err;
  r = run("camera --calib omni.yaml --fit " + kHall + ".png --write-calib fitted.yaml");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  r = run("camera --calib fitted.yaml --json");
  const nlohmann::json c = nlohmann::json::parse(r.out)["camera"];
  EXPECT_NEAR(c["rim_radius"].get<double>(), 285.0, 0.5);
  EXPECT_NEAR(c["blind_radius"].get<double>(), 62.017, 0.5);
  // Or by hand, without the image.
  r = run("camera --calib omni.yaml --blind-radius 60 --rim-radius 280 --write-calib hand.yaml");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  const nlohmann::json h = nlohmann::json::parse(run("camera --calib hand.yaml --json").out)["camera"];
  EXPECT_EQ(h["blind_radius"], 60.0);
  EXPECT_EQ(h["rim_radius"], 280.0);
  // An image of another size than the calibration's.
  r = run("camera --calib omni.yaml --fit " + kSmallImage);
  EXPECT_EQ(r.code, 65);
  EXPECT_NE(r.err.find("but the calibration is 800x600"), std::string::npos) << r.err;
}
