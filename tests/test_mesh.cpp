// SPDX-License-Identifier: GPL-3.0-or-later
//
// Meshes against geometry that does not come from the mesher: areas of
// analytic shapes, exact interpolation of linear fields, topology counts.
#include "test_cameras.hpp"

#include <catageo/error.hpp>
#include <catageo/mesh.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <numeric>

using namespace catageo;

namespace {

double totalArea(const TriangleMesh& m) {
  double a = 0.0;
  for (int t = 0; t < static_cast<int>(m.triangleCount()); ++t) a += m.area(t);
  return a;
}

// A disc of radius 100 with a square hole, as a mask.
cv::Mat discWithHole() {
  cv::Mat mask(300, 300, CV_8U, cv::Scalar(0));
  cv::circle(mask, {150, 150}, 100, cv::Scalar(255), -1);
  cv::rectangle(mask, cv::Rect(130, 130, 41, 41), cv::Scalar(0), -1);
  return mask;
}

}  // namespace

TEST(GridMesh, CoversThePixelCentres) {
  const TriangleMesh m = gridMesh({40, 30});
  EXPECT_EQ(m.vertexCount(), 1200u);
  EXPECT_EQ(m.triangleCount(), 2u * 39 * 29);
  EXPECT_NEAR(totalArea(m), 39.0 * 29.0, 1e-9);
  EXPECT_EQ(m.stencilTriangles().size(), 2u * 39 * 29);
  // Boundary: the outer ring of pixels.
  EXPECT_EQ(m.boundaryVertices().size(), 2u * (40 + 30) - 4);
  for (int t = 0; t < static_cast<int>(m.triangleCount()); ++t) EXPECT_GT(m.area(t), 0.0);
}

TEST(GridMesh, FollowsAMask) {
  cv::Mat mask(50, 50, CV_8U, cv::Scalar(0));
  mask(cv::Rect(10, 10, 20, 15)).setTo(255);
  mask.at<uchar>(40, 40) = 255;  // an isolated pixel: no triangle, dropped
  const TriangleMesh m = gridMesh(mask.size(), mask);
  EXPECT_EQ(m.vertexCount(), 300u);
  EXPECT_NEAR(totalArea(m), 19.0 * 14.0, 1e-9);
  EXPECT_THROW(gridMesh({50, 50}, cv::Mat(10, 10, CV_8U)), InvalidArgument);
}

TEST(Mesh, LinearFieldsInterpolateAndRasterizeExactly) {
  const TriangleMesh m = meshFromMask(discWithHole(), {1.0, 6.0});
  std::vector<double> f(m.vertexCount());
  auto linear = [](const cv::Point2d& p) { return 3.0 * p.x - 2.0 * p.y + 7.0; };
  for (size_t v = 0; v < f.size(); ++v) f[v] = linear(m.vertices()[v]);
  for (const cv::Point2d p : {cv::Point2d(100.3, 150.7), cv::Point2d(150.0, 60.2), cv::Point2d(199.9, 149.1)}) {
    EXPECT_NEAR(m.interpolate(f, p), linear(p), 1e-9) << p;
  }
  EXPECT_TRUE(std::isnan(m.interpolate(f, {150, 150})));  // in the hole
  EXPECT_TRUE(std::isnan(m.interpolate(f, {10, 10})));    // outside
  const cv::Mat r = m.rasterize(f, {300, 300});
  int inside = 0;
  for (int y = 0; y < 300; ++y)
    for (int x = 0; x < 300; ++x) {
      const float v = r.at<float>(y, x);
      if (std::isnan(v)) continue;
      ++inside;
      EXPECT_NEAR(v, linear({double(x), double(y)}), 1e-3);
    }
  // The rasterised region is the disc minus the hole, to within its boundary.
  const double area = CV_PI * 100 * 100 - 41 * 41;
  EXPECT_NEAR(inside, area, 2 * CV_PI * 100 * 1.5 + 4 * 41 * 1.5);
}

