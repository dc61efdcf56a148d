# SPDX-License-Identifier: GPL-3.0-or-later
"""Free space against the exact label of a ray-traced render, and the same
answer whatever layout the image comes in."""

import numpy as np
import pytest

import catageo
from conftest import SCENES

NAMES = ["obstacles_indoor_parabolic", "corridor_indoor_hyperbolic"]


def iou(a, b, domain):
    a, b, d = a != 0, b != 0, domain != 0
    return ((a & b & d).sum()) / ((a | b) & d).sum()


def polygon_area(p):
    x, y = p[:, 0], p[:, 1]
    return 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


@pytest.mark.parametrize("name", NAMES)
def test_free_space_matches_the_exact_label(name):
    camera = catageo.read_calibration(SCENES / f"{name}.yaml")
    image = catageo.read_image(SCENES / f"{name}.png")
    label = catageo.read_mask(SCENES / f"{name}_label.png")
    fs = catageo.free_space(image, camera)
    assert fs.mask.shape == label.shape and fs.mask.dtype == np.uint8
    assert set(np.unique(fs.mask)) <= {0, 255}
    assert iou(fs.mask, label, camera.domain_mask()) >= 0.95
    assert catageo.mask_iou(fs.mask, label, camera.domain_mask()) == pytest.approx(
        iou(fs.mask, label, camera.domain_mask()))
    assert fs.distance.dtype == np.float32 and np.isnan(fs.distance[0, 0])
    assert 0 < fs.threshold < 3
    # The outlines bound the mask: their area, less the holes', is its pixel count.
    area = sum(polygon_area(o) for o in fs.outlines) - sum(polygon_area(h) for h in fs.holes)
    assert area == pytest.approx(np.count_nonzero(fs.mask), rel=0.03)


@pytest.fixture(scope="module")
def reference(parabolic, hall_image):
    return catageo.free_space(hall_image, parabolic)


def test_any_layout_gives_the_same_free_space(parabolic, hall_image, reference):
    for name, image in [
        ("negative row stride", np.flip(np.flip(hall_image, 0).copy(), 0)),
        ("Fortran order", np.asfortranarray(hall_image)),
        ("a crop of a wider array", np.pad(hall_image, ((0, 0), (3, 5), (0, 0)))[:, 3:-5]),
        ("BGRA", np.dstack([hall_image, np.full(hall_image.shape[:2], 255, np.uint8)])),
    ]:
        np.testing.assert_array_equal(catageo.free_space(image, parabolic).mask, reference.mask, err_msg=name)
    for name, image in [("uint16", hall_image.astype(np.uint16) * 257),
                        ("float32", hall_image.astype(np.float32) / 255)]:
        assert iou(catageo.free_space(image, parabolic).mask, reference.mask, parabolic.domain_mask()) > 0.999, name
    grey = hall_image.mean(axis=2).astype(np.uint8)
    assert catageo.free_space(grey, parabolic).mask.shape == (600, 800)
    assert catageo.free_space(grey[:, :, None], parabolic).mask.shape == (600, 800)


def test_results_are_views_of_the_result(reference):
    a, b = reference.mask, reference.mask
    assert a is not b and np.shares_memory(a, b)  # no copy per access
    assert not a.flags.owndata
    assert np.shares_memory(reference.distance, reference.distance)


def test_options_as_keywords_or_an_object(parabolic, hall_image):
    a = catageo.free_space(hall_image, parabolic, threshold=0.2, morphology_radius=0)
    o = catageo.FreeSpaceOptions(threshold=0.2)
    o.morphology_radius = 0
    b = catageo.extract_free_space(hall_image, parabolic, o)
    assert a.threshold == b.threshold == 0.2
    np.testing.assert_array_equal(a.mask, b.mask)
    assert a.threshold_method == catageo.ThresholdMethod.given


