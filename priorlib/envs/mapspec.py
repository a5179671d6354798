"""An indoor map as data: coloured wall segments, box and cylinder obstacles, the floor polygon, rasters, sampling.

:meth:`MapSpec.from_dict` reads the layout of a map file (``data/maps/<name>.json``)::

    {"name", "title", "source", "reconstruction": bool, "notes",
     "size": [width, height]                      # metres, the map spans [0, width] x [0, height]
     "interior": [[x, y], ...]                    # optional polygon of the reachable floor (default: the rectangle)
     "walls": [{"points": [[x, y], ...], "colour": "#rrggbb", "closed": false}, ...]
     "boxes": [[cx, cy, width, depth, angle_deg, "#rrggbb"], ...]     # solid obstacles
     "cylinders": [[cx, cy, radius, "#rrggbb"], ...]                   # solid obstacles
     "starts": [[x, y, theta], ...], "targets": [[x, y], ...]         # optional fixed sets (thesis figures)
     "wall_height": 0.5, "obstacle_height": 0.5}

Finding a map by name (shipped files, procedural names) is :mod:`priorlib.envs.maps`, one level up.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import numpy as np
from matplotlib.path import Path as MplPath

from priorlib.envs import raycast

FREE, OCCUPIED, OUTSIDE = 0, 1, -1


def hex_rgb(colour: str) -> tuple[int, int, int]:
    """'#rrggbb' as an (r, g, b) tuple of ints; ValueError names a malformed colour."""
    c = colour.lstrip("#")
    if len(c) != 6:
        raise ValueError(f"colour {colour!r} is not of the form '#rrggbb'")
    try:
        return tuple(int(c[i:i + 2], 16) for i in (0, 2, 4))  # type: ignore[return-value]
    except ValueError as err:
        raise ValueError(f"colour {colour!r} is not of the form '#rrggbb'") from err


@dataclass(frozen=True)
class Geometry:
    """A map compiled for the kernels: segments (walls and box sides) and circles, each with height and colour."""

    segs: np.ndarray        # (M, 4) x1, y1, x2, y2
    seg_rgb: np.ndarray     # (M, 3) float
    seg_h: np.ndarray       # (M,)
    circles: np.ndarray     # (K, 3) cx, cy, r
    circ_rgb: np.ndarray    # (K, 3) float
    circ_h: np.ndarray      # (K,)
    boxes: tuple[np.ndarray, ...]  # corner arrays (4, 2) of the solid boxes, for inside tests

    def clearance(self, points: np.ndarray) -> np.ndarray:
        """Distance from each (x, y) point to the nearest obstacle surface; 0 inside a solid obstacle."""
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        out = np.empty(len(pts))
        raycast.clearance(np.ascontiguousarray(pts[:, 0]), np.ascontiguousarray(pts[:, 1]),
                          self.segs, self.circles, out)
        for corners in self.boxes:
            out[MplPath(corners).contains_points(pts)] = 0.0
        return out


@dataclass(frozen=True)
class MapSpec:
    """One indoor map: walls, obstacles, the reachable floor polygon and optional start/target sets."""

    name: str
    size: tuple[float, float]
    walls: tuple[tuple[tuple[float, float, float, float], str], ...]   # ((x1, y1, x2, y2), colour)
    boxes: tuple[tuple[float, float, float, float, float, str], ...] = ()
    cylinders: tuple[tuple[float, float, float, str], ...] = ()
    interior: tuple[tuple[float, float], ...] = ()
    starts: tuple[tuple[float, float, float], ...] = ()
    targets: tuple[tuple[float, float], ...] = ()
    title: str = ""
    source: str = ""
    reconstruction: bool = True
    notes: str = ""
    wall_height: float = 0.5
    obstacle_height: float = 0.5
    meta: dict[str, Any] = field(default_factory=dict, compare=False)

    # ---- construction -------------------------------------------------------------------------
    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> MapSpec:
        """Build a MapSpec from the JSON layout above; ValueError names a missing or bad field."""
        for key in ("name", "size", "walls"):
            if key not in d:
                raise ValueError(f"map definition {d.get('name', '?')!r} lacks the field {key!r}")
        w, h = (float(v) for v in d["size"])
        if w <= 0 or h <= 0:
            raise ValueError(f"map {d['name']!r}: size must be positive, got {d['size']}")
        walls = []
        for poly in d["walls"]:
            pts = [tuple(map(float, p)) for p in poly["points"]]
            if poly.get("closed", False):
                pts = pts + [pts[0]]
            colour = poly.get("colour", "#b0b0b0")
            hex_rgb(colour)
            for a, b in zip(pts[:-1], pts[1:]):
                walls.append(((a[0], a[1], b[0], b[1]), colour))
        interior = tuple(tuple(map(float, p)) for p in d.get("interior", ())) or ((0.0, 0.0), (w, 0.0), (w, h), (0.0, h))
        spec = cls(
            name=d["name"], size=(w, h), walls=tuple(walls),
            boxes=tuple((float(b[0]), float(b[1]), float(b[2]), float(b[3]), float(b[4]), str(b[5])) for b in d.get("boxes", ())),
            cylinders=tuple((float(c[0]), float(c[1]), float(c[2]), str(c[3])) for c in d.get("cylinders", ())),
            interior=interior,
            starts=tuple(tuple(map(float, s)) for s in d.get("starts", ())),
            targets=tuple(tuple(map(float, t)) for t in d.get("targets", ())),
            title=d.get("title", ""), source=d.get("source", ""), reconstruction=bool(d.get("reconstruction", True)),
            notes=d.get("notes", ""), wall_height=float(d.get("wall_height", 0.5)),
            obstacle_height=float(d.get("obstacle_height", 0.5)), meta=dict(d.get("meta", {})),
        )
        for c in [b[5] for b in spec.boxes] + [c[3] for c in spec.cylinders]:
            hex_rgb(c)
        return spec

    # ---- derived geometry ---------------------------------------------------------------------
    def box_corners(self) -> list[np.ndarray]:
        """The four corners of each box obstacle, counter-clockwise."""
        out = []
        for cx, cy, bw, bd, ang, _ in self.boxes:
            a = np.deg2rad(ang)
            R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
            local = np.array([[-bw / 2, -bd / 2], [bw / 2, -bd / 2], [bw / 2, bd / 2], [-bw / 2, bd / 2]])
            out.append(local @ R.T + [cx, cy])
        return out

    @property
    def geometry(self) -> Geometry:
        """The compiled kernel arrays (cached per map)."""
        return _compile(self)

    @property
    def interior_area(self) -> float:
        """Area (m²) of the interior polygon (shoelace formula), before subtracting obstacles."""
        p = np.asarray(self.interior)
        x, y = p[:, 0], p[:, 1]
        return float(0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))

    def inside(self, points: np.ndarray) -> np.ndarray:
        """Whether each (x, y) point lies on the reachable floor polygon."""
        return MplPath(np.asarray(self.interior)).contains_points(np.atleast_2d(points))

    def occupancy_grid(self, resolution: float = 0.05) -> np.ndarray:
        """Ground-truth occupancy raster: FREE (0), OCCUPIED (1), OUTSIDE (-1); row 0 is y = 0.

        A cell is occupied when a wall passes through it or its centre lies in a solid obstacle;
        cells whose centre is off the interior polygon are OUTSIDE.
        """
        if not resolution > 0:
            raise ValueError(f"resolution must be > 0, got {resolution}")
        nx, ny = int(np.ceil(self.size[0] / resolution)), int(np.ceil(self.size[1] / resolution))
        xs = (np.arange(nx) + 0.5) * resolution
        ys = (np.arange(ny) + 0.5) * resolution
        X, Y = np.meshgrid(xs, ys)
        centres = np.column_stack([X.ravel(), Y.ravel()])
        grid = np.where(self.inside(centres), FREE, OUTSIDE).reshape(ny, nx).astype(np.int8)
        for corners in self.box_corners():
            grid[MplPath(corners).contains_points(centres).reshape(ny, nx)] = OCCUPIED
        for cx, cy, r, _ in self.cylinders:
            grid[((X - cx) ** 2 + (Y - cy) ** 2 <= r * r)] = OCCUPIED
        geom = self.geometry
        for x1, y1, x2, y2 in geom.segs:
            n = max(2, int(np.ceil(np.hypot(x2 - x1, y2 - y1) / (resolution / 4))) + 1)
            t = np.linspace(0.0, 1.0, n)
            ix = np.clip(((x1 + t * (x2 - x1)) / resolution).astype(int), 0, nx - 1)
            iy = np.clip(((y1 + t * (y2 - y1)) / resolution).astype(int), 0, ny - 1)
            grid[iy, ix] = OCCUPIED
        return grid

    def free_area(self, resolution: float = 0.05) -> float:
        """Ground-truth free floor area (m²) at a raster resolution."""
        return float((self.occupancy_grid(resolution) == FREE).sum() * resolution ** 2)

    def sample_free(self, rng: np.random.Generator, n: int = 1, clearance: float = 0.3,
                    max_tries: int = 200) -> np.ndarray:
        """n uniform (x, y) points on the floor at least ``clearance`` from every obstacle surface."""
        out: list[np.ndarray] = []
        need = n
        for _ in range(max_tries):
            cand = rng.uniform([0.0, 0.0], self.size, size=(max(64, 4 * need), 2))
            ok = self.inside(cand)
            cand = cand[ok]
            if len(cand):
                cand = cand[self.geometry.clearance(cand) >= clearance]
            out.append(cand[:need])
            need -= len(out[-1])
            if need <= 0:
                return np.concatenate(out)[:n]
        raise ValueError(f"map {self.name!r}: could not sample {n} free points with clearance {clearance} m")


@lru_cache(maxsize=64)
def _compile(spec: MapSpec) -> Geometry:
    segs, rgb, hgt = [], [], []
    for (x1, y1, x2, y2), colour in spec.walls:
        segs.append((x1, y1, x2, y2))
        rgb.append(hex_rgb(colour))
        hgt.append(spec.wall_height)
    boxes = tuple(spec.box_corners())
    for corners, box in zip(boxes, spec.boxes):
        for i in range(4):
            a, b = corners[i], corners[(i + 1) % 4]
            segs.append((a[0], a[1], b[0], b[1]))
            rgb.append(hex_rgb(box[5]))
            hgt.append(spec.obstacle_height)
    circ = [(c[0], c[1], c[2]) for c in spec.cylinders]
    circ_rgb = [hex_rgb(c[3]) for c in spec.cylinders]
    return Geometry(
        segs=np.asarray(segs, dtype=float).reshape(-1, 4), seg_rgb=np.asarray(rgb, dtype=float).reshape(-1, 3),
        seg_h=np.asarray(hgt, dtype=float),
        circles=np.asarray(circ, dtype=float).reshape(-1, 3), circ_rgb=np.asarray(circ_rgb, dtype=float).reshape(-1, 3),
        circ_h=np.full(len(circ), spec.obstacle_height), boxes=boxes,
    )
