// SPDX-License-Identifier: GPL-3.0-or-later
//
// The image cues of free space (docs/freespace.md): the edge tensor (the
// paper's Di Zenzo tensor or photometric quasi-invariants) and the floor
// appearance model learnt from the seed ring. Internal to the library.
#pragma once

#include <catageo/freespace.hpp>
#include <catageo/metric.hpp>

#include <opencv2/core.hpp>

#include <vector>

namespace catageo::detail {

/// The image as float32 in [0, 1]: one channel (grey) or three (BGR; a
/// fourth, alpha, is dropped).
cv::Mat workingImage(const cv::Mat& image);
/// workingImage(image) area-averaged to `size` (within the image's), as
/// cv::resize with INTER_AREA does (equal to float rounding), in one pass
/// from the image's own depth.
cv::Mat workingImage(const cv::Mat& image, cv::Size size);
/// The same into `out`, reused when it has the size and type.
void workingImage(const cv::Mat& image, cv::Size size, cv::Mat& out);

/// The edge tensor (t11, t12, t22) as CV_32FC3: Di Zenzo's of the channels
/// (Paper), or of their photometric quasi-invariant derivatives with the
/// shadow-shading direction weighted by `intensity_weight`. Gaussian
/// derivatives at options.gradient_sigma, integrated at
/// options.integration_sigma.
cv::Mat edgeTensor(const cv::Mat& image32, ColourMetric metric, double intensity_weight,
                   const StructureTensorOptions& options);

/// The principal part of a CV_32FC3 tensor per pixel: its largest
/// eigenvalue k1 and unit eigenvector v1 as (k1, v1x^2, v1x v1y, v1y^2),
/// CV_32FC4. Made once per frame: every front's metric starts from it.
cv::Mat principalEdges(const cv::Mat& tensor);
/// The same into `out` (a view of the right size and type is written in place).
void principalEdges(const cv::Mat& tensor, cv::Mat& out);

/// The metric k1 v1 v1^T + max(eps, k1 / a^2) I of principalEdges(),
/// scaled per pixel by `weight` (CV_32F, optional), plus `iso` (CV_32F,
/// optional) times the identity; CV_32FC3 (g11, g12, g22) into `out`
/// (reallocated only when its size or type differs).
void edgeMetric(const cv::Mat& principal, const cv::Mat& weight, const cv::Mat& iso, double epsilon,
                double scale, double max_anisotropy, cv::Mat& out);

/// The floor's appearance, learnt from seed pixels: a histogram of
/// chromaticity (colour images) and one of log intensity, both smoothed.
/// Shadow-tolerant: a pixel darker than a floor mode (by up to 6x) keeps
/// that mode's likelihood.
class FloorModel {
 public:
  /// Learns from the seed pixels; sectors of the ring (sector[i] is seed
  /// i's, 0 .. sectors-1) whose median colour disagrees with the rest are
  /// dropped first. keep[i] receives whether seed i was used.
  void learn(const cv::Mat& image32, const std::vector<cv::Point>& seeds, const std::vector<int>& sector,
             int sectors, std::vector<uint8_t>& keep);
  /// Learns again from every other pixel of `mask` (the free space of a
  /// first pass: the floor as it looks farther out, GrabCut-like).
  void refit(const cv::Mat& image32, const cv::Mat& mask);
  /// The likelihood in [0, 1] per pixel (CV_32F), 0 outside `domain`,
  /// blurred at `scale` px.
  cv::Mat likelihood(const cv::Mat& image32, const cv::Mat& domain, double scale) const;

 private:
  void fit(const cv::Mat& image32, const std::vector<cv::Point>& points);
  static constexpr int kChromaBins = 48, kIntensityBins = 64;
  bool colour_ = false;
  std::vector<float> chroma_;     // kChromaBins^2, normalised: 1 at a typical floor pixel
  std::vector<float> intensity_;  // kIntensityBins, shadow-extended, the same normalisation
};

}  // namespace catageo::detail
