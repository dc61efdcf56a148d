// SPDX-License-Identifier: GPL-3.0-or-later
#include <catageo/eikonal.hpp>
#include <catageo/error.hpp>
#include <catageo/freespace.hpp>
#include <catageo/mesh.hpp>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

namespace catageo {
namespace {

std::vector<cv::Point2d> toPolygon(const std::vector<cv::Point>& contour, double tol) {
  std::vector<cv::Point> simple;
  cv::approxPolyDP(contour, simple, tol, true);
  return std::vector<cv::Point2d>(simple.begin(), simple.end());
}

}  // namespace

const char* toString(ThresholdMethod method) {
  switch (method) {
    case ThresholdMethod::Given: return "given";
    case ThresholdMethod::Valley: return "valley";
    case ThresholdMethod::Otsu: return "otsu";
  }
  return "unknown";
}

namespace {

// The histogram of the distances the front accepts, built as it goes (fast
// marching accepts them in increasing order), and its first valley after
// the floor's peak at Dc = 0: the seeds and the homogeneous floor around
// them. A valley at bin i is known once bin i + 4 is reached (the 5-bin
// smoothing reads two bins beyond i + 1), so the front can stop there.
class ValleyFinder {
 public:
  static constexpr int kBins = 300;

  explicit ValleyFinder(double max_distance) : width_(max_distance / kBins), hist_(kBins, 0.0) {}

  /// Adds an accepted distance; true once the valley is known.
  bool add(double d) {
    if (!(d >= 0.0)) return found();
    const int b = std::min(kBins - 1, static_cast<int>(d / width_));
    ++hist_[b];
    if (b > complete_) {
      complete_ = b;  // bins below b are final
      scan(b - 4);
    }
    return found();
  }
  /// After the march: the bins not seen are empty.
  void finish() { scan(kBins - 2); }
  bool found() const { return valley_ >= 0; }

  ThresholdChoice choice() const {
    ThresholdChoice c;
    if (found()) {
      c.threshold = (valley_ + 0.5) * width_;
      c.method = ThresholdMethod::Valley;
      c.confidence = peak_ > 0.0 ? 1.0 - smoothed(valley_) / peak_ : 0.0;
      return c;
    }
    // Otsu's split of the histogram: the threshold that maximises the
    // between-class variance; its share of the total variance says how
    // well two classes separate.
    double n = 0.0, sum = 0.0, sum2 = 0.0;
    for (int i = 0; i < kBins; ++i) {
      const double x = (i + 0.5) * width_;
      n += hist_[i];
      sum += hist_[i] * x;
      sum2 += hist_[i] * x * x;
    }
    c.method = ThresholdMethod::Otsu;
    c.threshold = (kBins - 0.5) * width_;
    if (n <= 0.0) return c;
    const double mean = sum / n, total = sum2 / n - mean * mean;
    double w0 = 0.0, s0 = 0.0, best = -1.0;
    for (int i = 0; i + 1 < kBins; ++i) {
      w0 += hist_[i];
      s0 += hist_[i] * (i + 0.5) * width_;
      const double w1 = n - w0;
      if (w0 <= 0.0 || w1 <= 0.0) continue;
      const double m0 = s0 / w0, m1 = (sum - s0) / w1;
      const double between = w0 * w1 / (n * n) * (m0 - m1) * (m0 - m1);
      if (between > best) {
        best = between;
        c.threshold = (i + 1) * width_;
      }
    }
    c.confidence = total > 0.0 && best > 0.0 ? std::min(1.0, best / total) : 0.0;
    return c;
  }

 private:
  double smoothed(int i) const {
    double s = 0.0;
    for (int k = -2; k <= 2; ++k) s += hist_[std::clamp(i + k, 0, kBins - 1)] / 5.0;
    return s;
  }
  // Looks for the valley among bins up to `last`.
  void scan(int last) {
    last = std::min(last, kBins - 2);
    for (; next_ <= last && valley_ < 0; ++next_) {
      const int i = next_;
      const double si = smoothed(i);
      if (i == 1) peak_ = std::max(peak_, smoothed(0));
      peak_ = std::max(peak_, si);
      if (si <= smoothed(i - 1) && si <= smoothed(i + 1) && si < 0.1 * peak_) valley_ = i;
    }
  }

