// SPDX-License-Identifier: GPL-3.0-or-later
#include <catageo/eikonal.hpp>
#include <catageo/error.hpp>
#include <catageo/freespace.hpp>
#include <catageo/mesh.hpp>

#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cmath>

namespace catageo {
namespace {

std::vector<cv::Point2d> toPolygon(const std::vector<cv::Point>& contour, double tol) {
  std::vector<cv::Point> simple;
  cv::approxPolyDP(contour, simple, tol, true);
  return std::vector<cv::Point2d>(simple.begin(), simple.end());
}

}  // namespace

double automaticThreshold(cv::InputArray distanceIn, double max_distance) {
  const cv::Mat D = distanceIn.getMat();
  constexpr int kBins = 300;
  std::vector<double> hist(kBins, 0.0);
  for (int y = 0; y < D.rows; ++y)
    for (int x = 0; x < D.cols; ++x) {
      const float d = D.at<float>(y, x);
      if (!std::isfinite(d) || d > max_distance) continue;
      hist[std::min(kBins - 1, static_cast<int>(d / max_distance * kBins))] += 1.0;
    }
  // Smooth, then walk from the floor's peak at Dc = 0 (the seeds and the
  // homogeneous floor around them) to the first valley well below it.
  std::vector<double> s(kBins, 0.0);
  for (int i = 0; i < kBins; ++i)
    for (int k = -2; k <= 2; ++k) s[i] += hist[std::clamp(i + k, 0, kBins - 1)] / 5.0;
  double peak = s[0];
  int valley = kBins - 1;
  for (int i = 1; i + 1 < kBins; ++i) {
    peak = std::max(peak, s[i]);
    if (s[i] <= s[i - 1] && s[i] <= s[i + 1] && s[i] < 0.1 * peak) {
      valley = i;
      break;
    }
  }
  return (valley + 0.5) * max_distance / kBins;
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

FreeSpace extractFreeSpace(cv::InputArray imageIn, const UnifiedCamera& camera, const FreeSpaceOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const cv::Mat image = imageIn.getMat();
  if (image.empty()) throw DataError("image", "", "the image is empty");
  if (image.size() != camera.imageSize())
    throw DataError("image", "", "the image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                                     " but the calibration is " + std::to_string(camera.imageSize().width) + "x" +
                                     std::to_string(camera.imageSize().height));
  if (!(o.max_distance > 0.0)) throw InvalidArgument("free space: max_distance must be > 0");
  if (o.threshold < 0.0) throw InvalidArgument("free space: threshold must be >= 0");

  const cv::Mat domain = camera.domainMask();
  const GridMetric metric =
      o.hybrid_lambda > 0.0
          ? GridMetric(MetricField::hybrid(camera, image, o.hybrid_lambda, o.colour.tensor), camera.imageSize(), domain)
          : GridMetric::fromSamples(colourMetricFromTensor(structureTensor(image, o.colour.tensor), o.colour.epsilon,
                                                           o.colour.scale, o.colour.max_anisotropy),
                                    domain);
  GridFastMarching fm(metric);
  // Seeds: the ring just outside the blind spot.
  const double r0 = camera.parameters().blind_radius, r1 = r0 + o.seed_margin;
  for (int y = 0; y < domain.rows; ++y)
    for (int x = 0; x < domain.cols; ++x) {
      const double r = camera.radius({double(x), double(y)});
      if (r > r0 && r <= r1 && domain.at<uint8_t>(y, x)) fm.addSourcePixel({x, y}, 0.0);
    }
  FastMarchingOptions fo;
  fo.max_distance = o.max_distance;
  fm.solve(fo);

  FreeSpace out;
  out.distance = fm.distance().clone();
  out.threshold = o.threshold > 0.0 ? o.threshold : automaticThreshold(out.distance, o.max_distance);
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
      const double r = camera.radius({double(x), double(y)});
      if (r > r0 && r <= r1 + 1.0) keep[l] = 1;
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
