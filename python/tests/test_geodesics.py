# SPDX-License-Identifier: GPL-3.0-or-later
"""Metrics and fast marching against exact distances: great-circle angles
for the sphere metric, floor distances for the floor metric, straight lines
for constant metrics, and the distance transform of a disc."""

import numpy as np
import pytest

import catageo
from conftest import closed_form_lift, great_circle


def arc_inside(camera, a, b, samples=64):
    """The great-circle arc between rays a and b is seen inside the mirror
    annulus all along (the sphere geodesic is then the arc)."""
    p = camera.parameters
    t = np.linspace(0, 1, samples)[:, None]
    omega = great_circle(a, b)
    rays = (np.sin((1 - t) * omega) * a + np.sin(t * omega) * b) / np.sin(omega)
    uv = camera.project(rays)
    r = np.hypot(uv[:, 0] - p.cx, uv[:, 1] - p.cy)
    return bool(np.all((r > p.blind_radius + 3) & (r < p.rim_radius - 3)))


@pytest.mark.parametrize("fixture", ["parabolic", "hyperbolic"])
def test_sphere_distances_are_great_circle_angles(fixture, request):
    camera = request.getfixturevalue(fixture)
    source = (560.0, 330.0)
    D = catageo.distance(camera, sources=[source], metric="sphere")
    w, h = camera.image_size
    assert D.shape == (h, w) and D.dtype == np.float32
    yy, xx = np.mgrid[0:h:7, 0:w:7]
    uv = np.column_stack([xx.ravel(), yy.ravel()]).astype(float)
    s = closed_form_lift(camera.parameters, uv)
    a = closed_form_lift(camera.parameters, [source])[0]
    exact = great_circle(s, a)
    keep = np.array([np.hypot(*(q - source)) > 10 and arc_inside(camera, a, r) for q, r in zip(uv, s)])
    assert keep.sum() > 2000
    got = D[uv[keep, 1].astype(int), uv[keep, 0].astype(int)]
    relative = np.abs(got - exact[keep]) / exact[keep]
    assert relative.mean() < 0.005 and relative.max() < 0.02
    # sphere_angle is the exact distance the solver approximates.
    q = tuple(uv[keep][0])
    assert catageo.sphere_angle(camera, source, q) == pytest.approx(exact[keep][0], rel=1e-12)
    # Outside the mirror nothing is computed.
    assert np.isnan(D[0, 0]) and np.isnan(D[int(camera.parameters.cy), int(camera.parameters.cx)])


def test_floor_distances_are_metres_between_floor_points(hyperbolic):
    def on_floor(uv):  # X = h s / s_z for the floor z = h
        s = closed_form_lift(hyperbolic.parameters, np.atleast_2d(uv))
        return 0.7 * s / s[:, 2:3]

    source = (470.0, 330.0)
    D = catageo.distance(hyperbolic, sources=[source], metric="floor", max_distance=1.5)
    floor = catageo.FloorPlane.of(hyperbolic)
    targets = np.array([(520.0, 330.0), (470.0, 390.0), (430.0, 350.0), (500.0, 370.0), (455.0, 300.0)])
    exact = np.linalg.norm(on_floor(targets) - on_floor(source), axis=1)
    assert 0.2 < exact.min() and exact.max() < 1.5
    for q, e in zip(targets, exact):
        assert catageo.floor_distance(hyperbolic, floor, source, tuple(q)) == pytest.approx(e, rel=1e-12)
        assert D[int(q[1]), int(q[0])] == pytest.approx(e, rel=0.02)
    finite = D[np.isfinite(D)]
    assert finite.max() <= 1.5 + 1e-6  # the front stopped at max_distance
    assert np.isnan(D[299, 700])  # beyond it nothing was computed


