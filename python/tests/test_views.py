# SPDX-License-Identifier: GPL-3.0-or-later
"""Bird's-eye, panoramic, perspective, cylindrical and lon-lat views against
their closed-form definitions, written out again here in numpy."""

import numpy as np
import pytest

import catageo
from conftest import closed_form_lift, closed_form_project


def test_birdseye_maps_project_the_floor_points_of_their_pixels(hyperbolic):
    floor = catageo.FloorPlane.of(hyperbolic, max_radius=1e6)
    W, H, s = 400, 300, 50.0
    mx, my = catageo.birdseye_maps(hyperbolic, floor, (W, H), s)
    assert mx.shape == (H, W) and mx.dtype == np.float32
    jj, ii = np.mgrid[0:H:13, 0:W:17]
    X = np.column_stack([(ii.ravel() - (W - 1) / 2) / s, (jj.ravel() - (H - 1) / 2) / s,
                         np.full(ii.size, 0.7)])
    uv = closed_form_project(hyperbolic.parameters, X)
    got = np.column_stack([mx[jj, ii].ravel(), my[jj, ii].ravel()])
    seen = got[:, 0] >= 0
    assert seen.sum() > 100
    np.testing.assert_allclose(got[seen], uv[seen], atol=1e-3)
    # Unseen floor points (outside the mirror) are -1.
    assert (got[~seen] == -1).all()
    pixels = uv[seen][:5]
    np.testing.assert_allclose(catageo.path_to_birdseye(pixels, hyperbolic, floor, (W, H), s),
                               np.column_stack([ii.ravel()[seen][:5], jj.ravel()[seen][:5]]), atol=1e-6)
    assert catageo.floor_to_birdseye((1.5, -2.0, 0.7), floor, (W, H), s) == pytest.approx(
        (1.5 * s + (W - 1) / 2, -2.0 * s + (H - 1) / 2))


def test_panorama_columns_are_azimuth(parabolic):
    W, H = 720, 120
    mx, my = catageo.panorama_maps(parabolic, (W, H))
    for i in (0, 90, 400, 719):
        uv = np.column_stack([mx[:, i], my[:, i]]).astype(float)
        s = closed_form_lift(parabolic.parameters, uv)
        np.testing.assert_allclose(np.mod(np.arctan2(s[:, 1], s[:, 0]), 2 * np.pi), 2 * np.pi * i / W, atol=1e-4)
    r = np.hypot(mx[:, 10] - 399.5, my[:, 10] - 299.5)
    assert r[0] == pytest.approx(parabolic.parameters.rim_radius, abs=1.5)
    assert r[-1] == pytest.approx(parabolic.parameters.blind_radius, abs=1.5)
    assert np.all(np.diff(r) < 0)
    pano = catageo.path_to_panorama([(mx[50, 200], my[50, 200])], parabolic, (W, H))
    np.testing.assert_allclose(pano, [[200, 50]], atol=0.05)


def test_remap_views_of_images_masks_and_maps(parabolic, hall_image, hall_label):
    floor = catageo.FloorPlane.of(parabolic, max_radius=1e6)
    mx, my = catageo.birdseye_maps(parabolic, floor, (300, 300), 40.0)
    top = catageo.remap_view(hall_image, mx, my)
    assert top.shape == (300, 300, 3) and top.dtype == np.uint8
    mask = catageo.remap_view(hall_label, mx, my)
    assert set(np.unique(mask)) <= {0, 255}  # masks are sampled nearest-neighbour
    D = catageo.remap_view(np.ones((600, 800), np.float32), mx, my)
    assert np.isnan(D[mx < 0]).all() and (D[mx >= 0] == 1).all()
    with pytest.raises(ValueError, match="map_x: expected a float32"):
        catageo.remap_view(hall_image, mx.astype(np.float64), my)


# --- Views set in the robot frame --------------------------------------------
#
# The robot frame of a calibration with forward_angle 0: x forward (image
# up), y left (image left), z up; the sphere frame has x right, y down and z
# towards the floor. So a robot direction (x, y, z) is the sphere direction
# (-y, -x, -z).

