// SPDX-License-Identifier: GPL-3.0-or-later
//
// Kimmel–Sethian fast marching on the pixel lattice (docs/algorithm.md
// section 5, docs/eikonal.md). The lattice is padded by one pixel of
// "outside" on every side, so the eight neighbours of any inside pixel are
// index offsets with no bounds check.
#include <catageo/eikonal.hpp>

#include "grid_access.hpp"
#include "arrays.hpp"
#include "bucket_queue.hpp"
#include "vertex_heap.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <type_traits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace catageo {
namespace detail {

namespace {

constexpr float kNaNf = std::numeric_limits<float>::quiet_NaN();
constexpr double kInfD = std::numeric_limits<double>::infinity();

// The eight lattice directions in angular order: triangle k of a pixel x
// is (x; x + dir k, x + dir k+1), each a 45-degree angle at x.
constexpr int kDx[8] = {1, 1, 0, -1, -1, -1, 0, 1};
constexpr int kDy[8] = {0, 1, 1, 1, 0, -1, -1, -1};

enum : uint8_t { kFar = 0, kTrial = 1, kAccepted = 2, kOutside = 3 };

// Quadratic forms of the stencil as coefficients of (g11, g12, g22):
// kEdge[j] gives |n_j|^2, and for triangle k with e = n_k, w = n_k+1 - n_k,
// kTriA[k] gives w.G w and kTriB[k] e.G w (e.G e is kEdge[k]; |e x w| = 1).
struct Form {
  float c11, c12, c22;
  float of(const float* g) const { return c11 * g[0] + c12 * g[1] + c22 * g[2]; }
};
constexpr Form edgeForm(int j) {
  return {float(kDx[j] * kDx[j]), float(2 * kDx[j] * kDy[j]), float(kDy[j] * kDy[j])};
}
constexpr Form triA(int k) {
  const int wx = kDx[(k + 1) & 7] - kDx[k], wy = kDy[(k + 1) & 7] - kDy[k];
  return {float(wx * wx), float(2 * wx * wy), float(wy * wy)};
}
constexpr Form triB(int k) {
  const int ex = kDx[k], ey = kDy[k], wx = kDx[(k + 1) & 7] - ex, wy = kDy[(k + 1) & 7] - ey;
  return {float(ex * wx), float(ex * wy + ey * wx), float(ey * wy)};
}
constexpr Form kEdge[8] = {edgeForm(0), edgeForm(1), edgeForm(2), edgeForm(3),
                           edgeForm(4), edgeForm(5), edgeForm(6), edgeForm(7)};
constexpr Form kTriA[8] = {triA(0), triA(1), triA(2), triA(3), triA(4), triA(5), triA(6), triA(7)};
constexpr Form kTriB[8] = {triB(0), triB(1), triB(2), triB(3), triB(4), triB(5), triB(6), triB(7)};

#if defined(__SSE2__)
// The forms of the updates of a pixel's eight neighbours through it, one
// lane per neighbour k: neighbour k sees the pixel in direction j = k + 4,
// in its triangles j (the pixel first) and j - 1 (the pixel second).
struct LaneForms {
  alignas(16) float c[3][8];
};
constexpr LaneForms laneForms(const Form* forms, int shift) {
  LaneForms f{};
  for (int k = 0; k < 8; ++k) {
    const Form& g = forms[(k + shift) & 7];
    f.c[0][k] = g.c11;
    f.c[1][k] = g.c12;
    f.c[2][k] = g.c22;
  }
  return f;
}
constexpr LaneForms kLaneEdge = laneForms(kEdge, 4), kLaneA1 = laneForms(kTriA, 4), kLaneB1 = laneForms(kTriB, 4),
                    kLaneEdge2 = laneForms(kEdge, 3), kLaneA2 = laneForms(kTriA, 3), kLaneB2 = laneForms(kTriB, 3);

struct Lanes {
  __m128 c0, c1, c2;  // (g11, g12, g22), four pixels
};
inline __m128 formOf(const LaneForms& f, int h, const Lanes& m) {
  return _mm_add_ps(_mm_add_ps(_mm_mul_ps(_mm_load_ps(f.c[0] + 4 * h), m.c0), _mm_mul_ps(_mm_load_ps(f.c[1] + 4 * h), m.c1)),
                    _mm_mul_ps(_mm_load_ps(f.c[2] + 4 * h), m.c2));
}
inline __m128 select(__m128 mask, __m128 a, __m128 b) { return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, b)); }

// Four lanes of stencilTriangle: the triangle (x; a, b) with the mean metric
// m and a's and b's distances, +inf where it gives no update or `use` is
// clear; the same operations in the same order, so the same floats.
inline __m128 laneTriangle(const LaneForms& fa, const LaneForms& fb, const LaneForms& fc, int h, const Lanes& m,
                           __m128 D1, __m128 D2, __m128 use) {
  const __m128 inf = _mm_set1_ps(INFINITY), zero = _mm_setzero_ps();
  const __m128 A = formOf(fa, h, m), B = formOf(fb, h, m), C = formOf(fc, h, m);
  const __m128 acute = _mm_cmpnlt_ps(_mm_add_ps(C, B), zero);  // !(C + B < 0), true on NaN as the scalar test
  const __m128 K = _mm_sub_ps(_mm_mul_ps(m.c0, m.c2), _mm_mul_ps(m.c1, m.c1));
  const __m128 delta = _mm_sub_ps(D2, D1);
  const __m128 denom = _mm_sub_ps(A, _mm_mul_ps(delta, delta));
  const __m128 sq = _mm_sqrt_ps(_mm_div_ps(K, denom));
  const __m128 minus_b = _mm_xor_ps(B, _mm_set1_ps(-0.0f));
  const __m128 l = _mm_div_ps(_mm_sub_ps(minus_b, _mm_mul_ps(delta, sq)), A);
  const __m128 inside = _mm_and_ps(_mm_cmpgt_ps(l, zero), _mm_cmplt_ps(l, _mm_set1_ps(1.0f)));
  const __m128 ok = _mm_and_ps(_mm_and_ps(use, acute), _mm_and_ps(_mm_cmpgt_ps(denom, zero), inside));
  return select(ok, _mm_add_ps(_mm_add_ps(D1, _mm_mul_ps(l, delta)), sq), inf);
}

// Which of a lane's two triangle vertices are accepted, four lanes to a
// nibble, from the accepted bits of v's axis neighbours (ring 0, 2, 4, 6 as
// bits 0-3): the triangles' other vertex is ring k - 2 or k - 1 ("after" v,
// triangle j) and ring k + 2 or k + 1 ("before" v, triangle j - 1).
constexpr int kAfterAxis[8] = {3, 0, 0, 1, 1, 2, 2, 3}, kBeforeAxis[8] = {1, 1, 2, 2, 3, 3, 0, 0};
struct AxisBits {
  uint8_t after[16], before[16];  // 8 lane bits per axis nibble
};
constexpr AxisBits axisBits() {
  AxisBits t{};
  for (int a = 0; a < 16; ++a)
    for (int k = 0; k < 8; ++k) {
      t.after[a] |= static_cast<uint8_t>(((a >> kAfterAxis[k]) & 1) << k);
      t.before[a] |= static_cast<uint8_t>(((a >> kBeforeAxis[k]) & 1) << k);
    }
  return t;
}
constexpr AxisBits kAxisBits = axisBits();
struct LaneMasks {
  alignas(16) uint32_t m[16][4];
};
constexpr LaneMasks laneMasks() {
  LaneMasks t{};
  for (int b = 0; b < 16; ++b)
    for (int l = 0; l < 4; ++l) t.m[b][l] = (b >> l) & 1 ? 0xffffffffu : 0u;
  return t;
}
constexpr LaneMasks kLaneMasks = laneMasks();
inline __m128 laneMask(unsigned nibble) { return _mm_load_ps(reinterpret_cast<const float*>(kLaneMasks.m[nibble])); }

// (g11, g12, g22) of four pixels, each read as four floats (the metric's
// array ends with a spare float) and transposed.
inline Lanes gather(const float* G, int a, int b, int c, int d) {
  const __m128 p0 = _mm_loadu_ps(G + 3 * a), p1 = _mm_loadu_ps(G + 3 * b), p2 = _mm_loadu_ps(G + 3 * c),
               p3 = _mm_loadu_ps(G + 3 * d);
  const __m128 t0 = _mm_unpacklo_ps(p0, p1), t1 = _mm_unpacklo_ps(p2, p3), t2 = _mm_unpackhi_ps(p0, p1),
               t3 = _mm_unpackhi_ps(p2, p3);
  return {_mm_movelh_ps(t0, t1), _mm_movehl_ps(t1, t0), _mm_movelh_ps(t2, t3)};
}

