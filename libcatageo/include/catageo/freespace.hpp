// SPDX-License-Identifier: GPL-3.0-or-later
//
// Step 2 of the method: free space. A colour structure-tensor metric drives
// a fast-marching front from a ring around the robot's footprint (the
// central blind spot and the body mask); the colour distance Dc stays near 0
// on the floor and jumps at its edges, so thresholding it gives the floor
// the robot may drive on.
//
// The paper's metric is the Di Zenzo tensor of RGB (ColourMetric::Paper).
// The default is built to hold on real images (docs/freespace.md):
//  * edges from photometric quasi-invariant derivatives (van de Weijer,
//    Gevers, Geusebroek 2005): the shadow-shading direction of the colour
//    counts intensity_weight times, so shadows and shading cost little;
//  * a floor appearance model learnt each frame from the seed ring (sectors
//    that disagree with the rest dropped), shadow-tolerant: what does not
//    look like floor costs `appearance_weight` per pixel to cross, and edges
//    between two floor-like sides (grout, seams, grid lines) are damped;
//  * a competing non-floor front from what the camera sees above the
//    horizon, which is never floor: each pixel goes to the first arrival,
//    so floor-coloured walls do not pass for floor;
//  * the body mask is passable for the floor front (the floor goes on
//    beneath the robot) and never free.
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

/// The edge metric of free space.
enum class ColourMetric {
  Paper,          ///< Di Zenzo's tensor of the channels, as in the paper
  QuasiInvariant  ///< photometric quasi-invariant derivatives (shadow-shading variant damped)
};

CATAGEO_EXPORT const char* toString(ColourMetric metric);

struct FreeSpaceOptions {
  /// The edge metric; with Paper, the appearance model and the competing
  /// front are off unless set explicitly below.
  ColourMetric colour_metric = ColourMetric::QuasiInvariant;
  /// Share of the shadow-shading (intensity) direction in the
  /// quasi-invariant tensor: 0 ignores shadows and intensity edges alike,
  /// 1 is the full colour tensor.
  double intensity_weight = 0.3;
  /// Cost per pixel of crossing what does not look like floor (Dc units);
  /// 0 = no appearance model. Automatic (< 0): 0.05 with QuasiInvariant, 0 with Paper.
  double appearance_weight = -1.0;
  /// Scale [px] of the floor likelihood's blur: coarser than floor texture.
  double appearance_scale = 2.0;
  /// Edges between two floor-like sides cost this share of an edge.
  double texture_damping = 0.1;
  /// Pixels whose floor likelihood stays below this (after the second
  /// pass) start the non-floor front too: objects standing on the floor.
  double non_floor_likelihood = 0.05;
  /// The non-floor front pays this share of appearance_weight times the
  /// floor likelihood per pixel. 0 (edges alone) holds best on the tuning
  /// scenes: walls of the floor's colour must not slow it down.
  double non_floor_appearance = 0.0;
  /// With the competing front, the floor front also stops here (Dc units):
  /// what costs more to reach than an edge of this colour contrast (or
  /// competing_limit / appearance_weight pixels that do not look like
  /// floor) is not free, even where no non-floor front got first: objects
  /// standing alone on the floor.
  double competing_limit = 0.3;
  /// Median filter [px, odd] before the edges: removes lines thinner than
  /// half of it (grout, grid lines); 0 or 1 = none.
  int median_size = 5;
  /// A non-floor front from above the horizon competes with the floor
  /// front. Automatic (-1): on with QuasiInvariant, off with Paper.
  int competing_front = -1;
  /// Gc = scale k1 v1 v1^T + max(eps, k1 / a^2) I. With channels in
  /// [0, 1], crossing an edge costs about the colour difference across it.
  /// An anisotropy bound of 3 keeps the front from leaking along strong edges
  /// (measured on the bundled samples: 10 leaks, 2 to 3 does not).
  ColourMetricOptions colour{{1.5, 1.5}, 1e-8, 1.0, 3.0};
  /// Use the hybrid metric Gs + lambda T (sphere geometry plus colour) when
  /// > 0; lambda weighs the colour term against radians.
  double hybrid_lambda = 0.0;
  double seed_margin = 4.0;        ///< seed ring width beyond the footprint [px]
  double threshold = 0.0;          ///< Dc threshold; 0 = automatic (see FreeSpace::threshold_method)
  double max_distance = 3.0;       ///< the front stops here (Dc units); the rest is not free
  int morphology_radius = 2;       ///< opening and closing radius [px]; 0 = none
  double min_hole_area = 30.0;     ///< holes smaller than this are filled [px^2]
  double polygon_tolerance = 0.5;  ///< simplification of the outline [px], <= 1
  /// Free space ends this far inside the boundary found [px]: a pixel of
  /// safety where edges are blurred (precision is safety: free space called
  /// on an obstacle is a collision).
  int margin = 1;
  /// The fronts run on the image scaled by this, distances interpolated
  /// back to full resolution for the outline; 0 = automatic: the mirror's
  /// radius at about 160 px (0.56 for the 800x600 samples), never enlarged.
  double working_scale = 0.0;
  /// With the floor model, the first pass (whose floor teaches the model
  /// how the floor looks farther out) runs at this share of the working
  /// resolution, in (0, 1]; 1 = the working resolution. It is a quarter of
  /// the pixels at 0.5, and the model learns about as well from it.
  double first_pass_scale = 0.5;
  /// Hand out FreeSpace::floor_likelihood, the model's likelihood upsampled
  /// to full resolution (a float per pixel written each frame, 1.9 MB at
  /// 800x600); false leaves it empty, for callers that never read it (the
  /// free space is the same either way).
  bool floor_likelihood_map = true;
};

/// How the threshold was chosen.
enum class ThresholdMethod {
  Given,   ///< FreeSpaceOptions::threshold
  Valley,  ///< the first valley of the Dc histogram after the floor's peak
  Otsu,    ///< no valley: Otsu's split of the reached distances (a warning says so)
  CompetingFronts  ///< no threshold: each pixel to the first of the floor and non-floor fronts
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
  /// the valley's depth below the floor's peak, Otsu's separability, or
  /// (competing fronts) the share of the outline the floor front reached
  /// clearly later than the non-floor front.
  double confidence = 1.0;
  /// What a user should know (a fallback rule, a seed ring on the robot):
  /// tools print them on stderr.
  std::vector<std::string> warnings;
  /// The floor likelihood in [0, 1] (CV_32F), when the appearance model is
  /// on and FreeSpaceOptions::floor_likelihood_map is set.
  cv::Mat floor_likelihood;
  /// The non-floor front's distance (CV_32F, NaN where not computed), when
  /// on. Where the floor front came first by more than competing_limit / 3,
  /// the non-floor front stopped: there it holds that bound (the floor's
  /// distance + competing_limit / 3), below its own distance.
  cv::Mat non_floor_distance;
  /// Seed-ring pixels used / dropped as not floor-like.
  size_t seeds_used = 0, seeds_dropped = 0;
  std::vector<std::vector<cv::Point2d>> outlines;  ///< outer boundaries (pixels)
  std::vector<std::vector<cv::Point2d>> holes;     ///< obstacles inside them
  double seconds = 0.0;
};

/// Free space frame after frame for one camera: the domain, the seed ring
/// and the solver's buffers are made once, and the frame's buffers are
/// kept for the next. One thread at a time; one extractor per thread for
/// parallel frames. A FreeSpace it returned is the caller's for as long as
/// any copy of it lives (on any thread); its memory is used again for a
/// later frame only once every copy is gone.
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