  double width_;
  std::vector<double> hist_;
  int complete_ = 0, next_ = 1, valley_ = -1;
  double peak_ = 0.0;
};

}  // namespace

ThresholdChoice chooseThreshold(cv::InputArray distanceIn, double max_distance) {
  if (!(max_distance > 0.0)) throw InvalidArgument("free space: max_distance must be > 0");
  const cv::Mat D = distanceIn.getMat();
  if (D.type() != CV_32F) throw InvalidArgument("free space: the distance must be CV_32F");
  std::vector<float> values;
  for (int y = 0; y < D.rows; ++y)
    for (int x = 0; x < D.cols; ++x) {
      const float d = D.at<float>(y, x);
      if (std::isfinite(d) && d <= max_distance) values.push_back(d);
    }
  std::sort(values.begin(), values.end());
  ValleyFinder finder(max_distance);
  for (float d : values)
    if (finder.add(d)) break;
  finder.finish();
  return finder.choice();
}

double automaticThreshold(cv::InputArray distance, double max_distance) {
  return chooseThreshold(distance, max_distance).threshold;
}

double maskIoU(cv::InputArray aIn, cv::InputArray bIn, cv::InputArray domainIn) {
  const cv::Mat a = aIn.getMat() != 0, b = bIn.getMat() != 0;
  if (a.size() != b.size()) throw InvalidArgument("maskIoU: masks of different sizes");
  cv::Mat inter = a & b, uni = a | b;
  if (!domainIn.empty()) {
    const cv::Mat d = domainIn.getMat() != 0;
    inter &= d;
    uni &= d;
  }
  const int u = cv::countNonZero(uni);
  return u == 0 ? 1.0 : static_cast<double>(cv::countNonZero(inter)) / u;
}

struct FreeSpaceExtractor::Impl {
  UnifiedCamera camera;
  FreeSpaceOptions options;
  cv::Mat domain;                  // the mirror's image
  cv::Mat seed_ring;               // CV_8U: the ring just outside the blind spot
  cv::Mat touch_ring;              // the same a pixel wider: the floor component touches it
  std::vector<cv::Point> seeds;
  std::unique_ptr<GridFastMarching> solver;  // its buffers live from frame to frame
  std::unique_ptr<GridMetric> sphere;        // the hybrid metric's camera part

