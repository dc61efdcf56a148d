// SPDX-License-Identifier: GPL-3.0-or-later
//
// The cameras every property test runs on: xi in {0, 0.5, 15/17, 1}, each
// with and without distortion (and skew).
#pragma once

#include <catageo/camera.hpp>

#include <string>
#include <vector>

namespace catageo::test {

struct NamedCamera {
  std::string name;
  UnifiedCamera camera;
};

inline CameraParameters baseParameters(double xi) {
  CameraParameters p;
  p.image_size = cv::Size(800, 600);
  p.xi = xi;
  p.cx = 399.5;
  p.cy = 299.5;
  if (xi == 0.0) {  // perspective: the whole image
    p.fx = p.fy = 400.0;
  } else if (xi == 0.5) {
    p.fx = p.fy = 300.0;
    p.blind_radius = 30.0;
    p.rim_radius = 290.0;
  } else if (xi == 1.0) {  // the parabolic camera of the accuracy tables
    p.fx = p.fy = 250.0;
    p.blind_radius = 56.0;
    p.rim_radius = 285.0;
  } else {  // the hyperbolic camera of the accuracy tables
    p.fx = p.fy = 420.0 * 8.0 / 17.0;
    p.blind_radius = 48.0;
    p.rim_radius = 287.0;
  }
  p.floor_height = 0.70;
  return p;
}

inline std::vector<NamedCamera> allCameras() {
  std::vector<NamedCamera> out;
  for (double xi : {0.0, 0.5, 15.0 / 17.0, 1.0}) {
    CameraParameters p = baseParameters(xi);
    out.push_back({"xi=" + std::to_string(xi), UnifiedCamera(p)});
    p.distortion = cv::Vec4d(-0.03, 0.005, 4e-4, -3e-4);
    p.skew = 0.3;
    p.fy *= 1.01;
    out.push_back({"xi=" + std::to_string(xi) + "+distortion", UnifiedCamera(p)});
  }
  return out;
}

/// Pixels on a regular grid inside the camera's mirror domain.
inline std::vector<cv::Point2d> domainGrid(const UnifiedCamera& cam, double step) {
  std::vector<cv::Point2d> out;
  const cv::Size s = cam.imageSize();
  for (double y = 0.25; y < s.height; y += step)
    for (double x = 0.25; x < s.width; x += step)
      if (cam.inMirror({x, y})) out.emplace_back(x, y);
  return out;
}

}  // namespace catageo::test
