// SPDX-License-Identifier: GPL-3.0-or-later
//
// Constrained Delaunay meshes of image regions with CGAL. CGAL stays in
// this file: the public types are plain arrays.
#include <catageo/error.hpp>
#include <catageo/mesh.hpp>

#include "mesh_access.hpp"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesh_size_criteria_2.h>
#include <CGAL/Delaunay_mesher_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <queue>

namespace catageo {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
// An int on each vertex and face: the mesh's index, and while marking the
// domain a face's depth (no hash map of handles).
using Vb = CGAL::Triangulation_vertex_base_with_info_2<int, Kernel>;
using Fb = CGAL::Delaunay_mesh_face_base_2<
    Kernel, CGAL::Constrained_Delaunay_triangulation_face_base_2<
                Kernel, CGAL::Constrained_triangulation_face_base_2<
                            Kernel, CGAL::Triangulation_face_base_with_info_2<int, Kernel>>>>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
// Exact_predicates_tag: simplified boundaries may touch or cross; CGAL
// splits such constraints at their (approximate) intersection.
using CDT = CGAL::Constrained_Delaunay_triangulation_2<Kernel, Tds, CGAL::Exact_predicates_tag>;
using Point = Kernel::Point_2;

// CGAL's size-and-shape criteria with the edge length measured in a metric
// (at each edge's midpoint) instead of in pixels.
class MetricSizeCriteria : public CGAL::Delaunay_mesh_size_criteria_2<CDT> {
  using Base = CGAL::Delaunay_mesh_size_criteria_2<CDT>;

 public:
  // Delaunay_mesh_criteria_2 is a virtual base: the most derived class
  // constructs it, or its shape bound silently stays CGAL's default 0.125.
  MetricSizeCriteria(double shape_bound, double size_bound, const MetricField* metric, double scale)
      : CGAL::Delaunay_mesh_criteria_2<CDT>(shape_bound), Base(shape_bound, size_bound), metric_(metric),
        scale_(scale) {}

  class Is_bad : public Base::Is_bad {
   public:
    Is_bad(double shape_bound, double size_bound, const CDT::Geom_traits& traits,
           const MetricField* metric, double scale)
        : Base::Is_bad(shape_bound, size_bound, traits), metric_(metric), scale_(scale) {}
    using Base::Is_bad::operator();

    CGAL::Mesh_2::Face_badness operator()(const CDT::Face_handle& fh, Quality& q) const {
      const Point* p[3] = {&fh->vertex(0)->point(), &fh->vertex(1)->point(), &fh->vertex(2)->point()};
      double sq[3], msq = 0.0;
      for (int k = 0; k < 3; ++k) {
        const Point &a = *p[(k + 1) % 3], &b = *p[(k + 2) % 3];
        const cv::Vec2d d(b.x() - a.x(), b.y() - a.y());
        sq[k] = d.dot(d);
        cv::Matx22d G;
        if (metric_->evaluate({0.5 * (a.x() + b.x()), 0.5 * (a.y() + b.y())}, G))
          msq = std::max(msq, d.dot(G * d) * scale_ * scale_);
      }
      std::sort(sq, sq + 3);
      q.second = this->squared_size_bound > 0 ? msq / this->squared_size_bound : 0.0;
      if (q.size() > 1) {
        q.first = 1;
        return CGAL::Mesh_2::IMPERATIVELY_BAD;
      }
      const double area2 = 2.0 * std::abs(CGAL::area(*p[0], *p[1], *p[2]));
      q.first = area2 * area2 / (sq[2] * sq[1]);
      return q.sine() < this->B ? CGAL::Mesh_2::BAD : CGAL::Mesh_2::NOT_BAD;
    }

   private:
    const MetricField* metric_;
    double scale_;
  };

  Is_bad is_bad_object() const {
    return Is_bad(this->bound(), this->size_bound(), this->traits, metric_, scale_);
  }

 private:
  const MetricField* metric_;
  double scale_;
};

// Faces inside the region: an odd number of constraints crossed from the
// infinite face (outer boundaries and holes alternate). A face's info is
// its depth once reached, -1 before.
void markDomain(CDT& cdt) {
  for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) {
    f->set_in_domain(false);
    f->info() = -1;
  }
  std::queue<CDT::Face_handle> frontier, next;
  frontier.push(cdt.infinite_face());
  cdt.infinite_face()->info() = 0;
  int depth = 0;
  while (!frontier.empty()) {
    while (!frontier.empty()) {
      const CDT::Face_handle f = frontier.front();
      frontier.pop();
      f->set_in_domain(depth % 2 == 1);
      for (int i = 0; i < 3; ++i) {
        const CDT::Face_handle n = f->neighbor(i);
        if (n->info() >= 0) continue;
        if (cdt.is_constrained(CDT::Edge(f, i))) {
          next.push(n);
        } else {
          n->info() = depth;
          frontier.push(n);
        }
      }
    }
    ++depth;
    while (!next.empty()) {
      const CDT::Face_handle n = next.front();
      next.pop();
      if (n->info() >= 0) continue;
      n->info() = depth;
      frontier.push(n);
    }
  }
}

