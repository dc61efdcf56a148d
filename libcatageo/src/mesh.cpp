// SPDX-License-Identifier: GPL-3.0-or-later
#include <catageo/error.hpp>
#include <catageo/mesh.hpp>

#include "limits.hpp"
#include "mesh_access.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace catageo {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double cross(const cv::Point2d& a, const cv::Point2d& b, const cv::Point2d& c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

// Barycentric weights of p in (a, b, c); false when p is outside by more
// than tol (relative to the triangle's size).
bool barycentric(const cv::Point2d& a, const cv::Point2d& b, const cv::Point2d& c,
                 const cv::Point2d& p, cv::Vec3d& w, double tol) {
  const double area = cross(a, b, c);
  if (!(area > 0.0)) return false;
  w[0] = cross(p, b, c) / area;
  w[1] = cross(a, p, c) / area;
  w[2] = 1.0 - w[0] - w[1];
  return w[0] >= -tol && w[1] >= -tol && w[2] >= -tol;
}

}  // namespace

TriangleMesh::TriangleMesh(std::vector<cv::Point2d> vertices, std::vector<cv::Vec3i> triangles)
    : TriangleMesh(std::move(vertices), std::move(triangles), {}) {}

TriangleMesh::TriangleMesh(std::vector<cv::Point2d> vertices, std::vector<cv::Vec3i> triangles,
                           std::vector<cv::Vec3i> stencil)
    : vertices_(std::move(vertices)), triangles_(std::move(triangles)), stencil_(std::move(stencil)) {
  const int n = static_cast<int>(vertices_.size());
  for (const cv::Point2d& p : vertices_)
    if (!std::isfinite(p.x) || !std::isfinite(p.y))
      throw InvalidArgument("mesh: vertex coordinates must be finite");
  for (std::vector<cv::Vec3i>* list : {&triangles_, &stencil_})
  for (cv::Vec3i& t : *list) {
    for (int k = 0; k < 3; ++k)
      if (t[k] < 0 || t[k] >= n) throw InvalidArgument("mesh: triangle vertex index out of range");
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
      throw InvalidArgument("mesh: triangle with a repeated vertex");
    const double a = cross(vertices_[t[0]], vertices_[t[1]], vertices_[t[2]]);
    if (a == 0.0) throw InvalidArgument("mesh: degenerate (zero-area) triangle");
    if (a < 0.0) std::swap(t[1], t[2]);
  }
  buildTopology();
  buildLocator();
}

void TriangleMesh::buildTopology() {
  const int nv = static_cast<int>(vertices_.size());
  const int nt = static_cast<int>(triangles_.size());
  incident_offset_.assign(nv + 1, 0);
  for (const cv::Vec3i& t : triangles_)
    for (int k = 0; k < 3; ++k) ++incident_offset_[t[k] + 1];
  for (int v = 0; v < nv; ++v) incident_offset_[v + 1] += incident_offset_[v];
  incident_.resize(incident_offset_[nv]);
  std::vector<int> fill(incident_offset_.begin(), incident_offset_.end() - 1);
  for (int i = 0; i < nt; ++i)
    for (int k = 0; k < 3; ++k) incident_[fill[triangles_[i][k]]++] = i;

  boundary_.assign(nv, 0);
  if (neighbours_.size() == 3 * static_cast<size_t>(nt)) {  // given with the triangles
    for (int i = 0; i < 3 * nt; ++i)
      if (neighbours_[i] < 0) boundary_[triangles_[i / 3][i % 3]] = boundary_[triangles_[i / 3][(i % 3 + 1) % 3]] = 1;
    return;
  }
  // The neighbour across edge (a, b): the other triangle incident to a that
  // also holds b. Vertex degrees are small, so this is linear in practice.
  neighbours_.assign(3 * nt, -1);
  for (int i = 0; i < nt; ++i) {
    for (int e = 0; e < 3; ++e) {
      const int a = triangles_[i][e], b = triangles_[i][(e + 1) % 3];
      int found = -1, count = 0;
      for (const int* it = incidentBegin(a); it != incidentEnd(a); ++it) {
        if (*it == i) continue;
        const cv::Vec3i& o = triangles_[*it];
        if (o[0] == b || o[1] == b || o[2] == b) {
          found = *it;
          ++count;
        }
      }
      if (count > 1) throw InvalidArgument("mesh: an edge is shared by more than two triangles");
      neighbours_[3 * i + e] = found;
      if (found < 0) boundary_[a] = boundary_[b] = 1;
    }
  }
}

