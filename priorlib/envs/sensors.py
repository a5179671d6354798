"""The robot's sensors in the 2-D world: a planar LiDAR and an RGB camera, both by ray casting."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from priorlib.envs import raycast
from priorlib.envs.maps import Geometry


@dataclass(frozen=True)
class LidarConfig:
    """A planar LiDAR. With a 360° FOV beam i points at i·2π/B from the heading (counter-clockwise, like
    ROS's LDS-01); with a smaller FOV the B beams span [-FOV/2, +FOV/2] end to end. Readings are clipped
    to [min_range, max_range] after Gaussian noise."""

    beams: int = 100
    fov_deg: float = 360.0
    min_range: float = 0.12
    max_range: float = 3.5
    noise_std: float = 0.0

    def __post_init__(self):
        if self.beams < 1:
            raise ValueError(f"lidar beams must be >= 1, got {self.beams}")
        if not 0 < self.fov_deg <= 360:
            raise ValueError(f"lidar fov_deg must be in (0, 360], got {self.fov_deg}")
        if not 0 <= self.min_range < self.max_range:
            raise ValueError(f"lidar needs 0 <= min_range < max_range, got {self.min_range}, {self.max_range}")
        if self.noise_std < 0:
            raise ValueError(f"lidar noise_std must be >= 0, got {self.noise_std}")

    @property
    def angles(self) -> np.ndarray:
        """Beam angles relative to the heading (rad)."""
        return _beam_angles(self.beams, self.fov_deg)


@lru_cache(maxsize=32)
def _beam_angles(beams: int, fov_deg: float) -> np.ndarray:
    if fov_deg >= 360.0:
        out = np.arange(beams) * (2 * np.pi / beams)
    else:
        half = np.deg2rad(fov_deg) / 2
        out = np.linspace(-half, half, beams) if beams > 1 else np.zeros(1)
    out.setflags(write=False)
    return out


def lidar_scan(geom: Geometry, poses: np.ndarray, cfg: LidarConfig, rng: np.random.Generator | None = None
               ) -> np.ndarray:
    """Ranges (N, beams) float32 of the LiDAR at each pose row (x, y, θ)."""
    poses = np.ascontiguousarray(np.atleast_2d(poses), dtype=float)
    if cfg.noise_std == 0:
        out = np.empty((len(poses), cfg.beams), dtype=np.float32)
        raycast.scan_clipped(poses, cfg.angles, geom.segs, geom.circles, float(cfg.min_range), float(cfg.max_range),
                             out)
        return out
    dist = np.empty((len(poses), cfg.beams))
    raycast.scan(poses, cfg.angles, geom.segs, geom.circles, float(cfg.max_range), dist)
    if cfg.noise_std > 0:
        if rng is None:
            raise ValueError("lidar noise_std > 0 needs an rng")
        dist += cfg.noise_std * rng.standard_normal(dist.shape)
    return np.clip(dist, cfg.min_range, cfg.max_range).astype(np.float32)


@dataclass(frozen=True)
class CameraConfig:
    """A forward pinhole RGB camera rendered by per-column ray casting (W columns, H rows, horizontal FOV)."""

    width: int = 32
    height: int = 24
    fov_deg: float = 60.0
    max_distance: float = 20.0
    shade: float = 0.15               # brightness falls as 1 / (1 + shade · distance)
    floor_rgb: tuple[int, int, int] = (90, 90, 90)
    ceiling_rgb: tuple[int, int, int] = (200, 200, 210)

    def __post_init__(self):
        if self.width < 1 or self.height < 1:
            raise ValueError(f"camera width and height must be >= 1, got {self.width}x{self.height}")
        if not 0 < self.fov_deg < 180:
            raise ValueError(f"camera fov_deg must be in (0, 180), got {self.fov_deg}")

    @property
    def column_angles(self) -> np.ndarray:
        """Angle of each column's ray relative to the heading; column 0 is the leftmost (positive)."""
        f = (self.width / 2) / np.tan(np.deg2rad(self.fov_deg) / 2)
        u = (np.arange(self.width) + 0.5) - self.width / 2
        return -np.arctan2(u, f)

    @property
    def row_tangents(self) -> np.ndarray:
        """tan(elevation) of each row's ray (square pixels); row 0 is the top."""
        f = (self.width / 2) / np.tan(np.deg2rad(self.fov_deg) / 2)
        v = (np.arange(self.height) + 0.5) - self.height / 2
        return -v / f


def render_camera(geom: Geometry, poses: np.ndarray, cfg: CameraConfig, camera_height: float,
                  extra: np.ndarray | None = None, extra_h: np.ndarray | None = None,
                  extra_rgb: np.ndarray | None = None, light: float = 1.0) -> np.ndarray:
    """Images (N, H, W, 3) uint8 seen from each pose; ``extra`` (N, E, 3) are per-robot circles
    (targets, distractors) with heights (N, E) and colours (N, E, 3); light in [0, 1] scales all colours."""
    poses = np.atleast_2d(poses)
    n = len(poses)
    if not 0 <= light <= 1:
        raise ValueError(f"light must be in [0, 1], got {light}")
    if extra is None:
        extra, extra_h, extra_rgb = np.zeros((n, 0, 3)), np.zeros((n, 0)), np.zeros((n, 0, 3))
    out = np.empty((n, cfg.height, cfg.width, 3), dtype=np.uint8)
    raycast.render_columns(
        np.ascontiguousarray(poses[:, 0]), np.ascontiguousarray(poses[:, 1]), np.ascontiguousarray(poses[:, 2]),
        cfg.column_angles, cfg.row_tangents, float(camera_height),
        geom.segs, geom.seg_h, geom.seg_rgb, geom.circles, geom.circ_h, geom.circ_rgb,
        np.ascontiguousarray(extra, dtype=float), np.ascontiguousarray(extra_h, dtype=float),
        np.ascontiguousarray(extra_rgb, dtype=float), np.asarray(cfg.floor_rgb, dtype=float),
        np.asarray(cfg.ceiling_rgb, dtype=float), float(light), float(cfg.shade), float(cfg.max_distance), out)
    return out
