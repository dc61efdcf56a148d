# SPDX-License-Identifier: GPL-3.0-or-later
"""Planning: a plan on the bundled hall checked against the scene's own
geometry (data/scenes/*.json, metres) and the closed-form floor points; a
corridor whose safest path and clearance are known; options and errors."""

import json

import numpy as np
import pytest

import catageo
from conftest import SCENES, closed_form_lift

NAME = "obstacles_indoor_parabolic"
START, GOAL = (558.8, 190.9), (213.0, 276.2)  # README's example


@pytest.fixture(scope="module")
def scene():
    return json.loads((SCENES / f"{NAME}.json").read_text())


@pytest.fixture(scope="module")
def free(parabolic, hall_label):
    return hall_label


@pytest.fixture(scope="module")
def path(parabolic, free):
    return catageo.plan(free, parabolic, start=START, goal=GOAL)


def floor_of(camera, uv):
    s = closed_form_lift(camera.parameters, uv)
    return camera.parameters.floor_height * s / s[:, 2:3]


def geometric_clearance(scene, X):
    """Distance [m] on the floor from points to the nearest obstacle footprint
    or wall of the scene; the free space seen in the image is no larger."""
    x, y = X[:, 0], X[:, 1]
    (x0, y0, x1, y1), = scene["free_rectangles"]
    d = np.minimum.reduce([x - x0, x1 - x, y - y0, y1 - y])
    for kind, *g in scene["obstacle_footprints"]:
        if kind == "box":
            bx0, by0, bx1, by1 = g
            dx = np.maximum.reduce([bx0 - x, np.zeros_like(x), x - bx1])
            dy = np.maximum.reduce([by0 - y, np.zeros_like(y), y - by1])
            d = np.minimum(d, np.hypot(dx, dy))
        else:
            cx, cy, r = g
            d = np.minimum(d, np.hypot(x - cx, y - cy) - r)
    return d


def label_clearance(camera, label, X, near=0.1):
    """Distance [m] on the floor from points X to the outline of the
    ray-traced free-space label (midpoints of free/non-free pixel pairs, the
    robot's footprint excluded), and the largest floor size [m] of a pixel
    on that outline within `near` of the nearest: the outline is known to
    that resolution."""
    p = camera.parameters
    f = label != 0
    rows, cols = np.nonzero(f[:, 1:] != f[:, :-1])
    a = np.column_stack([cols + 0.5, rows])
    rows, cols = np.nonzero(f[1:, :] != f[:-1, :])
    b = np.column_stack([cols, rows + 0.5])
    B = np.vstack([a, b]).astype(float)
    B = B[np.hypot(B[:, 0] - p.cx, B[:, 1] - p.cy) > p.blind_radius + 3]  # the footprint is free
    B = B[closed_form_lift(p, B)[:, 2] > 0.01]  # on the floor, below the horizon
    XB = floor_of(camera, B)[:, :2]
    pixel = np.maximum(np.linalg.norm(floor_of(camera, B + [1, 0])[:, :2] - XB, axis=1),
                       np.linalg.norm(floor_of(camera, B + [0, 1])[:, :2] - XB, axis=1))
    D = np.linalg.norm(np.asarray(X)[:, None, :2] - XB[None, :, :], axis=2)
    d = D.min(axis=1)
    return d, np.where(D <= d[:, None] + near, pixel[None, :], 0).max(axis=1)


def test_the_plan_on_the_hall_goes_from_start_to_goal(path, free):
    assert path.metric == catageo.PathMetric.floor  # 'riemannian' with floor_height: the floor metric
    assert path.pixels.shape == (len(path), 2) and len(path) > 100
    np.testing.assert_allclose(path.pixels[0], START, atol=1e-9)
    assert np.hypot(*(path.pixels[-1] - GOAL)) < 1.5
    rows, cols = np.round(path.pixels[:, 1]).astype(int), np.round(path.pixels[:, 0]).astype(int)
    assert (free[rows, cols] != 0).all()


