// SPDX-License-Identifier: GPL-3.0-or-later
//
// The mirror's rim and blind spot found in an image: edge points vote for
// the centre along their gradients (the mirror's circles are concentric),
// the rim is the circle about it with the mirror's image inside, refined by
// least squares with Eigen, and the blind spot the strongest circular edge
// about its centre.
#include <catageo/calibration.hpp>
#include <catageo/error.hpp>

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace catageo {
namespace {

struct EdgePoint {
  cv::Point2d p;
  cv::Vec2d n;  // unit gradient direction
};

struct Circle {
  cv::Point2d c;
  double r = 0.0;
};

// Points within `tol` px of the circle whose gradient is radial.
std::vector<int> inliers(const std::vector<EdgePoint>& pts, const Circle& k, double tol) {
  std::vector<int> in;
  for (int i = 0; i < static_cast<int>(pts.size()); ++i) {
    const cv::Point2d d = pts[i].p - k.c;
    const double r = std::hypot(d.x, d.y);
    if (std::abs(r - k.r) > tol || r < 1e-9) continue;
    if (std::abs((d.x * pts[i].n[0] + d.y * pts[i].n[1]) / r) < 0.8) continue;
    in.push_back(i);
  }
  return in;
}

// Least-squares circle (Kasa's algebraic fit, then Gauss-Newton on the
// geometric distances).
Circle refine(const std::vector<EdgePoint>& pts, const std::vector<int>& idx, Circle k) {
  if (idx.size() < 3) return k;
  Eigen::MatrixXd A(idx.size(), 3);
  Eigen::VectorXd b(idx.size());
  for (size_t i = 0; i < idx.size(); ++i) {
    const cv::Point2d& p = pts[idx[i]].p;
    A(i, 0) = p.x;
    A(i, 1) = p.y;
    A(i, 2) = 1.0;
    b(i) = p.x * p.x + p.y * p.y;
  }
  const Eigen::Vector3d s = A.colPivHouseholderQr().solve(b);
  k.c = {0.5 * s(0), 0.5 * s(1)};
  k.r = std::sqrt(std::max(0.0, s(2) + k.c.x * k.c.x + k.c.y * k.c.y));
  for (int it = 0; it < 10; ++it) {
    Eigen::MatrixXd J(idx.size(), 3);
    Eigen::VectorXd res(idx.size());
    for (size_t i = 0; i < idx.size(); ++i) {
      const cv::Point2d d = pts[idx[i]].p - k.c;
      const double r = std::max(1e-9, std::hypot(d.x, d.y));
      J(i, 0) = -d.x / r;
      J(i, 1) = -d.y / r;
      J(i, 2) = -1.0;
      res(i) = r - k.r;
    }
    const Eigen::Vector3d step = (J.transpose() * J).ldlt().solve(-J.transpose() * res);
    k.c += cv::Point2d(step(0), step(1));
    k.r += step(2);
    if (step.norm() < 1e-6) break;
  }
  return k;
}

// The share of the circle's length inside the image.
double visibleShare(const Circle& k, cv::Size size) {
  int inside = 0;
  constexpr int n = 720;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * CV_PI * i / n;
    const double x = k.c.x + k.r * std::cos(a), y = k.c.y + k.r * std::sin(a);
    inside += x >= 0 && y >= 0 && x <= size.width - 1 && y <= size.height - 1;
  }
  return static_cast<double>(inside) / n;
}

}  // namespace

