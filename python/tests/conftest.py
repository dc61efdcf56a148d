# SPDX-License-Identifier: GPL-3.0-or-later
"""Shared fixtures, and the unified camera model written out again in numpy
from its closed form (docs/algorithm.md section 1): the truth the bindings
are checked against, independent of the library's code."""

import os
import pathlib

import numpy as np
import pytest

import catageo

SOURCE = pathlib.Path(os.environ.get("CATAGEO_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
SCENES = SOURCE / "data" / "scenes"
CALIB = SOURCE / "data" / "calib"
TEST_DATA = SOURCE / "tests" / "data"


@pytest.fixture(scope="session")
def parabolic():
    return catageo.read_calibration(SCENES / "obstacles_indoor_parabolic.yaml")


@pytest.fixture(scope="session")
def hyperbolic():
    return catageo.read_calibration(CALIB / "hyperbolic_800x600.yaml")


@pytest.fixture(scope="session")
def hall_image():
    return catageo.read_image(SCENES / "obstacles_indoor_parabolic.png")


@pytest.fixture(scope="session")
def hall_label():
    return catageo.read_mask(SCENES / "obstacles_indoor_parabolic_label.png")


def closed_form_lift(p, uv):
    """Pixels (N x 2) to unit rays for a camera without distortion."""
    uv = np.asarray(uv, dtype=float)
    yd = (uv[:, 1] - p.cy) / p.fy
    x = (uv[:, 0] - p.cx - p.skew * yd) / p.fx
    y = yd
    r2 = x * x + y * y
    a = (p.xi + np.sqrt(1 + (1 - p.xi**2) * r2)) / (1 + r2)
    return np.stack([a * x, a * y, a - p.xi], axis=1)


def closed_form_project(p, X):
    """Points (N x 3) to pixels, with radial-tangential distortion; NaN
    where the model does not see them (sz <= -min(xi, 1/xi))."""
    X = np.asarray(X, dtype=float)
    s = X / np.linalg.norm(X, axis=1, keepdims=True)
    limit = 0.0 if p.xi == 0 else -min(p.xi, 1 / p.xi)
    w = s[:, 2] + p.xi
    with np.errstate(divide="ignore", invalid="ignore"):  # w = 0 straight behind a parabola
        mx, my = s[:, 0] / w, s[:, 1] / w
    k1, k2, p1, p2 = p.distortion
    r2 = mx * mx + my * my
    radial = 1 + k1 * r2 + k2 * r2 * r2
    dx = mx * radial + 2 * p1 * mx * my + p2 * (r2 + 2 * mx * mx)
    dy = my * radial + p1 * (r2 + 2 * my * my) + 2 * p2 * mx * my
    uv = np.stack([p.fx * dx + p.skew * dy + p.cx, p.fy * dy + p.cy], axis=1)
    uv[~(s[:, 2] > limit)] = np.nan
    return uv


def great_circle(a, b):
    return np.arctan2(np.linalg.norm(np.cross(a, b), axis=-1), np.sum(a * b, axis=-1))
