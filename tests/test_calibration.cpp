// SPDX-License-Identifier: GPL-3.0-or-later
//
// Calibration files in the three formats, round trips, and malformed files
// rejected with a message naming the file, the field and the problem.
#include "bad_calibrations.hpp"
#include "endless_fifo.hpp"
#include "error_message.hpp"

#include <catageo/calibration.hpp>
#include <catageo/error.hpp>
#include <catageo/io.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <functional>

using namespace catageo;

namespace {
const std::string kData = CATAGEO_TEST_DATA;

std::string messageOf(const std::string& file) {
  try {
    readCalibration(kData + "/bad/" + file);
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << "must name the file";
    return e.what();
  }
  ADD_FAILURE() << file << " was accepted";
  return "";
}
}  // namespace

TEST(Calibration, ReadsCatageoFormat) {
  CalibrationFormat f{};
  const UnifiedCamera cam = readCalibration(kData + "/hyperbolic.yaml", &f);
  EXPECT_EQ(f, CalibrationFormat::Catageo);
  const CameraParameters& p = cam.parameters();
  EXPECT_EQ(p.image_size, cv::Size(800, 600));
  EXPECT_DOUBLE_EQ(p.xi, 15.0 / 17.0);
  EXPECT_DOUBLE_EQ(p.fx, 420.0 * 8.0 / 17.0);
  EXPECT_EQ(p.cx, 399.5);
  EXPECT_EQ(p.blind_radius, 48.0);
  EXPECT_EQ(p.rim_radius, 287.0);
  EXPECT_EQ(p.floor_height, 0.70);
}

TEST(Calibration, ReadsOpenCVOmnidirYamlAndXml) {
  for (const char* file : {"/omnidir.yaml", "/omnidir.xml"}) {
    CalibrationFormat f{};
    const UnifiedCamera cam = readCalibration(kData + file, &f);
    EXPECT_EQ(f, CalibrationFormat::OpenCVOmnidir) << file;
    const CameraParameters& p = cam.parameters();
    EXPECT_EQ(p.image_size, cv::Size(1280, 960));
    EXPECT_EQ(p.xi, 1.2743);
    EXPECT_EQ(p.fx, 765.03);
    EXPECT_EQ(p.skew, 1.2);
    EXPECT_EQ(p.cx, 641.12);
    EXPECT_EQ(p.fy, 763.91);
    EXPECT_EQ(p.cy, 482.15);
    EXPECT_EQ(p.distortion, cv::Vec4d(-0.2314, 0.0412, 1.2e-4, -3.4e-4));
  }
}

TEST(Calibration, ReadsTheNamedCameraOfAKalibrCamchain) {
  CalibrationFormat f{};
  const UnifiedCamera cam = readCalibration(kData + "/kalibr_camchain.yaml", CalibrationOptions{"cam0"}, &f);
  EXPECT_EQ(f, CalibrationFormat::Kalibr);
  const CameraParameters& p = cam.parameters();
  EXPECT_EQ(p.image_size, cv::Size(752, 480));
  EXPECT_EQ(p.xi, 0.9281);
  EXPECT_EQ(p.fx, 461.27);
  EXPECT_EQ(p.fy, 460.81);
  EXPECT_EQ(p.cx, 367.53);
  EXPECT_EQ(p.cy, 247.71);
  EXPECT_EQ(p.distortion, cv::Vec4d(-0.0373, 0.00524, 0.000184, -0.000412));
  const CameraParameters q = readCalibration(kData + "/kalibr_camchain.yaml", CalibrationOptions{"cam1"}).parameters();
  EXPECT_EQ(q.xi, 0.9310);
  EXPECT_EQ(q.cx, 370.2);
  EXPECT_EQ(q.distortion, cv::Vec4d(-0.0401, 0.0061, 0.0002, -0.0003));
}

namespace {
const auto dataErrorOf = catageo::test::messageOf<DataError>;

const char* kUnified = "model: unified\nimage_width: 800\nimage_height: 600\nxi: 0.9\nfx: 200\nfy: 200\n"
                       "cx: 399.5\ncy: 299.5\n";
}  // namespace