TEST(CdtMesh, RegionAreaAndQuality) {
  const cv::Mat mask = discWithHole();
  for (double size : {16.0, 8.0, 4.0}) {
    const TriangleMesh m = meshFromMask(mask, {1.0, size});
    // The mask's own polygonal area (pixel-centre contours), within the
    // simplification tolerance along the boundary.
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mask.clone(), contours, cv::RETR_CCOMP, cv::CHAIN_APPROX_NONE);
    ASSERT_EQ(contours.size(), 2u);
    const double a0 = std::abs(cv::contourArea(contours[0]));
    const double a1 = std::abs(cv::contourArea(contours[1]));
    const double area = std::max(a0, a1) - std::min(a0, a1);  // outer minus hole
    EXPECT_NEAR(totalArea(m), area, 1.0 * (2 * CV_PI * 100 + 4 * 41)) << size;
    const MeshStatistics s = meshStatistics(m);
    EXPECT_GE(s.min_angle_deg, 20.0) << s.briefReport();  // CGAL's shape bound B = 0.125
    // Edges no longer than the size criterion (CGAL meets it exactly).
    for (const cv::Vec3i& t : m.triangles())
      for (int k = 0; k < 3; ++k) {
        const cv::Point2d d = m.vertices()[t[k]] - m.vertices()[t[(k + 1) % 3]];
        EXPECT_LE(std::hypot(d.x, d.y), size + 1e-9);
      }
    // One outer boundary and one hole: boundary vertices lie on both.
    EXPECT_GT(m.boundaryVertices().size(), 20u);
  }
}

// The mesher hands TriangleMesh CGAL's own adjacency; the public
// constructor finds the neighbours from the triangles alone. They agree
// on regions with holes, several components, pinches (8-connected
// corners) and lattice seeds.
TEST(CdtMesh, TheTriangulationsAdjacencyIsTheMeshsTopology) {
  cv::Mat pinched(120, 160, CV_8U, cv::Scalar(0));
  cv::rectangle(pinched, cv::Rect(10, 10, 40, 40), cv::Scalar(255), -1);
  cv::rectangle(pinched, cv::Rect(50, 50, 40, 40), cv::Scalar(255), -1);  // touches the first at a corner
  cv::circle(pinched, {130, 60}, 20, cv::Scalar(255), -1);                 // a component of its own
  CdtOptions seeded{1.0, 6.0};
  seeded.lattice_seeds = true;
  for (const auto& [mask, options] : {std::pair{discWithHole(), CdtOptions{1.0, 8.0}}, std::pair{discWithHole(), seeded},
                                      std::pair{pinched, CdtOptions{0.5, 5.0}}}) {
    const TriangleMesh m = meshFromMask(mask, options);
    const TriangleMesh searched(m.vertices(), m.triangles());
    ASSERT_EQ(searched.triangles(), m.triangles());  // already counter-clockwise: none flipped
    for (int t = 0; t < static_cast<int>(m.triangleCount()); ++t)
      for (int e = 0; e < 3; ++e) ASSERT_EQ(m.neighbour(t, e), searched.neighbour(t, e)) << t << " " << e;
    for (int v = 0; v < static_cast<int>(m.vertexCount()); ++v)
      ASSERT_EQ(m.isBoundaryVertex(v), searched.isBoundaryVertex(v)) << v;
  }
}

TEST(CdtMesh, SizeCanFollowAMetric) {
  const cv::Mat mask = discWithHole();
  // A metric twice as long in x: edges along x get half as long.
  const MetricField G = MetricField::constant({4.0, 0.0, 0.0, 1.0});
  CdtOptions o{1.0, 8.0};
  o.size_metric = &G;
  const TriangleMesh m = meshFromMask(mask, o);
  const TriangleMesh plain = meshFromMask(mask, {1.0, 8.0});
  EXPECT_GT(m.triangleCount(), 1.5 * plain.triangleCount());
  for (const cv::Vec3i& t : m.triangles())
    for (int k = 0; k < 3; ++k) {
      const cv::Point2d d = m.vertices()[t[k]] - m.vertices()[t[(k + 1) % 3]];
      EXPECT_LE(std::sqrt(4 * d.x * d.x + d.y * d.y), 8.0 + 1e-9);
    }
}

TEST(CdtMesh, AMetricSizeKeepsTheShapeBound) {
  // The Euclidean metric as size metric measures edges in pixels: the mesh
  // must be the plain one, shape bound included (CGAL's criteria have a
  // virtual base that a derived criterion must construct itself).
  const cv::Mat mask = discWithHole();
  const MetricField E = MetricField::euclidean();
  for (double bound : {0.125, 0.02}) {
    CdtOptions plain{1.0, 8.0};
    plain.shape_bound = bound;
    CdtOptions metric = plain;
    metric.size_metric = &E;
    EXPECT_EQ(meshFromMask(mask, metric).vertexCount(), meshFromMask(mask, plain).vertexCount()) << bound;
  }
  CdtOptions loose{1.0, 0.0};
  loose.shape_bound = 0.02;
  CdtOptions strict{1.0, 0.0};
  EXPECT_LT(meshFromMask(mask, loose).vertexCount(), meshFromMask(mask, strict).vertexCount());
}

