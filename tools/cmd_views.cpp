// SPDX-License-Identifier: GPL-3.0-or-later
//
// catageo birdseye, catageo panorama: remapped views of images and maps.
#include "cli_common.hpp"
#include "commands.hpp"
#include "pipeline.hpp"

#include <catageo/calibration.hpp>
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
  const UnifiedCamera cam = loadCamera(o.calib);
  const cv::Mat input = readImageQuietly(o.input, cv::IMREAD_UNCHANGED);  // images, masks and float maps
  checkImageSize(input, o.input, cam);
  const cv::Size size = parseSize(o.size, "--size");
  cv::Mat mx, my;
  if (birdseye) {
    birdseyeMaps(cam, FloorPlane::of(cam, 1e6), size, o.scale, mx, my);  // DataError without floor_height
  } else {
    panoramaMaps(cam, size, mx, my);
  }
  const cv::Mat view = remapView(input, mx, my);
  writeImage(o.output, view, o.overwrite, o.output == "-" ? ".png" : "");
  info(o.common, birdseye ? "birdseye" : "panorama", "wrote " + o.output);
  return kOk;
}

void add(CLI::App& app, int& exit_code, bool birdseye) {
  auto o = std::make_shared<ViewCommand>();
  if (!birdseye) o->size = "1440x240";
  const char* name = birdseye ? "birdseye" : "panorama";
  CLI::App* sub = app.add_subcommand(
      name, birdseye ? "Bird's-eye (floor orthographic) view of an image or map" : "Panoramic view of the mirror ring");
  sub->footer(birdseye ? "Output pixel (i, j) shows the floor point ((i - (W-1)/2)/s, (j - (H-1)/2)/s, "
                         "floor_height) of the sphere frame, s = --scale pixels per metre. Masks are "
                         "sampled nearest-neighbour, images and float maps bilinearly."
                       : "Columns are the azimuth from 0 to 2 pi, rows go linearly in elevation from the "
                         "mirror rim (top) to the blind spot (bottom).");
  sub->add_option("input", o->input, "Image, mask or float map of the camera")->required();
  addCalibrationOptions(*sub, o->calib);
  if (birdseye) sub->add_option("--scale", o->scale, "Pixels per metre")->check(CLI::PositiveNumber)->capture_default_str();
  sub->add_option("--size", o->size, "Output size WxH")->capture_default_str();
  sub->add_option("-o,--output", o->output, "Output image (- for stdout, PNG)")->required();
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
