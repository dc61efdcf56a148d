// SPDX-License-Identifier: GPL-3.0-or-later
//
// The second line behind the header checks of io.cpp: the size a decoder
// finds itself, refused before it allocates. OpenCV's own limit
// (OPENCV_IO_MAX_IMAGE_PIXELS) is read once, when libopencv_imgcodecs is
// loaded, too early to follow CATAGEO_MAX_PIXELS; so the decoded image's
// buffer is checked where it is allocated: cv::Mat's default allocator is
// replaced, once, by one that passes everything to the allocator it
// replaced, except on a thread inside a DecodeGuard, where an array of
// more pixels than the guard's limit is refused. Internal to the library.
#pragma once

namespace catageo::detail {

/// What a refused allocation throws (through OpenCV's decoder).
struct AllocationOverLimit {
  int rows, cols;
};

class DecodeGuard {
 public:
  /// While it lives, cv::Mat allocations of more than `pixels` rows x cols
  /// on this thread throw AllocationOverLimit.
  explicit DecodeGuard(long long pixels);
  ~DecodeGuard();
  DecodeGuard(const DecodeGuard&) = delete;
  DecodeGuard& operator=(const DecodeGuard&) = delete;

  /// Whether an allocation was refused, even if the decoder caught the
  /// exception (some allocate inside their own try blocks); its size.
  bool refused(int& rows, int& cols) const;
};

}  // namespace catageo::detail