TEST(Calibration, AKalibrFileWithSeveralCamerasNeedsOneNamed) {
  const std::string file = kData + "/kalibr_camchain.yaml";
  std::string msg = dataErrorOf([&] { readCalibration(file); });
  EXPECT_NE(msg.find("a Kalibr file with 2 cameras (cam0, cam1): name the one to read"), std::string::npos) << msg;
  msg = dataErrorOf([&] { readCalibration(file, CalibrationOptions{"cam7"}); });
  EXPECT_NE(msg.find("no camera 'cam7' in this Kalibr file (it has cam0, cam1)"), std::string::npos) << msg;
  // One camera needs no name; other formats have no names.
  const std::string one = "cam0:\n  camera_model: omni\n  intrinsics: [0.9, 200, 200, 399.5, 299.5]\n"
                          "  resolution: [800, 600]\n";
  EXPECT_EQ(parseCalibration(one, "one.yaml").parameters().fx, 200.0);
  msg = dataErrorOf([&] { parseCalibration(kUnified, "own.yaml", CalibrationOptions{"cam0"}); });
  EXPECT_NE(msg.find("own.yaml: camera 'cam0' was asked for, but a catageo calibration describes one camera"),
            std::string::npos) << msg;
}

TEST(Calibration, YamlAnchorsAliasesAndMergeKeysAreFollowed) {
  // Kalibr's second camera shares the first's fields and overrides two.
  const std::string chain =
      "cam0: &c0\n  camera_model: omni\n  distortion_model: radtan\n  distortion_coeffs: &d [0.01, 0, 0, 0]\n"
      "  intrinsics: [0.9, 200, 200, 399.5, 299.5]\n  resolution: [800, 600]\n"
      "cam1:\n  <<: *c0\n  intrinsics: [0.8, 210, 210, 400.5, 300.5]\n  distortion_coeffs: *d\n";
  const CameraParameters p = parseCalibration(chain, "chain.yaml", CalibrationOptions{"cam1"}).parameters();
  EXPECT_EQ(p.xi, 0.8);
  EXPECT_EQ(p.fx, 210.0);
  EXPECT_EQ(p.image_size, cv::Size(800, 600));
  EXPECT_EQ(p.distortion, cv::Vec4d(0.01, 0, 0, 0));
  // A list of merged mappings: the first that gives a field wins.
  const std::string own = "a: &a {fx: 200, fy: 200}\nb: &b {fx: 300, cx: 399.5}\nmodel: unified\n<<: [*a, *b]\n"
                          "image_width: 800\nimage_height: 600\nxi: 0.9\ncy: 299.5\n";
  const CameraParameters q = parseCalibration(own, "own.yaml").parameters();
  EXPECT_EQ(q.fx, 200.0);
  EXPECT_EQ(q.cx, 399.5);
  const std::string msg = dataErrorOf([&] { parseCalibration(std::string(kUnified) + "<<: 5\n", "m.yaml"); });
  EXPECT_NE(msg.find("a merge key ('<<') needs a mapping or a list of mappings (line 9)"), std::string::npos) << msg;
}

TEST(Calibration, YamlTagsSayWhatAValueIs) {
  const std::string base = "model: unified\nimage_width: 800\nimage_height: 600\nxi: 0.9\nfy: 200\n"
                           "cx: 399.5\ncy: 299.5\n";
  EXPECT_EQ(parseCalibration(base + "fx: !!float 200\n", "t.yaml").parameters().fx, 200.0);
  const std::string msg = dataErrorOf([&] { parseCalibration(base + "fx: !!str 200\n", "t.yaml"); });
  EXPECT_NE(msg.find("field 'fx': must be a number, got a string"), std::string::npos) << msg;
}

TEST(Calibration, WritesItsOwnFormatAndReadsItBackExactly) {
  for (const char* file : {"/omnidir.yaml", "/kalibr_camchain.yaml", "/hyperbolic.yaml"}) {
    const UnifiedCamera cam =
        readCalibration(kData + file, CalibrationOptions{std::string(file).find("kalibr") != std::string::npos ? "cam0" : ""});
    const auto out = std::filesystem::temp_directory_path() / ("catageo_rt_" + std::to_string(::getpid()) + ".yaml");
    writeCalibration(out.string(), cam);
    CalibrationFormat f{};
    const UnifiedCamera back = readCalibration(out.string(), &f);
    std::filesystem::remove(out);
    EXPECT_EQ(f, CalibrationFormat::Catageo);
    const CameraParameters &a = cam.parameters(), &b = back.parameters();
    EXPECT_EQ(a.image_size, b.image_size);
    EXPECT_EQ(a.xi, b.xi) << file;
    EXPECT_EQ(a.fx, b.fx);
    EXPECT_EQ(a.fy, b.fy);
    EXPECT_EQ(a.cx, b.cx);
    EXPECT_EQ(a.cy, b.cy);
    EXPECT_EQ(a.skew, b.skew);
    EXPECT_EQ(a.distortion, b.distortion);
    EXPECT_EQ(a.blind_radius, b.blind_radius);
    EXPECT_EQ(a.rim_radius, b.rim_radius);
    EXPECT_EQ(a.floor_height, b.floor_height);
  }
}

