"""A scripted PIRATE controller with privileged knowledge of the pipe network — our stand-in for the
thesis's human operator (who saw only the depth image and the kinematics; this script sees the map).

Phases: clamp both V sections; drive clamped; before a bend that does not lie in the robot's V plane,
open the front V, roll it with J3 into the bend plane, clamp it (the Enter Turn skill), then open the
rear V, roll it after the front, clamp it (the Exit Turn skill) and drive on (Clamp Drive). Each V gets
``SETTLE`` steps to clamp before the other opens (with 12 steps the front V had not taken the robot's weight in a
riser when the rear one opened, and the robot fell). Driving that stalls (a V jammed in a bend) eases the front V
for a moment while the rear pushes, then clamps it again.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from priorlib.envs.pybullet_quiet import pb

from priorlib.envs.pirate.pipes import DIRECTIONS
from priorlib.envs.pirate.robot import ACTUATORS, JOINT_LIMITS
from priorlib.envs.pirate.task import PROJECTION_REACH

CLAMP = 0.6
ALIGN_TOL = np.deg2rad(6)
APPROACH = 0.12        # m before a bend's start at which the front stops to align
OPEN_FRACTION = 0.5    # an opened V tracks this fraction of the clamping angle (its wheels clear of the far wall)
SETTLE = 45            # control steps (2.25 s) a V is given to clamp before the other one opens
STALL = (40, 0.005)    # driving that gains less than 5 mm in 40 steps is stuck: ease the front V for EASE steps
EASE = 15


def _pos_action(name: str, q: float) -> float:
    lo, hi = JOINT_LIMITS[name]
    return float(np.clip(2 * (q - lo) / (hi - lo) - 1, -1, 1))


class ScriptedExpert:
    """Drives a PirateEnv (any skill configuration) through its network using the 'full' action space."""

    def __init__(self, env):
        self.env = env.unwrapped if hasattr(env, "unwrapped") else env
        self.phase = "clamp"
        self.timer = 0
        self.j3 = 0.0
        self.done_bends: set[int] = set()
        self.skill_log: list[str] = []
        self._front_hint: int | None = None
        self._track: list[float] = []          # the arc at each step of the current drive phase (stall check)
        from priorlib.envs.pirate.world import clamp_angle
        self.beta_clamp = clamp_angle(self.env.geometry)

    # ---- geometry -------------------------------------------------------------------------------
    def _front_arc(self) -> float:
        """Arc length of the front wheel, followed along the centre line like the env's own projection."""
        w = self.env.world
        s, self._front_hint, _ = w.network.project(w.link_position("w1"), self._front_hint, reach=PROJECTION_REACH)
        return s

    def _next_bend(self):
        s = self._front_arc()
        for k, s0, s1 in self.env.world.network.bends():
            if k not in self.done_bends and s1 > s - 0.05:
                return k, s0, s1, s
        return None

    def _misalignment(self, k: int, link: str) -> float:
        """Signed roll (rad) that brings ``link``'s V plane into bend k's plane (smallest of the two ways)."""
        net, w = self.env.world.network, self.env.world
        sec = net.sections[k]
        _, R, _ = net.section_starts[k]
        axis_i, sign = DIRECTIONS[sec.direction]
        u = R[:, axis_i] * sign
        x = R[:, 0]
        st = pb.getLinkState(w.robot.body, w.robot.link[link], computeForwardKinematics=True, physicsClientId=w.cid)
        n = np.asarray(pb.getMatrixFromQuaternion(st[5])).reshape(3, 3)[:, 1]
        n = n - np.dot(n, x) * x
        n /= np.linalg.norm(n)
        target = np.cross(x, u)
        ang = np.arctan2(np.dot(np.cross(n, target), x), np.dot(n, target))
        # the plane is the same for n and −n: take the smaller roll
        return float((ang + np.pi / 2) % np.pi - np.pi / 2)

    # ---- one control step -----------------------------------------------------------------------
    def action(self) -> np.ndarray:
        """The next 12-D 'full' action, advancing the phase machine."""
        a = dict.fromkeys(ACTUATORS, 0.0)
        front, rear, wheels = CLAMP, CLAMP, 0.0
        self.timer += 1
        ph = self.phase
        if ph == "clamp":
            if self.timer > 15:
                self._go("drive")
        elif ph == "drive":
            wheels = 1.0
            self._track.append(self.env.s)
            if len(self._track) > STALL[0] and self._track[-1] - self._track[-1 - STALL[0]] < STALL[1]:
                self._go("ease_front")          # squeezed too hard in a bend: let the rear push the front through
                return self.action()
            nb = self._next_bend()
            if nb is not None:
                k, s0, _, s = nb
                if s >= s0 - APPROACH:
                    if abs(self._misalignment(k, "B")) > ALIGN_TOL:
                        self.bend = k
                        self._go("open_front")
                    else:
                        self.done_bends.add(k)
        elif ph == "ease_front":
            front, wheels = None, 1.0
            if self.timer > EASE:
                self._go("reclamp_front")
        elif ph == "reclamp_front":
            if self.timer > SETTLE:
                self._go("drive")
        elif ph == "open_front":
            front = None
            if self.timer > 10:
                # J3's child is the rear half: with the rear clamped, the front turns by −ΔJ3
                self.roll_goal = float(np.clip(self.j3 - self._misalignment(self.bend, "B"), -np.pi, np.pi))
                self._go("roll_front")
        elif ph == "roll_front":
            front = None
            self.j3 = self.roll_goal
            if self.timer > 50 or (self.timer > 5 and abs(self._q("J3") - self.roll_goal) < 0.04):
                self._go("clamp_front")
        elif ph == "clamp_front":
            if self.timer > SETTLE:
                self._go("open_rear")
        elif ph == "open_rear":
            rear = None
            if self.timer > 10:
                self._go("roll_rear")
        elif ph == "roll_rear":
            rear = None
            self.j3 = 0.0
            if self.timer > 50 or (self.timer > 5 and abs(self._q("J3")) < 0.04):
                self._go("clamp_rear")
        elif ph == "clamp_rear":
            if self.timer > SETTLE:
                self.done_bends.add(self.bend)
                self._go("drive")
        q = self.env.world.robot.joint_states()[0]
        for (j_apex, j_base, sign), cmd in (((0, 1, 1.0), front), ((4, 3, -1.0), rear)):
            if cmd is None:        # half open: track a V of half the clamping angle, wheels clear of the far wall
                beta = OPEN_FRACTION * self.beta_clamp
                a[ACTUATORS[j_apex]] = float(np.clip(4.0 * (sign * 2 * beta - q[j_apex]), -1, 1))
                a[ACTUATORS[j_base]] = float(np.clip(4.0 * (-sign * beta - q[j_base]), -1, 1))
            else:
                a[ACTUATORS[j_apex]], a[ACTUATORS[j_base]] = sign * cmd, -sign * cmd
        a["J3"] = _pos_action("J3", self.j3)
        a["J6"] = _pos_action("J6", -(q[0] + q[1]))     # J6 levels the camera with the pipe axis (A is tilted by J1 + J2)
        for w in ("w1", "w2", "w3", "w4", "w5", "w6"):
            a[w] = wheels
        self.skill_log.append(self.skill)
        return np.array([a[n] for n in ACTUATORS], dtype=np.float32)

    @property
    def skill(self) -> str:
        """Which of the thesis's three skills the current phase belongs to."""
        if self.phase in ("open_front", "roll_front", "clamp_front", "ease_front", "reclamp_front"):
            return "enter_turn"
        if self.phase in ("open_rear", "roll_rear", "clamp_rear"):
            return "exit_turn"
        return "clamp_drive"

    def _q(self, name: str) -> float:
        return float(self.env.world.robot.joint_states()[0][ACTUATORS.index(name)])

    def _go(self, phase: str) -> None:
        self.phase, self.timer = phase, 0
        self._track = []

    def step(self) -> tuple[float, bool]:
        """Apply one expert action; returns (progress, whether the episode has ended)."""
        env = self.env
        env.command("full", self.action())
        progress, _ = env.advance()
        return progress, env.finished()

    def run(self, max_steps: int) -> dict[str, Any]:
        """Drive until the episode ends or max_steps; distance travelled, steps used and how it ended
        (an end of :data:`~priorlib.envs.pirate.task.OUTCOMES`, or 'stopped' at max_steps)."""
        d0 = self.env.travelled
        for k in range(max_steps):
            _, ended = self.step()
            if ended:
                break
        outcome = self.env.outcome() if ended else "stopped"
        return {"distance": float(self.env.travelled - d0), "steps": k + 1, "completed": outcome == "completed",
                "outcome": outcome}

    def run_until(self, event: str, max_steps: int = 400) -> None:
        """Warm start for the skill environments: 'align' stops clamped in front of the first bend,
        'exit' stops once the front V is through the first bend's entry."""
        for _ in range(max_steps):
            if event == "align" and self.phase == "drive":
                nb = self._next_bend()
                if nb is not None and nb[3] >= nb[1] - APPROACH - 0.02:
                    return
            if event == "exit" and (self.phase == "open_rear" or (self.done_bends and self.phase == "drive")):
                return
            if self.step()[1]:
                return