void checkOptions(const CdtOptions& o) {
  if (!(o.simplify_tolerance >= 0.0 && o.simplify_tolerance <= 1.0))
    throw InvalidArgument("mesh: simplify_tolerance must be in [0, 1] px");
  if (!(o.max_edge >= 0.0) || !std::isfinite(o.max_edge))
    throw InvalidArgument("mesh: max_edge must be >= 0 px");
  if (o.max_edge > 0.0 && o.max_edge < 0.5)
    throw InvalidArgument("mesh: max_edge below 0.5 px would mesh far below pixel resolution");
  if (!(o.shape_bound > 0.0 && o.shape_bound <= 0.125))
    throw InvalidArgument("mesh: shape_bound must be in (0, 0.125] (CGAL guarantees termination "
                          "only up to 0.125, about 20.7 degrees)");
  if (!(o.metric_scale > 0.0)) throw InvalidArgument("mesh: metric_scale must be > 0");
  if (o.max_vertices < 0) throw InvalidArgument("mesh: max_vertices must be >= 0 (0: the default limit)");
}

long long vertexLimit(const CdtOptions& o) { return o.max_vertices > 0 ? o.max_vertices : maxMeshVertices(); }

[[noreturn]] void tooManyVertices(const std::string& what, long long limit) {
  throw SizeLimitError("mask", "the mesh " + what + ", over the limit of " + std::to_string(limit) +
                                   " vertices; use a larger max_edge, or raise the limit with "
                                   "CATAGEO_MAX_MESH_VERTICES (CdtOptions::max_vertices in C++)",
                       limit);
}

// Refuses, before refinement, a region whose area needs more vertices than
// the limit: a triangle whose longest edge is at most e has at most the
// equilateral's area sqrt(3)/4 e^2, and a triangulation has about half as
// many vertices as triangles, so at least 2 A / (sqrt(3) e^2) vertices.
void checkEstimatedSize(double area, const CdtOptions& o) {
  if (o.max_edge <= 0.0 || o.size_metric) return;
  const double least = 2.0 * area / (std::sqrt(3.0) * o.max_edge * o.max_edge);
  if (least > static_cast<double>(vertexLimit(o)))
    tooManyVertices("would have at least " + std::to_string(static_cast<long long>(least)) + " vertices",
                    vertexLimit(o));
}

// Refinement a step at a time, stopped when the mesh reaches the limit
// (metric sizes or tiny features can need more than the estimate).
template <class Mesher>
void refine(Mesher& mesher, const CDT& cdt, const CdtOptions& o) {
  mesher.init(true);
  const auto limit = static_cast<CDT::size_type>(vertexLimit(o));
  while (mesher.step_by_step_refine_mesh())
    if (cdt.number_of_vertices() > limit) tooManyVertices("reached " + std::to_string(limit) + " vertices", limit);
}

// Refines a constrained triangulation whose polygons are inserted, and
// returns its in-domain faces as a TriangleMesh.
TriangleMesh refineAndExtract(CDT& cdt, const CdtOptions& o) {
  // Collinear constraints only (a region that simplifies to a segment) give
  // a triangulation without faces, and no infinite face to start from.
  if (cdt.dimension() < 2) throw DataError("mask", "", "the region has no area to mesh");
  markDomain(cdt);
  if (o.size_metric) {
    CGAL::Delaunay_mesher_2<CDT, MetricSizeCriteria> mesher(
        cdt, MetricSizeCriteria(o.shape_bound, o.max_edge, o.size_metric, o.metric_scale));
    refine(mesher, cdt, o);
  } else {
    using Mesher = CGAL::Delaunay_mesher_2<CDT, CGAL::Delaunay_mesh_size_criteria_2<CDT>>;
    Mesher mesher(cdt, CGAL::Delaunay_mesh_size_criteria_2<CDT>(o.shape_bound, o.max_edge));
    refine(mesher, cdt, o);
  }
  // Vertices numbered as the in-domain faces first reach them, faces in
  // their order; a face's info becomes its index (-1 out of the domain),
  // so that CGAL's adjacency gives the mesh's neighbours.
  for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v) v->info() = -1;
  std::vector<cv::Point2d> vertices;
  std::vector<cv::Vec3i> triangles;
  for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) f->info() = -1;
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (!f->is_in_domain()) continue;
    f->info() = static_cast<int>(triangles.size());
    cv::Vec3i t;
    for (int k = 0; k < 3; ++k) {
      const CDT::Vertex_handle v = f->vertex(k);
      if (v->info() < 0) {
        v->info() = static_cast<int>(vertices.size());
        vertices.emplace_back(v->point().x(), v->point().y());
      }
      t[k] = v->info();
    }
    triangles.push_back(t);
  }
  if (triangles.empty()) throw DataError("mask", "", "the region has no area to mesh");
  // Edge e of a triangle, (t[e], t[e + 1]), is opposite its vertex e + 2.
  std::vector<int> neighbours(3 * triangles.size(), -1);
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (f->info() < 0) continue;
    for (int e = 0; e < 3; ++e) neighbours[3 * f->info() + e] = f->neighbor((e + 2) % 3)->info();
  }
  return detail::TriangleMeshAccess::fromTriangulation(std::move(vertices), std::move(triangles), std::move(neighbours));
}

