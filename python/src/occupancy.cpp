// SPDX-License-Identifier: GPL-3.0-or-later
//
// catageo/occupancy.hpp: occupancy grids in the robot frame, as ROS
// map_server reads them.
#include "bindings.hpp"
#include "ndarray.hpp"

#include <catageo/occupancy.hpp>

#include <sstream>

namespace catageo::python {

void bindOccupancy(py::module_& m) {
  py::class_<OccupancyOptions>(m, "OccupancyOptions", "Size, resolution and footprint of an occupancy grid (keywords: the fields).")
      .def(py::init([](const py::kwargs& kwargs) {
        py::object o = py::cast(OccupancyOptions{});
        applyKeywords(o, kwargs, "OccupancyOptions");
        return o.cast<OccupancyOptions>();
      }))
      .def_readwrite("resolution", &OccupancyOptions::resolution, "cell side [m] (0.05)")
      .def_readwrite("size", &OccupancyOptions::size,
                     "cells (width along the robot's x, height along its y) ((200, 200))")
      .def_readwrite("footprint", &OccupancyOptions::footprint,
                     "value of footprint cells no ray sees: OccupancyGrid.FREE (the default) or UNKNOWN")
      .def("__repr__", [](const OccupancyOptions& o) {
        std::ostringstream s;
        s << "OccupancyOptions(resolution=" << o.resolution << ", size=(" << o.size.width << ", " << o.size.height
          << "), footprint=" << int(o.footprint) << ")";
        return s.str();
      });

  py::class_<OccupancyGrid> grid(m, "OccupancyGrid",
                                 "An occupancy grid in the robot frame, the robot at its centre, laid out as\n"
                                 "nav_msgs/OccupancyGrid: cell (row i, column j) covers x in [origin.x + j r, ...),\n"
                                 "y in [origin.y + i r, ...); row 0 is the lowest y.");
  grid.attr("UNKNOWN") = int(OccupancyGrid::kUnknown);
  grid.attr("FREE") = int(OccupancyGrid::kFree);
  grid.attr("OCCUPIED") = int(OccupancyGrid::kOccupied);
  grid.def_property_readonly(
          "cells", [](const OccupancyGrid& g) { return arrayFromMat(g.cells); },
          "H x W int8: -1 unknown, 0 free, 100 occupied (nav_msgs values), sharing the grid's memory")
      .def_readonly("resolution", &OccupancyGrid::resolution, "cell side r [m]")
      .def_readonly("origin", &OccupancyGrid::origin, "(x, y) of the corner of cell (0, 0) in the robot frame [m]")
      .def("cell_centre", &OccupancyGrid::cellCentre, py::arg("row"), py::arg("col"),
           "The centre (x, y) of cell (row, col) in the robot frame [m].")
      .def(
          "cell_of",
          [](const OccupancyGrid& g, const cv::Point2d& xy) -> py::object {
            int row, col;
            if (!g.cellOf(xy, row, col)) return py::none();
            return py::make_tuple(row, col);
          },
          py::arg("xy"), "The cell (row, col) holding floor point (x, y) of the robot frame, or None outside the grid.")
      .def("count", &OccupancyGrid::count, py::arg("value"), "The number of cells of one value.");

  m.def(
      "occupancy_grid",
      [](ArrayLike free_mask, const UnifiedCamera& camera, const FloorPlane& floor, const py::object& options,
         const py::kwargs& kwargs) {
        const MatArg mask = matArg(free_mask, "free_mask", maskSpec());
        const OccupancyOptions o = optionsFrom<OccupancyOptions>(options, kwargs, "occupancy_grid");
        return released([&] { return occupancyGrid(mask.mat, camera, floor, o); });
      },
      py::arg("free_mask"), py::arg("camera"), py::arg("floor"), py::arg("options") = py::none(),
      "The occupancy grid of a free-space mask (H x W uint8 or bool, non-zero = free) seen by `camera`\n"
      "over `floor`, from rays cast on the floor from the robot: free where the floor is seen free,\n"
      "occupied at the foot of an obstacle (the first seen non-free point of a ray), unknown behind\n"
      "it and where the floor is not seen. The blind spot and the camera's body mask are the robot's\n"
      "footprint (free by default). Options as an OccupancyOptions or its fields' keywords\n"
      "(resolution=..., size=...). InvalidArgument for a bad resolution or size (at most 16384\n"
      "cells a side), DataError for a mask of another size than the calibration's. Releases the GIL.");
  m.def(
      "occupancy_pgm", [](const OccupancyGrid& g) { return py::bytes(occupancyPgm(g)); }, py::arg("grid"),
      "The map_server image of a grid: binary PGM bytes, its first row the grid's last; 254 free,\n"
      "0 occupied, 205 unknown.");
  m.def("occupancy_yaml", &occupancyYaml, py::arg("grid"), py::arg("image"),
        "The map_server YAML of a grid whose image is `image` (relative to the YAML's folder): mode\n"
        "trinary, negate 0, occupied_thresh 0.65, free_thresh 0.196, origin [origin.x, origin.y, 0].");
  m.def(
      "write_occupancy_map",
      [](PathLike yaml_path, const OccupancyGrid& g, bool overwrite) {
        const std::string p = pathArg(yaml_path);
        released([&] { writeOccupancyMap(p, g, overwrite); });
      },
      py::arg("yaml_path"), py::arg("grid"), py::arg("overwrite") = true,
      "Writes the YAML and, beside it, the PGM (occupancy_image_path), each atomically, the PGM\n"
      "first. With overwrite=False nothing is written if either exists. IoError naming the file.");
  m.def(
      "occupancy_image_path", [](PathLike yaml_path) { return occupancyImagePath(pathArg(yaml_path)); },
      py::arg("yaml_path"), "The path of the PGM that write_occupancy_map writes beside yaml_path.");
}

}  // namespace catageo::python
