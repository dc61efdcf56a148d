// SPDX-License-Identifier: GPL-3.0-or-later
//
// Calibration files in the three formats, round trips, and malformed files
// rejected with a message naming the file, the field and the problem.
#include "bad_calibrations.hpp"

#include <catageo/calibration.hpp>
#include <catageo/error.hpp>
#include <catageo/io.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>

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

TEST(Calibration, ReadsKalibrCamchainFirstCamera) {
  CalibrationFormat f{};
  const UnifiedCamera cam = readCalibration(kData + "/kalibr_camchain.yaml", &f);
  EXPECT_EQ(f, CalibrationFormat::Kalibr);
  const CameraParameters& p = cam.parameters();
  EXPECT_EQ(p.image_size, cv::Size(752, 480));
  EXPECT_EQ(p.xi, 0.9281);
  EXPECT_EQ(p.fx, 461.27);
  EXPECT_EQ(p.fy, 460.81);
  EXPECT_EQ(p.cx, 367.53);
  EXPECT_EQ(p.cy, 247.71);
  EXPECT_EQ(p.distortion, cv::Vec4d(-0.0373, 0.00524, 0.000184, -0.000412));
}

TEST(Calibration, WritesItsOwnFormatAndReadsItBackExactly) {
  for (const char* file : {"/omnidir.yaml", "/kalibr_camchain.yaml", "/hyperbolic.yaml"}) {
    const UnifiedCamera cam = readCalibration(kData + file);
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