def test_constant_metric_distances_are_straight_line_lengths():
    G = np.array([[4.0, 1.0], [1.0, 2.0]])
    metric = catageo.MetricField.constant(G)
    mesh = catageo.grid_mesh((120, 100))
    fm = catageo.FastMarching(mesh, metric)
    fm.add_source_point((60.0, 50.0))
    summary = fm.solve()
    assert summary.accepted == mesh.vertex_count and summary.reason == catageo.StopReason.exhausted
    for q in [(100.0, 50.0), (60.0, 90.0), (20.0, 20.0), (110.0, 95.0)]:
        d = np.subtract(q, (60.0, 50.0))
        exact = np.sqrt(d @ G @ d)
        assert fm.distance_at(q) == pytest.approx(exact, rel=0.01)
        assert catageo.metric_length(metric, [(60.0, 50.0), q]) == pytest.approx(exact, rel=1e-9)
    # A Python function giving the same metric gives the same distances.
    same = catageo.MetricField.from_function(lambda x, y: G)
    fm2 = catageo.FastMarching(catageo.grid_mesh((40, 30)), same)
    fm2.add_source_point((20.0, 15.0))
    fm2.solve()
    fm3 = catageo.FastMarching(catageo.grid_mesh((40, 30)), metric)
    fm3.add_source_point((20.0, 15.0))
    fm3.solve()
    np.testing.assert_allclose(fm2.distances(), fm3.distances(), rtol=1e-12)


def test_distance_transform_of_a_disc_is_radius_minus_distance():
    camera = catageo.Camera(image_size=(200, 200), xi=1.0, fx=100.0, fy=100.0, cx=99.5, cy=99.5)
    yy, xx = np.mgrid[0:200, 0:200]
    r = np.hypot(xx - 99.5, yy - 99.5)
    mask = r <= 60.0  # bool masks are accepted
    D = catageo.distance(camera, mask=mask, metric="euclidean")
    inside = r < 55
    # The boundary sources are the outermost pixel centres, within a pixel of r = 60.
    np.testing.assert_allclose(D[inside], 60.0 - r[inside], atol=1.0)
    assert np.isnan(D[~mask]).all()


def test_solver_lifecycle_and_geodesic():
    mesh = catageo.grid_mesh((100, 80))
    fm = catageo.FastMarching(mesh, catageo.MetricField.euclidean())
    assert fm.mesh.vertex_count == 8000
    with pytest.raises(catageo.InvalidArgument):
        fm.solve()  # no source
    fm.add_source_point((20.0, 40.0))
    summary = fm.solve(target=(80.0, 40.0))
    assert summary.reason == catageo.StopReason.target_reached
    assert summary.unreached > 0
    assert fm.distance_at((80.0, 40.0)) == pytest.approx(60.0, abs=0.2)
    path = fm.backtrack((80.0, 40.0), step=0.5)
    assert path.shape[1] == 2 and tuple(path[0]) == (80.0, 40.0)
    assert np.hypot(*(path[-1] - (20.0, 40.0))) < 2.0
    np.testing.assert_allclose(path[:, 1], 40.0, atol=0.5)  # a straight geodesic
    D = fm.raster((100, 80))
    assert D.shape == (80, 100) and D.dtype == np.float32
    assert np.isnan(D).any()  # beyond the target nothing was computed
    fm.clear_sources()
    fm.add_source_vertex(0)
    fm.solve(catageo.FastMarchingOptions(max_distance=10.0))
    d = fm.distances()
    assert d.shape == (8000,) and d[0] == 0.0 and np.isinf(d).any()
    with pytest.raises(catageo.GeodesicError):
        fm.backtrack((90.0, 70.0))  # in the unreached part
    D2, s2 = catageo.fast_marching_distance(mesh, catageo.MetricField.euclidean(), [(20.0, 40.0)],
                                            return_summary=True)
    assert s2.accepted == 8000 and D2.shape == (8000,)
    values = mesh.vertices[:, 0] * 2.0 + mesh.vertices[:, 1]  # a linear field interpolates exactly
    assert mesh.interpolate(values, (33.3, 44.4)) == pytest.approx(2 * 33.3 + 44.4)
    R = mesh.rasterize(values, (100, 80))
    assert R[10, 20] == pytest.approx(2 * 20 + 10)


