# SPDX-License-Identifier: GPL-3.0-or-later
"""Camera model: lift and project against the closed form, Jacobians against
finite differences, the image domain and the floor against their definitions."""

import numpy as np
import pytest

import catageo
from conftest import CALIB, closed_form_lift, closed_form_project

RNG = np.random.default_rng(14)

# Parabolic, hyperbolic and a strongly distorted, skewed camera (xi > 1).
CAMERAS = {
    "parabolic": dict(image_size=(800, 600), xi=1.0, fx=250.0, fy=250.0, cx=399.5, cy=299.5,
                      blind_radius=62.0, rim_radius=285.0, floor_height=0.7),
    "hyperbolic": dict(image_size=(800, 600), xi=15 / 17, fx=197.647, fy=197.647, cx=399.5, cy=299.5,
                       blind_radius=48.0, rim_radius=287.0, floor_height=0.7),
    "distorted": dict(image_size=(1280, 960), xi=1.2743, fx=765.03, fy=763.91, cx=641.12, cy=482.15,
                      skew=1.2, distortion=(-0.2314, 0.0412, 1.2e-4, -3.4e-4)),
}


@pytest.fixture(params=sorted(CAMERAS))
def camera(request):
    return catageo.Camera(**CAMERAS[request.param])


def random_pixels(camera, n=500):
    w, h = camera.image_size
    return np.column_stack([RNG.uniform(0, w - 1, n), RNG.uniform(0, h - 1, n)])


def test_parameters_round_trip_through_the_camera(camera):
    p = camera.parameters
    assert camera.image_size == p.image_size
    assert camera.xi == p.xi
    assert camera.principal_point == (p.cx, p.cy)
    np.testing.assert_array_equal(camera.camera_matrix, [[p.fx, p.skew, p.cx], [0, p.fy, p.cy], [0, 0, 1]])
    same = catageo.Camera(p)
    assert same.parameters.distortion == p.distortion


@pytest.mark.parametrize("name", ["parabolic", "hyperbolic"])  # the lift's closed form has no distortion
def test_lift_matches_the_closed_form(name):
    camera = catageo.Camera(**CAMERAS[name])
    uv = random_pixels(camera)
    s = camera.lift(uv)
    assert s.shape == (len(uv), 3) and s.dtype == np.float64
    np.testing.assert_allclose(s, closed_form_lift(camera.parameters, uv), atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(s, axis=1), 1.0, atol=1e-12)


def test_project_matches_the_closed_form(camera):
    X = RNG.normal(size=(500, 3)) * RNG.uniform(0.1, 10, size=(500, 1))
    X = np.vstack([X, [[0, 0, -1], [0, 0, -3]]])  # behind the viewpoint: never seen
    uv = camera.project(X)
    expected = closed_form_project(camera.parameters, X)
    assert uv.shape == (502, 2)
    np.testing.assert_array_equal(np.isnan(uv), np.isnan(expected))
    assert np.isnan(expected).any() and not np.isnan(expected).all()
    np.testing.assert_allclose(uv[~np.isnan(uv)], expected[~np.isnan(expected)], rtol=1e-12, atol=1e-9)


def test_lift_inverts_project(camera):
    uv = random_pixels(camera)
    s = camera.lift(uv)
    ok = ~np.isnan(s[:, 0])
    assert ok.sum() > 400
    np.testing.assert_allclose(camera.project(s[ok]), uv[ok], atol=1e-7)


def test_jacobians_match_finite_differences(camera):
    uv = random_pixels(camera, 50)
    s, ds_du = camera.lift(uv, jacobian=True)
    assert ds_du.shape == (50, 3, 2)
    h = 1e-5
    for k in range(2):
        e = np.zeros(2)
        e[k] = h
        fd = (camera.lift(uv + e) - camera.lift(uv - e)) / (2 * h)
        ok = ~np.isnan(fd[:, 0]) & ~np.isnan(ds_du[:, 0, k])
        np.testing.assert_allclose(ds_du[ok, :, k], fd[ok], atol=1e-6)
    X = s[~np.isnan(s[:, 0])] * 3.0
    u, du_dX = camera.project(X, jacobian=True)
    for k in range(3):
        e = np.zeros(3)
        e[k] = h
        fd = (camera.project(X + e) - camera.project(X - e)) / (2 * h)
        np.testing.assert_allclose(du_dX[:, :, k], fd, rtol=1e-5, atol=1e-4)


