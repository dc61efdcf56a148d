// SPDX-License-Identifier: GPL-3.0-or-later
#include <catageo/eikonal.hpp>
#include <catageo/error.hpp>
#include <catageo/freespace.hpp>
#include <catageo/mesh.hpp>

#include "freespace_cues.hpp"
#include "grid_access.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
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
    case ThresholdMethod::CompetingFronts: return "competing-fronts";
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

const char* toString(ColourMetric metric) {
  switch (metric) {
    case ColourMetric::Paper: return "paper";
    case ColourMetric::QuasiInvariant: return "quasi-invariant";
  }
  return "unknown";
}

namespace {

constexpr int kSectors = 16;

cv::Mat disc(int radius) { return cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * radius + 1, 2 * radius + 1}); }

}  // namespace

namespace {

// The fronts' untidy queue (FastMarchingOptions::bucket_width), in Dc
// units: a thousandth of a unit colour contrast, 0.3 % of the default
// competing_limit. Against the exact order, every one of the 20 scenes'
// IoU and precision moved by 0.001 at most, in 5 % less time.
constexpr double kFrontBucket = 1e-3;

// Eight bytes of a mask as one word.
inline uint64_t word(const uint8_t* p) {
  uint64_t w;
  std::memcpy(&w, p, sizeof w);
  return w;
}

// Calls f(y, x) at each nonzero pixel of an 8-bit mask, skipping eight
// zero pixels at a time: for masks that are mostly zero.
template <class F>
void forEachSet(const cv::Mat& mask, F&& f) {
  for (int y = 0; y < mask.rows; ++y) {
    const uint8_t* m = mask.ptr<uint8_t>(y);
    for (int x = 0; x < mask.cols; ++x) {
      if (x + 8 <= mask.cols && word(m + x) == 0) {
        x += 7;
        continue;
      }
      if (m[x]) f(y, x);
    }
  }
}

// The camera scaled to a working resolution: pixel centres follow
// cv::resize (x' = (x + 0.5) s - 0.5).
UnifiedCamera scaledCamera(const UnifiedCamera& camera, cv::Size size) {
  CameraParameters p = camera.parameters();
  const double sx = static_cast<double>(size.width) / p.image_size.width;
  const double sy = static_cast<double>(size.height) / p.image_size.height;
  const double s = 0.5 * (sx + sy);
  p.image_size = size;
  p.fx *= sx;
  p.fy *= sy;
  p.skew *= sx;
  p.cx = (p.cx + 0.5) * sx - 0.5;
  p.cy = (p.cy + 0.5) * sy - 0.5;
  p.blind_radius *= s;
  p.rim_radius *= s;
  if (!p.body_mask.empty()) {
    cv::Mat b;
    cv::resize(p.body_mask, b, size, 0, 0, cv::INTER_AREA);
    p.body_mask = b > 0;  // any share of body makes a working pixel body
  }
  return UnifiedCamera(p);
}

// What free space derives from a camera alone, at one resolution.
struct Layout {
  cv::Mat domain;            // the mirror's image
  cv::Mat body;              // the body mask (0/255) or empty
  cv::Mat body_band;         // the body and a band around it where its own edges lie
  std::vector<cv::Point> touch_points;  // the ring the floor component touches
  std::vector<cv::Point> seeds;  // the ring just outside the footprint, near the robot
  std::vector<int> seed_sector;
  cv::Mat above_horizon;     // never floor: where the non-floor front starts
  cv::Mat non_floor_region;  // the domain without the body
  size_t above = 0;