def test_metric_fields_evaluate_their_definitions(hyperbolic):
    sphere = catageo.MetricField.sphere(hyperbolic)
    u = np.array([520.0, 310.0])
    s, J = hyperbolic.lift(u, jacobian=True)
    np.testing.assert_allclose(sphere.evaluate(tuple(u)), J.T @ J, rtol=1e-10)  # Gs = J^T J
    assert sphere.at([[520.0, 310.0], [521.0, 311.0]]).shape == (2, 2, 2)
    assert catageo.MetricField.floor(hyperbolic).evaluate((399.5 + 280, 299.5)) is None  # above the horizon
    e = catageo.MetricField.euclidean()
    np.testing.assert_array_equal((e + e.scaled(3.0)).evaluate((1.0, 2.0)), 4 * np.eye(2))
    samples = np.zeros((10, 12, 3), np.float32)
    samples[..., 0] = 2.0
    samples[..., 2] = 5.0
    field = catageo.MetricField.from_samples(samples)
    np.testing.assert_allclose(field.evaluate((4.5, 3.5)), [[2, 0], [0, 5]])
    sampled = field.sample((12, 10))
    assert sampled.shape == (10, 12, 3) and sampled.dtype == np.float64
    speed = np.full((10, 12), 2.0)
    np.testing.assert_allclose(field.scaled_by_speed(speed).evaluate((4.5, 3.5)), [[0.5, 0], [0, 1.25]])
    # The structure tensor of a horizontal ramp: t11 = (d/dx)^2, t12 = t22 = 0.
    ramp = np.tile(np.arange(40, dtype=np.float32) / 100, (30, 1))
    T = catageo.structure_tensor(ramp, catageo.StructureTensorOptions(gradient_sigma=0, integration_sigma=0))
    np.testing.assert_allclose(T[15, 20], [0.01**2, 0, 0], atol=1e-9)
    Gc = catageo.colour_metric_from_tensor(T, 1e-4)
    assert Gc.shape == (30, 40, 3)


def test_lattice_fast_marching_measures_straight_lines_in_a_constant_metric():
    G = np.array([[4.0, 1.0], [1.0, 2.0]])
    metric = catageo.GridMetric(catageo.MetricField.constant(G), (120, 100))
    assert metric.size == (120, 100) and metric.defined_pixels == 12000 and not metric.empty
    fm = catageo.GridFastMarching(metric)
    fm.add_source_point((60.0, 50.0))
    summary = fm.solve()
    assert summary.accepted == 12000 and summary.reason == catageo.StopReason.exhausted
    for q in [(100.0, 50.0), (60.0, 90.0), (20.0, 20.0), (110.0, 95.0)]:
        d = np.subtract(q, (60.0, 50.0))
        assert fm.distance_at(q) == pytest.approx(np.sqrt(d @ G @ d), rel=0.01)
    D = fm.distance()
    assert D.shape == (100, 120) and D.dtype == np.float32
    D[0, 0] = -1.0
    assert fm.distance()[0, 0] > 0  # a copy: the solver's buffer is its own
    path = fm.backtrack((100.0, 50.0))
    assert tuple(path[0]) == (100.0, 50.0) and np.hypot(*(path[-1] - (60.0, 50.0))) < 2.0
    # A speed W divides every distance from a pixel source by W.
    fm.clear_sources()
    fm.add_source_pixel((60, 50))
    fm.solve()
    D1 = fm.distance()
    fm.set_speed(np.full((100, 120), 2.0, np.float32))
    fm.solve()
    np.testing.assert_allclose(fm.distance(), D1 / 2, rtol=1e-6)
    # A ceiling: a wall of 0 across the plane, no way round it; NaN is none.
    fm.set_speed(None)
    ceiling = np.full((100, 120), np.nan)
    ceiling[:, 80] = 0.0
    fm.set_ceiling(ceiling)
    fm.solve()
    D2 = fm.distance()
    assert np.isnan(D2[:, 80:]).all()
    np.testing.assert_allclose(D2[:, :80], D1[:, :80], rtol=1e-6)
    fm.set_ceiling(None)
    fm.solve()
    np.testing.assert_allclose(fm.distance(), D1, rtol=1e-6)
    samples = metric.samples()
    assert samples.shape == (100, 120, 3)
    np.testing.assert_allclose(samples[5, 5], [4.0, 1.0, 2.0])


