// SPDX-License-Identifier: GPL-3.0-or-later
//
// catageo run: the whole method on one image, many images, folders or
// videos: free space, Riemannian and Euclidean Fast Marching Square, maps,
// pictures, views and a report. Frames are streamed: each is decoded,
// processed, written and dropped, so memory does not grow with a video's
// length; with --threads N, N frames are processed at once.
#include "cli_common.hpp"
#include "commands.hpp"
#include "pipeline.hpp"
#include "run_frame.hpp"

#include <catageo/error.hpp>
#include <catageo/io.hpp>

#include <opencv2/videoio.hpp>

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <future>
#include <iostream>
#include <memory>
#include <mutex>
#include <optional>
#include <set>

namespace fs = std::filesystem;

namespace catageo::cli {
namespace {

struct RunCommand {
  Common common;
  CalibrationArgs calib;
  std::vector<std::string> inputs;
  std::string start, goal, start_m, goal_m, outdir;
  std::string metric = "riemannian";
  double saturation_m = 1.0, max_speed = 1.0, step_m = 0.05;
  std::string birdseye_size = "800x800";
  std::string map_size = "200x200";
  double map_resolution = 0.05;
  std::string outputs = "report,paths,maps,pictures,views";
  double scale = 100.0;
  int threads = 1;
  bool overwrite = false;
};

bool hasVideoExtension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".mp4" || ext == ".avi" || ext == ".mkv" || ext == ".mov" || ext == ".webm" || ext == ".mjpeg";
}

// One input of the run: an image file or a video, and the folder its
// outputs go to, relative to --outdir ("" = --outdir itself).
struct Input {
  std::string path;
  bool video = false;
  std::string folder;
};

// The inputs as given: files, folders of images (in name order; hidden
// files and files without an image signature are skipped), videos (by
// their extension, when they have no image signature). A missing input is
// refused here, before any work.
std::vector<Input> listInputs(const RunCommand& o) {
  std::vector<Input> inputs;
  for (const std::string& in : o.inputs) {
    std::error_code ec;
    const fs::file_status st = fs::status(in, ec);
    if (in != "-" && !fs::exists(st)) throw IoError(in, IoError::Operation::Read, "no such file or folder");
    if (!fs::is_directory(st)) {
      inputs.push_back({in, in != "-" && hasVideoExtension(in) && !isImageFile(in), ""});
      continue;
    }
    std::vector<std::string> files;
    size_t skipped = 0;
    for (fs::directory_iterator it(in, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string name = it->path().filename().string();
      if (name.empty() || name[0] == '.' || !it->is_regular_file()) continue;
      if (isImageFile(it->path().string())) files.push_back(it->path().string());
      else ++skipped;
    }
    if (ec) throw IoError(in, IoError::Operation::Read, "cannot list the folder: " + ec.message());
    if (files.empty())
      throw IoError(in, IoError::Operation::Read,
                    "no image in this folder" + (skipped ? " (" + std::to_string(skipped) + " other files)" : ""));
    std::sort(files.begin(), files.end());
    verbose(o.common, "run", in + ": " + std::to_string(files.size()) + " images" +
                                 (skipped ? ", " + std::to_string(skipped) + " other files skipped" : ""));
    for (const std::string& f : files) inputs.push_back({f, false, ""});
  }
  return inputs;
}

// Each input's folder. A run of one image file writes into --outdir, a run
// of one video its frames' folders there; otherwise each input gets the
// folder of its stem, made unique: inputs that share a stem get their file
// name ("frame_png", "frame_jpg"), then a number ("x_2"); a name that is
// an input's own stem goes to that input first.
void nameFolders(std::vector<Input>& inputs, bool one_file) {
  if (inputs.size() == 1 && (one_file || inputs[0].video)) return;
  const size_t n = inputs.size();
  std::vector<std::string> stems, names;
  for (const Input& in : inputs) stems.push_back(in.path == "-" ? "stdin" : fs::path(in.path).stem().string());
  for (size_t i = 0; i < n; ++i) {
    std::string name = stems[i];
    if (std::count(stems.begin(), stems.end(), stems[i]) > 1) {
      name = fs::path(inputs[i].path).filename().string();
      std::replace(name.begin(), name.end(), '.', '_');
    }
    names.push_back(name);
  }
  std::set<std::string> taken(names.begin(), names.end()), used;
  auto assign = [&](size_t i) {
    std::string name = names[i];
    if (used.count(name)) {
      int k = 2;
      while (taken.count(name + "_" + std::to_string(k))) ++k;
      name += "_" + std::to_string(k);
      taken.insert(name);
    }
    used.insert(name);
    inputs[i].folder = name;
  };
  for (size_t i = 0; i < n; ++i)  // the names no other input wants, then the stems, then the rest
    if (std::count(names.begin(), names.end(), names[i]) == 1) assign(i);
  for (size_t i = 0; i < n; ++i)
    if (inputs[i].folder.empty() && names[i] == stems[i]) assign(i);
  for (size_t i = 0; i < n; ++i)
    if (inputs[i].folder.empty()) assign(i);
}

bool isFrameFolder(const std::string& name) {
  return name.size() > 6 && name.compare(0, 6, "frame_") == 0 &&
         std::all_of(name.begin() + 6, name.end(), [](unsigned char c) { return std::isdigit(c); });
}

std::string frameFolder(const std::string& video_folder, long index) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%05ld", index);
  return video_folder.empty() ? name : video_folder + "/" + name;
}

[[noreturn]] void refuseExisting(const fs::path& p) {
  throw IoError(p.string(), IoError::Operation::Write, "exists (use --overwrite to replace it)");
}

// Without --overwrite, any output already there is refused before the
// work: report.json, each image's files, a video's frame folders.
void checkOutputsFree(const RunCommand& o, const std::vector<Input>& inputs, const std::vector<std::string>& files,
                      unsigned outputs) {
  if (o.overwrite) return;
  const fs::path dir = o.outdir;
  auto check = [](const fs::path& p) {
    struct stat st {};
    if (::lstat(p.c_str(), &st) == 0) refuseExisting(p);
  };
  if (outputs & kReport) check(dir / "report.json");
  for (const Input& in : inputs) {
    const fs::path d = dir / in.folder;
    if (in.video) {
      std::error_code ec;
      for (fs::directory_iterator it(d, ec), end; !ec && it != end; it.increment(ec))
        if (isFrameFolder(it->path().filename().string())) refuseExisting(it->path());
    } else {
      for (const std::string& f : files) check(d / f);
    }
  }
}

void prepareFolder(const fs::path& d) {
  std::error_code ec;
  fs::create_directories(d, ec);
  if (ec) throw IoError(d.string(), IoError::Operation::Write, "cannot create the folder: " + ec.message());
  if (!fs::is_directory(d, ec)) throw IoError(d.string(), IoError::Operation::Write, "is not a folder");
  if (::access(d.c_str(), W_OK) != 0)
    throw IoError(d.string(), IoError::Operation::Write, std::string("cannot write in this folder: ") + std::strerror(errno));
}

// A frame to process: decoded, or the error that kept it from being.
struct Frame {
  std::string source;  // the input, for messages and the report
  std::string folder;  // relative to --outdir
  cv::Mat image;
  std::string error;   // names the input
  int code = kOk;
  double decode_seconds = 0.0;
};

// What a frame gave: its report entry, and the error (for stderr) if it failed.
struct Outcome {
  nlohmann::json entry;
  std::string error;
  int code = kOk;
  std::vector<std::string> warnings;  // the free space's, for stderr
};

// The frames of a video, read one at a time through OpenCV's FFmpeg
// backend, or its own MJPEG reader: not every backend of CAP_ANY (GStreamer
// tried on any file prints a dozen lines and leaks through its plugins;
// CAP_IMAGES reads a name as a pattern). A frame FFmpeg cannot decode
// before the end the container declares is reported and skipped (FFmpeg
// resumes at the next), up to 16 in a row.
class VideoFrames {
 public:
  VideoFrames(const std::string& path, const UnifiedCamera& cam) : path_(path), camera_(cam) {
    const QuietStderr quiet;  // the backends' own messages
    for (const int backend : {cv::CAP_FFMPEG, cv::CAP_OPENCV_MJPEG})
      if (video_.open(path, backend)) break;
    if (!video_.isOpened()) throw DataError(path, "", "neither an image nor a video OpenCV can open");
    const double n = video_.get(cv::CAP_PROP_FRAME_COUNT);
    declared_ = std::isfinite(n) && n > 0 && n < 1e9 ? static_cast<long>(n) : 0;
  }

