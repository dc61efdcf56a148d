// SPDX-License-Identifier: GPL-3.0-or-later
//
// Free space against the ray-traced labels of the bundled scenes.
#include <catageo/calibration.hpp>
#include <catageo/error.hpp>
#include <catageo/eikonal.hpp>
#include <catageo/freespace.hpp>

#include "freespace_cues.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

using namespace catageo;

namespace {
const std::string kScenes = std::string(CATAGEO_SAMPLE_DATA) + "/scenes/";
}

class FreeSpaceOnSample : public ::testing::TestWithParam<const char*> {};

TEST_P(FreeSpaceOnSample, MatchesTheLabel) {
  const std::string base = kScenes + GetParam();
  const UnifiedCamera cam = readCalibration(base + ".yaml");
  const cv::Mat image = cv::imread(base + ".png", cv::IMREAD_COLOR);
  const cv::Mat label = cv::imread(base + "_label.png", cv::IMREAD_GRAYSCALE) > 127;
  ASSERT_FALSE(image.empty());
  ASSERT_FALSE(label.empty());
  const FreeSpace fs = extractFreeSpace(image, cam);
  const double iou = maskIoU(fs.mask, label, cam.domainMask());
  EXPECT_GE(iou, 0.95) << GetParam() << " threshold " << fs.threshold;
  EXPECT_EQ(fs.mask.type(), CV_8U);
  EXPECT_EQ(cv::countNonZero(fs.mask & ~cam.domainMask()), 0) << "free space only inside the mirror";
  ASSERT_FALSE(fs.outlines.empty());
  // The outline encloses the free area (less its holes).
  double area = 0.0;
  for (const auto& p : fs.outlines) area += std::abs(cv::contourArea(std::vector<cv::Point2f>(p.begin(), p.end())));
  for (const auto& p : fs.holes) area -= std::abs(cv::contourArea(std::vector<cv::Point2f>(p.begin(), p.end())));
  EXPECT_NEAR(area, cv::countNonZero(fs.mask), 0.05 * cv::countNonZero(fs.mask));
}

