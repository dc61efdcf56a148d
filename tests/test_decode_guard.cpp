// SPDX-License-Identifier: GPL-3.0-or-later
//
// The allocation guard behind decodeImage's header checks (compiled in from
// the library's source, as it is internal): OpenCV's own decoder, given an
// image larger than the guard allows, is refused its buffer; other threads
// and small arrays are not affected.
#include "decode_guard.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <thread>
#include <vector>

using catageo::detail::AllocationOverLimit;
using catageo::detail::DecodeGuard;

namespace {

std::vector<uchar> png(int rows, int cols) {
  std::vector<uchar> bytes;
  EXPECT_TRUE(cv::imencode(".png", cv::Mat(rows, cols, CV_8UC3, cv::Scalar(1, 2, 3)), bytes));
  return bytes;
}

}  // namespace

TEST(DecodeGuard, TheDecodersBufferBeyondTheLimitIsRefused) {
  const std::vector<uchar> bytes = png(20, 30);
  {
    const DecodeGuard guard(599);
    bool thrown = false;
    try {
      (void)cv::imdecode(bytes, cv::IMREAD_COLOR);
    } catch (const AllocationOverLimit& e) {
      thrown = true;
      EXPECT_EQ(e.rows, 20);
      EXPECT_EQ(e.cols, 30);
    }
    int rows = 0, cols = 0;
    EXPECT_TRUE(thrown);
    EXPECT_TRUE(guard.refused(rows, cols));
    EXPECT_EQ(rows * cols, 600);
    // Small arrays are allowed under the guard.
    EXPECT_EQ(cv::Mat(10, 10, CV_8U).total(), 100u);
  }
  {
    const DecodeGuard guard(600);  // exactly enough
    EXPECT_EQ(cv::imdecode(bytes, cv::IMREAD_COLOR).size(), cv::Size(30, 20));
    int rows = 0, cols = 0;
    EXPECT_FALSE(guard.refused(rows, cols));
  }
  EXPECT_EQ(cv::imdecode(bytes, cv::IMREAD_COLOR).size(), cv::Size(30, 20)) << "no guard, no limit";
}

TEST(DecodeGuard, OtherThreadsAreNotLimited) {
  const DecodeGuard guard(10);
  cv::Mat other;
  std::thread t([&] { other = cv::imdecode(png(20, 30), cv::IMREAD_COLOR); });
  t.join();
  EXPECT_EQ(other.size(), cv::Size(30, 20));
  EXPECT_THROW(cv::Mat(20, 30, CV_8U), AllocationOverLimit);
}