  Impl(const UnifiedCamera& c, const FreeSpaceOptions& o) : camera(c), options(o) {}
};

FreeSpaceExtractor::FreeSpaceExtractor(const UnifiedCamera& camera, const FreeSpaceOptions& o)
    : impl_(std::make_unique<Impl>(camera, o)) {
  if (!(o.max_distance > 0.0)) throw InvalidArgument("free space: max_distance must be > 0");
  if (o.threshold < 0.0 || !std::isfinite(o.threshold)) throw InvalidArgument("free space: threshold must be >= 0");
  if (!(o.seed_margin > 0.0)) throw InvalidArgument("free space: seed_margin must be > 0 px");
  Impl& d = *impl_;
  d.domain = camera.domainMask();
  // Seeds: the ring just outside the blind spot.
  const double r0 = camera.parameters().blind_radius, r1 = r0 + o.seed_margin;
  d.seed_ring = cv::Mat::zeros(d.domain.size(), CV_8U);
  d.touch_ring = cv::Mat::zeros(d.domain.size(), CV_8U);
  for (int y = 0; y < d.domain.rows; ++y)
    for (int x = 0; x < d.domain.cols; ++x) {
      const double r = camera.radius({double(x), double(y)});
      if (r > r0 && r <= r1 + 1.0) d.touch_ring.at<uint8_t>(y, x) = 255;
      if (r > r0 && r <= r1 && d.domain.at<uint8_t>(y, x)) {
        d.seeds.emplace_back(x, y);
        d.seed_ring.at<uint8_t>(y, x) = 255;
      }
    }
}

FreeSpaceExtractor::~FreeSpaceExtractor() = default;
FreeSpaceExtractor::FreeSpaceExtractor(FreeSpaceExtractor&&) noexcept = default;
FreeSpaceExtractor& FreeSpaceExtractor::operator=(FreeSpaceExtractor&&) noexcept = default;

const UnifiedCamera& FreeSpaceExtractor::camera() const { return impl_->camera; }
const FreeSpaceOptions& FreeSpaceExtractor::options() const { return impl_->options; }

FreeSpace extractFreeSpace(cv::InputArray image, const UnifiedCamera& camera, const FreeSpaceOptions& options) {
  return FreeSpaceExtractor(camera, options).extract(image);
}

FreeSpace FreeSpaceExtractor::extract(cv::InputArray imageIn) {
  const auto t0 = std::chrono::steady_clock::now();
  Impl& d = *impl_;
  const UnifiedCamera& camera = d.camera;
  const FreeSpaceOptions& o = d.options;
  const cv::Mat image = imageIn.getMat();
  if (image.empty()) throw DataError("image", "", "the image is empty");
  if (image.size() != camera.imageSize())
    throw DataError("image", "", "the image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                                     " but the calibration is " + std::to_string(camera.imageSize().width) + "x" +
                                     std::to_string(camera.imageSize().height));
  const cv::Mat& domain = d.domain;
  FreeSpace out;
  if (d.seeds.empty()) throw DataError("calibration", "blind_radius", "the seed ring around the blind spot is outside the mirror");

  if (o.hybrid_lambda > 0.0) {
    if (!d.sphere) d.sphere = std::make_unique<GridMetric>(MetricField::sphere(camera), camera.imageSize(), domain);
    const cv::Mat T = structureTensor(image, o.colour.tensor);
    cv::Mat Gs = d.sphere->samples(), G;
    cv::Mat T32;
    T.convertTo(T32, CV_32FC3, o.hybrid_lambda);
    G = Gs + T32;
    if (!d.solver) d.solver = std::make_unique<GridFastMarching>(GridMetric::fromSamples(G, domain));
    else d.solver->setMetricSamples(G, domain);
  } else {
    const cv::Mat G = colourMetricFromTensor(structureTensor(image, o.colour.tensor), o.colour.epsilon, o.colour.scale,
                                             o.colour.max_anisotropy);
    if (!d.solver) d.solver = std::make_unique<GridFastMarching>(GridMetric::fromSamples(G, domain));
    else d.solver->setMetricSamples(G, domain);
  }
  GridFastMarching& fm = *d.solver;
  for (const cv::Point& p : d.seeds) fm.addSourcePixel(p, 0.0);

  // The front stops once the automatic threshold is known (or passes the
  // given one): beyond it nothing is free.
  FastMarchingOptions fo;
  fo.max_distance = o.max_distance;
  ValleyFinder finder(o.max_distance);
  if (o.threshold > 0.0)
    fo.max_distance = std::min(o.max_distance, o.threshold);
  else
    fo.stop_when = [&](double dist) { return finder.add(dist); };
  fm.solve(fo);
  out.distance = fm.distance().clone();
  if (o.threshold > 0.0) {
    out.threshold = o.threshold;
    out.threshold_method = ThresholdMethod::Given;
    out.confidence = 1.0;
  } else {
    finder.finish();
    const ThresholdChoice c = finder.choice();
    out.threshold = c.threshold;
    out.threshold_method = c.method;
    out.confidence = c.confidence;
    if (c.method == ThresholdMethod::Otsu) {
      std::ostringstream os;
      os.precision(3);
      os << "the colour-distance histogram has no valley below 10 % of its peak: the threshold " << c.threshold
         << " is Otsu's split of the reached distances (confidence " << c.confidence << ")";
      out.warnings.push_back(os.str());
    }
  }

  cv::Mat mask = (out.distance <= out.threshold) & domain;  // NaN compares false

  if (o.morphology_radius > 0) {
    const int k = 2 * o.morphology_radius + 1;
    const cv::Mat disc = cv::getStructuringElement(cv::MORPH_ELLIPSE, {k, k});
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN, disc);
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, disc);
    mask &= domain;
  }
  // Keep what touches the seed ring: the floor the robot stands on.
  cv::Mat labels;
  const int n = cv::connectedComponents(mask, labels, 8, CV_32S);
  std::vector<uint8_t> keep(n, 0);
  for (int y = 0; y < labels.rows; ++y)
    for (int x = 0; x < labels.cols; ++x) {
      const int l = labels.at<int>(y, x);
      if (l == 0) continue;
      if (d.touch_ring.at<uint8_t>(y, x)) keep[l] = 1;
    }
  for (int y = 0; y < labels.rows; ++y)
    for (int x = 0; x < labels.cols; ++x) mask.at<uchar>(y, x) = keep[labels.at<int>(y, x)] ? 255 : 0;
  // Fill small holes (texture, specks); the blind spot is never free.
  {
    cv::Mat holes = ~mask & domain;
    const int m = cv::connectedComponents(holes, labels, 4, CV_32S);
    std::vector<int> area(m, 0);
    for (int y = 0; y < labels.rows; ++y)
      for (int x = 0; x < labels.cols; ++x) ++area[labels.at<int>(y, x)];
    for (int y = 0; y < labels.rows; ++y)
      for (int x = 0; x < labels.cols; ++x) {
        const int l = labels.at<int>(y, x);
        if (l > 0 && area[l] < o.min_hole_area) mask.at<uchar>(y, x) = 255;
      }
    mask &= domain;
  }
  out.mask = mask;

  std::vector<std::vector<cv::Point>> contours;
  std::vector<cv::Vec4i> hierarchy;
  cv::findContours(mask.clone(), contours, hierarchy, cv::RETR_CCOMP, cv::CHAIN_APPROX_NONE);
  for (size_t i = 0; i < contours.size(); ++i) {
    if (contours[i].size() < 3) continue;
    (hierarchy[i][3] < 0 ? out.outlines : out.holes).push_back(toPolygon(contours[i], o.polygon_tolerance));
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace catageo