// The candidates of v's neighbours (ring k = v + off[k]) from accepted v at
// distance Dv, for the lanes in `todo` (bit k): the edge and the two stencil
// triangles through v, four neighbours to a register, with no branch on
// which pixels are accepted (`accepted`, `far`: bit k, ring k). They are the
// scalar update's floats where neither triangle is obtuse at the neighbour
// (the caller takes the scalar path elsewhere). Returns the lanes whose
// candidate improves the neighbour as improve() would: finite, within the
// ceiling CE (if any), and far or below its tentative distance.
unsigned ringCandidates(const float* G, const float* D, const float* CE, int v, const int* off, float Dv, unsigned todo,
                        unsigned accepted, unsigned far, float* best) {
  const float* gv = &G[3 * v];
  const Lanes gvs{_mm_set1_ps(gv[0]), _mm_set1_ps(gv[1]), _mm_set1_ps(gv[2])};
  const __m128 dv = _mm_set1_ps(Dv), inf = _mm_set1_ps(INFINITY), half = _mm_set1_ps(0.5f),
               third = _mm_set1_ps(1.0f / 3.0f);
  const unsigned axis = (accepted & 1u) | ((accepted >> 1) & 2u) | ((accepted >> 2) & 4u) | ((accepted >> 3) & 8u);
  const unsigned after = kAxisBits.after[axis] & todo, before = kAxisBits.before[axis] & todo;
  Lanes g[2];
  __m128 d[2];
  for (int h = 0; h < 2; ++h) {
    const int a = v + off[4 * h], b = v + off[4 * h + 1], c = v + off[4 * h + 2], e = v + off[4 * h + 3];
    g[h] = gather(G, a, b, c, e);
    d[h] = _mm_set_ps(D[e], D[c], D[b], D[a]);
  }
  // The axis neighbours' metric and distances, where a triangle needs them.
  Lanes ax{};
  const __m128 axd = _mm_shuffle_ps(d[0], d[1], _MM_SHUFFLE(2, 0, 2, 0));
  if (after | before) ax = gather(G, v + off[0], v + off[2], v + off[4], v + off[6]);
  auto mean3 = [&](const Lanes& x, const Lanes& p, const Lanes& q) {  // ((x + p) + q) / 3, as the scalar sum
    return Lanes{_mm_mul_ps(_mm_add_ps(_mm_add_ps(x.c0, p.c0), q.c0), third),
                 _mm_mul_ps(_mm_add_ps(_mm_add_ps(x.c1, p.c1), q.c1), third),
                 _mm_mul_ps(_mm_add_ps(_mm_add_ps(x.c2, p.c2), q.c2), third)};
  };
  auto pick = [](const Lanes& l, auto shuffle) { return Lanes{shuffle(l.c0), shuffle(l.c1), shuffle(l.c2)}; };
  auto lanes = [&](int h, auto to_after, auto to_before) {
    const unsigned lane_after = (after >> (4 * h)) & 15u, lane_before = (before >> (4 * h)) & 15u;
    const Lanes& x = g[h];
    const Lanes em{_mm_mul_ps(half, _mm_add_ps(x.c0, gvs.c0)), _mm_mul_ps(half, _mm_add_ps(x.c1, gvs.c1)),
                   _mm_mul_ps(half, _mm_add_ps(x.c2, gvs.c2))};
    const __m128 len = _mm_sqrt_ps(formOf(kLaneEdge, h, em));
    __m128 b = select(_mm_cmplt_ps(len, inf), _mm_add_ps(dv, len), inf);
    // Triangle j: (x; v, after); triangle j - 1: (x; before, v). min(t, b)
    // is std::min(b, t).
    if (lane_after) {
      const __m128 t = laneTriangle(kLaneA1, kLaneB1, kLaneEdge, h, mean3(x, gvs, pick(ax, to_after)), dv,
                                    to_after(axd), laneMask(lane_after));
      b = _mm_min_ps(t, b);
    }
    if (lane_before) {
      const __m128 t = laneTriangle(kLaneA2, kLaneB2, kLaneEdge2, h, mean3(x, pick(ax, to_before), gvs),
                                    to_before(axd), dv, laneMask(lane_before));
      b = _mm_min_ps(t, b);
    }
    _mm_store_ps(best + 4 * h, b);
    __m128 better = _mm_and_ps(_mm_cmplt_ps(b, inf), _mm_or_ps(laneMask((far >> (4 * h)) & 15u), _mm_cmplt_ps(b, d[h])));
    if (CE) {
      const float* ce = CE + v;
      const int o = 4 * h;
      better = _mm_and_ps(better, _mm_cmple_ps(b, _mm_set_ps(ce[off[o + 3]], ce[off[o + 2]], ce[off[o + 1]], ce[off[o]])));
    }
    return static_cast<unsigned>(_mm_movemask_ps(better)) << (4 * h);
  };
  // The axis lanes each lane's triangles read (kAfterAxis, kBeforeAxis).
  unsigned better = 0;
  if (todo & 15u)
    better |= lanes(0, [](__m128 a) { return _mm_shuffle_ps(a, a, _MM_SHUFFLE(1, 0, 0, 3)); },
                    [](__m128 a) { return _mm_shuffle_ps(a, a, _MM_SHUFFLE(2, 2, 1, 1)); });
  if (todo >> 4)
    better |= lanes(1, [](__m128 a) { return _mm_shuffle_ps(a, a, _MM_SHUFFLE(3, 2, 2, 1)); },
                    [](__m128 a) { return _mm_shuffle_ps(a, a, _MM_SHUFFLE(0, 0, 3, 3)); });
  return better & todo;
}
#endif

struct Offset {
  int dx, dy;
};

inline double dotG(const float* g, int ax, int ay, int bx, int by) {
  return static_cast<double>(g[0]) * ax * bx + static_cast<double>(g[1]) * (ax * by + ay * bx) +
         static_cast<double>(g[2]) * ay * by;
}

// Whether triangle k of a pixel with metric g is obtuse at the pixel. The
// eight 45-degree angles come in opposite pairs (k, k + 4) of equal
// obtuseness: e_k . G e_{k+1} for k = 0..3 is g11 + g12, g12 + g22,
// g22 - g12, g11 - g12.
inline bool obtuseAt(const float* g, int k) {
  switch (k & 3) {
    case 0: return g[0] + g[1] < 0.0f;
    case 1: return g[1] + g[2] < 0.0f;
    case 2: return g[2] - g[1] < 0.0f;
    default: return g[0] - g[1] < 0.0f;
  }
}

// The lattice vectors of the split of angle (a, b) obtuse in G, a and b
// included, every consecutive pair acute (Stern–Brocot mediants, at most
// kMaxSplitDepth levels deep; deeper angles stay obtuse and are skipped).
constexpr int kMaxSplitDepth = 4;
struct SplitSequence {
  Offset v[(1 << kMaxSplitDepth) + 1];
  int n = 0;
  bool complete = true;
};

void splitInto(const float* g, Offset a, Offset b, int depth, SplitSequence& s) {
  // s already ends with a; appends the inside of (a, b), then b.
  if (dotG(g, a.dx, a.dy, b.dx, b.dy) >= 0.0 || depth == 0) {
    if (depth == 0 && dotG(g, a.dx, a.dy, b.dx, b.dy) < 0.0) s.complete = false;
    s.v[s.n++] = b;
    return;
  }
  const Offset m{a.dx + b.dx, a.dy + b.dy};
  splitInto(g, a, m, depth - 1, s);
  splitInto(g, m, b, depth - 1, s);
}

SplitSequence splitTriangle(const float* g, int k) {
  SplitSequence s;
  s.v[s.n++] = {kDx[k], kDy[k]};
  splitInto(g, {kDx[k], kDy[k]}, {kDx[(k + 1) & 7], kDy[(k + 1) & 7]}, kMaxSplitDepth, s);
  return s;
}

}  // namespace

struct GridMetricData {
  int width = 0, height = 0, stride = 0;  // padded rows hold width + 2 pixels
  std::vector<float> g;                   // (g11, g12, g22) per padded pixel, and a spare float
  std::vector<uint8_t> defined;           // per padded pixel
  std::vector<uint8_t> obtuse;            // bit k: triangle k obtuse at the pixel
  std::vector<uint8_t> has_far;           // some pixel depends on this one through a split
  std::vector<std::pair<int32_t, int32_t>> far;  // (split vertex, dependent pixel), sorted
  std::vector<int32_t> far_row;           // per padded row: its first entry in far (+ the end)
  std::optional<MetricField> field;       // for exact point-source lengths
  size_t defined_count = 0, obtuse_count = 0, unsplit_count = 0;