def test_the_path_figures_follow_from_its_points(parabolic, path):
    X = floor_of(parabolic, path.pixels)
    np.testing.assert_allclose(path.floor, X, atol=1e-9)
    np.testing.assert_allclose(path.sphere, closed_form_lift(parabolic.parameters, path.pixels), atol=1e-12)
    assert path.length_m == pytest.approx(np.linalg.norm(np.diff(X, axis=0), axis=1).sum(), rel=1e-6)
    assert path.length_px == pytest.approx(np.linalg.norm(np.diff(path.pixels, axis=0), axis=1).sum(), rel=1e-9)
    assert path.min_clearance_m == pytest.approx(path.clearance_m.min())
    assert path.mean_clearance_m == pytest.approx(path.clearance_m.mean(), rel=1e-6)
    assert path.arc_length[0] == 0 and path.arc_length[-1] == pytest.approx(1.0)
    assert ((path.speed >= 0.05) & (path.speed <= 1)).all()


def test_the_clearance_is_within_the_scene_geometry(scene, parabolic, hall_label, path):
    # The scene's start and goal (metres) are the pixels the example plans between.
    np.testing.assert_allclose(floor_of(parabolic, [START, GOAL])[:, :2], [scene["start"], scene["goal"]], atol=0.02)
    truth = geometric_clearance(scene, path.floor)
    assert (truth > 0.1).all()  # the path keeps off every obstacle and wall
    # F1 is the distance to the free space's boundary: never beyond the
    # obstacles, up to the mesh's resolution (a few centimetres here).
    assert (path.clearance_m <= truth + 0.05).all()
    # The free space is the floor the camera sees: the obstacles and the floor
    # they hide. F1 is the distance to the outline of the ray-traced label,
    # within 1.5 px on the floor (the outline simplified within 1 px, pixel
    # centres half a pixel inside it).
    exact, pixel = label_clearance(parabolic, hall_label, path.floor)
    assert (np.abs(path.clearance_m - exact) <= 1.5 * pixel).all()
    assert path.min_clearance_m == pytest.approx(exact.min(), abs=0.01)


def test_riemannian_paths_keep_at_least_the_euclidean_clearance(parabolic, free, path):
    euclidean = catageo.plan(free, parabolic, START, GOAL, metric="euclidean")
    assert euclidean.metric == catageo.PathMetric.euclidean
    assert path.min_clearance_m >= euclidean.min_clearance_m - 1e-9


def test_a_corridor_path_follows_its_middle():
    camera = catageo.Camera(image_size=(800, 600), xi=1.0, fx=250.0, fy=250.0, cx=399.5, cy=299.5,
                            blind_radius=40.0, rim_radius=290.0)
    mask = np.zeros((600, 800), np.uint8)
    mask[:, 480:580] = 255  # 100 px wide: the middle is x = 529.5, 49.5 px from either side
    p = catageo.plan(mask, camera, (529.5, 250.0), (529.5, 350.0), metric="euclidean")
    np.testing.assert_allclose(p.pixels[:, 0], 529.5, atol=2.0)
    assert p.min_clearance == pytest.approx(49.5, abs=2.0)
    assert np.isnan(p.length_m) and p.floor.shape == (0, 3)  # no floor_height: no metres


def test_options_as_keywords_or_an_object_plan_alike(parabolic, free):
    o = catageo.PlanningOptions(metric="sphere", min_speed=0.1, saturation=0.2)
    o.mesh.max_edge = 6.0
    a = catageo.plan_path(free, parabolic, START, GOAL, o)
    b = catageo.plan(free, parabolic, START, GOAL, metric="sphere", min_speed=0.1, saturation=0.2,
                     mesh=catageo.CdtOptions(max_edge=6.0, lattice_seeds=True))  # the planner's defaults but one
    c = catageo.plan(free, parabolic, START, GOAL, metric=None, options=o)
    planner = catageo.PathPlanner(free, parabolic, o)
    d = planner.plan(START, GOAL)
    _, F2 = planner.plan(START, GOAL, potential=True)  # F2 everywhere, not only as far as the start
    for other in (b, c, d):
        np.testing.assert_array_equal(other.pixels, a.pixels)
    assert a.metric == catageo.PathMetric.sphere and a.saturation == 0.2
    assert F2.shape == (600, 800) and F2.dtype == np.float32
    assert F2[int(GOAL[1]), int(GOAL[0])] < 0.05 * np.nanmax(F2)
    F1 = planner.clearance_map()
    assert np.nanmax(F1) > 0 and planner.floor_clearance_map().shape == (600, 800)
    assert planner.mesh.vertex_count > 1000 and planner.saturation == 0.2