TEST(Calibration, WriteRefusesToOverwriteWhenAskedNotTo) {
  const UnifiedCamera cam = readCalibration(kData + "/hyperbolic.yaml");
  const auto out = std::filesystem::temp_directory_path() / ("catageo_ow_" + std::to_string(::getpid()) + ".yaml");
  writeFileAtomically(out.string(), "keep me");
  EXPECT_THROW(writeCalibration(out.string(), cam, false), IoError);
  EXPECT_EQ(readFile(out.string()), "keep me");
  std::filesystem::remove(out);
}

TEST(Calibration, MissingFileIsAnIoError) {
  try {
    readCalibration(kData + "/does_not_exist.yaml");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_EQ(e.operation(), IoError::Operation::Read);
    EXPECT_NE(std::string(e.what()).find("does_not_exist.yaml"), std::string::npos);
  }
}

using catageo::test::BadCalibration;

class MalformedCalibration : public ::testing::TestWithParam<BadCalibration> {};

TEST_P(MalformedCalibration, IsRejectedWithTheRightMessage) {
  const BadCalibration c = GetParam();
  const std::string msg = messageOf(c.file);
  if (*c.field) EXPECT_NE(msg.find(std::string("field '") + c.field + "'"), std::string::npos) << msg;
  EXPECT_NE(msg.find(c.words), std::string::npos) << msg;
}

INSTANTIATE_TEST_SUITE_P(Files, MalformedCalibration, ::testing::ValuesIn(catageo::test::badCalibrations()),
                         catageo::test::badCalibrationName);

TEST(MalformedCalibration, TheTableListsEveryFileOfTheCorpus) {
  size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(kData + "/bad")) {
    ++files;
    const std::string name = e.path().filename().string();
    const auto& all = catageo::test::badCalibrations();
    EXPECT_TRUE(std::any_of(all.begin(), all.end(), [&](const BadCalibration& c) { return name == c.file; })) << name;
  }
  EXPECT_EQ(files, catageo::test::badCalibrations().size());
}

