"""Rao-Blackwellized particle filter SLAM after gmapping (Grisetti et al. 2007), all particles in one array.

Every odometry reading moves each particle by the odometry motion model (gmapping's
``drawFromMotion``). Once the robot has travelled ``linear_update`` metres or turned
``angular_update`` radians since the last update, the scan is processed: each particle's pose is
refined by hill-climbing scan matching against its own map (gmapping's ``ScanMatcher::optimize``:
six moves, step halving, ``iterations`` refinements, a kernel search for the nearest occupied cell
around each beam endpoint); the scan's log-likelihood at the refined pose is added to the
particle's log-weight; the weights are normalised with gmapping's gain ``1 / (ogain · N)``; when
``Neff = 1 / Σ w̃²`` falls below ``resample_threshold · N`` the particles (and their maps) are
resampled systematically; finally every particle registers the scan into its map. The best
particle is the one with the largest accumulated log-likelihood (gmapping's ``weightSum``); the
reported pose is its pose at the last update moved on by the raw odometry since, as gmapping's
map→odom transform does.

Odometry noise follows the ROS gmapping parameter documentation: srr translation error from
translation, srt translation error from rotation, str rotation error from translation, stt rotation
error from rotation (gmapping's C++ ``drawFromMotion`` uses srt and str the other way round).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numba
import numpy as np

from priorlib.envs.robots import wrap_angle
from priorlib.slam.grid import OccupancyGrid, check_scan

MOVES = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=np.float64)


@dataclass(frozen=True)
class RBPFConfig:
    """gmapping's parameters (ROS names in comments); defaults are gmapping's except where noted."""

    particles: int = 30             # particles
    srr: float = 0.1                # srr
    srt: float = 0.2                # srt
    str_: float = 0.1               # str
    stt: float = 0.2                # stt
    sigma: float = 0.05             # sigma: endpoint matching score exp(-d²/sigma)
    lsigma: float = 0.075           # lsigma: likelihood -d²/lsigma
    ogain: float = 3.0              # ogain: weight smoothing
    kernel_size: int = 1            # kernelSize: cells searched around an endpoint
    lstep: float = 0.05             # lstep: initial linear step of the hill climb (m)
    astep: float = 0.05             # astep: initial angular step (rad)
    iterations: int = 5             # iterations: step halvings
    lskip: int = 0                  # lskip: beams skipped between used ones
    min_score: float = 0.0          # minimumScore: below it the motion-model pose is kept
    linear_update: float = 0.5      # linearUpdate (gmapping: 1.0; smaller for the thesis's small rooms)
    angular_update: float = 0.25    # angularUpdate (gmapping: 0.5)
    resample_threshold: float = 0.5  # resampleThreshold (fraction of N)
    fullness: float = 0.1           # ScanMatcher fullnessThreshold: a cell above it is an obstacle for matching

    def __post_init__(self):
        if self.particles < 1:
            raise ValueError(f"RBPF particles must be >= 1, got {self.particles}")
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, (int, float)) and v < 0:
                raise ValueError(f"RBPF parameter {f.name} must be >= 0, got {v}")
        for name in ("sigma", "lsigma", "ogain", "lstep", "astep"):
            if not getattr(self, name) > 0:
                raise ValueError(f"RBPF parameter {name} must be > 0, got {getattr(self, name)}")
        if not 0 < self.resample_threshold <= 1:
            raise ValueError(f"resample_threshold must be in (0, 1], got {self.resample_threshold}")


def relative_motion(old: np.ndarray, new: np.ndarray) -> np.ndarray:
    """(dx, dy, dθ) of pose ``new`` in the frame of pose ``old`` (gmapping's absoluteDifference)."""
    c, s = np.cos(old[2]), np.sin(old[2])
    dx, dy = new[0] - old[0], new[1] - old[1]
    return np.array([c * dx + s * dy, -s * dx + c * dy, wrap_angle(new[2] - old[2])])


def compose(poses: np.ndarray, delta: np.ndarray) -> np.ndarray:
    """Each pose (rows x, y, θ) moved by its own delta (rows dx, dy, dθ in the pose's frame)."""
    c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
    out = np.empty_like(poses)
    out[:, 0] = poses[:, 0] + c * delta[:, 0] - s * delta[:, 1]
    out[:, 1] = poses[:, 1] + s * delta[:, 0] + c * delta[:, 1]
    out[:, 2] = wrap_angle(poses[:, 2] + delta[:, 2])
    return out


@numba.njit(cache=True)
def _score(state, mean, k, ox, oy, res, x, y, th, hxl, hyl, fxl, fyl, sigma, lsigma, kernel):
    """gmapping's likelihoodAndScore for map k at pose (x, y, th), from the returned beams' endpoints (hxl, hyl)
    and free points one cell diagonal short of them (fxl, fyl) in the robot frame: (score, log-likelihood)."""
    ny = state.shape[1]
    nx = state.shape[2]
    s = 0.0
    lik = 0.0
    no_hit = -0.5 / lsigma
    ct = np.cos(th)
    st = np.sin(th)
    inv = 1.0 / res
    for b in range(hxl.shape[0]):
        hx = x + ct * hxl[b] - st * hyl[b]
        hy = y + st * hxl[b] + ct * hyl[b]
        ihx = int(np.floor((hx - ox) * inv))
        ihy = int(np.floor((hy - oy) * inv))
        ofx = int(np.floor((x + ct * fxl[b] - st * fyl[b] - ox) * inv)) - ihx
        ofy = int(np.floor((y + st * fxl[b] + ct * fyl[b] - oy) * inv)) - ihy
        best = np.inf
        for ddy in range(-kernel, kernel + 1):
            cy = ihy + ddy
            fy = cy + ofy
            if cy < 0 or cy >= ny or fy < 0 or fy >= ny:
                continue
            for ddx in range(-kernel, kernel + 1):
                cx = ihx + ddx
                fx = cx + ofx
                if cx < 0 or cx >= nx or fx < 0 or fx >= nx:
                    continue
                if (state[k, cy, cx] & 1) == 0 or (state[k, fy, fx] & 2) != 0:
                    continue       # not an obstacle, or the cell in front of it is not free
                mx = mean[k, cy, cx, 0] - hx
                my = mean[k, cy, cx, 1] - hy
                d2 = mx * mx + my * my
                if d2 < best:
                    best = d2
        if best < np.inf:
            s += np.exp(-best / sigma)
            lik += -best / lsigma
        else:
            lik += no_hit
    return s, lik


@numba.njit(cache=True)
def match_particles(state, mean, ox, oy, res, poses, hxl, hyl, fxl, fyl, sigma, lsigma, kernel, lstep, astep,
                    iterations, min_score, moves, out_lik):
    """Refine every particle's pose in place by gmapping's hill climb; out_lik[k] is the scan's log-likelihood."""
    for k in range(poses.shape[0]):
        x = poses[k, 0]
        y = poses[k, 1]
        th = poses[k, 2]
        cur, _ = _score(state, mean, k, ox, oy, res, x, y, th, hxl, hyl, fxl, fyl, sigma, lsigma, kernel)
        ld = lstep
        ad = astep
        refinement = 0
        best = -1.0
        bx, by, bth = x, y, th
        while True:
            if best >= cur:
                refinement += 1
                ld *= 0.5
                ad *= 0.5
            best = cur
            cx, cy, cth = bx, by, bth
            for m in range(moves.shape[0]):
                lx = cx + moves[m, 0] * ld
                ly = cy + moves[m, 1] * ld
                lth = cth + moves[m, 2] * ad
                sc, _ = _score(state, mean, k, ox, oy, res, lx, ly, lth, hxl, hyl, fxl, fyl, sigma, lsigma, kernel)
                if sc > cur:
                    cur = sc
                    bx, by, bth = lx, ly, lth
            if not (cur > best or refinement < iterations):
                break
        if cur > min_score:
            poses[k, 0] = bx
            poses[k, 1] = by
            poses[k, 2] = (bth + np.pi) % (2.0 * np.pi) - np.pi
        _, lik = _score(state, mean, k, ox, oy, res, poses[k, 0], poses[k, 1], poses[k, 2], hxl, hyl, fxl, fyl,
                        sigma, lsigma, kernel)
        out_lik[k] = lik


def systematic_resample(weights: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Indices drawn by systematic (low-variance) resampling of normalised ``weights``."""
    n = len(weights)
    positions = (rng.random() + np.arange(n)) / n
    cum = np.cumsum(weights)
    cum[-1] = 1.0
    return np.searchsorted(cum, positions, side="left")


class RBPF:
    """gmapping-style RBPF SLAM over a grid (see the module docs); feed it odometry poses and scans."""

    def __init__(self, cfg: RBPFConfig, grid: OccupancyGrid, angles: np.ndarray, max_range: float,
                 usable_range: float | None = None, seed: int | np.random.Generator = 0):
        if grid.particles != cfg.particles:
            raise ValueError(f"grid holds {grid.particles} maps but the RBPF has {cfg.particles} particles")
        if grid.match_fullness != cfg.fullness:
            raise ValueError(f"grid match_fullness {grid.match_fullness} differs from the RBPF's fullness {cfg.fullness}")
        self.cfg, self.grid = cfg, grid
        self.angles = np.ascontiguousarray(angles, dtype=float)
        if not max_range > 0:
            raise ValueError(f"max_range must be > 0, got {max_range}")
        self.max_range = float(max_range)
        self.usable_range = float(max_range if usable_range is None else usable_range)
        grid.check_sensor_range(self.max_range)
        self.rng = np.random.default_rng(seed)
        n = cfg.particles
        self.poses = np.zeros((n, 3))
        self.log_w = np.zeros(n)
        self.weight_sum = np.zeros(n)
        self.weights = np.full(n, 1.0 / n)
        self.neff = float(n)
        self.odom = np.zeros(3)
        self.updates = 0
        self.resamples = 0
        self._lin = 0.0
        self._ang = 0.0
        self._lik = np.zeros(n)
        self._anchor, self._anchor_odom = np.zeros(3), np.zeros(3)

    @property
    def best(self) -> int:
        """Index of the best particle."""
        return int(np.argmax(self.weight_sum))

    @property
    def pose(self) -> np.ndarray:
        """The pose estimate as gmapping publishes it: the best particle's pose at the last update, moved on
        by the raw odometry since (map→odom from the filter, odom→base from the wheels)."""
        return compose(self._anchor[None], relative_motion(self._anchor_odom, self.odom)[None])[0]

    def reset(self, pose: np.ndarray, ranges: np.ndarray, odom_pose: np.ndarray | None = None) -> None:
        """Start at ``pose`` with empty maps and register the first scan there (gmapping's first reading)."""
        r, _ = check_scan(ranges, self.angles)
        self.grid.clear()
        self.poses[:] = np.asarray(pose, dtype=float)
        self.odom = np.asarray(pose if odom_pose is None else odom_pose, dtype=float).copy()
        self.log_w[:] = 0.0
        self.weight_sum[:] = 0.0
        self.weights[:] = 1.0 / self.cfg.particles
        self.neff = float(self.cfg.particles)
        self.updates = self.resamples = 0
        self._lin = self._ang = 0.0
        self._register(r)
        self._anchor, self._anchor_odom = self.poses[0].copy(), self.odom.copy()

    def _register(self, r: np.ndarray) -> None:
        self.grid.integrate_all(self.poses, r, self.angles, self.max_range, self.usable_range)

    def draw_motion(self, delta: np.ndarray) -> None:
        """Move every particle by the odometry increment ``delta`` (dx, dy, dθ in the robot frame) plus noise."""
        c = self.cfg
        dx, dy, dth = abs(delta[0]), abs(delta[1]), abs(delta[2])
        sxy = 0.3 * c.srr
        std = np.array([c.srr * dx + c.srt * dth + sxy * dy,
                        c.srr * dy + c.srt * dth + sxy * dx,
                        c.stt * dth + c.str_ * np.hypot(delta[0], delta[1])])
        noisy = delta[None, :] + std[None, :] * self.rng.standard_normal((c.particles, 3))
        self.poses = compose(self.poses, noisy)

    def step(self, odom_pose: np.ndarray, ranges: np.ndarray) -> bool:
        """Process one odometry pose and scan; True when the scan triggered a filter update."""
        r, _ = check_scan(ranges, self.angles)
        odom_pose = np.asarray(odom_pose, dtype=float)
        if odom_pose.shape != (3,) or not np.all(np.isfinite(odom_pose)):
            raise ValueError(f"odometry pose must be finite (x, y, theta), got {odom_pose!r}")
        delta = relative_motion(self.odom, odom_pose)
        self.odom = odom_pose.copy()
        self.draw_motion(delta)
        self._lin += float(np.hypot(delta[0], delta[1]))
        self._ang += abs(float(delta[2]))
        if self._lin < self.cfg.linear_update and self._ang < self.cfg.angular_update:
            return False
        self._lin = self._ang = 0.0
        self.update(r)
        return True

    def update(self, r: np.ndarray) -> None:
        """Scan-match, weight, maybe resample, and register the scan (one gmapping update)."""
        c, g = self.cfg, self.grid
        use = np.zeros(len(r), dtype=bool)
        use[::c.lskip + 1] = True
        use &= (r < self.max_range - 1e-6) & (r <= self.usable_range)    # beams that returned
        ca, sa, rr = np.cos(self.angles[use]), np.sin(self.angles[use]), r[use]
        free = rr - g.resolution * np.sqrt(2.0)                           # gmapping's freeDelta
        match_particles(g.state, g.mean, g.origin[0], g.origin[1], g.resolution, self.poses,
                        rr * ca, rr * sa, free * ca, free * sa, c.sigma, c.lsigma, c.kernel_size,
                        c.lstep, c.astep, c.iterations, c.min_score, MOVES, self._lik)
        self.log_w += self._lik
        self.weight_sum += self._lik
        gain = 1.0 / (c.ogain * c.particles)
        w = np.exp(gain * (self.log_w - self.log_w.max()))
        self.weights = w / w.sum()
        self.neff = float(1.0 / np.sum(self.weights ** 2))
        if self.neff < c.resample_threshold * c.particles:
            idx = systematic_resample(self.weights, self.rng)
            self.poses = self.poses[idx]
            self.weight_sum = self.weight_sum[idx]
            g.take(idx)
            self.log_w[:] = 0.0
            self.weights[:] = 1.0 / c.particles
            self.resamples += 1
        self.updates += 1
        self._register(r)
        self._anchor, self._anchor_odom = self.poses[self.best].copy(), self.odom.copy()
