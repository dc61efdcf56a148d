// SPDX-License-Identifier: GPL-3.0-or-later
//
// Kimmel–Sethian fast marching on triangle meshes (docs/algorithm.md section 5).
#include <catageo/eikonal.hpp>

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

// A triangle update of vertex x3 from its base vertices a (x1) and b (x2).
struct VirtualTriangle {
  int a, b;
};

// The vertex x3 that depends on vertex v, and the metric length of the
// edge x3-v (+inf when v is only a base vertex of an unfolded triangle).
struct Dependent {
  int x3;
  double edge;
};

enum : uint8_t { kFar = 0, kTrial = 1, kAccepted = 2, kInvalid = 3 };

// Marks a dependent's triangle update in which the accepted vertex is x1.
constexpr int kVIsFirst = 1 << 30;

struct FastMarchingData {
  TriangleMesh mesh;
  MetricField metric;
  std::vector<cv::Matx22d> vmetric;
  std::vector<cv::Vec3d> g;        // the same metric as (g11, g12, g22), for the march
  std::vector<uint8_t> valid;
  std::vector<int> dep_offset;     // CSR: vertex v -> its dependents
  std::vector<Dependent> dep;
  std::vector<int> dep_vt_offset;  // CSR: dependent entry -> triangle updates
  std::vector<int> dep_vt;         // the other base vertex, top bit set when v is x1
  FastMarchingSetup setup;

  std::vector<std::pair<int, double>> source_vertices;
  std::vector<cv::Point2d> source_points;
  std::vector<double> dist;
  std::vector<uint8_t> state;
  std::vector<uint8_t> is_source;         // initialised by any source
  std::vector<uint8_t> is_vertex_source;  // by addSourceVertex or addBoundarySources
  std::vector<int> vertex_sources;
  std::vector<cv::Vec2d> grad;  // per-vertex gradient of the last solution
  VertexHeap<double> heap;
  bool solved = false;