  int index(int x, int y) const { return (y + 1) * stride + (x + 1); }
  int column(int i) const { return i % stride - 1; }
  int row(int i) const { return i / stride - 1; }
  size_t padded() const { return static_cast<size_t>(stride) * (height + 2); }

  void allocate(cv::Size size) {
    if (size.width < 1 || size.height < 1) throw InvalidArgument("grid metric: the image is empty");
    const long long n = (static_cast<long long>(size.width) + 2) * (size.height + 2);
    if (n > std::numeric_limits<int32_t>::max())
      throw SizeLimitError("grid metric", "the pixel lattice would have " + std::to_string(n) +
                                              " vertices, over the 2^31 - 1 an index can hold",
                           std::numeric_limits<int32_t>::max());
    width = size.width;
    height = size.height;
    stride = width + 2;
    g.assign(3 * padded() + 1, kNaNf);  // a spare float: the ring update reads four per pixel
    defined.assign(padded(), 0);
  }

  // Obtuse triangles and the pixels their splits reach: derived from the
  // metric alone, once. A caller that found every triangle acute says so
  // (`acute`) and the pixels are not looked at again.
  void deriveStencils(bool acute = false) {
    // After an acute metric of the same size (a front's, every frame) an
    // acute one finds both arrays zero already.
    const bool zero = acute && obtuse_count == 0 && far.empty() && obtuse.size() == padded() && has_far.size() == padded();
    if (!zero) {
      obtuse.assign(padded(), 0);
      has_far.assign(padded(), 0);
    }
    far.clear();
    defined_count = obtuse_count = unsplit_count = 0;
    if (acute) defined_count = static_cast<size_t>(std::count(defined.begin(), defined.end(), uint8_t(1)));
    for (int y = 0; y < height && !acute; ++y)
      for (int x = 0; x < width; ++x) {
        const int i = index(x, y);
        if (!defined[i]) continue;
        ++defined_count;
        const float* gi = &g[3 * i];
        // Triangles k and k + 4 are the same angle turned by 180 degrees.
        uint8_t half = 0;
        for (int k = 0; k < 4; ++k) half |= obtuseAt(gi, k) ? uint8_t(1u << k) : uint8_t(0);
        if (!half) {  // all acute, the common case
          obtuse[i] = 0;
          continue;
        }
        uint8_t bits = 0;
        for (int k = 0; k < 8; ++k) {
          if (!(half & (1u << (k & 3)))) continue;
          bits |= uint8_t(1u << k);
          ++obtuse_count;
          const SplitSequence s = splitTriangle(gi, k);
          if (!s.complete) ++unsplit_count;
          for (int j = 1; j + 1 < s.n; ++j) {
            const int rx = x + s.v[j].dx, ry = y + s.v[j].dy;
            if (rx < 0 || ry < 0 || rx >= width || ry >= height) continue;
            const int r = index(rx, ry);
            if (!defined[r]) continue;
            far.emplace_back(r, i);
            has_far[r] = 1;
          }
        }
        obtuse[i] = bits;
      }
    std::sort(far.begin(), far.end());
    far.erase(std::unique(far.begin(), far.end()), far.end());
    // Row starts: an accepted pixel searches its row's entries only.
    far_row.assign(height + 3, 0);
    for (const auto& e : far) ++far_row[e.first / stride + 1];
    for (int r = 0; r < height + 2; ++r) far_row[r + 1] += far_row[r];
  }

  // G at p, bilinear between the pixel centres; false next to an undefined one.
  bool interpolate(const cv::Point2d& p, double G[3]) const {
    if (!(p.x >= 0.0 && p.y >= 0.0 && p.x <= width - 1.0 && p.y <= height - 1.0)) return false;
    const int x0 = std::min(static_cast<int>(p.x), width - 1), y0 = std::min(static_cast<int>(p.y), height - 1);
    const double ax = p.x - x0, ay = p.y - y0;
    const double w[4] = {(1 - ax) * (1 - ay), ax * (1 - ay), (1 - ax) * ay, ax * ay};
    const int idx[4] = {index(x0, y0), index(x0 + 1, y0), index(x0, y0 + 1), index(x0 + 1, y0 + 1)};
    G[0] = G[1] = G[2] = 0.0;
    for (int k = 0; k < 4; ++k) {
      if (w[k] == 0.0) continue;
      if (!defined[idx[k]]) return false;
      for (int c = 0; c < 3; ++c) G[c] += w[k] * g[3 * idx[k] + c];
    }
    return true;
  }

  // The metric length of the segment a-b: the field's when there is one,
  // else 3-point Gauss–Legendre on the bilinear samples; +inf outside.
  double segmentLength(const cv::Point2d& a, const cv::Point2d& b) const {
    if (field) return metricLength(*field, std::vector<cv::Point2d>{a, b});
    static const double nodes[3] = {0.5 - 0.5 * std::sqrt(0.6), 0.5, 0.5 + 0.5 * std::sqrt(0.6)};
    static const double weights[3] = {5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0};
    const int pieces = std::max(1, static_cast<int>(std::ceil(std::hypot(b.x - a.x, b.y - a.y))));
    const double dx = (b.x - a.x) / pieces, dy = (b.y - a.y) / pieces;
    double total = 0.0;
    for (int j = 0; j < pieces; ++j)
      for (int k = 0; k < 3; ++k) {
        double G[3];
        if (!interpolate(a + (b - a) * ((j + nodes[k]) / pieces), G)) return kInfD;
        total += weights[k] * std::sqrt(std::max(0.0, G[0] * dx * dx + 2.0 * G[1] * dx * dy + G[2] * dy * dy));
      }
    return total;
  }
};

struct GridFastMarchingData {
  GridMetric metric;
  const GridMetricData* m = nullptr;
  std::vector<float> dist;        // per padded pixel, NaN where not computed
  std::vector<uint8_t> state;     // per padded pixel
  std::vector<uint8_t> marchable; // kFar inside metric domain ∩ region, else kOutside
  std::vector<float> inv_w2;      // 1 / W^2 per padded pixel; empty = no speed
  std::vector<float> scaled;      // G / W^2, made at solve() when inv_w2 changed
  std::vector<float> ceiling;     // per padded pixel (+inf: none); empty = none
  bool scaled_dirty = true;
  cv::Mat region;                 // CV_8U or empty
  VertexHeap<float> heap;
  BucketQueue<float> buckets;  // the untidy queue (FastMarchingOptions::bucket_width)
  std::vector<std::pair<int32_t, float>> sources;
  std::vector<int32_t> zero_sources;  // solve()'s, kept for its capacity
  std::vector<uint8_t> is_vertex_source;  // per padded pixel, for backtracking
  std::vector<int32_t> vertex_sources;
  std::vector<cv::Point2d> source_points;
  size_t marchable_count = 0;
  bool solved = false;
  bool scalar_ring = false;  // GridFastMarchingAccess::setScalarRing

  void resetMarchable() {
    marchable.assign(m->padded(), kOutside);
    size_t count = 0;
    for (int y = 0; y < m->height; ++y) {  // a row at a time, without a branch per pixel
      const uint8_t* def = &m->defined[m->index(0, y)];
      uint8_t* out = &marchable[m->index(0, y)];
      if (region.empty()) {
        for (int x = 0; x < m->width; ++x) {
          out[x] = def[x] ? kFar : kOutside;
          count += def[x] != 0;
        }
      } else {
        const uint8_t* r = region.ptr<uint8_t>(y);
        for (int x = 0; x < m->width; ++x) {
          const bool in = def[x] && r[x];
          out[x] = in ? kFar : kOutside;
          count += in;
        }
      }
    }
    marchable_count = count;
  }
};

}  // namespace detail

using detail::GridFastMarchingData;
using detail::GridMetricData;
using detail::kInfD;
using detail::kNaNf;
using detail::isSpd;

// --- GridMetric ------------------------------------------------------------

GridMetric::GridMetric() = default;
GridMetric::GridMetric(std::shared_ptr<GridMetricData> d) : d_(std::move(d)) {}

namespace {

cv::Mat checkedDomain(cv::InputArray domainIn, cv::Size size, const char* what) {
  const cv::Mat domain = domainIn.getMat();
  if (!domain.empty() && (domain.type() != CV_8U || domain.size() != size))
    throw InvalidArgument(std::string(what) + ": the domain must be CV_8U and the size of the image");
  return domain;
}

}  // namespace

