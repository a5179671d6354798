"""Occupancy grid: beam tracing, entropy (binary and Eq. 8.13), completeness, ground truth, bad input."""

import numpy as np
import pytest

from priorlib.envs.maps import FREE, OCCUPIED, OUTSIDE, load_map
from priorlib.slam.grid import (LN2, UNKNOWN, OccupancyGrid, cell_accuracy, completeness, entropy_eq_8_13,
                                ground_truth, map_entropy)


def small_grid(**kw) -> OccupancyGrid:
    return OccupancyGrid((0.0, 0.0), 0.1, (20, 30), **kw)   # 3 m x 2 m, 10 cm cells


def test_one_scan_updates_exactly_the_expected_cells():
    g = small_grid()
    # robot at the centre of cell (iy=5, ix=5); beams east (hit at 0.5 m), north (hit at 0.3 m), west (no return)
    g.integrate(np.array([0.55, 0.55, 0.0]), np.array([0.5, 0.3, 3.0]), np.array([0.0, np.pi / 2, np.pi]), max_range=3.0)
    visited = {tuple(c) for c in np.argwhere(g.visits[0] > 0)}
    hit = {tuple(c) for c in np.argwhere(g.hits[0] > 0)}
    east = {(5, x) for x in range(5, 11)}          # 0.55 -> 1.05: cells 5..10, the last one hit
    north = {(y, 5) for y in range(5, 9)}          # 0.55 -> 0.85: cells 5..8, the last one hit
    west = {(5, x) for x in range(0, 6)}           # no return: free up to the grid's edge, no hit
    assert visited == east | north | west
    assert hit == {(5, 10), (8, 5)}
    assert g.visits[0, 5, 5] == 3                  # the robot's own cell lies on all three beams
    cls = g.classes()
    assert cls[5, 10] == OCCUPIED and cls[8, 5] == OCCUPIED and cls[5, 7] == FREE and cls[0, 0] == UNKNOWN
    assert g.accx[0, 5, 10] == pytest.approx(1.05) and g.accy[0, 8, 5] == pytest.approx(0.85)


def test_usable_range_clips_free_space_without_a_hit():
    g = small_grid()
    g.integrate(np.array([0.55, 0.55, 0.0]), np.array([2.0]), np.array([0.0]), max_range=3.0, usable_range=1.0)
    assert g.hits.sum() == 0
    assert set(np.flatnonzero(g.visits[0, 5])) == set(range(5, 16))   # 0.55 -> 1.55 m


def test_entropy_all_unknown_and_fully_known():
    g = small_grid()
    assert map_entropy(g) == pytest.approx(g.cells * LN2)
    assert entropy_eq_8_13(g) == pytest.approx(-0.5 * LN2 * g.cells)
    assert g.stats[0, 0] == pytest.approx(g.cells * LN2)
    g.visits[:] = 1
    g.hits[:] = (np.arange(g.cells).reshape(g.shape) % 3 == 0)   # every cell known, p in {0, 1}
    assert map_entropy(g) == 0.0
    assert entropy_eq_8_13(g) == 0.0


def test_entropy_of_a_mixed_cell_and_the_two_definitions_differ():
    g = small_grid(occupancy_threshold=0.6)
    g.visits[:] = 1                                  # all known free ...
    g.visits[0, 3, 4], g.hits[0, 3, 4] = 4, 3        # ... but one cell at p = 0.75 (occupied)
    g.visits[0, 6, 7], g.hits[0, 6, 7] = 4, 1        # ... and one at p = 0.25 (free)
    h = lambda p: -(p * np.log(p) + (1 - p) * np.log(1 - p))
    assert map_entropy(g) == pytest.approx(2 * h(0.75))
    # Eq. 8.13: (1-p) ln(1-p) for the occupied cell, p ln p for the free one
    assert entropy_eq_8_13(g) == pytest.approx(0.25 * np.log(0.25) + 0.25 * np.log(0.25))


