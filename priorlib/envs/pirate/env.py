"""Gymnasium environments of PIRATE in pipe networks: the full task and the three skills' specialised tasks.

Control runs at 20 Hz (12 physics steps of 1/240 s). Actions are in [−1, 1] per active actuator:
velocity-controlled joints scale to ±1.5 rad/s, wheels to ±12 rad/s (positive drives forward on
every wheel: the top wheels are mounted mirrored), position-controlled joints map linearly onto their
range. Which actuators a policy drives, and how, follows Table 7.1 ('full') and Table 7.2 (skills).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
from priorlib.envs.pybullet_quiet import pb
from gymnasium import spaces

from priorlib.envs.pirate.pipes import INNER_DIAMETER, PipeNetwork, bend, evaluation_network, random_network, \
    static_network, straight
from priorlib.envs.pirate.robot import ACTUATORS, JOINT_LIMITS, PirateGeometry
from priorlib.envs.pirate.task import PROJECTION_REACH, credited, step_bound, step_outcome
from priorlib.envs.pirate.world import PHYSICS_DT, PirateWorld

CONTROL_SUBSTEPS = 12
CONTROL_DT = CONTROL_SUBSTEPS * PHYSICS_DT
WHEELS = ("w1", "w2", "w3", "w4", "w5", "w6")
MIRRORED = ("w2", "w5")          # apex wheels touch the opposite wall: forward is the other way round
LINK_NAMES = ("A", "B", "cam", "C_rear", "D", "E", "w1", "w2", "w3", "w4", "w5", "w6")

#: Table 7.1 / 7.2: actuator -> control mode per skill ('off' = not used by that skill, held still)
CONTROL_MODES: dict[str, dict[str, str]] = {
    "full": {**{j: "velocity" for j in ("J1", "J2", "J4", "J5")}, "J3": "position", "J6": "position",
             **{w: "velocity" for w in WHEELS}},
    "enter_turn": {"J1": "velocity", **{j: "position" for j in ("J2", "J3", "J4", "J5", "J6")},
                   **{w: "velocity" for w in ("w1", "w2", "w3")}, **{w: "off" for w in ("w4", "w5", "w6")}},
    "exit_turn": {"J5": "velocity", **{j: "position" for j in ("J1", "J2", "J3", "J4", "J6")},
                  **{w: "velocity" for w in ("w4", "w5", "w6")}, **{w: "off" for w in ("w1", "w2", "w3")}},
}
CONTROL_MODES["clamp_drive"] = dict(CONTROL_MODES["full"])
SKILLS = ("clamp_drive", "enter_turn", "exit_turn")
NETWORKS = ("static3", "random3", "random5", "eval5", "straight", "bend_entry", "bend_exit")
OBSERVATIONS = ("kinematic", "visual")


def active_actuators(skill: str) -> tuple[str, ...]:
    """The actuators a skill's action vector drives, in ACTUATORS order."""
    return tuple(a for a in ACTUATORS if CONTROL_MODES[skill][a] != "off")


@dataclass(frozen=True)
class PirateConfig:
    """A PIRATE task. network: see NETWORKS; obs: 'kinematic' or 'visual' (adds a depth image from J6);
    skill: the action space ('full', or one of SKILLS); w_clamp / w_depth weigh Eqs 7.2 / 7.3."""

    network: str = "static3"
    obs: str = "kinematic"
    skill: str = "full"
    max_steps: int = 600
    depth_size: int = 32
    depth_range: float = 1.0
    w_clamp: float = 0.0
    w_depth: float = 0.0
    obs_noise: float = 0.0

    def __post_init__(self):
        if self.network not in NETWORKS:
            raise ValueError(f"unknown network {self.network!r}; available: {', '.join(NETWORKS)}")
        if self.obs not in OBSERVATIONS:
            raise ValueError(f"unknown obs {self.obs!r}; available: {', '.join(OBSERVATIONS)}")
        if self.skill not in CONTROL_MODES:
            raise ValueError(f"unknown skill {self.skill!r}; available: {', '.join(CONTROL_MODES)}")
        if self.max_steps < 1 or self.depth_size < 4:
            raise ValueError(f"max_steps must be >= 1 and depth_size >= 4, got {self.max_steps}, {self.depth_size}")


