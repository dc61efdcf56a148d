// SPDX-License-Identifier: GPL-3.0-or-later
//
// Views of a catadioptric image: the bird's-eye view of the floor and the
// panoramic (longitude-latitude) unwrapping of the mirror ring, as maps that
// go straight into cv::remap, for images, masks, float maps and paths.
//
// Bird's-eye geometry: output pixel (i, j) shows the floor point
//   ((i - (W-1)/2) / s, (j - (H-1)/2) / s, floor_height)
// of the sphere frame (s pixels per metre), so that a map lines up with it.
#pragma once

#include <catageo/camera.hpp>
#include <catageo/export.hpp>

#include <opencv2/core.hpp>

#include <vector>

namespace catageo {

/// The remap maps (CV_32F, -1 where the camera does not see that floor point)
/// of a bird's-eye view of `size` at `scale` pixels per metre.
CATAGEO_EXPORT void birdseyeMaps(const UnifiedCamera& camera, const FloorPlane& floor, cv::Size size,
                                 double scale, cv::OutputArray map_x, cv::OutputArray map_y);

/// Maps of a panorama of `size`: columns are the azimuth atan2(y, x) from 0
/// to 2 pi, rows go linearly in elevation from the rim (top) to the blind
/// spot (bottom).
CATAGEO_EXPORT void panoramaMaps(const UnifiedCamera& camera, cv::Size size, cv::OutputArray map_x,
                                 cv::OutputArray map_y);

/// Applies maps to an image, mask or float map: nearest neighbour for 8-bit
/// single-channel masks, bilinear otherwise; 0 (or NaN for float maps)
/// where the camera sees nothing.
CATAGEO_EXPORT cv::Mat remapView(cv::InputArray image, cv::InputArray map_x, cv::InputArray map_y);

/// The bird's-eye pixel of a floor point of the sphere frame.
CATAGEO_EXPORT cv::Point2d floorToBirdseye(const cv::Vec3d& floor_point, const FloorPlane& floor,
                                           cv::Size size, double scale);

/// A path in image pixels drawn in the bird's-eye view (points that are not
/// on the floor are dropped).
CATAGEO_EXPORT std::vector<cv::Point2d> pathToBirdseye(const std::vector<cv::Point2d>& pixels,
                                                       const UnifiedCamera& camera, const FloorPlane& floor,
                                                       cv::Size size, double scale);

/// A path in image pixels drawn in the panorama of `size`.
CATAGEO_EXPORT std::vector<cv::Point2d> pathToPanorama(const std::vector<cv::Point2d>& pixels,
                                                       const UnifiedCamera& camera, cv::Size size);

}  // namespace catageo
