// SPDX-License-Identifier: GPL-3.0-or-later
//
// Riemannian metrics on the image plane: fields of symmetric positive-
// definite 2x2 tensors G(u), in pixel coordinates. The length of a curve c
// is  L(c) = ∫ sqrt(c'(t)^T G(c(t)) c'(t)) dt.
//
//   euclidean  G = I                       (lengths in pixels)
//   sphere     Gs = J^T J, J = ds/du       (lengths in radians of view angle)
//   floor      Gf = J^T J, J = dX/du       (lengths in metres on the floor)
//   colour     Gc = k1 v1 v1^T + eps I     (Di Zenzo structure tensor, anisotropy bounded)
//   hybrid     Gs + lambda T
//   speed      G / W^2                     (Fast Marching Square)
//
// A MetricField is an immutable value, cheap to copy and safe to share
// between threads; combinations are evaluated lazily.
#pragma once

#include <catageo/camera.hpp>
#include <catageo/export.hpp>

#include <opencv2/core.hpp>

#include <functional>
#include <memory>

namespace catageo {

namespace detail {
class MetricImpl;
}

/// Parameters of the colour structure tensor T = K_rho * Σ_i ∇I_i ∇I_i^T.
/// Channels are scaled to [0, 1] (8-bit images are divided by 255, 16-bit
/// by 65535, float images are taken as they are).
struct StructureTensorOptions {
  double gradient_sigma = 1.0;     ///< Gaussian derivative scale [px]; 0 = 3x3 Sobel / 8
  double integration_sigma = 1.5;  ///< K_rho smoothing scale [px]; 0 = none
};

/// Parameters of the colour metric Gc = k1 v1 v1^T + max(eps, k1 / a^2) I.
struct ColourMetricOptions {
  StructureTensorOptions tensor;
  double epsilon = 1e-4;  ///< isotropic floor, keeps Gc positive definite
  double scale = 1.0;     ///< multiplies k1 (the cost of crossing an edge)
  /// Largest anisotropy a (ratio of the costs across and along an edge);
  /// 0 = no bound (eps alone, the paper's k1 v1 v1^T). The paper's metric is
  /// degenerate: at large ratios a first-order fast marching leaks along
  /// strong edges, so bounding a makes the isotropic part grow with k1.
  double max_anisotropy = 0.0;
};

/// A field of 2x2 SPD tensors over the image plane.
class CATAGEO_EXPORT MetricField {
 public:
  /// Signature of a user-supplied metric: return false outside its domain.
  using Function = std::function<bool(const cv::Point2d& u, cv::Matx22d& G)>;

  /// The Euclidean metric of the pixel grid, defined everywhere.
  static MetricField euclidean();
  /// A constant metric G (throws InvalidArgument unless G is SPD).
  static MetricField constant(const cv::Matx22d& G);
  /// The sphere pullback Gs in pixel units (closed form, distortion chained
  /// in), defined where the camera lifts; lengths in radians.
  static MetricField sphere(const UnifiedCamera& camera);
  /// The floor metric Gf, defined below the horizon within floor.max_radius;
  /// lengths in metres.
  static MetricField floor(const UnifiedCamera& camera, const FloorPlane& floor);
  /// Per-pixel samples: CV_32FC3 or CV_64FC3 holding (g11, g12, g22);
  /// bilinear between pixel centres, undefined where a sample is NaN or
  /// beyond the outer pixel centres.
  static MetricField fromSamples(cv::InputArray tensors);
  /// Any function of the pixel position.
  static MetricField fromFunction(Function f);
  /// The colour metric of an image (1 to 4 channels, 8U, 16U or 32F).
  static MetricField colour(cv::InputArray image, const ColourMetricOptions& options = {});
  /// The hybrid Gs + lambda T of the sphere geometry and the raw colour
  /// structure tensor T.
  static MetricField hybrid(const UnifiedCamera& camera, cv::InputArray image, double lambda,
                            const StructureTensorOptions& options = {});

  /// G / W^2 for a speed field W (CV_32F or CV_64F, one value per pixel,
  /// bilinear in between, W > 0 where the result is used): the cost of a
  /// step is its length divided by the local speed.
  MetricField scaledBySpeed(cv::InputArray speed) const;
  /// c G for c > 0.
  MetricField scaled(double c) const;
  /// The sum of two metrics, defined where both are.
  MetricField operator+(const MetricField& other) const;

  /// G(u); false outside the field's domain (G is then untouched).
  bool evaluate(const cv::Point2d& u, cv::Matx22d& G) const;
  /// G(u), or all NaN outside the domain.
  cv::Matx22d at(const cv::Point2d& u) const;
  /// G at every pixel centre as CV_64FC3 (g11, g12, g22), NaN outside.
  cv::Mat sample(cv::Size size) const;

 private:
  explicit MetricField(std::shared_ptr<const detail::MetricImpl> impl);
  std::shared_ptr<const detail::MetricImpl> impl_;
};

/// Di Zenzo's colour structure tensor of an image, CV_64FC3 (t11, t12, t22).
CATAGEO_EXPORT cv::Mat structureTensor(cv::InputArray image,
                                       const StructureTensorOptions& options = {});

/// Gc = scale k1 v1 v1^T + max(eps, scale k1 / a^2) I from a structure
/// tensor (CV_64FC3); a = max_anisotropy, 0 = no bound.
CATAGEO_EXPORT cv::Mat colourMetricFromTensor(cv::InputArray tensor, double epsilon,
                                              double scale = 1.0, double max_anisotropy = 0.0);

/// The metric length of a polyline (N x 2 points in pixels, or a
/// std::vector<cv::Point2d>), integrated with 3-point Gauss–Legendre on
/// pieces of at most a pixel; +inf when any quadrature point is outside the domain.
CATAGEO_EXPORT double metricLength(const MetricField& metric, cv::InputArray polyline);

/// The great-circle angle [rad] between the rays of two pixels, NaN where
/// either does not lift. The exact sphere-metric distance.
CATAGEO_EXPORT double sphereAngle(const UnifiedCamera& camera, const cv::Point2d& u1,
                                  const cv::Point2d& u2);

/// The Euclidean distance [m] between the floor points of two pixels, NaN
/// where either is not on the floor. The exact floor-metric distance.
CATAGEO_EXPORT double floorDistance(const UnifiedCamera& camera, const FloorPlane& floor,
                                    const cv::Point2d& u1, const cv::Point2d& u2);

}  // namespace catageo