def test_one_point_in_one_point_out(camera):
    c = camera.principal_point
    s = camera.lift(c)
    assert s.shape == (3,)
    if not camera.has_distortion:
        np.testing.assert_allclose(s, [0, 0, 1], atol=1e-15)  # +z lifts from the principal point
    np.testing.assert_allclose(camera.project([0.0, 0.0, 2.5]), c, atol=1e-12)
    assert camera.radius((c[0] + 3, c[1] + 4)) == pytest.approx(5.0)


def test_points_in_any_layout(camera):
    uv = random_pixels(camera, 20)
    expected = camera.lift(uv)
    np.testing.assert_array_equal(camera.lift(uv.tolist()), expected)
    np.testing.assert_array_equal(camera.lift(np.asfortranarray(uv)), expected)
    np.testing.assert_array_equal(camera.lift(np.repeat(uv, 2, axis=0)[::2]), expected)  # strided
    np.testing.assert_array_equal(camera.lift(uv.astype(np.float32)), camera.lift(uv.astype(np.float32).astype(float)))
    assert camera.lift(np.zeros((0, 2))).shape == (0, 3)


def test_invisible_points_are_nan():
    cam = catageo.Camera(**CAMERAS["parabolic"])
    uv = cam.project([[0, 0, -1], [0, 0, 0], [1, 0, 0]])
    assert np.isnan(uv[0]).all() and np.isnan(uv[1]).all() and not np.isnan(uv[2]).any()
    hyper = catageo.Camera(**CAMERAS["hyperbolic"])
    far = hyper.lift([[-1e6, -1e6]])  # 1 + (1 - xi^2) r2 >= 0 always for xi < 1: lifts
    assert not np.isnan(far).any()
    wide = catageo.Camera(**CAMERAS["distorted"])
    assert np.isnan(wide.project([0.0, 0.0, -1.0])).all()


@pytest.mark.parametrize("name", ["parabolic", "hyperbolic"])
def test_domain_mask_is_the_annulus_inside_the_image(name):
    camera = catageo.Camera(**CAMERAS[name])
    mask = camera.domain_mask()
    w, h = camera.image_size
    assert mask.shape == (h, w) and mask.dtype == np.uint8
    p = camera.parameters
    yy, xx = np.mgrid[0:h, 0:w]
    r = np.hypot(xx - p.cx, yy - p.cy)
    rim = p.rim_radius if p.rim_radius > 0 else camera.effective_rim_radius
    expected = (r > p.blind_radius) & (r <= rim)
    # Pixels within a hundredth of a pixel of either circle may go either way.
    edge = (np.abs(r - p.blind_radius) < 1e-2) | (np.abs(r - rim) < 1e-2)
    np.testing.assert_array_equal((mask == 255)[~edge], expected[~edge])
    inside = mask == 255
    np.testing.assert_array_equal(camera.in_mirror(np.column_stack([xx[inside], yy[inside]])), True)


def test_floor_points_are_the_rays_scaled_to_the_floor():
    cam = catageo.Camera(**CAMERAS["hyperbolic"])
    uv = np.array([[500.0, 300.0], [420.0, 200.0], [399.5, 400.0]])
    X = cam.floor_points(uv)
    s = closed_form_lift(cam.parameters, uv)
    np.testing.assert_allclose(X, 0.7 * s / s[:, 2:3], atol=1e-12)
    X2, dX_du = catageo.floor_point(cam, catageo.FloorPlane.of(cam), uv, jacobian=True)
    np.testing.assert_array_equal(X2, X)
    h = 1e-5
    fd = (cam.floor_points(uv + [h, 0]) - cam.floor_points(uv - [h, 0])) / (2 * h)
    np.testing.assert_allclose(dX_du[:, :, 0], fd, rtol=1e-6, atol=1e-9)
    # Above the horizon (sz < 0) there is no floor point.
    horizon = cam.horizon_radius
    assert np.isnan(cam.floor_points((399.5 + horizon + 5, 299.5))).all()
    near = catageo.FloorPlane(height=0.7, max_radius=1.0)
    assert np.isnan(cam.floor_points((700.0, 299.5), floor=near)).all()


def test_horizon_radius_is_where_the_rays_are_level():
    cam = catageo.Camera(**CAMERAS["hyperbolic"])
    r = cam.horizon_radius
    s = cam.lift((399.5 + r, 299.5))
    assert s[2] == pytest.approx(0.0, abs=1e-12)


