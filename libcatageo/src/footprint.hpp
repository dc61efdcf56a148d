// SPDX-License-Identifier: GPL-3.0-or-later
//
// The free space joined with the robot's footprint, as planning and
// occupancy grids see it.
#pragma once

#include <opencv2/core.hpp>

namespace catageo::detail {

/// free ∪ footprint (CV_8U masks of one size, non-zero = in), with the gaps
/// of up to 6 px between them closed: free space extracted from an image
/// starts a few pixels outside the footprint (its seed ring, its safety
/// margin), and that thin ring would otherwise be an outline around the
/// robot, so clearances near it would be measured to the robot itself and
/// rays from the robot would meet an obstacle at once. Nowhere else is the
/// free space changed.
cv::Mat joinFootprint(const cv::Mat& free, const cv::Mat& footprint);

}  // namespace catageo::detail