  // The next frame (decoded, or with the reason it is not); false at the end.
  bool next(Frame& f) {
    const auto t = Clock::now();
    const long index = attempts_;
    bool ok;
    {
      const QuietStderr quiet;
      ok = video_.read(f.image);
    }
    f.source = path_ + " frame " + std::to_string(index);
    if (ok) {
      ++attempts_, ++decoded_;
      failures_in_a_row_ = 0;
      try {
        checkImageSize(f.image, f.source, camera_);
      } catch (const DataError& e) {
        f.image.release();
        f.error = e.what();
        f.code = kDataError;
      }
    } else {
      if (declared_ == 0 || attempts_ >= declared_ || ++failures_in_a_row_ > 16) return false;
      ++attempts_, ++undecodable_;
      f.error = f.source + ": cannot be decoded (corrupt data?)";
      f.code = kDataError;
    }
    f.decode_seconds = secondsSince(t);
    return true;
  }

  long declared() const { return declared_; }
  nlohmann::json summary() const {
    return {{"input", path_}, {"frames_declared", declared_ ? nlohmann::json(declared_) : nlohmann::json(nullptr)},
            {"frames_decoded", decoded_}, {"frames_undecodable", undecodable_},
            {"frames_missing", std::max(0L, declared_ - attempts_)}};
  }
  long missing() const { return std::max(0L, declared_ - attempts_); }