GridMetric::GridMetric(const MetricField& metric, cv::Size size, cv::InputArray domainIn) {
  const cv::Mat domain = checkedDomain(domainIn, size, "grid metric");
  auto d = std::make_shared<GridMetricData>();
  d->allocate(size);
  for (int y = 0; y < size.height; ++y) {
    const uint8_t* dom = domain.empty() ? nullptr : domain.ptr<uint8_t>(y);
    for (int x = 0; x < size.width; ++x) {
      if (dom && !dom[x]) continue;
      cv::Matx22d G;
      if (!metric.evaluate(cv::Point2d(x, y), G)) continue;
      const double g12 = 0.5 * (G(0, 1) + G(1, 0));
      if (!isSpd(G(0, 0), g12, G(1, 1))) continue;
      const int i = d->index(x, y);
      d->g[3 * i] = static_cast<float>(G(0, 0));
      d->g[3 * i + 1] = static_cast<float>(g12);
      d->g[3 * i + 2] = static_cast<float>(G(1, 1));
      d->defined[i] = 1;
    }
  }
  d->field = metric;
  d->deriveStencils();
  d_ = std::move(d);
}

namespace {

// Writes samples of type T (float or double) into d; true when some
// stencil triangle is obtuse.
template <typename T>
bool fillRows(GridMetricData& d, const cv::Mat& t, const cv::Mat& domain) {
  bool any_obtuse = false;
  for (int y = 0; y < t.rows; ++y) {
    const uint8_t* dom = domain.empty() ? nullptr : domain.ptr<uint8_t>(y);
    const T* s = t.ptr<T>(y);
    float* g = &d.g[3 * d.index(0, y)];
    // Samples written in place (GridFastMarchingAccess) are only checked.
    const bool in_place = static_cast<const void*>(s) == static_cast<const void*>(g);
    uint8_t* defined = &d.defined[d.index(0, y)];
    for (int x = 0; x < t.cols; ++x, g += 3, s += 3) {
      if ((dom && !dom[x]) || !isSpd(s[0], s[1], s[2])) {
        g[0] = g[1] = g[2] = kNaNf;
        defined[x] = 0;
        continue;
      }
      if (!in_place) {
        g[0] = static_cast<float>(s[0]);
        g[1] = static_cast<float>(s[1]);
        g[2] = static_cast<float>(s[2]);
      }
      // Doubles rounded to float may lose the positive definiteness of a
      // near-singular G; floats are stored as they come, tested once.
      if constexpr (std::is_same_v<T, double>) {
        if (!isSpd(g[0], g[1], g[2])) {
          defined[x] = 0;
          continue;
        }
      }
      defined[x] = 1;
      if (!any_obtuse)
        for (int k = 0; k < 4; ++k) any_obtuse = any_obtuse || detail::obtuseAt(g, k);
    }
  }
  return any_obtuse;
}

// Fills d from samples (g11, g12, g22) per pixel, restricted to domain.
void fillFromSamples(GridMetricData& d, cv::InputArray tensorsIn, cv::InputArray domainIn) {
  const cv::Mat t = tensorsIn.getMat();
  if (t.empty() || t.channels() != 3 || (t.depth() != CV_32F && t.depth() != CV_64F))
    throw InvalidArgument("grid metric: expected a non-empty CV_32FC3 or CV_64FC3 image");
  const cv::Mat domain = checkedDomain(domainIn, t.size(), "grid metric");
  // A metric of the same size (a new one per frame) is rewritten pixel by
  // pixel below, and its padding is still undefined: no fill first.
  if (d.width != t.cols || d.height != t.rows || d.g.size() != 3 * d.padded() + 1) d.allocate(t.size());
  d.field.reset();
  const bool any_obtuse = t.depth() == CV_32F ? fillRows<float>(d, t, domain) : fillRows<double>(d, t, domain);
  d.deriveStencils(!any_obtuse);  // all acute (a bounded-anisotropy metric): no splits to derive
}

}  // namespace

GridMetric GridMetric::fromSamples(cv::InputArray tensorsIn, cv::InputArray domainIn) {
  auto d = std::make_shared<GridMetricData>();
  fillFromSamples(*d, tensorsIn, domainIn);
  return GridMetric(std::move(d));
}

bool GridMetric::empty() const noexcept { return !d_; }
cv::Size GridMetric::size() const noexcept { return d_ ? cv::Size(d_->width, d_->height) : cv::Size(); }
size_t GridMetric::definedPixels() const noexcept { return d_ ? d_->defined_count : 0; }
size_t GridMetric::obtuseTriangles() const noexcept { return d_ ? d_->obtuse_count : 0; }
size_t GridMetric::unsplitTriangles() const noexcept { return d_ ? d_->unsplit_count : 0; }

cv::Mat GridMetric::domain() const {
  if (!d_) return {};
  cv::Mat out(d_->height, d_->width, CV_8U);
  for (int y = 0; y < d_->height; ++y)
    for (int x = 0; x < d_->width; ++x) out.at<uint8_t>(y, x) = d_->defined[d_->index(x, y)] ? 255 : 0;
  return out;
}

cv::Mat GridMetric::samples() const {
  if (!d_) return {};
  cv::Mat out(d_->height, d_->width, CV_32FC3);
  for (int y = 0; y < d_->height; ++y)
    for (int x = 0; x < d_->width; ++x) {
      const float* g = &d_->g[3 * d_->index(x, y)];
      out.at<cv::Vec3f>(y, x) = cv::Vec3f(g[0], g[1], g[2]);
    }
  return out;
}

size_t GridMetric::memoryBytes() const noexcept {
  if (!d_) return 0;
  return d_->g.capacity() * sizeof(float) + d_->defined.capacity() + d_->obtuse.capacity() +
         d_->has_far.capacity() + d_->far_row.capacity() * sizeof(int32_t) + d_->far.capacity() * sizeof(d_->far[0]);
}

// --- GridFastMarching -------------------------------------------------------

void detail::GridFastMarchingAccess::setScalarRing(GridFastMarching& solver, bool scalar) {
  solver.d_->scalar_ring = scalar;
}

cv::Mat detail::GridFastMarchingAccess::samplesToWrite(GridFastMarching& solver) {
  GridFastMarchingData& d = *solver.d_;
  if (d.metric.d_.use_count() != 1) return {};
  GridMetricData& m = *d.metric.d_;
  return cv::Mat(m.height, m.width, CV_32FC3, m.g.data() + 3 * static_cast<size_t>(m.index(0, 0)),
                 static_cast<size_t>(m.stride) * 3 * sizeof(float));
}

GridFastMarching::GridFastMarching(const GridMetric& metric) : d_(std::make_unique<GridFastMarchingData>()) {
  setMetric(metric);
}

GridFastMarching::~GridFastMarching() = default;
GridFastMarching::GridFastMarching(GridFastMarching&&) noexcept = default;
GridFastMarching& GridFastMarching::operator=(GridFastMarching&&) noexcept = default;

const GridMetric& GridFastMarching::metric() const { return d_->metric; }
cv::Size GridFastMarching::size() const { return d_->metric.size(); }

void GridFastMarching::setMetric(const GridMetric& metric) {
  if (metric.empty()) throw InvalidArgument("grid fast marching: the metric is empty");
  GridFastMarchingData& d = *d_;
  const bool same_size = d.m && metric.size() == d.metric.size();
  d.metric = metric;
  d.m = metric.d_.get();
  d.scaled_dirty = true;
  const size_t n = d.m->padded();
  if (!same_size) {
    d.dist.assign(n, kNaNf);
    d.state.assign(n, detail::kOutside);
    d.is_vertex_source.assign(n, 0);
    d.heap.reset(n);
    d.inv_w2.clear();
    d.ceiling.clear();
    d.region.release();
  }
  d.resetMarchable();
  clearSources();
}

void GridFastMarching::setMetricSamples(cv::InputArray tensors, cv::InputArray domain) {
  GridFastMarchingData& d = *d_;
  const cv::Mat t = tensors.getMat();
  if (d.metric.d_.use_count() == 1 && t.size() == d.metric.size()) {
    fillFromSamples(*d.metric.d_, tensors, domain);  // nobody else sees it: rewrite it
    d.scaled_dirty = true;
    d.resetMarchable();
    clearSources();
  } else {
    setMetric(GridMetric::fromSamples(tensors, domain));
  }
}

