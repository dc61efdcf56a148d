# SPDX-License-Identifier: GPL-3.0-or-later
"""Occupancy grids against a disc of free floor of known radius drawn
through the closed-form camera, and the map_server files against their
definition (a PGM as map_server reads it, the YAML's fields)."""

import pathlib

import numpy as np
import pytest

import catageo
from conftest import closed_form_lift, closed_form_project


def robot_to_sphere(xy, h):
    """Floor points (x, y) of the robot frame (x forward = image up, y left =
    image left, z up) to the sphere frame (x right, y down, z to the floor at
    z = h), for a calibration with forward_angle 0."""
    xy = np.atleast_2d(np.asarray(xy, dtype=float))
    return np.column_stack([-xy[:, 1], -xy[:, 0], np.full(len(xy), h)])


def floor_of_pixels(p, uv):
    """The robot-frame floor point (x, y) each pixel sees, NaN above the horizon."""
    s = closed_form_lift(p, uv)
    with np.errstate(divide="ignore", invalid="ignore"):
        X = p.floor_height * s / s[:, 2:3]
    X[~(s[:, 2] > 0)] = np.nan
    return np.column_stack([-X[:, 1], -X[:, 0]])


def disc_mask(p, R):
    """uint8 mask, 255 where the pixel sees floor within R of the robot."""
    W, H = p.image_size
    yy, xx = np.mgrid[0:H, 0:W]
    xy = floor_of_pixels(p, np.column_stack([xx.ravel(), yy.ravel()]))
    with np.errstate(invalid="ignore"):
        inside = np.hypot(xy[:, 0], xy[:, 1]) < R
    return np.where(inside, 255, 0).astype(np.uint8).reshape(H, W)


def floor_pixel_size(p, xy, step=1e-3):
    """The floor size [m] of one pixel at robot point xy: the larger of its
    radial and tangential sizes, by finite differences of the projection."""
    xy = np.asarray(xy, dtype=float)
    radial = xy / np.linalg.norm(xy)
    tangential = np.array([-radial[1], radial[0]])
    u = closed_form_project(p, robot_to_sphere([xy, xy + step * radial, xy + step * tangential], p.floor_height))
    return step / min(np.linalg.norm(u[1] - u[0]), np.linalg.norm(u[2] - u[0]))


def reachable_from_robot(grid):
    """Cells reached from the robot's cell through cells that are not
    occupied, 4-connected."""
    passable = grid.cells != catageo.OccupancyGrid.OCCUPIED
    reach = np.zeros_like(passable)
    reach[grid.cell_of((0.0, 0.0))] = True
    while True:
        grown = reach.copy()
        grown[1:] |= reach[:-1]
        grown[:-1] |= reach[1:]
        grown[:, 1:] |= reach[:, :-1]
        grown[:, :-1] |= reach[:, 1:]
        grown &= passable
        if (grown == reach).all():
            return reach
        reach = grown


def cell_centres(grid):
    H, W = grid.cells.shape
    r, (ox, oy) = grid.resolution, grid.origin
    ii, jj = np.mgrid[0:H, 0:W]
    return ox + (jj + 0.5) * r, oy + (ii + 0.5) * r


@pytest.fixture(scope="module", params=["parabolic", "hyperbolic"])
def disc(request):
    """(camera, R, mask, grid, tolerance e) for a disc of free floor."""
    camera = request.getfixturevalue(request.param)
    p = camera.parameters
    R, r = 2.0, 0.05
    mask = disc_mask(p, R)
    e = 1.5 * max(floor_pixel_size(p, R * np.array([np.cos(a), np.sin(a)]))
                  for a in np.arange(16) * np.pi / 8)
    grid = catageo.occupancy_grid(mask, camera, catageo.FloorPlane.of(camera), resolution=r,
                                  size=(int(3 * R / r), int(2.6 * R / r)))
    return camera, R, mask, grid, e


