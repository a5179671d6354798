"""Occupancy grids with gmapping's semantics: per-cell hit and visit counts, beam tracing, entropy, completeness.

A cell is *unknown* until a beam has passed through it or ended in it (``visits == 0``); its
occupancy probability is ``hits / visits`` (gmapping's ``PointAccumulator``); it is *occupied* when
that probability exceeds the occupancy threshold (0.65 in chapter 8, 0.60 in chapter 9). Every grid
holds a leading particle axis, so one array serves the known-pose mapper (1 map) and the RBPF
(N maps). Row ``iy`` covers ``y ∈ [oy + iy·res, oy + (iy+1)·res)``; column ``ix`` likewise in x.

Entropy. :func:`map_entropy` is the binary entropy summed over cells, ``−Σ p ln p + (1−p) ln(1−p)``,
with unknown cells at p = ½ (ln 2 each) and known cells at their hit ratio, so an all-unknown grid
holds ``cells · ln 2`` and a grid whose every cell is 0 or 1 holds 0. The thesis's Eq. 8.13
(:func:`entropy_eq_8_13`) keeps only *one* of the two terms per cell — ``p ln p`` for unknown and
free cells, ``(1−p) ln(1−p)`` for occupied ones — without the leading minus, so it is ≤ 0, an
unknown cell counts ``−½ ln 2`` and a known free or occupied cell with p ∈ {0, 1} counts 0.
:func:`entropy_eq_8_13_interior` is that sum over the map's interior cells (ground truth not
``OUTSIDE``) divided by their number: −½ ln 2 for an unknown interior, 0 for a certain one (the
cells outside the walls are never observed and would add a constant −½ ln 2 each). A known cell
at p = 1/e counts −1/e < −½ ln 2, so strictly the normalised term lies in [−1/e, 0]; in practice
in [−½ ln 2, 0]. Grids keep both sums running (:attr:`OccupancyGrid.stats` columns 1 and 3).
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from priorlib.envs.maps import FREE, OCCUPIED, OUTSIDE, MapSpec

LN2 = float(np.log(2.0))
UNKNOWN = -1   # value of an unknown cell in :meth:`OccupancyGrid.classes` (FREE 0 / OCCUPIED 1 as in the maps)


def check_scan(ranges: np.ndarray, angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Ranges and beam angles as float arrays; ValueError for an empty scan, NaN/negative ranges or a size mismatch."""
    r = np.asarray(ranges, dtype=float).ravel()
    a = np.asarray(angles, dtype=float).ravel()
    if r.size == 0:
        raise ValueError("scan is empty: a LiDAR scan needs at least one range")
    if r.shape != a.shape:
        raise ValueError(f"scan has {r.size} ranges but {a.size} beam angles")
    if not np.all(np.isfinite(r)):
        bad = int(np.flatnonzero(~np.isfinite(r))[0])
        raise ValueError(f"scan range {bad} is {r[bad]}: ranges must be finite (NaN or inf given)")
    if r.min() < 0:
        raise ValueError(f"scan ranges must be >= 0, got {r.min()} at beam {int(np.argmin(r))}")
    return r, a


@numba.njit(cache=True, inline="always")
def _cell_terms(h, v, thr):
    """(binary entropy, Eq. 8.13 term, known) of a cell with h hits in v visits."""
    if v == 0:
        return LN2, -0.5 * LN2, 0.0
    if h == 0 or h == v:
        return 0.0, 0.0, 1.0
    p = h / v
    q = 1.0 - p
    ent = -(p * np.log(p) + q * np.log(q))
    if p > thr:
        return ent, q * np.log(q), 1.0
    return ent, p * np.log(p), 1.0