TEST_P(FreeSpaceOnSample, TheFirstPassAtTheWorkingResolutionMatchesTheLabelToo) {
  // The default's first pass (the floor model's teacher) runs at half the
  // working resolution; at the working resolution itself the label holds
  // as well.
  const std::string base = kScenes + GetParam();
  const UnifiedCamera cam = readCalibration(base + ".yaml");
  const cv::Mat image = cv::imread(base + ".png", cv::IMREAD_COLOR);
  const cv::Mat label = cv::imread(base + "_label.png", cv::IMREAD_GRAYSCALE) > 127;
  FreeSpaceOptions one;
  one.first_pass_scale = 1.0;
  EXPECT_GE(maskIoU(extractFreeSpace(image, cam, one).mask, label, cam.domainMask()), 0.95) << GetParam();
  for (double bad : {0.0, -0.5, 1.5, std::nan("")}) {
    FreeSpaceOptions o;
    o.first_pass_scale = bad;
    EXPECT_THROW(FreeSpaceExtractor(cam, o), InvalidArgument) << bad;
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, FreeSpaceOnSample,
                         ::testing::Values("corridor_indoor_hyperbolic", "crossroads_outdoor_parabolic",
                                           "obstacles_indoor_parabolic", "obstacles_outdoor_hyperbolic"));

TEST(FreeSpace, AGivenThresholdIsUsed) {
  const std::string base = kScenes + "corridor_indoor_hyperbolic";
  const UnifiedCamera cam = readCalibration(base + ".yaml");
  const cv::Mat image = cv::imread(base + ".png");
  FreeSpaceOptions o;
  o.threshold = 0.05;
  const FreeSpace tight = extractFreeSpace(image, cam, o);
  EXPECT_EQ(tight.threshold, 0.05);
  const FreeSpace automatic = extractFreeSpace(image, cam);
  EXPECT_LT(cv::countNonZero(tight.mask), cv::countNonZero(automatic.mask));
}

TEST(FreeSpace, ThresholdIsTheHistogramValley) {
  // Two plateaus: 0.0-0.1 (floor) and 0.5-0.6 (beyond an edge).
  cv::Mat D(100, 100, CV_32F);
  cv::RNG rng(1);
  for (int y = 0; y < 100; ++y)
    for (int x = 0; x < 100; ++x) D.at<float>(y, x) = x < 50 ? rng.uniform(0.f, 0.1f) : rng.uniform(0.5f, 0.6f);
  const double t = automaticThreshold(D, 3.0);
  EXPECT_GT(t, 0.1);
  EXPECT_LT(t, 0.5);
}

TEST(FreeSpace, WithoutAValleyTheThresholdIsOtsusAndSaysSo) {
  // A ramp of distances with no valley, then a gap: Otsu splits at the gap.
  cv::Mat D(100, 100, CV_32F);
  for (int y = 0; y < 100; ++y)
    for (int x = 0; x < 100; ++x) D.at<float>(y, x) = x < 60 ? 0.01f * (x % 30) : 2.0f + 0.005f * (x - 60);
  const ThresholdChoice valley = chooseThreshold(D, 3.0);
  EXPECT_EQ(valley.method, ThresholdMethod::Valley);  // the gap is a valley
  // Uniform distances: no valley anywhere.
  for (int y = 0; y < 100; ++y)
    for (int x = 0; x < 100; ++x) D.at<float>(y, x) = 0.0003f * (y * 100 + x);
  const ThresholdChoice flat = chooseThreshold(D, 3.0);
  EXPECT_EQ(flat.method, ThresholdMethod::Otsu);
  EXPECT_NEAR(flat.threshold, 1.5, 0.05);  // Otsu halves a uniform distribution
  EXPECT_GT(flat.confidence, 0.7);         // 3/4 of a uniform's variance lies between its halves
  EXPECT_LT(flat.confidence, 0.8);
}

TEST(FreeSpace, TheFrontStopsAtTheThresholdWithoutChangingTheMask) {
  const std::string base = kScenes + "obstacles_indoor_parabolic";
  const UnifiedCamera cam = readCalibration(base + ".yaml");
  const cv::Mat image = cv::imread(base + ".png");
  FreeSpaceOptions paper;
  paper.colour_metric = ColourMetric::Paper;  // a single front and its threshold
  paper.working_scale = 1.0;  // distances not interpolated: the two masks compare pixel for pixel
  FreeSpaceExtractor extractor(cam, paper);
  const FreeSpace automatic = extractor.extract(image);
  EXPECT_EQ(automatic.threshold_method, ThresholdMethod::Valley);
  EXPECT_GT(automatic.confidence, 0.5);
  EXPECT_TRUE(automatic.warnings.empty());
  // Dc was computed only a little beyond the threshold...
  double reached = 0.0;
  cv::minMaxLoc(automatic.distance, nullptr, &reached, nullptr, nullptr, cam.domainMask());
  EXPECT_LT(reached, automatic.threshold + 0.1);
  // ... and the threshold and mask are those of the full histogram.
  FreeSpaceOptions full = paper;
  full.threshold = automatic.threshold;
  EXPECT_EQ(cv::countNonZero(extractFreeSpace(image, cam, full).mask != automatic.mask), 0);
  // The extractor gives the same again on a second frame.
  EXPECT_EQ(cv::countNonZero(extractor.extract(image).mask != automatic.mask), 0);
}

TEST(FreeSpace, ImageOfTheWrongSizeIsADataError) {
  const UnifiedCamera cam = readCalibration(kScenes + "corridor_indoor_hyperbolic.yaml");
  EXPECT_THROW(extractFreeSpace(cv::Mat(100, 100, CV_8UC3, cv::Scalar(0)), cam), DataError);
  EXPECT_THROW(extractFreeSpace(cv::Mat(), cam), DataError);
}

namespace {

struct Scored {
  double iou, precision;
};

// A scene of data/scenes/sets.json (NAME under its set's folder), with its
// body mask when it has one.
Scored scoreScene(const std::string& folder, const std::string& name, const FreeSpaceOptions& o,
                  FreeSpace* result = nullptr) {
  const std::string base = kScenes + folder + name;
  UnifiedCamera cam = readCalibration(base + ".yaml");
  const cv::Mat body = cv::imread(base + "_body.png", cv::IMREAD_GRAYSCALE);
  if (!body.empty()) {
    CameraParameters p = cam.parameters();
    p.body_mask = body;
    cam = UnifiedCamera(p);
  }
  cv::Mat image = cv::imread(base + ".png", cv::IMREAD_UNCHANGED);
  if (image.empty()) image = cv::imread(base + ".jpg", cv::IMREAD_UNCHANGED);
  const cv::Mat label = cv::imread(base + "_label.png", cv::IMREAD_GRAYSCALE) > 127;
  EXPECT_FALSE(image.empty()) << base;
  const FreeSpace fs = extractFreeSpace(image, cam, o);
  if (result) *result = fs;
  const cv::Mat domain = cam.domainMask();
  const double inter = cv::countNonZero(fs.mask & label & domain);
  return {inter / std::max(1, cv::countNonZero((fs.mask | label) & domain)),
          inter / std::max(1, cv::countNonZero(fs.mask & domain))};
}

const std::vector<std::string> kTuning = {"office_doorway_tiles", "street_sun_parabolic", "rover_workshop_planks",
                                          "lobby_glossy_grey", "corridor_crop_carpet", "park_path_sun",
                                          "tabletop_mat_body", "warehouse_1280_hyperbolic"};
const std::vector<std::string> kEvaluation = {"apartment_doorway_parabolic", "parking_sun_hyperbolic",
                                              "vehicle_body_road", "hotel_corridor_crop",
                                              "garden_deck_parabolic", "factory_agv_body", "tabletop_felt_grey",
                                              "atrium_glossy_1280"};

}  // namespace

TEST(FreeSpace, TheBodyIsNeverFreeAndTheFloorGoesOnBeneathIt) {
  // The rover's bumper frame encloses floor that joins the rest only
  // through the body: the front must pass under it.
  FreeSpace fs;
  const Scored s = scoreScene("tuning/", "rover_workshop_planks", {}, &fs);
  const cv::Mat body = cv::imread(kScenes + "tuning/rover_workshop_planks_body.png", cv::IMREAD_GRAYSCALE);
  const cv::Mat label = cv::imread(kScenes + "tuning/rover_workshop_planks_label.png", cv::IMREAD_GRAYSCALE) > 127;
  EXPECT_EQ(cv::countNonZero(fs.mask & (body != 0)), 0);
  // The floor inside the frame: label components that do not touch the
  // largest one except through the body.
  cv::Mat labels;
  const int n = cv::connectedComponents(label, labels, 8, CV_32S);
  std::vector<int> area(n, 0);
  for (int y = 0; y < labels.rows; ++y)
    for (int x = 0; x < labels.cols; ++x) ++area[labels.at<int>(y, x)];
  const int main_part = static_cast<int>(std::max_element(area.begin() + 1, area.end()) - area.begin());
  const cv::Mat enclosed = (labels != main_part) & label;
  ASSERT_GT(cv::countNonZero(enclosed), 200);
  EXPECT_GT(cv::countNonZero(fs.mask & enclosed), 0.5 * cv::countNonZero(enclosed));
  EXPECT_GT(s.iou, 0.75);
}

// The default against the paper's metric over a set of scenes: mean IoU and
// mean precision (precision is safety: free space called on an obstacle
// is a collision).
void expectBetterThanThePaper(const std::string& folder, const std::vector<std::string>& names, double iou_gain,
                              double min_precision) {
  FreeSpaceOptions paper;
  paper.colour_metric = ColourMetric::Paper;
  double ours = 0.0, theirs = 0.0, precision = 0.0;
  for (const std::string& name : names) {
    const Scored d = scoreScene(folder, name, {}), p = scoreScene(folder, name, paper);
    ours += d.iou / names.size();
    theirs += p.iou / names.size();
    precision += d.precision / names.size();
  }
  EXPECT_GT(ours, theirs + iou_gain) << folder;
  EXPECT_GT(precision, min_precision) << folder;
}

TEST(FreeSpace, TheDefaultHoldsBetterThanThePapersMetricOnTheTuningScenes) {
  // Measured: mean IoU 0.75 against 0.49, mean precision 0.93 (docs/freespace.md).
  expectBetterThanThePaper("tuning/", kTuning, 0.2, 0.88);
}

TEST(FreeSpace, TheDefaultHoldsBetterThanThePapersMetricOnTheHeldBackScenes) {
  // The evaluation set was never used to choose a default. This checks the
  // gain holds there (measured: 0.65 against 0.45, precision 0.89); the
  // issue's per-scene bar (IoU >= 0.95, precision >= 0.98) is not reached
  // yet (docs/freespace.md has the table).
  expectBetterThanThePaper("evaluation/", kEvaluation, 0.12, 0.85);
}

TEST(FreeSpace, GreyAndSixteenBitImagesWork) {
  const std::string base = kScenes + "obstacles_indoor_parabolic";
  const UnifiedCamera cam = readCalibration(base + ".yaml");
  const cv::Mat colour = cv::imread(base + ".png");
  const cv::Mat label = cv::imread(base + "_label.png", cv::IMREAD_GRAYSCALE) > 127;
  cv::Mat grey, deep;
  cv::cvtColor(colour, grey, cv::COLOR_BGR2GRAY);
  colour.convertTo(deep, CV_16UC3, 257.0);
  const FreeSpace a = extractFreeSpace(colour, cam), b = extractFreeSpace(deep, cam), g = extractFreeSpace(grey, cam);
  EXPECT_GT(maskIoU(a.mask, b.mask, cam.domainMask()), 0.99);  // the same picture
  EXPECT_GT(maskIoU(g.mask, label, cam.domainMask()), 0.9);
}

TEST(FreeSpace, TheCalibrationsBodyMaskKeepsTheRobotOutOfTheFreeSpace) {
  // The table-top robot's calibration names its body mask: read from the
  // file, it keeps the chassis, rig and cables out of the free space, which
  // the same camera without the body calls free.
  const std::string base = kScenes + "tuning/tabletop_mat_body";
  const UnifiedCamera with_body = readCalibration(base + ".yaml");
  ASSERT_TRUE(with_body.hasBodyMask());
  CameraParameters p = with_body.parameters();
  p.body_mask.release();
  p.body_mask_file.clear();
  const UnifiedCamera without_body(p);
  const cv::Mat image = cv::imread(base + ".png");
  const cv::Mat body = cv::imread(base + "_body.png", cv::IMREAD_GRAYSCALE) != 0;
  const cv::Mat outside_blind_spot = with_body.domainMask();
  const cv::Mat seen_body = body & outside_blind_spot;
  ASSERT_GT(cv::countNonZero(seen_body), 1000);
  const FreeSpace a = extractFreeSpace(image, with_body), b = extractFreeSpace(image, without_body);
  EXPECT_EQ(cv::countNonZero(a.mask & body), 0);
  EXPECT_GT(cv::countNonZero(b.mask & seen_body), 0.25 * cv::countNonZero(seen_body));
}

TEST(FreeSpace, TheFirstPassTeachesTheFloorTheNonFloorFrontNeverReached) {
  // A floor whose colour drifts with the distance from the robot (light
  // falling off), walls beyond a strong edge: the non-floor front runs
  // down the walls and stops at the edge, so it comes first nowhere on the
  // floor. The first pass must teach the floor model that floor too (the
  // non-floor front never reached it, or stopped where the floor front
  // was clearly first): taught only the seed ring's colour, the second
  // pass stopped at radius 147 of 200 (IoU 0.47).
  const UnifiedCamera cam = readCalibration(kScenes + "obstacles_indoor_parabolic.yaml");
  const CameraParameters& p = cam.parameters();
  const double floor_radius = 200.0;
  const cv::Vec3d near_colour(60, 140, 70), far_colour(80, 130, 65), wall(90, 90, 200);  // BGR
  cv::Mat image(cam.imageSize(), CV_8UC3), label(cam.imageSize(), CV_8U);
  cv::RNG rng(3);
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x) {
      const double r = std::hypot(x - p.cx, y - p.cy);
      const double t = std::clamp((r - p.blind_radius) / (floor_radius - p.blind_radius), 0.0, 1.0);
      const cv::Vec3d c = r <= floor_radius ? near_colour * (1.0 - t) + far_colour * t : wall;
      for (int k = 0; k < 3; ++k) image.at<cv::Vec3b>(y, x)[k] = cv::saturate_cast<uint8_t>(c[k] + rng.gaussian(2.0));
      label.at<uint8_t>(y, x) = r <= floor_radius ? 255 : 0;
    }
  const FreeSpace fs = extractFreeSpace(image, cam);
  const cv::Mat domain = cam.domainMask(), floor = label & domain;
  const cv::Mat first = fs.non_floor_distance <= fs.distance + 0.25 * FreeSpaceOptions{}.competing_limit;
  ASSERT_EQ(cv::countNonZero(first & floor), 0);  // the premise: nowhere near first on the floor
  const double inter = cv::countNonZero(fs.mask & floor);
  EXPECT_GT(inter / cv::countNonZero((fs.mask | label) & domain), 0.75);
  EXPECT_GT(inter / std::max(1, cv::countNonZero(fs.mask & domain)), 0.98);
}

