// SPDX-License-Identifier: GPL-3.0-or-later
//
// catageo freespace: the free-space mask of a colour catadioptric image.
#include "cli_common.hpp"
#include "commands.hpp"
#include "pipeline.hpp"

#include <catageo/freespace.hpp>
#include <catageo/io.hpp>

#include <memory>

namespace catageo::cli {
namespace {

struct FreeSpaceCommand {
  Common common;
  CalibrationArgs calib;
  std::string image, output, distance;
  double threshold = 0.0, hybrid = 0.0;
  bool overwrite = false;
};

int run(const FreeSpaceCommand& o) {
  refuseJsonOnStdout(o.common, o.output, "-o");
  checkImageOutput(o.output, CV_8U, o.overwrite, o.output == "-" ? ".png" : "");
  if (!o.distance.empty()) checkImageOutput(o.distance, CV_32F, o.overwrite);
  const UnifiedCamera cam = loadCamera(o.calib, o.common, "freespace");
  checkPixelGridFits(cam, o.calib.path);
  const cv::Mat image = readCameraImage(o.image, cam);
  verbose(o.common, "freespace", "read " + o.image);
  FreeSpaceOptions fo;
  fo.threshold = o.threshold;
  fo.hybrid_lambda = o.hybrid;
  fo.floor_likelihood_map = false;  // not among the outputs
  const FreeSpace fs = extractFreeSpace(image, cam, fo);
  for (const std::string& w : fs.warnings) warn(o.common, "freespace", w);
  const int free = cv::countNonZero(fs.mask);
  verbose(o.common, "freespace", "colour front and threshold: " + std::to_string(fs.seconds) + " s");
  writeImage(o.output, fs.mask, o.overwrite, o.output == "-" ? ".png" : "");
  if (o.output != "-") verbose(o.common, "freespace", "wrote " + o.output);
  if (!o.distance.empty()) {
    writeImage(o.distance, fs.distance, o.overwrite);
    verbose(o.common, "freespace", "wrote " + o.distance);
  }
  info(o.common, "freespace", std::to_string(free) + " free pixels, threshold " + std::to_string(fs.threshold) + " (" +
                                  toString(fs.threshold_method) + ", confidence " + std::to_string(fs.confidence) +
                                  "), " + std::to_string(fs.holes.size()) + " holes");
  if (o.common.json) {
    nlohmann::json j = {{"output", o.output},
                        {"distance", o.distance.empty() ? nlohmann::json(nullptr) : nlohmann::json(o.distance)}};
    j.update(freeSpaceJson(fs));
    j["seconds"] = fs.seconds;
    printJson(j);
  }
  return kOk;
}

}  // namespace

void addFreeSpaceCommand(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<FreeSpaceCommand>();
  CLI::App* sub = app.add_subcommand("freespace", "Free-space mask of a colour image");
  sub->footer("Marches the colour metric from a ring around the robot's footprint (the blind spot and "
              "the calibration's body_mask, never free) and cuts the colour distance where a competing "
              "non-floor front arrives first, at the first valley of its histogram, or at --threshold. "
              "Writes an 8-bit mask, 255 = free, the size of the image; --distance writes the colour "
              "distance as a float TIFF. --json adds threshold_method, confidence and warnings; "
              "warnings (a fallback rule, seed pixels dropped) print on stderr as 'warning:' lines "
              "unless -q.\n\n"
              "Examples:\n"
              "  $ catageo freespace frame.png --calib C.yaml -o free.png\n"
              "  $ catageo freespace frame.png --calib C.yaml -o - --distance dc.tiff > free.png");
  sub->add_option("image", o->image, "Colour image (- for stdin)")->required();
  addCalibrationOptions(*sub, o->calib);
  sub->add_option("-o,--output", o->output, "Output mask PNG (- for stdout)")->required();
  sub->add_option("--distance", o->distance, "Also write the colour distance Dc as a float TIFF");
  sub->add_option("--threshold", o->threshold, "Dc threshold (0 = automatic)")->check(CLI::NonNegativeNumber);
  sub->add_option("--hybrid", o->hybrid, "Use the hybrid metric Gs + LAMBDA T")->check(CLI::NonNegativeNumber);
  sub->add_flag("--overwrite", o->overwrite, "Replace existing outputs");
  addCommonOptions(*sub, o->common);
  sub->callback([o, &exit_code] { exit_code = guarded("freespace", [o] { return run(*o); }); });
}

}  // namespace catageo::cli