def test_planning_errors_say_why(parabolic, free):
    reasons = catageo.PlanningErrorReason
    box = parabolic.project([1.2, 0.05, 0.7])  # the middle of a box standing on the floor
    with pytest.raises(catageo.PlanningError) as e:
        catageo.plan(free, parabolic, tuple(box), GOAL)
    assert e.value.reason == reasons.start_not_free
    with pytest.raises(catageo.PlanningError) as e:
        catageo.plan(free, parabolic, START, tuple(box))
    assert e.value.reason == reasons.goal_not_free and e.value.reason == catageo.PlanningError.Reason.goal_not_free
    with pytest.raises(catageo.PlanningError) as e:
        catageo.plan(np.zeros_like(free), parabolic, START, GOAL)
    assert e.value.reason == reasons.empty_free_space
    moat = free.copy()  # a ring around the start cuts it off (a cut through the middle would not:
    rows, cols = np.mgrid[:600, :800]  # the robot's footprint there is free)
    moat[np.abs(np.hypot(cols - START[0], rows - START[1]) - 25) < 4] = 0
    with pytest.raises(catageo.PlanningError) as e:
        catageo.plan(moat, parabolic, START, GOAL)
    assert e.value.reason == reasons.not_connected
    snapped = catageo.plan(free, parabolic, START, tuple(box), snap=True)
    assert np.hypot(*np.subtract(snapped.goal, box)) > 1
    with pytest.raises(catageo.DataError):
        catageo.plan(free[:100], parabolic, START, GOAL)
    with pytest.raises(catageo.InvalidArgument):
        catageo.plan(free, parabolic, START, GOAL, min_speed=0.0)
    with pytest.raises(catageo.InvalidArgument):
        catageo.plan(free, parabolic, START, GOAL, metric="manhattan")
    with pytest.raises(catageo.DataError):
        catageo.plan(free, catageo.Camera(parabolic.parameters.__class__(
            image_size=(800, 600), xi=1.0, fx=250.0, fy=250.0, cx=399.5, cy=299.5)), START, GOAL, metric="floor")


def test_planners_share_one_free_space_mesh(scene, parabolic, free, path):
    space = catageo.FreeSpaceMesh(free, parabolic)
    riemannian = catageo.PathPlanner(space)
    euclidean = catageo.PathPlanner(space, metric="euclidean")
    assert riemannian.metric == catageo.PathMetric.floor and space.resolve("riemannian") == catageo.PathMetric.floor
    assert euclidean.space.mesh.vertex_count == space.mesh.vertex_count and space.has_floor
    np.testing.assert_array_equal(riemannian.plan(START, GOAL).pixels, path.pixels)
    assert euclidean.plan(START, GOAL).metric == catageo.PathMetric.euclidean
    F1 = space.clearance("floor")
    assert F1.shape == (space.mesh.vertex_count,) and not F1.flags.writeable
    assert (F1[space.mesh.boundary_vertices()] == 0).all()
    # The exact clearance is the distance to the free space's boundary: never
    # beyond the scene's obstacles and walls, and the distance to the outline
    # of the ray-traced label within 1.5 px.
    c = space.clearance_at(path.pixels, "floor")
    truth = geometric_clearance(scene, path.floor)
    exact, pixel = label_clearance(parabolic, free, path.floor)
    assert (c <= truth + 0.03).all() and (np.abs(c - exact) <= 1.5 * pixel).all()
    solver = space.solver("euclidean")
    solver.add_source_point(START)
    assert solver.solve().accepted > 0


def test_the_exact_clearance_of_a_corridor_is_the_distance_to_its_sides():
    camera = catageo.Camera(image_size=(800, 600), xi=1.0, fx=250.0, fy=250.0, cx=399.5, cy=299.5,
                            blind_radius=40.0, rim_radius=290.0)
    mask = np.zeros((600, 800), np.uint8)
    mask[:, 480:580] = 255
    space = catageo.FreeSpaceMesh(mask, camera, catageo.CdtOptions(max_edge=4.0))
    x = np.linspace(490.0, 570.0, 9)
    c = space.clearance_at(np.column_stack([x, np.full(9, 300.0)]), "euclidean")
    # The free pixels' centres run from 480 to 579: the sides are within a pixel of them.
    np.testing.assert_allclose(c, np.minimum(x - 479.5, 579.5 - x), atol=1.0)