std::vector<cv::Point2d> circle(cv::Point2d c, double r, double sag) {
  const int n = std::max(12, static_cast<int>(std::ceil(CV_PI / std::acos(1.0 - std::min(sag / r, 1.0)))));
  std::vector<cv::Point2d> out;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * CV_PI * i / n;
    out.emplace_back(c.x + r * std::cos(a), c.y + r * std::sin(a));
  }
  return out;
}

// The region's boundaries and holes as polygons, simplified within
// `tolerance`, and the domain's area (outer boundaries minus holes).
struct Boundaries {
  std::vector<std::vector<cv::Point2d>> polygons;
  double area = 0.0;
};

Boundaries traceBoundaries(const cv::Mat& binary, double tolerance, double min_region_area) {
  std::vector<std::vector<cv::Point>> contours;
  std::vector<cv::Vec4i> hierarchy;
  cv::findContours(binary, contours, hierarchy, cv::RETR_CCOMP, cv::CHAIN_APPROX_NONE);
  Boundaries out;
  for (size_t i = 0; i < contours.size(); ++i) {
    const std::vector<cv::Point>& contour = contours[i];
    if (std::abs(cv::contourArea(contour)) < min_region_area) continue;
    std::vector<cv::Point> simple;
    if (tolerance > 0.0)
      cv::approxPolyDP(contour, simple, tolerance, true);
    else
      simple = contour;
    if (simple.size() < 3) continue;
    // RETR_CCOMP: top-level contours are outer boundaries, their children holes.
    out.area += (hierarchy[i][3] < 0 ? 1.0 : -1.0) * std::abs(cv::contourArea(simple));
    out.polygons.emplace_back(simple.begin(), simple.end());
  }
  return out;
}

// Inserts the polygons as constraints; false when constraints crossed, i.e.
// CGAL had to add their intersection points.
bool insertBoundaries(CDT& cdt, const Boundaries& b) {
  std::vector<std::vector<CDT::Vertex_handle>> handles;
  for (const auto& poly : b.polygons) {
    handles.emplace_back();
    // Each point located from the one before it, its neighbour on the
    // boundary: a walk of a triangle or two, not across the triangulation.
    CDT::Face_handle hint;
    for (const cv::Point2d& p : poly) {
      handles.back().push_back(cdt.insert(Point(p.x, p.y), hint));
      hint = handles.back().back()->face();
    }
  }
  const auto points = cdt.number_of_vertices();
  for (const auto& vh : handles)
    for (size_t i = 0; i < vh.size(); ++i)
      if (vh[i] != vh[(i + 1) % vh.size()]) cdt.insert_constraint(vh[i], vh[(i + 1) % vh.size()]);
  return cdt.number_of_vertices() == points;
}

}  // namespace

