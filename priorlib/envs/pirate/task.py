"""What a PIRATE task is to whatever drives it (the env, the HRL wrappers, the scripted expert), and the one
rule for how an episode ends and which progress counts.

Progress is the change of the middle module's arc length along the pipe's centre line (Eq. 7.1). Only driving
may earn it:

* **A step earns at most what the actuators can do**: :func:`step_bound`, what the wheel rims cover in one
  control period at full speed (12 rad/s × 17.5 mm × 0.05 s = 10.5 mm) plus what the joints can add (a V opening
  or closing at full joint speed moves the middle module along the axis by at most 2 bars × 1.5 rad/s × 0.05 s
  = 13.5 mm): 24 mm. A step that moves the robot farther earns ±24 mm. Under random and adversarial commands,
  and in the scripted expert's runs, the simulator moves the robot farther than that in a few per cent of steps:
  a V squeezed at full torque in a bend is pushed out along the pipe by the contact solver like a wet bar of
  soap, and a V opened in a riser lets the robot slip back.
* **A fall ends the episode** (``"fell"``, progress 0 for that step): a step that takes the robot down the pipe,
  along gravity, *and forward* by more than the step bound (an unclamped robot dropping down a riser, 12, 37,
  61 mm in its first three steps of free fall); dropping back down a rising pipe is a fall only beyond
  :data:`GROSS_FACTOR` × the bound (96 mm, 1.9 m/s), since losing ground earns nothing anyway.
* **A throw ends it** (``"ejected"``): any other step beyond :data:`GROSS_FACTOR` × the bound, the solver flinging
  the robot along the pipe, which is how it used to leave the pipe (at ~2 m/s).
* **Leaving the pipe** (``"left_pipe"``) ends it too: the middle module farther from the centre line than the
  outer surface of the wall (inside the pipe it stays within ~54 mm). A robot that backs out of the pipe's open
  start leaves it this way.
* **Ending an episode early never pays**: the clamping penalty of Eq. 7.2 is negative every step, so under rules
  version 2 a Clamp Drive policy learned to back out of the start to stop it (57 of 221 training episodes of one
  seed in 40k steps). Now the last step of an episode that ends other than by completing it also pays the
  penalty of every step left to the cap, at the penalty's worst rate (the V straightened:
  :meth:`~priorlib.envs.pirate.env.PirateEnv.worst_clamping_reward`), so no way of staying in the pipe returns
  less. Closing the start with a plate instead changed the solver's contact order enough that the scripted
  expert completed 14 of 20 random networks, not 19.
* **Blowing up** (``"unstable"``): the physics hands back a non-finite joint state or position (the observation
  of that step is zeroed where it is not finite, so no learner ever sees a NaN).

It is **completed** (``"completed"``) when the middle module is within :data:`FINISH_MARGIN` of the pipe's end.

The projection onto the centre line follows the robot: it searches only :data:`PROJECTION_REACH` either side of
the last projection, so it cannot jump to another section that passes close by (with falls and the solver's
throws, the cause of the published run's impossible episodes).
"""

from __future__ import annotations

import math
from typing import Any, Protocol, runtime_checkable

from priorlib.envs.pirate.pipes import INNER_DIAMETER, WALL

#: m. The straightened robot's front wheel rim lies 0.2375 m ahead of the middle module (half the middle module
#: 0.04 + two V bars 2 × 0.09 + the wheel radius 0.0175): "completed" means the front wheel has reached the end
#: of the pipe (0.2375 rounded up).
FINISH_MARGIN = 0.25
#: m. The middle module's largest distance from the centre line before it is outside the pipe: the outer surface
#: of the wall (inner radius 0.05 + wall 0.006).
OFF_CENTRE_LIMIT = INNER_DIAMETER / 2 + WALL
#: A step that moves the robot more than this many step bounds ends the episode (a fall or a throw).
GROSS_FACTOR = 4.0
#: m. How far along the centre line the projection may move in one control step (above GROSS_FACTOR × the bound).
PROJECTION_REACH = 0.15
#: The version of these rules, recorded with every chapter-7 result (a stored result from other rules is rerun).
#: 3 (commit 1d618a9, never published): the start closed by a plate; 4: the plate removed, and an episode that ends
#: early pays the auxiliary penalty of the steps left.
RULES_VERSION = 4
#: The ways a task episode ends (``None``: it goes on); "timeout" is a truncation, the others terminate it.
OUTCOMES = ("completed", "fell", "ejected", "left_pipe", "unstable", "timeout")


def wheel_bound(wheel_speed: float, wheel_radius: float, control_dt: float) -> float:
    """The wheel rims' travel (m) in one control period at full speed."""
    return float(wheel_speed * wheel_radius * control_dt)


def joint_bound(bar: float, joint_speed: float, control_dt: float) -> float:
    """The most (m) one V section's two bars can move the middle module along the pipe in one control period."""
    return float(2 * bar * joint_speed * control_dt)


def credited(progress: float, outcome: str | None, bound: float) -> float:
    """The progress a step earns: its arc change within ±``bound``, and 0 when it ended the episode other than by
    completing it."""
    if outcome not in (None, "completed"):
        return 0.0
    return float(min(max(progress, -bound), bound))


def step_bound(geometry: Any, control_dt: float) -> float:
    """The most progress (m) the actuators can make in one control period: wheels plus joints."""
    return wheel_bound(geometry.wheel_speed, geometry.wheel_radius, control_dt) + \
        joint_bound(geometry.bar, geometry.joint_speed, control_dt)


def step_outcome(progress: float, off_centre: float, s: float, length: float, bound: float, slope: float,
                 finite: bool = True) -> str | None:
    """How a control step ends the episode (``None``: it does not); ``progress`` is the step's arc change, ``s`` the
    arc reached, ``off_centre`` the middle module's distance from the centre line, ``bound`` the step bound
    (:func:`step_bound`), ``slope`` the vertical component of the pipe's direction there (−1: a pipe going
    straight down, 0: level, +1: straight up), ``finite`` whether the physics state is finite."""
    if not finite or not math.isfinite(progress + off_centre + s + slope):
        return "unstable"
    if off_centre > OFF_CENTRE_LIMIT:
        return "left_pipe"
    down = -progress * slope                    # > 0: the robot moved down, along gravity
    if down > (bound if progress > 0 else GROSS_FACTOR * bound):
        return "fell"
    if abs(progress) > GROSS_FACTOR * bound:
        return "ejected"
    if s >= length - FINISH_MARGIN:
        return "completed"
    return None


@runtime_checkable
class PirateTask(Protocol):
    """A PIRATE episode as its drivers see it (:class:`~priorlib.envs.pirate.env.PirateEnv` is one).

    ``command`` sends a skill's action; ``advance`` simulates one control period and returns the progress it
    earned (:func:`credited`) and its info; ``finished`` is True once the episode has ended (completed, fell,
    ejected, left the pipe, unstable), ``truncated`` once the step cap is reached without that; ``outcome`` names
    the end (one of :data:`OUTCOMES`, ``None`` while it runs)."""

    steps: int
    travelled: float

    def observe(self) -> Any: ...

    def command(self, skill: str, action: Any) -> None: ...

    def advance(self) -> tuple[float, dict[str, Any]]: ...

    def finished(self) -> bool: ...

    def truncated(self) -> bool: ...

    def outcome(self) -> str | None: ...
