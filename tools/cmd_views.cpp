// SPDX-License-Identifier: GPL-3.0-or-later
//
// catageo birdseye, catageo panorama, catageo view: remapped views of
// images and maps, with planned paths drawn on them.
#include "cli_common.hpp"
#include "commands.hpp"
#include "pipeline.hpp"

#include <catageo/io.hpp>
#include <catageo/views.hpp>

#include <opencv2/imgcodecs.hpp>

#include <memory>

namespace catageo::cli {
namespace {

enum class Kind { Birdseye, Panorama, View };

const char* nameOf(Kind k) { return k == Kind::Birdseye ? "birdseye" : k == Kind::Panorama ? "panorama" : "view"; }

struct ViewCommand {
  Common common;
  CalibrationArgs calib;
  std::string input, output, path, size = "800x800", projection = "perspective";
  double scale = 100.0, yaw = 0.0, pitch = 0.0, fov = 90.0, top = 0.0, bottom = 0.0;
  bool overwrite = false;
};

// The pixels and metric of a plan's JSON (catageo plan, or run's
// path_*.json): "path" [[x, y], ...] and "metric".
struct DrawnPlan {
  std::vector<cv::Point2d> pixels;
  cv::Scalar colour;
};

DrawnPlan readPlan(const std::string& file) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(readFile(file));
  } catch (const nlohmann::json::exception& e) {
    throw DataError(file, "", std::string("not JSON: ") + e.what());
  }
  if (!j.is_object() || !j.contains("path") || !j["path"].is_array())
    throw DataError(file, "path", "missing: a plan's JSON has \"path\": [[x, y], ...] in pixels");
  DrawnPlan p;
  for (size_t i = 0; i < j["path"].size(); ++i) {
    const nlohmann::json& q = j["path"][i];
    if (!q.is_array() || q.size() != 2 || !q[0].is_number() || !q[1].is_number())
      throw DataError(file, "path", "point " + std::to_string(i) + " is not [x, y]");
    p.pixels.emplace_back(q[0].get<double>(), q[1].get<double>());
  }
  if (p.pixels.size() < 2) throw DataError(file, "path", "fewer than 2 points");
  p.colour = j.value("metric", std::string()) == "euclidean" ? kEuclideanColour : kRiemannianColour;
  return p;
}

ViewProjection projectionOf(const std::string& name) {
  if (name == "cylindrical") return ViewProjection::Cylindrical;
  if (name == "lonlat") return ViewProjection::LonLat;
  return ViewProjection::Perspective;
}

int run(const ViewCommand& o, Kind kind) {
  const char* name = nameOf(kind);
  refuseJsonOnStdout(o.common, o.output, "-o");
  const cv::Size size = parseSize(o.size, "--size");
  const UnifiedCamera cam = loadCamera(o.calib, o.common, name);
  // The bird's-eye view needs the floor: refused before reading the input.
  const FloorPlane floor = kind == Kind::Birdseye ? FloorPlane::of(cam, 1e6) : FloorPlane{};
  ViewOptions vo;
  vo.projection = projectionOf(o.projection);
  vo.size = size;
  vo.yaw = o.yaw, vo.pitch = o.pitch, vo.fov = o.fov, vo.elevation_top = o.top, vo.elevation_bottom = o.bottom;
  cv::Mat mx, my;  // bad view options refused before reading the input too
  if (kind == Kind::Birdseye) birdseyeMaps(cam, floor, size, o.scale, mx, my);
  else if (kind == Kind::Panorama) panoramaMaps(cam, size, mx, my);
  else viewMaps(cam, vo, mx, my);
  const DrawnPlan plan = o.path.empty() ? DrawnPlan{} : readPlan(o.path);
  const cv::Mat input = [&] {  // images, masks and float maps
    const QuietStderr quiet;
    return readImage(o.input, cv::IMREAD_UNCHANGED, cam.imageSize());
  }();
  // Float maps keep their values: TIFF on stdout, and only TIFF files.
  const bool map = input.depth() == CV_32F || input.depth() == CV_64F;
  if (map && !o.path.empty())
    throw InvalidArgument("--path: the view of a float map stays data; draw the path on the view of an image");
  const bool picture = !o.path.empty();
  const std::string format = o.output == "-" ? (map ? ".tiff" : ".png") : "";
  checkImageOutput(o.output, picture ? CV_8UC3 : input.type(), o.overwrite, format);
  verbose(o.common, name, "read " + o.input + " (" + std::to_string(input.channels()) + " channels, " +
                              (map ? "a float map" : "an image") + ")");
  cv::Mat view = remapView(input, mx, my);
  if (picture) {
    ViewPath pieces;
    if (kind == Kind::Birdseye) pieces = {pathToBirdseye(plan.pixels, cam, floor, size, o.scale)};
    else if (kind == Kind::Panorama) pieces = pathToPanoramaPieces(plan.pixels, cam, size);
    else pieces = pathToView(plan.pixels, cam, vo);
    view = drawPaths(view, std::vector<ViewPath>{pieces}, {plan.colour});
    if (kind == Kind::Birdseye) view = withScaleBar(view, o.scale);
  }
  writeImage(o.output, view, o.overwrite, format);
  if (o.output != "-") info(o.common, name, "wrote " + o.output);
  if (o.common.json) {
    nlohmann::json j = {{"view", name}, {"input", o.input}, {"output", o.output},
                        {"width", size.width}, {"height", size.height}, {"float_map", map}};
    if (kind == Kind::Birdseye) j["scale_px_per_m"] = o.scale;
    if (kind == Kind::View)
      j.update({{"projection", o.projection}, {"yaw_deg", o.yaw}, {"pitch_deg", o.pitch}, {"fov_deg", o.fov}});
    j["path"] = o.path.empty() ? nlohmann::json(nullptr) : nlohmann::json(o.path);
    printJson(j);
  }
  return kOk;
}