TEST(FreeSpace, TheEdgeMetricsBoundKeepsEveryLatticeTriangleAcute) {
  // Gc = k1 v1 v1^T + max(eps, k1 / a^2) I: lengths differ by at most
  // sqrt(1 + a^2) across directions, below 1 + sqrt(2) (where a 45-degree
  // angle of the lattice turns right) exactly when a < 2.197. Random
  // tensors of every orientation and strength: none obtuse at the
  // extractor's bound a = 2.15, many at 2.4 (the bound before).
  cv::Mat t(300, 300, CV_32FC3);
  cv::RNG rng(5);
  for (int y = 0; y < t.rows; ++y)
    for (int x = 0; x < t.cols; ++x) {
      const double a = rng.uniform(0.0, CV_PI), k = std::pow(10.0, rng.uniform(-3.0, 2.0)), c = std::cos(a),
                   s = std::sin(a);
      t.at<cv::Vec3f>(y, x) = cv::Vec3f(static_cast<float>(k * c * c), static_cast<float>(k * c * s),
                                        static_cast<float>(k * s * s));
    }
  const cv::Mat principal = detail::principalEdges(t);
  cv::Mat G;
  detail::edgeMetric(principal, cv::Mat(), cv::Mat(), 1e-8, 1.0, 2.15, G);
  EXPECT_EQ(GridMetric::fromSamples(G).obtuseTriangles(), 0u);
  detail::edgeMetric(principal, cv::Mat(), cv::Mat(), 1e-8, 1.0, 2.4, G);
  EXPECT_GT(GridMetric::fromSamples(G).obtuseTriangles(), 1000u);
  // The principal part: k1 and the unit eigenvector of the tensor.
  const cv::Vec4f p = principal.at<cv::Vec4f>(7, 11);
  const cv::Vec3f q = t.at<cv::Vec3f>(7, 11);
  EXPECT_NEAR(p[0], q[0] + q[2], 1e-5 * (q[0] + q[2]));  // rank one: k1 is the trace
  EXPECT_NEAR(p[1] + p[3], 1.0, 1e-5);
}