def sphere_of(d):
    d = np.atleast_2d(np.asarray(d, dtype=float))
    return np.column_stack([-d[:, 1], -d[:, 0], -d[:, 2]])


def robot_of(s):
    return sphere_of(s)  # the same swap, its own inverse


def pinhole(o):
    """A perspective view's optical axis, image right and image down (robot
    frame), and its focal length [px]."""
    yaw, pitch = np.radians(o.yaw), np.radians(o.pitch)
    axis = np.array([np.cos(pitch) * np.cos(yaw), np.cos(pitch) * np.sin(yaw), np.sin(pitch)])
    right = np.array([np.sin(yaw), -np.cos(yaw), 0.0])
    return axis, right, np.cross(axis, right), o.size[0] / 2 / np.tan(np.radians(o.fov) / 2)


def view_pixel(o, d):
    """The closed-form view pixel of robot directions d (N x 3); NaN where
    the view has none (behind a perspective camera)."""
    d = np.atleast_2d(np.asarray(d, dtype=float))
    W, H = o.size
    yaw, fov = np.radians(o.yaw), np.radians(o.fov)
    if o.projection == catageo.ViewProjection.perspective:
        axis, right, down, f = pinhole(o)
        z = d @ axis
        with np.errstate(divide="ignore", invalid="ignore"):
            uv = np.column_stack([(W - 1) / 2 + f * (d @ right) / z, (H - 1) / 2 + f * (d @ down) / z])
        uv[~(z > 0)] = np.nan
        return uv
    psi = yaw + np.remainder(np.arctan2(d[:, 1], d[:, 0]) - yaw + np.pi, 2 * np.pi) - np.pi
    e = np.arctan2(d[:, 2], np.hypot(d[:, 0], d[:, 1]))
    x = (yaw + fov / 2 - psi) / fov * W - 0.5
    top, bottom = np.radians(o.elevation_top), np.radians(o.elevation_bottom)
    if o.projection == catageo.ViewProjection.cylindrical:
        top, bottom, e = np.tan(top), np.tan(bottom), np.tan(e)
    return np.column_stack([x, (top - e) / (top - bottom) * H - 0.5])


def view_direction(o, uv):
    """The closed-form robot direction (unit) seen at view pixels uv."""
    uv = np.atleast_2d(np.asarray(uv, dtype=float))
    W, H = o.size
    yaw, fov = np.radians(o.yaw), np.radians(o.fov)
    if o.projection == catageo.ViewProjection.perspective:
        axis, right, down, f = pinhole(o)
        d = f * axis + np.outer(uv[:, 0] - (W - 1) / 2, right) + np.outer(uv[:, 1] - (H - 1) / 2, down)
        return d / np.linalg.norm(d, axis=1, keepdims=True)
    psi = yaw + fov / 2 - (uv[:, 0] + 0.5) / W * fov
    top, bottom = np.radians(o.elevation_top), np.radians(o.elevation_bottom)
    t = (uv[:, 1] + 0.5) / H
    if o.projection == catageo.ViewProjection.cylindrical:
        e = np.arctan(np.tan(top) - t * (np.tan(top) - np.tan(bottom)))
    else:
        e = top - t * (top - bottom)
    return np.column_stack([np.cos(e) * np.cos(psi), np.cos(e) * np.sin(psi), np.sin(e)])


VIEWS = [
    dict(projection=catageo.ViewProjection.perspective, size=(320, 240), yaw=0, pitch=0, fov=90),
    dict(projection=catageo.ViewProjection.perspective, size=(300, 200), yaw=35, pitch=-40, fov=70),
    dict(projection=catageo.ViewProjection.perspective, size=(200, 300), yaw=-120, pitch=-75, fov=100),
    dict(projection=catageo.ViewProjection.cylindrical, size=(720, 160), yaw=0, fov=360,
         elevation_top=5, elevation_bottom=-60),
    dict(projection=catageo.ViewProjection.cylindrical, size=(240, 120), yaw=100, fov=120,
         elevation_top=-10, elevation_bottom=-50),
    dict(projection=catageo.ViewProjection.lonlat, size=(720, 160), yaw=0, fov=360,
         elevation_top=5, elevation_bottom=-60),
    dict(projection=catageo.ViewProjection.lonlat, size=(300, 100), yaw=200, fov=150,
         elevation_top=-20, elevation_bottom=-70),
]