 private:
  std::string path_;
  const UnifiedCamera& camera_;
  cv::VideoCapture video_;
  long declared_ = 0, attempts_ = 0, decoded_ = 0, undecodable_ = 0, failures_in_a_row_ = 0;
};

// Every line but the first indented by `n` spaces.
std::string indentRest(const std::string& text, size_t n) {
  std::string out;
  for (char c : text) {
    out += c;
    if (c == '\n') out.append(n, ' ');
  }
  return out;
}

// report.json, written as the frames finish (their entries are not kept),
// and its copy for --json. {"frames": [...], then the run's figures}.
class RunReport {
 public:
  RunReport(const std::optional<std::string>& path, bool json, bool overwrite) {
    if (path) file_.emplace(*path, overwrite);
    if (json) {
      copy_ = std::tmpfile();
      if (!copy_) throw IoError("stdout", IoError::Operation::Write, "no temporary file for the --json copy");
    }
    put("{\n  \"frames\": [");
  }
  ~RunReport() {
    if (copy_) std::fclose(copy_);
  }
  RunReport(const RunReport&) = delete;
  RunReport& operator=(const RunReport&) = delete;

  void frame(const nlohmann::json& entry) { put(std::string(frames_++ ? "," : "") + "\n    " + indentRest(entry.dump(2), 4)); }

  void finish(const nlohmann::json& summary) {
    put(frames_ ? "\n  ]" : "]");
    for (const auto& [key, value] : summary.items()) put(",\n  \"" + key + "\": " + indentRest(value.dump(2), 2));
    put("\n}\n");
    if (file_) file_->commit();
    if (copy_) {
      std::rewind(copy_);
      char buffer[1 << 16];
      size_t n;
      while ((n = std::fread(buffer, 1, sizeof buffer, copy_)) > 0) printOut(std::string(buffer, n));
    }
  }

