// SPDX-License-Identifier: GPL-3.0-or-later
//
// catageo/views.hpp: bird's-eye and panoramic views as cv::remap maps.
#include "bindings.hpp"
#include "ndarray.hpp"

#include <catageo/views.hpp>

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
      py::arg("pixels"), py::arg("camera"), py::arg("size"), "A path in image pixels (N x 2) drawn in the panorama.");
}

}  // namespace catageo::python
