# SPDX-License-Identifier: GPL-3.0-or-later
"""The catageo::Error family as Python exceptions, raised by real failures,
and wrong arguments as clear ValueErrors and TypeErrors."""

import numpy as np
import pytest

import catageo
from conftest import SCENES, TEST_DATA


def test_the_hierarchy():
    E = catageo
    for cls in (E.InvalidArgument, E.DataError, E.SizeLimitError, E.IoError, E.PlanningError, E.GeodesicError):
        assert issubclass(cls, E.Error) and cls.__module__ == "catageo" and cls.__doc__
    assert issubclass(E.Error, Exception) and not issubclass(E.Error, ValueError)
    assert issubclass(E.DataError, ValueError) and issubclass(E.InvalidArgument, ValueError)
    assert issubclass(E.SizeLimitError, E.DataError)
    assert issubclass(E.IoError, OSError)
    assert not issubclass(E.PlanningError, ValueError) and not issubclass(E.GeodesicError, ValueError)


def test_io_errors_name_the_path(tmp_path):
    missing = tmp_path / "missing.yaml"
    with pytest.raises(catageo.IoError) as e:
        catageo.read_calibration(missing)
    assert isinstance(e.value, OSError) and e.value.path == str(missing) and e.value.operation == "read"
    assert str(missing) in str(e.value)
    with pytest.raises(OSError):  # caught as Python's own
        catageo.read_image(missing)


@pytest.mark.parametrize("name, field", [("missing_fy.yaml", "fy"), ("string_xi.yaml", "xi"),
                                         ("negative_xi.yaml", "xi"), ("short_distortion.yaml", "distortion")])
def test_data_errors_name_the_file_and_the_field(name, field):
    path = TEST_DATA / "bad" / name
    with pytest.raises(catageo.DataError) as e:
        catageo.read_calibration(path)
    assert e.value.source == str(path) and e.value.field == field
    assert str(path) in str(e.value) and isinstance(e.value, ValueError)


def test_size_limit_errors_carry_the_limit():
    with pytest.raises(catageo.SizeLimitError) as e:
        catageo.read_calibration(TEST_DATA / "bad" / "huge_image.yaml")
    assert e.value.limit == catageo.max_image_pixels() and "CATAGEO_MAX_PIXELS" in str(e.value)
    with pytest.raises(catageo.SizeLimitError):
        catageo.mesh_from_mask(np.full((400, 400), 255, np.uint8), max_edge=2.0, max_vertices=100)


def test_invalid_arguments(parabolic):
    with pytest.raises(catageo.InvalidArgument, match="xi"):
        catageo.Camera(image_size=(800, 600), xi=-1.0, fx=1.0, fy=1.0)
    with pytest.raises(catageo.InvalidArgument):
        catageo.MetricField.constant([[1.0, 2.0], [2.0, 1.0]])  # not positive definite
    with pytest.raises(catageo.DataError, match="floor_height"):  # the calibration lacks a field
        catageo.FloorPlane.of(catageo.Camera(image_size=(10, 10), xi=1.0, fx=5.0, fy=5.0))
    with pytest.raises(catageo.InvalidArgument, match="outside the mirror"):
        catageo.distance(parabolic, sources=[(399.5, 299.5)])
    with pytest.raises(catageo.InvalidArgument, match="not both"):
        catageo.distance(parabolic, sources=[(500, 300)], mask=np.zeros((600, 800), np.uint8))
    with pytest.raises(catageo.InvalidArgument, match="metric must be"):
        catageo.distance(parabolic, sources=[(500, 300)], metric="manhattan")
    mesh = catageo.grid_mesh((10, 10))
    with pytest.raises(IndexError):
        mesh.neighbour(10**6, 0)
    with pytest.raises(catageo.InvalidArgument, match="one per vertex"):
        mesh.interpolate(np.zeros(3), (1.0, 1.0))
    with pytest.raises(catageo.InvalidArgument):
        catageo.TriangleMesh([[0, 0], [1, 0], [2, 0]], [[0, 1, 2]])  # degenerate


def test_geodesic_errors():
    fm = catageo.FastMarching(catageo.grid_mesh((20, 20)), catageo.MetricField.euclidean())
    fm.add_source_point((10.0, 10.0))
    fm.solve()
    with pytest.raises(catageo.GeodesicError):
        fm.backtrack((50.0, 50.0))  # outside the mesh


def test_wrong_arrays_are_value_errors_naming_the_argument(parabolic):
    with pytest.raises(ValueError, match=r"uv: expected points of shape \(N, 2\) or \(2,\), got shape \(4, 3\)"):
        parabolic.lift(np.zeros((4, 3)))
    with pytest.raises(ValueError, match="xyz: expected"):
        parabolic.project([1.0, 2.0])
    with pytest.raises(ValueError, match="uv: expected numbers"):
        parabolic.lift(["a", "b"])
    with pytest.raises(TypeError):
        parabolic.lift(None)
    with pytest.raises(ValueError, match="mask: expected a uint8 .or bool. array"):
        catageo.plan(np.zeros((600, 800), np.float32), parabolic, (500, 300), (300, 300))
    with pytest.raises(ValueError, match=r"mask: expected .* got a uint8 array of shape \(600, 800, 3\)"):
        catageo.plan(np.zeros((600, 800, 3), np.uint8), parabolic, (500, 300), (300, 300))
    with pytest.raises(ValueError, match=r"expected a point \(x, y\) of shape \(2,\), got shape \(3,\)"):
        catageo.plan(np.zeros((600, 800), np.uint8), parabolic, (500, 300, 1), (300, 300))
    with pytest.raises(ValueError, match="size"):
        catageo.grid_mesh((10.5, 10))
    with pytest.raises(TypeError):
        catageo.plan(np.zeros((600, 800), np.uint8), parabolic, "start", (300, 300))
    with pytest.raises(TypeError, match="unexpected keyword argument 'max_edges'"):
        catageo.mesh_from_mask(np.zeros((10, 10), np.uint8), max_edges=3)
    with pytest.raises(TypeError, match="options must be a PlanningOptions"):
        catageo.plan(np.zeros((600, 800), np.uint8), parabolic, (500, 300), (300, 300), options=object())
    image = catageo.read_image(SCENES / "obstacles_indoor_parabolic.png")
    with pytest.raises(ValueError, match="dtype|float64"):
        catageo.MetricField.colour(image.astype(np.complex64))


def test_a_python_metric_s_errors_come_through_the_solver():
    def metric(x, y):
        if x > 10:
            raise RuntimeError(f"no metric at x = {x}")
        return [[1.0, 0.0], [0.0, 1.0]]

    with pytest.raises(RuntimeError, match="no metric at x = 11"):
        catageo.FastMarching(catageo.grid_mesh((20, 20)), catageo.MetricField.from_function(metric))
    with pytest.raises(ValueError, match="2 x 2 matrix"):
        catageo.FastMarching(catageo.grid_mesh((5, 5)), catageo.MetricField.from_function(lambda x, y: 3.0))
    assert catageo.MetricField.from_function(lambda x, y: None).evaluate((1.0, 1.0)) is None
