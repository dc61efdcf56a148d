// SPDX-License-Identifier: GPL-3.0-or-later
//
// catageo run: the whole method on one image, many images, a folder or a
// video: free space, Riemannian and Euclidean Fast Marching Square, maps,
// pictures and a report.
#include "cli_common.hpp"
#include "commands.hpp"
#include "pipeline.hpp"
#include "run_frame.hpp"

#include <catageo/calibration.hpp>
#include <catageo/error.hpp>
#include <catageo/io.hpp>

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
  CalibrationArgs calib;
  std::string start, goal, outdir;
  std::string metric = "riemannian";
  std::string birdseye_size = "800x800";
  double scale = 100.0;
  bool overwrite = false;
};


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
  FrameSettings settings;
  const auto s = parseTuple(o.start, 2, "--start"), g = parseTuple(o.goal, 2, "--goal");
  settings.start = {s[0], s[1]};
  settings.goal = {g[0], g[1]};
  settings.metric = o.metric;
  settings.birdseye_scale = o.scale;
  settings.birdseye_size = parseSize(o.birdseye_size, "--birdseye-size");
  FrameResult result = processFrame(cam, image, settings);

  const auto t = Clock::now();
  fs::create_directories(dir);
  for (const auto& [name, img] : result.images) writeImage((dir / name).string(), img, o.overwrite);
  writeFileAtomically((dir / "path_riemannian.json").string(), result.path_riemannian.dump(2) + "\n", o.overwrite);
  writeFileAtomically((dir / "path_euclidean.json").string(), result.path_euclidean.dump(2) + "\n", o.overwrite);
  nlohmann::json& report = result.report;
  report["seconds"]["write"] = secondsSince(t);
  double total = 0;
  for (const auto& [k, v] : report["seconds"].items()) total += v.get<double>();
  report["seconds"]["total"] = total;
  return report;
}

int run(const RunCommand& o) {
  const UnifiedCamera cam = loadCamera(o.calib);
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
  addCalibrationOptions(*sub, o->calib);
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
