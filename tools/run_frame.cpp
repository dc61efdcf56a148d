// SPDX-License-Identifier: GPL-3.0-or-later
#include "run_frame.hpp"

#include "pipeline.hpp"

#include <catageo/error.hpp>
#include <catageo/freespace.hpp>
#include <catageo/occupancy.hpp>
#include <catageo/planning.hpp>
#include <catageo/views.hpp>

#include <algorithm>
#include <functional>
#include <memory>
#include <sstream>

namespace catageo::cli {
namespace {

// The --outputs words, in the order of the help.
const std::vector<std::pair<std::string, Output>> kOutputWords = {
    {"report", kReport}, {"paths", kPaths}, {"maps", kMaps}, {"pictures", kPictures}, {"views", kViews}, {"map", kMap}};

// Every image file a frame may get, the output that asks for it, and
// whether it needs the floor (the bird's-eye views).
struct ImageFile {
  const char* name;
  Output output;
  bool floor;
};

const ImageFile kImageFiles[] = {
    {"mask.png", kMaps, false},
    {"colour_distance.tiff", kMaps, false},
    {"colour_distance.png", kPictures, false},
    {"clearance_riemannian.tiff", kMaps, false},
    {"clearance_riemannian.png", kPictures, false},
    {"clearance_euclidean.tiff", kMaps, false},
    {"clearance_euclidean.png", kPictures, false},
    {"potential_riemannian.tiff", kMaps, false},
    {"potential_riemannian.png", kPictures, false},
    {"potential_euclidean.tiff", kMaps, false},
    {"potential_euclidean.png", kPictures, false},
    {"paths.png", kPictures, false},
    {"birdseye.png", kViews, true},
    {"birdseye_clearance.png", kViews, true},
    {"panorama.png", kViews, false},
};

bool hasFloor(const UnifiedCamera& cam) { return cam.parameters().floor_height > 0.0; }

bool wanted(const std::string& name, const FrameSettings& o, const UnifiedCamera& cam) {
  for (const ImageFile& f : kImageFiles)
    if (name == f.name) return (o.outputs & f.output) && (!f.floor || hasFloor(cam));
  return false;
}

}  // namespace

unsigned parseOutputs(const std::string& list) {
  unsigned bits = 0;
  std::stringstream ss(list);
  std::string word;
  while (std::getline(ss, word, ',')) {
    const auto it = std::find_if(kOutputWords.begin(), kOutputWords.end(), [&](const auto& w) { return w.first == word; });
    if (it == kOutputWords.end()) {
      std::string all;
      for (const auto& w : kOutputWords) all += (all.empty() ? "" : ",") + w.first;
      throw InvalidArgument("--outputs: '" + word + "' is not one of " + all);
    }
    bits |= it->second;
  }
  if (!bits) throw InvalidArgument("--outputs: name at least one output");
  return bits;
}

std::vector<std::string> outputNames(unsigned outputs) {
  std::vector<std::string> names;
  for (const auto& w : kOutputWords)
    if (outputs & w.second) names.push_back(w.first);
  return names;
}

std::vector<std::string> frameOutputFiles(const FrameSettings& o, const UnifiedCamera& cam) {
  std::vector<std::string> files;
  for (const ImageFile& f : kImageFiles)
    if (wanted(f.name, o, cam)) files.push_back(f.name);
  if (o.outputs & kPaths) files.insert(files.end(), {"path_riemannian.json", "path_euclidean.json"});
  if ((o.outputs & kPaths) && hasFloor(cam)) files.insert(files.end(), {"path_riemannian.csv", "path_euclidean.csv"});
  if (o.outputs & kMap) files.insert(files.end(), {"map.yaml", occupancyImagePath("map.yaml")});
  if (o.outputs & kReport) files.push_back("report.json");
  return files;
}

NavigatorOptions navigatorOptions(const FrameSettings& o, const UnifiedCamera& cam) {
  NavigatorOptions n;
  n.free_space.floor_likelihood_map = false;  // no output of run shows it
  n.riemannian.metric = pathMetricOf(o.metric, cam);
  for (PlanningOptions* p : {&n.riemannian, &n.euclidean}) {
    p->saturation_m = o.saturation_m;
    p->max_speed = o.max_speed;
    p->step_m = o.step_m;
  }
  n.euclidean.metric = PathMetric::Euclidean;
  return n;
}

FrameResult processFrame(const UnifiedCamera& cam, const cv::Mat& image, const FrameSettings& o) {
  Navigator navigator(cam, navigatorOptions(o, cam));
  return processFrame(navigator, image, o);
}

FrameResult processFrame(Navigator& navigator, const cv::Mat& image, const FrameSettings& o) {
  const UnifiedCamera& cam = navigator.camera();
  const NavigatorOptions& no = navigator.options();
  FrameResult result;
  nlohmann::json& report = result.report;
  nlohmann::json stages;
  // F1 and F2 are rasterised only for the maps and pictures.
  const bool rasters = o.outputs & (kMaps | kPictures);

  auto t = Clock::now();
  const FreeSpace free = navigator.freeSpace(image);
  stages["freespace"] = secondsSince(t);
  result.free_mask = free.mask;

  // One mesh of the free space for both planners.
  t = Clock::now();
  const auto space = std::make_shared<const FreeSpaceMesh>(free.mask, cam, no.mesh, no.riemannian.floor_radius);
  stages["mesh"] = secondsSince(t);

  t = Clock::now();
  const PathPlanner riemannian(space, no.riemannian);
  cv::Mat f2r;
  const PlannedPath pr = rasters ? planBetween(riemannian, o.start, o.goal, f2r) : planBetween(riemannian, o.start, o.goal);
  stages["plan_riemannian"] = secondsSince(t);

  t = Clock::now();
  const PathPlanner euclidean(space, no.euclidean);
  cv::Mat f2e;
  const PlannedPath pe = rasters ? planBetween(euclidean, o.start, o.goal, f2e) : planBetween(euclidean, o.start, o.goal);
  stages["plan_euclidean"] = secondsSince(t);

  t = Clock::now();
  const bool floor = hasFloor(cam);
  const std::vector<std::vector<cv::Point2d>> both = {pr.pixels, pe.pixels};
  const std::vector<cv::Scalar> colours = {kRiemannianColour, kEuclideanColour};
  auto add = [&](const char* name, const std::function<cv::Mat()>& make) {
    if (wanted(name, o, cam)) result.images.emplace_back(name, make());
  };
  if (rasters) {
    const cv::Mat f1r = riemannian.clearanceMap(), f1e = euclidean.clearanceMap();  // rasterised once
    add("mask.png", [&] { return free.mask; });
    add("colour_distance.tiff", [&] { return free.distance; });
    add("colour_distance.png", [&] { return colourMap(free.distance, {}, {}, "colour distance Dc"); });
    add("clearance_riemannian.tiff", [&] { return f1r; });
    add("clearance_riemannian.png", [&] { return colourMap(f1r, {pr.pixels}, {kRiemannianColour}, clearanceLabel(pr.metric)); });
    add("clearance_euclidean.tiff", [&] { return f1e; });
    add("clearance_euclidean.png", [&] { return colourMap(f1e, {pe.pixels}, {kEuclideanColour}, clearanceLabel(pe.metric)); });
    add("potential_riemannian.tiff", [&] { return f2r; });
    add("potential_riemannian.png", [&] { return colourMap(f2r, {pr.pixels}, {kRiemannianColour}, potentialLabel(pr.metric)); });
    add("potential_euclidean.tiff", [&] { return f2e; });
    add("potential_euclidean.png", [&] { return colourMap(f2e, {pe.pixels}, {kEuclideanColour}, potentialLabel(pe.metric)); });
    add("paths.png", [&] { return drawPaths(image, both, colours); });
  }
  if ((o.outputs & kViews) && floor) {
    const FloorPlane fp = FloorPlane::of(cam, 1e6);
    const cv::Size bs = o.birdseye_size;
    cv::Mat mx, my;
    birdseyeMaps(cam, fp, bs, o.birdseye_scale, mx, my);
    const std::vector<std::vector<cv::Point2d>> top = {pathToBirdseye(pr.pixels, cam, fp, bs, o.birdseye_scale),
                                                       pathToBirdseye(pe.pixels, cam, fp, bs, o.birdseye_scale)};
    add("birdseye.png", [&] { return withScaleBar(drawPaths(remapView(image, mx, my), top, colours), o.birdseye_scale); });
    add("birdseye_clearance.png",
        [&] { return withScaleBar(colourMap(remapView(riemannian.floorClearanceMap(), mx, my), top, colours, "floor clearance F1 [m]"), o.birdseye_scale); });
  }
  if (o.outputs & kViews) {
    const cv::Size ps = o.panorama_size;
    cv::Mat mx, my;
    panoramaMaps(cam, ps, mx, my);
    add("panorama.png", [&] {
      return drawPaths(remapView(image, mx, my), {pathToPanoramaPieces(pr.pixels, cam, ps), pathToPanoramaPieces(pe.pixels, cam, ps)},
                       colours);
    });
  }
  if (!result.images.empty()) stages["pictures"] = secondsSince(t);

  // The paths' files only when asked for; the report has their figures.
  if (o.outputs & kPaths) {
    result.path_riemannian = pathJson(pr, cam);
    result.path_euclidean = pathJson(pe, cam);
    if (floor) {
      result.csv_riemannian = pathCsv(pr);
      result.csv_euclidean = pathCsv(pe);
    }
  }
  report["riemannian"] = pathJson(pr, cam, false);
  report["euclidean"] = pathJson(pe, cam, false);
  const nlohmann::json &jr = report["riemannian"], &je = report["euclidean"];
  // The paper's figures 12 and 13: clearance along both paths.
  report["comparison"] = {
      {"metric", toString(pr.metric)},
      {"min_clearance_m", {{"riemannian", jr["clearance_m"]["min"]}, {"euclidean", je["clearance_m"]["min"]}}},
      {"mean_clearance_m", {{"riemannian", jr["clearance_m"]["mean"]}, {"euclidean", je["clearance_m"]["mean"]}}},
      {"length_m", {{"riemannian", jr["length_m"]}, {"euclidean", je["length_m"]}}},
      {"riemannian_keeps_more_clearance",
       floor ? nlohmann::json(pr.min_clearance_m >= pe.min_clearance_m) : nlohmann::json(nullptr)}};
  report["free_space"] = freeSpaceJson(free);
  report["seconds"] = stages;
  return result;
}

}  // namespace catageo::cli
