"""Target reaching for N robots: configuration, episode sampling, actions, observations, outcomes, rewards.

One :class:`NavTask` drives either the 2-D world (any number of robots) or the pybullet twin (one
robot); the Gymnasium env and the batched VecEnv are thin shells around it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from gymnasium import spaces

from priorlib.config import check_keywords
from priorlib.envs.maps import MapSpec, hex_rgb, load_map
from priorlib.envs import motion
from priorlib.envs.distractors import DISTRACTOR_HEIGHT, DISTRACTOR_RADIUS, DISTRACTOR_RGB
from priorlib.envs.robots import OdometryNoise, RobotProfile, robot_profile, wrap_angle
from priorlib.envs.sensors import CameraConfig, LidarConfig
from priorlib.envs.world2d import World2D
from priorlib.rewards.navigation import NavigationReward, ObstacleAwareness, RewardInputs, WeightedSum, make_reward

# discrete commands as fractions of (v_max, ω_max)
ACTION_SETS: dict[str, np.ndarray] = {
    "discrete3": np.array([[1.0, 0.0], [0.0, 1.0], [0.0, -1.0]]),            # forward, turn left, turn right
    "discrete8": np.array([[1.0, 0.0], [0.5, 0.0], [0.5, 0.5], [0.5, -0.5],    # fast, slow, curve left/right,
                           [0.25, 1.0], [0.25, -1.0], [0.0, 1.0], [0.0, -1.0]]),  # sharp left/right, spin left/right
}
ACTION_KINDS = ("discrete3", "discrete8", "continuous")
OBS_KEYS = ("lidar", "camera", "pose", "target", "target_rel", "prev_action")
OUTCOMES = ("running", "reached", "crashed", "timeout")
BACKENDS = ("2d", "pybullet")


@dataclass(frozen=True)
class NavConfig:
    """Every knob of a target-reaching task (defaults: TurtleBot3 in ``square``, 100-beam LiDAR, no camera)."""

    map: str | MapSpec = "square"           # a shipped / procedural map's name, a map JSON file's path, or a MapSpec
    robot: str = "turtlebot3_waffle_pi"
    actions: str = "discrete3"
    backend: str = "2d"
    obs_keys: tuple[str, ...] = ("lidar", "pose", "target", "target_rel", "prev_action")
    lidar_beams: int = 100
    lidar_fov_deg: float = 360.0
    lidar_noise: float = 0.0
    lidar_min_range: float | None = None   # None: the robot's stock LiDAR
    lidar_max_range: float | None = None
    camera: bool = False
    camera_width: int = 32
    camera_height: int = 24
    camera_fov_deg: float = 60.0
    light: float = 1.0
    light_schedule: tuple[tuple[int, int, float], ...] = ()   # (t0, t1, light): observations at episode steps
    #                                                            t0 <= t < t1 see that light (lights off, then on)
    visible_target: bool = True
    target_radius: float = 0.1
    target_height: float = 0.3
    target_colour: str = "#8000c0"          # purple, as in Fig. 6.9
    distractors: int = 0                    # moving cylinders only the camera sees
    reward: Any = "distance_difference"
    max_steps: int = 400
    d_min: float = 0.3
    target_terminates: bool = True          # False: reaching the target neither pays nor ends (exploration)
    crash_range: float | None = None        # a LiDAR reading at or below this (m) is a crash too (ch. 9's z_min);
    #                                         None: footprint contact only
    min_target_distance: float = 1.0
    max_target_distance: float | None = None  # targets at most this far from the start (None: anywhere)
    start_clearance: float = 0.1            # extra clearance beyond the footprint radius when sampling starts
    map_starts: bool = False                # sample starts / targets from the map's fixed sets when it has them
    fixed_start: tuple[float, float, float] | None = None   # every episode starts here (x, y, θ) unless a reset
    #                                                           option gives a start (ch. 9's fixed-start training)
    map_targets: bool = False
    map_target_ids: tuple[int, ...] = ()    # draw targets only among these of the map's targets (sets map_targets)
    actuation_noise: tuple[float, float] = (0.0, 0.0)   # std of executed (v, ω) as fractions of the command
    odometry_noise: OdometryNoise = field(default_factory=OdometryNoise)
    moving_obstacle: bool = False           # pybullet twin only: a box sliding across the room
    obstacle_on_path_at: int | None = None  # pybullet twin, moving_obstacle: the box stays out of the room until this
    #                                         episode step, then appears across the robot–target segment (Ch. 5)
    wheel_friction: float = 0.9             # pybullet twin only: wheel-floor friction coefficient (lower: more slip)

    @classmethod
    def from_kwargs(cls, **kwargs: Any) -> NavConfig:
        """A config from keyword arguments; ValueError names unknown ones and impossible values."""
        check_keywords(cls, kwargs, "navigation")
        for name in ("obs_keys", "map_target_ids"):
            if name in kwargs:
                kwargs[name] = tuple(kwargs[name])
        if kwargs.get("fixed_start") is not None:
            kwargs["fixed_start"] = tuple(float(v) for v in kwargs["fixed_start"])
        if "light_schedule" in kwargs:
            kwargs["light_schedule"] = tuple(tuple(item) for item in kwargs["light_schedule"])
        if isinstance(kwargs.get("odometry_noise"), (tuple, list)):
            kwargs["odometry_noise"] = OdometryNoise(*kwargs["odometry_noise"])
        cfg = cls(**kwargs)
        cfg.validate()
        return cfg

    def validate(self) -> None:
        """Raise ValueError naming the first impossible value."""
        if self.actions not in ACTION_KINDS:
            raise ValueError(f"unknown actions {self.actions!r}; available: {', '.join(ACTION_KINDS)}")
        if self.backend not in BACKENDS:
            raise ValueError(f"unknown backend {self.backend!r}; available: {', '.join(BACKENDS)}")
        bad = [k for k in self.obs_keys if k not in OBS_KEYS]
        if bad or not self.obs_keys:
            raise ValueError(f"unknown obs_keys {bad}; available: {', '.join(OBS_KEYS)}")
        if "camera" in self.obs_keys and not self.camera:
            raise ValueError("obs_keys has 'camera' but camera=False")
        for name in ("max_steps", "lidar_beams"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be >= 1, got {getattr(self, name)}")
        for name in ("d_min", "target_radius", "target_height"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")
        if not 0 <= self.light <= 1:
            raise ValueError(f"light must be in [0, 1], got {self.light}")
        for item in self.light_schedule:
            if len(item) != 3 or not (0 <= item[0] < item[1]) or not 0 <= item[2] <= 1:
                raise ValueError(f"light_schedule entries are (t0, t1, light) with 0 <= t0 < t1 and light in [0, 1], "
                                 f"got {item!r}")
        if self.light_schedule and not self.camera:
            raise ValueError("light_schedule needs camera=True (only the camera sees the light)")
        if self.distractors < 0:
            raise ValueError(f"distractors must be >= 0, got {self.distractors}")
        if self.max_target_distance is not None and not self.max_target_distance > self.min_target_distance:
            raise ValueError(f"max_target_distance must be > min_target_distance ({self.min_target_distance}), "
                             f"got {self.max_target_distance}")
        if self.obstacle_on_path_at is not None:
            if self.obstacle_on_path_at < 1:
                raise ValueError(f"obstacle_on_path_at must be >= 1, got {self.obstacle_on_path_at}")
            if not self.moving_obstacle or self.backend != "pybullet":
                raise ValueError("obstacle_on_path_at needs moving_obstacle=True and the pybullet backend "
                                 "(the 2-D world has no moving obstacles)")
        if self.crash_range is not None and not self.crash_range > 0:
            raise ValueError(f"crash_range must be > 0 (m) or None, got {self.crash_range}")
        if not self.wheel_friction > 0:
            raise ValueError(f"wheel_friction must be > 0, got {self.wheel_friction}")
        if min(self.actuation_noise) < 0:
            raise ValueError(f"actuation_noise must be >= 0, got {self.actuation_noise}")
        hex_rgb(self.target_colour)
        make_reward(self.reward)
        robot_profile(self.robot)
        spec = load_map(self.map)
        if self.map_target_ids:
            n = len(spec.targets)
            bad = [i for i in self.map_target_ids if not (isinstance(i, (int, np.integer)) and 0 <= i < n)]
            if bad or len(set(self.map_target_ids)) != len(self.map_target_ids):
                raise ValueError(f"map_target_ids {self.map_target_ids} must be distinct indices of map "
                                 f"{spec.name!r}'s {n} target(s) (0..{n - 1}), bad: {bad}")

    def light_at(self, steps: np.ndarray) -> np.ndarray:
        """The light each observation sees at episode steps ``steps`` (``light`` unless the schedule says)."""
        steps = np.asarray(steps)
        out = np.full(steps.shape, float(self.light))
        for t0, t1, value in self.light_schedule:
            out[(steps >= t0) & (steps < t1)] = value
        return out

    # ---- derived pieces -------------------------------------------------------------------------
    @property
    def robot_profile(self) -> RobotProfile:
        return robot_profile(self.robot)

    @property
    def map_spec(self) -> MapSpec:
        return load_map(self.map)

    @property
    def lidar(self) -> LidarConfig:
        lo, hi = self.robot_profile.lidar_range
        return LidarConfig(self.lidar_beams, self.lidar_fov_deg,
                           lo if self.lidar_min_range is None else self.lidar_min_range,
                           hi if self.lidar_max_range is None else self.lidar_max_range, self.lidar_noise)

    @property
    def camera_cfg(self) -> CameraConfig:
        return CameraConfig(self.camera_width, self.camera_height, self.camera_fov_deg)


def observation_space(cfg: NavConfig) -> spaces.Dict:
    """The Dict observation space of a task."""
    w, h = cfg.map_spec.size
    diag = float(np.hypot(w, h))
    lid = cfg.lidar
    all_spaces = {
        "lidar": spaces.Box(lid.min_range, lid.max_range, (lid.beams,), np.float32),
        "camera": spaces.Box(0, 255, (cfg.camera_height, cfg.camera_width, 3), np.uint8),
        "pose": spaces.Box(np.array([0, 0, -np.pi], np.float32), np.array([w, h, np.pi], np.float32), dtype=np.float32),
        "target": spaces.Box(np.zeros(2, np.float32), np.array([w, h], np.float32), dtype=np.float32),
        "target_rel": spaces.Box(-diag, diag, (2,), np.float32),
        "prev_action": spaces.Box(np.array([0, -1], np.float32), np.array([1, 1], np.float32), dtype=np.float32),
    }
    return spaces.Dict({k: all_spaces[k] for k in cfg.obs_keys})


def action_space(cfg: NavConfig) -> spaces.Space:
    """Discrete(3) / Discrete(8), or Box: v ∈ [0, 1], ω ∈ [−1, 1] (fractions of the robot's limits)."""
    if cfg.actions == "continuous":
        return spaces.Box(np.array([0.0, -1.0], np.float32), np.array([1.0, 1.0], np.float32), dtype=np.float32)
    return spaces.Discrete(len(ACTION_SETS[cfg.actions]))


def _fmt(values: np.ndarray) -> str:
    return "(" + ", ".join(f"{float(v):g}" for v in values) + ")"


class NavTask:
    """Episodes of target reaching for every robot of a world."""

    def __init__(self, cfg: NavConfig, n: int = 1):
        cfg.validate()
        self.cfg = cfg
        self.spec = cfg.map_spec
        self.robot = cfg.robot_profile
        self.reward_fn: NavigationReward = make_reward(cfg.reward)
        self.lidar_cfg = cfg.lidar
        self.camera_cfg = cfg.camera_cfg
        if cfg.backend == "2d":
            self.world = World2D(self.spec, self.robot, n)
        else:
            if n != 1:
                raise ValueError(f"the pybullet twin runs one robot per env, got n={n}")
            from priorlib.envs.bullet_twin import BulletWorld   # lazy: pybullet loads only when the twin is asked for
            self.world = BulletWorld(self.spec, self.robot, cfg, wheel_friction=cfg.wheel_friction)
        self.n = n
        self.obs_space = observation_space(cfg)
        self.act_space = action_space(cfg)
        self.target = np.zeros((n, 2))
        self.steps = np.zeros(n, dtype=np.int64)
        self.prev_action = np.zeros((n, 2))
        self.d_prev = np.zeros(n)
        self.odom_pose = np.zeros((n, 3))
        self.odom_increment = np.zeros((n, 3))
        self.distractor_ab = np.zeros((n, cfg.distractors, 4))
        self.distractor_phase = np.zeros((n, cfg.distractors))
        self._target_rgb = np.asarray(hex_rgb(cfg.target_colour), dtype=float)
        self._need_lidar = "lidar" in cfg.obs_keys or isinstance(self.reward_fn, (ObstacleAwareness, WeightedSum)) \
            or cfg.crash_range is not None
        self.last_scan: np.ndarray | None = None
        if cfg.fixed_start is not None:
            self.check_start(cfg.fixed_start)      # ValueError names a fixed start off the floor or in a wall

    # ---- episodes -------------------------------------------------------------------------------
    def check_start(self, start: Any) -> np.ndarray:
        """A start pose (x, y, θ) as an array; ValueError if it lies off the floor or the footprint touches geometry."""
        p = np.asarray(start, dtype=float).ravel()
        if p.shape != (3,) or not np.all(np.isfinite(p)):
            raise ValueError(f"start pose must be finite (x, y, theta), got {start!r}")
        if not self.spec.inside(p[None, :2])[0]:
            raise ValueError(f"start pose {_fmt(p)} is outside the floor of map {self.spec.name!r}")
        c = self.spec.geometry.clearance(p[None, :2])[0]
        if c < self.robot.radius:
            raise ValueError(f"start pose {_fmt(p)} is inside a wall or obstacle of map {self.spec.name!r}: "
                             f"clearance {c:.3f} m < robot radius {self.robot.radius} m")
        p[2] = wrap_angle(p[2])
        return p

    def check_target(self, target: Any) -> np.ndarray:
        """A target (x, y); ValueError if it is off the floor or inside geometry."""
        t = np.asarray(target, dtype=float).ravel()
        if t.shape != (2,) or not np.all(np.isfinite(t)):
            raise ValueError(f"target must be finite (x, y), got {target!r}")
        if not self.spec.inside(t[None])[0] or self.spec.geometry.clearance(t[None])[0] < self.cfg.target_radius:
            raise ValueError(f"target {_fmt(t)} is outside the floor or inside a wall/obstacle of map {self.spec.name!r}")
        return t

    def sample_episode(self, rng: np.random.Generator, start: np.ndarray | None = None,
                       target: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """A (start pose, target) pair for one robot: the ones given, the rest drawn (a target at least
        ``min_target_distance`` from the start where the map allows)."""
        if start is None and self.cfg.fixed_start is not None:
            start = np.asarray(self.cfg.fixed_start, dtype=float)
        if start is None and self.cfg.map_starts and self.spec.starts:
            start = np.asarray(self.spec.starts[int(rng.integers(len(self.spec.starts)))], dtype=float)
        elif start is None:
            xy = self.spec.sample_free(rng, 1, self.robot.radius + self.cfg.start_clearance)[0]
            start = np.array([xy[0], xy[1], rng.uniform(-np.pi, np.pi)])
        if target is not None:
            return start, target
        ids = self.cfg.map_target_ids
        if ids:
            return start, np.asarray(self.spec.targets[ids[int(rng.integers(len(ids)))]], dtype=float)
        if self.cfg.map_targets and self.spec.targets:
            return start, np.asarray(self.spec.targets[int(rng.integers(len(self.spec.targets)))], dtype=float)
        cand = self.spec.sample_free(rng, 32, max(self.cfg.target_radius, self.robot.radius))
        dist = np.hypot(*(cand - start[:2]).T)
        lo = self.cfg.min_target_distance
        hi = np.inf if self.cfg.max_target_distance is None else self.cfg.max_target_distance
        ok = np.flatnonzero((dist >= lo) & (dist <= hi))
        if ok.size:
            return start, cand[ok[0]]
        outside = np.maximum(lo - dist, 0) + np.maximum(dist - hi, 0)
        return start, cand[int(np.argmin(outside))]                 # the candidate nearest the allowed interval

    def reset(self, idx: np.ndarray, rng: np.random.Generator, options: dict[str, Any] | None = None) -> None:
        """Start new episodes for robots ``idx`` (options 'start' / 'target' fix them, for a single robot)."""
        options = dict(options or {})
        unknown = sorted(set(options) - {"start", "target"})
        if unknown:
            raise ValueError(f"unknown reset option(s) {', '.join(unknown)}; allowed: start, target")
        fixed_start = None if options.get("start") is None else self.check_start(options["start"])
        fixed_target = None if options.get("target") is None else self.check_target(options["target"])
        for i in np.atleast_1d(idx):
            start, target = self.sample_episode(rng, fixed_start, fixed_target)
            self.world.set_pose(np.array([i]), start[None])
            if hasattr(self.world, "reset_dynamic"):
                self.world.reset_dynamic(rng, np.vstack([start[:2], target]))
            self.target[i] = target
            self.odom_pose[i] = start
            self.steps[i] = 0
            self.prev_action[i] = 0.0
            if self.cfg.distractors:
                ab = self.spec.sample_free(rng, 2 * self.cfg.distractors, 0.3).reshape(self.cfg.distractors, 4)
                self.distractor_ab[i] = ab
                self.distractor_phase[i] = rng.uniform(0, 2 * np.pi, self.cfg.distractors)
        self.d_prev = np.hypot(*(self.world.pose[:, :2] - self.target).T)

    # ---- actions --------------------------------------------------------------------------------
    def commands(self, actions: np.ndarray) -> np.ndarray:
        """(n, 2) command fractions (v/v_max, ω/ω_max) from actions; ValueError names an out-of-range action."""
        if self.cfg.actions == "continuous":
            a = np.asarray(actions, dtype=float).reshape(self.n, 2)
            if not (a[:, 0].min() >= 0 and a[:, 0].max() <= 1 and np.abs(a[:, 1]).max() <= 1):
                raise ValueError(f"action {a.tolist()} out of range: v must be in [0, 1] and omega in [-1, 1]")
            return a
        table = ACTION_SETS[self.cfg.actions]
        a = np.asarray(actions)
        if self.n == 1 and a.size == 1 and a.dtype.kind in "iu":     # the single-env fast path
            ai = int(a.reshape(-1)[0])
            if not 0 <= ai < len(table):
                raise ValueError(f"action [{ai}] out of range: must be an integer in [0, {len(table)})")
            return table[ai][None].copy()
        a = a.reshape(self.n)
        if a.dtype.kind not in "iu" or a.min() < 0 or a.max() >= len(table):
            raise ValueError(f"action {a.tolist()} out of range: must be an integer in [0, {len(table)})")
        return table[a]

    # ---- stepping -------------------------------------------------------------------------------
    def step(self, actions: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
        """Advance every robot one control step; returns reward, terminated, truncated and outcomes."""
        cmd = self.commands(actions)
        v = cmd[:, 0] * self.robot.v_max
        w = cmd[:, 1] * self.robot.w_max
        sv, sw = self.cfg.actuation_noise
        if sv or sw:
            e = rng.standard_normal((self.n, 2))
            v = v * (1 + sv * e[:, 0])
            w = w * (1 + sw * e[:, 1])
        before = self.world.pose.copy()
        crashed = self.world.move(v, w)
        after = self.world.pose
        on = self.cfg.odometry_noise
        motion.odometry(before, after, self.odom_pose, on.srr, on.srt, on.str_, on.stt,
                        rng.standard_normal((self.n, 3)), self.odom_increment)
        self.steps += 1
        self.prev_action = cmd
        if self.cfg.obstacle_on_path_at is not None and self.steps[0] == self.cfg.obstacle_on_path_at:
            self.world.place_moving_across(after[0, :2], self.target[0])
        self.last_scan = self.world.scan(self.lidar_cfg, rng) if self._need_lidar else None
        min_range = self.last_scan.min(axis=1) if self.last_scan is not None else np.full(self.n, np.inf)
        if self.cfg.crash_range is not None:
            crashed = crashed | (min_range <= self.cfg.crash_range)
        d, heading = np.empty(self.n), np.empty(self.n)
        motion.target_geometry(after, self.target, d, heading)
        reached = (d <= self.cfg.d_min) & ~crashed & self.cfg.target_terminates
        timeout = (self.steps >= self.cfg.max_steps) & ~reached & ~crashed
        inp = RewardInputs(d=d, d_prev=self.d_prev, heading=heading, min_range=min_range,
                           reached=reached, crashed=crashed, timeout=timeout)
        reward = self.reward_fn(inp)
        self.d_prev = d
        terminated = reached | crashed
        outcomes = ["reached" if r else "crashed" if c else "timeout" if t else "running"
                    for r, c, t in zip(reached, crashed, timeout)]
        return reward, terminated, timeout, outcomes

    # ---- observations ---------------------------------------------------------------------------
    def _extras(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        n, k = self.n, self.cfg.distractors
        items, hgt, rgb = [], [], []
        if self.cfg.visible_target:
            items.append(np.column_stack([self.target, np.full(n, self.cfg.target_radius)])[:, None, :])
            hgt.append(np.full((n, 1), self.cfg.target_height))
            rgb.append(np.broadcast_to(self._target_rgb, (n, 1, 3)))
        if k:
            ab = self.distractor_ab
            s = 0.5 - 0.5 * np.cos(self.distractor_phase + 0.2 * self.steps[:, None])
            xy = ab[..., :2] + s[..., None] * (ab[..., 2:] - ab[..., :2])
            items.append(np.concatenate([xy, np.full((n, k, 1), DISTRACTOR_RADIUS)], axis=2))
            hgt.append(np.full((n, k), DISTRACTOR_HEIGHT))
            rgb.append(np.broadcast_to(np.asarray(DISTRACTOR_RGB, dtype=float), (n, k, 3)))
        if not items:
            return np.zeros((n, 0, 3)), np.zeros((n, 0)), np.zeros((n, 0, 3))
        return np.concatenate(items, axis=1), np.concatenate(hgt, axis=1), np.concatenate(rgb, axis=1)

    def observe(self, rng: np.random.Generator, idx: np.ndarray | None = None) -> dict[str, np.ndarray]:
        """Batched observation dict for all robots (reusing the step's scan) or freshly for rows ``idx``."""
        keys = self.cfg.obs_keys
        rows = slice(None) if idx is None else np.asarray(idx)
        pose = self.world.pose[rows]
        obs: dict[str, np.ndarray] = {}
        if "lidar" in keys:
            if idx is None and self.last_scan is not None:
                obs["lidar"] = self.last_scan
            else:
                obs["lidar"] = self.world.scan(self.lidar_cfg, rng, idx)
        if idx is None:
            self.last_scan = None
        if "camera" in keys:
            extra, extra_h, extra_rgb = (a[rows] for a in self._extras())
            robots = np.arange(self.n) if idx is None else np.asarray(idx)
            light = self.cfg.light_at(self.steps[robots])
            if np.all(light == light[0]):
                obs["camera"] = self.world.image(self.camera_cfg, extra, extra_h, extra_rgb, float(light[0]), idx)
            else:                                   # robots at different steps of a light schedule
                img = np.empty((len(robots), self.camera_cfg.height, self.camera_cfg.width, 3), np.uint8)
                for value in np.unique(light):
                    m = light == value
                    img[m] = self.world.image(self.camera_cfg, extra[m], extra_h[m], extra_rgb[m], float(value),
                                              robots[m])
                obs["camera"] = img
        if "pose" in keys:
            obs["pose"] = pose.astype(np.float32)
        target = self.target[rows]
        if "target" in keys:
            obs["target"] = target.astype(np.float32)
        if "target_rel" in keys:
            rel = np.empty((len(pose), 2), dtype=np.float32)
            motion.target_in_robot_frame(np.ascontiguousarray(pose), np.ascontiguousarray(target), rel)
            obs["target_rel"] = rel
        if "prev_action" in keys:
            obs["prev_action"] = self.prev_action[rows].astype(np.float32)
        return obs
