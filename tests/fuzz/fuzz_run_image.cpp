// SPDX-License-Identifier: GPL-3.0-or-later
//
// libFuzzer target: the image path of `catageo run`. The input is an
// encoded image file; it is decoded as the command decodes it, checked
// against the calibration, and the whole method runs on it in memory (free
// space, both Fast Marching Square planners, maps, pictures, JSON), with
// every output encoded as the command would write it. Anything but a
// catageo::Error is a finding.
#include "pipeline.hpp"
#include "run_frame.hpp"

#include <catageo/calibration.hpp>
#include <catageo/error.hpp>
#include <catageo/io.hpp>

#include <opencv2/imgcodecs.hpp>

#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

const catageo::UnifiedCamera& camera() {
  static const catageo::UnifiedCamera cam = catageo::readCalibration(CATAGEO_FUZZ_CAMERA);
  return cam;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace catageo;
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  cli::FrameSettings settings;
  settings.start = {{139.325, 47.35}, ""};  // the README's start and goal at a quarter of the size
  settings.goal = {{52.875, 68.675}, ""};
  settings.birdseye_scale = 25.0;
  settings.birdseye_size = {200, 200};
  settings.panorama_size = {360, 60};
  try {
    const cv::Mat image = decodeImage(bytes, "fuzz.img", cv::IMREAD_COLOR);
    cli::checkImageSize(image, "fuzz.img", camera());
    const cli::FrameResult r = cli::processFrame(camera(), image, settings);
    for (const auto& [name, m] : r.images) {
      std::vector<uchar> encoded;
      if (m.empty() || !cv::imencode(name.substr(name.rfind('.')), m, encoded)) std::abort();
    }
    if (r.path_riemannian["path"].empty() || r.path_euclidean["path"].empty()) std::abort();
    (void)r.report.dump();
  } catch (const Error&) {
    // Refused with a message, or no path: what bad input must get.
  }
  return 0;
}
