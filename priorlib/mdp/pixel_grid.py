"""Chapter 6's pixel grid-worlds (§6.5.1, Fig. 6.8, Eq. 6.13): steer a robot to a target cell, seen as an RGB image.

The thesis gives the three mazes (G6: 6×6, 4 actions; G14: 14×14, 8 actions; G5D: 5×5, 4 actions, a yellow
target and up to three visual distractors), 50×50 RGB observations, random spawns, and the reward of Eq. 6.13.
Everything else below is a decision of ours (spec ch06 §3.1 and §11 D4–D8):

* **Layout (D5).** An open N×N grid with no internal walls and a fixed target, by default the top-right cell
  (N−1, 0). Coordinates are ``(x, y)`` as in :mod:`priorlib.mdp.gridworld`: ``x`` is the column from the left,
  ``y`` the row from the top, so *up* decreases ``y``. The target is terminal.
* **Starts.** ``reset`` spawns the robot uniformly at random on any cell except the target, drawn from
  ``self.np_random``. ``reset(options={"cell": (x, y)})`` places it on a given non-target cell.
* **Actions (D6).** 4 = up, down, left, right (the order and vectors of ``gridworld.ACTIONS``/``MOVES``);
  8 = those, then up-left, up-right, down-left, down-right. Dynamics are deterministic. A move whose
  destination lies off the grid leaves the robot where it is (no per-axis clipping: a diagonal move along a
  border does *not* slide along it).
* **Reward (Eq. 6.13, D4), evaluated on the cell after the move s′.** ``r_reached`` (+1) if s′ is the target
  (the episode terminates, ``info["outcome"] = "reached"``), else ``−eta · d`` with η = 1 and
  d = Manhattan(s′, target) / 2(N−1) ∈ [0, 1] ("normalised over the number of cells of the maze";
  ``distance_norm="side"`` divides by N and ``"cells"`` by N² instead; the ordering of states is the same).
* **Episodes.** Truncated after ``max_steps`` steps (100 for G6 and G5D, 200 for G14) with
  ``info["outcome"] = "timeout"``. As in the navigation world, ``info["outcome"]`` is only present on the last
  step of an episode. ``info["cell"]`` is always the robot's (x, y) after the step (and after ``reset``).
* **Rendering (D8).** Integer cells of ``image_size // N`` pixels (8, 3 and 10 px for G6, G14, G5D at 50 px)
  inside a centred margin, on a black background; numpy masks, no resampling. The robot is a red triangle
  (apex up), the target a filled square in ``target_rgb`` (green; G5D's is yellow), the distractors filled
  circles in blue, magenta, cyan (cycled). Each shape keeps a margin of 10 % of its cell; a 3-px cell gives a
  5-px triangle, a 9-px square and a 5-px "plus" circle, all different. Draw order: distractors, target, robot
  (so the robot covers the target on the step that reaches it). At least 3 px per cell are required.
* **Distractors (D7).** ``distractors=k`` circles, each on a uniformly random cell at reset and making a random
  walk of one cell per step in the 4 cardinal directions (a move off the grid stays put). They are purely
  visual: no collision with the robot, the target or each other, and no effect on reward, dynamics or
  termination. They draw from their own generator, seeded at every reset by one draw from ``np_random``; that
  draw is made whatever ``k`` is, so the same seed and actions give the same robot cells, rewards and episode
  ends with and without distractors. G5D uses 3 in every RL episode; its SRL data are collected with
  ``distractors=0`` (the thesis's distractors are "unseen" by the representation).

:func:`grid_true_state` gives the true state (x, y, d) that :func:`priorlib.srl.data.collect_random` records
(names in ``GRID_STATE_NAMES``); :meth:`PixelGridEnv.cell_images` renders every cell once (without distractors)
for encoding caches and latent-grid metrics. The env is registered as ``priorlib/PixelGrid-v0``
(``gym.make(PIXEL_GRID_ID, size=14, actions=8)``); ``GRIDS`` holds the thesis's three mazes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

from priorlib.config import as_tuples, check_keywords
from priorlib.mdp.gridworld import ACTIONS, MOVES

#: The 8-action set: the 4 moves of ``gridworld.ACTIONS`` then the 4 diagonals.
ACTIONS8 = ACTIONS + ("up-left", "up-right", "down-left", "down-right")
MOVES8 = np.concatenate([MOVES, np.array([(-1, -1), (1, -1), (-1, 1), (1, 1)])])
DISTANCE_NORMS = ("max_manhattan", "side", "cells")
#: Distractor colours, cycled when there are more than three.
DISTRACTOR_RGB = ((0, 0, 255), (255, 0, 255), (0, 255, 255))
GRID_STATE_NAMES = ("x", "y", "target_distance")
SHAPE_MARGIN = 0.1   # share of a cell left empty around each shape
MIN_CELL_PX = 3      # below this the triangle, square and circle masks coincide

#: The thesis's three mazes (Fig. 6.8). G5D's SRL data are collected with ``distractors=0``.
GRIDS: dict[str, dict[str, Any]] = {
    "g6": dict(size=6, actions=4, max_steps=100),
    "g14": dict(size=14, actions=8, max_steps=200),
    "g5d": dict(size=5, actions=4, max_steps=100, distractors=3, target_rgb=(230, 200, 0)),
}


def _is_int(v: Any) -> bool:
    return isinstance(v, (int, np.integer)) and not isinstance(v, (bool, np.bool_))


def _rgb(name: str, v: Any) -> tuple[int, int, int]:
    try:
        t = tuple(v)
    except TypeError:
        t = ()
    if len(t) != 3 or not all(_is_int(c) and 0 <= c <= 255 for c in t):
        raise ValueError(f"{name} must be three integers in [0, 255], got {v!r}")
    if t == (0, 0, 0):
        raise ValueError(f"{name} {t} would be invisible on the black background")
    return tuple(int(c) for c in t)  # type: ignore[return-value]


@dataclass(frozen=True)
class PixelGridConfig:
    """Every knob of a pixel grid-world (defaults: G6 without distractors); invalid values raise ValueError."""

    size: int = 6                                   # N: the grid is N×N cells
    actions: int = 4                                # 4 (cardinal) or 8 (cardinal + diagonal)
    target: tuple[int, int] | None = None           # (x, y); None: the top-right cell (N−1, 0)
    distractors: int = 0                            # randomly walking circles (visual only)
    max_steps: int = 100
    r_reached: float = 1.0
    eta: float = 1.0
    distance_norm: str = "max_manhattan"            # d = Manhattan / 2(N−1) | / N ("side") | / N² ("cells")
    image_size: int = 50                            # observations are image_size × image_size × 3 uint8
    target_rgb: tuple[int, int, int] = (0, 200, 0)  # green; G5D's is yellow
    robot_rgb: tuple[int, int, int] = (255, 0, 0)

    @classmethod
    def from_kwargs(cls, **kwargs: Any) -> PixelGridConfig:
        """A config from keyword arguments; ValueError names unknown ones and impossible values."""
        check_keywords(cls, kwargs, "pixel grid")
        return cls(**as_tuples(kwargs, ("target", "target_rgb", "robot_rgb")))

    def __post_init__(self) -> None:
        if not _is_int(self.size) or self.size < 2:
            raise ValueError(f"size must be an integer >= 2, got {self.size!r}")
        if not _is_int(self.actions) or self.actions not in (4, 8):
            raise ValueError(f"actions must be 4 or 8, got {self.actions!r}")
        if self.target is not None:
            t = tuple(self.target) if isinstance(self.target, (tuple, list, np.ndarray)) else ()
            if len(t) != 2 or not all(_is_int(c) for c in t) or not all(0 <= c < self.size for c in t):
                raise ValueError(f"target must be a cell (x, y) of the {self.size}x{self.size} grid, "
                                 f"got {self.target!r}")
            object.__setattr__(self, "target", (int(t[0]), int(t[1])))
        if not _is_int(self.distractors) or self.distractors < 0:
            raise ValueError(f"distractors must be an integer >= 0, got {self.distractors!r}")
        if not _is_int(self.max_steps) or self.max_steps < 1:
            raise ValueError(f"max_steps must be an integer >= 1, got {self.max_steps!r}")
        for name in ("r_reached", "eta"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) or not math.isfinite(v):
                raise ValueError(f"{name} must be a finite number, got {v!r}")
        if self.eta < 0:
            raise ValueError(f"eta must be >= 0, got {self.eta!r}")
        if self.distance_norm not in DISTANCE_NORMS:
            raise ValueError(f"unknown distance_norm {self.distance_norm!r}; available: {', '.join(DISTANCE_NORMS)}")
        if not _is_int(self.image_size) or self.image_size < MIN_CELL_PX * self.size:
            raise ValueError(f"image_size must be an integer >= {MIN_CELL_PX} px per cell ({MIN_CELL_PX * self.size} "
                             f"for size {self.size}), got {self.image_size!r}")
        object.__setattr__(self, "target_rgb", _rgb("target_rgb", self.target_rgb))
        object.__setattr__(self, "robot_rgb", _rgb("robot_rgb", self.robot_rgb))

    @property
    def target_cell(self) -> tuple[int, int]:
        """The target (x, y), with None resolved to the top-right cell (N−1, 0)."""
        return (self.size - 1, 0) if self.target is None else self.target  # type: ignore[return-value]

    @property
    def distance_scale(self) -> float:
        """The divisor of the Manhattan distance in Eq. 6.13."""
        n = self.size
        return {"max_manhattan": 2.0 * (n - 1), "side": float(n), "cells": float(n * n)}[self.distance_norm]


def grid_config(name: str, **overrides: Any) -> PixelGridConfig:
    """The config of one of the thesis's mazes (``GRIDS``: g6, g14, g5d), with keyword overrides."""
    if name not in GRIDS:
        raise ValueError(f"unknown grid {name!r}; available: {', '.join(GRIDS)}")
    return PixelGridConfig.from_kwargs(**{**GRIDS[name], **overrides})