namespace detail {

TriangleMesh TriangleMeshAccess::fromTriangulation(std::vector<cv::Point2d> vertices, std::vector<cv::Vec3i> triangles,
                                                   std::vector<int> neighbours) {
  bool counter_clockwise = neighbours.size() == 3 * triangles.size();
  for (size_t i = 0; i < triangles.size() && counter_clockwise; ++i)
    counter_clockwise = cross(vertices[triangles[i][0]], vertices[triangles[i][1]], vertices[triangles[i][2]]) > 0.0;
  if (!counter_clockwise) return TriangleMesh(std::move(vertices), std::move(triangles));
  TriangleMesh m;
  m.vertices_ = std::move(vertices);
  m.triangles_ = std::move(triangles);
  m.neighbours_ = std::move(neighbours);
  m.buildTopology();
  m.buildLocator();
  return m;
}

}  // namespace detail

void TriangleMesh::buildLocator() {
  bucket_offset_.clear();
  bucket_.clear();
  grid_cols_ = grid_rows_ = 0;
  if (triangles_.empty()) return;
  double minx = INFINITY, miny = INFINITY, maxx = -INFINITY, maxy = -INFINITY, area = 0.0;
  for (const cv::Point2d& p : vertices_) {
    minx = std::min(minx, p.x);
    miny = std::min(miny, p.y);
    maxx = std::max(maxx, p.x);
    maxy = std::max(maxy, p.y);
  }
  for (int t = 0; t < static_cast<int>(triangles_.size()); ++t) area += this->area(t);
  // About two triangles per cell.
  grid_cell_ = std::max(0.5, std::sqrt(2.0 * area / triangles_.size()));
  grid_origin_ = cv::Point2d(minx, miny);
  grid_cols_ = static_cast<int>((maxx - minx) / grid_cell_) + 1;
  grid_rows_ = static_cast<int>((maxy - miny) / grid_cell_) + 1;
  const size_t cells = static_cast<size_t>(grid_cols_) * grid_rows_;
  auto cellRange = [&](const cv::Vec3i& t, int& c0, int& c1, int& r0, int& r1) {
    const cv::Point2d &a = vertices_[t[0]], &b = vertices_[t[1]], &c = vertices_[t[2]];
    c0 = static_cast<int>((std::min({a.x, b.x, c.x}) - minx) / grid_cell_);
    c1 = static_cast<int>((std::max({a.x, b.x, c.x}) - minx) / grid_cell_);
    r0 = static_cast<int>((std::min({a.y, b.y, c.y}) - miny) / grid_cell_);
    r1 = static_cast<int>((std::max({a.y, b.y, c.y}) - miny) / grid_cell_);
  };
  bucket_offset_.assign(cells + 1, 0);
  for (const cv::Vec3i& t : triangles_) {
    int c0, c1, r0, r1;
    cellRange(t, c0, c1, r0, r1);
    for (int r = r0; r <= r1; ++r)
      for (int c = c0; c <= c1; ++c) ++bucket_offset_[static_cast<size_t>(r) * grid_cols_ + c + 1];
  }
  for (size_t i = 0; i < cells; ++i) bucket_offset_[i + 1] += bucket_offset_[i];
  bucket_.resize(bucket_offset_[cells]);
  std::vector<int> fill(bucket_offset_.begin(), bucket_offset_.end() - 1);
  for (int i = 0; i < static_cast<int>(triangles_.size()); ++i) {
    int c0, c1, r0, r1;
    cellRange(triangles_[i], c0, c1, r0, r1);
    for (int r = r0; r <= r1; ++r)
      for (int c = c0; c <= c1; ++c) bucket_[fill[static_cast<size_t>(r) * grid_cols_ + c]++] = i;
  }
}

std::vector<int> TriangleMesh::boundaryVertices() const {
  std::vector<int> out;
  for (int v = 0; v < static_cast<int>(boundary_.size()); ++v)
    if (boundary_[v]) out.push_back(v);
  return out;
}

double TriangleMesh::area(int t) const {
  const cv::Vec3i& v = triangles_[t];
  return 0.5 * cross(vertices_[v[0]], vertices_[v[1]], vertices_[v[2]]);
}

