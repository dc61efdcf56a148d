// SPDX-License-Identifier: GPL-3.0-or-later
//
// catageo/views.hpp: bird's-eye, panoramic, perspective, cylindrical and
// longitude-latitude views as cv::remap maps, and paths drawn in them.
#include "bindings.hpp"
#include "ndarray.hpp"

#include <catageo/views.hpp>

#include <pybind11/stl.h>

#include <sstream>

namespace catageo::python {

namespace {

// remapView takes images, masks and float maps.
const ArraySpec& viewInputSpec() {
  static const ArraySpec spec{{CV_8U, CV_16U, CV_32F, CV_64F}, {1, 3, 4}, true, 1};
  return spec;
}

const ArraySpec& mapSpec() {
  static const ArraySpec spec{{CV_32F}, {1}, false, 1};
  return spec;
}

py::tuple maps(cv::Mat& x, cv::Mat& y) { return py::make_tuple(arrayFromMat(std::move(x)), arrayFromMat(std::move(y))); }

}  // namespace

void bindViews(py::module_& m) {
  m.def(
      "birdseye_maps",
      [](const UnifiedCamera& camera, const FloorPlane& floor, cv::Size size, double scale) {
        cv::Mat x, y;
        {
          py::gil_scoped_release release;
          birdseyeMaps(camera, floor, size, scale, x, y);
        }
        return maps(x, y);
      },
      py::arg("camera"), py::arg("floor"), py::arg("size"), py::arg("scale"),
      "The remap maps (map_x, map_y), H x W float32, -1 where the camera does not see that floor\n"
      "point, of a bird's-eye view of size (width, height) at `scale` pixels per metre: output\n"
      "pixel (i, j) shows the floor point ((i - (W-1)/2) / s, (j - (H-1)/2) / s, floor height).\n"
      "They go straight into cv2.remap.");
  m.def(
      "panorama_maps",
      [](const UnifiedCamera& camera, cv::Size size) {
        cv::Mat x, y;
        {
          py::gil_scoped_release release;
          panoramaMaps(camera, size, x, y);
        }
        return maps(x, y);
      },
      py::arg("camera"), py::arg("size"),
      "The maps (map_x, map_y) of a panorama of size (width, height): columns are the azimuth\n"
      "atan2(y, x) from 0 to 2 pi, rows go linearly in elevation from the rim (top) to the blind\n"
      "spot (bottom).");
  m.def(
      "remap_view",
      [](ArrayLike image, ArrayLike map_x, ArrayLike map_y) {
        const MatArg img = matArg(image, "image", viewInputSpec());
        const MatArg mx = matArg(map_x, "map_x", mapSpec()), my = matArg(map_y, "map_y", mapSpec());
        return arrayFromMat(released([&] { return remapView(img.mat, mx.mat, my.mat); }));
      },
      py::arg("image"), py::arg("map_x"), py::arg("map_y"),
      "Applies maps to an image, mask or float map: nearest neighbour for uint8 single-channel\n"
      "masks, bilinear otherwise; 0 (NaN for float maps) where the camera sees nothing.");
  m.def("floor_to_birdseye", &floorToBirdseye, py::arg("floor_point"), py::arg("floor"), py::arg("size"),
        py::arg("scale"), "The bird's-eye pixel (x, y) of a floor point (x, y, z) of the sphere frame.");
  m.def(
      "path_to_birdseye",
      [](ArrayLike pixels, const UnifiedCamera& camera, const FloorPlane& floor, cv::Size size, double scale) {
        const std::vector<cv::Point2d> p = points2d(pixels, "pixels");
        return arrayFromPoints(pathToBirdseye(p, camera, floor, size, scale));
      },
      py::arg("pixels"), py::arg("camera"), py::arg("floor"), py::arg("size"), py::arg("scale"),
      "A path in image pixels (N x 2) drawn in the bird's-eye view (points not on the floor are\n"
      "dropped): M x 2.");
  m.def(
      "path_to_panorama",
      [](ArrayLike pixels, const UnifiedCamera& camera, cv::Size size) {
        const std::vector<cv::Point2d> p = points2d(pixels, "pixels");
        return arrayFromPoints(pathToPanorama(p, camera, size));
      },
      py::arg("pixels"), py::arg("camera"), py::arg("size"),
      "A path in image pixels (N x 2) drawn in the panorama, point for point: a path that crosses\n"
      "the seam jumps across the width; path_to_panorama_pieces cuts it there.");
  m.def(
      "path_to_panorama_pieces",
      [](ArrayLike pixels, const UnifiedCamera& camera, cv::Size size) {
        const std::vector<cv::Point2d> p = points2d(pixels, "pixels");
        return listOfPolylines(pathToPanoramaPieces(p, camera, size));
      },
      py::arg("pixels"), py::arg("camera"), py::arg("size"),
      "path_to_panorama cut where the path crosses the seam (azimuth 0 = 2 pi): a list of M x 2\n"
      "arrays, one polyline each; the piece before ends on one edge and the piece after starts on\n"
      "the other, at the elevation interpolated at the seam.");

  py::enum_<ViewProjection>(m, "ViewProjection", "The projections of views set in the robot frame.")
      .value("perspective", ViewProjection::Perspective,
             "a virtual pinhole: f = (W/2) / tan(fov/2), optical axis at azimuth yaw and elevation pitch")
      .value("cylindrical", ViewProjection::Cylindrical, "columns linear in azimuth, rows linear in tan(elevation)")
      .value("lonlat", ViewProjection::LonLat, "columns linear in azimuth, rows linear in elevation");
  py::class_<ViewOptions>(m, "ViewOptions",
                          "A view set in the robot frame (keywords: the fields). Azimuth psi counter-clockwise\n"
                          "from the robot's forward about its up axis; cylindrical and lon-lat column i looks at\n"
                          "psi = yaw + fov/2 - (i + 1/2) fov / W, the robot's left on the view's left.")
      .def(py::init([](const py::kwargs& kwargs) {
        py::object o = py::cast(ViewOptions{});
        applyKeywords(o, kwargs, "ViewOptions");
        return o.cast<ViewOptions>();
      }))
      .def_readwrite("projection", &ViewOptions::projection, "ViewProjection (perspective)")
      .def_readwrite("size", &ViewOptions::size, "output (width, height) [px] ((640, 480))")
      .def_readwrite("yaw", &ViewOptions::yaw, "azimuth of the view's centre [deg], counter-clockwise from forward (0)")
      .def_readwrite("pitch", &ViewOptions::pitch, "perspective: elevation of the optical axis [deg], in [-90, 90] (0)")
      .def_readwrite("fov", &ViewOptions::fov,
                     "horizontal field of view [deg]: (0, 170] perspective, (0, 360] otherwise (90)")
      .def_readwrite("elevation_top", &ViewOptions::elevation_top,
                     "cylindrical and lon-lat: elevation of the top edge [deg]; both 0 = the mirror's (0)")
      .def_readwrite("elevation_bottom", &ViewOptions::elevation_bottom,
                     "cylindrical and lon-lat: elevation of the bottom edge [deg] (0)")
      .def("__repr__", [](const ViewOptions& o) {
        std::ostringstream s;
        s << "ViewOptions(projection=" << toString(o.projection) << ", size=(" << o.size.width << ", "
          << o.size.height << "), yaw=" << o.yaw << ", pitch=" << o.pitch << ", fov=" << o.fov
          << ", elevation_top=" << o.elevation_top << ", elevation_bottom=" << o.elevation_bottom << ")";
        return s.str();
      });
  m.def(
      "view_maps",
      [](const UnifiedCamera& camera, const ViewOptions& view) {
        cv::Mat x, y;
        {
          py::gil_scoped_release release;
          viewMaps(camera, view, x, y);
        }
        return maps(x, y);
      },
      py::arg("camera"), py::arg("view"),
      "The remap maps (map_x, map_y), H x W float32, -1 where the camera does not see that\n"
      "direction, of a perspective, cylindrical or lon-lat view (a ViewOptions). InvalidArgument for\n"
      "bad options.");
  m.def(
      "direction_to_view",
      [](const UnifiedCamera& camera, const ViewOptions& view, const cv::Vec3d& d) -> py::object {
        cv::Point2d p;
        if (!directionToView(camera, view, d, p)) return py::none();
        return py::cast(p);
      },
      py::arg("camera"), py::arg("view"), py::arg("d"),
      "The view pixel (x, y) of direction d (x, y, z) of the robot frame, or None where the view has\n"
      "none (behind a perspective camera, straight up or down).");
  m.def("view_to_direction", &viewToDirection, py::arg("camera"), py::arg("view"), py::arg("pixel"),
        "The unit direction (x, y, z) of the robot frame seen at view pixel (x, y).");
  m.def(
      "path_to_view",
      [](ArrayLike pixels, const UnifiedCamera& camera, const ViewOptions& view) {
        const std::vector<cv::Point2d> p = points2d(pixels, "pixels");
        return listOfPolylines(released([&] { return pathToView(p, camera, view); }));
      },
      py::arg("pixels"), py::arg("camera"), py::arg("view"),
      "A path in image pixels (N x 2) drawn in a view: a list of M x 2 arrays, cut where a point has\n"
      "no pixel in the view (behind a perspective camera) and at a 360-degree view's seam.");
}

}  // namespace catageo::python