def test_mirror_parameters_follow_the_barreto_araujo_table():
    # Hyperbola d = 0.10, 4p = 0.32/3: xi = d / sqrt(d^2 + 4p^2) = 15/17, psi = (d + 2p) / sqrt(...) = 23/17.
    mp = catageo.mirror_parameters(catageo.MirrorGeometry(catageo.MirrorType.hyperbolic, 0.10, 0.32 / 3))
    assert mp.xi == pytest.approx(15 / 17) and mp.psi == pytest.approx(23 / 17)
    par = catageo.mirror_parameters(catageo.MirrorGeometry(catageo.MirrorType.parabolic, 0.0, 0.05))
    assert par.xi == 1.0
    cam = catageo.Camera.from_mirror(catageo.MirrorGeometry(catageo.MirrorType.parabolic, 0.0, 0.05), 10000.0,
                                     (800, 600), (399.5, 299.5))
    assert cam.parameters.fx == pytest.approx(2 * (0.05 / 4) * 10000)  # fx = 2 p s
    assert cam.mirror_type == catageo.MirrorType.parabolic


def test_the_calibration_round_trips_through_text(tmp_path):
    cam, fmt = catageo.read_calibration(CALIB / "hyperbolic_800x600.yaml", return_format=True)
    assert fmt == catageo.CalibrationFormat.catageo
    out = tmp_path / "c.yaml"
    catageo.write_calibration(out, cam)
    again = catageo.read_calibration(str(out))
    assert repr(again.parameters) == repr(cam.parameters)
    text = catageo.format_calibration(cam)
    assert catageo.parse_calibration(text).xi == cam.xi
    with pytest.raises(catageo.IoError):
        catageo.write_calibration(out, cam, overwrite=False)


def test_the_robot_frame_is_the_floor_seen_from_above():
    params = dict(CAMERAS["hyperbolic"])
    cam = catageo.Camera(**params)
    floor = catageo.FloorPlane.of(cam)
    uv = np.array([[500.0, 300.0], [400.0, 200.0], [300.0, 350.0], [450.0, 420.0]])
    s = closed_form_lift(cam.parameters, uv)
    X = 0.7 * s / s[:, 2:3]  # sphere frame: x = image columns, y = image rows, z down
    xy = catageo.pixel_to_robot(cam, floor, uv)
    # x forward = toward the top of the image (-y), y to the robot's left (-x).
    np.testing.assert_allclose(xy, np.column_stack([-X[:, 1], -X[:, 0]]), atol=1e-12)
    np.testing.assert_allclose(catageo.robot_to_pixel(cam, floor, xy), uv, atol=1e-9)
    frame = catageo.RobotFrame.of(cam, floor)
    np.testing.assert_allclose(frame.to_robot(X)[:, :2], xy, atol=1e-12)
    np.testing.assert_allclose(frame.to_robot(X)[:, 2], 0.0, atol=1e-12)  # on the floor, z up
    np.testing.assert_allclose(frame.to_sphere(frame.to_robot(X)), X, atol=1e-12)
    # Turning the robot's forward turns the floor points by as much, lengths kept.
    p = cam.parameters
    p.forward_angle = 30.0
    turned = catageo.pixel_to_robot(catageo.Camera(p), floor, uv)
    np.testing.assert_allclose(np.linalg.norm(turned, axis=1), np.linalg.norm(xy, axis=1), rtol=1e-12)
    cosines = np.sum(turned * xy, axis=1) / np.linalg.norm(xy, axis=1) ** 2
    np.testing.assert_allclose(cosines, np.cos(np.radians(30.0)), rtol=1e-9)
    assert cam.parameters.forward_angle == 0.0  # the parameters were a copy: cameras are immutable


def test_a_body_mask_is_part_of_the_footprint():
    p = catageo.CameraParameters(**CAMERAS["parabolic"])
    assert p.body_mask is None and not catageo.Camera(p).has_body_mask
    body = np.zeros((600, 800), np.uint8)
    body[280:320, 500:560] = 255  # a strut
    p.body_mask = body
    cam = catageo.Camera(p)
    assert cam.has_body_mask
    foot = cam.footprint_mask()
    yy, xx = np.mgrid[0:600, 0:800]
    blind = np.hypot(xx - 399.5, yy - 299.5) <= 62.0 - 0.5
    assert (foot[blind] == 255).all() and (foot[body != 0] == 255).all()
    assert not foot[(~blind) & (body == 0) & (np.hypot(xx - 399.5, yy - 299.5) > 63)].any()
