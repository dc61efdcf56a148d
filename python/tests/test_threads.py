# SPDX-License-Identifier: GPL-3.0-or-later
"""The GIL is released in meshing, solving, free space, planning, views and
occupancy grids.

The proof is deterministic. With forced GIL switches turned off (a switch
interval of 100 s), a thread that holds the GIL keeps it until it gives it
up itself. A second Python thread counts, giving the GIL up at every count
(time.sleep). The count read before and after one call to the library can
then only differ if the call released the GIL: held, no other Python code
could run in between. The control, a long builtin call that holds the GIL,
shows that the harness sees exactly that. Then the speed-up of two threads
against one solve is measured, in the same process."""

import contextlib
import statistics
import sys
import threading
import time

import numpy as np
import pytest

import catageo
from conftest import SCENES


@contextlib.contextmanager
def no_forced_switches():
    old = sys.getswitchinterval()
    sys.setswitchinterval(100.0)
    try:
        yield
    finally:
        sys.setswitchinterval(old)


def counts_during(call, attempts=5):
    """Runs call() while another thread counts; returns call()'s result and
    how far the count moved during the call. A call that releases the GIL
    usually lets the counter run at once; on a busy machine its thread may
    not be scheduled in time, so the call is tried up to `attempts` times
    (a call that holds the GIL can never move the count)."""
    count, stop = [0], threading.Event()

    def counter():
        while not stop.is_set():
            count[0] += 1
            time.sleep(0.0002)  # gives up the GIL

    with no_forced_switches():
        thread = threading.Thread(target=counter)
        thread.start()
        while count[0] == 0:
            time.sleep(0.001)
        for _ in range(attempts):
            before = count[0]
            result = call()
            moved = count[0] - before
            if moved:
                break
        stop.set()
        thread.join()
    return result, moved


def assert_releases_the_gil(call):
    result, moved = counts_during(call)
    assert moved > 0, "another Python thread could not run during the call: the GIL was held"
    return result


@pytest.fixture(scope="module")
def camera():
    return catageo.read_calibration(SCENES / "obstacles_indoor_parabolic.yaml")


@pytest.fixture(scope="module")
def label(camera):
    return catageo.read_mask(SCENES / "obstacles_indoor_parabolic_label.png") & camera.domain_mask()


@pytest.fixture(scope="module")
def grid(camera):
    return catageo.grid_mesh(camera.image_size, camera.domain_mask())


def test_the_harness_sees_a_call_that_holds_the_gil():
    # A builtin looping in C: no bytecode runs, so the GIL is never given up.
    _, moved = counts_during(lambda: sum(range(10_000_000)), attempts=3)
    assert moved == 0
    # And one that gives it up (as the library's calls do) moves the count.
    _, moved = counts_during(lambda: time.sleep(0.05))
    assert moved > 0


def test_meshing_releases_the_gil(label):
    mesh = assert_releases_the_gil(lambda: catageo.mesh_from_mask(label, max_edge=2.0))
    assert mesh.vertex_count > 10000


def test_solver_setup_and_solve_release_the_gil(camera, grid):
    metric = catageo.MetricField.sphere(camera)
    fm = assert_releases_the_gil(lambda: catageo.FastMarching(grid, metric))
    fm.add_source_point((500.0, 300.0))
    summary = assert_releases_the_gil(fm.solve)
    assert summary.accepted == grid.vertex_count


def test_lattice_solves_release_the_gil(camera):
    metric = assert_releases_the_gil(
        lambda: catageo.GridMetric(catageo.MetricField.sphere(camera), camera.image_size, camera.domain_mask()))
    fm = catageo.GridFastMarching(metric)
    fm.add_source_point((500.0, 300.0))
    summary = assert_releases_the_gil(fm.solve)
    assert summary.accepted == metric.defined_pixels


def test_distance_releases_the_gil(camera):
    D = assert_releases_the_gil(lambda: catageo.distance(camera, sources=[(500.0, 300.0)]))
    assert np.isfinite(D).sum() > 200000


def test_free_space_releases_the_gil(camera):
    image = catageo.read_image(SCENES / "obstacles_indoor_parabolic.png")
    fs = assert_releases_the_gil(lambda: catageo.free_space(image, camera))
    assert fs.mask.any()
    extractor = assert_releases_the_gil(lambda: catageo.FreeSpaceExtractor(camera))
    np.testing.assert_array_equal(assert_releases_the_gil(lambda: extractor.extract(image)).mask, fs.mask)


def test_planning_releases_the_gil(camera, label):
    start, goal = (558.8, 190.9), (213.0, 276.2)
    fine = catageo.CdtOptions(max_edge=2.0, lattice_seeds=True)  # long enough calls
    path = assert_releases_the_gil(lambda: catageo.plan(label, camera, start, goal, mesh=fine))
    planner = assert_releases_the_gil(lambda: catageo.PathPlanner(label, camera, metric="floor", mesh=fine))
    again = assert_releases_the_gil(lambda: planner.plan(start, goal, potential=True))[0]
    assert np.hypot(*(again.pixels[-1] - path.pixels[-1])) < 1.0
    space = assert_releases_the_gil(lambda: catageo.FreeSpaceMesh(label, camera, fine))
    assert space.mesh.vertex_count > 10000