@numba.njit(cache=True)
def integrate_scan(hits, visits, accx, accy, state, mean, fullness, stats, free_mask, interior_mask, thr, k, ox, oy,
                   res, px, py, pth, angles, ranges, max_range, usable_range):
    """Register one scan taken at (px, py, pth) into map k: every cell on a beam's Bresenham line before its
    endpoint gains a visit; the endpoint cell gains a visit and a hit (and the endpoint in its accumulator)
    unless the beam reached ``max_range`` (no return) — such beams, and beams longer than ``usable_range``,
    only mark free cells up to ``usable_range``. Cells off the grid are skipped. ``stats[k]`` (entropy,
    Eq. 8.13 sum, known cells of ``free_mask``, Eq. 8.13 sum over ``interior_mask``), the scan matcher's
    cell ``state`` (bit 0: an obstacle, hits > fullness · visits; bit 1: not free, visited and
    hits >= fullness · visits) and the mean endpoint ``mean`` of each hit cell are kept up to date cell
    by cell."""
    ny = hits.shape[1]
    nx = hits.shape[2]
    x0 = int(np.floor((px - ox) / res))
    y0 = int(np.floor((py - oy) / res))
    for b in range(ranges.shape[0]):
        r = ranges[b]
        hit = r < max_range - 1e-6
        if r > usable_range:
            r = usable_range
            hit = False
        a = pth + angles[b]
        ex = px + r * np.cos(a)
        ey = py + r * np.sin(a)
        x1 = int(np.floor((ex - ox) / res))
        y1 = int(np.floor((ey - oy) / res))
        dx = abs(x1 - x0)
        dy = -abs(y1 - y0)
        sx = 1 if x0 < x1 else -1
        sy = 1 if y0 < y1 else -1
        err = dx + dy
        cx = x0
        cy = y0
        while True:
            last = cx == x1 and cy == y1
            if 0 <= cx < nx and 0 <= cy < ny:
                h0 = hits[k, cy, cx]
                v0 = visits[k, cy, cx]
                e0, t0, n0 = _cell_terms(h0, v0, thr)
                visits[k, cy, cx] = v0 + 1
                h1 = h0
                if last and hit:
                    h1 = h0 + 1
                    hits[k, cy, cx] = h1
                    accx[k, cy, cx] += ex
                    accy[k, cy, cx] += ey
                    mean[k, cy, cx, 0] = accx[k, cy, cx] / h1
                    mean[k, cy, cx, 1] = accy[k, cy, cx] / h1
                st = 0
                if h1 > fullness * (v0 + 1):
                    st |= 1
                if h1 >= fullness * (v0 + 1):
                    st |= 2
                state[k, cy, cx] = st
                e1, t1, n1 = _cell_terms(h1, v0 + 1, thr)
                stats[k, 0] += e1 - e0
                stats[k, 1] += t1 - t0
                if free_mask[cy, cx]:
                    stats[k, 2] += n1 - n0
                if interior_mask[cy, cx]:
                    stats[k, 3] += t1 - t0
            if last:
                break
            e2 = 2 * err
            if e2 >= dy:
                err += dy
                cx += sx
            if e2 <= dx:
                err += dx
                cy += sy


@numba.njit(cache=True)
def integrate_particles(hits, visits, accx, accy, state, mean, fullness, stats, free_mask, interior_mask, thr, ox, oy,
                        res, poses, angles, ranges, max_range, usable_range):
    """:func:`integrate_scan` of one scan into every map k at poses[k]."""
    for k in range(poses.shape[0]):
        integrate_scan(hits, visits, accx, accy, state, mean, fullness, stats, free_mask, interior_mask, thr, k, ox,
                       oy, res, poses[k, 0], poses[k, 1], poses[k, 2], angles, ranges, max_range, usable_range)