 private:
  void put(const std::string& text) {
    if (file_) file_->write(text);
    if (copy_ && std::fwrite(text.data(), 1, text.size(), copy_) != text.size())
      throw IoError("stdout", IoError::Operation::Write, "cannot keep the --json copy");
  }
  std::optional<AtomicFile> file_;
  std::FILE* copy_ = nullptr;
  size_t frames_ = 0;
};

// A progress bar on stderr (a terminal only): frames done, and per second.
class Progress {
 public:
  Progress(const Common& c) : on_(!c.quiet && ::isatty(2)), start_(Clock::now()) {}
  void show(size_t done, size_t expected) {
    if (!on_) return;
    const double fps = done / std::max(1e-9, secondsSince(start_));
    char rate[32];
    std::snprintf(rate, sizeof rate, "%.2f frames/s", fps);
    std::string bar;
    if (expected >= done && expected > 0) {
      const int width = 30, filled = static_cast<int>(width * done / expected);
      bar = "[" + std::string(filled, '#') + std::string(width - filled, '.') + "] " + std::to_string(done) + "/" +
            std::to_string(expected);
    } else {
      bar = std::to_string(done) + " frames";
    }
    std::cerr << "\r" << bar << ", " << rate << std::flush;
    shown_ = true;
  }
  void clear() {
    if (shown_) std::cerr << "\r\033[K" << std::flush;
    shown_ = false;
  }

 private:
  bool on_, shown_ = false;
  Clock::time_point start_;
};

// Which failure the run's exit code reports: bad data first, then a missing
// input, an output that cannot be written, a usage error, no path.
int worse(int a, int b) {
  static const int order[] = {kDataError, kNoInput, kCannotCreate, kUsage, kNoPath};
  for (int c : order)
    if (a == c || b == c) return c;
  return std::max(a, b);
}

// The Navigators of the run: one per thread at work, each kept from frame
// to frame (what depends on the camera alone is made once per Navigator).
class Navigators {
 public:
  Navigators(const UnifiedCamera& camera, const NavigatorOptions& options) : camera_(camera), options_(options) {}

  // A Navigator for one frame, back in the pool when the lease ends.
  class Lease {
   public:
    Lease(Navigators& pool, std::unique_ptr<Navigator> n) : pool_(pool), n_(std::move(n)) {}
    ~Lease() {
      const std::lock_guard<std::mutex> lock(pool_.mutex_);
      pool_.free_.push_back(std::move(n_));
    }
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    Navigator& operator*() const { return *n_; }

   private:
    Navigators& pool_;
    std::unique_ptr<Navigator> n_;
  };

  // Throws what the Navigator's constructor throws (a camera without a seed ring).
  Lease lease() {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (!free_.empty()) {
        std::unique_ptr<Navigator> n = std::move(free_.back());
        free_.pop_back();
        return Lease(*this, std::move(n));
      }
    }
    return Lease(*this, std::make_unique<Navigator>(camera_, options_));
  }

 private:
  const UnifiedCamera& camera_;
  NavigatorOptions options_;
  std::mutex mutex_;
  std::vector<std::unique_ptr<Navigator>> free_;
};

struct Context {
  const RunCommand& o;
  const UnifiedCamera& camera;
  FrameSettings settings;
  bool single;  // one image: its outputs and the run's report.json share --outdir
  Navigators* navigators;
};

