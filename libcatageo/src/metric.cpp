// SPDX-License-Identifier: GPL-3.0-or-later
#include <catageo/error.hpp>
#include <catageo/metric.hpp>

#include "arrays.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>
#include <utility>
#include <vector>

namespace catageo {
namespace detail {

class MetricImpl {
 public:
  virtual ~MetricImpl() = default;
  virtual bool evaluate(const cv::Point2d& u, cv::Matx22d& G) const = 0;
};

}  // namespace detail

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using detail::MetricImpl;

using detail::isSpd;

class EuclideanMetric final : public MetricImpl {
 public:
  bool evaluate(const cv::Point2d&, cv::Matx22d& G) const override {
    G = cv::Matx22d::eye();
    return true;
  }
};

class ConstantMetric final : public MetricImpl {
 public:
  explicit ConstantMetric(const cv::Matx22d& G) : G_(G) {}
  bool evaluate(const cv::Point2d&, cv::Matx22d& G) const override {
    G = G_;
    return true;
  }

 private:
  cv::Matx22d G_;
};

class SphereMetric final : public MetricImpl {
 public:
  explicit SphereMetric(const UnifiedCamera& cam) : cam_(cam) {}
  bool evaluate(const cv::Point2d& u, cv::Matx22d& G) const override {
    cv::Vec2d m;
    cv::Matx22d dm_du;
    if (!cam_.pixelToNormalised(cv::Vec2d(u.x, u.y), m, &dm_du)) return false;
    // Closed form of J^T J for the lifting in normalised coordinates
    // (docs/algorithm.md section 2).
    const double xi = cam_.xi(), q = 1.0 - xi * xi;
    const double x = m[0], y = m[1], r2 = x * x + y * y;
    const double disc = 1.0 + q * r2;
    if (!(disc > 0.0)) return false;
    const double num = xi + std::sqrt(disc);
    const double f = num * num / (disc * (1.0 + r2) * (1.0 + r2));
    const cv::Matx22d Gm(f * (1.0 + q * y * y), -f * q * x * y,  //
                         -f * q * x * y, f * (1.0 + q * x * x));
    G = dm_du.t() * Gm * dm_du;
    return true;
  }

 private:
  UnifiedCamera cam_;
};

class FloorMetric final : public MetricImpl {
 public:
  FloorMetric(const UnifiedCamera& cam, const FloorPlane& floor) : cam_(cam), floor_(floor) {}
  bool evaluate(const cv::Point2d& u, cv::Matx22d& G) const override {
    cv::Vec3d X;
    cv::Matx32d J;
    if (!floorPoint(cam_, floor_, cv::Vec2d(u.x, u.y), X, &J)) return false;
    G = J.t() * J;
    return true;
  }

 private:
  UnifiedCamera cam_;
  FloorPlane floor_;
};

// Bilinear interpolation of a per-pixel CV_64F field with `cn` channels;
// false beyond the outer pixel centres or next to a NaN sample.
template <int cn>
bool bilinear(const cv::Mat& f, const cv::Point2d& u, cv::Vec<double, cn>& out) {
  if (!(u.x >= 0.0 && u.y >= 0.0 && u.x <= f.cols - 1.0 && u.y <= f.rows - 1.0)) return false;
  const int x0 = std::min(static_cast<int>(u.x), f.cols - 1);
  const int y0 = std::min(static_cast<int>(u.y), f.rows - 1);
  const int x1 = std::min(x0 + 1, f.cols - 1), y1 = std::min(y0 + 1, f.rows - 1);
  const double ax = u.x - x0, ay = u.y - y0;
  const double w[4] = {(1 - ax) * (1 - ay), ax * (1 - ay), (1 - ax) * ay, ax * ay};
  const int xs[4] = {x0, x1, x0, x1}, ys[4] = {y0, y0, y1, y1};
  out = cv::Vec<double, cn>::all(0.0);
  for (int k = 0; k < 4; ++k) {
    if (w[k] == 0.0) continue;
    const double* p = f.ptr<double>(ys[k]) + cn * xs[k];
    for (int c = 0; c < cn; ++c) {
      if (!std::isfinite(p[c])) return false;
      out[c] += w[k] * p[c];
    }
  }
  return true;
}

class SampledMetric final : public MetricImpl {
 public:
  explicit SampledMetric(cv::Mat t) : t_(std::move(t)) {}
  bool evaluate(const cv::Point2d& u, cv::Matx22d& G) const override {
    cv::Vec3d g;
    if (!bilinear<3>(t_, u, g)) return false;
    G = cv::Matx22d(g[0], g[1], g[1], g[2]);
    return true;
  }

 private:
  cv::Mat t_;  // CV_64FC3
};

class FunctionMetric final : public MetricImpl {
 public:
  explicit FunctionMetric(MetricField::Function f) : f_(std::move(f)) {}
  bool evaluate(const cv::Point2d& u, cv::Matx22d& G) const override { return f_(u, G); }

