// SPDX-License-Identifier: GPL-3.0-or-later
#include "footprint.hpp"

#include <opencv2/imgproc.hpp>

namespace catageo::detail {

cv::Mat joinFootprint(const cv::Mat& free, const cv::Mat& footprint) {
  cv::Mat region = free | footprint;
  const cv::Rect box = cv::boundingRect(footprint);
  if (box.empty()) return region;
  // Closing with a disc of radius 3 fills gaps up to 6 px wide; only within
  // 6 px of the footprint is the closed region kept. So both are made on
  // the footprint's box grown by 6 px (where the kept pixels lie) and 6 px
  // more (all that a closing there reads): the same pixels as on the whole
  // image, at the cost of the robot's neighbourhood.
  const cv::Rect all(cv::Point(0, 0), free.size());
  const cv::Rect around = cv::Rect(box.x - 12, box.y - 12, box.width + 24, box.height + 24) & all;
  const cv::Mat disc = cv::getStructuringElement(cv::MORPH_ELLIPSE, {7, 7});
  // BORDER_ISOLATED: the box's edges count as the image's, as on the
  // whole image (a closing reads nothing past 6 px, so nothing used moves).
  const int border = cv::BORDER_CONSTANT | cv::BORDER_ISOLATED;
  cv::Mat closed, near;
  cv::morphologyEx(region(around), closed, cv::MORPH_CLOSE, disc, {-1, -1}, 1, border, 0);
  cv::dilate(footprint(around), near, disc, {-1, -1}, 2, border, 0);
  cv::Mat roi = region(around);
  roi |= closed & near;
  return region;
}

}  // namespace catageo::detail
