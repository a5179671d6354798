"""Pipe networks for PIRATE: straight sections and 90° bends, their centre line, and their collision tiles.

A network is a list of sections laid end to end from a start frame. A frame is a position and a
rotation whose x axis is the pipe direction; a bend turns the pipe towards one of the frame's
cross-section axes: 'left' (+y), 'right' (−y), 'up' (+z) or 'down' (−z). With gravity along −z,
'up' / 'down' bends make vertical sections (out of plane, "2-D" in the thesis's words), left / right
bends keep the pipe planar ("1-D"). A bend's smoothness is its centre-line radius in pipe diameters.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

INNER_DIAMETER = 0.1          # m
WALL = 0.006                  # m, tile thickness
MIN_BEND_D = 1.5              # smallest centre-line radius (in diameters) the robot model can traverse
DIRECTIONS = {"left": (1, 1.0), "right": (1, -1.0), "up": (2, 1.0), "down": (2, -1.0)}


@dataclass(frozen=True)
class Section:
    """A straight section (``length`` m) or a 90° bend (``radius_d`` diameters, ``direction``)."""

    kind: str
    length: float = 0.0
    radius_d: float = 0.0
    direction: str = ""

    def __post_init__(self):
        if self.kind == "straight":
            if not self.length > 0:
                raise ValueError(f"straight section length must be > 0 m, got {self.length}")
        elif self.kind == "bend":
            if self.direction not in DIRECTIONS:
                raise ValueError(f"unknown bend direction {self.direction!r}; available: {', '.join(DIRECTIONS)}")
            if self.radius_d < MIN_BEND_D:
                raise ValueError(f"bend radius {self.radius_d} D is below the minimum {MIN_BEND_D} D")
        else:
            raise ValueError(f"unknown section kind {self.kind!r}; available: straight, bend")

    @property
    def arc_length(self) -> float:
        """Centre-line length (m)."""
        return self.length if self.kind == "straight" else 0.5 * np.pi * self.radius_d * INNER_DIAMETER


def straight(length: float) -> Section:
    return Section("straight", length=float(length))


def bend(direction: str, radius_d: float = 2.0) -> Section:
    return Section("bend", radius_d=float(radius_d), direction=direction)


@dataclass
class PipeNetwork:
    """Sections laid end to end from ``origin`` (start frame = identity rotation: x forward, z up)."""

    sections: list[Section]
    origin: tuple[float, float, float] = (0.0, 0.0, 0.5)
    name: str = "custom"
    centre: np.ndarray = field(init=False, repr=False)       # (P, 3) dense centre-line points
    arc: np.ndarray = field(init=False, repr=False)          # (P,) arc length of each point
    frames: np.ndarray = field(init=False, repr=False)       # (P, 3, 3) frame (columns x, y, z) at each point
    section_of: np.ndarray = field(init=False, repr=False)   # (P,) index of the section of each point

    def __post_init__(self):
        if not self.sections:
            raise ValueError("a pipe network needs at least one section")
        self._build()

    def _build(self, step: float = 0.005) -> None:
        p = np.asarray(self.origin, dtype=float)
        R = np.eye(3)
        pts, frames, arcs, secs = [p.copy()], [R.copy()], [0.0], [0]
        s = 0.0
        self.section_starts: list[tuple[np.ndarray, np.ndarray, float]] = []
        for k, sec in enumerate(self.sections):
            self.section_starts.append((p.copy(), R.copy(), s))
            n = max(2, int(np.ceil(sec.arc_length / step)))
            if sec.kind == "straight":
                for i in range(1, n + 1):
                    pts.append(p + R[:, 0] * sec.length * i / n)
                    frames.append(R.copy())
                    arcs.append(s + sec.length * i / n)
                    secs.append(k)
                p = p + R[:, 0] * sec.length
            else:
                axis_i, sign = DIRECTIONS[sec.direction]
                u = R[:, axis_i] * sign
                rb = sec.radius_d * INNER_DIAMETER
                c = p + rb * u
                for i in range(1, n + 1):
                    phi = 0.5 * np.pi * i / n
                    pts.append(c + rb * (-u * np.cos(phi) + R[:, 0] * np.sin(phi)))
                    frames.append(_turn(R, axis_i, sign, phi))
                    arcs.append(s + rb * phi)
                    secs.append(k)
                p = pts[-1].copy()
                R = _turn(R, axis_i, sign, 0.5 * np.pi)
            s += sec.arc_length
        self.end_frame = (p, R)
        self.centre = np.asarray(pts)
        self.frames = np.asarray(frames)
        self.arc = np.asarray(arcs)
        self.section_of = np.asarray(secs)

    @property
    def length(self) -> float:
        """Total centre-line length (m)."""
        return float(self.arc[-1])

    def project(self, point: np.ndarray, hint: int | None = None, reach: float = 1.0) -> tuple[float, int, float]:
        """(arc length, index, distance) of the centre-line point nearest to ``point``; with ``hint`` (an index of
        an earlier projection) only the points within ``reach`` m of arc length of it are searched."""
        if hint is None:
            lo, hi = 0, len(self.centre)
        else:
            lo = int(np.searchsorted(self.arc, self.arc[hint] - reach, side="left"))
            hi = int(np.searchsorted(self.arc, self.arc[hint] + reach, side="right"))
        d = np.linalg.norm(self.centre[lo:hi] - point, axis=1)
        i = lo + int(np.argmin(d))
        # refine on the segment next to the nearest sample
        best = (float(self.arc[i]), i, float(d[i - lo]))
        for j in (i - 1, i):
            if 0 <= j < len(self.centre) - 1:
                a, b = self.centre[j], self.centre[j + 1]
                ab = b - a
                t = float(np.clip(np.dot(point - a, ab) / max(np.dot(ab, ab), 1e-12), 0, 1))
                q = a + t * ab
                dist = float(np.linalg.norm(point - q))
                if dist < best[2]:
                    best = (float(self.arc[j] + t * (self.arc[j + 1] - self.arc[j])), i, dist)
        return best

    def frame_at(self, s: float) -> tuple[np.ndarray, np.ndarray]:
        """Centre-line point and frame at arc length ``s``."""
        i = int(np.clip(np.searchsorted(self.arc, s), 0, len(self.arc) - 1))
        return self.centre[i], self.frames[i]

    def bends(self) -> list[tuple[int, float, float]]:
        """(section index, start arc, end arc) of every bend."""
        return [(k, st[2], st[2] + sec.arc_length) for k, (sec, st) in enumerate(zip(self.sections, self.section_starts))
                if sec.kind == "bend"]

    # ---- collision tiles ------------------------------------------------------------------------
    def tiles(self, n_around: int = 16, bend_steps: int = 12) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """(centre, half extents, rotation) of thin boxes tiling the inside of every section."""
        rho = INNER_DIAMETER / 2 + WALL / 2
        width = 2 * np.pi * rho / n_around * 1.08
        out = []
        for sec, (p, R, _) in zip(self.sections, self.section_starts):
            for k in range(n_around):
                beta = 2 * np.pi * (k + 0.5) / n_around
                if sec.kind == "straight":
                    normal = np.cos(beta) * R[:, 1] + np.sin(beta) * R[:, 2]
                    centre = p + R[:, 0] * sec.length / 2 + rho * normal
                    out.append((centre, np.array([sec.length / 2 + 0.002, width / 2, WALL / 2]),
                                _rot(R[:, 0], normal)))
                    continue
                axis_i, sign = DIRECTIONS[sec.direction]
                u = R[:, axis_i] * sign
                a = np.cross(R[:, 0], u)
                rb = sec.radius_d * INNER_DIAMETER
                c = p + rb * u
                dphi = 0.5 * np.pi / bend_steps
                for i in range(bend_steps):
                    phi = dphi * (i + 0.5)
                    e = -u * np.cos(phi) + R[:, 0] * np.sin(phi)        # bend centre -> centre line
                    t = u * np.sin(phi) + R[:, 0] * np.cos(phi)         # along the pipe
                    normal = np.cos(beta) * e + np.sin(beta) * a
                    centre = c + (rb + rho * np.cos(beta)) * e + rho * np.sin(beta) * a
                    length = (rb + (rho + WALL) * np.cos(beta)) * dphi * 1.15
                    out.append((centre, np.array([max(length, 0.004) / 2, width / 2, WALL / 2]), _rot(t, normal)))
        return out


def _turn(R: np.ndarray, axis_i: int, sign: float, phi: float) -> np.ndarray:
    """The frame R turned by phi towards its axis ``axis_i`` (signed)."""
    x, u = R[:, 0], R[:, axis_i] * sign
    out = R.copy()
    out[:, 0] = x * np.cos(phi) + u * np.sin(phi)
    out[:, axis_i] = (u * np.cos(phi) - x * np.sin(phi)) * sign
    return out


def _rot(x: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Rotation matrix with columns x, z × x, z (x ⟂ z)."""
    x = x / np.linalg.norm(x)
    z = z - np.dot(z, x) * x
    z = z / np.linalg.norm(z)
    return np.column_stack([x, np.cross(z, x), z])