void GridFastMarching::setSpeed(cv::InputArray speedIn) {
  GridFastMarchingData& d = *d_;
  const cv::Mat w = speedIn.getMat();
  if (w.empty()) {
    d.inv_w2.clear();
    d.scaled.clear();
    d.solved = false;
    return;
  }
  if (w.channels() != 1 || (w.depth() != CV_32F && w.depth() != CV_64F) || w.size() != size())
    throw InvalidArgument("grid fast marching: the speed must be CV_32F or CV_64F, one channel, the image's size");
  d.inv_w2.assign(d.m->padded(), 1.0f);
  for (int y = 0; y < w.rows; ++y)
    for (int x = 0; x < w.cols; ++x) {
      const double v = w.depth() == CV_32F ? w.at<float>(y, x) : w.at<double>(y, x);
      // W <= 0 or NaN makes the pixel unreachable: an infinite cost
      d.inv_w2[d.m->index(x, y)] = v > 0.0 ? static_cast<float>(1.0 / (v * v)) : INFINITY;
    }
  d.scaled_dirty = true;
  d.solved = false;
}

void GridFastMarching::setCeiling(cv::InputArray ceilingIn) {
  GridFastMarchingData& d = *d_;
  const cv::Mat c = ceilingIn.getMat();
  d.solved = false;
  if (c.empty()) {
    d.ceiling.clear();
    return;
  }
  if (c.type() != CV_32F || c.size() != size())
    throw InvalidArgument("grid fast marching: the ceiling must be CV_32F, one channel, the image's size");
  d.ceiling.assign(d.m->padded(), INFINITY);
  for (int y = 0; y < c.rows; ++y) {
    const float* row = c.ptr<float>(y);
    float* out = &d.ceiling[d.m->index(0, y)];
    for (int x = 0; x < c.cols; ++x) out[x] = row[x] == row[x] ? row[x] : INFINITY;  // NaN: none
  }
}

void GridFastMarching::setRegion(cv::InputArray regionIn) {
  GridFastMarchingData& d = *d_;
  if (regionIn.empty() && d.region.empty()) {  // no change: the pixels marchable stay
    d.solved = false;
    return;
  }
  d.region = checkedDomain(regionIn, size(), "grid fast marching region").clone();
  d.resetMarchable();
  d.solved = false;
}

void GridFastMarching::clearSources() {
  GridFastMarchingData& d = *d_;
  d.sources.clear();
  for (int32_t v : d.vertex_sources) d.is_vertex_source[v] = 0;
  d.vertex_sources.clear();
  d.source_points.clear();
  d.solved = false;
}

void GridFastMarching::addSourcePixel(const cv::Point& p, double d0) {
  GridFastMarchingData& d = *d_;
  if (p.x < 0 || p.y < 0 || p.x >= d.m->width || p.y >= d.m->height)
    throw InvalidArgument("grid fast marching: source pixel outside the image");
  if (!(d0 >= 0.0) || !std::isfinite(d0))
    throw InvalidArgument("fast marching: a source's initial distance must be finite and >= 0");
  const int i = d.m->index(p.x, p.y);
  d.sources.emplace_back(i, static_cast<float>(d0));
  if (!d.is_vertex_source[i]) d.vertex_sources.push_back(i);
  d.is_vertex_source[i] = 1;
  d.solved = false;
}

void GridFastMarching::addSourceMask(cv::InputArray maskIn) {
  const cv::Mat mask = checkedDomain(maskIn, size(), "grid fast marching source mask");
  if (mask.empty()) throw InvalidArgument("grid fast marching: empty source mask");
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x)
      if (mask.at<uint8_t>(y, x)) addSourcePixel({x, y});
}

void GridFastMarching::addBoundarySources() {
  GridFastMarchingData& d = *d_;
  for (int y = 0; y < d.m->height; ++y)
    for (int x = 0; x < d.m->width; ++x) {
      const int i = d.m->index(x, y);
      if (d.marchable[i] == detail::kOutside) continue;
      bool boundary = false;
      for (int k = 0; k < 8 && !boundary; ++k)
        boundary = d.marchable[i + detail::kDx[k] + detail::kDy[k] * d.m->stride] == detail::kOutside;
      if (boundary) addSourcePixel({x, y});
    }
}

void GridFastMarching::addSourcePoint(const cv::Point2d& p, double radius) {
  GridFastMarchingData& d = *d_;
  const GridMetricData& m = *d.m;
  if (!(radius >= 0.0) || !std::isfinite(radius))
    throw InvalidArgument("fast marching: a point source's radius must be finite and >= 0");
  std::ostringstream where;
  where << "(" << p.x << ", " << p.y << ")";
  if (!(p.x >= 0.0 && p.y >= 0.0 && p.x <= m.width - 1.0 && p.y <= m.height - 1.0))
    throw InvalidArgument("fast marching: source point " + where.str() + " is outside the image");
  // The region: the 4x4 pixels around p (its cell and their neighbours) and
  // a metric ball spanning `radius` px across its narrowest direction
  // (at most 4 radius px long): an anisotropic front is an ellipse whose
  // sharp ends need as many pixels behind them as a round front.
  double Gp[3];
  const bool have = m.interpolate(p, Gp);
  double reach = radius;
  if (have) {
    const double tr = Gp[0] + Gp[2], det = Gp[0] * Gp[2] - Gp[1] * Gp[1];
    reach = radius * std::sqrt(0.5 * tr + std::sqrt(std::max(0.0, 0.25 * tr * tr - det)));
  }
  const int x0 = static_cast<int>(std::floor(p.x)), y0 = static_cast<int>(std::floor(p.y));
  const int span = static_cast<int>(std::ceil(4.0 * radius)) + 2;
  bool any = false;
  for (int y = std::max(0, y0 - span); y <= std::min(m.height - 1, y0 + span + 1); ++y)
    for (int x = std::max(0, x0 - span); x <= std::min(m.width - 1, x0 + span + 1); ++x) {
      const int i = m.index(x, y);
      if (d.marchable[i] == detail::kOutside) continue;
      const double ex = x - p.x, ey = y - p.y;
      const bool block = x >= x0 - 1 && x <= x0 + 2 && y >= y0 - 1 && y <= y0 + 2;
      bool inside = block;
      if (!inside) {
        if (std::hypot(ex, ey) > 4.0 * radius) continue;
        inside = have ? std::sqrt(Gp[0] * ex * ex + 2.0 * Gp[1] * ex * ey + Gp[2] * ey * ey) <= reach
                      : std::hypot(ex, ey) <= radius;
      }
      if (!inside) continue;
      double len = m.segmentLength(p, cv::Point2d(x, y));
      if (!std::isfinite(len)) {  // the segment leaves the metric's domain
        const float* g = &m.g[3 * i];
        len = std::sqrt(g[0] * ex * ex + 2.0 * g[1] * ex * ey + g[2] * ey * ey);
      }
      d.sources.emplace_back(i, static_cast<float>(len));
      any = true;
    }
  if (!any) throw InvalidArgument("fast marching: the metric is undefined at the source point " + where.str());
  d.source_points.push_back(p);
  d.solved = false;
}

namespace {

// The smallest D3 = min_l D1 + l (D2 - D1) + |e + l w|_G over l in (0, 1)
// with e the lattice vector to the first base vertex and w = (second -
// first); +inf when the minimum is at an end (the edge updates cover it).
// |e + l w|^2 = A l^2 + 2 B l + C, and A C - B^2 = det(G) (e x w)^2.
inline double latticeTriangle(const float* g, double det, int ex, int ey, int wx, int wy, double D1,
                              double D2) {
  const double g11 = g[0], g12 = g[1], g22 = g[2];
  const double mwx = g11 * wx + g12 * wy, mwy = g12 * wx + g22 * wy;
  const double A = wx * mwx + wy * mwy;
  const double B = ex * mwx + ey * mwy;
  const double cr = static_cast<double>(ex) * wy - static_cast<double>(ey) * wx;
  const double K = det * cr * cr;
  const double delta = D2 - D1;
  const double denom = A - delta * delta;
  if (!(denom > 0.0)) return kInfD;
  const double s = std::sqrt(K / denom);
  const double l = (-B - delta * s) / A;
  if (!(l > 0.0 && l < 1.0)) return kInfD;
  return D1 + l * delta + s;
}

}  // namespace

