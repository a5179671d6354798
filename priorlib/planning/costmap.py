"""A costmap_2d-style cost raster from an occupancy class raster: lethal obstacles, inscribed radius, inflation.

Costs follow ROS costmap_2d: 254 on an obstacle, 253 within the robot's inscribed radius of one,
``252 · exp(−cost_scaling_factor · (d − inscribed))`` out to the inflation radius, 0 beyond, and
255 for unknown cells (``NO_INFORMATION``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import distance_transform_edt

from priorlib.envs.maps import FREE, OCCUPIED, OUTSIDE, MapSpec
from priorlib.slam.grid import UNKNOWN

LETHAL, INSCRIBED, NO_INFORMATION = 254, 253, 255


@dataclass(frozen=True)
class CostmapConfig:
    """Inflation parameters (ROS names): inscribed radius = the robot's footprint radius."""

    inscribed_radius: float = 0.21
    inflation_radius: float = 0.55
    cost_scaling_factor: float = 10.0

    def __post_init__(self):
        if not self.inscribed_radius > 0:
            raise ValueError(f"inscribed_radius must be > 0, got {self.inscribed_radius}")
        if self.inflation_radius < self.inscribed_radius:
            raise ValueError(f"inflation_radius ({self.inflation_radius}) must be >= inscribed_radius "
                             f"({self.inscribed_radius})")
        if self.cost_scaling_factor < 0:
            raise ValueError(f"cost_scaling_factor must be >= 0, got {self.cost_scaling_factor}")


@dataclass
class Costmap:
    """Costs (ny, nx) uint8 over a grid with ``origin`` and ``resolution`` (row iy ↔ y, column ix ↔ x)."""

    cost: np.ndarray
    origin: tuple[float, float]
    resolution: float
    clearance: np.ndarray | None = None   # m from each cell centre to the nearest obstacle surface (conservative)

    @classmethod
    def from_classes(cls, classes: np.ndarray, origin: tuple[float, float], resolution: float,
                     cfg: CostmapConfig) -> Costmap:
        """Inflate OCCUPIED cells of a class raster (UNKNOWN / FREE / OCCUPIED; OUTSIDE counts as occupied)."""
        if not resolution > 0:
            raise ValueError(f"costmap resolution must be > 0, got {resolution}")
        classes = np.asarray(classes)
        bad = np.setdiff1d(np.unique(classes), [UNKNOWN, FREE, OCCUPIED, OUTSIDE])
        if bad.size:
            raise ValueError(f"class raster holds unknown values {bad.tolist()}; allowed: -1, 0, 1")
        obstacle = (classes == OCCUPIED)
        if obstacle.any():
            d = distance_transform_edt(~obstacle) * resolution
        else:
            d = np.full(classes.shape, np.inf)
        cost = np.zeros(classes.shape, dtype=np.uint8)
        ring = (d > cfg.inscribed_radius) & (d <= cfg.inflation_radius)
        cost[ring] = np.floor(252 * np.exp(-cfg.cost_scaling_factor * (d[ring] - cfg.inscribed_radius))).astype(np.uint8)
        cost[d <= cfg.inscribed_radius] = INSCRIBED
        cost[obstacle] = LETHAL
        cost[(classes == UNKNOWN) & (cost < INSCRIBED)] = NO_INFORMATION
        # an obstacle cell's surface may lie half a diagonal from its centre
        clearance = np.maximum(0.0, d - resolution * np.sqrt(0.5)).astype(np.float64)
        clearance[obstacle] = 0.0
        return cls(cost, origin, resolution, clearance)

    @property
    def shape(self) -> tuple[int, int]:
        return self.cost.shape

    def cell_of(self, xy: np.ndarray) -> np.ndarray:
        """(iy, ix) cells of (x, y) points, clipped to the grid."""
        xy = np.atleast_2d(np.asarray(xy, dtype=float))
        ix = np.clip(np.floor((xy[:, 0] - self.origin[0]) / self.resolution).astype(int), 0, self.shape[1] - 1)
        iy = np.clip(np.floor((xy[:, 1] - self.origin[1]) / self.resolution).astype(int), 0, self.shape[0] - 1)
        return np.column_stack([iy, ix])

    def without_unknown(self) -> Costmap:
        """The same costmap with unknown cells free (a local costmap that does not track unknown space)."""
        return Costmap(np.where(self.cost == NO_INFORMATION, 0, self.cost).astype(np.uint8), self.origin,
                       self.resolution, self.clearance)

    def centre_of(self, cells: np.ndarray) -> np.ndarray:
        """(x, y) centres of (iy, ix) cells."""
        c = np.atleast_2d(cells)
        return np.column_stack([self.origin[0] + (c[:, 1] + 0.5) * self.resolution,
                                self.origin[1] + (c[:, 0] + 0.5) * self.resolution])

    def cost_at(self, xy: np.ndarray) -> np.ndarray:
        """Cost of the cells under (x, y) points; points off the grid are LETHAL."""
        xy = np.atleast_2d(np.asarray(xy, dtype=float))
        ix = np.floor((xy[:, 0] - self.origin[0]) / self.resolution).astype(int)
        iy = np.floor((xy[:, 1] - self.origin[1]) / self.resolution).astype(int)
        ok = (ix >= 0) & (iy >= 0) & (ix < self.shape[1]) & (iy < self.shape[0])
        out = np.full(len(xy), LETHAL, dtype=np.uint8)
        out[ok] = self.cost[iy[ok], ix[ok]]
        return out


SAFETY_MARGIN = 0.03   # m of clearance beyond the footprint that planners keep


def inscribed_radius(robot_radius: float, resolution: float) -> float:
    """Cell-centre distance that keeps the footprint ``SAFETY_MARGIN`` from an obstacle whose surface may lie
    half a cell diagonal from its raster cell's centre."""
    return robot_radius + SAFETY_MARGIN + resolution * float(np.sqrt(0.5))


def known_map_costmap(spec: MapSpec, robot_radius: float, resolution: float = 0.05, margin: float = 0.5,
                      inflation_radius: float | None = None) -> Costmap:
    """The costmap of a map known beforehand (move_base's static layer), in the SLAM grid's frame.

    The inscribed radius is :func:`inscribed_radius`."""
    from priorlib.slam.grid import OccupancyGrid, ground_truth

    grid = OccupancyGrid.for_map(spec, resolution, margin)
    truth = ground_truth(spec, grid)
    inscribed = inscribed_radius(robot_radius, resolution)
    cfg = CostmapConfig(inscribed, max(inscribed, inflation_radius or inscribed + 0.3))
    return Costmap.from_classes(np.where(truth == OUTSIDE, OCCUPIED, truth), grid.origin, resolution, cfg)