@dataclass
class OccupancyGrid:
    """``particles`` occupancy grids of one extent: counts (P, ny, nx) and per-cell endpoint sums (gmapping's acc)."""

    origin: tuple[float, float]
    resolution: float
    shape: tuple[int, int]          # (ny, nx)
    particles: int = 1
    occupancy_threshold: float = 0.65
    match_fullness: float = 0.1     # gmapping ScanMatcher fullnessThreshold, for the matcher's cell state

    def __post_init__(self):
        if not self.resolution > 0:
            raise ValueError(f"grid resolution must be > 0, got {self.resolution}")
        if self.shape[0] < 1 or self.shape[1] < 1:
            raise ValueError(f"grid shape must be at least 1x1 cells, got {self.shape}")
        if self.particles < 1:
            raise ValueError(f"grid particles must be >= 1, got {self.particles}")
        if not 0 < self.occupancy_threshold < 1:
            raise ValueError(f"occupancy_threshold must be in (0, 1), got {self.occupancy_threshold}")
        p, (ny, nx) = self.particles, self.shape
        self.hits = np.zeros((p, ny, nx), dtype=np.int32)
        self.visits = np.zeros((p, ny, nx), dtype=np.int32)
        self.accx = np.zeros((p, ny, nx), dtype=np.float64)
        self.accy = np.zeros((p, ny, nx), dtype=np.float64)
        self.state = np.zeros((p, ny, nx), dtype=np.int8)          # scan-matcher flags (see integrate_scan)
        self.mean = np.zeros((p, ny, nx, 2), dtype=np.float64)     # mean endpoint of each hit cell
        self.free_mask = np.zeros((ny, nx), dtype=np.bool_)     # cells counted by stats[:, 2] (see set_truth)
        self.interior_mask = np.ones((ny, nx), dtype=np.bool_)  # cells summed in stats[:, 3] (see set_truth)
        # entropy, Eq. 8.13 sum, known cells of free_mask, Eq. 8.13 sum over interior_mask
        self.stats = np.zeros((p, 4))
        self.stats[:, 0] = self.cells * LN2
        self.stats[:, 1] = -0.5 * LN2 * self.cells
        self.stats[:, 3] = -0.5 * LN2 * self.cells

    # ---- construction ---------------------------------------------------------------------------
    @classmethod
    def for_map(cls, spec: MapSpec, resolution: float = 0.05, margin: float = 0.5, particles: int = 1,
                occupancy_threshold: float = 0.65, sensor_range: float | None = None,
                match_fullness: float = 0.1) -> OccupancyGrid:
        """A grid covering ``spec`` plus ``margin`` on every side (origin on a cell corner of the map's raster);
        ValueError if the grid is smaller than ``sensor_range`` along both axes."""
        if not resolution > 0:
            raise ValueError(f"grid resolution must be > 0, got {resolution}")
        if margin < 0:
            raise ValueError(f"grid margin must be >= 0, got {margin}")
        m = int(np.ceil(margin / resolution))
        nx = int(np.ceil(spec.size[0] / resolution)) + 2 * m
        ny = int(np.ceil(spec.size[1] / resolution)) + 2 * m
        grid = cls((-m * resolution, -m * resolution), resolution, (ny, nx), particles, occupancy_threshold,
                   match_fullness)
        if sensor_range is not None:
            grid.check_sensor_range(sensor_range)
        return grid

    def check_sensor_range(self, sensor_range: float) -> None:
        """ValueError if the grid is smaller than the sensor's maximum range along both axes."""
        w, h = self.extent
        if not sensor_range > 0:
            raise ValueError(f"sensor range must be > 0, got {sensor_range}")
        if max(w, h) < sensor_range:
            raise ValueError(f"map of {w:g} m x {h:g} m is smaller than the sensor range {sensor_range:g} m: "
                             f"enlarge the map or lower the LiDAR max range")

    @property
    def extent(self) -> tuple[float, float]:
        """(width, height) in metres."""
        return self.shape[1] * self.resolution, self.shape[0] * self.resolution

    @property
    def cells(self) -> int:
        return self.shape[0] * self.shape[1]

    @property
    def interior_cells(self) -> int:
        """Number of cells in :attr:`interior_mask` (every cell until :meth:`set_truth`)."""
        return int(self.interior_mask.sum())

    def clear(self) -> None:
        """Forget everything (every cell unknown)."""
        for a in (self.hits, self.visits, self.accx, self.accy, self.state, self.mean):
            a[...] = 0
        self.stats[:, 0] = self.cells * LN2
        self.stats[:, 1] = -0.5 * LN2 * self.cells
        self.stats[:, 2] = 0.0
        self.stats[:, 3] = -0.5 * LN2 * self.interior_cells

    def take(self, idx: np.ndarray) -> None:
        """Replace the particle maps by copies of maps ``idx`` (resampling)."""
        idx = np.asarray(idx)
        self.hits = self.hits[idx]
        self.visits = self.visits[idx]
        self.accx = self.accx[idx]
        self.accy = self.accy[idx]
        self.state = self.state[idx]
        self.mean = self.mean[idx]
        self.stats = self.stats[idx]

    # ---- coordinates ----------------------------------------------------------------------------
    def cell_of(self, xy: np.ndarray) -> np.ndarray:
        """Integer (iy, ix) cell of each (x, y) point (may lie off the grid)."""
        xy = np.atleast_2d(np.asarray(xy, dtype=float))
        ix = np.floor((xy[:, 0] - self.origin[0]) / self.resolution).astype(int)
        iy = np.floor((xy[:, 1] - self.origin[1]) / self.resolution).astype(int)
        return np.column_stack([iy, ix])

    def centre_of(self, cells: np.ndarray) -> np.ndarray:
        """(x, y) centres of (iy, ix) cells."""
        c = np.atleast_2d(cells)
        return np.column_stack([self.origin[0] + (c[:, 1] + 0.5) * self.resolution,
                                self.origin[1] + (c[:, 0] + 0.5) * self.resolution])

    # ---- updates --------------------------------------------------------------------------------
    def integrate(self, pose: np.ndarray, ranges: np.ndarray, angles: np.ndarray, max_range: float,
                  usable_range: float | None = None, particle: int = 0) -> None:
        """Register a scan taken at pose (x, y, θ) into one particle's map (see :func:`integrate_scan`)."""
        r, a = check_scan(ranges, angles)
        pose = np.asarray(pose, dtype=float)
        if pose.shape != (3,) or not np.all(np.isfinite(pose)):
            raise ValueError(f"pose must be finite (x, y, theta), got {pose!r}")
        if not max_range > 0:
            raise ValueError(f"max_range must be > 0, got {max_range}")
        if not 0 <= particle < self.particles:
            raise ValueError(f"particle must be in [0, {self.particles}), got {particle}")
        usable = max_range if usable_range is None else float(usable_range)
        integrate_scan(self.hits, self.visits, self.accx, self.accy, self.state, self.mean, self.match_fullness,
                       self.stats, self.free_mask, self.interior_mask,
                       self.occupancy_threshold, int(particle), self.origin[0], self.origin[1],
                       self.resolution, pose[0], pose[1], pose[2], a, r, float(max_range), usable)

    def set_truth(self, truth: np.ndarray) -> None:
        """From now on count known cells among the ground truth's FREE cells and sum Eq. 8.13 over its cells that
        are not OUTSIDE (a running completeness and interior Eq. 8.13 term)."""
        if truth.shape != self.shape:
            raise ValueError(f"ground truth shape {truth.shape} differs from the grid's {self.shape}")
        self.free_mask = np.ascontiguousarray(truth == FREE)
        self.interior_mask = np.ascontiguousarray(truth != OUTSIDE)
        self.stats[:, 2] = [(self.known(k) & self.free_mask).sum() for k in range(self.particles)]
        self.stats[:, 3] = [entropy_eq_8_13(self, k, self.interior_mask) for k in range(self.particles)]

    def integrate_all(self, poses: np.ndarray, ranges: np.ndarray, angles: np.ndarray, max_range: float,
                      usable_range: float | None = None) -> None:
        """Register one scan into every particle's map, map k at ``poses[k]``."""
        r, a = check_scan(ranges, angles)
        poses = np.ascontiguousarray(poses, dtype=float)
        if poses.shape != (self.particles, 3):
            raise ValueError(f"poses must have shape ({self.particles}, 3), got {poses.shape}")
        usable = max_range if usable_range is None else float(usable_range)
        integrate_particles(self.hits, self.visits, self.accx, self.accy, self.state, self.mean,
                            self.match_fullness, self.stats, self.free_mask, self.interior_mask,
                            self.occupancy_threshold, self.origin[0], self.origin[1], self.resolution, poses, a, r,
                            float(max_range), usable)

    # ---- reading --------------------------------------------------------------------------------
    def probability(self, particle: int = 0) -> np.ndarray:
        """Occupancy probability per cell: hits / visits, 0.5 where unknown."""
        v = self.visits[particle]
        return np.where(v > 0, self.hits[particle] / np.maximum(v, 1), 0.5)

    def known(self, particle: int = 0) -> np.ndarray:
        """Cells a beam has reached."""
        return self.visits[particle] > 0

    def occupied(self, particle: int = 0) -> np.ndarray:
        """Known cells whose occupancy probability exceeds the threshold."""
        return self.known(particle) & (self.probability(particle) > self.occupancy_threshold)

    def classes(self, particle: int = 0) -> np.ndarray:
        """UNKNOWN (-1), FREE (0) or OCCUPIED (1) per cell (int8)."""
        out = np.full(self.shape, UNKNOWN, dtype=np.int8)
        known = self.known(particle)
        out[known] = FREE
        out[self.occupied(particle)] = OCCUPIED
        return out