TEST(CdtMesh, LatticeSeedsGiveACoarserMeshOfTheSameRegionAndQuality) {
  const cv::Mat mask = discWithHole();
  CdtOptions seeded{1.0, 6.0};
  seeded.lattice_seeds = true;
  const TriangleMesh a = meshFromMask(mask, seeded), b = meshFromMask(mask, {1.0, 6.0});
  EXPECT_NEAR(totalArea(a), totalArea(b), 1e-6 * totalArea(b));
  const MeshStatistics sa = meshStatistics(a);
  EXPECT_GE(sa.min_angle_deg, 20.7 - 1e-6);  // CGAL's shape bound still holds
  for (const cv::Vec3i& t : a.triangles())
    for (int k = 0; k < 3; ++k) {
      const cv::Point2d d = a.vertices()[t[k]] - a.vertices()[t[(k + 1) % 3]];
      EXPECT_LE(std::hypot(d.x, d.y), 6.0 + 1e-9);
    }
  // Near-equilateral triangles of the full edge length: fewer vertices than
  // refinement from the boundary alone, which undershoots the size bound.
  EXPECT_LT(a.vertexCount(), b.vertexCount());
  EXPECT_GT(a.vertexCount(), b.vertexCount() / 3);
}

TEST(CdtMesh, AnnulusOfTheCamera) {
  const UnifiedCamera cam(catageo::test::baseParameters(15.0 / 17.0));
  const TriangleMesh m = meshAnnulus(cam, {0.25, 10.0});
  const double area = CV_PI * (287.0 * 287.0 - 48.0 * 48.0);
  EXPECT_NEAR(totalArea(m), area, 0.002 * area);
  EXPECT_FALSE(m.locate({399.5, 299.5}).inside());
  EXPECT_TRUE(m.locate({399.5 + 100, 299.5}).inside());
  EXPECT_FALSE(m.locate({399.5 + 290, 299.5}).inside());
}

TEST(CdtMesh, ObtuseShareGrowsWithAnisotropy) {
  const TriangleMesh m = meshFromMask(discWithHole(), {1.0, 8.0});
  const double iso = meshStatistics(m).obtuse_share;
  const double aniso = meshStatistics(m, MetricField::constant({100.0, 0.0, 0.0, 1.0})).obtuse_share;
  EXPECT_GT(aniso, iso);
  EXPECT_LT(iso, 0.5);
}

TEST(CdtMesh, BadMasksAreDataErrors) {
  EXPECT_THROW(meshFromMask(cv::Mat()), DataError);
  EXPECT_THROW(meshFromMask(cv::Mat(10, 10, CV_8U, cv::Scalar(0))), DataError);
  EXPECT_THROW(meshFromMask(cv::Mat(10, 10, CV_16U, cv::Scalar(1))), DataError);
  cv::Mat dot(20, 20, CV_8U, cv::Scalar(0));
  dot.at<uchar>(5, 5) = 255;
  EXPECT_THROW(meshFromMask(dot), DataError);
  EXPECT_THROW(meshFromMask(discWithHole(), {2.0, 8.0}), InvalidArgument);
  EXPECT_THROW(meshFromMask(discWithHole(), {1.0, 0.1}), InvalidArgument);
  // Found by fuzz_mesh: a one-pixel line kept by min_region_area = 0 gives
  // only collinear constraints, a triangulation without faces.
  cv::Mat line(16, 16, CV_8U, cv::Scalar(0));
  line(cv::Rect(2, 2, 6, 1)).setTo(255);
  CdtOptions keep_all;
  keep_all.min_region_area = 0.0;
  for (double tolerance : {0.0, 1.0}) {
    keep_all.simplify_tolerance = tolerance;
    EXPECT_THROW(meshFromMask(line, keep_all), DataError) << tolerance;
  }
}

TEST(Mesh, RejectsBrokenTopology) {
  std::vector<cv::Point2d> v = {{0, 0}, {1, 0}, {0, 1}, {1, 1}, {-1, -1}};
  EXPECT_THROW(TriangleMesh(v, {{0, 1, 7}}), InvalidArgument);
  EXPECT_THROW(TriangleMesh(v, {{0, 1, 1}}), InvalidArgument);
  EXPECT_THROW(TriangleMesh(v, {{0, 1, 3}, {0, 1, 2}, {0, 1, 4}}), InvalidArgument);  // edge in three
  const TriangleMesh ok(v, {{0, 2, 1}});  // clockwise input is reoriented
  EXPECT_GT(ok.area(0), 0.0);
}