  Layout(const UnifiedCamera& camera, const FreeSpaceOptions& o, double px) {
    // px: pixels of this resolution per full-resolution pixel
    domain = camera.domainMask();
    const CameraParameters& p = camera.parameters();
    const cv::Mat footprint = camera.footprintMask();
    if (camera.hasBodyMask()) {
      body = p.body_mask.clone();
      const double support = 3.0 * o.colour.tensor.gradient_sigma + 2.0 * o.colour.tensor.integration_sigma + 1.0;
      cv::dilate(body, body_band, disc(static_cast<int>(std::ceil(support))));
    }
    // Seeds lie around the footprint within its core (the chassis, not the
    // struts that run to the rim).
    const double core = camera.footprintCoreRadius();
    // The ring starts two (full-resolution) pixels out: the outline's pixels
    // mix the body's colour with the floor's.
    const int margin = std::max(1, static_cast<int>(std::ceil(o.seed_margin * px)));
    const int gap_px = std::max(1, static_cast<int>(std::lround(2.0 * px)));
    cv::Mat ring, wide, gap, touch_ring;
    cv::dilate(footprint, ring, disc(margin + gap_px));
    cv::dilate(footprint, wide, disc(margin + gap_px + 1));
    cv::dilate(footprint, gap, disc(gap_px));
    cv::Mat seed_ring = ring & ~gap & domain;
    touch_ring = wide & ~footprint;
    const double cx = p.cx, cy = p.cy, limit = core + margin + gap_px + 1.0;
    for (int y = 0; y < ring.rows; ++y)
      for (int x = 0; x < ring.cols; ++x) {
        if (camera.radius({double(x), double(y)}) > limit) {
          seed_ring.at<uint8_t>(y, x) = 0;
          touch_ring.at<uint8_t>(y, x) = 0;
        }
        if (!seed_ring.at<uint8_t>(y, x)) continue;
        seeds.emplace_back(x, y);
        const double a = std::atan2(y - cy, x - cx) + CV_PI;
        seed_sector.push_back(std::min(kSectors - 1, static_cast<int>(a / (2.0 * CV_PI) * kSectors)));
      }
    cv::findNonZero(touch_ring, touch_points);
    // Above the horizon nothing is floor: the non-floor front starts there.
    above_horizon = cv::Mat::zeros(domain.size(), CV_8U);
    for (int y = 0; y < domain.rows; ++y)
      for (int x = 0; x < domain.cols; ++x) {
        cv::Vec3d s;
        if (domain.at<uint8_t>(y, x) && camera.lift({double(x), double(y)}, s) && s[2] <= 0.0 &&
            (body.empty() || !body.at<uint8_t>(y, x))) {
          above_horizon.at<uint8_t>(y, x) = 255;
          ++above;
        }
      }
    non_floor_region = body.empty() ? domain : domain & ~body;
  }
};

// The median filter's size at a resolution of `scale` working pixels per
// full-resolution pixel (odd; 1 = none).
int medianAt(const FreeSpaceOptions& o, double scale) {
  return o.median_size > 1 ? std::max(1, 2 * static_cast<int>(std::lround(0.5 * (o.median_size * scale - 1))) + 1) : 1;
}

// Where a level's image cues are computed: the mirror's bounding box and a
// margin beyond the filters' reach (median, gradient, integration blur;
// the likelihood's blur), so that every pixel of the mirror gets the value
// it would get from the whole image; outside, nothing reads them.
cv::Rect cueBox(const cv::Mat& domain, const FreeSpaceOptions& o, double scale, double likelihood_sigma) {
  const cv::Rect all(cv::Point(0, 0), domain.size()), box = cv::boundingRect(domain);
  if (box.empty()) return all;
  const StructureTensorOptions& t = o.colour.tensor;
  const int tensor = medianAt(o, scale) / 2 + std::max(1, static_cast<int>(std::ceil(3.0 * t.gradient_sigma))) +
                     1 /* the central differences */ + static_cast<int>(std::ceil(4.0 * t.integration_sigma)) + 1;
  const int likelihood = static_cast<int>(std::ceil(4.0 * likelihood_sigma)) + 1;
  const int m = std::max(tensor, likelihood) + 2;
  return cv::Rect(box.x - m, box.y - m, box.width + 2 * m, box.height + 2 * m) & all;
}

}  // namespace

// One resolution the fronts run at: its camera, what derives from it, and
// a solver whose buffers live from frame to frame.
struct Level {
  cv::Size size;
  double scale;  // its pixels per full-resolution pixel
  UnifiedCamera camera;
  Layout layout;
  std::unique_ptr<GridFastMarching> solver;
  std::unique_ptr<GridMetric> sphere;  // the hybrid metric's camera part
  cv::Rect cues;  // where its image cues are computed (cueBox)

  Level(const UnifiedCamera& full, const FreeSpaceOptions& o, cv::Size s, double likelihood_sigma)
      : size(s), scale(static_cast<double>(s.width) / full.imageSize().width), camera(scaledCamera(full, s)),
        layout(camera, o, scale), cues(cueBox(layout.domain, o, scale, likelihood_sigma)) {}

  // Where a front's metric is written: the solver's own samples once it
  // has a solver (setMetricSamples then reads them in place), else `own`.
  cv::Mat metricToWrite(cv::Mat& own) {
    if (solver) {
      cv::Mat in_solver = detail::GridFastMarchingAccess::samplesToWrite(*solver);
      if (!in_solver.empty()) return in_solver;
    }
    return own;
  }
  // The metric is a front's own (rewritten for each), so its domain is
  // where the front may go: region (within the mirror) or the mirror.
  void marchInto(const cv::Mat& metric, const cv::Mat& region) {
    const cv::Mat& where = region.empty() ? layout.domain : region;
    if (!solver)
      solver = std::make_unique<GridFastMarching>(GridMetric::fromSamples(metric, where));
    else
      solver->setMetricSamples(metric, where);
  }
};