def test_a_disc_of_free_floor_is_free_inside_occupied_at_its_radius_unknown_behind(disc):
    camera, R, mask, grid, e = disc
    W, H = int(3 * R / 0.05), int(2.6 * R / 0.05)
    assert grid.cells.shape == (H, W) and grid.cells.dtype == np.int8
    assert grid.resolution == 0.05
    # The robot at the centre: the corner of cell (0, 0) at (-W r / 2, -H r / 2).
    assert grid.origin == pytest.approx((-W * 0.05 / 2, -H * 0.05 / 2))
    x, y = cell_centres(grid)
    rho = np.hypot(x, y)
    half = grid.resolution / np.sqrt(2)  # a cell's half-diagonal
    cells = grid.cells
    occupied = cells == catageo.OccupancyGrid.OCCUPIED
    free = cells == catageo.OccupancyGrid.FREE
    unknown = cells == catageo.OccupancyGrid.UNKNOWN
    assert (occupied | free | unknown).all()
    assert np.abs(rho[occupied] - R).max() <= half + e
    assert rho[free].max() <= R + half + e
    assert free[rho + half < R - e].all()  # the footprint too
    assert unknown[rho - half > R + e].all()
    # The ring goes round: at least 90 % of its length in cells, and closed,
    # so nothing beyond it is reached from the robot without crossing it.
    assert occupied.sum() > 0.9 * 2 * np.pi * R / grid.resolution
    reach = reachable_from_robot(grid)
    assert not reach[rho - half > R + e].any()
    assert reach[rho + half < R - e].all()
    assert [grid.count(v) for v in (-1, 0, 100)] == [unknown.sum(), free.sum(), occupied.sum()]


