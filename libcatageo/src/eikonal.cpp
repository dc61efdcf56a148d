// SPDX-License-Identifier: GPL-3.0-or-later
//
// Kimmel–Sethian fast marching on triangle meshes (docs/algorithm.md section 5).
#include <catageo/eikonal.hpp>

#include "arrays.hpp"
#include "vertex_heap.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

namespace catageo {

const char* toString(StopReason reason) {
  switch (reason) {
    case StopReason::Exhausted: return "exhausted";
    case StopReason::MaxDistance: return "max-distance";
    case StopReason::TargetReached: return "target-reached";
    case StopReason::Callback: return "callback";
  }
  return "unknown";
}

std::string FastMarchingSummary::briefReport() const {
  std::ostringstream os;
  os.precision(4);
  os << "fast marching: " << accepted << " of " << vertices << " vertices accepted from "
     << sources << " source vertices in " << seconds * 1e3 << " ms (" << toString(reason) << ")";
  if (unreached) os << ", " << unreached << " unreached";
  return os.str();
}

GeodesicError::GeodesicError(const std::string& what) : Error(what) {}

namespace detail {

constexpr double kInf = std::numeric_limits<double>::infinity();

enum : uint8_t { kFar = 0, kTrial = 1, kAccepted = 2, kInvalid = 3 };

// The stencil's triangles: the mesh's faces, then its stencil triangles.
// Each corner (x3 of a triangle) is one update of x3, acute in the metric
// (kAcute), split by unfolding through vertex r (r >= 0: the updates
// (x3; x1, r) and (x3; r, x2)), or left to the edge updates (kNoUpdate).
constexpr int32_t kAcute = -1, kNoUpdate = -2;

// What a solver derives from its mesh and metric alone: immutable, shared
// by the copies of a FastMarching.
struct FastMarchingShared {
  TriangleMesh mesh;
  MetricField metric;
  std::vector<cv::Vec3d> g;          // (g11, g12, g22) per vertex
  std::vector<uint8_t> valid;
  std::vector<cv::Vec3i> triangles;  // faces, then stencil triangles
  std::vector<int32_t> corner;       // per triangle corner: kAcute, kNoUpdate or r
  std::vector<int32_t> incident_offset, incident;   // vertex -> triangles (faces and stencil)
  std::vector<int32_t> far_offset, far;             // vertex r -> corners split through it
  FastMarchingSetup setup;

  FastMarchingShared(const TriangleMesh& m, const MetricField& G) : mesh(m), metric(G) {}
};

struct FastMarchingData {
  std::shared_ptr<const FastMarchingShared> shared;
  std::vector<cv::Vec3d> scaled;  // G / W^2 per vertex with a speed, else empty
  std::vector<std::pair<int, double>> source_vertices;
  std::vector<cv::Point2d> source_points;
  std::vector<int> source_triangles;  // the triangle of each point source
  std::vector<double> dist;
  std::vector<uint8_t> state;
  std::vector<uint8_t> is_vertex_source;  // by addSourceVertex or addBoundarySources
  std::vector<int> vertex_sources;
  std::vector<cv::Vec2d> grad;  // per-vertex gradient of the last solution
  std::vector<uint8_t> target_flag;
  VertexHeap<double> heap;
  bool solved = false;