def test_wrong_images_are_clear_errors(parabolic, hall_image):
    with pytest.raises(catageo.DataError, match="800x100 but the calibration is 800x600"):
        catageo.free_space(hall_image[:100], parabolic)
    with pytest.raises(ValueError, match="image: expected a uint8, uint16 or float32 array.*got a float64"):
        catageo.free_space(hall_image.astype(np.float64), parabolic)
    with pytest.raises(ValueError, match=r"got a uint8 array of shape \(600, 800, 2\)"):
        catageo.free_space(hall_image[:, :, :2], parabolic)
    with pytest.raises(ValueError, match=r"shape \(600,\)"):
        catageo.free_space(hall_image[:, 0, 0], parabolic)
    with pytest.raises(TypeError, match="image: expected a numpy array, got None"):
        catageo.free_space(None, parabolic)
    with pytest.raises(TypeError, match="unexpected keyword argument 'treshold'"):
        catageo.free_space(hall_image, parabolic, treshold=0.2)
    with pytest.raises(TypeError, match="options must be a FreeSpaceOptions"):
        catageo.free_space(hall_image, parabolic, catageo.PlanningOptions())
    with pytest.raises(catageo.InvalidArgument, match="max_distance"):
        catageo.free_space(hall_image, parabolic, max_distance=0)


def test_an_extractor_gives_the_free_space_frame_after_frame(parabolic, hall_image, reference):
    extractor = catageo.FreeSpaceExtractor(parabolic)
    for _ in range(2):
        fs = extractor.extract(hall_image)
        np.testing.assert_array_equal(fs.mask, reference.mask)
    # By default a non-floor front competes with the floor's: no threshold to choose.
    assert fs.threshold_method == catageo.ThresholdMethod.competing_fronts
    assert 0.5 < fs.confidence <= 1 and fs.warnings == [] and fs.seeds_used > 0
    assert fs.floor_likelihood.shape == (600, 800) and fs.non_floor_distance.dtype == np.float32
    # The front stops at the threshold, and a given threshold gives the same mask.
    assert np.nanmax(fs.distance[parabolic.domain_mask() != 0]) < fs.threshold + 0.1
    given = catageo.free_space(hall_image, parabolic, threshold=fs.threshold)
    assert given.threshold_method == catageo.ThresholdMethod.given
    np.testing.assert_array_equal(given.mask, fs.mask)
    assert extractor.options.max_distance == 3.0 and extractor.camera.image_size == (800, 600)


def test_arrays_of_an_earlier_frame_stay_as_they_were(parabolic, hall_image):
    # The extractor keeps its buffers from frame to frame; arrays taken from
    # a FreeSpace (views of its memory) keep that memory theirs, even once
    # the FreeSpace object itself is gone.
    extractor = catageo.FreeSpaceExtractor(parabolic)
    first = extractor.extract(hall_image)
    mask, distance = first.mask, first.distance
    kept_mask, kept_distance = mask.copy(), distance.copy()
    del first
    flipped = np.ascontiguousarray(hall_image[:, ::-1])
    for _ in range(2):
        other = extractor.extract(flipped)
        assert (other.mask != kept_mask).sum() > 1000
    np.testing.assert_array_equal(mask, kept_mask)
    np.testing.assert_array_equal(distance, kept_distance)  # NaN where NaN was


def test_without_a_valley_the_threshold_is_otsus_split():
    D = (0.0003 * np.arange(10000, dtype=np.float32)).reshape(100, 100)  # uniform on [0, 3)
    choice = catageo.choose_threshold(D, 3.0)
    assert choice.method == catageo.ThresholdMethod.otsu
    assert choice.threshold == pytest.approx(1.5, abs=0.05)  # Otsu halves a uniform distribution
    assert 0.7 < choice.confidence < 0.8  # 3/4 of its variance lies between the halves
    assert catageo.automatic_threshold(D, 3.0) == choice.threshold


def test_without_the_likelihood_map_the_free_space_is_the_same(parabolic, hall_image, reference):
    lean = catageo.free_space(hall_image, parabolic, floor_likelihood_map=False)
    assert lean.floor_likelihood is None and reference.floor_likelihood is not None
    np.testing.assert_array_equal(lean.mask, reference.mask)
    np.testing.assert_array_equal(lean.distance, reference.distance)


