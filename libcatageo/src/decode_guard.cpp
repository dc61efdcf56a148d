// SPDX-License-Identifier: GPL-3.0-or-later
#include "decode_guard.hpp"

#include <opencv2/core.hpp>

#include <mutex>

namespace catageo::detail {
namespace {

// This thread's guard: 0 = none.
thread_local long long t_limit = 0;
thread_local bool t_refused = false;
thread_local int t_rows = 0, t_cols = 0;

class GuardedAllocator : public cv::MatAllocator {
 public:
  explicit GuardedAllocator(cv::MatAllocator* next) : next_(next) {}

  cv::UMatData* allocate(int dims, const int* sizes, int type, void* data, size_t* step, cv::AccessFlag flags,
                         cv::UMatUsageFlags usage) const override {
    if (t_limit > 0 && !data) {
      double pixels = 1.0;
      for (int i = 0; i < dims; ++i) pixels *= sizes[i];
      if (pixels > static_cast<double>(t_limit)) {
        t_refused = true;
        t_rows = dims > 0 ? sizes[0] : 0;
        t_cols = dims > 1 ? sizes[1] : 1;
        throw AllocationOverLimit{t_rows, t_cols};
      }
    }
    return next_->allocate(dims, sizes, type, data, step, flags, usage);
  }
  bool allocate(cv::UMatData* u, cv::AccessFlag flags, cv::UMatUsageFlags usage) const override {
    return next_->allocate(u, flags, usage);
  }
  void deallocate(cv::UMatData* u) const override { next_->deallocate(u); }

 private:
  cv::MatAllocator* next_;
};

void install() {
  static std::once_flag once;
  std::call_once(once, [] {
    // Mat::create rethrows only what the default allocator throws (a
    // custom one's refusal falls back to the default): hence the default.
    static GuardedAllocator guarded(cv::Mat::getDefaultAllocator());
    cv::Mat::setDefaultAllocator(&guarded);
  });
}

}  // namespace

DecodeGuard::DecodeGuard(long long pixels) {
  install();
  t_limit = pixels;
  t_refused = false;
}

DecodeGuard::~DecodeGuard() { t_limit = 0; }

bool DecodeGuard::refused(int& rows, int& cols) const {
  rows = t_rows;
  cols = t_cols;
  return t_refused;
}

}  // namespace catageo::detail
