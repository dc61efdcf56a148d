// SPDX-License-Identifier: GPL-3.0-or-later
#include "run_frame.hpp"

#include "pipeline.hpp"

#include <catageo/freespace.hpp>
#include <catageo/planning.hpp>
#include <catageo/views.hpp>

namespace catageo::cli {

FrameResult processFrame(const UnifiedCamera& cam, const cv::Mat& image, const FrameSettings& o) {
  FrameResult result;
  nlohmann::json& report = result.report;
  nlohmann::json stages;
  const cv::Point2d start = o.start, goal = o.goal;

  auto t = Clock::now();
  const FreeSpace free = extractFreeSpace(image, cam);
  stages["freespace"] = secondsSince(t);

  t = Clock::now();
  PlanningOptions ro;
  ro.metric = pathMetricOf(o.metric, cam);
  const PathPlanner riemannian(free.mask, cam, ro);
  cv::Mat f2r;
  const PlannedPath pr = riemannian.plan(start, goal, f2r);
  stages["plan_riemannian"] = secondsSince(t);

  t = Clock::now();
  PlanningOptions eo;
  eo.metric = PathMetric::Euclidean;
  const PathPlanner euclidean(free.mask, cam, eo);
  cv::Mat f2e;
  const PlannedPath pe = euclidean.plan(start, goal, f2e);
  stages["plan_euclidean"] = secondsSince(t);

  t = Clock::now();
  const bool floor = cam.parameters().floor_height > 0.0;
  const std::vector<std::vector<cv::Point2d>> both = {pr.pixels, pe.pixels};
  const std::vector<cv::Scalar> colours = {kRiemannianColour, kEuclideanColour};
  const cv::Mat f1r = riemannian.clearanceMap(), f1e = euclidean.clearanceMap();  // rasterised once
  result.images = {
      {"mask.png", free.mask},
      {"colour_distance.tiff", free.distance},
      {"colour_distance.png", colourMap(free.distance, {}, {})},
      {"clearance_riemannian.tiff", f1r},
      {"clearance_riemannian.png", colourMap(f1r, {pr.pixels}, {kRiemannianColour})},
      {"clearance_euclidean.tiff", f1e},
      {"clearance_euclidean.png", colourMap(f1e, {pe.pixels}, {kEuclideanColour})},
      {"potential_riemannian.tiff", f2r},
      {"potential_riemannian.png", colourMap(f2r, {pr.pixels}, {kRiemannianColour})},
      {"potential_euclidean.tiff", f2e},
      {"potential_euclidean.png", colourMap(f2e, {pe.pixels}, {kEuclideanColour})},
      {"paths.png", drawPaths(image, both, colours)},
  };
  if (floor) {
    const FloorPlane fp = FloorPlane::of(cam, 1e6);
    const cv::Size bs = o.birdseye_size;
    cv::Mat mx, my;
    birdseyeMaps(cam, fp, bs, o.birdseye_scale, mx, my);
    const std::vector<std::vector<cv::Point2d>> top = {pathToBirdseye(pr.pixels, cam, fp, bs, o.birdseye_scale),
                                                       pathToBirdseye(pe.pixels, cam, fp, bs, o.birdseye_scale)};
    result.images.push_back({"birdseye.png", drawPaths(remapView(image, mx, my), top, colours)});
    result.images.push_back({"birdseye_clearance.png",
                             colourMap(remapView(riemannian.floorClearanceMap(), mx, my), top, colours)});
  }
  {
    const cv::Size ps = o.panorama_size;
    cv::Mat mx, my;
    panoramaMaps(cam, ps, mx, my);
    result.images.push_back(
        {"panorama.png", drawPaths(remapView(image, mx, my),
                                   {pathToPanorama(pr.pixels, cam, ps), pathToPanorama(pe.pixels, cam, ps)}, colours)});
  }
  stages["pictures"] = secondsSince(t);

  result.path_riemannian = pathJson(pr);
  result.path_euclidean = pathJson(pe);
  const nlohmann::json &jr = result.path_riemannian, &je = result.path_euclidean;
  // The paper's figures 12 and 13: clearance along both paths.
  report["riemannian"] = pathSummaryJson(jr);
  report["euclidean"] = pathSummaryJson(je);
  report["comparison"] = {
      {"metric", toString(pr.metric)},
      {"min_clearance_m", {{"riemannian", jr["clearance_m"]["min"]}, {"euclidean", je["clearance_m"]["min"]}}},
      {"mean_clearance_m", {{"riemannian", jr["clearance_m"]["mean"]}, {"euclidean", je["clearance_m"]["mean"]}}},
      {"length_m", {{"riemannian", jr["length_m"]}, {"euclidean", je["length_m"]}}},
      {"riemannian_keeps_more_clearance",
       floor ? nlohmann::json(pr.min_clearance_m >= pe.min_clearance_m) : nlohmann::json(nullptr)}};
  report["free_space"] = {{"threshold", free.threshold}, {"free_pixels", cv::countNonZero(free.mask)},
                          {"holes", free.holes.size()}};
  report["seconds"] = stages;
  return result;
}

}  // namespace catageo::cli
