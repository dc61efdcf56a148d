// SPDX-License-Identifier: GPL-3.0-or-later
//
// catageo run: the whole method on one image, many images, a folder or a
// video: free space, Riemannian and Euclidean Fast Marching Square, maps,
// pictures and a report.
#include "cli_common.hpp"
#include "commands.hpp"
#include "pipeline.hpp"

#include <catageo/calibration.hpp>
#include <catageo/error.hpp>
#include <catageo/freespace.hpp>
#include <catageo/io.hpp>
#include <catageo/planning.hpp>
#include <catageo/views.hpp>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>

namespace fs = std::filesystem;

namespace catageo::cli {
namespace {

struct RunCommand {
  Common common;
  std::vector<std::string> inputs;
  std::string calib, start, goal, outdir;
  std::string metric = "riemannian";
  std::string birdseye_size = "800x800";
  double scale = 100.0;
  bool overwrite = false;
};

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

bool isVideo(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  return ext == ".mp4" || ext == ".avi" || ext == ".mkv" || ext == ".mov" || ext == ".webm" || ext == ".mjpeg";
}

bool isImage(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".tif" || ext == ".tiff" || ext == ".bmp" ||
         ext == ".ppm";
}

// A frame to process: a file, or a frame of a video.
struct Frame {
  std::string name;    // output subfolder when there are several
  std::string source;  // for messages
  std::string file;    // empty for video frames
  cv::Mat image;       // video frames
};

std::vector<Frame> listFrames(const RunCommand& o, const UnifiedCamera& cam) {
  std::vector<Frame> frames;
  for (const std::string& in : o.inputs) {
    std::error_code ec;
    if (fs::is_directory(in, ec)) {
      std::vector<fs::path> files;
      for (const auto& e : fs::directory_iterator(in))
        if (e.is_regular_file() && isImage(e.path())) files.push_back(e.path());
      std::sort(files.begin(), files.end());
      if (files.empty()) throw IoError(in, IoError::Operation::Read, "no image in this folder");
      for (const auto& f : files) frames.push_back({f.stem().string(), f.string(), f.string(), {}});
    } else if (isVideo(in)) {
      cv::VideoCapture video(in);
      if (!video.isOpened()) throw IoError(in, IoError::Operation::Read, "cannot open the video");
      cv::Mat f;
      for (int i = 0; video.read(f); ++i) {
        checkImageSize(f, in, cam);
        char name[32];
        std::snprintf(name, sizeof name, "frame_%05d", i);
        frames.push_back({name, in + " frame " + std::to_string(i), "", f.clone()});
      }
      if (frames.empty()) throw DataError(in, "", "the video has no frame");
    } else {
      frames.push_back({fs::path(in).stem().string(), in, in, {}});
    }
  }
  return frames;
}

void progress(const Common& c, size_t done, size_t total) {
  if (c.quiet || total < 2 || !::isatty(2)) return;
  const int width = 30;
  const int filled = static_cast<int>(width * done / total);
  std::cerr << "\r[" << std::string(filled, '#') << std::string(width - filled, '.') << "] " << done << "/" << total
            << (done == total ? "\n" : "") << std::flush;
}


// The whole method on one image; writes its outputs into dir, returns its report.
nlohmann::json runOne(const RunCommand& o, const UnifiedCamera& cam, const cv::Mat& image, const fs::path& dir) {
  nlohmann::json report;
  nlohmann::json stages;
  const auto s = parseTuple(o.start, 2, "--start"), g = parseTuple(o.goal, 2, "--goal");
  const cv::Point2d start(s[0], s[1]), goal(g[0], g[1]);

  auto t = Clock::now();
  const FreeSpace free = extractFreeSpace(image, cam);
  stages["freespace"] = since(t);

  t = Clock::now();
  PlanningOptions ro;
  ro.metric = pathMetricOf(o.metric, cam);
  const PathPlanner riemannian(free.mask, cam, ro);
  cv::Mat f2r;
  const PlannedPath pr = riemannian.plan(start, goal, f2r);
  stages["plan_riemannian"] = since(t);

  t = Clock::now();
  PlanningOptions eo;
  eo.metric = PathMetric::Euclidean;
  const PathPlanner euclidean(free.mask, cam, eo);
  cv::Mat f2e;
  const PlannedPath pe = euclidean.plan(start, goal, f2e);
  stages["plan_euclidean"] = since(t);

  t = Clock::now();
  const bool floor = cam.parameters().floor_height > 0.0;
  const std::vector<std::vector<cv::Point2d>> both = {pr.pixels, pe.pixels};
  const std::vector<cv::Scalar> colours = {kRiemannianColour, kEuclideanColour};
  const cv::Mat f1r = riemannian.clearanceMap(), f1e = euclidean.clearanceMap();  // rasterised once
  std::vector<std::pair<std::string, cv::Mat>> images = {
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
    const cv::Size bs = parseSize(o.birdseye_size, "--birdseye-size");
    cv::Mat mx, my;
    birdseyeMaps(cam, fp, bs, o.scale, mx, my);
    const std::vector<std::vector<cv::Point2d>> top = {pathToBirdseye(pr.pixels, cam, fp, bs, o.scale),
                                                       pathToBirdseye(pe.pixels, cam, fp, bs, o.scale)};
    images.push_back({"birdseye.png", drawPaths(remapView(image, mx, my), top, colours)});
    images.push_back({"birdseye_clearance.png",
                      colourMap(remapView(riemannian.floorClearanceMap(), mx, my), top, colours)});
  }
  {
    const cv::Size ps(1440, 240);
    cv::Mat mx, my;
    panoramaMaps(cam, ps, mx, my);
    images.push_back({"panorama.png", drawPaths(remapView(image, mx, my),
                                                {pathToPanorama(pr.pixels, cam, ps), pathToPanorama(pe.pixels, cam, ps)},
                                                colours)});
  }
  stages["pictures"] = since(t);

  t = Clock::now();
  fs::create_directories(dir);
  for (const auto& [name, img] : images) writeImage((dir / name).string(), img, o.overwrite);
  const nlohmann::json jr = pathJson(pr), je = pathJson(pe);
  writeFileAtomically((dir / "path_riemannian.json").string(), jr.dump(2) + "\n", o.overwrite);
  writeFileAtomically((dir / "path_euclidean.json").string(), je.dump(2) + "\n", o.overwrite);
  stages["write"] = since(t);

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
  double total = 0;
  for (const auto& [k, v] : stages.items()) total += v.get<double>();
  report["seconds"]["total"] = total;
  return report;
}

int run(const RunCommand& o) {
  const UnifiedCamera cam = readCalibration(o.calib);
  const std::vector<Frame> frames = listFrames(o, cam);
  const bool many = frames.size() > 1;
  nlohmann::json all = nlohmann::json::array();
  int failures = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    const Frame& f = frames[i];
    const fs::path dir = many ? fs::path(o.outdir) / f.name : fs::path(o.outdir);
    nlohmann::json r;
    try {
      const cv::Mat image = f.file.empty() ? f.image : readCameraImage(f.file, cam);
      r = runOne(o, cam, image, dir);
      r["input"] = f.source;
      writeFileAtomically((dir / "report.json").string(), r.dump(2) + "\n", o.overwrite);
    } catch (const PlanningError& e) {
      if (!many) throw;
      error("run", f.source + ": " + e.what());
      r = {{"input", f.source}, {"error", e.what()}};
      ++failures;
    }
    all.push_back(r);
    progress(o.common, i + 1, frames.size());
  }
  if (many) writeFileAtomically((fs::path(o.outdir) / "report.json").string(), all.dump(2) + "\n", o.overwrite);
  if (o.common.json) std::cout << (many ? all : all[0]).dump(2) << "\n";
  info(o.common, "run", "wrote " + o.outdir + " (" + std::to_string(frames.size() - failures) + " of " +
                            std::to_string(frames.size()) + " frames)");
  return failures ? kNoPath : kOk;
}

}  // namespace

