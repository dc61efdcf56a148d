// SPDX-License-Identifier: GPL-3.0-or-later
//
// Step 2 of the method: free space. A colour structure-tensor metric drives
// a fast-marching front from a circle around the central blind spot; the
// colour distance Dc stays near 0 on a homogeneous floor and jumps at its
// edges, so thresholding it gives the floor the robot may drive on.
//
//   catageo::FreeSpace fs = catageo::extractFreeSpace(image, camera);
//   cv::imwrite("free.png", fs.mask);
#pragma once

#include <catageo/camera.hpp>
#include <catageo/export.hpp>
#include <catageo/metric.hpp>

#include <opencv2/core.hpp>

#include <vector>

namespace catageo {

struct FreeSpaceOptions {
  /// Gc = scale k1 v1 v1^T + max(eps, k1 / a^2) I. With channels in
  /// [0, 1], crossing an edge costs about the colour difference across it.
  /// An anisotropy bound of 3 keeps the front from leaking along strong edges
  /// (measured on the bundled samples: 10 leaks, 2 to 3 does not).
  ColourMetricOptions colour{{1.5, 1.5}, 1e-8, 1.0, 3.0};
  /// Use the hybrid metric Gs + lambda T (sphere geometry plus colour) when
  /// > 0; lambda weighs the colour term against radians.
  double hybrid_lambda = 0.0;
  double seed_margin = 4.0;        ///< seed circle radius beyond the blind spot [px]
  double threshold = 0.0;          ///< Dc threshold; 0 = automatic (a valley of the histogram)
  double max_distance = 3.0;       ///< the front stops here (Dc units); the rest is not free
  int morphology_radius = 2;       ///< opening and closing radius [px]; 0 = none
  double min_hole_area = 30.0;     ///< holes smaller than this are filled [px^2]
  double polygon_tolerance = 0.5;  ///< simplification of the outline [px], <= 1
};

/// The free space of one image.
struct FreeSpace {
  cv::Mat mask;       ///< CV_8U, 255 = free
  cv::Mat distance;   ///< CV_32F colour distance Dc, NaN where not computed
  double threshold = 0.0;
  std::vector<std::vector<cv::Point2d>> outlines;  ///< outer boundaries (pixels)
  std::vector<std::vector<cv::Point2d>> holes;     ///< obstacles inside them
  double seconds = 0.0;
};

/// Extracts the free space of a colour (or grey) image seen by `camera`.
/// Throws DataError when the image does not match the calibration.
CATAGEO_EXPORT FreeSpace extractFreeSpace(cv::InputArray image, const UnifiedCamera& camera,
                                          const FreeSpaceOptions& options = {});

/// The automatic threshold: the first valley of the histogram of the finite
/// values of Dc after its main peak.
CATAGEO_EXPORT double automaticThreshold(cv::InputArray distance, double max_distance);

/// Intersection over union of two masks (non-zero = in), over `domain`
/// when it is given.
CATAGEO_EXPORT double maskIoU(cv::InputArray a, cv::InputArray b, cv::InputArray domain = cv::noArray());

}  // namespace catageo