def test_the_navigator_releases_the_gil(camera):
    image = catageo.read_image(SCENES / "obstacles_indoor_parabolic.png")
    nav = assert_releases_the_gil(lambda: catageo.Navigator(camera))
    frame = assert_releases_the_gil(lambda: nav.process(image, (558.8, 190.9), (213.0, 276.2)))
    assert len(frame.riemannian) > 0
    assert assert_releases_the_gil(lambda: nav.free_space(image)).mask.any()


def test_views_and_occupancy_release_the_gil(camera, label):
    view = catageo.ViewOptions(projection=catageo.ViewProjection.lonlat, size=(2000, 600), fov=360)
    mx, _ = assert_releases_the_gil(lambda: catageo.view_maps(camera, view))
    assert (mx >= 0).mean() > 0.9
    floor = catageo.FloorPlane.of(camera)
    grid = assert_releases_the_gil(lambda: catageo.occupancy_grid(label, camera, floor, resolution=0.01,
                                                                  size=(800, 800)))
    assert grid.count(catageo.OccupancyGrid.OCCUPIED) > 100


def test_two_threads_take_clearly_less_than_twice_one_solve(camera, grid):
    metric = catageo.MetricField.sphere(camera)
    solvers = [catageo.FastMarching(grid, metric) for _ in range(2)]
    for fm, source in zip(solvers, [(500.0, 300.0), (300.0, 250.0)]):
        fm.add_source_point(source)
    serial = []
    for fm in solvers:
        fm.solve()
        serial.append(fm.distances())

    def cpu_wait():
        """Seconds this thread has waited for a CPU (Linux schedstat)."""
        with open("/proc/thread-self/schedstat") as f:
            return int(f.read().split()[1]) * 1e-9

    def one():
        w, t = cpu_wait(), time.perf_counter()
        solvers[0].solve()
        return time.perf_counter() - t, cpu_wait() - w

    def two():
        waits = []

        def solve(fm):
            w = cpu_wait()
            fm.solve()
            waits.append(cpu_wait() - w)

        threads = [threading.Thread(target=solve, args=(fm,)) for fm in solvers]
        t = time.perf_counter()
        for th in threads:
            th.start()
        for th in threads:
            th.join()
        return time.perf_counter() - t, statistics.mean(waits)

    # Serialised by the GIL two solves take twice one (or more), whatever the
    # machine; on two free cores about as long as one. Other sessions' work
    # takes the cores away at times (the kernel shares the CPUs between
    # sessions, not threads), and then any two threads take nearly twice one:
    # rounds of five interleaved runs go on until one shows the speed-up, for
    # up to 45 s (with the GIL held none could). Each round also says how the
    # runs compare without the time their threads waited for a CPU (the
    # kernel's schedstat), to tell a busy machine from a held GIL; that figure
    # is not asserted: a thread waiting for the GIL wakes every 5 ms, and on a
    # busy machine those wake-ups count as waits too.
    rounds, deadline = [], time.monotonic() + 45
    while not rounds or (rounds[-1][0] >= 1.7 and time.monotonic() < deadline):
        ones, twos = [], []
        for _ in range(5):  # interleaved, so that a busy spell hits both
            ones.append(one())
            twos.append(two())
        wall = statistics.median(t for t, _ in twos) / statistics.median(t for t, _ in ones)
        given = statistics.median(t - w for t, w in twos) / statistics.median(t - w for t, w in ones)
        rounds.append((wall, given))
        print(f"one solve {statistics.median(t for t, _ in ones):.3f} s, two threads "
              f"{statistics.median(t for t, _ in twos):.3f} s: ratio {wall:.2f} "
              f"({given:.2f} without the waits for a CPU)")
    best = min(rounds)
    assert best[0] < 1.7, (f"two threads took {best[0]:.2f} times one solve at best, {best[1]:.2f} without "
                           "the time they waited for a CPU: the machine's cores were busy")
    for fm, D in zip(solvers, serial):
        np.testing.assert_array_equal(fm.distances(), D)


def test_one_solver_shared_by_threads_is_serialised(camera):
    mesh = catageo.grid_mesh((200, 150))
    fm = catageo.FastMarching(mesh, catageo.MetricField.euclidean())
    fm.add_source_point((100.0, 75.0))
    fm.solve()
    expected = fm.distances()
    errors = []

    def work():
        try:
            for _ in range(5):
                fm.solve()
                np.testing.assert_array_equal(fm.distances(), expected)
        except Exception as e:  # reported below
            errors.append(e)

    threads = [threading.Thread(target=work) for _ in range(4)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert errors == []
