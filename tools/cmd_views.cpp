// SPDX-License-Identifier: GPL-3.0-or-later
//
// catageo birdseye, catageo panorama: remapped views of images and maps.
#include "cli_common.hpp"
#include "commands.hpp"
#include "pipeline.hpp"

#include <catageo/io.hpp>
#include <catageo/views.hpp>

#include <opencv2/imgcodecs.hpp>

#include <memory>

namespace catageo::cli {
namespace {

struct ViewCommand {
  Common common;
  CalibrationArgs calib;
  std::string input, output, size = "800x800";
  double scale = 100.0;
  bool overwrite = false;
};


int run(const ViewCommand& o, bool birdseye) {
  const char* name = birdseye ? "birdseye" : "panorama";
  refuseJsonOnStdout(o.common, o.output, "-o");
  const cv::Size size = parseSize(o.size, "--size");
  const UnifiedCamera cam = loadCamera(o.calib, o.common, name);
  // The bird's-eye view needs the floor: refused before reading the input.
  const FloorPlane floor = birdseye ? FloorPlane::of(cam, 1e6) : FloorPlane{};
  const cv::Mat input = [&] {  // images, masks and float maps
    const QuietStderr quiet;
    return readImage(o.input, cv::IMREAD_UNCHANGED, cam.imageSize());
  }();
  // Float maps keep their values: TIFF on stdout, and only TIFF files.
  const bool map = input.depth() == CV_32F || input.depth() == CV_64F;
  const std::string format = o.output == "-" ? (map ? ".tiff" : ".png") : "";
  checkImageOutput(o.output, input.type(), o.overwrite, format);
  verbose(o.common, name, "read " + o.input + " (" + std::to_string(input.channels()) + " channels, " +
                              (map ? "a float map" : "an image") + ")");
  cv::Mat mx, my;
  if (birdseye) birdseyeMaps(cam, floor, size, o.scale, mx, my);
  else panoramaMaps(cam, size, mx, my);
  const cv::Mat view = remapView(input, mx, my);
  writeImage(o.output, view, o.overwrite, format);
  if (o.output != "-") info(o.common, name, "wrote " + o.output);
  if (o.common.json) {
    nlohmann::json j = {{"view", name}, {"input", o.input}, {"output", o.output},
                        {"width", size.width}, {"height", size.height}, {"float_map", map}};
    if (birdseye) j["scale_px_per_m"] = o.scale;
    printJson(j);
  }
  return kOk;
}

void add(CLI::App& app, int& exit_code, bool birdseye) {
  auto o = std::make_shared<ViewCommand>();
  if (!birdseye) o->size = "1440x240";
  const char* name = birdseye ? "birdseye" : "panorama";
  CLI::App* sub = app.add_subcommand(
      name, birdseye ? "Bird's-eye (floor orthographic) view of an image or map" : "Panoramic view of the mirror ring");
  const std::string keep = " Float maps stay float: they are written as TIFF (-o - too), and other formats "
                           "are refused.\n\nExamples:\n";
  sub->footer(birdseye ? "Output pixel (i, j) shows the floor point ((i - (W-1)/2)/s, (j - (H-1)/2)/s, "
                         "floor_height) of the sphere frame, s = --scale pixels per metre. Masks are "
                         "sampled nearest-neighbour, images and float maps bilinearly." + keep +
                             "  $ catageo birdseye frame.png --calib C.yaml --scale 100 --size 800x800 -o top.png\n"
                             "  $ catageo birdseye clearance.tiff --calib C.yaml -o top_clearance.tiff"
                       : "Columns are the azimuth from 0 to 2 pi, rows go linearly in elevation from the "
                         "mirror rim (top) to the blind spot (bottom)." + keep +
                             "  $ catageo panorama frame.png --calib C.yaml --size 1440x240 -o pano.png");
  sub->add_option("input", o->input, "Image, mask or float map of the camera")->required();
  addCalibrationOptions(*sub, o->calib);
  if (birdseye) sub->add_option("--scale", o->scale, "Pixels per metre")->check(CLI::PositiveNumber)->capture_default_str();
  sub->add_option("--size", o->size, "Output size WxH")->capture_default_str();
  sub->add_option("-o,--output", o->output, "Output image (- for stdout: PNG, or TIFF for float maps)")->required();
  sub->add_flag("--overwrite", o->overwrite, "Replace an existing output");
  addCommonOptions(*sub, o->common);
  sub->callback([o, &exit_code, birdseye, name] {
    exit_code = guarded(name, [o, birdseye] { return run(*o, birdseye); });
  });
}

}  // namespace

void addViewCommands(CLI::App& app, int& exit_code) {
  add(app, exit_code, true);
  add(app, exit_code, false);
}

}  // namespace catageo::cli
