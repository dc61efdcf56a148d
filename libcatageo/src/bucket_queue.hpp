// SPDX-License-Identifier: GPL-3.0-or-later
//
// An untidy priority queue (Yatziv, Bartesaghi and Sapiro, "O(N)
// implementation of the fast marching algorithm", 2006): keys fall into
// buckets of one width, taken in bucket order and first in, first out
// within a bucket, so that an entry is pushed and popped in O(1). A key is
// lowered by pushing it again; the caller skips the entries it has
// outdated. Keys above the last bucket share one overflow bucket. Internal.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

namespace catageo::detail {

template <typename Key>
class BucketQueue {
 public:
  struct Entry {
    Key key;
    int32_t vertex;
  };
  /// Empties the queue for keys in [0, max_key] in buckets `width` wide
  /// (the buckets' memory is kept).
  void reset(Key width, Key max_key) {
    inv_width_ = Key(1) / width;
    const size_t n = static_cast<size_t>(max_key * inv_width_) + 2;  // + the overflow
    for (auto& b : buckets_) b.clear();
    if (buckets_.size() < n) buckets_.resize(n);
    last_ = n - 1;
    current_ = head_ = 0;
    size_ = 0;
  }
  bool empty() const { return size_ == 0; }
  /// Appends v with `key` to its bucket (the current one when lower).
  void push(int32_t v, Key key) {
    const Key b = key * inv_width_;
    size_t i = b < Key(last_) ? static_cast<size_t>(b) : last_;
    i = std::max(i, current_);
    buckets_[i].push_back({key, v});
    ++size_;
  }
  /// The next entry, in bucket order; the queue must not be empty.
  Entry pop() {
    while (head_ == buckets_[current_].size()) {
      buckets_[current_].clear();
      ++current_;
      head_ = 0;
    }
    --size_;
    return buckets_[current_][head_++];
  }
  /// Calls f(vertex) for every entry still queued, outdated ones included.
  template <typename F>
  void forEach(F&& f) const {
    if (size_ == 0) return;
    for (size_t j = head_; j < buckets_[current_].size(); ++j) f(buckets_[current_][j].vertex);
    for (size_t i = current_ + 1; i <= last_; ++i)
      for (const Entry& e : buckets_[i]) f(e.vertex);
  }
  size_t capacityBytes() const {
    size_t n = buckets_.capacity() * sizeof(buckets_[0]);
    for (const auto& b : buckets_) n += b.capacity() * sizeof(Entry);
    return n;
  }

 private:
  std::vector<std::vector<Entry>> buckets_;
  Key inv_width_ = 1;
  size_t last_ = 0, current_ = 0, head_ = 0, size_ = 0;
};

}  // namespace catageo::detail