TEST(FreeSpace, TheWorkingImageIsTheAreaAverageOpenCvMakes) {
  // Against cv::resize with INTER_AREA of the full-resolution float image:
  // every depth and channel count the extractor takes, the samples'
  // working sizes (non-integer scales), an exact half, odd sizes.
  cv::RNG rng(9);
  struct Case {
    cv::Size from, to;
  };
  for (const Case& c : {Case{{800, 600}, {446, 334}}, Case{{1280, 1024}, {418, 334}}, Case{{640, 480}, {320, 240}},
                        Case{{97, 61}, {40, 33}}, Case{{50, 50}, {49, 13}}}) {
    for (int type : {CV_8UC3, CV_8UC1, CV_8UC4, CV_8UC2, CV_16UC3, CV_32FC3, CV_64FC1}) {
      cv::Mat image(c.from, type);
      const double top = CV_MAT_DEPTH(type) == CV_8U ? 256 : CV_MAT_DEPTH(type) == CV_16U ? 65536 : 1.0;
      rng.fill(image, cv::RNG::UNIFORM, 0, top);
      cv::Mat expect;
      cv::resize(detail::workingImage(image), expect, c.to, 0, 0, cv::INTER_AREA);
      const cv::Mat got = detail::workingImage(image, c.to);
      ASSERT_EQ(got.type(), expect.type()) << c.from << " -> " << c.to << " type " << type;
      ASSERT_EQ(got.size(), expect.size());
      EXPECT_LT(cv::norm(got, expect, cv::NORM_INF), 2e-6) << c.from << " -> " << c.to << " type " << type;
    }
  }
  const cv::Mat same(20, 30, CV_8UC3, cv::Scalar(10, 20, 30));
  EXPECT_EQ(cv::norm(detail::workingImage(same, same.size()), detail::workingImage(same), cv::NORM_INF), 0.0);
  EXPECT_THROW(detail::workingImage(same, {31, 20}), InvalidArgument);
}