def make_network(name: str, rng: np.random.Generator) -> PipeNetwork:
    """The pipe network of a task (random ones drawn from ``rng``)."""
    if name == "static3":
        return static_network(3)
    if name == "random3":
        return random_network(rng, 3)
    if name == "random5":
        return random_network(rng, 5)
    if name == "eval5":
        return evaluation_network()
    if name == "straight":
        return PipeNetwork([straight(2.0)], name="straight")
    # bend entry / exit: one bend in a direction that needs the J3 roll (or not), drawn per episode
    d = str(rng.choice(["left", "right", "up", "down"]))
    return PipeNetwork([straight(0.55), bend(d, float(rng.choice([1.5, 2.0, 3.0]))), straight(0.9)], name=f"bend-{d}")


class PirateEnv(gym.Env):
    """PIRATE in a pipe network; reward Eq. 7.1 (progress of the middle module along the centre line)
    plus the weighted auxiliary rewards Eq. 7.2 and 7.3. ``info["distance"]`` is the distance travelled (the
    progress earned so far). A fall or leaving the pipe ends the episode as a failure, and completing it as a
    success (:mod:`priorlib.envs.pirate.task`: the rules, and the :class:`PirateTask` interface this env offers)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}

    def __init__(self, render_mode: str | None = None, geometry: PirateGeometry = PirateGeometry(), **kwargs: Any):
        allowed = set(PirateConfig.__dataclass_fields__)
        bad = sorted(set(kwargs) - allowed)
        if bad:
            raise ValueError(f"unknown PIRATE parameter(s) {', '.join(bad)}; allowed: {', '.join(sorted(allowed))}")
        self.cfg = PirateConfig(**kwargs)
        self.render_mode = render_mode
        self.geometry = geometry
        self._rng0 = np.random.default_rng(0)
        self.world = PirateWorld(make_network(self.cfg.network, self._rng0), geometry)
        self.world.robot.dt = CONTROL_DT
        self.active = active_actuators(self.cfg.skill)
        self.action_space = spaces.Box(-1.0, 1.0, (len(self.active),), np.float32)
        self.n_kin = 6 + 6 + 6 + 3 * len(LINK_NAMES) + 3 * 6 + 12 + 2
        kin = spaces.Box(-np.inf, np.inf, (self.n_kin,), np.float32)
        if self.cfg.obs == "kinematic":
            self.observation_space = kin
        else:
            n = self.cfg.depth_size
            self.observation_space = spaces.Dict({"kinematic": kin,
                                                  "depth": spaces.Box(0.0, 1.0, (1, n, n), np.float32)})
        self.prev_action = np.zeros(12)
        self.hold: dict[str, float] = {}
        self.total_steps = 0                                   # every control step since construction
        #: (total_steps at the end, distance, outcome) per finished episode; 'interrupted' when reset before its end
        self.episodes: list[tuple[int, float, str]] = []
        self.steps = 0
        self.travelled = 0.0                                   # progress earned in this episode (m)
        self._outcome: str | None = None
        self.bound = step_bound(geometry, CONTROL_DT)             # most progress the actuators make per step

    # ---- episode --------------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        if self.steps > 0:
            self.episodes.append((self.total_steps, float(self.travelled), self.outcome() or "interrupted"))
        opts = dict(options or {})
        unknown = sorted(set(opts) - {"network", "start", "roll"})
        if unknown:
            raise ValueError(f"unknown reset option(s) {', '.join(unknown)}; allowed: network, roll, start")
        net = opts.get("network")
        if net is None and (self.cfg.network.startswith("random") or self.cfg.network.startswith("bend")
                            or self.world.network is None):
            net = make_network(self.cfg.network, self.np_random)
        self.world.build(net if net is not None else self.world.network)
        self.world.robot.dt = CONTROL_DT
        start = float(opts.get("start", 0.3))
        self.world.place(start, roll=float(opts.get("roll", 0.0)))
        self.world.step(2)
        self.steps = 0
        self.prev_action = np.zeros(12)
        self.hold = {a: float(v) for a, v in zip(ACTUATORS, self.world.robot.joint_states()[0])}
        self._hint = None
        self.s, _ = self._arc()
        self.travelled, self._outcome = 0.0, None
        warm = {"bend_exit": "exit",     # warm start: the front V is through the bend entry
                "bend_entry": "align"}.get(self.cfg.network)   # warm start: clamped just before the bend
        if warm is not None:
            from priorlib.envs.pirate.expert import ScriptedExpert
            n = self.total_steps
            ScriptedExpert(self).run_until(warm)
            if self._outcome not in (None, "completed"):
                raise RuntimeError(f"the scripted expert's warm start ended in {self._outcome!r} on "
                                   f"{self.world.network.name}")
            self.steps, self.total_steps = 0, n
            self.travelled, self._outcome = 0.0, None
        return self.observe(), {"distance": 0.0, "network": self.world.network.name}

    def _arc(self) -> tuple[float, float]:
        """(arc length, distance from the centre line) of the middle module; after the first projection of an
        episode the search stays within PROJECTION_REACH of the last one (it follows the robot)."""
        s, self._hint, off = self.world.network.project(self.world.link_position("base"), self._hint,
                                                        reach=PROJECTION_REACH)
        return s, off

    # ---- acting ---------------------------------------------------------------------------------
    def command(self, skill: str, action: np.ndarray) -> None:
        """Send a skill's action vector (in [−1, 1]) to the robot as set-points."""
        action = np.asarray(action, dtype=float).ravel()
        active = active_actuators(skill)
        if action.shape != (len(active),) or not np.all(np.isfinite(action)) or np.abs(action).max() > 1 + 1e-6:
            raise ValueError(f"action {np.round(action, 3).tolist()} out of range: {len(active)} values in [-1, 1] "
                             f"for skill {skill!r}")
        g, r = self.geometry, self.world.robot
        full = np.zeros(12)
        for a, v in zip(active, action):
            full[ACTUATORS.index(a)] = v
        for a in ACTUATORS:
            mode = CONTROL_MODES[skill][a]
            v = full[ACTUATORS.index(a)]
            if mode == "off":
                r.command(a, "velocity", 0.0) if a.startswith("w") else r.command(a, "position", self.hold[a])
            elif mode == "velocity" and a.startswith("w"):
                r.command(a, "velocity", (-1 if a in MIRRORED else 1) * v * g.wheel_speed)
            elif mode == "velocity":
                r.command(a, "velocity", v * g.joint_speed)
            else:
                lo, hi = JOINT_LIMITS[a]
                r.command(a, "position", lo + (v + 1) / 2 * (hi - lo))
        self.prev_action = full

    def advance(self) -> tuple[float, dict[str, Any]]:
        """Simulate one control period; the progress it earned (``task.credited``: within the actuators' bound, 0
        for a step that ends the episode other than by completing it) and its info."""
        if self._outcome is not None:
            raise RuntimeError(f"the episode has ended ({self._outcome}); reset the env")
        self.world.step(CONTROL_SUBSTEPS)
        self.steps += 1
        self.total_steps += 1
        s, off = self._arc()
        moved, self.s = s - self.s, s
        q, dq = self.world.robot.joint_states()
        slope = float(self.world.network.frame_at(s)[1][2, 0]) if np.isfinite(s) else 0.0
        self._outcome = step_outcome(moved, off, s, self.world.network.length, self.bound, slope=slope,
                                     finite=bool(np.all(np.isfinite(q)) and np.all(np.isfinite(dq))))
        progress = credited(moved, self._outcome, self.bound)
        self.travelled += progress
        info = {"distance": self.travelled, "arc": self.s, "progress": progress, "moved": moved,
                "off_centre": off, "slope": slope}
        if self._outcome is not None:
            info["outcome"] = self._outcome
        elif self.truncated():
            info["outcome"] = "timeout"
        return progress, info

    def finished(self) -> bool:
        """The episode has ended: completed, fell, ejected, left the pipe or unstable."""
        return self._outcome is not None

    def truncated(self) -> bool:
        """The step cap is reached and the episode has not ended otherwise."""
        return self._outcome is None and self.steps >= self.cfg.max_steps

    def outcome(self) -> str | None:
        """'completed', 'fell', 'ejected', 'left_pipe', 'unstable', 'timeout', or None while the episode runs."""
        return self._outcome or ("timeout" if self.truncated() else None)

    def step(self, action):
        self.command(self.cfg.skill, action)
        progress, info = self.advance()
        obs = self.observe()
        depth = obs["depth"] if isinstance(obs, dict) else None
        reward = progress + self.cfg.w_clamp * self.clamping_reward()
        if self.cfg.w_depth and depth is not None:
            reward += self.cfg.w_depth * float(np.std(depth))
        if self.finished() and self._outcome != "completed" and self.cfg.w_clamp:   # task.py: ending early never pays
            reward += self.cfg.w_clamp * self.worst_clamping_reward() * (self.cfg.max_steps - self.steps)
        return obs, float(reward), self.finished(), self.truncated(), info

    def worst_clamping_reward(self) -> float:
        """The lowest Eq. 7.2 can be: the two wheels as far apart as the V's two bars reach (straightened)."""
        return -float((2 * self.geometry.bar / INNER_DIAMETER) ** 4)

    def clamping_reward(self, front: bool = True) -> float:
        """Eq. 7.2: −||p_w1 − p_w3||⁴, distances in pipe diameters (front V; ``front=False`` uses w4 and w6)."""
        a, b = ("w1", "w3") if front else ("w4", "w6")
        return -float((np.linalg.norm(self.world.link_position(a) - self.world.link_position(b)) / INNER_DIAMETER) ** 4)

    # ---- observing ------------------------------------------------------------------------------
    def observe(self):
        """The observation now (kinematic vector, plus the depth image for 'visual')."""
        r, c = self.world.robot, self.world.cid
        q, dq = r.joint_states()
        base_pos, _ = pb.getBasePositionAndOrientation(r.body, physicsClientId=c)
        base_pos = np.asarray(base_pos)
        links = pb.getLinkStates(r.body, [r.link[n] for n in LINK_NAMES], computeForwardKinematics=True,
                                 physicsClientId=c)
        rel = np.concatenate([np.asarray(l[4]) - base_pos for l in links]) / INNER_DIAMETER
        grav = []
        for l in links[:6]:   # gravity direction in each joint link's frame (what an IMU measures)
            R = np.asarray(pb.getMatrixFromQuaternion(l[5])).reshape(3, 3)
            grav.append(R.T @ np.array([0, 0, -1.0]))
        kin = np.concatenate([q[:6], dq[:6] / 5.0, dq[6:] / 20.0, rel, np.concatenate(grav), self.prev_action,
                              [np.sin(q[2]), np.cos(q[2])]]).astype(np.float32)
        kin = np.nan_to_num(kin, nan=0.0, posinf=0.0, neginf=0.0)   # only an 'unstable' step has any (task.py)
        if self.cfg.obs_noise:
            kin = kin + self.cfg.obs_noise * self.np_random.standard_normal(kin.shape).astype(np.float32)
        if self.cfg.obs == "kinematic":
            return kin
        return {"kinematic": kin, "depth": self.depth_image()[None]}

    def depth_image(self) -> np.ndarray:
        """(n, n) metric depth / depth_range in [0, 1] from the J6 camera (90° FOV), TinyRenderer's depth buffer."""
        r, c, n = self.world.robot, self.world.cid, self.cfg.depth_size
        st = pb.getLinkState(r.body, r.link["cam"], computeForwardKinematics=True, physicsClientId=c)
        R = np.asarray(pb.getMatrixFromQuaternion(st[5])).reshape(3, 3)
        eye = np.asarray(st[4]) + R[:, 0] * 0.017
        near, far = 0.005, self.cfg.depth_range
        view = pb.computeViewMatrix(eye.tolist(), (eye + R[:, 0]).tolist(), R[:, 2].tolist(), physicsClientId=c)
        proj = pb.computeProjectionMatrixFOV(90.0, 1.0, near, far, physicsClientId=c)
        _, _, _, zbuf, _ = pb.getCameraImage(n, n, view, proj, renderer=pb.ER_TINY_RENDERER, shadow=0,
                                             flags=pb.ER_NO_SEGMENTATION_MASK, physicsClientId=c)
        z = np.asarray(zbuf, dtype=np.float32).reshape(n, n)
        depth = far * near / (far - (far - near) * z)
        # TinyRenderer now and then hands back a non-finite depth (seen once in 33,498 steps of single PPO, visual,
        # static3, seed 0, with the physics finite); such a pixel reads as out of range, as an unreadable one would
        depth = np.nan_to_num(depth, nan=far, posinf=far, neginf=near)
        return np.clip(depth / far, 0.0, 1.0).astype(np.float32)

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        from priorlib.envs.pirate.render import robot_view
        return robot_view(self.world)

    def close(self):
        self.world.close()


ENV_IDS = {"priorlib/Pirate-v0": {"obs": "kinematic"}, "priorlib/PirateVisual-v0": {"obs": "visual"}}


def register_envs() -> None:
    """Register the PIRATE ids with Gymnasium (idempotent)."""
    for env_id, kw in ENV_IDS.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point="priorlib.envs.pirate.env:PirateEnv", kwargs=kw)


register_envs()
