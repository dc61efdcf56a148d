// A program built against the installed libcatageo: a real computation with
// a truth that does not come from the library (the great-circle angle).
#include <catageo/camera.hpp>
#include <catageo/eikonal.hpp>
#include <catageo/mesh.hpp>
#include <catageo/metric.hpp>
#include <catageo/version.hpp>

#include <cmath>
#include <cstdio>

int main() {
  using namespace catageo;
  // A hyperbolic mirror, d = 0.10 m, 4p = 0.32/3 m, a 200 px pinhole:
  // xi = 15/17.
  const UnifiedCamera cam = UnifiedCamera::fromMirror({MirrorType::Hyperbolic, 0.10, 0.32 / 3.0}, 200.0,
                                                      {200, 160}, {99.5, 79.5}, 10.0, 75.0);
  const TriangleMesh mesh = gridMesh(cam.imageSize(), cam.domainMask());
  FastMarching fm(mesh, MetricField::sphere(cam));
  const cv::Point2d source(140.0, 80.0);
  fm.addSourcePoint(source);
  fm.solve();
  const cv::Point2d probe(150.0, 110.0);
  cv::Vec3d a, b;
  cam.lift({source.x, source.y}, a);
  cam.lift({probe.x, probe.y}, b);
  const double exact = std::acos(a.dot(b));
  const double got = fm.distanceAt(probe);
  std::printf("libcatageo %s: distance %.6f rad, great-circle angle %.6f rad\n", CATAGEO_VERSION_STRING, got, exact);
  return std::abs(got - exact) <= 0.02 * exact ? 0 : 1;
}