TEST(FreeSpace, AFramesResultDoesNotDependOnTheFrameBeforeNorOnTheLikelihoodMap) {
  // The extractor keeps its buffers from frame to frame (the parts of them
  // outside the mirror's box are written once): a frame after another one
  // gives what a fresh extractor gives it, bit for bit; without the
  // full-resolution likelihood map, the same again.
  const std::string base = kScenes + "obstacles_indoor_parabolic";
  const UnifiedCamera cam = readCalibration(base + ".yaml");
  const cv::Mat image = cv::imread(base + ".png");
  cv::Mat flipped;
  cv::flip(image, flipped, 1);
  const FreeSpace fresh = FreeSpaceExtractor(cam).extract(flipped);
  FreeSpaceOptions lean;
  lean.floor_likelihood_map = false;
  for (const FreeSpaceOptions& o : {FreeSpaceOptions(), lean}) {
    FreeSpaceExtractor extractor(cam, o);
    extractor.extract(image);
    const FreeSpace after = extractor.extract(flipped);
    auto identical = [](const cv::Mat& a, const cv::Mat& b) {  // NaN where NaN was
      return a.size() == b.size() && a.type() == b.type() && std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
    };
    EXPECT_TRUE(identical(after.mask, fresh.mask));
    EXPECT_TRUE(identical(after.distance, fresh.distance));
    EXPECT_TRUE(identical(after.non_floor_distance, fresh.non_floor_distance));
    EXPECT_EQ(after.outlines, fresh.outlines);
    EXPECT_EQ(after.confidence, fresh.confidence);
    if (o.floor_likelihood_map)
      EXPECT_TRUE(identical(after.floor_likelihood, fresh.floor_likelihood));
    else
      EXPECT_TRUE(after.floor_likelihood.empty());
  }
}

