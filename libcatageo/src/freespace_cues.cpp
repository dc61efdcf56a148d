// SPDX-License-Identifier: GPL-3.0-or-later
#include "freespace_cues.hpp"

#include <catageo/error.hpp>

#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace catageo::detail {
namespace {

// 1-D Gaussian and its derivative, sampled at integers and normalised so
// that the derivative of a unit ramp is exactly 1 (cv::sepFilter2D
// correlates: the derivative kernel is +i e).
void gaussianKernels(double sigma, cv::Mat& g, cv::Mat& dg) {
  if (sigma <= 0.0) {  // Sobel: [1 2 1]/4 smoothing, [-1 0 1]/2 derivative
    g = (cv::Mat_<float>(3, 1) << 0.25f, 0.5f, 0.25f);
    dg = (cv::Mat_<float>(3, 1) << -0.5f, 0.0f, 0.5f);
    return;
  }
  const int r = std::max(1, static_cast<int>(std::ceil(3.0 * sigma)));
  g.create(2 * r + 1, 1, CV_32F);
  dg.create(2 * r + 1, 1, CV_32F);
  double sg = 0.0, sdg = 0.0;
  for (int i = -r; i <= r; ++i) {
    const double e = std::exp(-0.5 * i * i / (sigma * sigma));
    sg += e;
    sdg += i * i * e;
  }
  for (int i = -r; i <= r; ++i) {
    const double e = std::exp(-0.5 * i * i / (sigma * sigma));
    g.at<float>(i + r) = static_cast<float>(e / sg);
    dg.at<float>(i + r) = static_cast<float>(i * e / sdg);
  }
}

void blur(cv::Mat& m, double sigma) {
  if (sigma > 0.0) cv::GaussianBlur(m, m, cv::Size(0, 0), sigma, sigma, cv::BORDER_REFLECT);
}

// One axis of area resampling as cv::resize's INTER_AREA weighs it: each
// destination pixel d takes the source pixels s it covers, with their
// shares w of it (summing to 1).
struct AreaTap {
  int d, s;
  float w;
};

std::vector<AreaTap> areaTaps(int ssize, int dsize) {
  const double scale = 1.0 / (static_cast<double>(dsize) / ssize);
  std::vector<AreaTap> taps;
  for (int d = 0; d < dsize; ++d) {
    const double f1 = d * scale, f2 = f1 + scale, cell = std::min(scale, ssize - f1);
    const int s2 = std::min(static_cast<int>(std::floor(f2)), ssize - 1);
    const int s1 = std::min(static_cast<int>(std::ceil(f1)), s2);
    if (s1 - f1 > 1e-3) taps.push_back({d, s1 - 1, static_cast<float>((s1 - f1) / cell)});
    for (int s = s1; s < s2; ++s) taps.push_back({d, s, static_cast<float>(1.0 / cell)});
    if (f2 - s2 > 1e-3) taps.push_back({d, s2, static_cast<float>(std::min({f2 - s2, 1.0, cell}) / cell)});
  }
  return taps;
}

// Area-averages the first `cn` of src's channels into dst (CV_32F, cn
// channels, its size), times `unit`: the same weights as cv::resize's
// INTER_AREA, its sums in another order (equal to float rounding). Rows
// first: each source row converted to float once and added into its
// destination rows whole (OpenCV's vectorised convertTo and scaleAdd), so
// that the per-pixel sums across columns are made on the destination's
// rows only.
void areaResize(const cv::Mat& src, int cn, double unit, cv::Mat& dst) {
  const int cn_in = src.channels(), n = src.cols * cn_in;
  const std::vector<AreaTap> xt = areaTaps(src.cols, dst.cols), yt = areaTaps(src.rows, dst.rows);
  // The columns' taps as `per` of each destination pixel, the missing ones
  // padded with a zero weight on a zero pixel past the row's end (adding
  // 0 leaves a sum as it is): a loop of the same length for every pixel,
  // whose branch is always predicted (with 2 or 3 taps by turns it missed
  // about once a pixel, and the adds went from tap to tap through memory).
  int per = 0;
  for (size_t k = 0, first = 0; k <= xt.size(); ++k)
    if (k == xt.size() || xt[k].d != xt[first].d) {
      per = std::max(per, static_cast<int>(k - first));
      first = k;
    }
  std::vector<int> at(static_cast<size_t>(dst.cols) * per, n);
  std::vector<float> weight(at.size(), 0.0f);
  for (size_t k = 0, j = 0; k < xt.size(); ++k) {
    j = k > 0 && xt[k].d == xt[k - 1].d ? j + 1 : static_cast<size_t>(xt[k].d) * per;
    at[j] = cn_in * xt[k].s;
    weight[j] = xt[k].w;
  }
  cv::Mat source_row(1, n, CV_32F), buffer(1, n + cn_in, CV_32F, cv::Scalar(0.0f));
  cv::Mat row = buffer.colRange(0, n);
  int converted = -1;
  size_t j = 0;
  for (int dy = 0; dy < dst.rows; ++dy) {
    std::fill(row.ptr<float>(), row.ptr<float>() + n, 0.0f);
    for (; j < yt.size() && yt[j].d == dy; ++j) {
      if (yt[j].s != converted) {
        src.row(yt[j].s).reshape(1, 1).convertTo(source_row, CV_32F, unit);
        converted = yt[j].s;
      }
      cv::scaleAdd(source_row, yt[j].w, row, row);
    }
    // Each destination pixel's taps summed in registers, in their order:
    // the same sums as adding into it tap by tap.
    float* D = dst.ptr<float>(dy);
    const float* r = buffer.ptr<float>();
    const int* a = at.data();
    const float* w = weight.data();
    if (cn == 3) {
      for (int d = 0; d < dst.cols; ++d, a += per, w += per) {
        float a0 = 0.0f, a1 = 0.0f, a2 = 0.0f;
        for (int k = 0; k < per; ++k) {
          const float* p = r + a[k];
          a0 += w[k] * p[0];
          a1 += w[k] * p[1];
          a2 += w[k] * p[2];
        }
        D[3 * d] = a0;
        D[3 * d + 1] = a1;
        D[3 * d + 2] = a2;
      }
    } else {
      for (int d = 0; d < dst.cols; ++d, a += per, w += per) {
        float a0 = 0.0f;
        for (int k = 0; k < per; ++k) a0 += w[k] * r[a[k]];
        D[d] = a0;
      }
    }
  }
}

// What a pixel value of 1.0 is in the image's depth.
double unitOf(const cv::Mat& image) {
  switch (image.depth()) {
    case CV_8U: return 1.0 / 255.0;
    case CV_16U: return 1.0 / 65535.0;
    case CV_32F:
    case CV_64F: return 1.0;
    default: throw InvalidArgument("free space: the image depth must be 8U, 16U, 32F or 64F");
  }
}

}  // namespace

