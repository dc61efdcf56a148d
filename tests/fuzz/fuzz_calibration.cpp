// SPDX-License-Identifier: GPL-3.0-or-later
//
// libFuzzer target: calibration parsing (catageo YAML, OpenCV omnidir YAML
// and XML, Kalibr), as it is and asking for camera cam1. Any input either
// gives a camera or a catageo::Error; an accepted camera survives being
// written and read again unchanged, and projects and lifts without
// undefined behaviour.
#include <catageo/calibration.hpp>
#include <catageo/error.hpp>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

namespace {

bool same(const catageo::CameraParameters& a, const catageo::CameraParameters& b) {
  return a.image_size == b.image_size && a.xi == b.xi && a.fx == b.fx && a.fy == b.fy && a.cx == b.cx &&
         a.cy == b.cy && a.skew == b.skew && a.distortion == b.distortion && a.blind_radius == b.blind_radius &&
         a.rim_radius == b.rim_radius && a.floor_height == b.floor_height;
}

void check(const std::string& text, const catageo::CalibrationOptions& options) {
  try {
    const catageo::UnifiedCamera cam = catageo::parseCalibration(text, "fuzz.yaml", options);
    // Written in catageo's format and read back: the same camera.
    const catageo::UnifiedCamera again = catageo::parseCalibration(catageo::formatCalibration(cam), "again.yaml");
    if (!same(cam.parameters(), again.parameters())) std::abort();
    // Lift and project across the image: no UB whatever the parameters.
    const cv::Size s = cam.imageSize();
    for (int k = 0; k <= 8; ++k) {
      const cv::Vec2d u(s.width * k / 8.0, s.height * (8 - k) / 8.0);
      cv::Vec3d X;
      cv::Matx32d dX;
      if (cam.lift(u, X, &dX)) {
        cv::Vec2d back;
        cv::Matx23d du;
        cam.project(X, back, &du);
      }
      (void)cam.inMirror({u[0], u[1]});
    }
    (void)cam.horizonRadius();
    (void)cam.mirrorType();
  } catch (const catageo::Error&) {
    // Refused with a message: what bad input must get.
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  check(text, {});
  check(text, {"cam1"});  // a Kalibr camchain's second camera
  return 0;
}
