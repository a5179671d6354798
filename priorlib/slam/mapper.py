"""One mapping front end for three modes: RBPF SLAM, mapping with known poses, and mapping at dead-reckoning poses.

``rbpf`` is the thesis's gmapping; ``known_pose`` maps at the true pose every step, or at the
RBPF's update cadence (the fast mode for reward shaping when pose error is not the question); ``odometry`` maps at the noisy
odometry pose (the baseline that shows what SLAM buys). All three expose the same pose estimate,
grid, entropy, Eq. 8.13 sum (whole grid, and normalised over the map's interior) and completeness ζ
against the map's ground truth.

Update cadence. The RBPF changes its maps only at filter updates, once the odometry has travelled
``rbpf.linear_update`` metres or turned ``rbpf.angular_update`` radians (path length and summed
|Δθ| since the last update). With ``rbpf_cadence=True`` the ``known_pose`` and ``odometry`` modes
integrate a scan on the same trigger, computed from the same odometry poses (so on one drive
log both modes change their maps on the same steps); the first scan (:meth:`Mapper.reset`) is
always integrated, and the pose estimate still follows every step.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from priorlib.config import check_keywords
from priorlib.envs.maps import MapSpec
from priorlib.slam.grid import OccupancyGrid, cell_accuracy, check_scan, ground_truth
from priorlib.slam.rbpf import RBPF, RBPFConfig, relative_motion

MODES = ("rbpf", "known_pose", "odometry")


@dataclass(frozen=True)
class SlamConfig:
    """The mapping mode, the grid (Table 8.2: 5 cm cells, occupancy threshold 0.65) and the RBPF's parameters."""

    mode: str = "rbpf"
    resolution: float = 0.05
    occupancy_threshold: float = 0.65
    margin: float = 0.5                 # m of grid around the map
    usable_range: float | None = None   # gmapping maxUrange; None: the LiDAR's max range
    rbpf: RBPFConfig = field(default_factory=RBPFConfig)
    rbpf_cadence: bool = False          # known_pose / odometry: integrate only at the RBPF's update trigger

    def __post_init__(self):
        if self.mode not in MODES:
            raise ValueError(f"unknown SLAM mode {self.mode!r}; available: {', '.join(MODES)}")
        if not self.resolution > 0:
            raise ValueError(f"SLAM resolution must be > 0, got {self.resolution}")
        if not 0 < self.occupancy_threshold < 1:
            raise ValueError(f"occupancy_threshold must be in (0, 1), got {self.occupancy_threshold}")
        if self.usable_range is not None and not self.usable_range > 0:
            raise ValueError(f"usable_range must be > 0, got {self.usable_range}")

    @classmethod
    def from_kwargs(cls, **kwargs: Any) -> SlamConfig:
        """A config from flat keywords (RBPF fields included); ValueError names unknown ones."""
        rb = {f.name for f in dataclasses.fields(RBPFConfig)}
        check_keywords(cls, kwargs, "SLAM", extra=rb)
        rbpf = kwargs.pop("rbpf", None) or RBPFConfig(**{k: kwargs.pop(k) for k in list(kwargs) if k in rb})
        return cls(rbpf=rbpf, **kwargs)