def view_name(v):
    return f"{v['projection'].name}-yaw{v['yaw']}-fov{v['fov']}"


@pytest.mark.parametrize("fields", VIEWS, ids=view_name)
def test_points_land_where_the_closed_form_projections_say(fields, hyperbolic):
    o = catageo.ViewOptions(**fields)
    rng = np.random.default_rng(7)
    d = rng.normal(size=(300, 3))
    want = view_pixel(o, d)
    camera = hyperbolic  # with the elevations given, the camera does not set the view
    checked = 0
    for di, wi in zip(d, want):
        got = catageo.direction_to_view(camera, o, tuple(di))
        e = np.degrees(np.arctan2(di[2], np.hypot(di[0], di[1])))
        if np.isnan(wi[0]) or (o.projection == catageo.ViewProjection.cylindrical and abs(e) > 89.9):
            assert got is None
            continue
        assert got == pytest.approx(tuple(wi), abs=1e-6)
        back = catageo.view_to_direction(camera, o, got)
        np.testing.assert_allclose(back, di / np.linalg.norm(di), atol=1e-9)
        checked += 1
    assert checked > 100


@pytest.mark.parametrize("fields", VIEWS, ids=view_name)
def test_view_maps_project_the_directions_of_their_pixels(fields, hyperbolic):
    o = catageo.ViewOptions(**fields)
    W, H = o.size
    mx, my = catageo.view_maps(hyperbolic, o)
    assert mx.shape == (H, W) and mx.dtype == np.float32 and my.shape == (H, W)
    jj, ii = np.mgrid[0:H:7, 0:W:11]
    uv_view = np.column_stack([ii.ravel(), jj.ravel()]).astype(float)
    p = hyperbolic.parameters
    uv = closed_form_project(p, sphere_of(view_direction(o, uv_view)))
    r = np.hypot(uv[:, 0] - p.cx, uv[:, 1] - p.cy)
    got = np.column_stack([mx[jj, ii].ravel(), my[jj, ii].ravel()])
    with np.errstate(invalid="ignore"):
        inside = (r > p.blind_radius + 1) & (r < p.rim_radius - 1)
        outside = np.isnan(r) | (r < p.blind_radius - 1) | (r > p.rim_radius + 1)
    assert inside.sum() > 50
    np.testing.assert_allclose(got[inside], uv[inside], atol=2e-3)
    assert (got[outside] == -1).all()


def test_the_mirrors_elevations_by_default(parabolic):
    # Without elevations a lon-lat view spans the mirror: its top edge half a
    # pixel inside the rim, its bottom edge half a pixel outside the blind spot.
    p = parabolic.parameters
    assert parabolic.effective_rim_radius == p.rim_radius  # the rim is inside the image
    rim, blind = closed_form_lift(p, [(p.cx + p.rim_radius - 0.5, p.cy), (p.cx + p.blind_radius + 0.5, p.cy)])
    d = robot_of(np.array([rim, blind]))
    e_rim, e_blind = np.arctan2(d[:, 2], np.hypot(d[:, 0], d[:, 1]))
    o = catageo.ViewOptions(projection=catageo.ViewProjection.lonlat, size=(360, 90), fov=360)
    top, bottom = (catageo.view_to_direction(parabolic, o, (100.0, y)) for y in (-0.5, 89.5))
    assert np.arcsin(top[2]) == pytest.approx(e_rim, abs=1e-9)
    assert np.arcsin(bottom[2]) == pytest.approx(e_blind, abs=1e-9)


def arc(p, radius, angles_deg):
    """Image pixels on a circle about the principal point, at image angles
    (from the image's x axis, towards its y axis)."""
    a = np.radians(angles_deg)
    return np.column_stack([p.cx + radius * np.cos(a), p.cy + radius * np.sin(a)])


