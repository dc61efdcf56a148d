// SPDX-License-Identifier: GPL-3.0-or-later
//
// The priority queue of both fast-marching solvers: a 4-ary min-heap of
// vertices keyed by distance, with decrease-key. Half the depth of a binary
// heap; keys live beside their vertex so that sifting reads one array.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

namespace catageo::detail {

template <typename Key>
class VertexHeap {
 public:
  /// Empties the heap for vertices 0 .. n-1 (positions are kept allocated).
  void reset(size_t n) {
    heap_.clear();
    pos_.assign(n, -1);
  }
  /// Empties the heap, clearing only the positions still in it: O(size()).
  void clear() {
    for (const Entry& e : heap_) pos_[e.vertex] = -1;
    heap_.clear();
  }
  bool empty() const { return heap_.empty(); }
  size_t size() const { return heap_.size(); }
  Key topKey() const { return heap_[0].key; }
  /// The vertices still queued, in no order.
  template <typename F>
  void forEach(F&& f) const {
    for (const Entry& e : heap_) f(e.vertex);
  }
  /// Inserts v, or lowers its key.
  void push(int32_t v, Key key) {
    int32_t i = pos_[v];
    if (i < 0) {
      i = static_cast<int32_t>(heap_.size());
      heap_.push_back({key, v});
    }
    up(i, {key, v});
  }
  int32_t pop() {
    const int32_t top = heap_[0].vertex;
    pos_[top] = -1;
    const Entry last = heap_.back();
    heap_.pop_back();
    if (!heap_.empty()) down(last);
    return top;
  }
  size_t capacityBytes() const {
    return heap_.capacity() * sizeof(Entry) + pos_.capacity() * sizeof(int32_t);
  }

 private:
  struct Entry {
    Key key;
    int32_t vertex;
  };
  void up(int32_t i, Entry e) {
    while (i > 0) {
      const int32_t parent = (i - 1) >> 2;
      if (heap_[parent].key <= e.key) break;
      heap_[i] = heap_[parent];
      pos_[heap_[i].vertex] = i;
      i = parent;
    }
    heap_[i] = e;
    pos_[e.vertex] = i;
  }
  // Sifts e down from the root.
  void down(Entry e) {
    const int32_t n = static_cast<int32_t>(heap_.size());
    int32_t i = 0;
    for (;;) {
      const int32_t first = 4 * i + 1;
      if (first >= n) break;
      int32_t c = first;
      if (first + 3 < n) {
        // Four children: a tournament of selects, not a chain of branches
        // (which child is least is a coin toss the branch predictor loses,
        // and popping was a third of a lattice solve). Ties go left, so the
        // child is the first least one, as in the loop below.
        const Entry* h = &heap_[first];
        const int32_t a = h[1].key < h[0].key;        // 0 or 1
        const int32_t b = 2 + (h[3].key < h[2].key);  // 2 or 3
        const int32_t right = h[b].key < h[a].key;
        c = first + a + (b - a) * right;  // arithmetic: the compiler left a ?: as a branch
      } else {
        for (int32_t j = first + 1; j < n; ++j)
          if (heap_[j].key < heap_[c].key) c = j;
      }
      if (heap_[c].key >= e.key) break;
      heap_[i] = heap_[c];
      pos_[heap_[i].vertex] = i;
      i = c;
    }
    heap_[i] = e;
    pos_[e.vertex] = i;
  }
  std::vector<Entry> heap_;
  std::vector<int32_t> pos_;
};

}  // namespace catageo::detail