  const TriangleMesh& mesh() const { return shared->mesh; }
  // The metric marched in at vertex v.
  const cv::Vec3d* metricData() const { return scaled.empty() ? shared->g.data() : scaled.data(); }
};

namespace {

// The smallest D3 = min_l D1 + l (D2 - D1) + |e + l w|_M over l in [0, 1]
// with e = x1 - x3, w = x2 - x1 and M the mean metric of the three
// vertices, so that |e + l w|_M^2 = A l^2 + 2 B l + C. Setting the
// derivative to zero gives |e + l w|_M^2 = (A C - B^2) / (A - delta^2) and
// A l + B = -delta |e + l w|_M; outside [0, 1] the edge updates apply.
// Computed from the vertices on the fly: they are neighbours in memory,
// where precomputed coefficients would be scattered.
inline double triangleUpdate(const cv::Point2d* X, const cv::Vec3d* g, int x3, int a, int b,
                             double D1, double D2) {
  const double g11 = (g[x3][0] + g[a][0] + g[b][0]) * (1.0 / 3.0);
  const double g12 = (g[x3][1] + g[a][1] + g[b][1]) * (1.0 / 3.0);
  const double g22 = (g[x3][2] + g[a][2] + g[b][2]) * (1.0 / 3.0);
  const double ex = X[a].x - X[x3].x, ey = X[a].y - X[x3].y;
  const double wx = X[b].x - X[a].x, wy = X[b].y - X[a].y;
  const double mwx = g11 * wx + g12 * wy, mwy = g12 * wx + g22 * wy;
  const double A = wx * mwx + wy * mwy;
  const double B = ex * mwx + ey * mwy;
  const double C = g11 * ex * ex + 2.0 * g12 * ex * ey + g22 * ey * ey;
  const double delta = D2 - D1;
  const double denom = A - delta * delta;
  const double K = A * C - B * B;
  if (denom > 0.0 && K > 0.0) {
    const double s = std::sqrt(K / denom);
    const double l = (-B - delta * s) / A;
    if (l >= 0.0 && l <= 1.0) return D1 + l * delta + s;
  }
  return std::min(D1 + std::sqrt(C), D2 + std::sqrt(std::max(0.0, A + 2.0 * B + C)));
}

int localEdge(const cv::Vec3i& t, int p, int q) {
  for (int e = 0; e < 3; ++e) {
    const int a = t[e], b = t[(e + 1) % 3];
    if ((a == p && b == q) || (a == q && b == p)) return e;
  }
  return -1;
}

// Splits the angle at x3 of triangle t (x3, x1, x2), obtuse in M, by walking
// across the edges opposite x3 until a vertex r lies in the splitting
// section {v : e1.M v >= 0, e2.M v >= 0} (Kimmel–Sethian 1998).
int unfold(const TriangleMesh& mesh, const std::vector<uint8_t>& valid, int t, int x3, int x1,
           int x2, const cv::Matx22d& M) {
  const auto& X = mesh.vertices();
  const cv::Vec2d e1(X[x1].x - X[x3].x, X[x1].y - X[x3].y);
  const cv::Vec2d e2(X[x2].x - X[x3].x, X[x2].y - X[x3].y);
  const cv::Vec2d Me1 = M * e1, Me2 = M * e2;
  int p = x1, q = x2, cur = t;
  for (int step = 0; step < 64; ++step) {
    const int e = localEdge(mesh.triangles()[cur], p, q);
    const int n = mesh.neighbour(cur, e);
    if (n < 0) return -1;
    const cv::Vec3i& tn = mesh.triangles()[n];
    const int r = tn[0] != p && tn[0] != q ? tn[0] : (tn[1] != p && tn[1] != q ? tn[1] : tn[2]);
    if (!valid[r]) return -1;
    const cv::Vec2d v(X[r].x - X[x3].x, X[r].y - X[x3].y);
    const double c1 = Me1.dot(v), c2 = Me2.dot(v);
    if (c1 >= 0.0 && c2 >= 0.0) return r;
    if (c2 < 0.0)
      p = r;  // r is on x1's side of the section: go on across (r, q)
    else
      q = r;  // across (p, r)
    cur = n;
  }
  return -1;
}

}  // namespace
}  // namespace detail

using detail::FastMarchingData;
using detail::FastMarchingShared;
using detail::kInf;

namespace {

std::shared_ptr<const FastMarchingShared> setUp(const TriangleMesh& mesh, const MetricField& metric) {
  const auto t0 = std::chrono::steady_clock::now();
  if (mesh.empty()) throw InvalidArgument("fast marching: the mesh is empty");
  auto sp = std::make_shared<FastMarchingShared>(mesh, metric);
  FastMarchingShared& d = *sp;
  const auto& X = d.mesh.vertices();
  const auto& faces = d.mesh.triangles();
  const auto& stencil = d.mesh.stencilTriangles();
  const int nv = static_cast<int>(X.size());
  const int nf = static_cast<int>(faces.size());
  d.g.assign(nv, cv::Vec3d(0, 0, 0));
  d.valid.assign(nv, 0);
  for (int v = 0; v < nv; ++v) {
    cv::Matx22d G;
    if (metric.evaluate(X[v], G) && detail::isSpd(G)) {
      d.g[v] = cv::Vec3d(G(0, 0), 0.5 * (G(0, 1) + G(1, 0)), G(1, 1));
      d.valid[v] = 1;
    } else {
      ++d.setup.invalid_vertices;
    }
  }
  d.triangles = faces;
  d.triangles.insert(d.triangles.end(), stencil.begin(), stencil.end());
  const int nt = static_cast<int>(d.triangles.size());
  if (stencil.empty()) {  // the mesh's own incidence
    const int* base = d.mesh.incidentBegin(0);
    d.incident_offset.resize(nv + 1);
    for (int v = 0; v < nv; ++v) d.incident_offset[v] = static_cast<int32_t>(d.mesh.incidentBegin(v) - base);
    d.incident_offset[nv] = static_cast<int32_t>(d.mesh.incidentEnd(nv - 1) - base);
    d.incident.assign(base, d.mesh.incidentEnd(nv - 1));
  } else {
    std::vector<std::pair<int32_t, int32_t>> pairs;
    pairs.reserve(3 * static_cast<size_t>(nt));
    for (int t = 0; t < nt; ++t)
      for (int k = 0; k < 3; ++k) pairs.emplace_back(d.triangles[t][k], t);
    const std::vector<int> offset = detail::groupBy(pairs, nv, [](const auto& p) { return p.first; });
    d.incident_offset.assign(offset.begin(), offset.end());
    d.incident.resize(pairs.size());
    for (size_t i = 0; i < pairs.size(); ++i) d.incident[i] = pairs[i].second;
  }

  // Each corner: acute in the mean metric of its triangle, or split by
  // unfolding (faces only; an obtuse stencil triangle adds nothing).
  d.corner.assign(3 * static_cast<size_t>(nt), detail::kNoUpdate);
  std::vector<std::pair<int32_t, int32_t>> far;  // (r, corner)
  for (int t = 0; t < nt; ++t) {
    const cv::Vec3i& tri = d.triangles[t];
    for (int k = 0; k < 3; ++k) {
      const int x3 = tri[k], x1 = tri[(k + 1) % 3], x2 = tri[(k + 2) % 3];
      if (!d.valid[x3] || !d.valid[x1] || !d.valid[x2]) continue;
      const cv::Vec3d m = (d.g[x3] + d.g[x1] + d.g[x2]) * (1.0 / 3.0);
      const cv::Matx22d M(m[0], m[1], m[1], m[2]);
      const cv::Vec2d e1(X[x1].x - X[x3].x, X[x1].y - X[x3].y);
      const cv::Vec2d e2(X[x2].x - X[x3].x, X[x2].y - X[x3].y);
      if (e1.dot(M * e2) >= 0.0) {
        d.corner[3 * t + k] = detail::kAcute;
        continue;
      }
      if (t >= nf) continue;
      ++d.setup.obtuse_angles;
      const int r = detail::unfold(d.mesh, d.valid, t, x3, x1, x2, M);
      if (r < 0) {
        ++d.setup.unsplit;  // the edge updates still apply
        continue;
      }
      ++d.setup.unfolded;
      d.corner[3 * t + k] = r;
      far.emplace_back(r, 3 * t + k);
    }
  }
  if (!stencil.empty()) {
    // With stencil triangles (the pixel grid), a corner (x3; a, b) that two
    // others (x3; a, c) and (x3; c, b) split adds nothing the finer pair
    // does not: the grid keeps its eight 45-degree triangles per vertex.
    constexpr int32_t kRedundant = -3;  // dropped after the pass: still splits others in it
    auto cornerOf = [&](int t, int x3) {
      const cv::Vec3i& tri = d.triangles[t];
      return tri[0] == x3 ? 0 : tri[1] == x3 ? 1 : 2;
    };
    auto acute = [&](int t, int k) {
      const int32_t c = d.corner[3 * t + k];
      return c == detail::kAcute || c == kRedundant;
    };
    for (int x3 = 0; x3 < nv; ++x3) {
      const int32_t* begin = d.incident.data() + d.incident_offset[x3];
      const int32_t* end = d.incident.data() + d.incident_offset[x3 + 1];
      for (const int32_t* it = begin; it != end; ++it) {
        const int k = cornerOf(*it, x3);
        if (d.corner[3 * *it + k] != detail::kAcute) continue;
        const int a = d.triangles[*it][(k + 1) % 3], b = d.triangles[*it][(k + 2) % 3];
        bool split = false;
        for (const int32_t* u = begin; u != end && !split; ++u) {
          const int ku = cornerOf(*u, x3);
          if (!acute(*u, ku) || d.triangles[*u][(ku + 1) % 3] != a) continue;
          const int c = d.triangles[*u][(ku + 2) % 3];
          if (c == b) continue;
          for (const int32_t* w = begin; w != end; ++w) {
            const int kw = cornerOf(*w, x3);
            if (acute(*w, kw) && d.triangles[*w][(kw + 1) % 3] == c &&
                d.triangles[*w][(kw + 2) % 3] == b) {
              split = true;
              break;
            }
          }
        }
        if (split) {
          d.corner[3 * *it + k] = kRedundant;
          ++d.setup.redundant;
        }
      }
    }
    for (int32_t& c : d.corner)
      if (c == kRedundant) c = detail::kNoUpdate;
  }
  size_t updates = 0;
  for (int32_t c : d.corner) updates += c == detail::kAcute ? 1 : c >= 0 ? 2 : 0;
  d.setup.virtual_triangles = updates;
  const std::vector<int> offset = detail::groupBy(far, nv, [](const auto& p) { return p.first; });
  d.far_offset.assign(offset.begin(), offset.end());
  d.far.resize(far.size());
  for (size_t i = 0; i < far.size(); ++i) d.far[i] = far[i].second;
  d.setup.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return sp;
}

}  // namespace

FastMarching::FastMarching(const TriangleMesh& mesh, const MetricField& metric)
    : d_(std::make_unique<FastMarchingData>()) {
  d_->shared = setUp(mesh, metric);
  const size_t nv = mesh.vertexCount();
  d_->dist.assign(nv, kInf);
  d_->state.assign(nv, detail::kFar);
  d_->is_vertex_source.assign(nv, 0);
  d_->heap.reset(nv);
}

FastMarching::FastMarching(const FastMarching& other) : d_(std::make_unique<FastMarchingData>()) {
  d_->shared = other.d_->shared;
  d_->scaled = other.d_->scaled;
  d_->source_vertices = other.d_->source_vertices;
  d_->source_points = other.d_->source_points;
  d_->source_triangles = other.d_->source_triangles;
  d_->vertex_sources = other.d_->vertex_sources;
  d_->is_vertex_source = other.d_->is_vertex_source;
  const size_t nv = mesh().vertexCount();
  d_->dist.assign(nv, kInf);
  d_->state.assign(nv, detail::kFar);
  d_->heap.reset(nv);
}

FastMarching& FastMarching::operator=(const FastMarching& other) {
  if (this != &other) *this = FastMarching(other);
  return *this;
}

FastMarching::~FastMarching() = default;
FastMarching::FastMarching(FastMarching&&) noexcept = default;
FastMarching& FastMarching::operator=(FastMarching&&) noexcept = default;

const TriangleMesh& FastMarching::mesh() const { return d_->mesh(); }
const FastMarchingSetup& FastMarching::setup() const { return d_->shared->setup; }

void FastMarching::setVertexSpeed(const std::vector<double>& speed) {
  FastMarchingData& d = *d_;
  if (speed.empty()) {
    d.scaled.clear();
    d.solved = false;
    return;
  }
  if (speed.size() != mesh().vertexCount())
    throw InvalidArgument("fast marching: the speed needs one value per vertex");
  const auto& g = d.shared->g;
  d.scaled.resize(g.size());
  for (size_t v = 0; v < g.size(); ++v) {
    const double w = speed[v];
    // W <= 0 or NaN: an infinite cost, the vertex is never reached
    d.scaled[v] = w > 0.0 ? g[v] * (1.0 / (w * w)) : cv::Vec3d::all(kInf);
  }
  d.solved = false;
}

void FastMarching::clearSources() {
  d_->source_vertices.clear();
  d_->source_points.clear();
  d_->source_triangles.clear();
  for (int v : d_->vertex_sources) d_->is_vertex_source[v] = 0;
  d_->vertex_sources.clear();
  d_->solved = false;
}

void FastMarching::addSourceVertex(int v, double d0) {
  if (v < 0 || v >= static_cast<int>(mesh().vertexCount()))
    throw InvalidArgument("fast marching: source vertex index out of range");
  if (!(d0 >= 0.0) || !std::isfinite(d0))
    throw InvalidArgument("fast marching: a source's initial distance must be finite and >= 0");
  d_->source_vertices.emplace_back(v, d0);
  if (!d_->is_vertex_source[v]) d_->vertex_sources.push_back(v);
  d_->is_vertex_source[v] = 1;
  d_->solved = false;
}

void FastMarching::addSourcePoint(const cv::Point2d& p, double radius) {
  FastMarchingData& d = *d_;
  const FastMarchingShared& sh = *d.shared;
  if (!(radius >= 0.0) || !std::isfinite(radius))
    throw InvalidArgument("fast marching: a point source's radius must be finite and >= 0");
  const MeshLocation loc = sh.mesh.locate(p);
  if (!loc.inside()) {
    std::ostringstream os;
    os << "fast marching: source point (" << p.x << ", " << p.y << ") is outside the mesh";
    throw InvalidArgument(os.str());
  }
  // The containing triangle's vertices, their one-ring and every vertex
  // connected to them within `radius` start at the metric length of the
  // straight segment from p: a front started from one triangle alone is
  // lopsided, and the first-order error it makes near the source carries
  // far. Over a few pixels the straight segment is the geodesic to second
  // order.
  const auto& T = sh.mesh.triangles();
  const auto& X = sh.mesh.vertices();
  // The region is a metric ball that spans `radius` px across its narrowest
  // direction: an anisotropic metric's front is an ellipse whose sharp ends
  // need as many pixels behind them as a round front.
  cv::Matx22d Gp;
  const bool have = sh.metric.evaluate(p, Gp);
  double reach = radius;  // in the metric's units
  if (have) {
    const double tr = Gp(0, 0) + Gp(1, 1), det = Gp(0, 0) * Gp(1, 1) - Gp(0, 1) * Gp(1, 0);
    const double lmax = 0.5 * tr + std::sqrt(std::max(0.0, 0.25 * tr * tr - det));
    reach = radius * std::sqrt(lmax);
  }
  auto within = [&](int w) {
    const cv::Vec2d e(X[w].x - p.x, X[w].y - p.y);
    if (std::hypot(e[0], e[1]) > 4.0 * radius) return false;  // a cap for extreme anisotropy
    return have ? std::sqrt(e.dot(Gp * e)) <= reach : std::hypot(e[0], e[1]) <= radius;
  };
  std::vector<int> seeds, frontier;
  std::vector<uint8_t>& seen = d.state;  // scratch: reset by solve()
  auto visit = [&](int v) {
    if (seen[v] == 9) return;
    seen[v] = 9;
    seeds.push_back(v);
    frontier.push_back(v);
  };
  for (int k = 0; k < 3; ++k) visit(T[loc.triangle][k]);
  for (size_t i = 0; i < frontier.size(); ++i) {
    const int v = frontier[i];
    const bool ring = i < 3;
    for (const int* it = sh.mesh.incidentBegin(v); it != sh.mesh.incidentEnd(v); ++it)
      for (int j = 0; j < 3; ++j) {
        const int w = T[*it][j];
        if (ring || within(w)) visit(w);
      }
  }
  // With a speed, one speed for the whole seeded ball, the source's
  // (interpolated in its triangle): the ball's distances stay a cone.
  double source_speed = 1.0;
  if (!d.scaled.empty()) {
    source_speed = 0.0;
    for (int k = 0; k < 3; ++k) {
      const int v = T[loc.triangle][k];
      const double w = std::sqrt(sh.g[v][0] / d.scaled[v][0]);  // scaled = G / W^2
      source_speed += loc.weights[k] * (std::isfinite(w) ? w : 0.0);
    }
    if (!(source_speed > 0.0)) throw InvalidArgument("fast marching: the speed is zero at the source point");
  }
  bool any = false;
  for (const int v : seeds) {
    seen[v] = detail::kFar;
    if (!sh.valid[v]) continue;
    double len = metricLength(sh.metric, std::vector<cv::Point2d>{p, X[v]});
    if (!std::isfinite(len)) {  // the segment leaves the metric's domain
      const cv::Vec2d e(X[v].x - p.x, X[v].y - p.y);
      const cv::Vec3d& g = sh.g[v];
      len = std::sqrt(g[0] * e[0] * e[0] + 2.0 * g[1] * e[0] * e[1] + g[2] * e[1] * e[1]);
    }
    if (!d.scaled.empty()) len /= source_speed;  // the local lengths in G / W^2
    d.source_vertices.emplace_back(v, len);
    any = true;
  }
  if (!any) throw InvalidArgument("fast marching: the metric is undefined at the source point");
  d.source_points.push_back(p);
  d.source_triangles.push_back(loc.triangle);
  d.solved = false;
}

void FastMarching::addSourcePolyline(cv::InputArray polyline) {
  const cv::Mat pts = detail::pointRows(polyline, 2, "fast marching: a polyline");
  if (pts.empty()) throw InvalidArgument("fast marching: empty source polyline");
  for (int i = 0; i < pts.rows; ++i) {
    const cv::Point2d a(pts.at<double>(i, 0), pts.at<double>(i, 1));
    if (i + 1 == pts.rows) {
      addSourcePoint(a);
      break;
    }
    const cv::Point2d b(pts.at<double>(i + 1, 0), pts.at<double>(i + 1, 1));
    const int n = std::max(1, static_cast<int>(std::ceil(2.0 * std::hypot(b.x - a.x, b.y - a.y))));
    for (int j = 0; j < n; ++j) addSourcePoint(a + (b - a) * (static_cast<double>(j) / n));
  }
}

void FastMarching::addBoundarySources() {
  for (int v : mesh().boundaryVertices()) addSourceVertex(v, 0.0);
}

FastMarchingSummary FastMarching::solve(const FastMarchingOptions& options) {
  FastMarchingData& d = *d_;
  const FastMarchingShared& sh = *d.shared;
  if (d.source_vertices.empty()) throw InvalidArgument("fast marching: no source");
  if (!(options.max_distance > 0.0)) throw InvalidArgument("fast marching: max_distance must be > 0");
  if (!(options.bucket_width >= 0.0) || !std::isfinite(options.bucket_width))
    throw InvalidArgument("fast marching: bucket_width must be >= 0 and finite");
  const auto t0 = std::chrono::steady_clock::now();
  const int nv = static_cast<int>(sh.mesh.vertexCount());
  std::fill(d.dist.begin(), d.dist.end(), kInf);
  // Vertices where the metric is undefined, or the speed zero, never take part.
  for (int v = 0; v < nv; ++v)
    d.state[v] = sh.valid[v] && (d.scaled.empty() || std::isfinite(d.scaled[v][0])) ? detail::kFar : detail::kInvalid;
  d.heap.clear();

  FastMarchingSummary summary;
  summary.vertices = nv;
  for (const auto& [v, d0] : d.source_vertices) {
    if (d.state[v] == detail::kInvalid) continue;
    if (d.dist[v] == kInf) ++summary.sources;
    if (d0 < d.dist[v]) {
      d.dist[v] = d0;
      d.state[v] = detail::kTrial;
      d.heap.push(v, d0);
    }
  }
  if (summary.sources == 0) throw InvalidArgument("fast marching: every source lies where the metric is undefined");

  // The target: its triangle's vertices and their one-ring, enough for the
  // gradients that backtracking from it reads.
  std::vector<int> target;
  if (options.target) {
    const MeshLocation loc = sh.mesh.locate(*options.target);
    if (!loc.inside()) throw InvalidArgument("fast marching: the target is outside the mesh");
    const cv::Vec3i& tri = sh.mesh.triangles()[loc.triangle];
    for (int k = 0; k < 3; ++k)
      for (const int* it = sh.mesh.incidentBegin(tri[k]); it != sh.mesh.incidentEnd(tri[k]); ++it)
        for (int j = 0; j < 3; ++j) target.push_back(sh.mesh.triangles()[*it][j]);
    std::sort(target.begin(), target.end());
    target.erase(std::unique(target.begin(), target.end()), target.end());
  }
  size_t target_left = 0;
  for (int v : target) target_left += d.state[v] != detail::kInvalid;
  if (!target.empty()) {
    d.target_flag.assign(nv, 0);
    for (int v : target) d.target_flag[v] = 1;
  }

  double* D = d.dist.data();
  uint8_t* S = d.state.data();
  const cv::Point2d* XP = sh.mesh.vertices().data();
  const cv::Vec3d* GP = d.metricData();
  const cv::Vec3i* TR = sh.triangles.data();
  const int32_t* CORNER = sh.corner.data();
  auto improve = [&](int x3, double best) {
    if (best < D[x3]) {  // NaN (zero speed) never wins
      D[x3] = best;
      S[x3] = detail::kTrial;
      d.heap.push(x3, best);
    }
  };
  // The update of x3 through its corner c (in triangle (x3; x1, x2)) once
  // v, one of x1, x2 or the corner's unfolding vertex, is accepted.
  auto cornerUpdate = [&](int c, int x3, int x1, int x2, int v, double best) {
    const int32_t r = CORNER[c];
    if (r == detail::kAcute) {
      const int other = v == x1 ? x2 : x1;
      if (S[other] == detail::kAccepted)
        best = std::min(best, detail::triangleUpdate(XP, GP, x3, x1, x2, D[x1], D[x2]));
    } else if (r >= 0) {
      // (x3; x1, r) and (x3; r, x2): those that hold v
      if (v != x2 && S[x1] == detail::kAccepted && S[r] == detail::kAccepted)
        best = std::min(best, detail::triangleUpdate(XP, GP, x3, x1, r, D[x1], D[r]));
      if (v != x1 && S[r] == detail::kAccepted && S[x2] == detail::kAccepted)
        best = std::min(best, detail::triangleUpdate(XP, GP, x3, r, x2, D[r], D[x2]));
    }
    return best;
  };
  while (!d.heap.empty()) {
    if (d.heap.topKey() > options.max_distance) {
      summary.reason = StopReason::MaxDistance;
      break;
    }
    const int v = d.heap.pop();
    S[v] = detail::kAccepted;
    ++summary.accepted;
    if (options.stop_when && options.stop_when(D[v])) {
      summary.reason = StopReason::Callback;
      break;
    }
    if (!target.empty() && d.target_flag[v] && --target_left == 0) {
      summary.reason = StopReason::TargetReached;
      break;
    }
    const double Dv = D[v];
    // The other two vertices of each triangle around v: their edge to v and
    // their corner in it.
    for (int32_t i = sh.incident_offset[v]; i < sh.incident_offset[v + 1]; ++i) {
      const int t = sh.incident[i];
      const cv::Vec3i& tri = TR[t];
      const int kv = tri[0] == v ? 0 : tri[1] == v ? 1 : 2;
      for (int j = 1; j < 3; ++j) {
        const int k = (kv + j) % 3;
        const int x3 = tri[k];
        if (S[x3] >= detail::kAccepted) continue;
        const cv::Vec3d m = (GP[x3] + GP[v]) * 0.5;
        const double ex = XP[v].x - XP[x3].x, ey = XP[v].y - XP[x3].y;
        double best = Dv + std::sqrt(m[0] * ex * ex + 2.0 * m[1] * ex * ey + m[2] * ey * ey);
        best = cornerUpdate(3 * t + k, x3, tri[(k + 1) % 3], tri[(k + 2) % 3], v, std::isnan(best) ? kInf : best);
        improve(x3, best);
      }
    }
    // Corners split through v, whose vertex x3 is no neighbour of v.
    for (int32_t i = sh.far_offset[v]; i < sh.far_offset[v + 1]; ++i) {
      const int c = sh.far[i], t = c / 3, k = c % 3;
      const cv::Vec3i& tri = TR[t];
      const int x3 = tri[k];
      if (S[x3] >= detail::kAccepted) continue;
      improve(x3, cornerUpdate(c, x3, tri[(k + 1) % 3], tri[(k + 2) % 3], v, kInf));
    }
  }
  // Only accepted vertices carry a final distance.
  d.heap.forEach([&](int32_t v) {
    D[v] = kInf;
    S[v] = detail::kFar;
  });
  d.heap.clear();
  summary.unreached = nv - summary.accepted;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // The per-vertex gradient, for backtracking: area-weighted mean of the
  // gradients of the incident triangles whose three distances are known.
  const auto& X = sh.mesh.vertices();
  const auto& T = sh.mesh.triangles();
  d.grad.assign(nv, cv::Vec2d(0, 0));
  std::vector<double> weight(nv, 0.0);
  for (int t = 0; t < static_cast<int>(T.size()); ++t) {
    const cv::Vec3i& tri = T[t];
    const double f0 = D[tri[0]], f1 = D[tri[1]], f2 = D[tri[2]];
    if (!std::isfinite(f0) || !std::isfinite(f1) || !std::isfinite(f2)) continue;
    const cv::Matx22d E(X[tri[1]].x - X[tri[0]].x, X[tri[1]].y - X[tri[0]].y,  //
                        X[tri[2]].x - X[tri[0]].x, X[tri[2]].y - X[tri[0]].y);
    const cv::Vec2d g = E.inv() * cv::Vec2d(f1 - f0, f2 - f0);
    const double a = sh.mesh.area(t);
    for (int k = 0; k < 3; ++k) {
      d.grad[tri[k]] += g * a;
      weight[tri[k]] += a;
    }
  }
  for (int v = 0; v < nv; ++v)
    if (weight[v] > 0.0) d.grad[v] *= 1.0 / weight[v];
  d.solved = true;
  return summary;
}

const std::vector<double>& FastMarching::distances() const { return d_->dist; }

double FastMarching::distanceAt(const cv::Point2d& p) const {
  return d_->mesh().interpolate(d_->dist, p);
}

cv::Mat FastMarching::raster(cv::Size size) const { return d_->mesh().rasterize(d_->dist, size); }

std::vector<cv::Point2d> FastMarching::backtrack(const cv::Point2d& start,
                                                 const BacktrackOptions& o) const {
  const FastMarchingData& d = *d_;
  if (!d.solved) throw InvalidArgument("backtrack: solve() first");
  if (!(o.step > 0.0 && o.step <= 2.0)) throw InvalidArgument("backtrack: step must be in (0, 2] px");
  const auto& T = d.mesh().triangles();
  const auto& X = d.mesh().vertices();
  const cv::Vec3d* G = d.shared->g.data();  // the direction is the same in G / W^2

  // The descent direction -G^{-1} grad D at p, unit length in pixels, with
  // the triangle it was read from; false outside or where D is unknown.
  auto direction = [&](const cv::Point2d& p, cv::Vec2d& dir, int& tri) {
    const MeshLocation loc = d.mesh().locate(p);
    if (!loc.inside()) return false;
    tri = loc.triangle;
    cv::Vec2d g(0, 0);
    cv::Matx22d M = cv::Matx22d::zeros();
    for (int k = 0; k < 3; ++k) {
      const int v = T[tri][k];
      if (!std::isfinite(d.dist[v])) return false;
      g += d.grad[v] * loc.weights[k];
      M += cv::Matx22d(G[v][0], G[v][1], G[v][1], G[v][2]) * loc.weights[k];
    }
    const cv::Vec2d m = -(M.inv() * g);
    const double n = std::hypot(m[0], m[1]);
    if (!(n > 0.0) || !std::isfinite(n)) return false;
    dir = m / n;
    return true;
  };
  // Vertex and boundary sources end the path when it reaches their
  // triangles; a point source when the path is within 2 px of it, in its
  // triangle, or in a triangle of its seeded ball: those vertices carry the
  // exact local distance (the straight segment's length), so the rest is the
  // straight segment. On a coarse mesh the interpolated distance inside the
  // ball can have a shallow valley the descent would zigzag in.
  std::vector<uint8_t> ball(d.dist.size(), 0);
  for (const auto& [v, d0] : d.source_vertices)
    if (!d.is_vertex_source[v]) ball[v] = 1;
  auto touchesSource = [&](int tri) {
    return d.is_vertex_source[T[tri][0]] || d.is_vertex_source[T[tri][1]] || d.is_vertex_source[T[tri][2]];
  };
  auto nearPointSource = [&](const cv::Point2d& p, int tri = -1) {
    if (tri >= 0 && ball[T[tri][0]] && ball[T[tri][1]] && ball[T[tri][2]]) return true;
    for (size_t i = 0; i < d.source_points.size(); ++i) {
      const cv::Point2d& s = d.source_points[i];
      if (tri >= 0 && tri == d.source_triangles[i]) return true;
      if (std::hypot(s.x - p.x, s.y - p.y) <= std::max(2.0, 4.0 * o.step)) return true;
    }
    return false;
  };
  auto finish = [&](std::vector<cv::Point2d>& path, int tri) {
    const cv::Point2d p = path.back();
    if (tri < 0) {  // at a point source: end exactly on the nearest one
      double best = kInf;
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
    int v = T[tri][0];
    for (int k = 1; k < 3; ++k)
      if (d.dist[T[tri][k]] < d.dist[v]) v = T[tri][k];
    path.push_back(X[v]);
  };

  // One step of h along the mesh boundary edge nearest to p, in the sense
  // the descent k points to; q inside the mesh, its direction kq and triangle.
  auto slide = [&](const cv::Point2d& p, int tri_p, const cv::Vec2d& k, double h, cv::Point2d& q, cv::Vec2d& kq,
                   int& tq) {
    if (tri_p < 0) return false;
    double best = kInf;
    cv::Vec2d tangent;
    cv::Point2d foot;
    // Boundary edges of the triangles around p's triangle.
    for (int c = 0; c < 3; ++c) {
      const int v = T[tri_p][c];
      for (const int* it = d.mesh().incidentBegin(v); it != d.mesh().incidentEnd(v); ++it)
        for (int e = 0; e < 3; ++e) {
          if (d.mesh().neighbour(*it, e) >= 0) continue;
          const cv::Point2d a = X[T[*it][e]], b = X[T[*it][(e + 1) % 3]];
          const cv::Point2d ab = b - a;
          const double len2 = ab.dot(ab);
          if (!(len2 > 0.0)) continue;
          const double t = std::clamp((p - a).dot(ab) / len2, 0.0, 1.0);
          const cv::Point2d f = a + ab * t;
          const double dist = std::hypot(p.x - f.x, p.y - f.y);
          if (dist < best) {
            best = dist;
            tangent = cv::Vec2d(ab.x, ab.y) * (1.0 / std::sqrt(len2));
            foot = f;
          }
        }
    }
    if (!(best < 2.0 * h + 1.0)) return false;  // not at the boundary: some other failure
    const double along = k.dot(tangent);
    if (std::abs(along) < 0.05) return false;  // straight into the boundary: a dead end
    if (along < 0.0) tangent = -tangent;
    for (double step = h; step > 1e-3; step *= 0.5) {
      // From the boundary point, a step along the edge and a hair inside.
      const cv::Point2d c = foot + cv::Point2d(tangent[0], tangent[1]) * step;
      const MeshLocation loc = d.mesh().locate(c);
      if (!loc.inside()) continue;
      q = c;
      tq = loc.triangle;
      int t2;
      if (!direction(q, kq, t2)) kq = tangent;
      return true;
    }
    return false;
  };

  std::ostringstream where;
  where << "(" << start.x << ", " << start.y << ")";
  std::vector<cv::Point2d> path{start};
  cv::Vec2d k1;
  int tri = -1;
  if (!direction(start, k1, tri)) {
    const MeshLocation loc = d.mesh().locate(start);
    if (!loc.inside()) throw GeodesicError("backtrack: the start " + where.str() + " is outside the mesh");
    if (nearPointSource(start, loc.triangle)) {  // on a source already
      finish(path, -1);
      return path;
    }
    if (touchesSource(loc.triangle)) {
      finish(path, loc.triangle);
      return path;
    }
    throw GeodesicError("backtrack: the start " + where.str() + " was not reached by the front");
  }
  double best = d.mesh().interpolate(d.dist, start);
  size_t since_progress = 0;
  cv::Point2d p = start;
  for (size_t step = 0; step < o.max_steps; ++step) {
    if (nearPointSource(p, tri)) {
      finish(path, -1);
      return path;
    }
    if (touchesSource(tri)) {
      finish(path, tri);
      return path;
    }
    // Heun's method; halve the step where it would leave the mesh.
    double h = o.step;
    cv::Point2d next;
    bool ok = false;
    for (int tries = 0; tries < 6 && !ok; ++tries, h *= 0.5) {
      const cv::Point2d pe(p.x + h * k1[0], p.y + h * k1[1]);
      cv::Vec2d k2;
      int t2;
      if (!direction(pe, k2, t2)) continue;
      cv::Vec2d k = k1 + k2;
      const double n = std::hypot(k[0], k[1]);
      if (n < 1e-12) continue;  // the two slopes cancel: a cusp of D
      k *= 1.0 / n;
      next = cv::Point2d(p.x + h * k[0], p.y + h * k[1]);
      cv::Vec2d kn;
      int tn;
      if (direction(next, kn, tn)) {
        ok = true;
        k1 = kn;
        tri = tn;
      } else {
        const MeshLocation loc = d.mesh().locate(next);
        if (loc.inside() && (touchesSource(loc.triangle) || nearPointSource(next, loc.triangle))) {
          path.push_back(next);
          finish(path, nearPointSource(next, loc.triangle) ? -1 : loc.triangle);
          return path;
        }
      }
    }
    if (!ok) {
      // A shortest path hugs the boundary where an obstacle is in its way:
      // the descent points out of the mesh, so slide along the boundary.
      cv::Point2d q;
      cv::Vec2d kq;
      int tq = -1;
      if (slide(p, tri, k1, o.step, q, kq, tq)) {
        ok = true;
        next = q;
        k1 = kq;
        tri = tq;
      }
    }
    if (!ok)
      throw GeodesicError("backtrack from " + where.str() +
                          ": the geodesic leaves the mesh or the reached region near (" +
                          std::to_string(p.x) + ", " + std::to_string(p.y) + ")");
    p = next;
    path.push_back(p);
    const double D = d.mesh().interpolate(d.dist, p);
    if (D < best - 1e-12) {
      best = D;
      since_progress = 0;
    } else if (++since_progress > 64) {
      throw GeodesicError("backtrack from " + where.str() + ": the distance stopped decreasing near (" +
                          std::to_string(p.x) + ", " + std::to_string(p.y) + ")");
    }
  }
  throw GeodesicError("backtrack from " + where.str() + ": no source within " +
                      std::to_string(o.max_steps) + " steps");
}

std::vector<double> fastMarchingDistance(const TriangleMesh& mesh, const MetricField& metric,
                                         const std::vector<cv::Point2d>& sources,
                                         const FastMarchingOptions& options,
                                         FastMarchingSummary* summary) {
  FastMarching fm(mesh, metric);
  for (const cv::Point2d& s : sources) fm.addSourcePoint(s);
  const FastMarchingSummary s = fm.solve(options);
  if (summary) *summary = s;
  return fm.distances();
}

}  // namespace catageo