def test_paths_are_cut_at_the_panoramas_seam(parabolic):
    # Panorama columns are the sphere azimuth atan2(y, x) from 0 to 2 pi:
    # an arc through the image's +x direction crosses the seam.
    p, W, H = parabolic.parameters, 720, 120
    pixels = arc(p, 150.0, np.arange(-29, 30, 2.0))
    whole = catageo.path_to_panorama(pixels, parabolic, (W, H))
    az = np.mod(np.radians(np.arange(-29, 30, 2.0)), 2 * np.pi)
    np.testing.assert_allclose(whole[:, 0], W * az / (2 * np.pi), atol=1e-6)
    pieces = catageo.path_to_panorama_pieces(pixels, parabolic, (W, H))
    assert len(pieces) == 2
    before, after = pieces
    # Each point is where the whole path has it, plus one point on each edge
    # at the seam, at the row of the circle (rows are elevation alone).
    np.testing.assert_allclose(before[:-1], whole[:15], atol=1e-9)
    np.testing.assert_allclose(after[1:], whole[15:], atol=1e-9)
    np.testing.assert_allclose(before[-1], [W, whole[0, 1]], atol=1e-6)
    np.testing.assert_allclose(after[0], [0, whole[0, 1]], atol=1e-6)
    for piece in pieces:
        assert np.abs(np.diff(piece[:, 0])).max() < 10


def test_paths_are_cut_at_a_views_seam_and_behind_a_perspective_camera(parabolic):
    # The robot's azimuth psi is seen at image angle -(psi + 90 deg)
    # (x forward = image up, y left = image left).
    p = parabolic.parameters
    psi = np.arange(151, 210, 2.0)
    pixels = arc(p, 150.0, -(psi + 90))
    o = catageo.ViewOptions(projection=catageo.ViewProjection.lonlat, size=(720, 160), fov=360,
                            elevation_top=5, elevation_bottom=-60)
    want = view_pixel(o, robot_of(closed_form_lift(p, pixels)))
    pieces = catageo.path_to_view(pixels, parabolic, o)
    assert len(pieces) == 2
    before, after = pieces
    n = int((psi < 180).sum())
    np.testing.assert_allclose(before[:-1], want[:n], atol=1e-6)
    np.testing.assert_allclose(after[1:], want[n:], atol=1e-6)
    # The seam behind yaw = 0: the left edge (x = -1/2) before, the right after.
    np.testing.assert_allclose(before[-1], [-0.5, want[0, 1]], atol=1e-6)
    np.testing.assert_allclose(after[0], [719.5, want[0, 1]], atol=1e-6)

    # A perspective view facing forward has no pixel for what is behind it:
    # an arc from psi = 60 round the back to psi = 300 comes in two pieces.
    psi = np.arange(60, 301, 5.0)
    pixels = arc(p, 150.0, -(psi + 90))
    o = catageo.ViewOptions(projection=catageo.ViewProjection.perspective, size=(320, 240), fov=90, pitch=-30)
    want = view_pixel(o, robot_of(closed_form_lift(p, pixels)))
    seen = ~np.isnan(want[:, 0])
    assert seen.sum() > 4 and (~seen).sum() > 20
    pieces = catageo.path_to_view(pixels, parabolic, o)
    assert len(pieces) == 2
    np.testing.assert_allclose(np.concatenate(pieces), want[seen], atol=1e-6)


def test_view_options(hyperbolic):
    o = catageo.ViewOptions(projection=catageo.ViewProjection.cylindrical, fov=200, yaw=-30)
    assert (o.projection, o.size, o.yaw, o.pitch, o.fov) == (catageo.ViewProjection.cylindrical, (640, 480),
                                                             -30, 0, 200)
    assert repr(o).startswith("ViewOptions(projection=cylindrical, size=(640, 480), yaw=-30")
    with pytest.raises(TypeError, match="ViewOptions"):
        catageo.ViewOptions(field_of_view=90)
    with pytest.raises(catageo.InvalidArgument):
        catageo.view_maps(hyperbolic, catageo.ViewOptions(fov=179))  # perspective: at most 170
    with pytest.raises(catageo.InvalidArgument):
        catageo.view_maps(hyperbolic, catageo.ViewOptions(projection=catageo.ViewProjection.lonlat, fov=361))
    with pytest.raises(ValueError, match="pixels"):
        catageo.path_to_view(np.zeros((4, 3)), hyperbolic, o)
