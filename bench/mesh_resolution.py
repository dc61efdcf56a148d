#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""How the planning mesh's edge length changes what the planners compute.

For each bundled sample and each max_edge [px]: the mesh's vertices; F1 (fast
marching on the mesh, floor metric) against the exact clearance at the same
vertices (the floor distance to the nearest boundary sample); and both
planners' path length and least clearance (exact, along the path), in metres.

    PYTHONPATH=build/python python3 bench/mesh_resolution.py [MAX_EDGE ...]

Prints a Markdown table (docs/planning.md quotes it).
"""
import json
import pathlib
import sys

import numpy as np

import catageo

SCENES = pathlib.Path(__file__).resolve().parent.parent / "data" / "scenes"
SAMPLES = ["corridor_indoor_hyperbolic", "crossroads_outdoor_parabolic",
           "obstacles_indoor_parabolic", "obstacles_outdoor_hyperbolic"]


def pixel(camera, scene, key):
    u = camera.project(np.array([scene[key][0], scene[key][1], scene["floor_height"]]))
    return float(u[0]), float(u[1])


def main():
    edges = [float(a) for a in sys.argv[1:]] or [4.0, 6.0, 8.0, 10.0]
    print("| scene | max_edge | vertices | F1 - exact: mean | p99 of abs | max | Riemannian length, least clearance"
          " | Euclidean length, least clearance |")
    print("|---|---|---|---|---|---|---|---|")
    for name in SAMPLES:
        camera = catageo.read_calibration(str(SCENES / (name + ".yaml")))
        scene = json.loads((SCENES / (name + ".json")).read_text())
        start, goal = pixel(camera, scene, "start"), pixel(camera, scene, "goal")
        mask = np.asarray(catageo.free_space(catageo.read_image(str(SCENES / (name + ".png"))), camera).mask)
        for edge in edges:
            options = catageo.CdtOptions()  # the planner's defaults but for max_edge
            options.simplify_tolerance, options.max_edge, options.lattice_seeds = 1.0, edge, True
            space = catageo.FreeSpaceMesh(mask, camera, options)
            riemannian = catageo.PathPlanner(space, metric="riemannian").plan(start, goal)
            euclidean = catageo.PathPlanner(space, metric="euclidean").plan(start, goal)
            vertices = np.asarray(space.mesh.vertices)
            f1 = np.asarray(space.clearance("floor"))
            exact = np.asarray(space.clearance_at(vertices, "floor"))
            kept = np.isfinite(f1) & np.isfinite(exact) & (exact > 0)  # off the boundary, below the horizon
            error = f1[kept] - exact[kept]
            print(f"| {name} | {edge:g} | {len(vertices)} | {100 * error.mean():+.2f} cm"
                  f" | {100 * np.percentile(np.abs(error), 99):.2f} cm | {100 * error.max():+.2f} cm"
                  f" | {riemannian.length_m:.3f} m, {riemannian.min_clearance_m:.3f} m"
                  f" | {euclidean.length_m:.3f} m, {euclidean.min_clearance_m:.3f} m |", flush=True)


if __name__ == "__main__":
    main()
