# SPDX-License-Identifier: GPL-3.0-or-later
"""Files: atomic writes that refuse to overwrite when asked, images and masks
read within their limits, bad files as DataError."""

import numpy as np
import pytest

import catageo
from conftest import SCENES, TEST_DATA


def test_images_round_trip_exactly(tmp_path, hall_image):
    out = tmp_path / "hall.png"
    catageo.write_image(out, hall_image)
    np.testing.assert_array_equal(catageo.read_image(out), hall_image)
    grey = catageo.read_image(out, catageo.IMREAD_GRAYSCALE)
    assert grey.shape == (600, 800)
    deep = (np.arange(600 * 800, dtype=np.uint32) % 65536).astype(np.uint16).reshape(600, 800)
    catageo.write_image(tmp_path / "deep.png", deep)
    np.testing.assert_array_equal(catageo.read_image(tmp_path / "deep.png", catageo.IMREAD_UNCHANGED), deep)
    encoded = catageo.read_file(out)
    assert isinstance(encoded, bytes) and encoded[:4] == b"\x89PNG"
    np.testing.assert_array_equal(catageo.decode_image(encoded), hall_image)


def test_atomic_writes_refuse_to_overwrite(tmp_path):
    f = tmp_path / "a.txt"
    catageo.write_file_atomically(f, "first")
    with pytest.raises(catageo.IoError) as e:
        catageo.write_file_atomically(f, b"second", overwrite=False)
    assert f.read_text() == "first" and e.value.operation == "write" and e.value.path == str(f)
    catageo.write_file_atomically(f, b"third")
    assert f.read_bytes() == b"third"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt"]  # no temporary file left


def test_bad_images_are_data_errors():
    for name in ["corrupt.png", "truncated.png", "truncated.jpg", "text.png", "empty.png"]:
        with pytest.raises(catageo.DataError):
            catageo.read_image(TEST_DATA / "bad_images" / name)
    with pytest.raises(catageo.DataError):
        catageo.decode_image(b"not an image at all", "memory")
    with pytest.raises(catageo.DataError):
        catageo.read_mask(SCENES / "obstacles_indoor_parabolic.png")  # a colour image is no mask
    mask = catageo.read_mask(SCENES / "obstacles_indoor_parabolic_label.png")
    assert mask.dtype == np.uint8 and mask.shape == (600, 800)
    assert catageo.max_image_pixels() == 64 * 1024 * 1024