def test_running_statistics_match_a_full_recount(rng):
    spec = load_map("ch8_env1")
    g = OccupancyGrid.for_map(spec, 0.05, occupancy_threshold=0.65)
    truth = ground_truth(spec, g)
    g.set_truth(truth)
    angles = np.linspace(0, 2 * np.pi, 90, endpoint=False)
    for _ in range(15):
        pose = np.array([*spec.sample_free(rng, 1, 0.3)[0], rng.uniform(-np.pi, np.pi)])
        ranges = np.minimum(rng.uniform(0.2, 3.5, 90), 3.0)
        g.integrate(pose, ranges, angles, max_range=3.0)
    assert g.stats[0, 0] == pytest.approx(map_entropy(g), rel=1e-9)
    assert g.stats[0, 1] == pytest.approx(entropy_eq_8_13(g), rel=1e-9)
    assert g.stats[0, 2] / (truth == FREE).sum() == pytest.approx(completeness(g, truth))


def test_ground_truth_sits_in_the_grid_frame():
    spec = load_map("square")
    g = OccupancyGrid.for_map(spec, 0.05, margin=0.5)
    truth = ground_truth(spec, g)
    raw = spec.occupancy_grid(0.05)
    assert (truth == FREE).sum() == (raw == FREE).sum()
    assert (truth[:10] == OUTSIDE).all() and (truth[:, :10] == OUTSIDE).all()   # the 0.5 m margin
    assert truth[10 + 40, 10 + 40] == raw[40, 40]


def test_full_scan_of_the_square_room_is_complete_and_accurate():
    from priorlib.envs.sensors import LidarConfig, lidar_scan

    spec = load_map("square")
    g = OccupancyGrid.for_map(spec, 0.05)
    truth = ground_truth(spec, g)
    lidar = LidarConfig(720, 360.0, 0.1, 8.0)
    for pose in ([2.0, 2.0, 0.0], [1.0, 1.0, 0.5], [3.0, 3.0, 2.0], [1.0, 3.0, -1.0], [3.0, 1.0, 1.0]):
        scan = lidar_scan(spec.geometry, np.array(pose), lidar)[0]
        g.integrate(np.array(pose), scan, lidar.angles, lidar.max_range)
    assert completeness(g, truth) > 0.97
    acc = cell_accuracy(g, truth)
    # raster walls occupy the cell on their upper side, so a strict free-cell score loses the first row inside
    assert acc["accuracy"] > 0.99 and acc["occupied_precision"] > 0.97 and acc["free_accuracy"] > 0.93


@pytest.mark.parametrize("ranges, message", [
    (np.array([]), "empty"),
    (np.array([1.0, np.nan]), "range 1 is nan"),
    (np.array([1.0, -0.5]), ">= 0"),
])
def test_bad_scans_are_refused(ranges, message):
    g = small_grid()
    with pytest.raises(ValueError, match=message):
        g.integrate(np.array([0.5, 0.5, 0.0]), ranges, np.zeros(len(ranges)), max_range=3.0)


def test_bad_grids_are_refused():
    with pytest.raises(ValueError, match="resolution must be > 0"):
        OccupancyGrid((0.0, 0.0), 0.0, (10, 10))
    with pytest.raises(ValueError, match="resolution must be > 0"):
        OccupancyGrid.for_map(load_map("square"), -0.05)
    with pytest.raises(ValueError, match="smaller than the sensor range 10 m"):
        OccupancyGrid.for_map(load_map("square"), 0.05, margin=0.0, sensor_range=10.0)
    with pytest.raises(ValueError, match="occupancy_threshold"):
        small_grid(occupancy_threshold=1.5)
    with pytest.raises(ValueError, match="pose must be finite"):
        small_grid().integrate(np.array([np.nan, 0.0, 0.0]), np.array([1.0]), np.array([0.0]), max_range=3.0)