// Processes one frame and writes its outputs (in any thread: it prints nothing).
Outcome work(const Context& ctx, const Frame& f) {
  Outcome out;
  nlohmann::json& r = out.entry;
  r["input"] = f.source;
  r["outdir"] = f.folder.empty() ? "." : f.folder;
  auto failed = [&](const std::string& message, int code) {
    r["error"] = message;
    r["exit_code"] = code;
    out.error = message;
    out.code = code;
    return out;
  };
  if (!f.error.empty()) return failed(f.error, f.code);
  try {
    FrameResult result = [&] {
      const Navigators::Lease navigator = ctx.navigators->lease();
      return processFrame(*navigator, f.image, ctx.settings);
    }();
    const auto t = Clock::now();
    const fs::path dir = fs::path(ctx.o.outdir) / f.folder;
    const unsigned outputs = ctx.settings.outputs;
    if (!ctx.single) prepareFolder(dir);
    for (const auto& [name, img] : result.images) writeImage((dir / name).string(), img, ctx.o.overwrite);
    if (outputs & kPaths) {
      writeFileAtomically((dir / "path_riemannian.json").string(), result.path_riemannian.dump(2) + "\n", ctx.o.overwrite);
      writeFileAtomically((dir / "path_euclidean.json").string(), result.path_euclidean.dump(2) + "\n", ctx.o.overwrite);
      if (!result.csv_riemannian.empty()) {
        writeFileAtomically((dir / "path_riemannian.csv").string(), result.csv_riemannian, ctx.o.overwrite);
        writeFileAtomically((dir / "path_euclidean.csv").string(), result.csv_euclidean, ctx.o.overwrite);
      }
    }
    nlohmann::json report = std::move(result.report);
    if (outputs & kMap)
      report["map"] = writeFrameMap((dir / "map.yaml").string(), result.free_mask, ctx.camera, ctx.settings.map,
                                    ctx.o.overwrite);
    for (const auto& w : report["free_space"]["warnings"]) out.warnings.push_back(f.source + ": " + w.get<std::string>());
    report["input"] = r["input"];
    report["outdir"] = r["outdir"];
    nlohmann::json& seconds = report["seconds"];
    seconds["decode"] = f.decode_seconds;
    seconds["write"] = secondsSince(t);
    double total = 0.0;
    for (const auto& [k, v] : seconds.items()) total += v.get<double>();
    seconds["total"] = total;
    if ((outputs & kReport) && !ctx.single)
      writeFileAtomically((dir / "report.json").string(), report.dump(2) + "\n", ctx.o.overwrite);
    r = std::move(report);
  } catch (const catageo::Error& e) {
    const std::string what = e.what();
    return failed(what.compare(0, f.source.size(), f.source) == 0 ? what : f.source + ": " + what, exitCodeOf(e));
  }
  return out;
}

// "frame: 123456 free pixels, riemannian 3.21 m, euclidean 3.05 m, 1.32 s"
std::string describe(const nlohmann::json& r) {
  auto len = [&](const char* k) {
    const auto& v = r["comparison"]["length_m"][k];
    return v.is_number() ? std::to_string(v.get<double>()) + " m" : std::string("?");
  };
  return r["input"].get<std::string>() + ": " + std::to_string(r["free_space"]["free_pixels"].get<int>()) +
         " free pixels, riemannian " + len("riemannian") + ", euclidean " + len("euclidean") + ", " +
         std::to_string(r["seconds"]["total"].get<double>()) + " s";
}