 private:
  MetricField::Function f_;
};

class SpeedScaledMetric final : public MetricImpl {
 public:
  SpeedScaledMetric(std::shared_ptr<const MetricImpl> base, cv::Mat w)
      : base_(std::move(base)), w_(std::move(w)) {}
  bool evaluate(const cv::Point2d& u, cv::Matx22d& G) const override {
    cv::Vec<double, 1> w;
    if (!bilinear<1>(w_, u, w) || !(w[0] > 0.0)) return false;
    if (!base_->evaluate(u, G)) return false;
    G *= 1.0 / (w[0] * w[0]);
    return true;
  }

 private:
  std::shared_ptr<const MetricImpl> base_;
  cv::Mat w_;  // CV_64F
};

class ScaledMetric final : public MetricImpl {
 public:
  ScaledMetric(std::shared_ptr<const MetricImpl> base, double c) : base_(std::move(base)), c_(c) {}
  bool evaluate(const cv::Point2d& u, cv::Matx22d& G) const override {
    if (!base_->evaluate(u, G)) return false;
    G *= c_;
    return true;
  }

 private:
  std::shared_ptr<const MetricImpl> base_;
  double c_;
};

class SumMetric final : public MetricImpl {
 public:
  SumMetric(std::shared_ptr<const MetricImpl> a, std::shared_ptr<const MetricImpl> b)
      : a_(std::move(a)), b_(std::move(b)) {}
  bool evaluate(const cv::Point2d& u, cv::Matx22d& G) const override {
    cv::Matx22d B;
    if (!a_->evaluate(u, G) || !b_->evaluate(u, B)) return false;
    G += B;
    return true;
  }

 private:
  std::shared_ptr<const MetricImpl> a_, b_;
};

// Image channels as CV_64F scaled to [0, 1].
cv::Mat normalisedChannels(cv::InputArray image) {
  const cv::Mat img = image.getMat();
  if (img.empty()) throw InvalidArgument("structure tensor: the image is empty");
  if (img.channels() < 1 || img.channels() > 4)
    throw InvalidArgument("structure tensor: 1 to 4 channels expected");
  double scale = 1.0;
  switch (img.depth()) {
    case CV_8U: scale = 1.0 / 255.0; break;
    case CV_16U: scale = 1.0 / 65535.0; break;
    case CV_32F:
    case CV_64F: break;
    default: throw InvalidArgument("structure tensor: depth must be 8U, 16U, 32F or 64F");
  }
  cv::Mat out;
  img.convertTo(out, CV_MAKETYPE(CV_64F, img.channels()), scale);
  return out;
}

// 1-D Gaussian and its derivative, sampled at integers and normalised so
// that the derivative of a unit ramp is exactly 1.
void gaussianKernels(double sigma, cv::Mat& g, cv::Mat& dg) {
  const int r = std::max(1, static_cast<int>(std::ceil(3.0 * sigma)));
  g.create(2 * r + 1, 1, CV_64F);
  dg.create(2 * r + 1, 1, CV_64F);
  double sg = 0.0, sdg = 0.0;
  for (int i = -r; i <= r; ++i) {
    const double e = std::exp(-0.5 * i * i / (sigma * sigma));
    g.at<double>(i + r) = e;
    // cv::sepFilter2D correlates: kernel k(i) applied at offset i, so the
    // derivative kernel is +i e (correlation with f(x + i)).
    dg.at<double>(i + r) = i * e;
    sg += e;
    sdg += i * i * e;
  }
  g /= sg;
  dg /= sdg;
}

}  // namespace

MetricField::MetricField(std::shared_ptr<const MetricImpl> impl) : impl_(std::move(impl)) {}

MetricField MetricField::euclidean() { return MetricField(std::make_shared<EuclideanMetric>()); }

MetricField MetricField::constant(const cv::Matx22d& G) {
  if (!isSpd(G) || G(0, 1) != G(1, 0))
    throw InvalidArgument("constant metric: G must be symmetric positive definite");
  return MetricField(std::make_shared<ConstantMetric>(G));
}

MetricField MetricField::sphere(const UnifiedCamera& camera) {
  return MetricField(std::make_shared<SphereMetric>(camera));
}

MetricField MetricField::floor(const UnifiedCamera& camera, const FloorPlane& floor) {
  if (!(floor.height > 0.0) || !std::isfinite(floor.height))
    throw InvalidArgument("floor metric: floor height must be > 0 m");
  if (std::abs(cv::norm(floor.normal) - 1.0) > 1e-9)
    throw InvalidArgument("floor metric: the floor normal must be a unit vector");
  if (!(floor.max_radius > 0.0))
    throw InvalidArgument("floor metric: max_radius must be > 0 m");
  return MetricField(std::make_shared<FloorMetric>(camera, floor));
}

