#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""`catageo run VIDEO --outputs report` per frame, against scikit-fmm in the same run.

For each bundled 800x600 sample, an MJPEG video of the sample repeated
(--frames, 30 by default) is made once; then, for each round, one scikit-fmm
solve of an 800x600 grid is timed (median of 5, the yardstick of the speed
targets, as bench/scikit_fmm.hpp times it), and `catageo run` processes each
video with `--outputs report` on one core. A frame's time is report.json's
`seconds.total` (decoding, free space, mesh, both plans, writing; start-up
excluded); a run's figure is the median over its frames. With --baseline, a
second build runs right after the first on every video, so that both see
the same machine (each build goes first in every other round). Beside the
median sample's ratio, each sample's own (its frame over the solve of the
same round, the median over the rounds): the bound holds for every sample
only if it holds for the slowest.

    python3 bench/video_run.py [--catageo BIN] [--baseline BIN] [--rounds N] [--frames N]

Needs OpenCV's Python module (python3-opencv) to write the videos, and
scikit-fmm in the `python3` on PATH for the reference (pip install
scikit-fmm numpy). Prints a Markdown table and, per build, the median over
the rounds of the frame / scikit-fmm ratio (the target: <= 1/3).
"""
import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile

import cv2

TOP = pathlib.Path(__file__).resolve().parent.parent
SCENES = TOP / "data" / "scenes"
SAMPLES = ["corridor_indoor_hyperbolic", "crossroads_outdoor_parabolic",
           "obstacles_indoor_parabolic", "obstacles_outdoor_hyperbolic"]
SCIKIT = """
import time, numpy as np, skfmm
phi = np.ones((600, 800)); phi[300, 500] = -1
ts = []
for i in range(5):
    t = time.perf_counter(); skfmm.distance(phi, order=1); ts.append(time.perf_counter() - t)
print(sorted(ts)[2] * 1e3)
"""


def scikit_ms():
    r = subprocess.run(["python3", "-c", SCIKIT], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("scikit-fmm reference: not installed in the python3 on PATH (pip install scikit-fmm numpy)")
    return float(r.stdout)


def make_video(png, path, frames):
    image = cv2.imread(str(png))
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 30, (image.shape[1], image.shape[0]))
    if not writer.isOpened():
        sys.exit("OpenCV cannot write MJPEG videos here")
    for _ in range(frames):
        writer.write(image)
    writer.release()


def start_goal(catageo, name):
    scene = json.loads((SCENES / (name + ".json")).read_text())
    points = "".join(f"{scene[k][0]},{scene[k][1]},{scene['floor_height']}\n" for k in ("start", "goal"))
    r = subprocess.run([catageo, "camera", "--calib", str(SCENES / (name + ".yaml")), "--stdin", "project"],
                       input=points, capture_output=True, text=True, check=True)
    rows = r.stdout.strip().splitlines()[-2:]  # x,y,z,u,v
    return [",".join(row.split(",")[3:5]) for row in rows]


def run(catageo, video, name, start, goal, outdir):
    """The median per-frame seconds.total [ms] and the run's peak RSS [MB]."""
    cmd = [catageo, "run", str(video), "--calib", str(SCENES / (name + ".yaml")), "--start", start,
           "--goal", goal, "--outdir", str(outdir), "--overwrite", "--outputs", "report", "-q"]
    p = subprocess.Popen(cmd, env=dict(os.environ, OMP_NUM_THREADS="1"))
    _, status, usage = os.wait4(p.pid, 0)
    if status != 0:
        sys.exit(f"{' '.join(cmd)} failed")
    frames = json.loads((outdir / "report.json").read_text())["frames"]
    return statistics.median(f["seconds"]["total"] * 1e3 for f in frames), usage.ru_maxrss / 1024.0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--catageo", default=str(TOP / "build" / "tools" / "catageo"))
    ap.add_argument("--baseline", help="a second catageo binary, run alternately with the first")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--frames", type=int, default=30)
    a = ap.parse_args()
    builds = {"catageo": a.catageo}
    if a.baseline:
        builds["baseline"] = a.baseline
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        points = {}
        for name in SAMPLES:
            make_video(SCENES / (name + ".png"), tmp / (name + ".avi"), a.frames)
            points[name] = start_goal(a.catageo, name)
        ms = {(b, n): [] for b in builds for n in SAMPLES}
        rss = {b: 0.0 for b in builds}
        ratios = {b: [] for b in builds}
        references = []
        for r in range(a.rounds):
            reference = scikit_ms()
            references.append(reference)
            order = list(builds.items())
            for b, binary in order if r % 2 == 0 else reversed(order):  # each first in every other round
                medians = []
                for name in SAMPLES:
                    m, peak = run(binary, tmp / (name + ".avi"), name, *points[name], tmp / "out")
                    ms[(b, name)].append(m)
                    medians.append(m)
                    rss[b] = max(rss[b], peak)
                ratios[b].append(statistics.median(medians) / reference)
            print(f"round {r + 1}/{a.rounds}: scikit-fmm {reference:.1f} ms; " +
                  "; ".join(f"{b} ratio {ratios[b][-1]:.3f}" for b in builds), file=sys.stderr, flush=True)
    print(f"`catageo run VIDEO --outputs report`, {a.frames}-frame 800x600 MJPEG per sample, {a.rounds} rounds; "
          f"scikit-fmm's solve {min(references):.1f}-{max(references):.1f} ms (median {statistics.median(references):.1f})\n")
    print("| sample | " + " | ".join(f"{b}: frame ms (median of rounds, lowest)" for b in builds) + " |")
    print("|---|" + "---|" * len(builds))
    for name in SAMPLES:
        print(f"| {name} | " + " | ".join(
            f"{statistics.median(ms[(b, name)]):.1f} ({min(ms[(b, name)]):.1f})" for b in builds) + " |")
    print()
    for b in builds:
        print(f"{b}: frame / scikit-fmm, the median over the samples, per round: "
              f"{', '.join(f'{x:.3f}' for x in ratios[b])}; median {statistics.median(ratios[b]):.3f} "
              f"(target <= 0.333); peak RSS {rss[b]:.0f} MB")
        # Each sample against the solve of its own round: the bound holds for
        # every sample only if it holds for the slowest.
        per_sample = {n: statistics.median(m / r for m, r in zip(ms[(b, n)], references)) for n in SAMPLES}
        slowest = max(per_sample, key=per_sample.get)
        print(f"{b}: per sample, frame / scikit-fmm in the same round (median of rounds): " +
              ", ".join(f"{n} {x:.3f}" for n, x in per_sample.items()) +
              f"; slowest {slowest} {per_sample[slowest]:.3f}")


if __name__ == "__main__":
    main()