namespace {

// Runs f and returns the DataError's message ("" when nothing is thrown).
template <class F>
std::string dataErrorOf(F f) {
  try {
    f();
  } catch (const DataError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(MeshLimit, TheAreaEstimateIsALowerBound) {
  // The estimate used to refuse before refinement may never exceed what the
  // mesher really builds, or it would refuse meshes within the limit.
  // The domain's area is that of the polygons through the boundary pixels'
  // centres: half a pixel less all round than the pixel count.
  cv::Mat disc(400, 400, CV_8U, cv::Scalar(0));
  cv::circle(disc, {200, 200}, 180, cv::Scalar(255), -1);
  const double r = 180.0;
  for (double e : {2.0, 4.0, 8.0}) {
    CdtOptions o;
    o.max_edge = e;
    const TriangleMesh m = meshFromMask(disc, o);
    const double least = 2.0 * CV_PI * r * r / (std::sqrt(3.0) * e * e);
    EXPECT_GE(static_cast<double>(m.vertexCount()), least) << e;
    o.max_vertices = static_cast<long long>(m.vertexCount());
    EXPECT_EQ(meshFromMask(disc, o).vertexCount(), m.vertexCount()) << "a limit equal to the size is enough";
  }
}

TEST(MeshLimit, LargeMeshesAreRefusedWithHowToRaiseTheLimit) {
  const cv::Mat full(600, 800, CV_8U, cv::Scalar(255));
  CdtOptions o;
  o.max_edge = 1.0;
  o.max_vertices = 10000;
  std::string msg = dataErrorOf([&] { meshFromMask(full, o); });
  EXPECT_NE(msg.find("would have at least"), std::string::npos) << msg;
  EXPECT_NE(msg.find("CATAGEO_MAX_MESH_VERTICES"), std::string::npos) << msg;
  // Sizes that follow a metric are not estimated: refinement stops at the limit.
  const MetricField m = MetricField::constant(cv::Matx22d(4, 0, 0, 4));
  o.size_metric = &m;
  o.max_edge = 4.0;
  msg = dataErrorOf([&] { meshFromMask(full, o); });
  EXPECT_NE(msg.find("reached 10000 vertices"), std::string::npos) << msg;
  // The annulus too.
  CdtOptions a;
  a.max_edge = 0.5;
  a.max_vertices = 1000;
  const UnifiedCamera cam(catageo::test::baseParameters(15.0 / 17.0));
  msg = dataErrorOf([&] { meshAnnulus(cam, a); });
  EXPECT_NE(msg.find("over the limit of 1000 vertices"), std::string::npos) << msg;
}

TEST(MeshLimit, GridMeshesBeyondTheLimitAreRefusedBeforeAllocating) {
  // 10^10 pixels: refused from the size alone, no 80 GB index allocated.
  std::string msg = dataErrorOf([] { gridMesh(cv::Size(100000, 100000)); });
  EXPECT_THROW(gridMesh(cv::Size(100000, 100000)), SizeLimitError);
  EXPECT_NE(msg.find("10000000000 vertices"), std::string::npos) << msg;
  ::setenv("CATAGEO_MAX_MESH_VERTICES", "1000", 1);
  EXPECT_EQ(maxMeshVertices(), 1000);
  msg = dataErrorOf([] { gridMesh(cv::Size(40, 30)); });
  EXPECT_NE(msg.find("CATAGEO_MAX_MESH_VERTICES"), std::string::npos) << msg;
  cv::Mat small(30, 40, CV_8U, cv::Scalar(0));
  small(cv::Rect(0, 0, 20, 20)).setTo(255);
  EXPECT_EQ(gridMesh(small.size(), small).vertexCount(), 400u) << "the mask's vertices count, not the image's";
  ::unsetenv("CATAGEO_MAX_MESH_VERTICES");
  EXPECT_EQ(maxMeshVertices(), 1LL << 24);
}

TEST(CdtMesh, CrossingSimplifiedBoundariesFallBackToTheTracedOnes) {
  // Found by fuzz_mesh: simplified within 1 px, these boundaries cross; CGAL
  // then split edges at their inexact intersection points without end.
  const cv::Mat mask =
      cv::imread(std::string(CATAGEO_TEST_DATA) + "/masks/crossing_simplified_boundaries.png", cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(mask.empty());
  CdtOptions simplified;
  simplified.max_edge = 8.0;
  simplified.simplify_tolerance = 1.0;
  const TriangleMesh m = meshFromMask(mask, simplified);
  // The same domain as the unsimplified boundaries: equal areas.
  const TriangleMesh traced = meshFromMask(mask, {0.0, 8.0});
  double a = 0.0, b = 0.0;
  for (size_t t = 0; t < m.triangleCount(); ++t) a += m.area(static_cast<int>(t));
  for (size_t t = 0; t < traced.triangleCount(); ++t) b += traced.area(static_cast<int>(t));
  EXPECT_GT(a, 10.0);
  EXPECT_NEAR(a, b, 1e-9 * b);
}