cv::Mat workingImage(const cv::Mat& image) {
  if (image.empty()) throw InvalidArgument("free space: the image is empty");
  const double scale = unitOf(image);
  cv::Mat src = image;
  if (image.channels() == 4) {  // BGRA: the alpha channel is no colour
    std::vector<cv::Mat> ch;
    cv::split(image, ch);
    ch.resize(3);
    cv::merge(ch, src);
  } else if (image.channels() == 2) {
    cv::extractChannel(image, src, 0);
  } else if (image.channels() != 1 && image.channels() != 3) {
    throw InvalidArgument("free space: 1 to 4 channels expected");
  }
  cv::Mat out;
  src.convertTo(out, CV_MAKETYPE(CV_32F, src.channels()), scale);
  return out;
}

cv::Mat workingImage(const cv::Mat& image, cv::Size size) {
  cv::Mat out;
  workingImage(image, size, out);
  return out;
}

void workingImage(const cv::Mat& image, cv::Size size, cv::Mat& out) {
  if (image.empty()) throw InvalidArgument("free space: the image is empty");
  if (size == image.size()) {
    out = workingImage(image);
    return;
  }
  if (size.width > image.cols || size.height > image.rows || size.width < 1 || size.height < 1)
    throw InvalidArgument("free space: the working size must be within the image's");
  if (image.channels() < 1 || image.channels() > 4) throw InvalidArgument("free space: 1 to 4 channels expected");
  // BGRA: the alpha channel is no colour; two channels: grey and alpha.
  const int cn = image.channels() == 4 ? 3 : image.channels() == 2 ? 1 : image.channels();
  const double unit = unitOf(image);
  out.create(size, CV_MAKETYPE(CV_32F, cn));
  areaResize(image, cn, unit, out);
}

