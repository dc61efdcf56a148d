# SPDX-License-Identifier: GPL-3.0-or-later
"""Bird's-eye and panoramic maps against their definitions."""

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