FastMarchingSummary GridFastMarching::solve(const FastMarchingOptions& options) {
  using namespace detail;
  GridFastMarchingData& d = *d_;
  const GridMetricData& m = *d.m;
  if (d.sources.empty()) throw InvalidArgument("fast marching: no source");
  if (!(options.max_distance > 0.0)) throw InvalidArgument("fast marching: max_distance must be > 0");
  if (!(options.bucket_width >= 0.0) || !std::isfinite(options.bucket_width))
    throw InvalidArgument("fast marching: bucket_width must be >= 0 and finite");
  const auto t0 = std::chrono::steady_clock::now();

  float* D = d.dist.data();
  uint8_t* S = d.state.data();
  std::fill(d.dist.begin(), d.dist.end(), kNaNf);
  std::copy(d.marchable.begin(), d.marchable.end(), d.state.begin());
  if (!d.inv_w2.empty())  // pixels of zero speed are never reached
    for (size_t i = 0; i < d.inv_w2.size(); ++i)
      if (!(d.inv_w2[i] < INFINITY)) d.state[i] = kOutside;
  d.heap.clear();
  const double width = options.bucket_width;
  const bool untidy = width > 0.0 && std::isfinite(options.max_distance) && !options.stop_when &&
                      options.max_distance / width <= static_cast<double>(1 << 20);
  if (untidy) d.buckets.reset(static_cast<float>(width), static_cast<float>(options.max_distance));
  auto queue = [&](int32_t i, float key) {
    if (untidy)
      d.buckets.push(i, key);
    else
      d.heap.push(i, key);
  };

  FastMarchingSummary summary;
  summary.vertices = d.marchable_count;
  // Sources at distance 0 (a mask of them can cover half the image) are
  // accepted together, outside the heap: every update is > 0, so they come
  // first in any order, and once all are accepted a source's neighbour
  // loop skips the other sources, which nothing can improve. Each update
  // of the others is the same as one by one. They never enter the heap
  // (the non-floor front's band above the horizon is half the pixels it
  // accepts).
  std::vector<int32_t>& zero = d.zero_sources;
  zero.clear();
  for (const auto& [i, d0] : d.sources) {
    if (S[i] == kOutside) continue;
    if (S[i] == kFar) ++summary.sources;
    if (d0 == 0.0f) {
      if (S[i] == kFar || D[i] > 0.0f) zero.push_back(i);  // once, at its first zero
      D[i] = 0.0f;
      S[i] = kTrial;
    } else if (S[i] == kFar || d0 < D[i]) {
      D[i] = d0;
      S[i] = kTrial;
      if (!untidy) d.heap.push(i, d0);
    }
  }
  if (summary.sources == 0)
    throw InvalidArgument("fast marching: every source lies where the metric is undefined");
  if (!zero.empty()) {
    // The other sources queued afresh, as they come, without those a zero
    // source overrode.
    d.heap.clear();
    for (const auto& [i, d0] : d.sources)
      if (S[i] == kTrial && D[i] > 0.0f) d.heap.push(i, D[i]);
    if (!std::is_sorted(zero.begin(), zero.end())) std::sort(zero.begin(), zero.end());  // memory order
    for (int32_t i : zero) S[i] = kAccepted;
  }
  if (untidy)  // each source once, at its least distance
    for (const auto& [i, d0] : d.sources)
      if (S[i] == kTrial && D[i] > 0.0f && d0 == D[i]) d.buckets.push(i, D[i]);

  // The target: the 4x4 pixels around it, checked every 64 acceptances.
  std::vector<int32_t> target;
  if (options.target) {
    const cv::Point2d t = *options.target;
    if (!(t.x >= 0.0 && t.y >= 0.0 && t.x <= m.width - 1.0 && t.y <= m.height - 1.0))
      throw InvalidArgument("fast marching: the target is outside the image");
    const int tx = static_cast<int>(std::floor(t.x)), ty = static_cast<int>(std::floor(t.y));
    for (int y = std::max(0, ty - 1); y <= std::min(m.height - 1, ty + 2); ++y)
      for (int x = std::max(0, tx - 1); x <= std::min(m.width - 1, tx + 2); ++x) target.push_back(m.index(x, y));
  }
  int countdown = 64;

  const int stride = m.stride;
  int off[8];
  for (int k = 0; k < 8; ++k) off[k] = kDx[k] + kDy[k] * stride;
  // The metric marched in: G, or G / W^2 with a speed.
  if (!d.inv_w2.empty() && d.scaled_dirty) {
    d.scaled.resize(m.g.size());
    for (size_t i = 0; i < d.inv_w2.size(); ++i)
      for (int c = 0; c < 3; ++c) d.scaled[3 * i + c] = m.g[3 * i + c] * d.inv_w2[i];
    d.scaled_dirty = false;
  }
  const float* G = d.inv_w2.empty() ? m.g.data() : d.scaled.data();
  const float* Gx = m.g.data();  // unscaled: which triangles split depends on G alone
  const uint8_t* OB = m.obtuse.data();
  const uint8_t* HF = m.has_far.data();
  const bool split = m.obtuse_count > 0;  // else no pixel has a split triangle, nor one beyond its neighbours
  const float max_distance = static_cast<float>(std::min<double>(options.max_distance, 3.0e38));
  const float* CE = d.ceiling.empty() ? nullptr : d.ceiling.data();

  // Lowers x's tentative distance to cand.
  auto improve = [&](int x, double cand) {
    const float c = static_cast<float>(cand);
    if (!(c < INFINITY)) return;  // no finite update (or a pixel of zero speed)
    if (CE && !(c <= CE[x])) return;  // above its ceiling: never reached
    if (S[x] == kFar || c < D[x]) {
      D[x] = c;
      S[x] = kTrial;
      queue(x, c);
    }
  };
  // The split of x's obtuse triangle k, in pixel indices (-1 outside).
  auto splitIndices = [&](int x, int k, SplitSequence& sq, int* idx) {
    sq = splitTriangle(&Gx[3 * x], k);
    const int cx = m.column(x), cy = m.row(x);
    for (int j = 0; j < sq.n; ++j) {
      const int px = cx + sq.v[j].dx, py = cy + sq.v[j].dy;
      idx[j] = (px < 0 || py < 0 || px >= m.width || py >= m.height) ? -1 : m.index(px, py);
    }
  };
  // The edge update of x from accepted v along lattice vector e, with the
  // mean metric of the two pixels.
  auto edge = [&](int x, int v, int ex, int ey) {
    const float* gx = &G[3 * x];
    const float* gv = &G[3 * v];
    const float mean[3] = {0.5f * (gx[0] + gv[0]), 0.5f * (gx[1] + gv[1]), 0.5f * (gx[2] + gv[2])};
    const double len = std::sqrt(dotG(mean, ex, ey, ex, ey));
    return len < kInfD ? D[v] + len : kInfD;  // NaN where a speed is zero
  };
  // The update of x through triangle (x; a, b), a and b accepted, with
  // lattice vectors ea and eb from x and the mean metric of the three
  // pixels; +inf when that metric makes the angle at x obtuse.
  // Triangle k of x, (x; a = x + n_k, b = x + n_k+1), from tabulated forms.
  // In float, as the distances and the metric are stored: the update's
  // square root and divisions take less time than in double, and rounding
  // stays far below the first-order scheme's error.
  auto stencilTriangle = [&](int x, int a, int b, int k) -> float {
    const float* gx = &G[3 * x];
    const float* ga = &G[3 * a];
    const float* gb = &G[3 * b];
    constexpr float third = 1.0f / 3.0f;
    const float mean[3] = {(gx[0] + ga[0] + gb[0]) * third, (gx[1] + ga[1] + gb[1]) * third,
                           (gx[2] + ga[2] + gb[2]) * third};
    const float A = kTriA[k].of(mean), B = kTriB[k].of(mean), C = kEdge[k].of(mean);
    if (C + B < 0.0f) return INFINITY;  // e.G (e + w) < 0: obtuse at x in the mean metric
    const float K = mean[0] * mean[2] - mean[1] * mean[1];
    const float D1 = D[a], delta = D[b] - D1;
    const float denom = A - delta * delta;
    if (!(denom > 0.0f)) return INFINITY;
    const float sq = std::sqrt(K / denom);
    const float l = (-B - delta * sq) / A;
    if (!(l > 0.0f && l < 1.0f)) return INFINITY;
    return D1 + l * delta + sq;
  };
  auto triangle = [&](int x, int a, int b, Offset ea, Offset eb) {
    const float* gx = &G[3 * x];
    const float* ga = &G[3 * a];
    const float* gb = &G[3 * b];
    constexpr float third = 1.0f / 3.0f;
    const float mean[3] = {(gx[0] + ga[0] + gb[0]) * third, (gx[1] + ga[1] + gb[1]) * third,
                           (gx[2] + ga[2] + gb[2]) * third};
    if (dotG(mean, ea.dx, ea.dy, eb.dx, eb.dy) < 0.0) return kInfD;
    const double det = static_cast<double>(mean[0]) * mean[2] - static_cast<double>(mean[1]) * mean[1];
    return latticeTriangle(mean, det, ea.dx, ea.dy, eb.dx - ea.dx, eb.dy - ea.dy, D[a], D[b]);
  };

  for (size_t next_zero = 0;;) {
    float Dv = 0.0f;
    int v;
    if (next_zero < zero.size()) {
      v = zero[next_zero++];
    } else if (untidy) {
      if (d.buckets.empty()) break;
      const auto e = d.buckets.pop();
      if (S[e.vertex] == kAccepted || e.key != D[e.vertex]) continue;  // outdated
      if (e.key > max_distance) {
        // Beyond: never accepted. The queue is not done, as later entries
        // of the last bucket may still lie within.
        summary.reason = StopReason::MaxDistance;
        D[e.vertex] = kNaNf;
        S[e.vertex] = kFar;
        continue;
      }
      Dv = e.key;
      v = e.vertex;
      S[v] = kAccepted;
    } else {
      if (d.heap.empty()) break;
      Dv = d.heap.topKey();
      if (Dv > max_distance) {
        summary.reason = StopReason::MaxDistance;
        break;
      }
      v = d.heap.pop();
      S[v] = kAccepted;
    }
    ++summary.accepted;
    if (options.stop_when && options.stop_when(Dv)) {
      summary.reason = StopReason::Callback;
      break;
    }
    if (!target.empty() && --countdown == 0) {
      countdown = 64;
      bool all = true;
      for (int t : target) all = all && S[t] >= kAccepted;
      if (all) {
        summary.reason = StopReason::TargetReached;
        break;
      }
    }
    // Neighbour k of v (not accepted): its edge and two triangles through v.
    auto updateNeighbour = [&](int k) {
      const int x = v + off[k];
      // v is x's neighbour in direction j; x's triangles j-1 and j hold it.
      const int j = (k + 4) & 7;
      float best;
      {
        const float* gx = &G[3 * x];
        const float* gv = &G[3 * v];
        const float mean[3] = {0.5f * (gx[0] + gv[0]), 0.5f * (gx[1] + gv[1]), 0.5f * (gx[2] + gv[2])};
        const float len = std::sqrt(kEdge[j].of(mean));
        best = len < INFINITY ? Dv + len : INFINITY;  // NaN where a speed is zero
      }
      const uint8_t ob = OB[x];
      {  // triangle j: (x; n_j, n_j+1)
        const int jn = (j + 1) & 7;
        if (!(ob & (1u << j))) {
          const int o = x + off[jn];
          if (S[o] == kAccepted) best = std::min(best, stencilTriangle(x, v, o, j));
        } else {
          SplitSequence sq;
          int idx[(1 << kMaxSplitDepth) + 1];
          splitIndices(x, j, sq, idx);
          if (idx[1] >= 0 && S[idx[1]] == kAccepted)
            best = std::min(best, static_cast<float>(triangle(x, v, idx[1], sq.v[0], sq.v[1])));
        }
      }
      {  // triangle j-1: (x; n_j-1, n_j)
        const int jp = (j + 7) & 7;
        if (!(ob & (1u << jp))) {
          const int o = x + off[jp];
          if (S[o] == kAccepted) best = std::min(best, stencilTriangle(x, o, v, jp));
        } else {
          SplitSequence sq;
          int idx[(1 << kMaxSplitDepth) + 1];
          splitIndices(x, jp, sq, idx);
          const int q = sq.n - 2;
          if (idx[q] >= 0 && S[idx[q]] == kAccepted)
            best = std::min(best, static_cast<float>(triangle(x, idx[q], v, sq.v[q], sq.v[q + 1])));
        }
      }
      improve(x, best);
    };
#if defined(__SSE2__)
    // The same, four neighbours to a register (ringCandidates).
    auto updateRing = [&] {
      unsigned todo = 0, accepted = 0, far = 0;
#pragma GCC unroll 8
      for (int k = 0; k < 8; ++k) {
        const uint8_t sk = S[v + off[k]];
        todo |= static_cast<unsigned>(sk < kAccepted) << k;
        accepted |= static_cast<unsigned>(sk == kAccepted) << k;
        far |= static_cast<unsigned>(sk == kFar) << k;
      }
      if (todo) {
        alignas(16) float cand[8];
        unsigned better = ringCandidates(G, D, CE, v, off, Dv, todo, accepted, far, cand);
        // What improve() does where the candidate is better, in k order (the
        // queue's order within a bucket).
        auto lower = [&](int k) {
          const int x = v + off[k];
          D[x] = cand[k];
          S[x] = kTrial;
          queue(x, cand[k]);
        };
        if (!split) {
          for (; better; better &= better - 1) lower(__builtin_ctz(better));
        } else {
          for (; todo; todo &= todo - 1) {
            const int k = __builtin_ctz(todo);
            const int j = (k + 4) & 7;
            if (OB[v + off[k]] & ((1u << j) | (1u << ((j + 7) & 7))))
              updateNeighbour(k);  // a split triangle
            else if (better & (1u << k))
              lower(k);
          }
        }
      }
    };
    if (!d.scalar_ring)
      updateRing();
    else
#endif
      for (int k = 0; k < 8; ++k)
        if (S[v + off[k]] < kAccepted) updateNeighbour(k);
    if (split && HF[v]) {
      // Pixels whose split triangles have v as a vertex beyond their eight
      // neighbours.
      const int row = v / stride;
      auto it = std::lower_bound(m.far.begin() + m.far_row[row], m.far.begin() + m.far_row[row + 1],
                                 std::make_pair(static_cast<int32_t>(v), INT32_MIN));
      for (; it != m.far.end() && it->first == v; ++it) {
        const int x = it->second;
        if (S[x] >= kAccepted) continue;
        double best = edge(x, v, m.column(v) - m.column(x), m.row(v) - m.row(x));
        for (int k = 0; k < 8; ++k) {
          if (!(OB[x] & (1u << k))) continue;
          SplitSequence sq;
          int idx[(1 << kMaxSplitDepth) + 1];
          splitIndices(x, k, sq, idx);
          for (int q = 1; q + 1 < sq.n; ++q) {
            if (idx[q] != v) continue;
            if (idx[q - 1] >= 0 && S[idx[q - 1]] == kAccepted)
              best = std::min(best, triangle(x, idx[q - 1], v, sq.v[q - 1], sq.v[q]));
            if (idx[q + 1] >= 0 && S[idx[q + 1]] == kAccepted)
              best = std::min(best, triangle(x, v, idx[q + 1], sq.v[q], sq.v[q + 1]));
          }
        }
        improve(x, best);
      }
    }
  }
  // Only accepted pixels carry a final distance.
  const auto unreached = [&](int32_t i) {
    if (S[i] == kAccepted) return;
    D[i] = kNaNf;
    S[i] = kFar;
  };
  if (untidy)
    d.buckets.forEach(unreached);
  else
    d.heap.forEach(unreached);
  d.heap.clear();
  summary.unreached = summary.vertices - summary.accepted;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  d.solved = true;
  return summary;
}