def _binary_entropy(p: np.ndarray) -> np.ndarray:
    with np.errstate(divide="ignore", invalid="ignore"):
        h = -(p * np.log(p) + (1 - p) * np.log(1 - p))
    return np.nan_to_num(h, nan=0.0)


def map_entropy(grid: OccupancyGrid, particle: int = 0, mask: np.ndarray | None = None) -> float:
    """Binary entropy (nats) summed over cells (or over ``mask``); unknown cells count ln 2."""
    h = _binary_entropy(grid.probability(particle))
    return float(h[mask].sum() if mask is not None else h.sum())


def entropy_eq_8_13(grid: OccupancyGrid, particle: int = 0, mask: np.ndarray | None = None) -> float:
    """The thesis's Eq. 8.13: Σ_{unknown, free} p ln p + Σ_{occupied} (1−p) ln(1−p) (≤ 0; see module docs)."""
    p = grid.probability(particle)
    occ = grid.occupied(particle)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(occ, (1 - p) * np.log(1 - p), p * np.log(p))
    t = np.nan_to_num(t, nan=0.0)
    return float(t[mask].sum() if mask is not None else t.sum())


def entropy_eq_8_13_interior(grid: OccupancyGrid, truth: np.ndarray, particle: int = 0) -> float:
    """Eq. 8.13 summed over the cells whose ground truth is not OUTSIDE, divided by their number (−½ ln 2 if all
    are unknown, 0 if all are certain; see module docs); ValueError for a mismatched or all-OUTSIDE truth."""
    truth = np.asarray(truth)
    if truth.shape != grid.shape:
        raise ValueError(f"ground truth shape {truth.shape} differs from the grid's {grid.shape}")
    interior = truth != OUTSIDE
    n = int(interior.sum())
    if n == 0:
        raise ValueError("ground truth has no interior cells (every cell is OUTSIDE)")
    return entropy_eq_8_13(grid, particle, interior) / n


