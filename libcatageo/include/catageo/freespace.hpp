// SPDX-License-Identifier: GPL-3.0-or-later
//
// Step 2 of the method: free space. A colour structure-tensor metric drives
// a fast-marching front from a circle around the central blind spot; the
// colour distance Dc stays near 0 on a homogeneous floor and jumps at its
// edges, so thresholding it gives the floor the robot may drive on.
//
//   catageo::FreeSpace fs = catageo::extractFreeSpace(image, camera);
//   cv::imwrite("free.png", fs.mask);
//
//   // A camera loop: what depends on the camera alone is computed once
//   catageo::FreeSpaceExtractor extractor(camera);
//   for (...) { catageo::FreeSpace fs = extractor.extract(frame); }
#pragma once

#include <catageo/camera.hpp>
#include <catageo/export.hpp>
#include <catageo/metric.hpp>

#include <opencv2/core.hpp>

#include <memory>
#include <string>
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
  double threshold = 0.0;          ///< Dc threshold; 0 = automatic (see FreeSpace::threshold_method)
  double max_distance = 3.0;       ///< the front stops here (Dc units); the rest is not free
  int morphology_radius = 2;       ///< opening and closing radius [px]; 0 = none
  double min_hole_area = 30.0;     ///< holes smaller than this are filled [px^2]
  double polygon_tolerance = 0.5;  ///< simplification of the outline [px], <= 1
};

/// How the threshold was chosen.
enum class ThresholdMethod {
  Given,   ///< FreeSpaceOptions::threshold
  Valley,  ///< the first valley of the Dc histogram after the floor's peak
  Otsu     ///< no valley: Otsu's split of the reached distances (a warning says so)
};

CATAGEO_EXPORT const char* toString(ThresholdMethod method);

/// The free space of one image.
struct FreeSpace {
  cv::Mat mask;       ///< CV_8U, 255 = free
  /// CV_32F colour distance Dc, NaN where not computed: the front stops
  /// once the threshold is known, so Dc ends a little beyond it.
  cv::Mat distance;
  double threshold = 0.0;
  ThresholdMethod threshold_method = ThresholdMethod::Given;
  /// How clearly the threshold separates floor from the rest, in [0, 1]:
  /// the valley's depth below the floor's peak, or Otsu's separability.
  double confidence = 1.0;
  /// What a user should know (a fallback rule, a seed ring on the robot):
  /// tools print them on stderr.
  std::vector<std::string> warnings;
  std::vector<std::vector<cv::Point2d>> outlines;  ///< outer boundaries (pixels)
  std::vector<std::vector<cv::Point2d>> holes;     ///< obstacles inside them
  double seconds = 0.0;
};

/// Free space frame after frame for one camera: the domain, the seed ring
/// and the solver's buffers are made once. One thread at a time; one
/// extractor per thread for parallel frames.
class CATAGEO_EXPORT FreeSpaceExtractor {
 public:
  /// Throws InvalidArgument for bad options.
  explicit FreeSpaceExtractor(const UnifiedCamera& camera, const FreeSpaceOptions& options = {});
  ~FreeSpaceExtractor();
  FreeSpaceExtractor(FreeSpaceExtractor&&) noexcept;
  FreeSpaceExtractor& operator=(FreeSpaceExtractor&&) noexcept;

  const UnifiedCamera& camera() const;
  const FreeSpaceOptions& options() const;
  /// The free space of a colour (or grey) image, 8U, 16U or 32F, of the
  /// calibration's size. Throws DataError when the image does not match.
  FreeSpace extract(cv::InputArray image);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// One image: FreeSpaceExtractor(camera, options).extract(image).
CATAGEO_EXPORT FreeSpace extractFreeSpace(cv::InputArray image, const UnifiedCamera& camera,
                                          const FreeSpaceOptions& options = {});

/// A threshold of Dc and how it was found.
struct ThresholdChoice {
  double threshold = 0.0;
  ThresholdMethod method = ThresholdMethod::Valley;
  double confidence = 0.0;
};

/// The automatic threshold of the finite values of Dc up to max_distance:
/// the first valley of their histogram after its main peak, or Otsu's
/// split when there is none.
CATAGEO_EXPORT ThresholdChoice chooseThreshold(cv::InputArray distance, double max_distance);

/// chooseThreshold(distance, max_distance).threshold.
CATAGEO_EXPORT double automaticThreshold(cv::InputArray distance, double max_distance);

/// Intersection over union of two masks (non-zero = in), over `domain`
/// when it is given.
CATAGEO_EXPORT double maskIoU(cv::InputArray a, cv::InputArray b, cv::InputArray domain = cv::noArray());

}  // namespace catageo