cv::Mat GridFastMarching::distance() const {
  const GridMetricData& m = *d_->m;
  return cv::Mat(m.height, m.width, CV_32F, const_cast<float*>(d_->dist.data()) + m.stride + 1,
                 static_cast<size_t>(m.stride) * sizeof(float));
}

double GridFastMarching::distanceAt(const cv::Point2d& p) const {
  const GridMetricData& m = *d_->m;
  if (!(p.x >= 0.0 && p.y >= 0.0 && p.x <= m.width - 1.0 && p.y <= m.height - 1.0))
    return std::numeric_limits<double>::quiet_NaN();
  const int x0 = std::min(static_cast<int>(p.x), m.width - 1), y0 = std::min(static_cast<int>(p.y), m.height - 1);
  const double ax = p.x - x0, ay = p.y - y0;
  const double w[4] = {(1 - ax) * (1 - ay), ax * (1 - ay), (1 - ax) * ay, ax * ay};
  const int idx[4] = {m.index(x0, y0), m.index(x0 + 1, y0), m.index(x0, y0 + 1), m.index(x0 + 1, y0 + 1)};
  double out = 0.0;
  for (int k = 0; k < 4; ++k)
    if (w[k] != 0.0) out += w[k] * d_->dist[idx[k]];
  return out;
}

size_t GridFastMarching::memoryBytes() const noexcept {
  const GridFastMarchingData& d = *d_;
  return d.dist.capacity() * sizeof(float) + d.state.capacity() + d.marchable.capacity() +
         (d.inv_w2.capacity() + d.scaled.capacity() + d.ceiling.capacity()) * sizeof(float) + d.is_vertex_source.capacity() + d.heap.capacityBytes() + d.buckets.capacityBytes() +
         d.sources.capacity() * sizeof(d.sources[0]) + (d.vertex_sources.capacity() + d.zero_sources.capacity()) * sizeof(int32_t) +
         d.region.total();
}