MetricField MetricField::fromSamples(cv::InputArray tensors) {
  const cv::Mat t = tensors.getMat();
  if (t.empty() || t.channels() != 3 || (t.depth() != CV_32F && t.depth() != CV_64F))
    throw InvalidArgument("metric samples: expected a non-empty CV_32FC3 or CV_64FC3 image");
  cv::Mat d;
  t.convertTo(d, CV_64FC3);
  return MetricField(std::make_shared<SampledMetric>(d));
}

MetricField MetricField::fromFunction(Function f) {
  if (!f) throw InvalidArgument("metric function: empty std::function");
  return MetricField(std::make_shared<FunctionMetric>(std::move(f)));
}

MetricField MetricField::colour(cv::InputArray image, const ColourMetricOptions& o) {
  return fromSamples(
      colourMetricFromTensor(structureTensor(image, o.tensor), o.epsilon, o.scale, o.max_anisotropy));
}

MetricField MetricField::hybrid(const UnifiedCamera& camera, cv::InputArray image, double lambda,
                                const StructureTensorOptions& options) {
  if (!(lambda >= 0.0) || !std::isfinite(lambda))
    throw InvalidArgument("hybrid metric: lambda must be >= 0");
  const cv::Mat T = structureTensor(image, options);
  if (T.size() != camera.imageSize())
    throw InvalidArgument("hybrid metric: the image size differs from the calibration's");
  return sphere(camera) + fromSamples(T * lambda);
}

MetricField MetricField::scaledBySpeed(cv::InputArray speed) const {
  const cv::Mat w = speed.getMat();
  if (w.empty() || w.channels() != 1 || (w.depth() != CV_32F && w.depth() != CV_64F))
    throw InvalidArgument("speed field: expected a non-empty single-channel CV_32F or CV_64F image");
  cv::Mat d;
  w.convertTo(d, CV_64F);
  return MetricField(std::make_shared<SpeedScaledMetric>(impl_, d));
}

MetricField MetricField::scaled(double c) const {
  if (!(c > 0.0) || !std::isfinite(c)) throw InvalidArgument("metric scale must be > 0");
  return MetricField(std::make_shared<ScaledMetric>(impl_, c));
}

MetricField MetricField::operator+(const MetricField& other) const {
  return MetricField(std::make_shared<SumMetric>(impl_, other.impl_));
}

bool MetricField::evaluate(const cv::Point2d& u, cv::Matx22d& G) const {
  return impl_->evaluate(u, G);
}

cv::Matx22d MetricField::at(const cv::Point2d& u) const {
  cv::Matx22d G;
  if (!impl_->evaluate(u, G)) return cv::Matx22d::all(kNaN);
  return G;
}

cv::Mat MetricField::sample(cv::Size size) const {
  cv::Mat out(size, CV_64FC3);
  for (int y = 0; y < size.height; ++y) {
    auto* row = out.ptr<cv::Vec3d>(y);
    for (int x = 0; x < size.width; ++x) {
      cv::Matx22d G;
      row[x] = impl_->evaluate(cv::Point2d(x, y), G) ? cv::Vec3d(G(0, 0), G(0, 1), G(1, 1))
                                                     : cv::Vec3d(kNaN, kNaN, kNaN);
    }
  }
  return out;
}

cv::Mat structureTensor(cv::InputArray image, const StructureTensorOptions& o) {
  if (!(o.gradient_sigma >= 0.0) || !(o.integration_sigma >= 0.0))
    throw InvalidArgument("structure tensor: scales must be >= 0");
  const cv::Mat img = normalisedChannels(image);
  std::vector<cv::Mat> channels;
  cv::split(img, channels);
  cv::Mat g, dg;
  if (o.gradient_sigma > 0.0) {
    gaussianKernels(o.gradient_sigma, g, dg);
  } else {  // Sobel: [1 2 1]/4 smoothing, [-1 0 1]/2 derivative
    g = (cv::Mat_<double>(3, 1) << 0.25, 0.5, 0.25);
    dg = (cv::Mat_<double>(3, 1) << -0.5, 0.0, 0.5);
  }
  cv::Mat txx = cv::Mat::zeros(img.size(), CV_64F), txy = txx.clone(), tyy = txx.clone();
  for (const cv::Mat& c : channels) {
    cv::Mat ix, iy;
    cv::sepFilter2D(c, ix, CV_64F, dg, g, cv::Point(-1, -1), 0.0, cv::BORDER_REFLECT);
    cv::sepFilter2D(c, iy, CV_64F, g, dg, cv::Point(-1, -1), 0.0, cv::BORDER_REFLECT);
    txx += ix.mul(ix);
    txy += ix.mul(iy);
    tyy += iy.mul(iy);
  }
  if (o.integration_sigma > 0.0) {
    for (cv::Mat* t : {&txx, &txy, &tyy})
      cv::GaussianBlur(*t, *t, cv::Size(0, 0), o.integration_sigma, o.integration_sigma,
                       cv::BORDER_REFLECT);
  }
  cv::Mat out;
  cv::merge(std::vector<cv::Mat>{txx, txy, tyy}, out);
  return out;
}

