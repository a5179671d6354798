"""A* on a costmap (8-connected, octile heuristic), cells within the inscribed radius impassable.

A move's cost is its length in cells times ``1 + cost_factor · cost / 252`` (navfn-like: paths keep
away from obstacles when that is cheap); unknown cells are passable at ``unknown_cost`` when
``allow_unknown`` (move_base's global planner default) and impassable otherwise.
"""

from __future__ import annotations

import heapq

import numba
import numpy as np

from priorlib.planning.costmap import INSCRIBED, NO_INFORMATION, Costmap

_SQ2 = float(np.sqrt(2.0))


@numba.njit(cache=True)
def _astar(cost, sy, sx, gy, gx, cost_factor, allow_unknown, unknown_cost, escape):
    ny, nx = cost.shape
    g = np.full(ny * nx, np.inf)
    parent = np.full(ny * nx, -1, dtype=np.int64)
    closed = np.zeros(ny * nx, dtype=np.bool_)
    start = sy * nx + sx
    goal = gy * nx + gx
    g[start] = 0.0
    heap = [(0.0, start)]
    dys = np.array([-1, -1, -1, 0, 0, 1, 1, 1])
    dxs = np.array([-1, 0, 1, -1, 1, -1, 0, 1])
    while len(heap) > 0:
        _, cur = heapq.heappop(heap)
        if closed[cur]:
            continue
        closed[cur] = True
        if cur == goal:
            break
        cy = cur // nx
        cx = cur % nx
        for m in range(8):
            y = cy + dys[m]
            x = cx + dxs[m]
            if y < 0 or x < 0 or y >= ny or x >= nx:
                continue
            nb = y * nx + x
            if closed[nb]:
                continue
            c = cost[y, x]
            if c == NO_INFORMATION:
                if not allow_unknown:
                    continue
                cc = unknown_cost
            elif c == INSCRIBED and max(abs(y - sy), abs(x - sx)) <= escape:
                cc = 1.0       # leaving the inscribed zone the robot starts in
            elif c >= INSCRIBED:
                continue
            else:
                cc = c / 252.0
            step = _SQ2 if dys[m] != 0 and dxs[m] != 0 else 1.0
            ng = g[cur] + step * (1.0 + cost_factor * cc)
            if ng < g[nb]:
                g[nb] = ng
                parent[nb] = cur
                ddx = abs(gx - x)
                ddy = abs(gy - y)
                h = max(ddx, ddy) + (_SQ2 - 1.0) * min(ddx, ddy)
                heapq.heappush(heap, (ng + h, nb))
    if not closed[goal]:
        return np.zeros((0, 2), dtype=np.int64), np.inf
    n = 0
    cur = goal
    while cur != -1:
        n += 1
        cur = parent[cur]
    out = np.empty((n, 2), dtype=np.int64)
    cur = goal
    for i in range(n - 1, -1, -1):
        out[i, 0] = cur // nx
        out[i, 1] = cur % nx
        cur = parent[cur]
    return out, g[goal]


def plan_cells(costmap: Costmap, start_cell: tuple[int, int], goal_cell: tuple[int, int], cost_factor: float = 3.0,
               allow_unknown: bool = True, unknown_cost: float = 0.0, escape_cells: int = 3) -> tuple[np.ndarray, float]:
    """(path of (iy, ix) cells from start to goal, its cost); an empty path and inf when the goal is unreachable.

    Inscribed (not lethal) cells within ``escape_cells`` of the start are passable, so a robot that starts
    close to a wall can leave it."""
    ny, nx = costmap.shape
    for name, (y, x) in (("start", start_cell), ("goal", goal_cell)):
        if not (0 <= y < ny and 0 <= x < nx):
            raise ValueError(f"A* {name} cell {(y, x)} is off the {ny}x{nx} costmap")
    return _astar(costmap.cost, int(start_cell[0]), int(start_cell[1]), int(goal_cell[0]), int(goal_cell[1]),
                  float(cost_factor), bool(allow_unknown), float(unknown_cost), int(escape_cells))


def nearest_free_cell(costmap: Costmap, xy: np.ndarray, tolerance: float, allow_unknown: bool = True) -> np.ndarray | None:
    """The traversable (iy, ix) cell nearest to ``xy`` within ``tolerance`` m (navfn's default_tolerance), or None."""
    c = costmap.cell_of(xy)[0]
    r = int(np.ceil(tolerance / costmap.resolution))
    y0, x0 = max(0, c[0] - r), max(0, c[1] - r)
    win = costmap.cost[y0:c[0] + r + 1, x0:c[1] + r + 1]
    ok = (win < INSCRIBED) | ((win == NO_INFORMATION) & allow_unknown)
    cells = np.argwhere(ok) + [y0, x0]
    if len(cells) == 0:
        return None
    d = np.hypot(*(costmap.centre_of(cells) - np.asarray(xy, dtype=float)).T)
    i = int(np.argmin(d))
    return cells[i] if d[i] <= tolerance else None


def plan_path(costmap: Costmap, start_xy: np.ndarray, goal_xy: np.ndarray, goal_tolerance: float = 0.0,
              **kwargs) -> np.ndarray:
    """World (x, y) waypoints of the A* path between two points (cell centres; the goal last); empty if none.

    A goal inside the inscribed radius is replaced by the nearest traversable cell within ``goal_tolerance``."""
    s = costmap.cell_of(start_xy)[0]
    g = costmap.cell_of(goal_xy)[0]
    exact = True
    cost = costmap.cost[g[0], g[1]]
    if cost >= INSCRIBED and not (cost == NO_INFORMATION and kwargs.get("allow_unknown", True)):
        alt = nearest_free_cell(costmap, goal_xy, goal_tolerance, kwargs.get("allow_unknown", True)) \
            if goal_tolerance > 0 else None
        if alt is None:
            return np.zeros((0, 2))
        g, exact = alt, False
    cells, _ = plan_cells(costmap, (s[0], s[1]), (g[0], g[1]), **kwargs)
    if len(cells) == 0:
        return np.zeros((0, 2))
    pts = costmap.centre_of(cells)
    if exact:
        pts[-1] = np.asarray(goal_xy, dtype=float)
    return pts
