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


def test_reads_refuse_an_unexpected_size_before_decoding():
    hall = SCENES / "obstacles_indoor_parabolic.png"
    assert catageo.read_image(hall, expected=(800, 600)).shape == (600, 800, 3)
    with pytest.raises(catageo.DataError, match="800x600"):
        catageo.read_image(hall, expected=(640, 480))
    label = SCENES / "obstacles_indoor_parabolic_label.png"
    assert catageo.read_mask(label, expected=(800, 600)).shape == (600, 800)
    with pytest.raises(catageo.DataError, match="800x600"):
        catageo.read_mask(label, (800, 601))


def test_image_files_are_told_by_their_signature(tmp_path):
    assert catageo.is_image_file(SCENES / "obstacles_indoor_parabolic.png")
    assert catageo.is_image_file(SCENES / "tuning" / "office_doorway_tiles.jpg")
    (tmp_path / "notes.png").write_text("a text file named .png")
    assert not catageo.is_image_file(tmp_path / "notes.png")
    assert not catageo.is_image_file(tmp_path / "missing.png")
    (tmp_path / "head.png").write_bytes(b"\x89PNG\r\n\x1a\n")  # the signature alone: still an image file
    assert catageo.is_image_file(tmp_path / "head.png")


def test_outputs_are_checked_before_the_work(tmp_path):
    catageo.check_image_output(tmp_path / "a.png", np.uint8, 3)
    catageo.check_image_output(tmp_path / "d.png", "uint16")
    catageo.check_image_output(tmp_path / "f.tiff", np.float32)
    with pytest.raises(catageo.InvalidArgument):
        catageo.check_image_output(tmp_path / "f.png", np.float32)  # PNG cannot keep floats
    with pytest.raises(catageo.InvalidArgument):
        catageo.check_image_output(tmp_path / "d.jpg", np.uint16)  # JPEG takes 8 bits
    with pytest.raises(catageo.InvalidArgument, match="cannot encode as .xyz"):
        catageo.check_image_output(tmp_path / "a.xyz", np.uint8)  # no encoder, as write_image says
    with pytest.raises(catageo.InvalidArgument, match="write a .tiff"):
        catageo.check_image_output(tmp_path / "f", np.float64, format=".png")  # the format overrides the path
    (tmp_path / "there.png").write_bytes(b"")
    with pytest.raises(catageo.IoError):
        catageo.check_image_output(tmp_path / "there.png", np.uint8, overwrite=False)
    with pytest.raises(catageo.IoError):
        catageo.check_image_output(tmp_path, np.uint8, format=".png")  # a directory
    with pytest.raises(catageo.InvalidArgument, match="dtype"):
        catageo.check_image_output(tmp_path / "c.png", np.complex64)
    with pytest.raises(catageo.InvalidArgument, match="channels"):
        catageo.check_image_output(tmp_path / "c.png", np.uint8, 5)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["there.png"]  # nothing written


def test_an_atomic_file_appears_whole_or_not_at_all(tmp_path):
    out = tmp_path / "out.csv"
    with catageo.AtomicFile(out) as f:
        f.write("x,y\n")
        f.write(b"1,2\n")
        assert not out.exists() and f.pending and f.path == str(out)
    assert out.read_text() == "x,y\n1,2\n" and not f.pending
    with pytest.raises(catageo.IoError, match="already written"):
        f.write("more")
    # An exception in the block discards the file: the old content stays, no temporary file is left.
    with pytest.raises(RuntimeError):
        with catageo.AtomicFile(out) as g:
            g.write("half")
            raise RuntimeError("stopped")
    assert out.read_text() == "x,y\n1,2\n"
    h = catageo.AtomicFile(tmp_path / "other.txt")
    h.write("never")
    h.discard()
    del h
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.csv"]
    # The constructor refuses what commit() would.
    with pytest.raises(catageo.IoError):
        catageo.AtomicFile(out, overwrite=False)
    k = catageo.AtomicFile(tmp_path / "late.txt", overwrite=False)
    (tmp_path / "late.txt").write_text("first")
    k.write("second")
    with pytest.raises(catageo.IoError):
        k.commit()  # another writer got there first
    assert (tmp_path / "late.txt").read_text() == "first" and not k.pending
    assert sorted(p.name for p in tmp_path.iterdir()) == ["late.txt", "out.csv"]