namespace {

// (f(x + 1) - f(x - 1)) / 2 across and along the rows of a multi-channel
// float image, its border reflected (f(-1) = f(0)) as cv::BORDER_REFLECT.
void centralDifferences(const cv::Mat& f, cv::Mat& fx, cv::Mat& fy) {
  const int n = f.channels(), w = f.cols * n;
  fx.create(f.size(), f.type());
  fy.create(f.size(), f.type());
  for (int y = 0; y < f.rows; ++y) {
    const float* up = f.ptr<float>(std::max(y - 1, 0));
    const float* row = f.ptr<float>(y);
    const float* down = f.ptr<float>(std::min(y + 1, f.rows - 1));
    float* dx = fx.ptr<float>(y);
    float* dy = fy.ptr<float>(y);
    for (int i = 0; i < w; ++i) dy[i] = 0.5f * (down[i] - up[i]);
    if (f.cols == 1) {
      std::fill(dx, dx + w, 0.0f);
      continue;
    }
    for (int c = 0; c < n; ++c) {
      dx[c] = 0.5f * (row[n + c] - row[c]);
      dx[w - n + c] = 0.5f * (row[w - n + c] - row[w - 2 * n + c]);
    }
    for (int i = n; i < w - n; ++i) dx[i] = 0.5f * (row[i + n] - row[i - n]);
  }
}

}  // namespace