def test_lattice_sphere_distances_are_great_circle_angles(hyperbolic):
    source = (560.0, 330.0)
    metric = catageo.GridMetric(catageo.MetricField.sphere(hyperbolic), hyperbolic.image_size,
                                hyperbolic.domain_mask())
    fm = catageo.GridFastMarching(metric)
    fm.add_source_point(source)
    fm.solve()
    D = fm.distance()
    yy, xx = np.mgrid[0:600:7, 0:800:7]
    uv = np.column_stack([xx.ravel(), yy.ravel()]).astype(float)
    s = closed_form_lift(hyperbolic.parameters, uv)
    a = closed_form_lift(hyperbolic.parameters, [source])[0]
    keep = np.array([np.hypot(*(q - source)) > 10 and arc_inside(hyperbolic, a, r) for q, r in zip(uv, s)])
    assert keep.sum() > 2000
    exact = great_circle(s[keep], a)
    got = D[uv[keep, 1].astype(int), uv[keep, 0].astype(int)]
    relative = np.abs(got - exact) / exact
    assert relative.mean() < 0.005 and relative.max() < 0.02


def test_a_bucket_width_orders_the_lattice_front_within_it():
    # A constant anisotropic metric: |x - s|_G exact, and the order matters.
    g = np.zeros((90, 110, 3), np.float32)
    g[...] = (4.0, 1.0, 1.0)
    fm = catageo.GridFastMarching(catageo.GridMetric.from_samples(g))
    fm.add_source_point((55.0, 45.0))
    fm.solve(max_distance=40.0)
    exact = fm.distance().copy()
    options = catageo.FastMarchingOptions(max_distance=40.0, bucket_width=0.5)
    assert options.bucket_width == 0.5 and "bucket_width=0.5" in repr(options)
    fm.solve(options)
    untidy = fm.distance()
    both = np.isfinite(exact) & np.isfinite(untidy)
    assert both.sum() > 2000
    diff = np.abs(untidy[both] - exact[both])
    assert 0.0 < diff.max() <= 1.0 and diff.mean() < 0.125
    with pytest.raises(catageo.InvalidArgument):
        fm.solve(bucket_width=-1.0)


def test_a_callback_stops_the_front_and_copies_share_the_set_up():
    mesh = catageo.grid_mesh((100, 80))
    fm = catageo.FastMarching(mesh, catageo.MetricField.euclidean())
    fm.add_source_point((20.0, 40.0))
    seen = []
    summary = fm.solve(stop_when=lambda d: seen.append(d) or d > 10.0)
    assert summary.reason == catageo.StopReason.callback
    assert seen == sorted(seen) and seen[-1] > 10.0
    d = fm.distances()
    assert np.nanmax(d[np.isfinite(d)]) <= seen[-1] + 1e-9
    other = fm.copy()  # the set-up and the sources, not the solution
    assert np.isinf(other.distances()).all() or len(other.distances()) == 0
    other.solve()
    fresh = catageo.FastMarching(mesh, catageo.MetricField.euclidean())
    fresh.add_source_point((20.0, 40.0))
    fresh.solve()
    np.testing.assert_array_equal(other.distances(), fresh.distances())
    # A speed W divides every distance from a vertex source by W.
    for solver in (other, fresh):
        solver.clear_sources()
        solver.add_source_vertex(40 * 100 + 20)  # the pixel (20, 40)
    fresh.solve()
    other.set_vertex_speed(np.full(mesh.vertex_count, 4.0))
    other.solve()
    np.testing.assert_allclose(other.distances(), fresh.distances() / 4, rtol=1e-9)