void addRunCommand(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<RunCommand>();
  CLI::App* sub = app.add_subcommand("run", "The whole method: free space, Riemannian and Euclidean FM2, maps, report");
  sub->footer("INPUT is one or more images, a folder of images, or a video file. DIR receives the "
              "mask, the colour distance, the clearance (F1) and potential (F2) maps of both "
              "planners as float TIFF and as colour PNG with the paths drawn (Riemannian red, "
              "Euclidean blue), the paths on the image, bird's-eye and panoramic views, both "
              "paths as JSON, and report.json with per-stage timings and the clearance "
              "comparison. Several inputs get a subfolder each and a report.json listing them.");
  sub->add_option("inputs", o->inputs, "Images, a folder or a video")->required();
  sub->add_option("--calib", o->calib, "Calibration file")->required();
  sub->add_option("--start", o->start, "Start pixel X,Y")->required()->check(tupleValidator(2));
  sub->add_option("--goal", o->goal, "Goal pixel X,Y")->required()->check(tupleValidator(2));
  sub->add_option("--outdir", o->outdir, "Output folder")->required();
  sub->add_option("--metric", o->metric, "Riemannian planner's metric: riemannian (floor if known, else sphere), sphere or floor")
      ->check(CLI::IsMember({"riemannian", "sphere", "floor"}))
      ->capture_default_str();
  sub->add_option("--scale", o->scale, "Bird's-eye pixels per metre")->check(CLI::PositiveNumber)->capture_default_str();
  sub->add_option("--birdseye-size", o->birdseye_size, "Bird's-eye size WxH")->capture_default_str();
  sub->add_flag("--overwrite", o->overwrite, "Replace existing outputs");
  addCommonOptions(*sub, o->common);
  sub->callback([o, &exit_code] { exit_code = guarded("run", [o] { return run(*o); }); });
}

}  // namespace catageo::cli