cv::Mat edgeTensor(const cv::Mat& img, ColourMetric metric, double intensity_weight,
                   const StructureTensorOptions& o) {
  cv::Mat g, dg;
  gaussianKernels(o.gradient_sigma, g, dg);
  // Filtered as one multi-channel image: the same per-channel sums as
  // channel by channel, in a third of the passes.
  const int n = img.channels();
  const bool qi = metric == ColourMetric::QuasiInvariant && n == 3;
  cv::Mat Fx, Fy, F;
  if (o.gradient_sigma > 0.0) {
    // The Gaussian-smoothed image, and its derivatives as its central
    // differences (the discrete derivative of the Gaussian scale space,
    // Lindeberg 1994): one filter pass of the image instead of three (they
    // were 45 % of the tensor's perf samples). The difference (-1, 0, 1) / 2 smooths
    // too, by a variance of 1/3 (sin w = w (1 - w^2 / 6 ...)): the Gaussian
    // gets that much less, so that the derivatives keep gradient_sigma's
    // scale (at least 0.5 px).
    cv::Mat gs, unused;
    gaussianKernels(std::sqrt(std::max(0.25, o.gradient_sigma * o.gradient_sigma - 1.0 / 3.0)), gs, unused);
    cv::sepFilter2D(img, F, CV_32F, gs, gs, cv::Point(-1, -1), 0.0, cv::BORDER_REFLECT);
    centralDifferences(F, Fx, Fy);
  } else {  // Sobel, as the option says
    cv::sepFilter2D(img, Fx, CV_32F, dg, g, cv::Point(-1, -1), 0.0, cv::BORDER_REFLECT);
    cv::sepFilter2D(img, Fy, CV_32F, g, dg, cv::Point(-1, -1), 0.0, cv::BORDER_REFLECT);
    if (qi) cv::sepFilter2D(img, F, CV_32F, g, g, cv::Point(-1, -1), 0.0, cv::BORDER_REFLECT);
  }
  cv::Mat t(img.size(), CV_32FC3);
  const float a2 = static_cast<float>(intensity_weight * intensity_weight);
  const float inv_sqrt3 = 1.0f / std::sqrt(3.0f);
  for (int y = 0; y < img.rows; ++y) {
    cv::Vec3f* out = t.ptr<cv::Vec3f>(y);
    const float* fx = Fx.ptr<float>(y);
    const float* fy = Fy.ptr<float>(y);
    if (!qi) {
      for (int x = 0; x < img.cols; ++x) {
        float s11 = 0.0f, s12 = 0.0f, s22 = 0.0f;
        for (int c = 0; c < n; ++c) {
          const float px = fx[n * x + c], py = fy[n * x + c];
          s11 += px * px;
          s12 += px * py;
          s22 += py * py;
        }
        out[x] = cv::Vec3f(s11, s12, s22);
      }
      continue;
    }
    const float* f = F.ptr<float>(y);
    int x = 0;
#if CV_SIMD128
    // Four pixels at a time, the same operations in the same order as the
    // loop below (bit-identical): this loop was 45 % of the tensor's perf samples.
    {
      using cv::v_float32x4;
      const v_float32x4 least = cv::v_setall_f32(1e-3f), grey = cv::v_setall_f32(inv_sqrt3),
                        share = cv::v_setall_f32(a2);
      float* o = out[0].val;
      for (; x + 4 <= img.cols; x += 4) {
        v_float32x4 bx, gx, rx, by, gy, ry, ex, ey, ez;
        cv::v_load_deinterleave(fx + 3 * x, bx, gx, rx);
        cv::v_load_deinterleave(fy + 3 * x, by, gy, ry);
        cv::v_load_deinterleave(f + 3 * x, ex, ey, ez);
        const v_float32x4 len = cv::v_sqrt(ex * ex + ey * ey + ez * ez), lit = len > least;
        ex = cv::v_select(lit, ex / len, grey);
        ey = cv::v_select(lit, ey / len, grey);
        ez = cv::v_select(lit, ez / len, grey);
        const v_float32x4 sx = bx * ex + gx * ey + rx * ez, sy = by * ex + gy * ey + ry * ez;
        const v_float32x4 qx0 = bx - sx * ex, qx1 = gx - sx * ey, qx2 = rx - sx * ez;
        const v_float32x4 qy0 = by - sy * ex, qy1 = gy - sy * ey, qy2 = ry - sy * ez;
        cv::v_store_interleave(o + 3 * x, qx0 * qx0 + qx1 * qx1 + qx2 * qx2 + share * sx * sx,
                               qx0 * qy0 + qx1 * qy1 + qx2 * qy2 + share * sx * sy,
                               qy0 * qy0 + qy1 * qy1 + qy2 * qy2 + share * sy * sy);
      }
    }
#endif
    for (; x < img.cols; ++x) {
      const float bx = fx[3 * x], gx = fx[3 * x + 1], rx = fx[3 * x + 2];
      const float by = fy[3 * x], gy = fy[3 * x + 1], ry = fy[3 * x + 2];
      // The shadow-shading direction: the colour itself (grey where dark).
      float ex = f[3 * x], ey = f[3 * x + 1], ez = f[3 * x + 2];
      const float len = std::sqrt(ex * ex + ey * ey + ez * ez);
      if (len > 1e-3f) {
        ex /= len;
        ey /= len;
        ez /= len;
      } else {
        ex = ey = ez = inv_sqrt3;
      }
      // Derivatives along it (shadows, shading, intensity edges) and across
      // it (the quasi-invariant: changes of chromaticity).
      const float sx = bx * ex + gx * ey + rx * ez, sy = by * ex + gy * ey + ry * ez;
      const float qx0 = bx - sx * ex, qx1 = gx - sx * ey, qx2 = rx - sx * ez;
      const float qy0 = by - sy * ex, qy1 = gy - sy * ey, qy2 = ry - sy * ez;
      out[x] = cv::Vec3f(qx0 * qx0 + qx1 * qx1 + qx2 * qx2 + a2 * sx * sx,
                         qx0 * qy0 + qx1 * qy1 + qx2 * qy2 + a2 * sx * sy,
                         qy0 * qy0 + qy1 * qy1 + qy2 * qy2 + a2 * sy * sy);
    }
  }
  blur(t, o.integration_sigma);
  return t;
}