def distance_to_polyline(points, polyline):
    """Distance from each point to the nearest segment of a polyline."""
    a, b = polyline[:-1], polyline[1:]
    ab = b - a
    t = np.einsum("psk,sk->ps", points[:, None, :] - a[None], ab) / np.maximum(np.sum(ab * ab, axis=1), 1e-300)
    q = a[None] + np.clip(t, 0, 1)[..., None] * ab[None]
    return np.linalg.norm(points[:, None, :] - q, axis=2).min(axis=1)


def test_the_controllers_path_is_the_path_in_the_robot_frame(parabolic, hall_label, path):
    floor = catageo.FloorPlane.of(parabolic)
    robot = catageo.pixel_to_robot(parabolic, floor, path.pixels)  # the path's own points, x forward, y left
    np.testing.assert_allclose(robot, np.column_stack([-path.floor[:, 1], -path.floor[:, 0]]), atol=1e-12)
    m = path.path_m
    assert m.shape == (len(path.s_m), 2) and not m.flags.writeable
    np.testing.assert_allclose(m[0], robot[0], atol=1e-9)
    np.testing.assert_allclose(m[-1], robot[-1], atol=1e-9)
    assert distance_to_polyline(m, robot).max() < 1e-9  # resampled on the path itself
    # Every step_m (0.05 m) along it, to its floor length.
    s = path.s_m
    length = np.linalg.norm(np.diff(robot, axis=0), axis=1).sum()
    assert s[0] == 0 and s[-1] == pytest.approx(length, rel=1e-12)
    assert length == pytest.approx(path.length_m, rel=1e-6)
    np.testing.assert_allclose(np.diff(s)[:-1], 0.05, atol=1e-12)
    assert 0 < s[-1] - s[-2] <= 0.05 + 1e-12
    # The chords of the resampled path are its length, less what bends cut off.
    chords = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(m, axis=0), axis=1))])
    assert (chords <= s + 1e-9).all() and (s - chords).max() < 0.01
    # Round trip through the image: the pixels of path_m lie on the path's pixels.
    uv = catageo.robot_to_pixel(parabolic, floor, m)
    np.testing.assert_allclose(catageo.pixel_to_robot(parabolic, floor, uv), m, atol=1e-9)
    assert distance_to_polyline(uv, path.pixels).max() < 0.05
    # Poses: the points and the heading toward the next one (the last keeps the last heading).
    poses = path.poses
    np.testing.assert_array_equal(poses[:, :2], m)
    d = np.diff(m, axis=0)
    heading = np.arctan2(d[:, 1], d[:, 0])
    np.testing.assert_allclose(poses[:-1, 2], heading, atol=1e-12)
    assert poses[-1, 2] == pytest.approx(heading[-1], abs=1e-12)
    # The clearance along it is the distance to the ray-traced label's outline.
    exact, pixel = label_clearance(parabolic, hall_label, np.column_stack([-m[:, 1], -m[:, 0]]))
    assert (np.abs(path.clearance_along_m - exact) <= 1.5 * pixel).all()
    # The speed: W = clamp(F1 / saturation_m, min_speed, 1) times max_speed (1 m/s by default).
    assert path.saturation_m == 1.0 and path.saturation == 1.0
    v = path.velocity_mps
    np.testing.assert_allclose(v, np.clip(path.clearance_along_m / 1.0, 0.05, 1.0), atol=1e-12)
    assert ((v >= 0.05) & (v <= 1.0)).all()