std::vector<cv::Point2d> GridFastMarching::backtrack(const cv::Point2d& start, const BacktrackOptions& o) const {
  const GridFastMarchingData& d = *d_;
  const GridMetricData& m = *d.m;
  if (!d.solved) throw InvalidArgument("backtrack: solve() first");
  if (!(o.step > 0.0 && o.step <= 2.0)) throw InvalidArgument("backtrack: step must be in (0, 2] px");
  const float* D = d.dist.data();

  // The gradient of D at pixel i: central differences, one-sided next to
  // a pixel without a distance.
  auto pixelGradient = [&](int i, double& gx, double& gy) {
    const double c = D[i];
    if (!std::isfinite(c)) return false;
    auto diff = [&](int step, double& g) {
      const double a = D[i - step], b = D[i + step];
      const bool fa = std::isfinite(a), fb = std::isfinite(b);
      if (fa && fb) g = 0.5 * (b - a);
      else if (fb) g = b - c;
      else if (fa) g = c - a;
      else return false;
      return true;
    };
    return diff(1, gx) && diff(m.stride, gy);
  };
  // The descent direction -G^{-1} grad D at p, unit length in pixels, and
  // the cell's corner pixels; false where D or G is unknown.
  auto direction = [&](const cv::Point2d& p, cv::Vec2d& dir, int* corners) {
    if (!(p.x >= 0.0 && p.y >= 0.0 && p.x <= m.width - 1.0 && p.y <= m.height - 1.0)) return false;
    const int x0 = std::min(static_cast<int>(p.x), std::max(0, m.width - 2));
    const int y0 = std::min(static_cast<int>(p.y), std::max(0, m.height - 2));
    const double ax = p.x - x0, ay = p.y - y0;
    const double w[4] = {(1 - ax) * (1 - ay), ax * (1 - ay), (1 - ax) * ay, ax * ay};
    corners[0] = m.index(x0, y0);
    corners[1] = m.index(x0 + 1, y0);
    corners[2] = m.index(x0, y0 + 1);
    corners[3] = m.index(x0 + 1, y0 + 1);
    // The pixel nearest to p must have a gradient: the path stays where
    // the front has been.
    int nearest = 0;
    for (int k = 1; k < 4; ++k)
      if (w[k] > w[nearest]) nearest = k;
    double gx = 0.0, gy = 0.0, wsum = 0.0;
    for (int k = 0; k < 4; ++k) {
      double cx, cy;
      if (!pixelGradient(corners[k], cx, cy)) {
        if (k == nearest) return false;
        continue;
      }
      gx += w[k] * cx;
      gy += w[k] * cy;
      wsum += w[k];
    }
    if (!(wsum > 0.0)) return false;
    double G[3];
    if (!m.interpolate(p, G)) {
      // at the edge of the domain: the nearest defined corner's metric
      int best = -1;
      for (int k = 0; k < 4; ++k)
        if (m.defined[corners[k]] && (best < 0 || w[k] > w[best])) best = k;
      if (best < 0) return false;
      for (int c = 0; c < 3; ++c) G[c] = m.g[3 * corners[best] + c];
    }
    const double det = G[0] * G[2] - G[1] * G[1];
    if (!(det > 0.0)) return false;
    const double mx = -(G[2] * gx - G[1] * gy) / det, my = -(-G[1] * gx + G[0] * gy) / det;
    const double n = std::hypot(mx, my);
    if (!(n > 0.0) || !std::isfinite(n)) return false;
    dir = cv::Vec2d(mx / n, my / n);
    return true;
  };
  auto touchesSource = [&](const int* corners) {
    for (int k = 0; k < 4; ++k)
      if (d.is_vertex_source[corners[k]] && std::isfinite(D[corners[k]])) return true;
    return false;
  };
  auto nearPointSource = [&](const cv::Point2d& p) {
    for (const cv::Point2d& s : d.source_points)
      if (std::hypot(s.x - p.x, s.y - p.y) <= std::max(2.0, 4.0 * o.step)) return true;
    return false;
  };
  auto finish = [&](std::vector<cv::Point2d>& path, const int* corners) {
    const cv::Point2d p = path.back();
    if (!corners) {  // at a point source: end exactly on the nearest one
      double best = kInfD;
      cv::Point2d end = p;
      for (const cv::Point2d& s : d.source_points) {
        const double r = std::hypot(s.x - p.x, s.y - p.y);
        if (r < best) {
          best = r;
          end = s;
        }
      }
      path.push_back(end);
      return;
    }
    int best = -1;
    for (int k = 0; k < 4; ++k)
      if (d.is_vertex_source[corners[k]] && std::isfinite(D[corners[k]]) &&
          (best < 0 || D[corners[k]] < D[corners[best]]))
        best = k;
    path.push_back(cv::Point2d(m.column(corners[best]), m.row(corners[best])));
  };

  std::ostringstream where;
  where << "(" << start.x << ", " << start.y << ")";
  std::vector<cv::Point2d> path{start};
  cv::Vec2d k1;
  int corners[4];
  if (!direction(start, k1, corners)) {
    if (!(start.x >= 0.0 && start.y >= 0.0 && start.x <= m.width - 1.0 && start.y <= m.height - 1.0))
      throw GeodesicError("backtrack: the start " + where.str() + " is outside the image");
    if (nearPointSource(start)) {
      finish(path, nullptr);
      return path;
    }
    if (touchesSource(corners)) {
      finish(path, corners);
      return path;
    }
    throw GeodesicError("backtrack: the start " + where.str() + " was not reached by the front");
  }
  // D at p from the corners that have it (the path runs along the edge of
  // the reached region when it follows a boundary).
  auto knownDistance = [&](const cv::Point2d& p) {
    const int x0 = std::min(static_cast<int>(p.x), std::max(0, m.width - 2));
    const int y0 = std::min(static_cast<int>(p.y), std::max(0, m.height - 2));
    const double ax = p.x - x0, ay = p.y - y0;
    const double w[4] = {(1 - ax) * (1 - ay), ax * (1 - ay), (1 - ax) * ay, ax * ay};
    const int idx[4] = {m.index(x0, y0), m.index(x0 + 1, y0), m.index(x0, y0 + 1), m.index(x0 + 1, y0 + 1)};
    double sum = 0.0, wsum = 0.0;
    for (int k = 0; k < 4; ++k)
      if (std::isfinite(D[idx[k]])) {
        sum += w[k] * D[idx[k]];
        wsum += w[k];
      }
    return wsum > 0.0 ? sum / wsum : kInfD;
  };
  double best = knownDistance(start);
  size_t since_progress = 0;
  cv::Point2d p = start;
  for (size_t step = 0; step < o.max_steps; ++step) {
    if (nearPointSource(p)) {
      finish(path, nullptr);
      return path;
    }
    if (touchesSource(corners)) {
      finish(path, corners);
      return path;
    }
    // Heun's method; halve the step where it would leave the reached region.
    double h = o.step;
    cv::Point2d next;
    bool ok = false;
    for (int tries = 0; tries < 6 && !ok; ++tries, h *= 0.5) {
      const cv::Point2d pe(p.x + h * k1[0], p.y + h * k1[1]);
      cv::Vec2d k2;
      int c2[4];
      if (!direction(pe, k2, c2)) continue;
      cv::Vec2d k = k1 + k2;
      const double n = std::hypot(k[0], k[1]);
      if (n < 1e-12) continue;  // the two slopes cancel: a cusp of D
      k *= 1.0 / n;
      next = cv::Point2d(p.x + h * k[0], p.y + h * k[1]);
      cv::Vec2d kn;
      int cn[4];
      if (direction(next, kn, cn)) {
        ok = true;
        k1 = kn;
        std::copy(cn, cn + 4, corners);
      } else if (nearPointSource(next)) {
        path.push_back(next);
        finish(path, nullptr);
        return path;
      }
    }
    if (!ok)
      throw GeodesicError("backtrack from " + where.str() + ": the geodesic leaves the reached region near (" +
                          std::to_string(p.x) + ", " + std::to_string(p.y) + ")");
    p = next;
    path.push_back(p);
    const double Dp = knownDistance(p);
    if (Dp < best - 1e-12) {
      best = Dp;
      since_progress = 0;
    } else if (++since_progress > 64) {
      throw GeodesicError("backtrack from " + where.str() + ": the distance stopped decreasing near (" +
                          std::to_string(p.x) + ", " + std::to_string(p.y) + ")");
    }
  }
  throw GeodesicError("backtrack from " + where.str() + ": no source within " + std::to_string(o.max_steps) +
                      " steps");
}

}  // namespace catageo