TEST(FreeSpace, AFrameTheCallerKeepsIsNotWrittenOverByTheNext) {
  // The extractor keeps its buffers from frame to frame, the maps it hands
  // out included: those are written again only once the caller lets them go.
  const std::string base = kScenes + "obstacles_indoor_parabolic";
  const UnifiedCamera cam = readCalibration(base + ".yaml");
  const cv::Mat image = cv::imread(base + ".png");
  cv::Mat flipped;
  cv::flip(image, flipped, 1);  // another frame: the same camera, other free space
  FreeSpaceExtractor extractor(cam);
  const FreeSpace kept = extractor.extract(image);
  const cv::Mat mask = kept.mask.clone(), distance = kept.distance.clone(), non_floor = kept.non_floor_distance.clone(),
                likelihood = kept.floor_likelihood.clone();
  FreeSpace next = extractor.extract(flipped);
  ASSERT_GT(cv::countNonZero(next.mask != mask), 1000);  // a different result...
  EXPECT_EQ(cv::countNonZero(kept.mask != mask), 0);     // ...beside the kept one, untouched
  auto same = [](const cv::Mat& a, const cv::Mat& b) {  // NaN where NaN was
    // NaN found with ==: OpenCV 4.6's vectorised != calls most NaN equal.
    const cv::Mat fa = a == a, fb = b == b;
    return cv::countNonZero((a != b) & fa & fb) == 0 && cv::countNonZero(fa != fb) == 0;
  };
  EXPECT_TRUE(same(kept.distance, distance));
  EXPECT_TRUE(same(kept.non_floor_distance, non_floor));
  EXPECT_TRUE(same(kept.floor_likelihood, likelihood));
  // Let go, the same frame again gives the same result in the same memory.
  const uchar* memory = next.distance.data;
  const cv::Mat next_mask = next.mask.clone();
  next = FreeSpace();
  const FreeSpace again = extractor.extract(flipped);
  EXPECT_EQ(again.distance.data, memory);
  EXPECT_EQ(cv::countNonZero(again.mask != next_mask), 0);
}