cv::Mat principalEdges(const cv::Mat& tensor) {
  cv::Mat out;
  principalEdges(tensor, out);
  return out;
}

void principalEdges(const cv::Mat& tensor, cv::Mat& out) {
  CV_Assert(tensor.type() == CV_32FC3);
  out.create(tensor.size(), CV_32FC4);
  for (int y = 0; y < tensor.rows; ++y) {
    const cv::Vec3f* t = tensor.ptr<cv::Vec3f>(y);
    cv::Vec4f* p = out.ptr<cv::Vec4f>(y);
    for (int x = 0; x < tensor.cols; ++x) {
      const float a = t[x][0], b = t[x][1], c = t[x][2];
      const float k1 = 0.5f * (a + c) + std::sqrt(0.25f * (a - c) * (a - c) + b * b);
      // The eigenvector of k1 from the better-conditioned row of (T - k1 I).
      float vx = a >= c ? k1 - c : b, vy = a >= c ? b : k1 - a;
      const float n = std::sqrt(vx * vx + vy * vy);
      if (n > 0.0f) {
        vx /= n;
        vy /= n;
      } else {
        vx = 1.0f;
        vy = 0.0f;
      }
      p[x] = cv::Vec4f(k1, vx * vx, vx * vy, vy * vy);
    }
  }
}

void edgeMetric(const cv::Mat& principal, const cv::Mat& weight, const cv::Mat& iso, double epsilon, double scale,
                double max_anisotropy, cv::Mat& out) {
  CV_Assert(principal.type() == CV_32FC4);
  const float floor_share = max_anisotropy > 0.0 ? static_cast<float>(1.0 / (max_anisotropy * max_anisotropy)) : 0.0f;
  const float eps = static_cast<float>(epsilon), sc = static_cast<float>(scale);
  out.create(principal.size(), CV_32FC3);
  for (int y = 0; y < principal.rows; ++y) {
    const cv::Vec4f* p = principal.ptr<cv::Vec4f>(y);
    const float* w = weight.empty() ? nullptr : weight.ptr<float>(y);
    const float* s = iso.empty() ? nullptr : iso.ptr<float>(y);
    cv::Vec3f* g = out.ptr<cv::Vec3f>(y);
    for (int x = 0; x < principal.cols; ++x) {
      const float k = sc * p[x][0] * (w ? w[x] : 1.0f);
      const float add = s ? s[x] : 0.0f;
      const float diag = std::max(eps, k * floor_share) + add;
      g[x] = cv::Vec3f(k * p[x][1] + diag, k * p[x][2], k * p[x][3] + diag);
    }
  }
}