const char* const kKeep = " Float maps stay float: they are written as TIFF (-o - too), and other formats are "
                          "refused. --path draws a plan's path (catageo plan's JSON, or run's path_*.json; red, "
                          "blue when its metric is euclidean) with its start, goal and a legend";

void add(CLI::App& app, int& exit_code, Kind kind) {
  auto o = std::make_shared<ViewCommand>();
  if (kind == Kind::Panorama) o->size = "1440x240";
  if (kind == Kind::View) o->size = "640x480";
  const char* name = nameOf(kind);
  const char* what = kind == Kind::Birdseye   ? "Bird's-eye (floor orthographic) view of an image or map"
                     : kind == Kind::Panorama ? "Panoramic view of the mirror ring"
                                              : "Perspective, cylindrical or longitude-latitude view in the robot frame";
  CLI::App* sub = app.add_subcommand(name, what);
  const std::string keep = kKeep;
  if (kind == Kind::Birdseye)
    sub->footer("Output pixel (i, j) shows the floor point ((i - (W-1)/2)/s, (j - (H-1)/2)/s, floor_height) of "
                "the sphere frame, s = --scale pixels per metre. Masks are sampled nearest-neighbour, images and "
                "float maps bilinearly." + keep + ", and a scale bar in metres.\n\nExamples:\n"
                "  $ catageo birdseye frame.png --calib C.yaml --scale 100 --size 800x800 -o top.png\n"
                "  $ catageo birdseye clearance.tiff --calib C.yaml -o top_clearance.tiff\n"
                "  $ catageo birdseye frame.png --calib C.yaml --path plan.json -o top_path.png");
  else if (kind == Kind::Panorama)
    sub->footer("Columns are the azimuth from 0 to 2 pi, rows go linearly in elevation from the mirror rim (top) "
                "to the blind spot (bottom)." + keep + "; a path crossing the seam (the left and right edges) is "
                "drawn in two pieces.\n\nExamples:\n"
                "  $ catageo panorama frame.png --calib C.yaml --size 1440x240 -o pano.png\n"
                "  $ catageo panorama frame.png --calib C.yaml --path plan.json -o pano_path.png");
  else
    sub->footer("Views set in the robot frame (x forward = toward the top of the image, y left, z up; azimuth "
                "counter-clockwise from forward, elevation above the floor's plane). perspective: a virtual "
                "pinhole looking at azimuth --yaw and elevation --pitch, f = (W/2) / tan(fov/2). cylindrical "
                "(rows linear in tan elevation) and lonlat (rows linear in elevation): columns linear in "
                "azimuth, the centre at --yaw, the robot's left on the left, --fov up to 360; rows from "
                "--elevation-top to --elevation-bottom (both 0: the mirror's rim to the blind spot). Black "
                "where the camera does not see." + keep + "; a path is cut where it leaves the view or crosses "
                "its seam.\n\nExamples:\n"
                "  $ catageo view frame.png --calib C.yaml --yaw 30 --pitch -20 --fov 90 -o ahead.png\n"
                "  $ catageo view frame.png --calib C.yaml --projection lonlat --fov 360 --size 1440x360 -o ll.png\n"
                "  $ catageo view frame.png --calib C.yaml --projection cylindrical --fov 360 --path plan.json -o cyl.png");
  sub->add_option("input", o->input, "Image, mask or float map of the camera")->required();
  addCalibrationOptions(*sub, o->calib);
  if (kind == Kind::Birdseye)
    sub->add_option("--scale", o->scale, "Pixels per metre")->check(CLI::PositiveNumber)->capture_default_str();
  if (kind == Kind::View) {
    sub->add_option("--projection", o->projection, "perspective, cylindrical or lonlat")
        ->check(CLI::IsMember({"perspective", "cylindrical", "lonlat"}))
        ->capture_default_str();
    sub->add_option("--yaw", o->yaw, "Azimuth of the view's centre [deg], counter-clockwise from forward")
        ->capture_default_str();
    sub->add_option("--pitch", o->pitch, "Perspective: elevation of the optical axis [deg], in [-90, 90]")
        ->capture_default_str();
    sub->add_option("--fov", o->fov, "Horizontal field of view [deg]: (0, 170] perspective, (0, 360] else")
        ->capture_default_str();
    sub->add_option("--elevation-top", o->top, "Cylindrical, lonlat: elevation of the top edge [deg]");
    sub->add_option("--elevation-bottom", o->bottom, "Cylindrical, lonlat: elevation of the bottom edge [deg]");
  }
  sub->add_option("--size", o->size, "Output size WxH")->capture_default_str();
  sub->add_option("--path", o->path, "Draw the path of a plan's JSON on the view");
  sub->add_option("-o,--output", o->output, "Output image (- for stdout: PNG, or TIFF for float maps)")->required();
  sub->add_flag("--overwrite", o->overwrite, "Replace an existing output");
  addCommonOptions(*sub, o->common);
  sub->callback([o, &exit_code, kind, name] { exit_code = guarded(name, [o, kind] { return run(*o, kind); }); });
}

}  // namespace

void addViewCommands(CLI::App& app, int& exit_code) {
  add(app, exit_code, Kind::Birdseye);
  add(app, exit_code, Kind::Panorama);
  add(app, exit_code, Kind::View);
}

}  // namespace catageo::cli