def test_cells_and_floor_points_agree_with_the_layout(disc):
    _, _, _, grid, _ = disc
    H, W = grid.cells.shape
    r, (ox, oy) = grid.resolution, grid.origin
    for i, j in [(0, 0), (H - 1, 0), (0, W - 1), (17, 43), (H // 2, W // 2)]:
        c = grid.cell_centre(i, j)
        assert c == pytest.approx((ox + (j + 0.5) * r, oy + (i + 0.5) * r))
        assert grid.cell_of(c) == (i, j)
    # Row 0 is the lowest y (the robot's right), column 0 the lowest x (behind).
    assert grid.cell_of((0.0, 0.0)) == (H // 2, W // 2)
    assert grid.cell_of((ox + 0.3 * r, oy + 0.7 * r)) == (0, 0)
    assert grid.cell_of((ox - 0.01, 0.0)) is None
    assert grid.cell_of((0.0, -oy + 0.01)) is None


def test_the_footprint_is_free_by_default_and_unknown_on_request(parabolic):
    p = parabolic.parameters
    floor = catageo.FloorPlane.of(parabolic)
    mask = disc_mask(p, 2.0)
    # The blind spot's edge on the floor: the floor point of a pixel at
    # blind_radius from the centre.
    rho_b = np.hypot(*floor_of_pixels(p, [(p.cx + p.blind_radius, p.cy)])[0])
    e = 1.5 * floor_pixel_size(p, (rho_b, 0.0))
    options = catageo.OccupancyOptions(resolution=0.02, size=(100, 100))
    assert options.footprint == catageo.OccupancyGrid.FREE
    free = catageo.occupancy_grid(mask, parabolic, floor, options)
    unknown = catageo.occupancy_grid(mask, parabolic, floor, options, footprint=catageo.OccupancyGrid.UNKNOWN)
    x, y = cell_centres(free)
    rho, half = np.hypot(x, y), free.resolution / np.sqrt(2)
    inner, ring = rho + half < rho_b - e, (rho - half > rho_b + e) & (rho < 0.9)
    assert inner.sum() > 500 and ring.sum() > 500
    assert (free.cells[inner] == 0).all() and (unknown.cells[inner] == -1).all()
    assert (free.cells[ring] == 0).all() and (unknown.cells[ring] == 0).all()
    # The option object is copied, the keyword applied to the copy only.
    assert options.footprint == catageo.OccupancyGrid.FREE
    assert "resolution=0.02" in repr(options) and "size=(100, 100)" in repr(options)


def read_pgm(data):
    """A binary PGM as map_server reads it: magic, width, height, maxval
    (comments from '#' to the line's end), one whitespace byte, the pixels."""
    tokens, k = [], 0
    while len(tokens) < 4:
        while data[k:k + 1].isspace():
            k += 1
        if data[k:k + 1] == b"#":
            k = data.index(b"\n", k) + 1
            continue
        start = k
        while not data[k:k + 1].isspace():
            k += 1
        tokens.append(data[start:k].decode())
    magic, w, h, maxval = tokens[0], int(tokens[1]), int(tokens[2]), int(tokens[3])
    pixels = np.frombuffer(data[k + 1:], np.uint8)
    assert magic == "P5" and maxval == 255 and pixels.size == w * h
    return pixels.reshape(h, w)


def test_the_map_server_files(disc, tmp_path):
    _, _, _, grid, _ = disc
    image = read_pgm(catageo.occupancy_pgm(grid))
    # The image's top row is the grid's last: its lower-left corner is the origin.
    flipped = np.flipud(grid.cells)
    expected = np.full(flipped.shape, 205, np.uint8)
    expected[flipped == 0] = 254
    expected[flipped == 100] = 0
    np.testing.assert_array_equal(image, expected)
    # map_server's trinary reading of the image gives the cells back.
    p = (255 - image.astype(float)) / 255
    back = np.where(p > 0.65, 100, np.where(p < 0.196, 0, -1))
    np.testing.assert_array_equal(np.flipud(back), grid.cells)

    text = catageo.occupancy_yaml(grid, "map.pgm")
    fields = dict(line.split(": ", 1) for line in text.splitlines())
    assert fields["image"] == "map.pgm" and fields["mode"] == "trinary" and fields["negate"] == "0"
    assert float(fields["resolution"]) == grid.resolution
    assert float(fields["occupied_thresh"]) == 0.65 and float(fields["free_thresh"]) == 0.196
    origin = [float(v) for v in fields["origin"].strip("[]").split(",")]
    assert origin == pytest.approx([grid.origin[0], grid.origin[1], 0.0])

    yaml_path = tmp_path / "map.yaml"
    catageo.write_occupancy_map(yaml_path, grid)
    assert sorted(f.name for f in tmp_path.iterdir()) == ["map.pgm", "map.yaml"]
    assert (tmp_path / "map.pgm").read_bytes() == catageo.occupancy_pgm(grid)
    assert yaml_path.read_text() == text
    with pytest.raises(catageo.IoError) as e:
        catageo.write_occupancy_map(str(yaml_path), grid, overwrite=False)
    assert e.value.operation == "write"
    assert yaml_path.read_text() == text


def test_the_image_goes_beside_the_yaml():
    assert catageo.occupancy_image_path("maps/hall.yaml") == "maps/hall.pgm"
    assert catageo.occupancy_image_path("maps/hall.yml") == "maps/hall.pgm"
    assert catageo.occupancy_image_path(pathlib.Path("maps") / "hall") == "maps/hall.pgm"


def test_bad_input_is_refused(parabolic):
    floor = catageo.FloorPlane.of(parabolic)
    mask = np.zeros((600, 800), np.uint8)
    with pytest.raises(catageo.DataError):
        catageo.occupancy_grid(mask[:-1], parabolic, floor)
    with pytest.raises(ValueError, match="free_mask: expected a uint8"):
        catageo.occupancy_grid(mask.astype(np.float32), parabolic, floor)
    with pytest.raises(catageo.InvalidArgument):
        catageo.occupancy_grid(mask, parabolic, floor, resolution=0.0)
    with pytest.raises(catageo.InvalidArgument):
        catageo.occupancy_grid(mask, parabolic, floor, size=(0, 10))
    with pytest.raises(TypeError, match="occupancy_grid"):
        catageo.occupancy_grid(mask, parabolic, floor, cell=0.1)
    with pytest.raises(TypeError, match="OccupancyOptions"):
        catageo.occupancy_grid(mask, parabolic, floor, options=catageo.ViewOptions())
    # A bool mask reads as the uint8 mask it stands for.
    disc = disc_mask(parabolic.parameters, 1.0)
    np.testing.assert_array_equal(catageo.occupancy_grid(disc > 0, parabolic, floor, size=(60, 60)).cells,
                                  catageo.occupancy_grid(disc, parabolic, floor, size=(60, 60)).cells)


def test_extracted_free_space_is_free_up_to_the_robot(parabolic, hall_image):
    # Free space extracted from the hall's render starts a few pixels outside
    # the blind spot; that gap is no obstacle: the nearest obstacle, the box,
    # stands 0.9 m from the robot (the scene's JSON), so no cell within 0.7 m
    # of it is occupied, and the cells around the footprint are free.
    free = catageo.free_space(hall_image, parabolic).mask
    grid = catageo.occupancy_grid(free, parabolic, catageo.FloorPlane.of(parabolic), resolution=0.05, size=(200, 200))
    rows, cols = np.mgrid[:200, :200]
    centres = np.array([grid.cell_centre(int(r), int(c)) for r, c in zip(rows.ravel(), cols.ravel())]).reshape(200, 200, 2)
    rho = np.hypot(centres[..., 0], centres[..., 1])
    near = rho < 0.7
    assert not (grid.cells[near] == catageo.OccupancyGrid.OCCUPIED).any()
    ring = (rho > 0.4) & (rho < 0.6)
    assert (grid.cells[ring] == catageo.OccupancyGrid.FREE).mean() > 0.95