class Mapper:
    """Builds a map of ``spec`` from scans at ``angles`` in one of :data:`MODES`; call :meth:`reset`, then :meth:`step`."""

    def __init__(self, cfg: SlamConfig, spec: MapSpec, angles: np.ndarray, max_range: float, seed: int = 0):
        self.cfg, self.spec = cfg, spec
        self.angles = np.ascontiguousarray(angles, dtype=float)
        self.max_range = float(max_range)
        self.usable_range = float(cfg.usable_range or max_range)
        particles = cfg.rbpf.particles if cfg.mode == "rbpf" else 1
        # like gmapping's growing map, the grid is never smaller than the sensor's range
        margin = max(cfg.margin, (self.max_range - min(spec.size)) / 2)
        self.grid = OccupancyGrid.for_map(spec, cfg.resolution, margin, particles, cfg.occupancy_threshold,
                                          sensor_range=self.max_range, match_fullness=cfg.rbpf.fullness)
        self.truth = ground_truth(spec, self.grid)
        self.grid.set_truth(self.truth)
        self.n_free = int(self.grid.free_mask.sum())
        self.n_interior = self.grid.interior_cells
        self.rbpf = RBPF(cfg.rbpf, self.grid, self.angles, self.max_range, self.usable_range, seed) \
            if cfg.mode == "rbpf" else None
        self._pose = np.zeros(3)
        self._odom = np.zeros(3)        # odometry pose of the last step (rbpf_cadence)
        self._lin = self._ang = 0.0     # odometry travelled / turned since the last integration (rbpf_cadence)
        self.updated = False

    def reseed(self, seed: Any) -> None:
        """Restart the filter's random stream (anything ``numpy.random.default_rng`` takes)."""
        if self.rbpf is not None:
            self.rbpf.rng = np.random.default_rng(seed)

    # ---- driving --------------------------------------------------------------------------------
    def reset(self, pose: np.ndarray, ranges: np.ndarray, odom_pose: np.ndarray | None = None) -> None:
        """Forget the map and start at ``pose`` (the map frame is the world frame) with a first scan."""
        pose = np.asarray(pose, dtype=float).copy()
        if self.rbpf is not None:
            self.rbpf.reset(pose, ranges, odom_pose)
        else:
            r, _ = check_scan(ranges, self.angles)
            self.grid.clear()
            self.grid.integrate(pose, r, self.angles, self.max_range, self.usable_range)
            self._odom = np.asarray(pose if odom_pose is None else odom_pose, dtype=float).copy()
            self._lin = self._ang = 0.0
        self._pose = pose
        self.updated = True

    def step(self, odom_pose: np.ndarray, ranges: np.ndarray, true_pose: np.ndarray | None = None) -> bool:
        """One odometry pose and scan (``true_pose`` is needed in known-pose mode); True if the map changed."""
        if self.rbpf is not None:
            self.updated = self.rbpf.step(odom_pose, ranges)
            return self.updated
        pose = true_pose if self.cfg.mode == "known_pose" else odom_pose
        if pose is None:
            raise ValueError("known_pose mapping needs the true pose (true_pose=...)")
        r, _ = check_scan(ranges, self.angles)
        self._pose = np.asarray(pose, dtype=float).copy()
        if self.cfg.rbpf_cadence:
            odom = np.asarray(odom_pose, dtype=float)
            if odom.shape != (3,) or not np.all(np.isfinite(odom)):
                raise ValueError(f"odometry pose must be finite (x, y, theta), got {odom_pose!r}")
            delta = relative_motion(self._odom, odom)
            self._odom = odom.copy()
            self._lin += float(np.hypot(delta[0], delta[1]))
            self._ang += abs(float(delta[2]))
            if self._lin < self.cfg.rbpf.linear_update and self._ang < self.cfg.rbpf.angular_update:
                self.updated = False
                return False
            self._lin = self._ang = 0.0
        self.grid.integrate(self._pose, r, self.angles, self.max_range, self.usable_range)
        self.updated = True
        return True

    # ---- reading --------------------------------------------------------------------------------
    @property
    def best(self) -> int:
        """The particle whose map and pose are reported (0 outside RBPF mode)."""
        return self.rbpf.best if self.rbpf is not None else 0

    @property
    def pose(self) -> np.ndarray:
        """Pose estimate (x, y, θ)."""
        return self.rbpf.pose if self.rbpf is not None else self._pose.copy()

    @property
    def entropy(self) -> float:
        """Binary map entropy (nats) of the reported map."""
        return float(self.grid.stats[self.best, 0])

    @property
    def entropy_8_13(self) -> float:
        """The thesis's Eq. 8.13 sum of the reported map (≤ 0)."""
        return float(self.grid.stats[self.best, 1])

    @property
    def entropy_8_13_interior(self) -> float:
        """r3_int: the Eq. 8.13 sum over the map's interior cells (truth not OUTSIDE) / their number (−½ ln 2 … 0)."""
        return float(self.grid.stats[self.best, 3] / self.n_interior)

    @property
    def completeness(self) -> float:
        """ζ: known fraction of the ground truth's free cells in the reported map."""
        return float(self.grid.stats[self.best, 2] / self.n_free)

    def classes(self) -> np.ndarray:
        """UNKNOWN / FREE / OCCUPIED raster of the reported map."""
        return self.grid.classes(self.best)

    def accuracy(self) -> dict[str, float]:
        """Cell agreement of the reported map with the ground truth."""
        return cell_accuracy(self.grid, self.truth, self.best)