def _shape_masks(px: int) -> dict[str, np.ndarray]:
    """Boolean (px, px) masks of the triangle (apex up), the square and the circle, each inside a 10 % margin."""
    c = (np.arange(px) + 0.5) / px
    v, u = np.meshgrid(c, c, indexing="ij")      # v: down the rows, u: along the columns, both in (0, 1)
    m = SHAPE_MARGIN
    inside = (u >= m) & (u <= 1 - m) & (v >= m) & (v <= 1 - m)
    half_width = (v - m) / (1 - 2 * m) * (0.5 - m)
    return {"triangle": inside & (np.abs(u - 0.5) <= half_width + 1e-9),
            "square": inside,
            "circle": (u - 0.5) ** 2 + (v - 0.5) ** 2 <= (0.5 - m) ** 2 + 1e-9}


class PixelGridEnv(gym.Env):
    """A pixel grid-world (``priorlib/PixelGrid-v0``): Dict ``{"image": (H, W, 3) uint8}`` observations,
    ``Discrete(4 | 8)`` moves, the reward of Eq. 6.13; see the module docstring for every rule.

    Keyword arguments are the fields of :class:`PixelGridConfig` (or pass ``config=``). ``reset(seed=...,
    options={"cell": (x, y)})`` fixes the start cell.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(self, config: PixelGridConfig | None = None, render_mode: str | None = None, **kwargs: Any):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"unknown render_mode {render_mode!r}; available: rgb_array")
        if config is not None and kwargs:
            raise ValueError(f"pass either config or config keyword arguments, not both: {sorted(kwargs)}")
        self.cfg = config if config is not None else PixelGridConfig.from_kwargs(**kwargs)
        self.render_mode = render_mode
        n = self.cfg.size
        self.size = n
        self.target: tuple[int, int] = self.cfg.target_cell
        self.moves = (MOVES if self.cfg.actions == 4 else MOVES8).astype(np.int64)
        self.action_names = ACTIONS if self.cfg.actions == 4 else ACTIONS8
        self.cell_px = self.cfg.image_size // n
        self.offset = (self.cfg.image_size - self.cell_px * n) // 2
        self._masks = _shape_masks(self.cell_px)
        hw = self.cfg.image_size
        self.observation_space = gym.spaces.Dict({"image": gym.spaces.Box(0, 255, (hw, hw, 3), np.uint8)})
        self.action_space = gym.spaces.Discrete(self.cfg.actions)
        t = self.target[1] * n + self.target[0]
        self._starts = np.array([(i % n, i // n) for i in range(n * n) if i != t], dtype=np.int64)
        self.cell: tuple[int, int] = tuple(int(c) for c in self._starts[0])  # type: ignore[assignment]
        self.steps = 0
        self._distractors = np.zeros((self.cfg.distractors, 2), dtype=np.int64)
        self._distractor_rng = np.random.default_rng(0)
        self._image = self._draw(self.cell, self._distractors)

    # ------------------------------------------------------------------ geometry
    def inside(self, cell: Any) -> bool:
        """True when ``cell`` lies on the grid."""
        return 0 <= cell[0] < self.size and 0 <= cell[1] < self.size

    def distance(self, cell: Any) -> float:
        """Eq. 6.13's normalised distance d: Manhattan(cell, target) / ``cfg.distance_scale``."""
        return (abs(int(cell[0]) - self.target[0]) + abs(int(cell[1]) - self.target[1])) / self.cfg.distance_scale

    def optimal_steps(self, cell: Any) -> int | np.ndarray:
        """Fewest moves from ``cell`` (or an (M, 2) array of cells) to the target: Manhattan with 4 actions,
        Chebyshev with 8."""
        xy = np.asarray(cell, dtype=np.int64)
        d = np.abs(xy - np.asarray(self.target))
        steps = d.sum(axis=-1) if self.cfg.actions == 4 else d.max(axis=-1)
        return int(steps) if steps.ndim == 0 else steps

    def cell_slices(self, cell: Any) -> tuple[slice, slice]:
        """The (rows, columns) slices of ``cell``'s pixels in an observation image."""
        r0 = self.offset + int(cell[1]) * self.cell_px
        c0 = self.offset + int(cell[0]) * self.cell_px
        return slice(r0, r0 + self.cell_px), slice(c0, c0 + self.cell_px)

    @property
    def distractor_cells(self) -> np.ndarray:
        """(k, 2) cells (x, y) of the distractors."""
        return self._distractors.copy()

    # ------------------------------------------------------------------ rendering
    def _paint(self, img: np.ndarray, cell: Any, shape: str, rgb: tuple[int, int, int]) -> None:
        rows, cols = self.cell_slices(cell)
        img[rows, cols][self._masks[shape]] = rgb

    def _draw(self, robot: Any, distractors: np.ndarray) -> np.ndarray:
        hw = self.cfg.image_size
        img = np.zeros((hw, hw, 3), dtype=np.uint8)
        for i, d in enumerate(distractors):
            self._paint(img, d, "circle", DISTRACTOR_RGB[i % len(DISTRACTOR_RGB)])
        self._paint(img, self.target, "square", self.cfg.target_rgb)
        self._paint(img, robot, "triangle", self.cfg.robot_rgb)
        return img

    def cell_images(self) -> tuple[np.ndarray, np.ndarray]:
        """Every cell (target included) as ``cells`` (N², 2) (x, y), row by row from the top, and the
        ``images`` (N², H, W, 3) uint8 of the robot on that cell without distractors."""
        n = self.size
        cells = np.array([(x, y) for y in range(n) for x in range(n)], dtype=np.int64)
        none = np.zeros((0, 2), dtype=np.int64)
        return cells, np.stack([self._draw(c, none) for c in cells])

    def render(self) -> np.ndarray | None:
        """The current observation image (render_mode "rgb_array"), else None."""
        if self.render_mode != "rgb_array":
            return None
        return self._image.copy()

    # ------------------------------------------------------------------ episodes
    def _obs(self) -> dict[str, np.ndarray]:
        self._image = self._draw(self.cell, self._distractors)
        return {"image": self._image.copy()}

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Start an episode on a random non-target cell, or on ``options["cell"]``."""
        super().reset(seed=seed)
        options = options or {}
        unknown = set(options) - {"cell"}
        if unknown:
            raise ValueError(f"unknown reset option(s) {sorted(unknown)}; allowed: ['cell']")
        if "cell" in options:
            c = options["cell"]
            try:
                cell = tuple(c)
            except TypeError:
                cell = ()
            if len(cell) != 2 or not all(_is_int(v) for v in cell) or not self.inside(cell):
                raise ValueError(f"options['cell'] must be a cell (x, y) of the {self.size}x{self.size} grid, "
                                 f"got {c!r}")
            if tuple(map(int, cell)) == self.target:
                raise ValueError(f"options['cell'] {tuple(map(int, cell))} is the target")
            self.cell = (int(cell[0]), int(cell[1]))
        else:
            self.cell = tuple(int(v) for v in self._starts[self.np_random.integers(len(self._starts))])  # type: ignore
        # one draw whatever the number of distractors: the robot's episodes do not depend on it
        self._distractor_rng = np.random.default_rng(int(self.np_random.integers(2**63)))
        self._distractors = self._distractor_rng.integers(self.size, size=(self.cfg.distractors, 2))
        self.steps = 0
        return self._obs(), {"cell": self.cell}

    def step(self, action: Any):
        """Move (off-grid moves stay), walk the distractors, and return (obs, r, terminated, truncated, info)."""
        if isinstance(action, np.ndarray) and action.shape == () and np.issubdtype(action.dtype, np.integer):
            action = action.item()
        if not (_is_int(action) and 0 <= action < self.cfg.actions):
            raise ValueError(f"action must be an integer in [0, {self.cfg.actions}), got {action!r}")
        dx, dy = self.moves[int(action)]
        nxt = (self.cell[0] + int(dx), self.cell[1] + int(dy))
        if self.inside(nxt):
            self.cell = nxt
        if len(self._distractors):
            walked = self._distractors + MOVES[self._distractor_rng.integers(4, size=len(self._distractors))]
            ok = ((walked >= 0) & (walked < self.size)).all(axis=1)
            self._distractors = np.where(ok[:, None], walked, self._distractors)
        self.steps += 1
        terminated = self.cell == self.target
        reward = float(self.cfg.r_reached) if terminated else -float(self.cfg.eta) * self.distance(self.cell)
        truncated = not terminated and self.steps >= self.cfg.max_steps
        info: dict[str, Any] = {"cell": self.cell}
        if terminated:
            info["outcome"] = "reached"
        elif truncated:
            info["outcome"] = "timeout"
        return self._obs(), reward, terminated, truncated, info


def grid_true_state(env: gym.Env) -> np.ndarray:
    """A pixel grid's true state (x, y, d) of the robot, d the normalised target distance (``GRID_STATE_NAMES``),
    for ``collect_random(..., true_state=grid_true_state)``."""
    base = env.unwrapped
    if not isinstance(base, PixelGridEnv):
        raise TypeError(f"grid_true_state needs a PixelGridEnv, got {type(base).__name__}")
    x, y = base.cell
    return np.array([x, y, base.distance(base.cell)], dtype=np.float64)


PIXEL_GRID_ID = "priorlib/PixelGrid-v0"
if PIXEL_GRID_ID not in gym.registry:
    gym.register(id=PIXEL_GRID_ID, entry_point="priorlib.mdp.pixel_grid:PixelGridEnv")