namespace {

struct Features {
  float r, g, log_i;
};

constexpr float kLogMin = -4.6f, kLogMax = 0.05f;  // log intensity range: 0.01 .. 1.05

inline Features features(const float* p, int channels) {
  if (channels == 1) return {0.0f, 0.0f, std::log(std::max(p[0], 0.0f) + 0.01f)};
  const float s = p[0] + p[1] + p[2];
  const float inv = s > 1e-4f ? 1.0f / s : 0.0f;
  return {p[2] * inv, p[1] * inv, std::log(std::max(s / 3.0f, 0.0f) + 0.01f)};
}

inline int chromaBin(float v, int bins) { return std::clamp(static_cast<int>(v * bins), 0, bins - 1); }
inline int intensityBin(float l, int bins) {
  return std::clamp(static_cast<int>((l - kLogMin) / (kLogMax - kLogMin) * bins), 0, bins - 1);
}

// Gaussian smoothing of a 1-D or 2-D histogram (bins x bins, row major).
void smoothHistogram(std::vector<float>& h, int cols, int rows, double sigma) {
  cv::Mat m(rows, cols, CV_32F, h.data());
  cv::GaussianBlur(m, m, cv::Size(0, 0), sigma, rows > 1 ? sigma : 1e-6, cv::BORDER_CONSTANT);
}

// Normalises h so that a typical seed's bin (the 20th percentile of the
// seeds' values) is 1, capped at 1.
void normalise(std::vector<float>& h, std::vector<float> at_seeds) {
  if (at_seeds.empty()) return;
  std::nth_element(at_seeds.begin(), at_seeds.begin() + at_seeds.size() / 5, at_seeds.end());
  const float typical = std::max(at_seeds[at_seeds.size() / 5], 1e-12f);
  for (float& v : h) v = std::min(1.0f, v / typical);
}

}  // namespace