MeshLocation TriangleMesh::locate(const cv::Point2d& p) const {
  MeshLocation loc;
  if (grid_cols_ == 0 || !std::isfinite(p.x) || !std::isfinite(p.y)) return loc;
  const double fx = (p.x - grid_origin_.x) / grid_cell_, fy = (p.y - grid_origin_.y) / grid_cell_;
  const double eps = 1e-9 / grid_cell_;
  // Points on the outer edge of the grid belong to the last cell.
  const int c = static_cast<int>(std::floor(fx + (fx < 0 && fx > -eps ? eps : 0.0)));
  const int r = static_cast<int>(std::floor(fy + (fy < 0 && fy > -eps ? eps : 0.0)));
  if (c < 0 || r < 0 || c > grid_cols_ || r > grid_rows_) return loc;
  const int cc = std::min(c, grid_cols_ - 1), rr = std::min(r, grid_rows_ - 1);
  const size_t cell = static_cast<size_t>(rr) * grid_cols_ + cc;
  double best = -INFINITY;
  for (int i = bucket_offset_[cell]; i < bucket_offset_[cell + 1]; ++i) {
    const cv::Vec3i& t = triangles_[bucket_[i]];
    cv::Vec3d w;
    if (barycentric(vertices_[t[0]], vertices_[t[1]], vertices_[t[2]], p, w, 1e-9)) {
      const double m = std::min({w[0], w[1], w[2]});
      if (m > best) {  // the triangle p is most inside of
        best = m;
        loc.triangle = bucket_[i];
        loc.weights = w;
        if (m >= 0.0) break;
      }
    }
  }
  return loc;
}

double TriangleMesh::interpolate(const std::vector<double>& values, const cv::Point2d& p) const {
  if (values.size() != vertices_.size())
    throw InvalidArgument("mesh: a per-vertex field must have one value per vertex");
  const MeshLocation loc = locate(p);
  if (!loc.inside()) return kNaN;
  const cv::Vec3i& t = triangles_[loc.triangle];
  double s = 0.0;
  for (int k = 0; k < 3; ++k) {
    if (loc.weights[k] == 0.0) continue;
    if (!std::isfinite(values[t[k]])) return kNaN;
    s += loc.weights[k] * values[t[k]];
  }
  return s;
}

cv::Mat TriangleMesh::rasterize(const std::vector<double>& values, cv::Size size) const {
  if (values.size() != vertices_.size())
    throw InvalidArgument("mesh: a per-vertex field must have one value per vertex");
  cv::Mat out(size, CV_32F, cv::Scalar(kNaN));
  for (const cv::Vec3i& t : triangles_) {
    const cv::Point2d &a = vertices_[t[0]], &b = vertices_[t[1]], &c = vertices_[t[2]];
    const int x0 = std::max(0, static_cast<int>(std::ceil(std::min({a.x, b.x, c.x}) - 1e-9)));
    const int x1 = std::min(size.width - 1, static_cast<int>(std::floor(std::max({a.x, b.x, c.x}) + 1e-9)));
    const int y0 = std::max(0, static_cast<int>(std::ceil(std::min({a.y, b.y, c.y}) - 1e-9)));
    const int y1 = std::min(size.height - 1, static_cast<int>(std::floor(std::max({a.y, b.y, c.y}) + 1e-9)));
    const double va = values[t[0]], vb = values[t[1]], vc = values[t[2]];
    for (int y = y0; y <= y1; ++y) {
      float* row = out.ptr<float>(y);
      for (int x = x0; x <= x1; ++x) {
        cv::Vec3d w;
        if (!barycentric(a, b, c, cv::Point2d(x, y), w, 1e-9)) continue;
        if ((w[0] > 0 && !std::isfinite(va)) || (w[1] > 0 && !std::isfinite(vb)) ||
            (w[2] > 0 && !std::isfinite(vc)))
          continue;
        double s = 0.0;
        if (w[0] > 0) s += w[0] * va;
        if (w[1] > 0) s += w[1] * vb;
        if (w[2] > 0) s += w[2] * vc;
        row[x] = static_cast<float>(s);
      }
    }
  }
  return out;
}

long long maxMeshVertices() {
  // Vertex indices are ints.
  return std::min<long long>(detail::positiveFromEnvironment("CATAGEO_MAX_MESH_VERTICES", 1LL << 24),
                             std::numeric_limits<int>::max());
}