def test_the_options_defaults_are_the_documented_ones():
    # The defaults catageo/freespace.hpp documents.
    o = catageo.FreeSpaceOptions()
    assert o.colour_metric == catageo.ColourMetric.quasi_invariant
    assert (o.intensity_weight, o.appearance_weight, o.appearance_scale, o.texture_damping) == (0.3, -1.0, 2.0, 0.1)
    assert (o.non_floor_likelihood, o.non_floor_appearance, o.competing_limit) == (0.05, 0.0, 0.3)
    assert (o.median_size, o.competing_front, o.margin, o.working_scale) == (5, -1, 1, 0.0)
    assert (o.seed_margin, o.threshold, o.max_distance, o.morphology_radius) == (4.0, 0.0, 3.0, 2)
    assert (o.min_hole_area, o.polygon_tolerance, o.hybrid_lambda, o.first_pass_scale) == (30.0, 0.5, 0.0, 0.5)
    assert o.floor_likelihood_map is True and "floor_likelihood_map=True" in repr(o)
    o = catageo.FreeSpaceOptions(first_pass_scale=1.0)
    assert o.first_pass_scale == 1.0 and "first_pass_scale=1" in repr(o)
    o = catageo.FreeSpaceOptions(working_scale=0.5, non_floor_likelihood=0.1, non_floor_appearance=0.5,
                                 competing_limit=0.2, margin=2)
    assert (o.working_scale, o.non_floor_likelihood, o.non_floor_appearance, o.competing_limit, o.margin) == (
        0.5, 0.1, 0.5, 0.2, 2)
    assert "working_scale=0.5" in repr(o) and "margin=2" in repr(o)


def test_the_working_scale_keeps_the_free_space_of_the_label(parabolic, hall_image, hall_label, reference):
    domain = parabolic.domain_mask()
    full = catageo.free_space(hall_image, parabolic, working_scale=1.0)  # the fronts at full resolution
    assert iou(full.mask, hall_label, domain) >= 0.95 and iou(reference.mask, hall_label, domain) >= 0.95
    # The outline is at full resolution either way; the two agree but for a pixel or two along it.
    assert iou(full.mask, reference.mask, domain) > 0.97
    for bad in (1.5, -0.1, float("nan")):
        with pytest.raises(catageo.InvalidArgument, match="working_scale"):
            catageo.free_space(hall_image, parabolic, working_scale=bad)


def test_a_first_pass_at_the_working_resolution_keeps_the_label(parabolic, hall_image, hall_label):
    domain = parabolic.domain_mask()
    one = catageo.free_space(hall_image, parabolic, first_pass_scale=1.0)
    assert iou(one.mask, hall_label, domain) >= 0.95
    for bad in (0.0, 1.5, float("nan")):
        with pytest.raises(catageo.InvalidArgument, match="first_pass_scale"):
            catageo.free_space(hall_image, parabolic, first_pass_scale=bad)


def test_the_margin_keeps_free_space_inside_the_boundary(parabolic, hall_image, hall_label):
    none = catageo.free_space(hall_image, parabolic, margin=0).mask != 0
    wide = catageo.free_space(hall_image, parabolic, margin=4).mask != 0
    assert (wide & ~none).sum() == 0 and wide.sum() < none.sum()
    # Precision is safety: with the wider margin a smaller share of the free pixels lies on an obstacle.
    label = hall_label != 0
    assert (wide & ~label).sum() / wide.sum() <= (none & ~label).sum() / none.sum()


def test_the_paper_metric_chooses_a_threshold(parabolic, hall_image, hall_label):
    fs = catageo.free_space(hall_image, parabolic, colour_metric=catageo.ColourMetric.paper)
    # Without the competing front the threshold is chosen from the histogram, and says how.
    assert fs.threshold_method in (catageo.ThresholdMethod.valley, catageo.ThresholdMethod.otsu)
    assert 0 <= fs.confidence <= 1 and all(isinstance(w, str) for w in fs.warnings)
    assert (fs.threshold_method == catageo.ThresholdMethod.otsu) == any("Otsu" in w for w in fs.warnings)
    assert fs.floor_likelihood is None and fs.non_floor_distance is None  # both cues off with the paper's metric
    assert iou(fs.mask, hall_label, parabolic.domain_mask()) >= 0.9


def test_a_tighter_competing_limit_frees_less(parabolic, hall_image, reference):
    tight = catageo.free_space(hall_image, parabolic, competing_limit=0.02)
    assert np.count_nonzero(tight.mask) < np.count_nonzero(reference.mask)
    assert (tight.mask != 0).sum() - ((tight.mask != 0) & (reference.mask != 0)).sum() <= 0.01 * (
        tight.mask != 0).sum()