void FloorModel::learn(const cv::Mat& img, const std::vector<cv::Point>& seeds, const std::vector<int>& sector,
                       int sectors, std::vector<uint8_t>& keep) {
  const int channels = img.channels();
  colour_ = channels == 3;
  keep.assign(seeds.size(), 1);
  std::vector<Features> feat(seeds.size());
  for (size_t i = 0; i < seeds.size(); ++i) feat[i] = features(img.ptr<float>(seeds[i].y) + channels * seeds[i].x, channels);

  // Sectors whose median colour is far from the median of the sectors' are
  // not floor (a person, a box, a foot on the ring): chromaticity for
  // colour cameras, intensity for grey ones (darker may be a shadow).
  std::vector<std::vector<Features>> per(sectors);
  for (size_t i = 0; i < seeds.size(); ++i) per[sector[i]].push_back(feat[i]);
  auto median = [](std::vector<float> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  std::vector<Features> med(sectors);
  std::vector<float> mr, mg, ml;
  for (int s = 0; s < sectors; ++s) {
    if (per[s].empty()) continue;
    std::vector<float> r, g, l;
    for (const Features& f : per[s]) {
      r.push_back(f.r);
      g.push_back(f.g);
      l.push_back(f.log_i);
    }
    med[s] = {median(r), median(g), median(l)};
    mr.push_back(med[s].r);
    mg.push_back(med[s].g);
    ml.push_back(med[s].log_i);
  }
  if (mr.empty()) return;
  const Features ref{median(mr), median(mg), median(ml)};
  std::vector<uint8_t> bad(sectors, 0);
  for (int s = 0; s < sectors; ++s) {
    if (per[s].empty()) continue;
    if (colour_)
      bad[s] = std::hypot(med[s].r - ref.r, med[s].g - ref.g) > 0.05f;
    else
      bad[s] = med[s].log_i - ref.log_i > std::log(2.0f) || med[s].log_i - ref.log_i < -std::log(4.0f);
  }
  int good = 0;
  for (int s = 0; s < sectors; ++s) good += !per[s].empty() && !bad[s];
  if (good * 2 < static_cast<int>(mr.size())) std::fill(bad.begin(), bad.end(), 0);  // no majority: keep all
  for (size_t i = 0; i < seeds.size(); ++i) keep[i] = !bad[sector[i]];

  std::vector<cv::Point> used;
  for (size_t i = 0; i < seeds.size(); ++i)
    if (keep[i]) used.push_back(seeds[i]);
  fit(img, used);
}

void FloorModel::refit(const cv::Mat& img, const cv::Mat& mask) {
  std::vector<cv::Point> points;
  for (int y = 0; y < mask.rows; y += 2)
    for (int x = 0; x < mask.cols; x += 2)
      if (mask.at<uint8_t>(y, x)) points.emplace_back(x, y);
  if (points.size() >= 100) fit(img, points);
}

void FloorModel::fit(const cv::Mat& img, const std::vector<cv::Point>& points) {
  const int channels = img.channels();
  std::vector<Features> feat(points.size());
  for (size_t i = 0; i < points.size(); ++i)
    feat[i] = features(img.ptr<float>(points[i].y) + channels * points[i].x, channels);
  chroma_.assign(kChromaBins * kChromaBins, 0.0f);
  intensity_.assign(kIntensityBins, 0.0f);
  for (const Features& f : feat) {
    chroma_[chromaBin(f.g, kChromaBins) * kChromaBins + chromaBin(f.r, kChromaBins)] += 1.0f;
    intensity_[intensityBin(f.log_i, kIntensityBins)] += 1.0f;
  }
  smoothHistogram(chroma_, kChromaBins, kChromaBins, 2.0);
  smoothHistogram(intensity_, kIntensityBins, 1, 2.0);
  // Shadows: darker than a floor mode by up to 6x is as likely as the mode;
  // sunlit floor where the seeds are in shade, the light changing across
  // the floor, vignetting: brighter by up to 4x (1.6x for grey cameras).
  const float per_bin = (kLogMax - kLogMin) / kIntensityBins;
  // Colour cameras have chromaticity to tell floor apart; a grey one has
  // intensity only, so it tolerates less.
  const float up = colour_ ? 4.0f : 1.6f;
  const int darker = static_cast<int>(std::log(6.0f) / per_bin), brighter = static_cast<int>(std::log(up) / per_bin);
  std::vector<float> extended(kIntensityBins, 0.0f);
  for (int i = 0; i < kIntensityBins; ++i)
    for (int j = std::max(0, i - brighter); j <= std::min(kIntensityBins - 1, i + darker); ++j)
      extended[i] = std::max(extended[i], intensity_[j]);
  std::vector<float> at_c, at_i;
  for (const Features& f : feat) {
    at_c.push_back(chroma_[chromaBin(f.g, kChromaBins) * kChromaBins + chromaBin(f.r, kChromaBins)]);
    at_i.push_back(extended[intensityBin(f.log_i, kIntensityBins)]);
  }
  intensity_ = extended;
  normalise(chroma_, at_c);
  normalise(intensity_, at_i);
}

cv::Mat FloorModel::likelihood(const cv::Mat& img, const cv::Mat& domain, double scale) const {
  cv::Mat L(img.size(), CV_32F, cv::Scalar(0.0f));
  if (intensity_.empty()) return L;
  const int channels = img.channels();
  for (int y = 0; y < img.rows; ++y) {
    const float* p = img.ptr<float>(y);
    const uint8_t* d = domain.ptr<uint8_t>(y);
    float* out = L.ptr<float>(y);
    for (int x = 0; x < img.cols; ++x) {
      if (!d[x]) continue;
      const Features f = features(p + channels * x, channels);
      float l = intensity_[intensityBin(f.log_i, kIntensityBins)];
      if (colour_) {
        // Chromaticity is noise where it is dark: trust it as far as the
        // pixel is bright.
        const float s = p[channels * x] + p[channels * x + 1] + p[channels * x + 2];
        const float trust = s / (s + 0.15f);
        const float c = chroma_[chromaBin(f.g, kChromaBins) * kChromaBins + chromaBin(f.r, kChromaBins)];
        l *= trust * c + (1.0f - trust);
      }
      out[x] = l;
    }
  }
  blur(L, scale);
  return L;
}

}  // namespace catageo::detail