  FastMarchingData(const TriangleMesh& m, const MetricField& g) : mesh(m), metric(g) {}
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
using detail::kInf;

FastMarching::FastMarching(const TriangleMesh& mesh, const MetricField& metric)
    : d_(std::make_unique<FastMarchingData>(mesh, metric)) {
  const auto t0 = std::chrono::steady_clock::now();
  if (mesh.empty()) throw InvalidArgument("fast marching: the mesh is empty");
  FastMarchingData& d = *d_;
  const auto& X = d.mesh.vertices();
  const auto& T = d.mesh.triangles();
  const int nv = static_cast<int>(X.size());
  d.vmetric.resize(nv);
  d.g.resize(nv);
  d.valid.assign(nv, 0);
  for (int v = 0; v < nv; ++v) {
    cv::Matx22d G;
    if (metric.evaluate(X[v], G) && std::isfinite(G(0, 0)) && std::isfinite(G(0, 1)) &&
        std::isfinite(G(1, 1)) && G(0, 0) > 0 && G(0, 0) * G(1, 1) - G(0, 1) * G(1, 0) > 0) {
      d.vmetric[v] = G;
      d.g[v] = cv::Vec3d(G(0, 0), 0.5 * (G(0, 1) + G(1, 0)), G(1, 1));
      d.valid[v] = 1;
    } else {
      ++d.setup.invalid_vertices;
    }
  }

  // Virtual triangles (x3; a, b): the corners of the faces, obtuse ones
  // split by unfolding, and the mesh's extra stencil triangles. Flat arrays
  // grouped by counting sort: a vector per vertex costs more than the march.
  struct Corner {
    int x3, a, b;
  };
  std::vector<Corner> corners;
  corners.reserve(3 * (T.size() + d.mesh.stencilTriangles().size()));
  auto corner = [&](const cv::Vec3i& t, int k, int face) {
    const int x3 = t[k], x1 = t[(k + 1) % 3], x2 = t[(k + 2) % 3];
    if (!d.valid[x3] || !d.valid[x1] || !d.valid[x2]) return;
    const cv::Matx22d M = (d.vmetric[x3] + d.vmetric[x1] + d.vmetric[x2]) * (1.0 / 3.0);
    const cv::Vec2d e1(X[x1].x - X[x3].x, X[x1].y - X[x3].y);
    const cv::Vec2d e2(X[x2].x - X[x3].x, X[x2].y - X[x3].y);
    if (e1.dot(M * e2) >= 0.0) {
      corners.push_back({x3, x1, x2});
      return;
    }
    if (face < 0) return;  // an obtuse stencil triangle adds nothing
    ++d.setup.obtuse_angles;
    const int r = detail::unfold(d.mesh, d.valid, face, x3, x1, x2, M);
    if (r < 0) {
      ++d.setup.unsplit;  // the edge updates still apply
      return;
    }
    ++d.setup.unfolded;
    corners.push_back({x3, x1, r});
    corners.push_back({x3, r, x2});
  };
  for (int f = 0; f < static_cast<int>(T.size()); ++f)
    for (int k = 0; k < 3; ++k) corner(T[f], k, f);
  for (const cv::Vec3i& t : d.mesh.stencilTriangles())
    for (int k = 0; k < 3; ++k) corner(t, k, -1);

  // Group by x3 (counting sort).
  std::vector<int> offset(nv + 1, 0);
  for (const Corner& c : corners) ++offset[c.x3 + 1];
  for (int v = 0; v < nv; ++v) offset[v + 1] += offset[v];
  std::vector<Corner> grouped(corners.size());
  {
    std::vector<int> fill(offset.begin(), offset.end() - 1);
    for (const Corner& c : corners) grouped[fill[c.x3]++] = c;
  }
  std::vector<Corner>().swap(corners);

  // A triangle whose angle at x3 is split by two others through a vertex c,
  // (x3; a, c) and (x3; c, b), adds nothing the finer pair does not: the
  // pixel grid keeps its eight 45-degree triangles per vertex.
  std::vector<Corner> kept;
  kept.reserve(grouped.size());
  for (int x3 = 0; x3 < nv; ++x3) {
    const Corner* begin = grouped.data() + offset[x3];
    const Corner* end = grouped.data() + offset[x3 + 1];
    for (const Corner* t = begin; t != end; ++t) {
      bool split = false;
      for (const Corner* u = begin; u != end && !split; ++u) {
        if (u->a != t->a || u->b == t->b) continue;
        for (const Corner* w = begin; w != end; ++w)
          if (w->a == u->b && w->b == t->b) {
            split = true;
            break;
          }
      }
      if (split)
        ++d.setup.redundant;
      else
        kept.push_back(*t);
    }
  }
  std::vector<Corner>().swap(grouped);
  d.setup.virtual_triangles = kept.size();

  // Dependents: x3 depends on v when v is a mesh neighbour of x3 or a base
  // vertex of one of x3's virtual triangles. Each (v, x3) entry lists the
  // virtual triangles of x3 that have v as a base vertex: accepting v can
  // only improve x3 through those, so the march touches nothing else.
  using detail::kVIsFirst;
  struct Link {
    int v, x3, code;  // code: the other base vertex (| kVIsFirst when v is x1), or -1 for an edge
    double edge;
  };
  std::vector<Link> links;
  links.reserve(2 * kept.size() + 6 * (T.size() + d.mesh.stencilTriangles().size()));
  auto addEdges = [&](const cv::Vec3i& t) {
    for (int k = 0; k < 3; ++k) {
      const int x3 = t[k];
      if (!d.valid[x3]) continue;
      for (int j = 1; j < 3; ++j) {
        const int v = t[(k + j) % 3];
        if (!d.valid[v]) continue;
        const cv::Matx22d M = (d.vmetric[x3] + d.vmetric[v]) * 0.5;
        const cv::Vec2d e(X[v].x - X[x3].x, X[v].y - X[x3].y);
        links.push_back({v, x3, -1, std::sqrt(e.dot(M * e))});
      }
    }
  };
  for (const cv::Vec3i& t : T) addEdges(t);
  for (const cv::Vec3i& t : d.mesh.stencilTriangles()) addEdges(t);
  for (const Corner& c : kept) {
    links.push_back({c.a, c.x3, c.b | kVIsFirst, kInf});
    links.push_back({c.b, c.x3, c.a, kInf});
  }
  std::vector<Corner>().swap(kept);
  // Group by v (counting sort), then by x3 within each v.
  std::fill(offset.begin(), offset.end(), 0);
  for (const Link& l : links) ++offset[l.v + 1];
  for (int v = 0; v < nv; ++v) offset[v + 1] += offset[v];
  std::vector<Link> byv(links.size());
  {
    std::vector<int> fill(offset.begin(), offset.end() - 1);
    for (const Link& l : links) byv[fill[l.v]++] = l;
  }
  std::vector<Link>().swap(links);
  // Per v, one dependent entry per distinct x3, found with a scratch slot
  // per vertex (sorting the links cost a third of the set-up).
  d.dep_offset.assign(nv + 1, 0);
  d.dep.clear();
  d.dep_vt.clear();
  d.dep_vt_offset.assign(1, 0);
  d.dep_vt.reserve(byv.size());
  std::vector<int> slot(nv, -1), count;
  for (int v = 0; v < nv; ++v) {
    const Link* begin = byv.data() + offset[v];
    const Link* end = byv.data() + offset[v + 1];
    const int first = static_cast<int>(d.dep.size());
    count.clear();
    for (const Link* l = begin; l != end; ++l) {
      int& k = slot[l->x3];
      if (k < 0) {
        k = static_cast<int>(d.dep.size());
        d.dep.push_back({l->x3, kInf});
        count.push_back(0);
      }
      if (l->code < 0)
        d.dep[k].edge = std::min(d.dep[k].edge, l->edge);
      else
        ++count[k - first];
    }
    // Triangle updates laid out contiguously per entry.
    std::vector<int> fill(count.size());
    for (size_t i = 0; i < count.size(); ++i) {
      fill[i] = d.dep_vt_offset.back();
      d.dep_vt_offset.push_back(fill[i] + count[i]);
    }
    d.dep_vt.resize(d.dep_vt_offset.back());
    for (const Link* l = begin; l != end; ++l) {
      if (l->code >= 0) d.dep_vt[fill[slot[l->x3] - first]++] = l->code;
    }
    for (const Link* l = begin; l != end; ++l) slot[l->x3] = -1;
    d.dep_offset[v + 1] = static_cast<int>(d.dep.size());
  }

  d.dist.assign(nv, kInf);
  d.state.assign(nv, detail::kFar);
  d.is_source.assign(nv, 0);
  d.is_vertex_source.assign(nv, 0);
  d.setup.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

FastMarching::~FastMarching() = default;
FastMarching::FastMarching(FastMarching&&) noexcept = default;
FastMarching& FastMarching::operator=(FastMarching&&) noexcept = default;

const TriangleMesh& FastMarching::mesh() const { return d_->mesh; }
const FastMarchingSetup& FastMarching::setup() const { return d_->setup; }

void FastMarching::clearSources() {
  d_->source_vertices.clear();
  d_->source_points.clear();
  d_->vertex_sources.clear();
  d_->solved = false;
}

void FastMarching::addSourceVertex(int v, double d0) {
  if (v < 0 || v >= static_cast<int>(d_->mesh.vertexCount()))
    throw InvalidArgument("fast marching: source vertex index out of range");
  if (!(d0 >= 0.0) || !std::isfinite(d0))
    throw InvalidArgument("fast marching: a source's initial distance must be finite and >= 0");
  d_->source_vertices.emplace_back(v, d0);
  d_->vertex_sources.push_back(v);
  d_->solved = false;
}

void FastMarching::addSourcePoint(const cv::Point2d& p, double radius) {
  FastMarchingData& d = *d_;
  if (!(radius >= 0.0) || !std::isfinite(radius))
    throw InvalidArgument("fast marching: a point source's radius must be finite and >= 0");
  const MeshLocation loc = d.mesh.locate(p);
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
  const auto& T = d.mesh.triangles();
  const auto& X = d.mesh.vertices();
  // The region is a metric ball that spans `radius` px across its narrowest
  // direction: an anisotropic metric's front is an ellipse whose sharp ends
  // need as many pixels behind them as a round front.
  cv::Matx22d Gp;
  const bool have = d.metric.evaluate(p, Gp);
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
    for (const int* it = d.mesh.incidentBegin(v); it != d.mesh.incidentEnd(v); ++it)
      for (int j = 0; j < 3; ++j) {
        const int w = T[*it][j];
        if (ring || within(w)) visit(w);
      }
  }
  bool any = false;
  for (const int v : seeds) {
    seen[v] = detail::kFar;
    if (!d.valid[v]) continue;
    double len = metricLength(d.metric, std::vector<cv::Point2d>{p, X[v]});
    if (!std::isfinite(len)) {  // the segment leaves the metric's domain
      const cv::Vec2d e(X[v].x - p.x, X[v].y - p.y);
      len = std::sqrt(e.dot(d.vmetric[v] * e));
    }
    d.source_vertices.emplace_back(v, len);
    any = true;
  }
  if (!any) throw InvalidArgument("fast marching: the metric is undefined at the source point");
  d.source_points.push_back(p);
  d.solved = false;
}

void FastMarching::addSourcePolyline(cv::InputArray polyline) {
  cv::Mat pts = polyline.getMat();
  if (pts.empty()) throw InvalidArgument("fast marching: empty source polyline");
  if (pts.channels() == 2) pts = (pts.isContinuous() ? pts : pts.clone()).reshape(1, static_cast<int>(pts.total()));
  if (pts.cols != 2) throw InvalidArgument("fast marching: a polyline is N x 2 points");
  pts.convertTo(pts, CV_64F);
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
  const std::vector<int> b = d_->mesh.boundaryVertices();
  for (int v : b) {
    d_->source_vertices.emplace_back(v, 0.0);
    d_->vertex_sources.push_back(v);
  }
  d_->solved = false;
}

FastMarchingSummary FastMarching::solve(const FastMarchingOptions& options) {
  FastMarchingData& d = *d_;
  if (d.source_vertices.empty()) throw InvalidArgument("fast marching: no source");
  if (!(options.max_distance > 0.0)) throw InvalidArgument("fast marching: max_distance must be > 0");
  const auto t0 = std::chrono::steady_clock::now();
  const int nv = static_cast<int>(d.mesh.vertexCount());
  std::fill(d.dist.begin(), d.dist.end(), kInf);
  for (int v = 0; v < nv; ++v) d.state[v] = d.valid[v] ? detail::kFar : detail::kInvalid;
  std::fill(d.is_source.begin(), d.is_source.end(), 0);
  std::fill(d.is_vertex_source.begin(), d.is_vertex_source.end(), 0);
  for (int v : d.vertex_sources) d.is_vertex_source[v] = 1;
  d.heap.reset(nv);

  FastMarchingSummary summary;
  summary.vertices = nv;
  for (const auto& [v, d0] : d.source_vertices) {
    if (d.state[v] == detail::kInvalid) continue;
    if (!d.is_source[v]) ++summary.sources;
    d.is_source[v] = 1;
    if (d0 < d.dist[v]) {
      d.dist[v] = d0;
      d.state[v] = detail::kTrial;
      d.heap.push(v, d.dist[v]);
    }
  }
  if (summary.sources == 0) throw InvalidArgument("fast marching: every source lies where the metric is undefined");

  cv::Vec3i target(-1, -1, -1);
  if (options.target) {
    const MeshLocation loc = d.mesh.locate(*options.target);
    if (!loc.inside()) throw InvalidArgument("fast marching: the target is outside the mesh");
    target = d.mesh.triangles()[loc.triangle];
  }

  std::vector<double>& D = d.dist;
  std::vector<uint8_t>& S = d.state;
  const cv::Point2d* XP = d.mesh.vertices().data();
  const cv::Vec3d* GP = d.g.data();
  while (!d.heap.empty()) {
    const int v = d.heap.pop();
    if (D[v] > options.max_distance) {
      summary.reason = StopReason::MaxDistance;
      break;
    }
    S[v] = detail::kAccepted;
    ++summary.accepted;
    if (options.stop_when && options.stop_when(D[v])) {
      summary.reason = StopReason::Callback;
      break;
    }
    if (target[0] >= 0 && S[target[0]] == detail::kAccepted && S[target[1]] == detail::kAccepted &&
        S[target[2]] == detail::kAccepted) {
      summary.reason = StopReason::TargetReached;
      break;
    }
    const double Dv = D[v];
    for (int i = d.dep_offset[v]; i < d.dep_offset[v + 1]; ++i) {
      const int x3 = d.dep[i].x3;
      if (S[x3] >= detail::kAccepted) continue;
      double best = std::min(D[x3], Dv + d.dep[i].edge);
      // Only the triangles with v as a base vertex can improve x3 now.
      for (int j = d.dep_vt_offset[i]; j < d.dep_vt_offset[i + 1]; ++j) {
        const int code = d.dep_vt[j];
        const int other = code & (detail::kVIsFirst - 1);
        if (S[other] != detail::kAccepted) continue;
        const double u = (code & detail::kVIsFirst)
                             ? detail::triangleUpdate(XP, GP, x3, v, other, Dv, D[other])
                             : detail::triangleUpdate(XP, GP, x3, other, v, D[other], Dv);
        best = std::min(best, u);
      }
      if (best < D[x3]) {
        D[x3] = best;
        S[x3] = detail::kTrial;
        d.heap.push(x3, best);
      }
    }
  }
  // Only accepted vertices carry a final distance.
  for (int v = 0; v < nv; ++v)
    if (S[v] != detail::kAccepted) D[v] = kInf;
  summary.unreached = nv - summary.accepted;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // The per-vertex gradient, for backtracking: area-weighted mean of the
  // gradients of the incident triangles whose three distances are known.
  const auto& X = d.mesh.vertices();
  const auto& T = d.mesh.triangles();
  d.grad.assign(nv, cv::Vec2d(0, 0));
  std::vector<double> weight(nv, 0.0);
  for (int t = 0; t < static_cast<int>(T.size()); ++t) {
    const cv::Vec3i& tri = T[t];
    const double f0 = D[tri[0]], f1 = D[tri[1]], f2 = D[tri[2]];
    if (!std::isfinite(f0) || !std::isfinite(f1) || !std::isfinite(f2)) continue;
    const cv::Matx22d E(X[tri[1]].x - X[tri[0]].x, X[tri[1]].y - X[tri[0]].y,  //
                        X[tri[2]].x - X[tri[0]].x, X[tri[2]].y - X[tri[0]].y);
    const cv::Vec2d g = E.inv() * cv::Vec2d(f1 - f0, f2 - f0);
    const double a = d.mesh.area(t);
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
  return d_->mesh.interpolate(d_->dist, p);
}

cv::Mat FastMarching::raster(cv::Size size) const { return d_->mesh.rasterize(d_->dist, size); }

std::vector<cv::Point2d> FastMarching::backtrack(const cv::Point2d& start,
                                                 const BacktrackOptions& o) const {
  const FastMarchingData& d = *d_;
  if (!d.solved) throw InvalidArgument("backtrack: solve() first");
  if (!(o.step > 0.0 && o.step <= 2.0)) throw InvalidArgument("backtrack: step must be in (0, 2] px");
  const auto& T = d.mesh.triangles();
  const auto& X = d.mesh.vertices();

  // The descent direction -G^{-1} grad D at p, unit length in pixels, with
  // the triangle it was read from; false outside or where D is unknown.
  auto direction = [&](const cv::Point2d& p, cv::Vec2d& dir, int& tri) {
    const MeshLocation loc = d.mesh.locate(p);
    if (!loc.inside()) return false;
    tri = loc.triangle;
    cv::Vec2d g(0, 0);
    cv::Matx22d M = cv::Matx22d::zeros();
    for (int k = 0; k < 3; ++k) {
      const int v = T[tri][k];
      if (!std::isfinite(d.dist[v])) return false;
      g += d.grad[v] * loc.weights[k];
      M += d.vmetric[v] * loc.weights[k];
    }
    const cv::Vec2d m = -(M.inv() * g);
    const double n = std::hypot(m[0], m[1]);
    if (!(n > 0.0) || !std::isfinite(n)) return false;
    dir = m / n;
    return true;
  };
  // Vertex and boundary sources end the path when it reaches their
  // triangles; a point source when the path is within 2 px of it (the
  // vertices it seeds carry exact local distances, so the descent goes on
  // through them).
  auto touchesSource = [&](int tri) {
    return d.is_vertex_source[T[tri][0]] || d.is_vertex_source[T[tri][1]] || d.is_vertex_source[T[tri][2]];
  };
  auto nearPointSource = [&](const cv::Point2d& p) {
    for (const cv::Point2d& s : d.source_points)
      if (std::hypot(s.x - p.x, s.y - p.y) <= std::max(2.0, 4.0 * o.step)) return true;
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

  std::ostringstream where;
  where << "(" << start.x << ", " << start.y << ")";
  std::vector<cv::Point2d> path{start};
  cv::Vec2d k1;
  int tri = -1;
  if (!direction(start, k1, tri)) {
    const MeshLocation loc = d.mesh.locate(start);
    if (!loc.inside()) throw GeodesicError("backtrack: the start " + where.str() + " is outside the mesh");
    if (nearPointSource(start)) {  // on a source already
      finish(path, -1);
      return path;
    }
    if (touchesSource(loc.triangle)) {
      finish(path, loc.triangle);
      return path;
    }
    throw GeodesicError("backtrack: the start " + where.str() + " was not reached by the front");
  }
  double best = d.mesh.interpolate(d.dist, start);
  size_t since_progress = 0;
  cv::Point2d p = start;
  for (size_t step = 0; step < o.max_steps; ++step) {
    if (nearPointSource(p)) {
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
        const MeshLocation loc = d.mesh.locate(next);
        if (loc.inside() && (touchesSource(loc.triangle) || nearPointSource(next))) {
          path.push_back(next);
          finish(path, nearPointSource(next) ? -1 : loc.triangle);
          return path;
        }
      }
    }
    if (!ok)
      throw GeodesicError("backtrack from " + where.str() +
                          ": the geodesic leaves the mesh or the reached region near (" +
                          std::to_string(p.x) + ", " + std::to_string(p.y) + ")");
    p = next;
    path.push_back(p);
    const double D = d.mesh.interpolate(d.dist, p);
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
