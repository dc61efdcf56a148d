# SPDX-License-Identifier: GPL-3.0-or-later
"""Calibration files and the mirror's circles: a Kalibr camchain's cameras
against the numbers in the file, fit_mirror against the exact calibrations
of the ray-traced renders and against circles drawn with known radii."""

import numpy as np
import pytest

import catageo
from conftest import SCENES, TEST_DATA

CAMCHAIN = TEST_DATA / "kalibr_camchain.yaml"


def test_a_camchains_camera_is_read_by_name():
    # cam1's intrinsics as the file writes them: [xi, fu, fv, pu, pv], radtan distortion.
    cam, fmt = catageo.read_calibration(CAMCHAIN, return_format=True, camera="cam1")
    assert fmt == catageo.CalibrationFormat.kalibr
    p = cam.parameters
    assert (p.xi, p.fx, p.fy, p.cx, p.cy) == (0.9310, 462.1, 461.6, 370.2, 245.9)
    assert p.distortion == (-0.0401, 0.0061, 0.0002, -0.0003) and p.image_size == (752, 480)
    cam0 = catageo.read_calibration(CAMCHAIN, options=catageo.CalibrationOptions(camera="cam0"))
    assert (cam0.parameters.xi, cam0.parameters.fx) == (0.9281, 461.27)
    # Keywords win over the options object, as everywhere.
    again = catageo.read_calibration(CAMCHAIN, options=catageo.CalibrationOptions(camera="cam0"), camera="cam1")
    assert again.parameters.xi == 0.9310
    text = CAMCHAIN.read_text()
    assert catageo.parse_calibration(text, "chain.yaml", camera="cam1").parameters.cx == 370.2


def test_a_camchain_with_several_cameras_needs_one_named():
    with pytest.raises(catageo.DataError, match=r"a Kalibr file with 2 cameras \(cam0, cam1\): name the one"):
        catageo.read_calibration(CAMCHAIN)
    with pytest.raises(catageo.DataError, match=r"no camera 'cam7' in this Kalibr file \(it has cam0, cam1\)"):
        catageo.read_calibration(CAMCHAIN, camera="cam7")
    # The other formats describe one camera, unnamed.
    with pytest.raises(catageo.DataError, match="camera 'cam0' was asked for"):
        catageo.read_calibration(SCENES / "obstacles_indoor_parabolic.yaml", camera="cam0")
    with pytest.raises(TypeError, match="read_calibration"):
        catageo.read_calibration(CAMCHAIN, cam="cam1")
    assert repr(catageo.CalibrationOptions(camera="cam1")) == "CalibrationOptions(camera='cam1')"


# The scenes whose rim and blind spot fitMirror finds (tests/test_calibration.cpp): the corridor's
# straight walls outvote the mirror's circles and the crossroads' rim lies against a sky gradient.
FOUND = ["obstacles_indoor_parabolic", "obstacles_outdoor_hyperbolic", "tuning/office_doorway_tiles",
         "tuning/street_sun_parabolic", "tuning/lobby_glossy_grey", "tuning/corridor_crop_carpet",
         "tuning/warehouse_1280_hyperbolic", "tuning/rover_workshop_planks", "tuning/tabletop_mat_body"]


@pytest.mark.parametrize("name", FOUND)
def test_the_mirror_fit_finds_the_renders_exact_circles(name):
    # The renders' calibrations are exact (centre, rim); their blind radius is the mast's top edge
    # plus a 3 px margin.
    cam = catageo.read_calibration(SCENES / f"{name}.yaml")
    path = SCENES / f"{name}.png"
    if not path.exists():
        path = SCENES / f"{name}.jpg"
    f = catageo.fit_mirror(catageo.read_image(path, catageo.IMREAD_UNCHANGED))
    p = cam.parameters
    assert np.hypot(f.centre[0] - p.cx, f.centre[1] - p.cy) < 0.5
    assert f.rim_radius == pytest.approx(p.rim_radius, abs=0.5)
    assert f.blind_radius == pytest.approx(p.blind_radius - 3.0, abs=1.5)
    assert 0.8 < f.rim_support <= 1.0 and f.blind_contrast > 0


def drawn_mirror(size, centre, rim, blind, oversample=4):
    """A bright mirror disc with a dark blind spot on a dark ground, each pixel the mean of
    oversample^2 samples (edges anti-aliased as a camera sees them)."""
    w, h = size
    o = (np.arange(oversample) + 0.5) / oversample - 0.5
    ys = (np.arange(h)[:, None] + o[None, :]).ravel()
    xs = (np.arange(w)[:, None] + o[None, :]).ravel()
    r = np.hypot(xs[None, :] - centre[0], ys[:, None] - centre[1])
    value = np.where(r <= rim, 170.0, 25.0)
    value = np.where(r <= blind, 15.0, value)
    return value.reshape(h, oversample, w, oversample).mean(axis=(1, 3)).round().astype(np.uint8)


def test_the_mirror_fit_finds_drawn_circles_off_centre():
    centre, rim, blind = (331.3, 236.6), 201.5, 47.0
    image = drawn_mirror((640, 480), centre, rim, blind)
    for img in (image, np.dstack([image] * 3), image.astype(np.float32) / 255):
        f = catageo.fit_mirror(img)
        assert np.hypot(f.centre[0] - centre[0], f.centre[1] - centre[1]) < 0.5
        assert f.rim_radius == pytest.approx(rim, abs=0.5)
        assert f.blind_radius == pytest.approx(blind, abs=1.5)
        assert f.rim_support > 0.9
    assert "MirrorFit(centre=(" in repr(f)


def test_the_mirror_fit_refuses_an_image_without_circles():
    with pytest.raises(catageo.DataError):
        catageo.fit_mirror(np.full((300, 400, 3), 90, np.uint8))
    with pytest.raises(catageo.InvalidArgument, match="image"):
        catageo.fit_mirror(np.zeros((30, 40), np.float64))