// What a level's fronts read in one frame: its image, its edges, the
// floor's likelihood and the costs made of it.
struct Cues {
  cv::Mat raw, img;  // the level's image, and that image with the median in the box
  cv::Mat tensor, edges, likelihood, lmin, floor_cost, edge_weight;
  float lambda = 0.0f;  // costs per pixel are per full-resolution pixel
  std::vector<uint8_t> keep;  // the seeds used
};

struct FreeSpaceExtractor::Impl {
  UnifiedCamera camera;
  FreeSpaceOptions options;
  double appearance = 0.0;  // resolved options
  bool competing = false;
  double anisotropy = 0.0;
  Layout full;
  cv::Rect post;                 // where the full-resolution mask is made (see extract)
  cv::Mat on_floor;              // in that box: the mirror without the body (0/255), what may be free
  Level work;                    // the working resolution
  std::unique_ptr<Level> probe;  // the first pass's, when coarser
  detail::FloorModel model;
  // Buffers kept from frame to frame: a fresh one is mapped and zeroed by
  // the kernel page by page (1,000-3,500 page faults per 800x600 frame,
  // a tenth of its time). The full-resolution maps handed out in a
  // FreeSpace are reused only once the caller has let them go.
  struct Reused {
    cv::Mat distance, non_floor, likelihood, mask;  // handed out
    // The mask's box: the mask, its labels, and two images more, each of
    // them used by steps one after the other (holes, then the eroded mask,
    // the ring outside it, the copy findContours takes).
    cv::Mat roi_mask, labels, spare, near;
    Cues work, probe;  // each level's
    cv::Mat metric, non_floor_cost, probe_distance, probe_non_floor, work_distance, work_non_floor;
    cv::Mat ceiling, stopped, floor_reached;  // the non-floor front's
  } reused;

  Impl(const UnifiedCamera& c, const FreeSpaceOptions& o, cv::Size ws)
      : camera(c), options(o), full(c, o, 1.0), work(c, o, ws, o.appearance_scale) {}
};

namespace {

// m made `size` x `type`, keeping its memory when nobody else holds it: a
// map handed out with the last frame is written over only once the caller
// has let it go (the count read atomically, as another thread may be
// letting go of its copy).
void reusable(cv::Mat& m, cv::Size size, int type) {
  const bool alone = m.u && CV_XADD(&m.u->refcount, 0) == 1;
  if (!(alone && m.size() == size && m.type() == type)) m = cv::Mat(size, type);
}

cv::Size workingSize(const UnifiedCamera& camera, const FreeSpaceOptions& o) {
  if (!(o.working_scale >= 0.0 && o.working_scale <= 1.0) || !std::isfinite(o.working_scale))
    throw InvalidArgument("free space: working_scale must be in [0, 1] (0: automatic)");
  // Automatic: the mirror's radius at about 160 px, never enlarged.
  const double s = o.working_scale > 0.0 ? o.working_scale : std::min(1.0, 160.0 / camera.effectiveRimRadius());
  const cv::Size full = camera.imageSize();
  return {std::max(8, static_cast<int>(std::lround(full.width * s))),
          std::max(8, static_cast<int>(std::lround(full.height * s)))};
}

}  // namespace