int run(const RunCommand& o) {
  // Everything that can be refused is refused before the first frame.
  const unsigned outputs = parseOutputs(o.outputs);
  const UnifiedCamera cam = loadCamera(o.calib, o.common, "run");
  checkPixelGridFits(cam, o.calib.path);
  Context ctx{o, cam, FrameSettings{}, false, nullptr};
  FrameSettings& settings = ctx.settings;
  settings.start = planPoint("start", o.start, o.start_m, cam, o.calib.path);
  settings.goal = planPoint("goal", o.goal, o.goal_m, cam, o.calib.path);
  settings.metric = o.metric;
  settings.saturation_m = o.saturation_m;
  settings.max_speed = o.max_speed;
  settings.step_m = o.step_m;
  settings.birdseye_scale = o.scale;
  settings.birdseye_size = parseSize(o.birdseye_size, "--birdseye-size");
  settings.outputs = outputs;
  settings.map.resolution = o.map_resolution;
  settings.map.size = parseSize(o.map_size, "--map-size");
  if ((outputs & kMap) && !(cam.parameters().floor_height > 0.0))
    throw DataError(o.calib.path, "floor_height", "missing: the map output lays the free space on the floor in "
                                                  "metres, which needs the viewpoint's height above the floor");
  std::vector<Input> inputs = listInputs(o);
  const bool one_file = o.inputs.size() == 1 && inputs.size() == 1 && !fs::is_directory(o.inputs[0]);
  nameFolders(inputs, one_file);
  ctx.single = inputs.size() == 1 && inputs[0].folder.empty() && !inputs[0].video;
  Navigators navigators(cam, navigatorOptions(settings, cam));
  ctx.navigators = &navigators;
  checkOutputsFree(o, inputs, frameOutputFiles(settings, cam), outputs);
  prepareFolder(o.outdir);
  RunReport report((outputs & kReport) ? std::optional<std::string>((fs::path(o.outdir) / "report.json").string())
                                       : std::nullopt,
                   o.common.json, o.overwrite);
  verbose(o.common, "run", std::to_string(inputs.size()) + " inputs, outputs " + o.outputs + ", " +
                               std::to_string(o.threads) + " threads");

  // Frames are decoded here, one at a time, and processed here or, with
  // --threads N, by up to N workers at once; outcomes are taken in order.
  Progress progress(o.common);
  size_t done = 0, failed = 0, expected = 0;
  int code = kOk;
  const auto started = Clock::now();
  std::deque<std::future<Outcome>> running;
  auto take = [&](Outcome out) {
    ++done;
    if (!out.warnings.empty()) progress.clear();
    for (const std::string& w : out.warnings) warn(o.common, "run", w);
    if (!out.error.empty()) {
      progress.clear();
      error("run", out.error);
      ++failed;
      code = worse(code, out.code);
    } else if (o.common.verbose > 0 && !o.common.quiet) {
      progress.clear();
      verbose(o.common, "run", describe(out.entry));
    }
    report.frame(out.entry);
    progress.show(done, expected);
  };
  // Until a frame has gone through the whole method, frames run here alone:
  // OpenCV creates some singletons on first use by double-checked locking
  // without atomics (its MatExpr operations), which threads must not race.
  bool warm = false;
  auto submit = [&](Frame f) {
    if (o.threads <= 1 || !warm) {
      Outcome out = work(ctx, f);
      warm = out.error.empty();
      take(std::move(out));
      return;
    }
    running.push_back(std::async(std::launch::async, [&ctx, f = std::move(f)] { return work(ctx, f); }));
    while (running.size() >= static_cast<size_t>(o.threads)) {
      take(running.front().get());
      running.pop_front();
    }
  };
  nlohmann::json videos = nlohmann::json::array();
  for (const Input& in : inputs) expected += in.video ? 0 : 1;
  for (const Input& in : inputs) {
    if (!in.video) {
      Frame f;
      f.source = in.path;
      f.folder = in.folder;
      const auto t = Clock::now();
      try {
        f.image = readCameraImage(in.path, cam);
      } catch (const catageo::Error& e) {
        f.error = e.what();
        f.code = exitCodeOf(e);
      }
      f.decode_seconds = secondsSince(t);
      submit(std::move(f));
      continue;
    }
    std::optional<VideoFrames> video;
    try {
      video.emplace(in.path, cam);
    } catch (const catageo::Error& e) {
      Frame f;
      f.source = in.path;
      f.folder = in.folder;
      f.error = e.what();
      f.code = exitCodeOf(e);
      submit(std::move(f));
      continue;
    }
    expected += video->declared();
    for (long i = 0;; ++i) {
      Frame f;
      f.folder = frameFolder(in.folder, i);
      if (!video->next(f)) break;
      submit(std::move(f));
    }
    if (video->missing() > 0) {
      progress.clear();
      error("run", in.path + ": the video declares " + std::to_string(video->declared()) + " frames, " +
                       std::to_string(video->missing()) + " of them could not be read");
      code = worse(code, kDataError);
    }
    videos.push_back(video->summary());
  }
  while (!running.empty()) {
    take(running.front().get());
    running.pop_front();
  }
  progress.clear();

  const double seconds = secondsSince(started);
  nlohmann::json summary = {{"frames_processed", done},
                            {"frames_failed", failed},
                            {"frames_per_second", done / std::max(seconds, 1e-9)},
                            {"seconds", seconds},
                            {"threads", o.threads},
                            {"outputs", outputNames(outputs)}};
  if (!videos.empty()) summary["videos"] = videos;
  report.finish(summary);
  char rate[64];
  std::snprintf(rate, sizeof rate, "%.2f frames/s", done / std::max(seconds, 1e-9));
  info(o.common, "run", "wrote " + o.outdir + ": " + std::to_string(done - failed) + " of " + std::to_string(done) +
                            " frames, " + rate);
  return code;
}

}  // namespace

