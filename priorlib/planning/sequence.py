"""Drive a learned policy or move_base (A* + DWA on the known map) through one ordered list of targets (Fig. 8.8).

The env is reset once at the start pose with the first target; each next target is set with
``reset(options={"start": <current true pose>, "target": <next>})`` (the env has no other way to change the
target without moving the robot; the reset leaves the pose unchanged and zeroes ``prev_action``, the
episode step count and the odometry pose). A leg ends when the robot comes within the env's ``d_min`` of its
target, crashes, or has run ``max_leg_steps`` steps (or the env's own ``max_steps``): outcome ``reached``,
``crashed`` or ``timeout``. A timed-out leg hands over to the next target from where the robot stands; a
crash ends the run and the remaining legs are ``skipped``. move_base legs whose target has no global plan
on the inflated map are ``no_plan`` (zero steps) and the run goes on. Lengths are measured on the true
poses; smoothness is the mean |Δω| between consecutive steps (ω from the true headings) and the total
absolute heading change. :func:`follow_targets` is the same drive counted as Fig. 5.7 counts it: the targets
reached in a row, the run ending at the first one missed.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from priorlib.envs.robots import CONTROL_DT, wrap_angle
from priorlib.planning.costmap import known_map_costmap
from priorlib.planning.dwa import DWAConfig, DWAPlanner

LEG_OUTCOMES = ("reached", "crashed", "timeout", "no_plan", "skipped")


@dataclass(frozen=True)
class LegRecord:
    """One leg of a sequence: its target, whether it was reached, how it ended, steps and true path length (m)."""

    target: tuple[float, float]
    reached: bool
    outcome: str
    steps: int
    length: float
    final_distance: float   # m from the robot to the target when the leg ended
    end_index: int          # row of the run's trajectory where the leg ended

    def as_dict(self) -> dict[str, Any]:
        """Plain JSON types."""
        return {"target": [float(v) for v in self.target], "reached": bool(self.reached), "outcome": str(self.outcome),
                "steps": int(self.steps), "length": float(self.length), "final_distance": float(self.final_distance),
                "end_index": int(self.end_index)}


@dataclass(frozen=True)
class SequenceRecord:
    """One planner's drive through a target sequence: per-leg records, the true trajectory and its summaries."""

    planner: str
    start: tuple[float, float, float]
    legs: tuple[LegRecord, ...]
    trajectory: np.ndarray          # (1 + total steps, 3) true poses, row 0 the start
    total_length: float             # m along the true trajectory
    mean_abs_dw: float              # rad/s: mean |ω_{t+1} − ω_t| over consecutive steps
    total_turn: float               # rad: Σ |Δθ| over steps

    @property
    def n_reached(self) -> int:
        return sum(leg.reached for leg in self.legs)

    @property
    def all_reached(self) -> bool:
        return self.n_reached == len(self.legs)

    @property
    def total_steps(self) -> int:
        return len(self.trajectory) - 1

    def as_dict(self) -> dict[str, Any]:
        """Metrics in plain JSON types, plus ``trajectory`` as a numpy array (a curve for the results store)."""
        return {"planner": self.planner, "start": [float(v) for v in self.start],
                "targets": [[float(v) for v in leg.target] for leg in self.legs],
                "legs": [leg.as_dict() for leg in self.legs], "n_targets": len(self.legs),
                "n_reached": int(self.n_reached), "all_reached": bool(self.all_reached),
                "total_steps": int(self.total_steps), "total_length": float(self.total_length),
                "mean_abs_dw": float(self.mean_abs_dw), "total_turn": float(self.total_turn),
                "trajectory": np.asarray(self.trajectory, dtype=float)}


def path_length(poses: np.ndarray) -> float:
    """Length (m) of the polyline through the (x, y) of ``poses``."""
    xy = np.asarray(poses, dtype=float)[:, :2]
    return float(np.hypot(*np.diff(xy, axis=0).T).sum()) if len(xy) > 1 else 0.0


def smoothness(poses: np.ndarray, dt: float = CONTROL_DT) -> tuple[float, float]:
    """(mean |Δω| between consecutive steps in rad/s, total |heading change| in rad) of a pose sequence."""
    th = np.asarray(poses, dtype=float)[:, 2]
    dth = wrap_angle(np.diff(th))
    w = dth / dt
    mean_dw = float(np.mean(np.abs(np.diff(w)))) if len(w) > 1 else 0.0
    return mean_dw, float(np.abs(dth).sum())


def check_sequence(env: Any, start: Any, targets: Sequence[Any]) -> tuple[np.ndarray, np.ndarray]:
    """The start pose and (K, 2) targets as arrays; ValueError names an empty list or a bad start / target
    (off the floor or inside geometry, as the env's task checks them)."""
    task = env.unwrapped.task
    try:
        p0 = task.check_start(start)
    except ValueError as err:
        raise ValueError(f"sequence start: {err}") from None
    if len(targets) == 0:
        raise ValueError("a target sequence needs at least one target, got none")
    out = []
    for i, t in enumerate(targets):
        try:
            out.append(task.check_target(t))
        except ValueError as err:
            raise ValueError(f"sequence target {i}: {err}") from None
    return p0, np.asarray(out, dtype=float)