cv::Mat colourMetricFromTensor(cv::InputArray tensor, double epsilon, double scale,
                               double max_anisotropy) {
  if (!(max_anisotropy == 0.0 || max_anisotropy >= 1.0) || !std::isfinite(max_anisotropy))
    throw InvalidArgument("colour metric: max_anisotropy must be 0 (none) or >= 1");
  const double floor_share = max_anisotropy > 0.0 ? 1.0 / (max_anisotropy * max_anisotropy) : 0.0;
  if (!(epsilon > 0.0) || !std::isfinite(epsilon))
    throw InvalidArgument("colour metric: epsilon must be > 0");
  if (!(scale >= 0.0) || !std::isfinite(scale))
    throw InvalidArgument("colour metric: scale must be >= 0");
  const cv::Mat T = tensor.getMat();
  if (T.type() != CV_64FC3) throw InvalidArgument("colour metric: tensor must be CV_64FC3");
  cv::Mat out(T.size(), CV_64FC3);
  for (int y = 0; y < T.rows; ++y) {
    const auto* t = T.ptr<cv::Vec3d>(y);
    auto* g = out.ptr<cv::Vec3d>(y);
    for (int x = 0; x < T.cols; ++x) {
      const double a = t[x][0], b = t[x][1], c = t[x][2];
      const double k1 = 0.5 * (a + c) + std::sqrt(0.25 * (a - c) * (a - c) + b * b);
      // Eigenvector of k1 from the better-conditioned row of (T - k1 I).
      double vx = a >= c ? k1 - c : b, vy = a >= c ? b : k1 - a;
      const double n = std::hypot(vx, vy);
      if (n > 0.0) {
        vx /= n;
        vy /= n;
      } else {
        vx = 1.0;
        vy = 0.0;
      }
      const double k = scale * k1;
      const double iso = std::max(epsilon, k * floor_share);
      g[x] = cv::Vec3d(k * vx * vx + iso, k * vx * vy, k * vy * vy + iso);
    }
  }
  return out;
}

double metricLength(const MetricField& metric, cv::InputArray polyline) {
  const cv::Mat pts = detail::pointRows(polyline, 2, "metricLength");
  if (pts.empty()) return 0.0;
  static const double nodes[3] = {0.5 - 0.5 * std::sqrt(0.6), 0.5, 0.5 + 0.5 * std::sqrt(0.6)};
  static const double weights[3] = {5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0};
  double total = 0.0;
  for (int i = 0; i + 1 < pts.rows; ++i) {
    const cv::Point2d a(pts.at<double>(i, 0), pts.at<double>(i, 1));
    const cv::Point2d b(pts.at<double>(i + 1, 0), pts.at<double>(i + 1, 1));
    // Pieces of at most one pixel: sampled fields are bilinear per pixel.
    const int pieces = std::max(1, static_cast<int>(std::ceil(cv::norm(b - a))));
    const cv::Vec2d d((b.x - a.x) / pieces, (b.y - a.y) / pieces);
    for (int j = 0; j < pieces; ++j) {
      for (int k = 0; k < 3; ++k) {
        cv::Matx22d G;
        if (!metric.evaluate(a + (b - a) * ((j + nodes[k]) / pieces), G))
          return std::numeric_limits<double>::infinity();
        total += weights[k] * std::sqrt(std::max(0.0, d.dot(G * d)));
      }
    }
  }
  return total;
}

double sphereAngle(const UnifiedCamera& camera, const cv::Point2d& u1, const cv::Point2d& u2) {
  cv::Vec3d s1, s2;
  if (!camera.lift(cv::Vec2d(u1.x, u1.y), s1) || !camera.lift(cv::Vec2d(u2.x, u2.y), s2))
    return kNaN;
  // atan2 of the cross and dot products: accurate for small and large angles.
  return std::atan2(cv::norm(s1.cross(s2)), s1.dot(s2));
}

double floorDistance(const UnifiedCamera& camera, const FloorPlane& floor, const cv::Point2d& u1,
                     const cv::Point2d& u2) {
  cv::Vec3d X1, X2;
  if (!floorPoint(camera, floor, cv::Vec2d(u1.x, u1.y), X1) ||
      !floorPoint(camera, floor, cv::Vec2d(u2.x, u2.y), X2))
    return kNaN;
  return cv::norm(X1 - X2);
}

}  // namespace catageo