TEST(MirrorFit, FindsTheRimAndBlindSpotOfTheRenders) {
  // The renders' calibrations are exact (centre, rim); their blind radius
  // is the mast's top edge plus a 3 px margin. The fit misses on two
  // scenes: the corridor, whose straight walls outvote the mirror's
  // circles, and the crossroads, whose rim lies against a sky gradient
  // (docs/camera.md).
  const std::string scenes = std::string(CATAGEO_SAMPLE_DATA) + "/scenes/";
  for (const char* name : {"obstacles_indoor_parabolic", "obstacles_outdoor_hyperbolic", "tuning/office_doorway_tiles",
                           "tuning/street_sun_parabolic", "tuning/lobby_glossy_grey", "tuning/corridor_crop_carpet",
                           "tuning/warehouse_1280_hyperbolic", "tuning/rover_workshop_planks",
                           "tuning/tabletop_mat_body"}) {
    const UnifiedCamera cam = readCalibration(scenes + name + ".yaml");
    cv::Mat image = cv::imread(scenes + name + ".png", cv::IMREAD_UNCHANGED);
    if (image.empty()) image = cv::imread(scenes + name + ".jpg", cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(image.empty()) << name;
    const MirrorFit f = fitMirror(image);
    const CameraParameters& p = cam.parameters();
    EXPECT_LT(std::hypot(f.centre.x - p.cx, f.centre.y - p.cy), 0.5) << name;
    EXPECT_NEAR(f.rim_radius, p.rim_radius, 0.5) << name;
    EXPECT_NEAR(f.blind_radius, p.blind_radius - 3.0, 1.5) << name;
    EXPECT_GT(f.rim_support, 0.8) << name;
  }
  EXPECT_THROW(fitMirror(cv::Mat(300, 400, CV_8UC3, cv::Scalar(90, 90, 90))), DataError);  // nothing to find
  EXPECT_THROW(fitMirror(cv::Mat()), DataError);
}

TEST(Calibration, ReadsStopAtOneMebibyte) {
  // As --calib /dev/zero: refused after 1 MiB, not after reading 4 GB.
  const std::string fifo = (std::filesystem::temp_directory_path() / ("catageo_calfifo_" + std::to_string(::getpid()))).string();
  catageo::test::EndlessFifo feed(fifo, "model: unified\n# ");
  const std::string msg = dataErrorOf([&] { readCalibration(fifo); });
  EXPECT_NE(msg.find("larger than 1 MiB (a calibration file is never that large)"), std::string::npos) << msg;
  EXPECT_LE(feed.written(), (size_t{1} << 20) + catageo::test::EndlessFifo::kPipeSlack);
}

TEST(Calibration, TheDegenerateParametersOfTheCorpusAreRefusedFromTheirText) {
  // The same refusals from text, for the other formats' field names.
  const std::string kalibr = "cam0:\n  camera_model: omni\n  intrinsics: [1e300, 200, 200, 399.5, 299.5]\n"
                             "  resolution: [800, 600]\n";
  std::string msg = dataErrorOf([&] { parseCalibration(kalibr, "k.yaml"); });
  EXPECT_NE(msg.find("field 'cam0.intrinsics': xi = 1e+300 lifts only the pixels within 0 px"), std::string::npos) << msg;
  const std::string omnidir = "image_width: 800\nimage_height: 600\nxi: 0.9\n"
                              "camera_matrix: {rows: 3, cols: 3, data: [1e308, 0, 399.5, 0, 200, 299.5, 0, 0, 1]}\n";
  msg = dataErrorOf([&] { parseCalibration(omnidir, "o.yaml"); });
  EXPECT_NE(msg.find("field 'camera_matrix': a pixel at the principal point spans"), std::string::npos) << msg;
}

namespace {

// A scratch folder, removed at the end of the test.
struct Scratch {
  std::filesystem::path dir;
  explicit Scratch(const std::string& name)
      : dir(std::filesystem::temp_directory_path() / ("catageo_" + name + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir / "masks");
  }
  ~Scratch() { std::filesystem::remove_all(dir); }
  std::string operator/(const std::string& name) const { return (dir / name).string(); }
};

const std::string kOwn800x600 = "model: unified\nimage_width: 800\nimage_height: 600\nxi: 1\nfx: 240\nfy: 240\n"
                                "cx: 399.5\ncy: 299.5\nblind_radius: 20\nrim_radius: 280\nfloor_height: 0.3\n";

// A body: a bar across the view, as an 8-bit mask of 800x600.
cv::Mat barMask() {
  cv::Mat m(600, 800, CV_8U, cv::Scalar(0));
  m(cv::Rect(390, 100, 20, 400)).setTo(200);
  return m;
}

}  // namespace

TEST(Calibration, TheBodyMaskIsReadFromTheCalibrationsFolder) {
  const std::string scenes = std::string(CATAGEO_SAMPLE_DATA) + "/scenes/tuning/";
  const UnifiedCamera cam = readCalibration(scenes + "tabletop_mat_body.yaml");
  const CameraParameters& p = cam.parameters();
  ASSERT_TRUE(cam.hasBodyMask());
  EXPECT_EQ(p.body_mask_file, scenes + "tabletop_mat_body_body.png");
  const cv::Mat truth = cv::imread(scenes + "tabletop_mat_body_body.png", cv::IMREAD_GRAYSCALE) != 0;
  EXPECT_EQ(cv::countNonZero(p.body_mask != truth), 0);
  EXPECT_GT(cv::countNonZero(p.body_mask), 1000);
  // The footprint is the blind spot and the body: a body pixel far from the
  // blind spot is in it.
  cv::Point far;
  double best = 0;
  for (int y = 0; y < truth.rows; ++y)
    for (int x = 0; x < truth.cols; ++x)
      if (truth.at<uchar>(y, x) && std::hypot(x - p.cx, y - p.cy) > best) best = std::hypot(x - p.cx, y - p.cy), far = {x, y};
  ASSERT_GT(best, p.blind_radius + 5);
  EXPECT_EQ(cam.footprintMask().at<uchar>(far), 255);
}

TEST(Calibration, BodyMaskAndForwardAngleSurviveWritingAnywhere) {
  const Scratch s("body_rt");
  ASSERT_TRUE(cv::imwrite(s / "masks/body.png", barMask()));
  const std::string text = kOwn800x600 + "forward_angle: 30.5\nbody_mask: masks/body.png\n";
  writeFileAtomically(s / "c.yaml", text);
  const UnifiedCamera cam = readCalibration(s / "c.yaml");
  EXPECT_EQ(cam.parameters().forward_angle, 30.5);
  EXPECT_EQ(cam.parameters().body_mask_file, s / "masks/body.png");
  EXPECT_EQ(cv::countNonZero(cam.parameters().body_mask), 20 * 400);
  // Written beside it: the mask relative to the new file; elsewhere: its
  // absolute path. Both read back to the same camera.
  std::filesystem::create_directories(s.dir / "elsewhere");
  for (const std::string out : {s / "again.yaml", s / "elsewhere/c.yaml"}) {
    writeCalibration(out, cam);
    const std::string written = readFile(out);
    const bool beside = out == s / "again.yaml";
    const std::string ref = beside ? "masks/body.png" : std::filesystem::absolute(s / "masks/body.png").string();
    EXPECT_NE(written.find("body_mask: \"" + ref + "\"\n"), std::string::npos) << written;
    const CameraParameters b = readCalibration(out).parameters();
    EXPECT_EQ(b.forward_angle, 30.5);
    EXPECT_EQ(cv::countNonZero(b.body_mask != cam.parameters().body_mask), 0) << out;
    EXPECT_EQ(std::filesystem::absolute(b.body_mask_file).lexically_normal(),
              std::filesystem::absolute(s / "masks/body.png").lexically_normal());
  }
  // Without a body, no body_mask key; a body without a file cannot be written.
  EXPECT_EQ(formatCalibration(readCalibration(kData + "/hyperbolic.yaml")).find("body_mask"), std::string::npos);
  CameraParameters p = cam.parameters();
  p.body_mask_file.clear();
  EXPECT_THROW(formatCalibration(UnifiedCamera(p)), InvalidArgument);
}

TEST(Calibration, ABodyMaskInTextIsReadFromTheCurrentDirectory) {
  const Scratch s("body_cwd");
  ASSERT_TRUE(cv::imwrite(s / "masks/body.png", barMask()));
  const auto before = std::filesystem::current_path();
  std::filesystem::current_path(s.dir);
  std::string message;
  cv::Mat body;
  try {
    const UnifiedCamera cam = parseCalibration(kOwn800x600 + "body_mask: masks/body.png\n", "text");
    body = cam.parameters().body_mask;
    // formatCalibration writes the path as it was resolved: parsed from the
    // same directory, it is the same camera.
    body = parseCalibration(formatCalibration(cam), "again").parameters().body_mask;
  } catch (const Error& e) {
    message = e.what();
  }
  std::filesystem::current_path(before);
  EXPECT_EQ(message, "");
  EXPECT_EQ(cv::countNonZero(body), 20 * 400);
}

TEST(Calibration, ABadBodyMaskNamesTheCalibrationAndTheKey) {
  const Scratch s("body_bad");
  writeFileAtomically(s / "masks/text.png", "not an image");
  ASSERT_TRUE(cv::imwrite(s / "masks/small.png", cv::Mat(60, 80, CV_8U, cv::Scalar(255))));
  ASSERT_TRUE(cv::imwrite(s / "masks/colour.png", cv::Mat(600, 800, CV_8UC3, cv::Scalar(0, 128, 255))));
  struct Case {
    std::string value, words;
  };
  for (const Case& c : {Case{"masks/none.png", "masks/none.png"}, Case{"masks/text.png", "text.png"},
                        Case{"masks/small.png", "80x60"}, Case{"masks/colour.png", "colour"},
                        Case{"''", "must name an image file"}, Case{"5", "must be a string, got an integer"}}) {
    writeFileAtomically(s / "c.yaml", kOwn800x600 + "body_mask: " + c.value + "\n");
    const std::string msg = dataErrorOf([&] { readCalibration(s / "c.yaml"); });
    EXPECT_EQ(msg.find(s / "c.yaml: field 'body_mask': "), 0u) << msg;
    EXPECT_NE(msg.find(c.words), std::string::npos) << c.value << ": " << msg;
    EXPECT_NE(msg.find("(line 12)"), std::string::npos) << msg;
  }
  // "-" is a file of that name, not stdin.
  const std::string dash = dataErrorOf([&] { parseCalibration(kOwn800x600 + "body_mask: '-'\n", "t.yaml"); });
  EXPECT_NE(dash.find("t.yaml: field 'body_mask': the body mask cannot be used: ./-"), std::string::npos) << dash;
  for (const char* angle : {".nan", ".inf", "north"}) {
    const std::string msg = dataErrorOf([&] { parseCalibration(kOwn800x600 + "forward_angle: " + angle + "\n", "a.yaml"); });
    EXPECT_NE(msg.find("a.yaml: field 'forward_angle': must be"), std::string::npos) << msg;
  }
}