TriangleMesh gridMesh(cv::Size size, cv::InputArray maskIn) {
  if (size.width < 2 || size.height < 2)
    throw InvalidArgument("grid mesh: the image must be at least 2x2 pixels");
  cv::Mat mask = maskIn.getMat();
  if (!mask.empty() && (mask.type() != CV_8U || mask.size() != size))
    throw InvalidArgument("grid mesh: the mask must be CV_8U and the size of the image");
  const long long count = mask.empty() ? static_cast<long long>(size.width) * size.height : cv::countNonZero(mask);
  if (count > maxMeshVertices())
    throw SizeLimitError("grid mesh", "the pixel grid would have " + std::to_string(count) +
                                          " vertices, over the limit of " + std::to_string(maxMeshVertices()) +
                                          "; set CATAGEO_MAX_MESH_VERTICES to raise it",
                         maxMeshVertices());
  std::vector<int> index(static_cast<size_t>(size.width) * static_cast<size_t>(size.height), -1);
  std::vector<cv::Point2d> vertices;
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      if (mask.empty() || mask.at<uchar>(y, x)) {
        index[static_cast<size_t>(y) * size.width + x] = static_cast<int>(vertices.size());
        vertices.emplace_back(x, y);
      }
  std::vector<cv::Vec3i> triangles, stencil;
  triangles.reserve(2 * vertices.size());
  stencil.reserve(2 * vertices.size());
  for (int y = 0; y + 1 < size.height; ++y) {
    for (int x = 0; x + 1 < size.width; ++x) {
      const int a = index[static_cast<size_t>(y) * size.width + x];          // (x, y)
      const int b = index[static_cast<size_t>(y) * size.width + x + 1];      // (x+1, y)
      const int c = index[static_cast<size_t>(y + 1) * size.width + x + 1];  // (x+1, y+1)
      const int d = index[static_cast<size_t>(y + 1) * size.width + x];      // (x, y+1)
      const cv::Vec3i abc(a, b, c), acd(a, c, d), abd(a, b, d), bcd(b, c, d);
      if (a >= 0 && b >= 0 && c >= 0 && d >= 0) {
        // Alternating diagonals keep the mesh symmetric under reflections;
        // the other diagonal's triangles widen the fast-marching stencil.
        const bool even = (x + y) % 2 == 0;
        triangles.push_back(even ? abc : abd);
        triangles.push_back(even ? acd : bcd);
        stencil.push_back(even ? abd : abc);
        stencil.push_back(even ? bcd : acd);
      } else {  // three inside vertices: their one triangle
        for (const cv::Vec3i& t : {abc, acd, abd, bcd})
          if (t[0] >= 0 && t[1] >= 0 && t[2] >= 0) triangles.push_back(t);
      }
    }
  }
  if (triangles.empty()) throw DataError("mask", "", "the grid mesh has no triangle");
  // Drop vertices no triangle uses (isolated mask pixels).
  std::vector<int> remap(vertices.size(), -1);
  for (const cv::Vec3i& t : triangles)
    for (int k = 0; k < 3; ++k) remap[t[k]] = 0;
  std::vector<cv::Point2d> used;
  for (size_t i = 0; i < vertices.size(); ++i)
    if (remap[i] == 0) {
      remap[i] = static_cast<int>(used.size());
      used.push_back(vertices[i]);
    }
  for (cv::Vec3i& t : triangles)
    for (int k = 0; k < 3; ++k) t[k] = remap[t[k]];
  std::vector<cv::Vec3i> kept;
  for (cv::Vec3i& t : stencil)
    if (remap[t[0]] >= 0 && remap[t[1]] >= 0 && remap[t[2]] >= 0)
      kept.emplace_back(remap[t[0]], remap[t[1]], remap[t[2]]);
  return TriangleMesh(std::move(used), std::move(triangles), std::move(kept));
}

std::string MeshStatistics::briefReport() const {
  std::ostringstream os;
  os.precision(4);
  os << vertices << " vertices, " << triangles << " triangles, angles " << min_angle_deg << " to "
     << max_angle_deg << " deg, " << 100.0 * obtuse_share << " % obtuse in the metric";
  return os.str();
}

MeshStatistics meshStatistics(const TriangleMesh& mesh, const MetricField& metric) {
  MeshStatistics s;
  s.vertices = mesh.vertexCount();
  s.triangles = mesh.triangleCount();
  if (mesh.empty()) return s;
  double lo = 180.0, hi = 0.0;
  size_t obtuse = 0, measured = 0;
  const auto& V = mesh.vertices();
  for (const cv::Vec3i& t : mesh.triangles()) {
    const cv::Point2d p[3] = {V[t[0]], V[t[1]], V[t[2]]};
    const cv::Point2d centroid = (p[0] + p[1] + p[2]) / 3.0;
    cv::Matx22d G;
    const bool has_metric = metric.evaluate(centroid, G);
    bool is_obtuse = false;
    for (int k = 0; k < 3; ++k) {
      const cv::Point2d u = p[(k + 1) % 3] - p[k], w = p[(k + 2) % 3] - p[k];
      const double angle = std::acos(std::clamp(u.dot(w) / (std::hypot(u.x, u.y) * std::hypot(w.x, w.y)), -1.0, 1.0));
      lo = std::min(lo, angle * 180.0 / CV_PI);
      hi = std::max(hi, angle * 180.0 / CV_PI);
      if (has_metric) {
        const cv::Vec2d a(u.x, u.y), b(w.x, w.y);
        if (a.dot(G * b) < 0.0) is_obtuse = true;
      }
    }
    if (has_metric) {
      ++measured;
      obtuse += is_obtuse;
    }
  }
  s.min_angle_deg = lo;
  s.max_angle_deg = hi;
  s.obtuse_share = measured ? static_cast<double>(obtuse) / measured : 0.0;
  return s;
}

}  // namespace catageo