def _drive(env: Any, planner: str, start: Any, targets: Sequence[Any], begin_leg: Callable[[np.ndarray], bool],
           act: Callable[[Any], Any], max_leg_steps: int, seed: int | None, stop_after_miss: bool = False
           ) -> SequenceRecord:
    """The shared loop: ``begin_leg(target)`` (False: no plan) before each leg, ``act(obs)`` each step; with
    ``stop_after_miss`` a leg not reached (not only a crash) ends the run."""
    if max_leg_steps < 1:
        raise ValueError(f"max_leg_steps must be >= 1, got {max_leg_steps}")
    base = env.unwrapped
    p0, goals = check_sequence(env, start, targets)
    d_min = float(base.cfg.d_min)
    poses = [p0.copy()]
    legs: list[LegRecord] = []
    obs = None
    stopped = False
    for k, target in enumerate(goals):
        here = base.pose if k else p0
        tgt = (float(target[0]), float(target[1]))
        if stopped:
            legs.append(LegRecord(tgt, False, "skipped", 0, 0.0, float(np.hypot(*(target - here[:2]))), len(poses) - 1))
            continue
        options = {"start": here, "target": target}
        obs, _ = env.reset(seed=seed, options=options) if k == 0 else env.reset(options=options)
        first = len(poses) - 1
        there = np.hypot(*(here[:2] - target)) <= d_min      # already there: reached without a step
        if not there and not begin_leg(target):
            legs.append(LegRecord(tgt, False, "no_plan", 0, 0.0, float(np.hypot(*(target - here[:2]))), first))
            continue
        outcome = "reached" if there else "timeout"
        for _ in range(0 if there else max_leg_steps):
            obs, _, terminated, truncated, info = env.step(act(obs))
            pose = base.pose
            poses.append(pose)
            crashed = info.get("outcome") == "crashed"
            if crashed:
                outcome = "crashed"
                break
            if info.get("outcome") == "reached" or np.hypot(*(pose[:2] - target)) <= d_min:
                outcome = "reached"
                break
            if terminated or truncated:
                break
        leg_poses = np.asarray(poses[first:])
        legs.append(LegRecord(tgt, outcome == "reached", outcome, len(poses) - 1 - first, path_length(leg_poses),
                              float(np.hypot(*(base.pose[:2] - target))), len(poses) - 1))
        stopped = outcome == "crashed" or (stop_after_miss and outcome != "reached")
    traj = np.asarray(poses, dtype=float)
    dw, turn = smoothness(traj)
    return SequenceRecord(planner, (float(p0[0]), float(p0[1]), float(p0[2])), tuple(legs), traj, path_length(traj),
                          dw, turn)


def run_policy_sequence(env: Any, policy: Any, start: Any, targets: Sequence[Any], max_leg_steps: int = 500,
                        seed: int | None = 0, name: str = "learned", stop_after_miss: bool = False
                        ) -> SequenceRecord:
    """Drive a policy with SB3's ``predict(obs, deterministic=True)`` through ``targets`` in order from ``start``
    (obs as ``env`` gives them, so wrappers such as FlattenObs apply)."""
    def act(obs):
        action, _ = policy.predict(obs, deterministic=True)
        return action
    return _drive(env, name, start, targets, lambda target: True, act, max_leg_steps, seed, stop_after_miss)


def follow_targets(policy: Any, env: Any, start: Any, targets: Sequence[Any]) -> dict[str, Any]:
    """Fig. 5.7's count: :func:`run_policy_sequence` stopping at the first target not reached (crash or the env's
    step limit, each leg up to the env's ``max_steps``), as how many targets the policy reached in a row.

    Returns the outcome and steps per target tried, how many were reached in a row, whether all were, and the path:
    (T + 1, 3) true poses with the row at which each target was reached."""
    rec = run_policy_sequence(env, policy, start, targets, max_leg_steps=int(env.unwrapped.cfg.max_steps), seed=None,
                              stop_after_miss=True)
    tried = [leg for leg in rec.legs if leg.outcome != "skipped"]
    reached_at = [leg.end_index for leg in tried if leg.reached]
    return {"targets": [list(leg.target) for leg in rec.legs], "outcomes": [leg.outcome for leg in tried],
            "steps": [leg.steps for leg in tried], "reached": len(reached_at), "completed": rec.all_reached,
            "path": rec.trajectory, "reached_at": reached_at}


def run_dwa_sequence(env: Any, start: Any, targets: Sequence[Any], max_leg_steps: int = 500, seed: int | None = 0,
                     cfg: DWAConfig | None = None, resolution: float = 0.05, name: str = "move_base_dwa") -> SequenceRecord:
    """Drive move_base (global A* on the known map, DWA local planner on the true pose) through ``targets`` in
    order from ``start``; ``cfg.xy_goal_tolerance`` is always set to the env's ``d_min`` and the planner starts
    each leg at rest (move_base stops at a reached goal)."""
    base = env.unwrapped
    if base.cfg.actions != "continuous":
        raise ValueError(f"move_base needs a continuous-action env, got actions={base.cfg.actions!r}")
    cfg = dataclasses.replace(cfg or DWAConfig(), xy_goal_tolerance=float(base.cfg.d_min))
    robot = base.task.robot
    planner = DWAPlanner(known_map_costmap(base.task.spec, robot.radius, resolution), robot, cfg)

    def begin_leg(target: np.ndarray) -> bool:
        planner.v = planner.w = 0.0
        return planner.set_goal(base.pose[:2], target)

    def act(obs):
        return planner.act(base.pose).astype(np.float32)
    return _drive(env, name, start, targets, begin_leg, act, max_leg_steps, seed)