FreeSpaceExtractor::FreeSpaceExtractor(const UnifiedCamera& camera, const FreeSpaceOptions& o) {
  if (!(o.max_distance > 0.0)) throw InvalidArgument("free space: max_distance must be > 0");
  if (!(o.competing_limit > 0.0)) throw InvalidArgument("free space: competing_limit must be > 0");
  if (o.threshold < 0.0 || !std::isfinite(o.threshold)) throw InvalidArgument("free space: threshold must be >= 0");
  if (!(o.seed_margin > 0.0)) throw InvalidArgument("free space: seed_margin must be > 0 px");
  if (!(o.intensity_weight >= 0.0 && o.intensity_weight <= 1.0))
    throw InvalidArgument("free space: intensity_weight must be in [0, 1]");
  if (!(o.appearance_scale >= 0.0) || !(o.texture_damping >= 0.0 && o.texture_damping <= 1.0))
    throw InvalidArgument("free space: appearance_scale must be >= 0 and texture_damping in [0, 1]");
  if (o.median_size < 0 || (o.median_size > 1 && o.median_size % 2 == 0))
    throw InvalidArgument("free space: median_size must be 0, 1 or odd");
  if (o.margin < 0) throw InvalidArgument("free space: margin must be >= 0 px");
  if (!(o.first_pass_scale > 0.0 && o.first_pass_scale <= 1.0))
    throw InvalidArgument("free space: first_pass_scale must be in (0, 1]");
  impl_ = std::make_unique<Impl>(camera, o, workingSize(camera, o));
  Impl& d = *impl_;
  const bool qi = o.colour_metric == ColourMetric::QuasiInvariant;
  d.appearance = o.appearance_weight >= 0.0 ? o.appearance_weight : (qi ? 0.05 : 0.0);
  d.competing = (o.competing_front >= 0 ? o.competing_front != 0 : qi) && d.work.layout.above > 0;
  // With quasi-invariants the metric's eigenvalues keep a ratio of at most
  // 1 + a^2 (edgeMetric's floor share 1 / a^2), so lengths differ by at
  // most sqrt(1 + a^2) < 1 + sqrt(2) for a < 2.197: there the lattice's
  // 45-degree triangles are all acute, with no split triangles, which
  // the fronts would pay for (a = 2.4 left 7 % of them obtuse).
  d.anisotropy = qi && o.colour.max_anisotropy > 0.0 ? std::min(o.colour.max_anisotropy, 2.15)
                                                     : o.colour.max_anisotropy;
  // The mask is made on the mirror's bounding box and a band around it of
  // pixels that are never free: wide enough (over three filter radii) that
  // no opening, closing, erosion or dilation reaches past it, so the result
  // is that of the whole image, on fewer pixels.
  const int band = 3 * std::max({o.morphology_radius, o.margin, 3}) + 2;
  d.post = cv::boundingRect(d.full.domain);
  d.post = cv::Rect(d.post.x - band, d.post.y - band, d.post.width + 2 * band, d.post.height + 2 * band) &
           cv::Rect(cv::Point(0, 0), camera.imageSize());
  d.on_floor = d.full.domain(d.post).clone();
  if (!d.full.body.empty()) d.on_floor.setTo(0, d.full.body(d.post));
  // The first pass only teaches the floor model how the floor looks
  // farther out: a coarser one does, while its seed ring keeps a pixel.
  const cv::Size ws = d.work.size;
  const cv::Size ps(static_cast<int>(std::lround(ws.width * o.first_pass_scale)),
                    static_cast<int>(std::lround(ws.height * o.first_pass_scale)));
  if (d.appearance > 0.0 && ps.width < ws.width && ps.width >= 8 && ps.height >= 8) {
    auto probe = std::make_unique<Level>(camera, o, ps, o.appearance_scale * o.first_pass_scale);
    if (!probe->layout.seeds.empty() && (!d.competing || probe->layout.above > 0)) d.probe = std::move(probe);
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
  FreeSpace out;
  const Layout& w = d.work.layout;  // the fronts run at the working resolution
  const cv::Mat& domain = w.domain;
  if (w.seeds.empty())
    throw DataError("calibration", "blind_radius", "the seed ring around the robot's footprint is outside the mirror");

  // What each level's fronts read (Cues): its image, its edges (after a
  // median filter that removes thin lines), the floor's likelihood and the
  // costs made of it. cuesOf starts from the level's image in c.raw.
  auto cuesOf = [&](const Level& lv, Cues& c) {
    c.lambda = static_cast<float>(d.appearance / lv.scale);
    // The cues of the mirror's box only (cueBox): the same values there.
    // The level's image is the median in that box and the raw image
    // around it, so the floor model learns and reads the image without
    // its thin lines too.
    const int median = medianAt(o, lv.scale);
    if (median > 1) {
      if (c.img.size() != c.raw.size() || c.img.type() != c.raw.type() || c.img.data == c.raw.data)
        c.img = cv::Mat(c.raw.size(), c.raw.type());  // its own memory (create would keep a shared one)
      // Around the box, the raw image; in it, the median of the raw box (into
      // another image: OpenCV's median in place first copies the box).
      const cv::Rect& b = lv.cues;
      for (const cv::Rect& r : {cv::Rect(0, 0, c.raw.cols, b.y), cv::Rect(0, b.br().y, c.raw.cols, c.raw.rows - b.br().y),
                                cv::Rect(0, b.y, b.x, b.height), cv::Rect(b.br().x, b.y, c.raw.cols - b.br().x, b.height)})
        if (!r.empty()) c.raw(r).copyTo(c.img(r));
      cv::Mat boxed = c.img(b);
      if (median <= 5) {
        cv::medianBlur(c.raw(b), boxed, median);
      } else {  // OpenCV's large medians need 8 bits
        cv::Mat u8;
        c.raw(b).convertTo(u8, CV_8U, 255.0);
        cv::medianBlur(u8, u8, median);
        u8.convertTo(boxed, CV_32F, 1.0 / 255.0);
      }
    } else {
      c.img = c.raw;
    }
    const cv::Mat boxed = c.img(lv.cues);
    if (o.hybrid_lambda > 0.0)
      structureTensor(boxed, o.colour.tensor).convertTo(c.tensor, CV_32FC3, o.hybrid_lambda);
    else
      c.tensor = detail::edgeTensor(boxed, o.colour_metric, o.intensity_weight, o.colour.tensor);
    // Shared by every front's metric at this level; no edge outside the box
    // (zeroed once: each frame writes the box alone).
    if (c.edges.size() != c.img.size() || c.edges.type() != CV_32FC4) c.edges = cv::Mat::zeros(c.img.size(), CV_32FC4);
    cv::Mat inside = c.edges(lv.cues);
    detail::principalEdges(c.tensor, inside);
  };
  Cues& wc = d.reused.work;
  detail::workingImage(image, d.work.size, wc.raw);
  cuesOf(d.work, wc);
  wc.keep.assign(w.seeds.size(), 1);
  if (d.appearance > 0.0) d.model.learn(wc.img, w.seeds, w.seed_sector, kSectors, wc.keep);
  for (uint8_t k : wc.keep) (k ? out.seeds_used : out.seeds_dropped) += 1;
  if (out.seeds_used == 0) throw DataError("image", "", "no seed pixel around the robot looks like floor");
  if (out.seeds_dropped > 0) {
    std::ostringstream os;
    os << out.seeds_dropped << " of " << w.seeds.size()
       << " seed-ring pixels around the robot do not look like the rest (a person, an object or the robot's "
          "own body on the ring?) and were not used";
    out.warnings.push_back(os.str());
  }
  const auto hybridSphere = [&](Level& lv, cv::Mat& G) {
    if (o.hybrid_lambda <= 0.0) return;
    if (!lv.sphere) lv.sphere = std::make_unique<GridMetric>(MetricField::sphere(lv.camera), lv.size, lv.layout.domain);
    G += lv.sphere->samples();
  };

  // The non-floor front, from what is never floor, in the edges alone: it
  // flows down walls and through everything not separated from them by an
  // edge, and stops at edges, where it meets the floor front. It runs after
  // the floor front and stops where that came clearly first: by a third of
  // the limit, more than any comparison of the two asks for (a quarter of
  // the limit makes the first pass's clear win). Such a pixel keeps that
  // bound, the floor's distance plus the margin, a value below its own: the
  // full-resolution comparison interpolates it as it would the real one, on
  // the safe side. (Without the ceiling it marched over the floor too; the
  // ceiling spares 18 % and 41 % of its pixels on the corridor and hall.)
  const float clear_margin = static_cast<float>(o.competing_limit / 3.0);
  auto nonFloorFront = [&](Level& lv, const Cues& c, const cv::Mat& seeds, cv::Mat& distance, double limit,
                           const cv::Mat& floor_distance) {
    cv::Mat cost;  // what looks like floor slows it down
    if (!c.likelihood.empty() && o.non_floor_appearance > 0.0) {
      cv::pow(c.likelihood * (static_cast<float>(o.non_floor_appearance) * c.lambda), 2.0, d.reused.non_floor_cost);
      cost = d.reused.non_floor_cost;
    }
    cv::Mat G = lv.metricToWrite(d.reused.metric);
    detail::edgeMetric(c.edges, cv::Mat(), cost, o.colour.epsilon, o.colour.scale, d.anisotropy, G);
    hybridSphere(lv, G);
    lv.marchInto(G, lv.layout.non_floor_region);
    lv.solver->addSourceMask(seeds);
    // Beyond the limit its value changes nothing: the floor front stops
    // there too, and wins whatever the non-floor front reaches later.
    FastMarchingOptions no;
    no.max_distance = limit;
    no.bucket_width = kFrontBucket;
    cv::Mat& ceiling = d.reused.ceiling;
    cv::add(floor_distance, clear_margin, ceiling);  // NaN (floor not reached): no ceiling
    lv.solver->setCeiling(ceiling);
    lv.solver->solve(no);
    lv.solver->setCeiling(cv::Mat());  // the solver's next front is a floor front
    lv.solver->distance().copyTo(distance);
    // Where the ceiling stopped it (not reached, the floor reached): the
    // bound. NaN is found with CMP_EQ, false on NaN (OpenCV 4.6's CMP_NE
    // is false on NaN too in its vectorised path).
    cv::Mat &stopped = d.reused.stopped, &floor_reached = d.reused.floor_reached;
    cv::compare(distance, distance, stopped, cv::CMP_EQ);
    cv::bitwise_not(stopped, stopped);
    cv::compare(floor_distance, floor_distance, floor_reached, cv::CMP_EQ);
    cv::bitwise_and(stopped, floor_reached, stopped);
    ceiling.copyTo(distance, stopped);
  };
  // The floor front. The body is passable (the floor goes on beneath the
  // robot): no cost inside it, and no edge where its own outline is. With
  // the competing front, it runs to max_distance (the first arrival
  // decides); alone, it stops once its threshold is known.
  ValleyFinder finder(o.max_distance);
  auto floorFront = [&](Level& lv, const Cues& c, cv::Mat& distance, double& threshold, double reach = INFINITY) {
    const Layout& l = lv.layout;
    cv::Mat G = lv.metricToWrite(d.reused.metric);
    detail::edgeMetric(c.edges, c.edge_weight, c.floor_cost, o.colour.epsilon, o.colour.scale, d.anisotropy, G);
    hybridSphere(lv, G);
    if (!l.body.empty()) {
      const cv::Vec3f eps(static_cast<float>(o.colour.epsilon), 0.0f, static_cast<float>(o.colour.epsilon));
      for (int y = 0; y < G.rows; ++y) {
        cv::Vec3f* g = G.ptr<cv::Vec3f>(y);
        const uint8_t* body = l.body.ptr<uint8_t>(y);
        const uint8_t* band = l.body_band.ptr<uint8_t>(y);
        const float* cost = c.floor_cost.empty() ? nullptr : c.floor_cost.ptr<float>(y);
        for (int x = 0; x < G.cols; ++x) {
          if (body[x])
            g[x] = eps;
          else if (band[x])
            g[x] = eps + cv::Vec3f(cost ? cost[x] : 0.0f, 0.0f, cost ? cost[x] : 0.0f);
        }
      }
    }
    lv.marchInto(G, cv::Mat());
    for (size_t i = 0; i < l.seeds.size(); ++i)
      if (c.keep[i]) lv.solver->addSourcePixel(l.seeds[i], 0.0);
    FastMarchingOptions fo;
    fo.max_distance = o.max_distance;
    // Alone, the front keeps the exact order: its threshold comes from the
    // histogram of the distances as they are accepted, and a threshold
    // given instead gives the same mask.
    fo.bucket_width = d.competing ? kFrontBucket : 0.0;
    finder = ValleyFinder(o.max_distance);
    if (o.threshold > 0.0)
      fo.max_distance = std::min({o.max_distance, o.threshold, reach});
    else if (d.competing)
      fo.max_distance = std::min({o.max_distance, o.competing_limit, reach});
    else
      fo.stop_when = [&](double dist) { return finder.add(dist); };
    lv.solver->solve(fo);
    lv.solver->distance().copyTo(distance);
    if (o.threshold > 0.0) {
      threshold = o.threshold;
    } else if (d.competing) {
      threshold = std::min(o.max_distance, o.competing_limit);
    } else {
      finder.finish();
      threshold = finder.choice().threshold;
    }
  };
  auto appearanceCosts = [&](const Level& lv, Cues& c) {
    // 0 outside the mirror, as the model gives; zeroed once, as each frame
    // writes the box alone. (It is handed out only upsampled, or cloned.)
    if (c.likelihood.size() != c.img.size() || c.likelihood.type() != CV_32F)
      c.likelihood = cv::Mat::zeros(c.img.size(), CV_32F);
    d.model
        .likelihood(c.img(lv.cues), lv.layout.domain(lv.cues), o.appearance_scale * lv.scale / d.work.scale)
        .copyTo(c.likelihood(lv.cues));
    // Edges between two floor-like sides cost texture_damping of an edge.
    cv::erode(c.likelihood, c.lmin, disc(2));
    c.edge_weight = 1.0f - (1.0f - static_cast<float>(o.texture_damping)) * cv::min(c.lmin, 1.0f);
    c.floor_cost = 1.0f - c.likelihood;
    cv::pow(c.floor_cost * c.lambda, 2.0, c.floor_cost);
  };
  const double limit = std::min(o.max_distance, o.competing_limit);  // the non-floor front's
  if (d.appearance <= 0.0) {  // one pass, on the image's edges alone
    floorFront(d.work, wc, d.reused.work_distance, out.threshold);
    if (d.competing) nonFloorFront(d.work, wc, w.above_horizon, d.reused.work_non_floor, limit, d.reused.work_distance);
  } else {
    // A first pass, coarser when there is a probe level: the floor it
    // finds, well inside its threshold and won against the non-floor front,
    // teaches the model how the floor looks farther out (GrabCut-like); then
    // both fronts run again at the working resolution, the non-floor one
    // also from what clearly does not look like floor (objects standing on
    // the floor, which no wall connects to).
    Level* first_level = &d.work;
    Cues& pc = d.reused.probe;
    pc.keep.clear();
    if (d.probe) {
      // A probe seed is used where its sector's working seeds are; with
      // none of them used, the first pass stays at the working resolution.
      std::vector<uint8_t> sector_used(kSectors, 0);
      for (size_t i = 0; i < w.seeds.size(); ++i) sector_used[w.seed_sector[i]] |= wc.keep[i];
      for (int sector : d.probe->layout.seed_sector) pc.keep.push_back(sector_used[sector]);
      if (std::find(pc.keep.begin(), pc.keep.end(), 1) != pc.keep.end()) {
        first_level = d.probe.get();
        cv::resize(wc.img, pc.raw, first_level->size, 0, 0, cv::INTER_AREA);
        cuesOf(*first_level, pc);
      }
    }
    Level& lv = *first_level;
    const bool coarse = first_level != &d.work;
    Cues& c = coarse ? pc : wc;
    appearanceCosts(lv, c);
    cv::Mat& distance = d.reused.probe_distance;
    cv::Mat& non_floor = d.reused.probe_non_floor;
    // The first pass reads the floor front up to half its threshold and
    // the non-floor front up to a quarter of the limit beyond that: each
    // stops a hundredth of the limit further (a margin over float
    // rounding), and what they reach is the same as when they go on.
    // With a threshold found from the histogram the floor front goes on.
    double threshold = 0.0;
    const double known = o.threshold > 0.0 ? o.threshold : d.competing ? limit : 0.0;  // before the front
    const double slack = 0.01 * o.competing_limit;  // over float rounding
    floorFront(lv, c, distance, threshold, known > 0.0 ? 0.5 * known + slack : INFINITY);
    if (d.competing)
      nonFloorFront(lv, c, lv.layout.above_horizon, non_floor,
                    std::min(limit, 0.5 * known + 0.25 * o.competing_limit + slack), distance);
    cv::Mat first = (distance <= 0.5 * threshold) & lv.layout.domain;
    if (d.competing) {  // won clearly: by more than a quarter of the limit
      // (The non-floor map is finite wherever the floor front reached: its
      // distance, or the ceiling's bound, a third of the limit beyond.)
      first &= (non_floor - distance) > static_cast<float>(0.25 * o.competing_limit);
      first &= lv.layout.non_floor_region;  // never the body: the model learns the floor
    }
    cv::erode(first, first, disc(2));
    if (coarse) {
      cv::resize(first, first, d.work.size, 0, 0, cv::INTER_NEAREST);
      first &= domain;
    }
    d.model.refit(wc.img, first);
    appearanceCosts(d.work, wc);
    if (o.floor_likelihood_map) out.floor_likelihood = wc.likelihood;
    cv::Mat unlike;
    if (d.competing) {
      unlike = (wc.likelihood < static_cast<float>(o.non_floor_likelihood)) & w.non_floor_region;
      cv::erode(unlike, unlike, disc(2));
    }
    floorFront(d.work, wc, d.reused.work_distance, out.threshold);
    if (d.competing)
      nonFloorFront(d.work, wc, w.above_horizon | unlike, d.reused.work_non_floor, limit, d.reused.work_distance);
  }
  out.distance = d.reused.work_distance;
  if (d.competing) out.non_floor_distance = d.reused.work_non_floor;
  if (o.threshold > 0.0) {
    out.threshold_method = ThresholdMethod::Given;
    out.confidence = 1.0;
  } else if (d.competing) {
    out.threshold_method = ThresholdMethod::CompetingFronts;
  } else {
    const ThresholdChoice c = finder.choice();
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

  // Back to full resolution: the distances are interpolated bilinearly, so
  // the outline falls between working pixels. An unreached working pixel
  // (NaN) makes the full-resolution pixels it weighs in NaN, never free:
  // the outline stays within the reached pixels, on the safe side.
  auto upsample = [&](cv::Mat& m, cv::Mat& reused) {
    if (m.empty()) return;
    if (m.size() == camera.imageSize()) {  // the working map itself: the next frame writes it again
      m = m.clone();
      return;
    }
    reusable(reused, camera.imageSize(), CV_32F);
    cv::resize(m, reused, camera.imageSize(), 0, 0, cv::INTER_LINEAR);
    m = reused;
  };
  upsample(out.distance, d.reused.distance);
  upsample(out.non_floor_distance, d.reused.non_floor);
  upsample(out.floor_likelihood, d.reused.likelihood);
  // Where the fronts stopped: beyond it, a pixel was not reached.
  const float beyond = static_cast<float>(2.0 * (d.competing ? std::min(o.max_distance, o.competing_limit) : o.max_distance));
  const Layout& full = d.full;
  const cv::Rect& roi = d.post;
  const cv::Mat full_domain = full.domain(roi);
  const cv::Mat distance = out.distance(roi), non_floor = d.competing ? out.non_floor_distance(roi) : cv::Mat();
  // Free: within the threshold, not where the non-floor front came first,
  // in the mirror, not body. In OpenCV's vectorised passes over the box
  // (a per-pixel loop of branches took several times as long); a NaN
  // compares false in both (an unreached pixel is not free, and the
  // non-floor front that never came did not come first).
  cv::Mat& mask = d.reused.roi_mask;
  cv::compare(distance, out.threshold, mask, cv::CMP_LE);
  if (d.competing) {
    cv::compare(non_floor, distance, d.reused.spare, cv::CMP_LT);
    mask.setTo(0, d.reused.spare);
  }
  const cv::Mat& on_floor = d.on_floor;
  auto keepOnFloor = [&](cv::Mat& m) { cv::bitwise_and(m, on_floor, m); };
  keepOnFloor(mask);

  if (o.morphology_radius > 0) {
    const cv::Mat k = disc(o.morphology_radius);
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN, k);
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, k);
    keepOnFloor(mask);
  }
  // Keep what touches the seed ring: the floor the robot stands on. Its
  // 8-connected components are flooded from the ring, which reads the
  // components kept and their outline, not every pixel of the box.
  for (const cv::Point& p : full.touch_points) {  // outside the box the mask is 0: nothing to touch
    if (!roi.contains(p)) continue;
    const cv::Point q = p - roi.tl();
    if (mask.at<uint8_t>(q) == 255) cv::floodFill(mask, q, cv::Scalar(128), nullptr, cv::Scalar(), cv::Scalar(), 8);
  }
  cv::compare(mask, 128, mask, cv::CMP_EQ);
  // Fill small holes (texture, specks); the blind spot is never free.
  {
    // (Areas counted here, not by connectedComponentsWithStats: its
    // parallel form allocates in OpenCV's worker threads and frees in the
    // caller's, which ThreadSanitizer cannot follow through TBB.)
    cv::Mat& holes = d.reused.spare;
    cv::Mat& labels = d.reused.labels;
    cv::bitwise_not(mask, holes);  // in the mirror and not free
    cv::bitwise_and(holes, full_domain, holes);
    const int m = cv::connectedComponents(holes, labels, 4, CV_32S);
    // Only hole pixels carry a label: the rest of the box (free, outside
    // the mirror) is skipped eight pixels at a time.
    std::vector<int> area(m, 0);
    forEachSet(holes, [&](int y, int x) { ++area[labels.at<int>(y, x)]; });
    std::vector<uint8_t> fill(m, 0);
    for (int l = 1; l < m; ++l) fill[l] = area[l] < o.min_hole_area ? 255 : 0;
    forEachSet(holes, [&](int y, int x) { mask.at<uint8_t>(y, x) |= fill[labels.at<int>(y, x)]; });
    keepOnFloor(mask);
  }
  if (o.margin > 0) {  // a safety margin: boundaries are uncertain by about a pixel
    cv::erode(mask, d.reused.spare, disc(o.margin));
    std::swap(mask, d.reused.spare);
  }
  cv::Mat& full_mask = d.reused.mask;
  reusable(full_mask, camera.imageSize(), CV_8U);
  full_mask.setTo(0);
  mask.copyTo(full_mask(roi));
  out.mask = full_mask;
  if (out.threshold_method == ThresholdMethod::CompetingFronts) {
    // How decisively the outline was drawn: the share of the pixels two to
    // three pixels outside it that the floor front reached clearly later
    // than the non-floor front (by a fiftieth of a full edge), or not at all.
    cv::Mat& outside = d.reused.spare;
    cv::Mat& near = d.reused.near;
    cv::dilate(mask, outside, disc(3));
    cv::dilate(mask, near, disc(1));
    cv::subtract(outside, near, outside);  // the ring: 0/255 masks, near within outside
    size_t total = 0, decisive = 0;
    forEachSet(outside, [&](int y, int x) {
      if (!on_floor.at<uint8_t>(y, x)) return;
      const float fd = distance.at<float>(y, x), nd = non_floor.at<float>(y, x);
      ++total;
      decisive += !(fd < beyond) || fd - nd > 0.02f;
    });
    out.confidence = total ? static_cast<double>(decisive) / total : 1.0;
  }

  std::vector<std::vector<cv::Point>> contours;
  std::vector<cv::Vec4i> hierarchy;
  mask.copyTo(d.reused.spare);
  cv::findContours(d.reused.spare, contours, hierarchy, cv::RETR_CCOMP, cv::CHAIN_APPROX_NONE, roi.tl());
  for (size_t i = 0; i < contours.size(); ++i) {
    if (contours[i].size() < 3) continue;
    (hierarchy[i][3] < 0 ? out.outlines : out.holes).push_back(toPolygon(contours[i], o.polygon_tolerance));
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace catageo
