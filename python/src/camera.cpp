// SPDX-License-Identifier: GPL-3.0-or-later
//
// catageo/camera.hpp: the unified sphere model, its image domain and floor.
#include "bindings.hpp"
#include "ndarray.hpp"

#include <catageo/camera.hpp>

#include <pybind11/stl.h>

#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <utility>

namespace catageo::python {

namespace {

template <int R, int C>
void copyMatx(const cv::Matx<double, R, C>& M, double* out) {
  std::copy(M.val, M.val + R * C, out);
}

// A camera mapping (lift, project, pixelToNormalised) over points, with
// its optional Jacobian.
template <int In, int Out>
using Mapping = bool (UnifiedCamera::*)(const cv::Vec<double, In>&, cv::Vec<double, Out>&,
                                        cv::Matx<double, Out, In>*) const;

template <int In, int Out>
py::object mapCamera(const UnifiedCamera& c, Mapping<In, Out> f, py::handle points, const char* name, bool jacobian) {
  return mapPoints<In, Out>(points, name, [&](const double* x, double* y, double* J) {
    cv::Vec<double, In> in(x);
    cv::Vec<double, Out> out;
    cv::Matx<double, Out, In> d;
    if (!(c.*f)(in, out, J ? &d : nullptr)) return false;
    std::copy(out.val, out.val + Out, y);
    if (J) copyMatx(d, J);
    return true;
  }, jacobian);
}

py::object floorPoints(const UnifiedCamera& camera, const FloorPlane& floor, ArrayLike uv, bool jacobian) {
  return mapPoints<2, 3>(uv, "uv", [&](const double* u, double* X, double* J) {
    cv::Vec3d x;
    cv::Matx32d d;
    if (!floorPoint(camera, floor, {u[0], u[1]}, x, J ? &d : nullptr)) return false;
    std::copy(x.val, x.val + 3, X);
    if (J) copyMatx(d, J);
    return true;
  }, jacobian);
}

// A body mask argument: a copy of the array (the parameters own it), empty
// for None.
cv::Mat bodyMaskArg(ArrayLike mask) { return optionalMatArg(mask, "body_mask", maskSpec()).mat.clone(); }

std::string describe(const CameraParameters& p) {
  std::ostringstream s;
  s << "image_size=(" << p.image_size.width << ", " << p.image_size.height << "), xi=" << p.xi << ", fx=" << p.fx
    << ", fy=" << p.fy << ", cx=" << p.cx << ", cy=" << p.cy << ", skew=" << p.skew << ", distortion=("
    << p.distortion[0] << ", " << p.distortion[1] << ", " << p.distortion[2] << ", " << p.distortion[3]
    << "), blind_radius=" << p.blind_radius << ", rim_radius=" << p.rim_radius
    << ", floor_height=" << p.floor_height << ", forward_angle=" << p.forward_angle
    << (p.body_mask.empty() ? "" : ", body_mask=...");
  return s.str();
}

}  // namespace

void bindCamera(py::module_& m) {
  py::enum_<MirrorType>(m, "MirrorType", "Shape of the mirror (or its absence) of a central catadioptric camera.")
      .value("planar", MirrorType::Planar)
      .value("parabolic", MirrorType::Parabolic)
      .value("hyperbolic", MirrorType::Hyperbolic)
      .value("elliptic", MirrorType::Elliptic)
      .value("none", MirrorType::None, "xi > 1, which no central mirror gives: the model describes a lens");

  py::class_<MirrorGeometry>(m, "MirrorGeometry",
                             "A conic mirror: focal_distance d (between the two foci; unused for a parabola)\n"
                             "and latus_rectum 4p, both in metres.")
      .def(py::init([](MirrorType type, double d, double lr) { return MirrorGeometry{type, d, lr}; }),
           py::arg("type") = MirrorType::Hyperbolic, py::arg("focal_distance") = 0.0, py::arg("latus_rectum") = 0.0)
      .def_readwrite("type", &MirrorGeometry::type, "MirrorType")
      .def_readwrite("focal_distance", &MirrorGeometry::focal_distance, "d [m]")
      .def_readwrite("latus_rectum", &MirrorGeometry::latus_rectum, "4p [m]")
      .def("__repr__", [](const MirrorGeometry& g) {
        std::ostringstream s;
        s << "MirrorGeometry(type=" << toString(g.type) << ", focal_distance=" << g.focal_distance
          << ", latus_rectum=" << g.latus_rectum << ")";
        return s.str();
      });

  py::class_<MirrorParameters>(m, "MirrorParameters",
                               "The sphere model's xi and the second parameter psi of a mirror (Barreto-Araujo).")
      .def(py::init([](double xi, double psi) { return MirrorParameters{xi, psi}; }), py::arg("xi") = 0.0,
           py::arg("psi") = 1.0)
      .def_readwrite("xi", &MirrorParameters::xi, "the sphere model's xi")
      .def_readwrite("psi", &MirrorParameters::psi, "the second parameter psi")
      .def("__repr__", [](const MirrorParameters& p) {
        std::ostringstream s;
        s << "MirrorParameters(xi=" << p.xi << ", psi=" << p.psi << ")";
        return s.str();
      });

  m.def("mirror_parameters", &mirrorParameters, py::arg("mirror"),
        "xi and psi of a mirror. Raises InvalidArgument for a degenerate conic.");

  py::class_<CameraParameters>(m, "CameraParameters",
                               "All parameters of a unified-model camera and its image domain (see Camera).")
      .def(py::init([](cv::Size size, double xi, double fx, double fy, double cx, double cy, double skew,
                       cv::Vec4d distortion, double blind, double rim, double floor_height, double forward_angle,
                       ArrayLike body_mask, std::string body_mask_file) {
             CameraParameters p;
             p.image_size = size;
             p.xi = xi;
             p.fx = fx;
             p.fy = fy;
             p.cx = cx;
             p.cy = cy;
             p.skew = skew;
             p.distortion = distortion;
             p.blind_radius = blind;
             p.rim_radius = rim;
             p.floor_height = floor_height;
             p.forward_angle = forward_angle;
             p.body_mask = bodyMaskArg(body_mask);
             p.body_mask_file = std::move(body_mask_file);
             return p;
           }),
           py::arg("image_size") = cv::Size(), py::arg("xi") = 0.0, py::arg("fx") = 1.0, py::arg("fy") = 1.0,
           py::arg("cx") = 0.0, py::arg("cy") = 0.0, py::arg("skew") = 0.0,
           py::arg("distortion") = cv::Vec4d(0, 0, 0, 0), py::arg("blind_radius") = 0.0,
           py::arg("rim_radius") = 0.0, py::arg("floor_height") = 0.0, py::arg("forward_angle") = 0.0,
           py::arg("body_mask") = py::none(), py::arg("body_mask_file") = "")
      .def_readwrite("image_size", &CameraParameters::image_size, "(width, height) [px]")
      .def_readwrite("xi", &CameraParameters::xi, "mirror parameter, >= 0")
      .def_readwrite("fx", &CameraParameters::fx, "generalised focal length [px]")
      .def_readwrite("fy", &CameraParameters::fy, "generalised focal length [px]")
      .def_readwrite("cx", &CameraParameters::cx, "principal point [px]")
      .def_readwrite("cy", &CameraParameters::cy, "principal point [px]")
      .def_readwrite("skew", &CameraParameters::skew, "K(0, 1) [px]")
      .def_readwrite("distortion", &CameraParameters::distortion, "radial-tangential (k1, k2, p1, p2)")
      .def_readwrite("blind_radius", &CameraParameters::blind_radius,
                     "central blind spot, px about (cx, cy); 0 = none")
      .def_readwrite("rim_radius", &CameraParameters::rim_radius, "mirror rim, px about (cx, cy); 0 = the whole image")
      .def_readwrite("floor_height", &CameraParameters::floor_height,
                     "viewpoint above the floor plane z = h [m]; 0 = unknown")
      .def_readwrite("forward_angle", &CameraParameters::forward_angle,
                     "the robot's forward, degrees counter-clockwise from the top of the image; 0 = the top")
      .def_property(
          "body_mask",
          [](const CameraParameters& p) -> py::object {
            if (p.body_mask.empty()) return py::none();
            return arrayFromMat(p.body_mask.clone());
          },
          [](CameraParameters& p, ArrayLike mask) { p.body_mask = bodyMaskArg(mask); },
          "the robot's own body in the image (H x W uint8, non-zero = body; a copy), or None")
      .def_readwrite("body_mask_file", &CameraParameters::body_mask_file,
                     "where body_mask was read from: the body_mask key resolved from the calibration file's folder (or absolute)")
      .def("__repr__", [](const CameraParameters& p) { return "CameraParameters(" + describe(p) + ")"; });

  py::class_<FloorPlane> floor_plane(m, "FloorPlane",
                         "The floor: the plane normal . X = height of the sphere frame, and the largest floor\n"
                         "radius [m] about the foot of the viewpoint that the floor metric and views consider.");
  py::class_<UnifiedCamera> cam(
      m, "Camera",
      "A calibrated central catadioptric camera (catageo::UnifiedCamera): the unified sphere model\n"
      "\n"
      "    project:  s = X / |X|,  m = (sx, sy) / (sz + xi),  m_d = distort(m),  u = K m_d\n"
      "    lift:     m = undistort(K^-1 u),  r2 = |m|^2,\n"
      "              a = (xi + sqrt(1 + (1 - xi^2) r2)) / (1 + r2),  s = (a x, a y, a - xi)\n"
      "\n"
      "X and s are in the sphere frame of the single effective viewpoint; its +z axis lifts from\n"
      "the principal point. Pixel centres are at integer coordinates, as in OpenCV. Immutable.\n"
      "Point arguments take one point or an (N, k) array; results follow the same shape, NaN\n"
      "where a point is undefined. Camera(parameters) or Camera(image_size=..., xi=..., ...).");
  cam.def(py::init<const CameraParameters&>(), py::arg("parameters"),
          "Validates the parameters; raises InvalidArgument naming the bad one, SizeLimitError for\n"
          "an image beyond max_image_pixels().")
      .def(py::init([](const py::kwargs& kwargs) {
             py::object p = py::cast(CameraParameters{});
             applyKeywords(p, kwargs, "Camera");
             return UnifiedCamera(p.cast<CameraParameters>());
           }),
           "The same from CameraParameters' fields as keywords.")
      .def_static("from_mirror", &UnifiedCamera::fromMirror, py::arg("mirror"), py::arg("lens_scale"),
                  py::arg("image_size"), py::arg("principal_point"), py::arg("blind_radius") = 0.0,
                  py::arg("rim_radius") = 0.0,
                  "A camera built from its mirror: lens_scale is the lens focal length in pixels for a\n"
                  "pinhole at the outer focus (hyperbolic, elliptic, planar), giving fx = fy = f (psi - xi),\n"
                  "or the orthographic scale in pixels per metre for a parabolic mirror, fx = fy = 2 p s.")
      .def_static("from_paper_notation", &UnifiedCamera::fromPaperNotation, py::arg("n"), py::arg("v"),
                  py::arg("fx"), py::arg("fy"), py::arg("principal_point"), py::arg("image_size"),
                  "A camera in the paper's notation: projection centre N = (0, 0, n) and image plane z = v\n"
                  "of the unit sphere's frame, so xi = -n and normalised coordinates scale by (v - n).")
      .def_property_readonly(
          "parameters", [](const UnifiedCamera& c) { return c.parameters(); },  // a copy: cameras are immutable
          "CameraParameters (a copy)")
      .def_property_readonly("xi", &UnifiedCamera::xi, "The mirror parameter xi.")
      .def_property_readonly("image_size", &UnifiedCamera::imageSize, "(width, height) [px]")
      .def_property_readonly("principal_point", &UnifiedCamera::principalPoint, "(cx, cy) [px]")
      .def_property_readonly("camera_matrix", &UnifiedCamera::cameraMatrix, "K, 3 x 3.")
      .def_property_readonly("has_distortion", &UnifiedCamera::hasDistortion, "Any non-zero distortion term.")
      .def_property_readonly("mirror_type", &UnifiedCamera::mirrorType,
                             "The mirror family implied by xi: 0 planar, 1 parabolic, between them hyperbolic, above\n"
                             "1 none (no central mirror has such an xi).")
      .def_property_readonly("effective_rim_radius", &UnifiedCamera::effectiveRimRadius,
                             "Rim radius, or that of the largest circle about the principal point inside\n"
                             "the image when the calibration gives none [px].")
      .def_property_readonly("horizon_radius", &UnifiedCamera::horizonRadius,
                             "Radius [px] of the image of the horizon (sz = 0) along +x; inf for xi = 0.")
      .def(
          "lift",
          [](const UnifiedCamera& c, ArrayLike uv, bool jacobian) {
            return mapCamera<2, 3>(c, &UnifiedCamera::lift, uv, "uv", jacobian);
          },
          py::arg("uv"), py::arg("jacobian") = false,
          "Lifts pixels (N x 2, or one (u, v)) to unit rays (N x 3); NaN where the model has no\n"
          "preimage. With jacobian=True returns (s, ds_du), ds_du N x 3 x 2.")
      .def(
          "project",
          [](const UnifiedCamera& c, ArrayLike xyz, bool jacobian) {
            return mapCamera<3, 2>(c, &UnifiedCamera::project, xyz, "xyz", jacobian);
          },
          py::arg("xyz"), py::arg("jacobian") = false,
          "Projects points (N x 3, any non-zero length, or one (x, y, z)) to pixels (N x 2); NaN\n"
          "where the model does not see them once (sz > -min(xi, 1/xi); sz > 0 for xi = 0). With\n"
          "jacobian=True returns (uv, du_dX), du_dX N x 2 x 3.")
      .def(
          "pixel_to_normalised",
          [](const UnifiedCamera& c, ArrayLike uv, bool jacobian) {
            return mapCamera<2, 2>(c, &UnifiedCamera::pixelToNormalised, uv, "uv", jacobian);
          },
          py::arg("uv"), py::arg("jacobian") = false,
          "Normalised (undistorted) coordinates m of pixels, and with jacobian=True dm/du.")
      .def(
          "radius", [](const UnifiedCamera& c, ArrayLike uv) { return mapPixels<double>(uv, "uv", [&](auto u) { return c.radius(u); }); },
          py::arg("uv"), "Distance of pixels from the principal point [px].")
      .def(
          "in_mirror",
          [](const UnifiedCamera& c, ArrayLike uv) { return mapPixels<bool>(uv, "uv", [&](auto u) { return c.inMirror(u); }); },
          py::arg("uv"), "Inside the image, outside the blind spot, inside the rim, and liftable.")
      .def(
          "domain_mask", [](const UnifiedCamera& c) { return arrayFromMat(c.domainMask()); },
          "The image domain as an H x W uint8 mask (255 = in_mirror).")
      .def(
          "footprint_mask", [](const UnifiedCamera& c) { return arrayFromMat(c.footprintMask()); },
          "The robot's footprint in the image: the blind spot and the body mask (H x W uint8, 255).")
      .def_property_readonly("has_body_mask", &UnifiedCamera::hasBodyMask, "The calibration has a body mask.")
      .def(
          "footprint_core_radius",
          [](const UnifiedCamera& c) { return released([&] { return c.footprintCoreRadius(); }); },
          "The radius [px] about the principal point out to which the footprint covers at least a\n"
          "quarter of each circle: the robot's chassis, not the struts or cables that run on to the\n"
          "rim. The blind radius without a body mask.")
      .def(
          "robot_footprint", [](const UnifiedCamera& c) { return arrayFromMat(released([&] { return c.robotFootprint(); })); },
          "The robot's own place on the floor as planning sees it (free: plans may start there):\n"
          "the blind spot and the body mask within footprint_core_radius() (H x W uint8, 255).")
      .def(
          "floor_points",
          [](const UnifiedCamera& c, ArrayLike uv, const std::optional<FloorPlane>& floor, bool jacobian) {
            return floorPoints(c, floor ? *floor : FloorPlane::of(c), uv, jacobian);
          },
          py::arg("uv"), py::arg("floor") = py::none(), py::arg("jacobian") = false,
          "Floor points [m] of pixels: X = h s / (n . s) on `floor` (by default the camera's floor\n"
          "z = floor_height); NaN above the horizon, beyond max_radius or where u does not lift.")
      .def("__repr__", [](const UnifiedCamera& c) { return "Camera(" + describe(c.parameters()) + ")"; });
  m.attr("UnifiedCamera") = cam;

  floor_plane
      .def(py::init([](cv::Vec3d normal, double height, double max_radius) {
             FloorPlane f;
             f.normal = normal;
             f.height = height;
             f.max_radius = max_radius;
             return f;
           }),
           py::arg("normal") = cv::Vec3d(0, 0, 1), py::arg("height") = 0.0, py::arg("max_radius") = 10.0)
      .def_static("of", &FloorPlane::of, py::arg("camera"), py::arg("max_radius") = 10.0,
                  "The camera's floor z = floor_height (InvalidArgument if it has none).")
      .def_readwrite("normal", &FloorPlane::normal, "unit normal, towards the floor")
      .def_readwrite("height", &FloorPlane::height, "h [m], > 0")
      .def_readwrite("max_radius", &FloorPlane::max_radius, "[m]")
      .def("__repr__", [](const FloorPlane& f) {
        std::ostringstream s;
        s << "FloorPlane(normal=(" << f.normal[0] << ", " << f.normal[1] << ", " << f.normal[2]
          << "), height=" << f.height << ", max_radius=" << f.max_radius << ")";
        return s.str();
      });

  py::class_<RobotFrame>(m, "RobotFrame",
                         "The robot frame of every floor output: origin on the floor below the viewpoint, z up,\n"
                         "x forward (toward the top of the image, turned by forward_angle), y to the robot's\n"
                         "left; metres. X_robot = robot_R_sphere (X_sphere - origin).")
      .def(py::init<>())
      .def_static("of", &RobotFrame::of, py::arg("camera"), py::arg("floor"), "The robot frame of a camera over its floor.")
      .def_readwrite("robot_R_sphere", &RobotFrame::robot_R_sphere, "rows: the robot's axes in the sphere frame (3 x 3)")
      .def_readwrite("origin", &RobotFrame::origin, "the foot of the viewpoint, sphere frame [m]")
      .def(
          "to_robot",
          [](const RobotFrame& f, ArrayLike X) {
            return mapPoints<3, 3>(X, "X_sphere", [&](const double* x, double* y, double*) {
              const cv::Vec3d r = f.toRobot({x[0], x[1], x[2]});
              std::copy(r.val, r.val + 3, y);
              return true;
            });
          },
          py::arg("X_sphere"), "Points (one (x, y, z) or N x 3) of the sphere frame in the robot frame.")
      .def(
          "to_sphere",
          [](const RobotFrame& f, ArrayLike X) {
            return mapPoints<3, 3>(X, "X_robot", [&](const double* x, double* y, double*) {
              const cv::Vec3d r = f.toSphere({x[0], x[1], x[2]});
              std::copy(r.val, r.val + 3, y);
              return true;
            });
          },
          py::arg("X_robot"), "Points (one (x, y, z) or N x 3) of the robot frame in the sphere frame.");

  m.def(
      "pixel_to_robot",
      [](const UnifiedCamera& camera, const FloorPlane& floor, ArrayLike uv) {
        return mapPoints<2, 2>(uv, "uv", [&](const double* u, double* xy, double*) {
          cv::Vec2d r;
          if (!pixelToRobot(camera, floor, {u[0], u[1]}, r)) return false;
          std::copy(r.val, r.val + 2, xy);
          return true;
        });
      },
      py::arg("camera"), py::arg("floor"), py::arg("uv"),
      "The floor points (x, y) of the robot frame [m] seen at pixels (one (u, v) or N x 2); NaN\n"
      "where there is no floor point.");
  m.def(
      "robot_to_pixel",
      [](const UnifiedCamera& camera, const FloorPlane& floor, ArrayLike xy) {
        return mapPoints<2, 2>(xy, "xy", [&](const double* x, double* u, double*) {
          cv::Vec2d r;
          if (!robotToPixel(camera, floor, {x[0], x[1]}, r)) return false;
          std::copy(r.val, r.val + 2, u);
          return true;
        });
      },
      py::arg("camera"), py::arg("floor"), py::arg("xy"),
      "The pixels where floor points (x, y) of the robot frame [m] are seen; NaN where the camera\n"
      "does not see them.");

  m.def(
      "robot_pixel",
      [](const UnifiedCamera& camera, const std::optional<FloorPlane>& floor) {
        return robotPixel(camera, floor ? *floor : FloorPlane{});
      },
      py::arg("camera"), py::arg("floor") = py::none(),
      "The pixel (x, y) of the robot itself: where the floor point below the viewpoint (the robot\n"
      "frame's origin) is seen, inside the blind spot; the principal point for the default floor\n"
      "z = h (only the floor's normal matters, so a camera without floor_height has one too).\n"
      "Plans start there to start from the robot.");

  m.def("floor_point", &floorPoints, py::arg("camera"), py::arg("floor"), py::arg("uv"), py::arg("jacobian") = false,
        "The floor points X = h s / (n . s) seen at pixels uv (one (u, v) or N x 2), NaN where not\n"
        "on the floor; with jacobian=True also dX/du (N x 3 x 2).");
}

}  // namespace catageo::python
