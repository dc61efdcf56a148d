# SPDX-License-Identifier: GPL-3.0-or-later
"""The whole method per frame: the Navigator's free space against the
ray-traced label, its paths as the separate calls give them, its errors
with the frame so far."""

import numpy as np
import pytest

import catageo
from conftest import SCENES

START, GOAL = (558.8, 190.9), (213.0, 276.2)  # README's example


def iou(a, b, domain):
    a, b, d = a != 0, b != 0, domain != 0
    return ((a & b & d).sum()) / ((a | b) & d).sum()


@pytest.fixture(scope="module")
def navigator(parabolic):
    return catageo.Navigator(parabolic)


@pytest.fixture(scope="module")
def frame(navigator, hall_image):
    return navigator.process(hall_image, START, GOAL)


def test_a_frames_free_space_is_the_floor_the_render_shows(parabolic, hall_label, frame):
    assert iou(frame.free_space.mask, hall_label, parabolic.domain_mask()) >= 0.95
    assert frame.free_space.threshold_method == catageo.ThresholdMethod.competing_fronts


def test_a_frames_paths_are_those_the_separate_calls_plan(parabolic, hall_label, frame):
    mask = frame.free_space.mask
    r, e = frame.riemannian, frame.euclidean
    assert r.metric == catageo.PathMetric.floor and e.metric == catageo.PathMetric.euclidean
    np.testing.assert_array_equal(r.pixels, catageo.plan(mask, parabolic, START, GOAL).pixels)
    np.testing.assert_array_equal(e.pixels, catageo.plan(mask, parabolic, START, GOAL, metric="euclidean").pixels)
    np.testing.assert_allclose(r.pixels[0], START, atol=1e-9)
    assert np.hypot(*(r.pixels[-1] - GOAL)) < 1.5
    # On the floor the render shows free (its label), away from its outline.
    rows, cols = np.round(r.pixels[:, 1]).astype(int), np.round(r.pixels[:, 0]).astype(int)
    assert (hall_label[rows, cols] != 0).mean() > 0.99
    assert r.min_clearance_m >= e.min_clearance_m - 1e-9  # the Riemannian path is the safer
    # Both planned on the frame's one mesh.
    assert frame.space.mesh.vertex_count > 1000 and frame.space.has_floor
    np.testing.assert_allclose(frame.space.clearance_at(r.pixels, "floor"), r.clearance_m, atol=1e-9)


def test_a_frame_says_how_long_each_step_took(frame):
    t = frame.seconds
    parts = [t.free_space, t.mesh, t.riemannian, t.euclidean]
    assert all(p > 0 for p in parts)
    assert t.total >= sum(parts) * 0.999 and t.total < sum(parts) + 1.0
    assert "NavigationFrame.Seconds(free_space=" in repr(t) and "NavigationFrame(" in repr(frame)


def test_the_members_are_views_that_keep_the_frame_alive(navigator, hall_image):
    path = navigator.process(hall_image, START, GOAL).riemannian  # the frame itself is gone
    mask = navigator.process(hall_image, START, GOAL).free_space.mask
    import gc
    gc.collect()
    assert len(path.pixels) == len(path) > 100 and mask.shape == (600, 800) and mask.any()


def test_the_free_space_alone_is_the_extractors(parabolic, navigator, hall_image, frame):
    fs = navigator.free_space(hall_image)
    np.testing.assert_array_equal(fs.mask, frame.free_space.mask)
    np.testing.assert_array_equal(fs.mask, catageo.FreeSpaceExtractor(parabolic).extract(hall_image).mask)


def test_options_choose_the_planners(parabolic, hall_image, frame):
    o = catageo.NavigatorOptions(compare_euclidean=False)
    o.riemannian.max_speed = 0.5
    o.free_space.margin = 1
    assert o.mesh.max_edge == 8.0 and o.mesh.lattice_seeds and o.compare_euclidean is False
    nav = catageo.Navigator(parabolic, o)
    f = nav.process(hall_image, START, GOAL)
    assert len(f.euclidean) == 0 and f.seconds.euclidean == 0.0
    np.testing.assert_array_equal(f.riemannian.pixels, frame.riemannian.pixels)  # max_speed only scales the speed
    np.testing.assert_allclose(f.riemannian.velocity_mps, 0.5 * frame.riemannian.velocity_mps, rtol=1e-12)
    assert nav.options.riemannian.max_speed == 0.5 and nav.options.euclidean.metric == catageo.PathMetric.euclidean
    assert nav.camera.image_size == (800, 600)
    # Keywords are the options' fields, as everywhere.
    k = catageo.Navigator(parabolic, compare_euclidean=False, riemannian=catageo.PlanningOptions(metric="sphere"))
    assert k.process(hall_image, START, GOAL).riemannian.metric == catageo.PathMetric.sphere
    with pytest.raises(TypeError, match="compare_euclidian"):
        catageo.Navigator(parabolic, compare_euclidian=False)
    with pytest.raises(catageo.InvalidArgument, match="max_distance"):
        catageo.Navigator(parabolic, free_space=catageo.FreeSpaceOptions(max_distance=0))


def test_when_planning_fails_the_error_holds_the_free_space(parabolic, hall_label, navigator, hall_image):
    box = tuple(parabolic.project([1.2, 0.05, 0.7]))  # the middle of a box standing on the floor
    with pytest.raises(catageo.PlanningError) as e:
        navigator.process(hall_image, START, box)
    assert e.value.reason == catageo.PlanningErrorReason.goal_not_free
    partial = e.value.frame
    assert iou(partial.free_space.mask, hall_label, parabolic.domain_mask()) >= 0.95
    assert partial.space is not None and partial.space.mesh.vertex_count > 1000
    assert len(partial.riemannian) == 0 and len(partial.euclidean) == 0
    # Errors raised elsewhere have no frame.
    with pytest.raises(catageo.PlanningError) as e:
        catageo.plan(hall_label, parabolic, START, box)
    assert e.value.frame is None


def test_an_image_of_another_size_is_a_data_error(navigator, hall_image):
    with pytest.raises(catageo.DataError, match="800x100 but the calibration is 800x600"):
        navigator.process(hall_image[:100], START, GOAL)
    with pytest.raises(ValueError, match="image: expected"):
        navigator.process(hall_image.astype(np.float64), START, GOAL)