# ---- networks ------------------------------------------------------------------------------------
def static_network(junctions: int = 3) -> PipeNetwork:
    """The fixed training network: straight lengths and bend directions chosen once (Fig. 7.8a's static case)."""
    dirs = ["down", "left", "up", "right", "left"][:junctions]
    secs = [straight(0.6)]
    for d in dirs:
        secs += [bend(d, 2.0), straight(0.5)]
    return PipeNetwork(secs, name=f"static-{junctions}")


def random_network(rng: np.random.Generator, junctions: int, first: float = 0.6,
                   spacing: tuple[float, float] = (0.35, 0.8), radius_d: tuple[float, ...] = (1.5, 2.0, 3.0),
                   directions: tuple[str, ...] = tuple(DIRECTIONS)) -> PipeNetwork:
    """A randomised network: bend directions, smoothness and spacing drawn per episode (the 'dynamic' case)."""
    secs = [straight(first)]
    for _ in range(junctions):
        secs.append(bend(str(rng.choice(directions)), float(rng.choice(radius_d))))
        secs.append(straight(float(rng.uniform(*spacing))))
    return PipeNetwork(secs, name=f"random-{junctions}")


def evaluation_network() -> PipeNetwork:
    """Reconstruction of the 5-junction evaluation network of Fig. 7.9b (the figure is not in our text):
    planar and vertical bends of mixed smoothness, about 6.6 m of centre line, ending in a straight."""
    secs = [straight(1.0), bend("left", 2.0), straight(0.8), bend("up", 3.0), straight(0.7), bend("right", 1.5),
            straight(0.8), bend("down", 2.0), straight(0.7), bend("left", 3.0), straight(0.8)]
    return PipeNetwork(secs, name="evaluation-5")