void addRunCommand(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<RunCommand>();
  CLI::App* sub = app.add_subcommand("run", "The whole method: free space, Riemannian and Euclidean FM2, maps, report");
  sub->footer(
      "INPUT is one or more images, folders of images or videos. Frames are streamed: each is "
      "decoded, processed, written and dropped. DIR receives, as --outputs asks: 'maps' the mask "
      "and the float TIFFs of the colour distance and of the clearance (F1) and potential (F2) of "
      "both planners; 'pictures' those maps as colour PNG with the paths drawn (Riemannian red, "
      "Euclidean blue) and the paths on the image; 'views' bird's-eye and panoramic views; "
      "'paths' both paths as JSON (and CSV with floor_height, as 'plan --csv'); 'map' (not in the default, needs floor_height) map.yaml and map.pgm, the ROS map_server occupancy map of the free space as 'catageo map' writes it (--map-resolution, --map-size); 'report' report.json: every frame's clearance comparison and "
      "per-stage seconds, and the run's frames per second. One image writes into DIR; otherwise "
      "each image gets a folder named after it (made unique) and each video frame a folder "
      "frame_NNNNN. A frame that fails (a corrupt image or video frame, no path) is reported and "
      "the run goes on; the exit code then says why (65 bad data before 3 no path). Start and goal "
      "are given as in 'catageo plan': pixels, --start robot, or --start-m/--goal-m in metres of the "
      "robot frame.\n\n"
      "Examples:\n"
      "  $ catageo run frame.png --calib C.yaml --start 558,190 --goal 213,276 --outdir out\n"
      "  $ catageo run frame.png --calib C.yaml --start robot --goal-m 2.4,0.3 --saturation-m 0.5 --outdir out\n"
      "  $ catageo run video.avi --calib C.yaml --start 558,190 --goal 213,276 --outdir out --outputs report --threads 2\n"
      "  $ catageo run frames/ --calib C.yaml --start 558,190 --goal 213,276 --outdir out --outputs report,paths --json");
  sub->add_option("inputs", o->inputs, "Images, folders of images or videos")->required();
  addCalibrationOptions(*sub, o->calib);
  addPlanPointOptions(*sub, o->start, o->start_m, o->goal, o->goal_m);
  addRobotPlanningOptions(*sub, o->saturation_m, o->max_speed, o->step_m);
  sub->add_option("--outdir", o->outdir, "Output folder")->required();
  sub->add_option("--outputs", o->outputs, "What to write: a comma-separated list of report, paths, maps, pictures, views, map")
      ->capture_default_str();
  sub->add_option("--threads", o->threads, "Frames processed at once")->check(CLI::Range(1, 64))->capture_default_str();
  sub->add_option("--metric", o->metric, "Riemannian planner's metric: riemannian (floor if known, else sphere), sphere or floor")
      ->check(CLI::IsMember({"riemannian", "sphere", "floor"}))
      ->capture_default_str();
  sub->add_option("--scale", o->scale, "Bird's-eye pixels per metre")->check(CLI::PositiveNumber)->capture_default_str();
  sub->add_option("--birdseye-size", o->birdseye_size, "Bird's-eye size WxH")->capture_default_str();
  sub->add_option("--map-resolution", o->map_resolution, "The map output's cell side [m]")
      ->check(CLI::Range(0.001, 100.0))
      ->capture_default_str();
  sub->add_option("--map-size", o->map_size, "The map output's size WxH in cells")->capture_default_str();
  sub->add_flag("--overwrite", o->overwrite, "Replace existing outputs");
  addCommonOptions(*sub, o->common);
  sub->callback([o, &exit_code] { exit_code = guarded("run", [o] { return run(*o); }); });
}

}  // namespace catageo::cli