MirrorFit fitMirror(cv::InputArray imageIn) {
  const cv::Mat image = imageIn.getMat();
  if (image.empty()) throw DataError("image", "", "the image is empty");
  cv::Mat grey;
  if (image.channels() == 3 || image.channels() == 4)
    cv::cvtColor(image, grey, image.channels() == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
  else
    grey = image;
  cv::Mat g8;
  if (grey.depth() == CV_8U)
    g8 = grey;
  else
    cv::normalize(grey, g8, 0, 255, cv::NORM_MINMAX, CV_8U);
  cv::GaussianBlur(g8, g8, cv::Size(0, 0), 1.5);
  cv::Mat gx, gy;
  cv::Sobel(g8, gx, CV_32F, 1, 0);
  cv::Sobel(g8, gy, CV_32F, 0, 1);
  cv::Mat edges;
  cv::Canny(g8, edges, 40, 100);
  std::vector<EdgePoint> pts;
  for (int y = 0; y < edges.rows; ++y)
    for (int x = 0; x < edges.cols; ++x) {
      if (!edges.at<uint8_t>(y, x)) continue;
      const double ux = gx.at<float>(y, x), uy = gy.at<float>(y, x), m = std::hypot(ux, uy);
      if (m > 0.0) pts.push_back({cv::Point2d(x, y), cv::Vec2d(ux / m, uy / m)});
    }
  if (pts.size() < 50) throw DataError("image", "", "too few edges to find the mirror's rim");

  // The centre: every edge point votes along its gradient line, at the
  // distances a rim could have; the mirror's circles (rim, blind spot,
  // horizon, housing) are concentric and all vote for it.
  const cv::Size size = image.size();
  const double rmin = 0.25 * std::min(size.width, size.height), rmax = 0.75 * std::max(size.width, size.height);
  cv::Mat votes = cv::Mat::zeros(size, CV_32F);
  for (const EdgePoint& e : pts)
    for (int sign = -1; sign <= 1; sign += 2)
      for (double r = rmin; r <= rmax; r += 1.0) {
        const int x = static_cast<int>(std::lround(e.p.x + sign * r * e.n[0]));
        const int y = static_cast<int>(std::lround(e.p.y + sign * r * e.n[1]));
        if (x < 0 || y < 0 || x >= size.width || y >= size.height) break;
        votes.at<float>(y, x) += 1.0f;
      }
  cv::GaussianBlur(votes, votes, cv::Size(0, 0), 1.5);
  // The few strongest vote peaks (straight walls can outvote the mirror's
  // circles): each gives its circles, and the best circle of all wins.
  std::vector<cv::Point2d> centres;
  for (int k = 0; k < 5; ++k) {
    cv::Point peak;
    double v = 0.0;
    cv::minMaxLoc(votes, nullptr, &v, nullptr, &peak);
    if (!(v > 0.0)) break;
    centres.emplace_back(peak.x, peak.y);
    cv::circle(votes, peak, 20, cv::Scalar(0), -1);
  }
  // The spread of the grey levels on a band of radii about k's centre.
  auto bandSpread = [&](const Circle& k, double from, double to) {
    double sum = 0.0, sum2 = 0.0;
    int n = 0;
    for (double r = from; r <= to; r += 1.0) {
      const int m = std::max(64, static_cast<int>(2.0 * CV_PI * r));
      for (int i = 0; i < m; ++i) {
        const double a = 2.0 * CV_PI * i / m;
        const int x = static_cast<int>(std::lround(k.c.x + r * std::cos(a)));
        const int y = static_cast<int>(std::lround(k.c.y + r * std::sin(a)));
        if (x < 0 || y < 0 || x >= size.width || y >= size.height) continue;
        const double v = g8.at<uint8_t>(y, x);
        sum += v;
        sum2 += v * v;
        ++n;
      }
    }
    if (n == 0) return 0.0;
    const double mean = sum / n;
    return std::sqrt(std::max(0.0, sum2 / n - mean * mean));
  };
  // The mirror's edge: a circle with edges on most of its visible length
  // and the mirror's image just inside it rather than just outside (a
  // housing or lens barrel around the mirror draws circles with a plain
  // band inside, the horizon one with the sky's reflection outside).
  Circle rim{};
  double best_score = 0.0;
  for (const cv::Point2d& centre : centres) {
    // The radii: edge points whose gradient is radial about the centre.
    std::vector<double> hist(static_cast<size_t>(rmax) + 2, 0.0);
    for (const EdgePoint& e : pts) {
      const cv::Point2d d = e.p - centre;
      const double r = std::hypot(d.x, d.y);
      if (r < rmin || r > rmax) continue;
      if (std::abs((d.x * e.n[0] + d.y * e.n[1]) / r) < 0.8) continue;
      hist[static_cast<size_t>(std::lround(r))] += 1.0;
    }
    for (size_t r = static_cast<size_t>(rmin) + 1; r + 1 < hist.size(); ++r) {
      if (!(hist[r] > 0.0 && hist[r] >= hist[r - 1] && hist[r] >= hist[r + 1])) continue;
      Circle k{centre, static_cast<double>(r)};
      if (visibleShare(k, size) < 0.3) continue;
      const Circle refined = refine(pts, inliers(pts, k, 2.0), k);
      if (std::abs(refined.r - k.r) < 5.0 && std::hypot(refined.c.x - k.c.x, refined.c.y - k.c.y) < 5.0) k = refined;
      const double support =
          std::min(1.0, static_cast<double>(inliers(pts, k, 1.5).size()) / (visibleShare(k, size) * 2.0 * CV_PI * k.r));
      if (support < 0.3) continue;
      const double ratio = (bandSpread(k, k.r - 8.0, k.r - 2.0) + 1.0) / (bandSpread(k, k.r + 2.0, k.r + 8.0) + 1.0);
      const double score = support * std::min(ratio, 3.0);
      if (score > best_score) {
        best_score = score;
        rim = k;
      }
    }
  }
  if (!(rim.r > 0.0)) throw DataError("image", "", "no circle of edges large enough to be the mirror's rim");
  {
    const Circle refined = refine(pts, inliers(pts, rim, 1.0), rim);
    if (std::abs(refined.r - rim.r) < 2.0 && std::hypot(refined.c.x - rim.c.x, refined.c.y - rim.c.y) < 2.0) rim = refined;
  }

  MirrorFit fit;
  fit.centre = rim.c;
  fit.rim_radius = rim.r;
  fit.rim_support = std::min(1.0, static_cast<double>(inliers(pts, rim, 1.0).size()) /
                                      (visibleShare(rim, size) * 2.0 * CV_PI * rim.r));

  // The blind spot: the radius where the radial gradient about the centre
  // is strongest on average (a circle all round), within 45 % of the rim.
  const int rb_max = static_cast<int>(0.45 * rim.r);
  std::vector<double> profile(rb_max + 1, 0.0);
  for (int r = 3; r <= rb_max; ++r) {
    const int n = std::max(32, static_cast<int>(2.0 * CV_PI * r));
    double sum = 0.0;
    int count = 0;
    for (int i = 0; i < n; ++i) {
      const double a = 2.0 * CV_PI * i / n, ca = std::cos(a), sa = std::sin(a);
      const int x = static_cast<int>(std::lround(rim.c.x + r * ca)), y = static_cast<int>(std::lround(rim.c.y + r * sa));
      if (x < 0 || y < 0 || x >= size.width || y >= size.height) continue;
      sum += std::abs(gx.at<float>(y, x) * ca + gy.at<float>(y, x) * sa);
      ++count;
    }
    profile[r] = count ? sum / count : 0.0;
  }
  std::vector<double> sorted(profile.begin() + 3, profile.end());
  if (!sorted.empty()) {
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double median = std::max(1e-9, sorted[sorted.size() / 2]);
    const int peak = static_cast<int>(std::max_element(profile.begin() + 3, profile.end()) - profile.begin());
    fit.blind_contrast = profile[peak] / median;
    if (fit.blind_contrast >= 2.0) fit.blind_radius = peak;
  }
  return fit;
}

}  // namespace catageo
