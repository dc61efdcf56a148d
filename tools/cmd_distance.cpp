// SPDX-License-Identifier: GPL-3.0-or-later
//
// catageo distance: the Riemannian distance map from points or from the
// boundary of a free-space mask, as a float TIFF.
#include "cli_common.hpp"
#include "commands.hpp"
#include "pipeline.hpp"

#include <catageo/calibration.hpp>
#include <catageo/eikonal.hpp>
#include <catageo/error.hpp>
#include <catageo/io.hpp>
#include <catageo/mesh.hpp>

#include <opencv2/imgproc.hpp>

#include <memory>

namespace catageo::cli {
namespace {

struct DistanceOptions {
  Common common;
  CalibrationArgs calib;
  std::string metric = "sphere";
  std::vector<std::string> sources;
  std::string mask;
  std::string mesh = "grid";
  double max_edge = 4.0;
  double max_distance = std::numeric_limits<double>::infinity();
  double floor_radius = 10.0;
  std::string output;
  bool overwrite = false;
};

const char* unitOf(const std::string& metric) {
  return metric == "sphere" ? "rad" : metric == "floor" ? "m" : "px";
}

int run(const DistanceOptions& o) {
  refuseJsonOnStdout(o.common, o.output, "-o");
  checkImageOutput(o.output, CV_32F, o.overwrite, o.output == "-" ? ".tiff" : "");
  const UnifiedCamera cam = loadCamera(o.calib, o.common, "distance");
  const cv::Size size = cam.imageSize();
  if (o.mesh == "grid") checkPixelGridFits(cam, o.calib.path);

  MetricField metric = MetricField::euclidean();
  if (o.metric == "sphere") metric = MetricField::sphere(cam);
  else if (o.metric == "floor") metric = MetricField::floor(cam, FloorPlane::of(cam, o.floor_radius));

  // The domain: the mirror annulus, or the free space of a mask inside it.
  cv::Mat domain = cam.domainMask();
  if (!o.mask.empty()) {
    const cv::Mat mask = readCameraMask(o.mask, cam);
    verbose(o.common, "distance", "read " + o.mask + ": " + std::to_string(cv::countNonZero(mask)) + " free pixels");
    domain &= (mask != 0);
    if (cv::countNonZero(domain) == 0) throw DataError(o.mask, "", "no free pixel inside the mirror");
  }
  TriangleMesh mesh;
  if (o.mesh == "grid") {
    mesh = gridMesh(size, domain);
  } else {
    CdtOptions co;
    co.max_edge = o.max_edge;
    mesh = o.mask.empty() ? meshAnnulus(cam, co) : meshFromMask(domain, co);
  }
  if (o.common.verbose > 0)  // costs a metric evaluation per triangle
    verbose(o.common, "distance", "mesh (" + o.mesh + "): " + meshStatistics(mesh, metric).briefReport());
  else
    info(o.common, "distance", "mesh: " + std::to_string(mesh.vertexCount()) + " vertices, " +
                                   std::to_string(mesh.triangleCount()) + " triangles");

  FastMarching fm(mesh, metric);
  if (!o.mask.empty()) {
    fm.addBoundarySources();
  } else {
    for (const std::string& s : o.sources) {
      const auto xy = parseTuple(s, 2, "--source");
      const cv::Point2d p(xy[0], xy[1]);
      if (!mesh.locate(p).inside())
        throw InvalidArgument("--source " + s + ": outside the mirror domain (blind spot, rim or image)");
      fm.addSourcePoint(p);
    }
  }
  FastMarchingOptions fo;
  fo.max_distance = o.max_distance;
  const FastMarchingSummary summary = fm.solve(fo);
  info(o.common, "distance", summary.briefReport());

  const cv::Mat D = fm.raster(size);
  writeImage(o.output, D, o.overwrite, o.output == "-" ? ".tiff" : "");
  if (o.output != "-") info(o.common, "distance", "wrote " + o.output + " (CV_32F, " + unitOf(o.metric) + ")");

  if (o.common.json) {
    double lo = 0, hi = 0;
    cv::minMaxIdx(D, &lo, &hi, nullptr, nullptr, D == D);  // finite values only
    nlohmann::json j;
    j["output"] = o.output;
    j["metric"] = o.metric;
    j["unit"] = unitOf(o.metric);
    j["mesh"] = {{"kind", o.mesh}, {"vertices", mesh.vertexCount()}, {"triangles", mesh.triangleCount()}};
    j["vertices_accepted"] = summary.accepted;
    j["vertices_unreached"] = summary.unreached;
    j["source_vertices"] = summary.sources;
    j["seconds"] = summary.seconds;
    j["stop_reason"] = toString(summary.reason);
    j["max_distance"] = hi;
    printJson(j);
  }
  return kOk;
}

}  // namespace

void addDistanceCommand(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<DistanceOptions>();
  CLI::App* sub = app.add_subcommand("distance", "Riemannian distance map from points or a mask's boundary");
  sub->footer(
      "Solves the Riemannian eikonal equation by anisotropic fast marching on a mesh of the mirror "
      "domain and writes a single-channel 32-bit float TIFF the size of the image: radians for "
      "--metric sphere, metres for floor, pixels for euclidean, NaN where nothing was computed. "
      "With --mask (8-bit, 255 = free) the sources are the mask's boundary: the distance "
      "transform inside the free space. -o must be a TIFF: other formats cannot keep the values.\n\n"
      "Examples:\n"
      "  $ catageo distance --calib C.yaml --source 500,300 -o d.tiff --json\n"
      "  $ catageo distance --calib C.yaml --metric floor --mask free.png --mesh cdt -o clearance.tiff");
  addCalibrationOptions(*sub, o->calib);
  sub->add_option("--metric", o->metric, "sphere (rad), floor (m) or euclidean (px)")
      ->check(CLI::IsMember({"sphere", "floor", "euclidean"}))
      ->capture_default_str();
  sub->add_option("--source", o->sources, "Point source X,Y in pixels (repeatable)")->check(tupleValidator(2));
  sub->add_option("--mask", o->mask, "Free-space mask: distance from its boundary");
  sub->add_option("--mesh", o->mesh, "grid (every pixel) or cdt (CGAL constrained Delaunay)")
      ->check(CLI::IsMember({"grid", "cdt"}))
      ->capture_default_str();
  sub->add_option("--max-edge", o->max_edge, "CGAL size criterion: longest edge in pixels (cdt)")
      ->check(CLI::Range(0.5, 1000.0))
      ->capture_default_str();
  sub->add_option("--max-distance", o->max_distance, "Stop the front at this distance (metric units)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--floor-radius", o->floor_radius, "Largest floor radius for --metric floor [m]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_option("-o,--output", o->output, "Output float TIFF (- for stdout)")->required();
  sub->add_flag("--overwrite", o->overwrite, "Replace an existing output file");
  addCommonOptions(*sub, o->common);
  sub->callback([o, &exit_code] {
    if (o->sources.empty() == o->mask.empty()) {
      error("distance", "give --source X,Y (one or more) or --mask MASK.png, not both");
      exit_code = kUsage;
      return;
    }
    exit_code = guarded("distance", [o] { return run(*o); });
  });
}

}  // namespace catageo::cli