def test_speed_saturation_and_step_are_in_metres(parabolic, free, path):
    slow = catageo.plan(free, parabolic, START, GOAL, max_speed=0.4, step_m=0.1, saturation_m=0.3)
    assert slow.saturation_m == 0.3 and slow.saturation == 0.3
    np.testing.assert_allclose(np.diff(slow.s_m)[:-1], 0.1, atol=1e-12)
    assert slow.s_m[-1] == pytest.approx(slow.length_m, rel=1e-6)
    v = slow.velocity_mps
    assert (v <= 0.4 + 1e-12).all() and (v >= 0.05 * 0.4 - 1e-12).all()
    np.testing.assert_allclose(v, 0.4 * np.clip(slow.clearance_along_m / 0.3, 0.05, 1.0), atol=1e-12)
    # A lower saturation reaches the top speed closer to obstacles: the path is at top speed longer.
    assert np.mean(slow.velocity_mps == 0.4) > np.mean(path.velocity_mps == 1.0)
    # saturation_m = 0 hands over to `saturation` (0: the largest F1).
    largest = catageo.plan(free, parabolic, START, GOAL, saturation_m=0.0)
    assert np.isnan(largest.saturation_m)
    assert largest.saturation == pytest.approx(catageo.FreeSpaceMesh(free, parabolic).clearance("floor").max())
    o = catageo.PlanningOptions(max_speed=2.0, step_m=0.2, saturation_m=0.5)
    assert (o.max_speed, o.step_m, o.saturation_m) == (2.0, 0.2, 0.5)
    assert (catageo.PlanningOptions().saturation_m, catageo.PlanningOptions().max_speed,
            catageo.PlanningOptions().step_m) == (1.0, 1.0, 0.05)
    for bad in (dict(max_speed=0.0), dict(step_m=-1.0), dict(saturation_m=-0.1)):
        with pytest.raises(catageo.InvalidArgument):
            catageo.plan(free, parabolic, START, GOAL, **bad)


def test_paths_in_other_metrics_have_no_saturation_in_metres(parabolic, free):
    e = catageo.plan(free, parabolic, START, GOAL, metric="euclidean")
    assert np.isnan(e.saturation_m) and e.saturation > 0
    assert e.path_m.shape[1] == 2 and len(e.path_m) > 0  # metres for a controller all the same
    camera = catageo.Camera(image_size=(800, 600), xi=1.0, fx=250.0, fy=250.0, cx=399.5, cy=299.5,
                            blind_radius=40.0, rim_radius=290.0)  # no floor_height: no metres
    mask = np.zeros((600, 800), np.uint8)
    mask[:, 480:580] = 255
    p = catageo.plan(mask, camera, (529.5, 250.0), (529.5, 350.0), metric="sphere")
    assert p.path_m.shape == (0, 2) and p.poses.shape == (0, 3) and p.s_m.shape == (0,)
    assert p.clearance_along_m.shape == (0,) and p.velocity_mps.shape == (0,)


def test_a_plan_beyond_the_floor_horizon_is_refused(parabolic, free):
    # The parabola sees the horizon at fx = 250 px from the principal point; the rim is at 285 px.
    assert parabolic.horizon_radius == pytest.approx(250.0)
    beyond = (399.5 + 270.0, 299.5)
    assert parabolic.in_mirror(beyond) and np.isnan(catageo.pixel_to_robot(parabolic, catageo.FloorPlane.of(parabolic),
                                                                            beyond)).all()
    everywhere = np.full_like(free, 255)
    with pytest.raises(catageo.PlanningError, match="beyond the floor horizon") as e:
        catageo.plan(everywhere, parabolic, beyond, GOAL)
    assert e.value.reason == catageo.PlanningErrorReason.beyond_horizon


def test_a_plan_may_start_at_the_robot(parabolic, free):
    robot = catageo.robot_pixel(parabolic)
    assert robot == parabolic.principal_point and not parabolic.in_mirror(robot)  # inside the blind spot
    p = catageo.plan(free, parabolic, robot, GOAL)
    np.testing.assert_allclose(p.pixels[0], robot, atol=1e-9)
    np.testing.assert_allclose(p.path_m[0], (0.0, 0.0), atol=1e-9)  # the robot frame's origin
    assert p.s_m[-1] == pytest.approx(p.length_m, rel=1e-6)


def test_clearance_next_to_the_robot_is_to_the_obstacles_with_extracted_free_space(parabolic, hall_image, hall_label):
    # Extracted free space starts a few pixels outside the blind spot (seed
    # ring, safety margin); that gap must not become an outline around the
    # robot: the clearance at the robot is the floor distance to the
    # obstacles and the floor they hide, as the ray-traced label has it.
    free = catageo.free_space(hall_image, parabolic).mask
    robot = catageo.robot_pixel(parabolic)
    space = catageo.FreeSpaceMesh(free, parabolic)
    exact, _ = label_clearance(parabolic, hall_label, floor_of(parabolic, [robot]))
    assert space.clearance_at([robot], "floor")[0] == pytest.approx(exact[0], abs=0.05)
    path = catageo.PathPlanner(space).plan(robot, GOAL)
    assert path.clearance_m[0] == pytest.approx(exact[0], abs=0.05)
