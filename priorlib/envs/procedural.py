"""Seeded procedural rooms and apartments, for generalisation tests on maps no agent has seen.

Load them by name through :func:`priorlib.envs.maps.load_map` (``procedural-room-<seed>``,
``procedural-apartment-<seed>``); this module only builds the :class:`~priorlib.envs.mapspec.MapSpec`.
"""

from __future__ import annotations

import numpy as np

from priorlib.envs.mapspec import MapSpec

WALL_COLOURS = ("#c8c8c8", "#d9b38c", "#8cb3d9", "#b3d98c", "#d98c8c", "#d9d98c", "#b38cd9", "#8cd9c6")
OBSTACLE_COLOURS = ("#6b4f3a", "#4a6b3a", "#3a4a6b", "#6b3a5e")
DOOR = 0.9


def generate(kind: str, seed: int) -> MapSpec:
    """A procedural map: ``kind`` 'room' (one room with obstacles) or 'apartment' (rooms joined by doors)."""
    rng = np.random.default_rng(seed)
    if kind == "room":
        return _room(rng, seed)
    if kind == "apartment":
        return _apartment(rng, seed)
    raise ValueError(f"unknown procedural map kind {kind!r}; available: room, apartment")


def _colour(rng: np.random.Generator, palette: tuple[str, ...]) -> str:
    return palette[int(rng.integers(len(palette)))]


def _room(rng: np.random.Generator, seed: int) -> MapSpec:
    w, h = (float(np.round(v, 2)) for v in rng.uniform(3.5, 6.5, size=2))
    corners = [(0.0, 0.0), (w, 0.0), (w, h), (0.0, h)]
    walls = [{"points": [corners[i], corners[(i + 1) % 4]], "colour": _colour(rng, WALL_COLOURS)} for i in range(4)]
    boxes, cylinders, placed = [], [], []
    for _ in range(int(rng.integers(1, 5))):
        for _try in range(50):
            cx, cy = rng.uniform([0.9, 0.9], [w - 0.9, h - 0.9])
            if all(np.hypot(cx - px, cy - py) > 1.3 for px, py in placed):
                break
        else:
            continue
        placed.append((cx, cy))
        if rng.random() < 0.5:
            bw, bd = rng.uniform(0.3, 0.8, size=2)
            boxes.append([round(cx, 3), round(cy, 3), round(bw, 3), round(bd, 3), round(float(rng.uniform(0, 90)), 1),
                          _colour(rng, OBSTACLE_COLOURS)])
        else:
            cylinders.append([round(cx, 3), round(cy, 3), round(float(rng.uniform(0.15, 0.35)), 3),
                              _colour(rng, OBSTACLE_COLOURS)])
    return MapSpec.from_dict({"name": f"procedural-room-{seed}", "size": [w, h], "walls": walls, "boxes": boxes,
                              "cylinders": cylinders, "title": f"procedural room (seed {seed})",
                              "source": "priorlib.envs.procedural", "reconstruction": False})


def _apartment(rng: np.random.Generator, seed: int) -> MapSpec:
    """Binary space partition of a rectangle into 4-7 rooms; every partition wall has one door."""
    area = rng.uniform(55.0, 85.0)
    aspect = rng.uniform(1.2, 1.8)
    w = float(np.round(np.sqrt(area * aspect), 2))
    h = float(np.round(area / w, 2))
    n_rooms = int(rng.integers(4, 8))
    rooms = [(0.0, 0.0, w, h)]
    walls = []
    doors: list[tuple[bool, float, float]] = []   # (on a vertical wall, wall coordinate, door start)
    while len(rooms) < n_rooms:
        rooms.sort(key=lambda r: (r[2] - r[0]) * (r[3] - r[1]))
        x0, y0, x1, y1 = rooms.pop()
        vertical = (x1 - x0) >= (y1 - y0)
        lo, hi = (x0, x1) if vertical else (y0, y1)
        if hi - lo < 2 * 2.0:
            rooms.append((x0, y0, x1, y1))
            break
        for _try in range(50):   # never start a wall inside an existing door
            cut = float(np.round(rng.uniform(lo + 2.0, hi - 2.0), 2))
            if not any(v != vertical and start - 0.2 <= cut <= start + DOOR + 0.2 for v, _, start in doors):
                break
        else:
            rooms.append((x0, y0, x1, y1))
            break
        a0, a1 = (y0, y1) if vertical else (x0, x1)
        door = float(np.round(rng.uniform(a0 + 0.3, a1 - 0.3 - DOOR), 2))
        doors.append((vertical, cut, door))
        colour = _colour(rng, WALL_COLOURS)
        for s, e in ((a0, door), (door + DOOR, a1)):
            if e - s > 1e-6:
                pts = [[cut, s], [cut, e]] if vertical else [[s, cut], [e, cut]]
                walls.append({"points": pts, "colour": colour})
        rooms += [(x0, y0, cut, y1), (cut, y0, x1, y1)] if vertical else [(x0, y0, x1, cut), (x0, cut, x1, y1)]
    corners = [(0.0, 0.0), (w, 0.0), (w, h), (0.0, h)]
    walls += [{"points": [corners[i], corners[(i + 1) % 4]], "colour": _colour(rng, WALL_COLOURS)} for i in range(4)]
    return MapSpec.from_dict({"name": f"procedural-apartment-{seed}", "size": [w, h], "walls": walls,
                              "title": f"procedural apartment (seed {seed}, {len(rooms)} rooms, {w * h:.1f} m²)",
                              "source": "priorlib.envs.procedural", "reconstruction": False})
