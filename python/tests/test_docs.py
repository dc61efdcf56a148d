# SPDX-License-Identifier: GPL-3.0-or-later
"""The Python examples of docs/python.md and README.md run as written, from
the top of a tree that has the bundled samples."""

import os
import re
import subprocess
import sys

import pytest

from conftest import SOURCE


def first_python_block(path):
    return re.search(r"```python\n(.*?)```", path.read_text(), re.S).group(1)


@pytest.mark.parametrize("doc", ["docs/python.md", "README.md"])
def test_the_example_runs(doc, tmp_path):
    (tmp_path / "data").symlink_to(SOURCE / "data")
    env = dict(os.environ, MPLBACKEND="Agg")
    run = subprocess.run([sys.executable, "-c", first_python_block(SOURCE / doc)], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    if doc == "README.md":
        shape, length, clearance = re.fullmatch(r"\((\d+), 2\) (\S+) (\S+)\n", run.stdout).groups()
    else:
        m = re.match(r"(\d+) points, (\S+) m long, at least (\S+) m from every obstacle\n", run.stdout)
        assert m, run.stdout
        length, clearance = m.group(2), m.group(3)
        assert ("wrote path.png" in run.stdout) == (tmp_path / "path.png").exists()
    assert 4.0 < float(length) < 7.0 and 0.2 < float(clearance) < 1.0