def ground_truth(spec: MapSpec, grid: OccupancyGrid) -> np.ndarray:
    """The map's true FREE / OCCUPIED / OUTSIDE raster in ``grid``'s cells (OUTSIDE off the map)."""
    res = grid.resolution
    gt = spec.occupancy_grid(res)
    out = np.full(grid.shape, OUTSIDE, dtype=np.int8)
    ox = int(round(-grid.origin[0] / res))
    oy = int(round(-grid.origin[1] / res))
    if not (np.isclose(ox * res, -grid.origin[0]) and np.isclose(oy * res, -grid.origin[1])):
        raise ValueError(f"grid origin {grid.origin} is not on the map raster of resolution {res}")
    ys, xs = slice(max(oy, 0), min(oy + gt.shape[0], grid.shape[0])), slice(max(ox, 0), min(ox + gt.shape[1], grid.shape[1]))
    out[ys, xs] = gt[ys.start - oy:ys.stop - oy, xs.start - ox:xs.stop - ox]
    return out


def completeness(grid: OccupancyGrid, truth: np.ndarray, particle: int = 0) -> float:
    """ζ: the fraction of the ground truth's free cells that the map knows (observed, free or not)."""
    free = truth == FREE
    n = int(free.sum())
    if n == 0:
        raise ValueError("ground truth has no free cells")
    return float((grid.known(particle) & free).sum() / n)


def cell_accuracy(grid: OccupancyGrid, truth: np.ndarray, particle: int = 0, tolerance: int = 1) -> dict[str, float]:
    """Agreement of the known cells with the ground truth, off-map cells included (a cell behind a wall mapped
    free is an error): free-cell accuracy (truly free), occupied-cell precision (a mapped obstacle within
    ``tolerance`` cells of a true one) and overall accuracy, where a free cell within ``tolerance`` of a wall
    also counts as right (raster walls are one cell thick, on one side of the true wall line)."""
    from scipy.ndimage import binary_dilation

    cls = grid.classes(particle)
    true_occ = truth == OCCUPIED
    near_occ = binary_dilation(true_occ, iterations=tolerance) if tolerance > 0 else true_occ
    known_free = cls == FREE
    known_occ = cls == OCCUPIED
    free_ok = known_free & (truth == FREE)
    occ_ok = known_occ & near_occ
    free_ok_tol = known_free & ((truth == FREE) | near_occ)
    n_known = int(known_free.sum() + known_occ.sum())
    return {
        "free_accuracy": float(free_ok.sum() / max(1, known_free.sum())),
        "occupied_precision": float(occ_ok.sum() / max(1, known_occ.sum())),
        "accuracy": float((free_ok_tol.sum() + occ_ok.sum()) / max(1, n_known)),
        "known_cells": n_known,
    }