TriangleMesh meshFromMask(cv::InputArray maskIn, const CdtOptions& o) {
  checkOptions(o);
  const cv::Mat mask = maskIn.getMat();
  if (mask.empty()) throw DataError("mask", "", "the mask is empty");
  if (mask.type() != CV_8U) throw DataError("mask", "", "the mask must be 8-bit single-channel");
  const cv::Mat binary = mask != 0;
  Boundaries b = traceBoundaries(binary, o.simplify_tolerance, o.min_region_area);
  if (b.polygons.empty())
    throw DataError("mask", "", "no region of at least " + std::to_string(o.min_region_area) +
                                    " px^2 to mesh");
  CDT cdt;
  if (!insertBoundaries(cdt, b) && o.simplify_tolerance > 0.0) {
    // Simplified boundaries that cross meet at inexact intersection points,
    // where Delaunay refinement can split edges forever (fuzz_mesh found
    // one). The traced pixel-centre boundaries never cross: use them.
    b = traceBoundaries(binary, 0.0, o.min_region_area);
    cdt.clear();
    insertBoundaries(cdt, b);
  }
  checkEstimatedSize(b.area, o);  // before refinement allocates
  if (o.lattice_seeds && o.max_edge > 0.0) {
    // Seeds on a triangular lattice of spacing max_edge, at least half an
    // edge inside the region: refinement then only has the boundary's
    // neighbourhood left to fix, which is most of its cost otherwise.
    // "Inside" is what a Euclidean distance transform would say, tested at
    // the seeds alone: no outside pixel nearer than half an edge (the
    // image's border is not outside).
    // The lattice is a little finer than max_edge: the seeds' jitter below
    // must not make any of its edges longer than max_edge, which
    // refinement would split all over the region.
    const double e = o.max_edge * (1.0 - 5e-3), h = e * std::sqrt(3.0) / 2.0, r = 0.5 * o.max_edge;
    std::vector<cv::Point> disc;
    for (int dy = -static_cast<int>(std::ceil(r)); dy <= static_cast<int>(std::ceil(r)); ++dy)
      for (int dx = -static_cast<int>(std::ceil(r)); dx <= static_cast<int>(std::ceil(r)); ++dx)
        if (dx * dx + dy * dy < r * r) disc.emplace_back(dx, dy);
    auto inside = [&](int xi, int yi) {
      for (const cv::Point& d : disc) {
        const int x = xi + d.x, y = yi + d.y;
        if (x >= 0 && y >= 0 && x < binary.cols && y < binary.rows && !binary.at<uint8_t>(y, x)) return false;
      }
      return true;
    };
    // Each seed is moved by a thousandth of an edge at most, the same way
    // every time: a lattice's rows are exactly collinear, and on exact
    // collinear or cocircular points CGAL's filtered predicates fall back
    // to exact arithmetic (a third of the seeds' insertion time).
    auto jitter = [](uint32_t i) {
      i ^= i >> 16;
      i *= 0x7feb352dU;
      i ^= i >> 15;
      i *= 0x846ca68bU;
      i ^= i >> 16;
      return static_cast<double>(i) / 4294967295.0 - 0.5;  // in [-0.5, 0.5]
    };
    const double wiggle = 2e-3 * e;
    std::vector<Point> seeds;
    int row = 0;
    uint32_t n = 0;
    for (double y = 0.5 * h; y < mask.rows; y += h, ++row)
      for (double x = (row % 2) * 0.5 * e; x < mask.cols; x += e, ++n) {
        const int xi = static_cast<int>(std::lround(x)), yi = static_cast<int>(std::lround(y));
        if (xi >= mask.cols || yi >= mask.rows || !inside(xi, yi)) continue;
        seeds.emplace_back(x + wiggle * jitter(2 * n), y + wiggle * jitter(2 * n + 1));
      }
    // In lattice order, each located from the seed before it (a row's
    // first walks back across one row): CGAL's range insertion sorts them
    // along a Hilbert curve first, which took a fifth of the insertion.
    CDT::Face_handle hint;
    for (const Point& p : seeds) hint = cdt.insert(p, hint)->face();
  }
  return refineAndExtract(cdt, o);
}

TriangleMesh meshAnnulus(const UnifiedCamera& camera, const CdtOptions& o) {
  checkOptions(o);
  const CameraParameters& p = camera.parameters();
  const double rim = camera.effectiveRimRadius();
  const cv::Point2d c(p.cx, p.cy);
  const bool inside = c.x - rim >= 0 && c.y - rim >= 0 && c.x + rim <= p.image_size.width - 1.0 &&
                      c.y + rim <= p.image_size.height - 1.0;
  if (!inside || rim <= p.blind_radius) {
    CdtOptions mask_options = o;
    return meshFromMask(camera.domainMask(), mask_options);
  }
  checkEstimatedSize(CV_PI * (rim * rim - p.blind_radius * p.blind_radius), o);
  const double sag = std::max(0.05, std::min(0.25, o.simplify_tolerance));
  Boundaries b;
  b.polygons.push_back(circle(c, rim, sag));
  if (p.blind_radius > 0.0) b.polygons.push_back(circle(c, p.blind_radius, sag));
  CDT cdt;
  insertBoundaries(cdt, b);  // concentric circles: they never cross
  return refineAndExtract(cdt, o);
}

}  // namespace catageo
