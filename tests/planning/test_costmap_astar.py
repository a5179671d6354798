"""Costmap inflation and A*: costs against distance, shortest paths, walls, unknown space, unreachable goals."""

import numpy as np
import pytest

from priorlib.envs.maps import FREE, OCCUPIED
from priorlib.planning.astar import plan_cells, plan_path
from priorlib.planning.costmap import INSCRIBED, LETHAL, NO_INFORMATION, Costmap, CostmapConfig
from priorlib.slam.grid import UNKNOWN

RES = 0.1


def costmap(classes, inscribed=0.25, inflation=0.6):
    return Costmap.from_classes(classes, (0.0, 0.0), RES, CostmapConfig(inscribed, inflation, 10.0))


def test_inflation_follows_costmap_2d():
    cls = np.zeros((21, 21), dtype=np.int8)
    cls[10, 10] = OCCUPIED
    cm = costmap(cls)
    assert cm.cost[10, 10] == LETHAL
    assert cm.cost[10, 12] == INSCRIBED                                    # 0.2 m <= 0.25 m
    assert cm.cost[10, 13] == int(252 * np.exp(-10 * (0.3 - 0.25)))       # 0.3 m: exponential decay
    assert cm.cost[10, 17] == 0                                            # 0.7 m > inflation radius
    assert cm.clearance[10, 15] == pytest.approx(0.5 - RES * np.sqrt(0.5))
    cls[0, 0] = UNKNOWN
    assert costmap(cls).cost[0, 0] == NO_INFORMATION


def test_astar_open_grid_is_octile_shortest():
    cm = costmap(np.zeros((30, 30), dtype=np.int8))
    cells, cost = plan_cells(cm, (2, 2), (12, 22), cost_factor=0.0)
    assert cost == pytest.approx(10 * np.sqrt(2) + 10)
    assert tuple(cells[0]) == (2, 2) and tuple(cells[-1]) == (12, 22)
    assert np.abs(np.diff(cells, axis=0)).max() == 1                      # 8-connected steps


def test_astar_goes_around_a_wall_and_keeps_clear_of_it():
    cls = np.zeros((40, 40), dtype=np.int8)
    cls[5:40, 20] = OCCUPIED                                               # a wall open at the bottom
    cm = costmap(cls)
    path = plan_path(cm, np.array([1.0, 3.0]), np.array([3.0, 3.0]))
    assert len(path) > 0
    assert (cm.cost_at(path[1:-1]) < INSCRIBED).all()
    assert path[:, 1].min() < 0.5                                          # through the gap below the wall
    cls[0:5, 20] = OCCUPIED                                                # close the gap
    assert len(plan_path(costmap(cls), np.array([1.0, 3.0]), np.array([3.0, 3.0]))) == 0


def test_unknown_space_is_passable_only_when_allowed():
    cls = np.zeros((20, 30), dtype=np.int8)
    cls[:, 14:16] = UNKNOWN
    cm = costmap(cls)
    assert len(plan_path(cm, np.array([0.5, 1.0]), np.array([2.5, 1.0]), allow_unknown=True)) > 0
    assert len(plan_path(cm, np.array([0.5, 1.0]), np.array([2.5, 1.0]), allow_unknown=False)) == 0


def test_goal_tolerance_moves_a_goal_out_of_the_inscribed_zone():
    cls = np.zeros((20, 20), dtype=np.int8)
    cls[:, 19] = OCCUPIED
    cm = costmap(cls)
    goal = np.array([1.75, 1.0])                                           # 0.15 m from the wall
    assert len(plan_path(cm, np.array([0.5, 1.0]), goal)) == 0
    path = plan_path(cm, np.array([0.5, 1.0]), goal, goal_tolerance=0.3)
    assert len(path) and np.hypot(*(path[-1] - goal)) <= 0.3 and cm.cost_at(path[-1:])[0] < INSCRIBED


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="inflation_radius"):
        CostmapConfig(0.3, 0.2)
    with pytest.raises(ValueError, match="unknown values"):
        costmap(np.full((5, 5), 7, dtype=np.int8))
    with pytest.raises(ValueError, match="goal cell"):
        plan_cells(costmap(np.zeros((5, 5), dtype=np.int8)), (0, 0), (9, 9))
    assert FREE == 0
