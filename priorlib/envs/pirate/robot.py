"""A parametric PIRATE: six actuated joints J1…J6 and six wheels w1…w6 in two inverted-V sections.

No model of PIRATE is public and the search found no dimensions, so these are our documented values
for a pipe of 0.1 m inner diameter (PIRATE itself was built for 2–4 inch pipes). Chain, front to rear::

    camera -J6- A -J1- B -J2- C_front -J3- C_rear -J4- D -J5- E
    w1 at A's front, w2 at J1 (apex of the front V), w3 at J2, w4 at J4, w5 at J5 (apex of the rear V), w6 at E's rear

J1, J2, J4, J5 bend about the V plane's normal; J3 rolls the front half about the long axis; J6 tilts
the depth camera. Clamped, w1, w3, w4, w6 press on one side of the pipe and w2, w5 on the other.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from priorlib.envs.pybullet_quiet import pb


@dataclass(frozen=True)
class PirateGeometry:
    """Dimensions (m, kg) and actuator limits of the model."""

    bar: float = 0.09            # length of the V bars A, B, D, E
    middle: float = 0.08         # length of the middle module C (split in two by J3)
    bar_width: float = 0.024
    wheel_radius: float = 0.0175
    wheel_width: float = 0.014
    bar_mass: float = 0.08
    middle_mass: float = 0.12
    wheel_mass: float = 0.02
    camera_mass: float = 0.01
    joint_torque: float = 1.2     # N m, J1, J2, J4, J5 (clamping)
    roll_torque: float = 1.0      # N m, J3
    camera_torque: float = 0.1    # N m, J6
    wheel_torque: float = 0.12    # N m
    joint_speed: float = 1.5      # rad/s at action 1 (velocity-controlled joints)
    wheel_speed: float = 12.0     # rad/s at action 1 (0.21 m/s of wheel rim speed)
    wheel_friction: float = 1.2
    position_gain: float = 0.6
    velocity_gain: float = 1.0


# joint names in the order of the 12-D action of Table 7.1
ACTUATORS = ("J1", "J2", "J3", "J4", "J5", "J6", "w1", "w2", "w3", "w4", "w5", "w6")
# clamping raises the V: J2 < 0 < J1 at the front, J4 > 0 > J5 at the rear
JOINT_LIMITS = {"J1": (-0.2, 2.6), "J2": (-1.3, 0.2), "J3": (-np.pi, np.pi), "J4": (-0.2, 1.3), "J5": (-2.6, 0.2),
                "J6": (-1.2, 1.2)}


class PirateRobot:
    """Builds the multibody in a physics client and maps actuator names to joint indices."""

    def __init__(self, cid: int, geometry: PirateGeometry = PirateGeometry(), base_pos=(0, 0, 0),
                 base_orn=(0, 0, 0, 1)):
        self.cid, self.g = cid, geometry
        g = geometry
        hb, hw, hm = g.bar / 2, g.bar_width / 2, g.middle / 4

        def box(half, offset, rgba):
            return (pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, collisionFramePosition=offset,
                                            physicsClientId=cid),
                    pb.createVisualShape(pb.GEOM_BOX, halfExtents=half, visualFramePosition=offset, rgbaColor=rgba,
                                         physicsClientId=cid))
        wheel_orn = pb.getQuaternionFromEuler([np.pi / 2, 0, 0])   # cylinder axis along the link's y
        wheel_c = pb.createCollisionShape(pb.GEOM_CYLINDER, radius=g.wheel_radius, height=g.wheel_width,
                                          collisionFrameOrientation=wheel_orn, physicsClientId=cid)
        wheel_v = pb.createVisualShape(pb.GEOM_CYLINDER, radius=g.wheel_radius, length=g.wheel_width,
                                       visualFrameOrientation=wheel_orn, rgbaColor=[0.1, 0.1, 0.1, 1],
                                       physicsClientId=cid)
        bar_half = [hb, hw * 0.8, hw * 0.5]
        mid_half = [hm, hw, hw * 0.6]
        orange, grey, blue = [0.95, 0.55, 0.1, 1], [0.6, 0.6, 0.65, 1], [0.2, 0.4, 0.9, 1]
        y = [0, 1, 0]
        # (name, parent, mass, (collision, visual), joint position in the parent's frame, COM offset, joint axis)
        links = [
            ("B", -1, g.bar_mass, box(bar_half, [hb, 0, 0], orange), [2 * hm, 0, 0], [hb, 0, 0], y),
            ("A", "B", g.bar_mass, box(bar_half, [hb, 0, 0], orange), [g.bar, 0, 0], [hb, 0, 0], y),
            ("cam", "A", g.camera_mass, box([0.008, 0.01, 0.01], [0.008, 0, 0], blue), [g.bar, 0, 0], [0.008, 0, 0], y),
            ("C_rear", -1, g.middle_mass / 2, box(mid_half, [-hm, 0, 0], grey), [0, 0, 0], [-hm, 0, 0], [1, 0, 0]),
            ("D", "C_rear", g.bar_mass, box(bar_half, [-hb, 0, 0], orange), [-2 * hm, 0, 0], [-hb, 0, 0], y),
            ("E", "D", g.bar_mass, box(bar_half, [-hb, 0, 0], orange), [-g.bar, 0, 0], [-hb, 0, 0], y),
            ("w3", -1, g.wheel_mass, (wheel_c, wheel_v), [2 * hm, 0, 0], [0, 0, 0], y),
            ("w2", "B", g.wheel_mass, (wheel_c, wheel_v), [g.bar, 0, 0], [0, 0, 0], y),
            ("w1", "A", g.wheel_mass, (wheel_c, wheel_v), [g.bar, 0, 0], [0, 0, 0], y),
            ("w4", "C_rear", g.wheel_mass, (wheel_c, wheel_v), [-2 * hm, 0, 0], [0, 0, 0], y),
            ("w5", "D", g.wheel_mass, (wheel_c, wheel_v), [-g.bar, 0, 0], [0, 0, 0], y),
            ("w6", "E", g.wheel_mass, (wheel_c, wheel_v), [-g.bar, 0, 0], [0, 0, 0], y),
        ]
        names = [l[0] for l in links]
        index = {n: i for i, n in enumerate(names)}
        base_c, base_v = box(mid_half, [hm, 0, 0], grey)
        self.body = pb.createMultiBody(
            baseMass=g.middle_mass / 2, baseCollisionShapeIndex=base_c, baseVisualShapeIndex=base_v,
            basePosition=base_pos, baseOrientation=base_orn, baseInertialFramePosition=[hm, 0, 0],
            linkMasses=[l[2] for l in links], linkCollisionShapeIndices=[l[3][0] for l in links],
            linkVisualShapeIndices=[l[3][1] for l in links], linkPositions=[l[4] for l in links],
            linkOrientations=[[0, 0, 0, 1]] * len(links), linkInertialFramePositions=[l[5] for l in links],
            linkInertialFrameOrientations=[[0, 0, 0, 1]] * len(links),
            linkParentIndices=[0 if l[1] == -1 else index[l[1]] + 1 for l in links],
            linkJointTypes=[pb.JOINT_REVOLUTE] * len(links), linkJointAxis=[l[6] for l in links], physicsClientId=cid)
        # pybullet stores links depth-first, not in the order given: map our names through the joint names
        order = {}
        for j in range(pb.getNumJoints(self.body, physicsClientId=cid)):
            k = int(pb.getJointInfo(self.body, j, physicsClientId=cid)[1].decode()[len("joint"):]) - 1
            order[names[k]] = j
        index = order
        joint_of = {"J2": "B", "J1": "A", "J6": "cam", "J3": "C_rear", "J4": "D", "J5": "E",
                    "w1": "w1", "w2": "w2", "w3": "w3", "w4": "w4", "w5": "w5", "w6": "w6"}
        self.joint = {a: index[joint_of[a]] for a in ACTUATORS}
        self.link = index
        for name in ("w1", "w2", "w3", "w4", "w5", "w6"):
            pb.changeDynamics(self.body, index[name], lateralFriction=g.wheel_friction, rollingFriction=0.0,
                              spinningFriction=0.001, physicsClientId=cid)
        for name in ("B", "A", "cam", "C_rear", "D", "E", -1):
            link = -1 if name == -1 else index[name]
            pb.changeDynamics(self.body, link, lateralFriction=0.1, physicsClientId=cid)
        # free every motor first (pybullet's default velocity motors would brake all joints)
        for j in range(pb.getNumJoints(self.body, physicsClientId=cid)):
            pb.setJointMotorControl2(self.body, j, pb.VELOCITY_CONTROL, force=0, physicsClientId=cid)
        self.wheel_target = {w: 0.0 for w in ("w1", "w2", "w3", "w4", "w5", "w6")}
        self.dt = 1.0 / 240.0   # how long a set-point holds before the next command (set by the env)

    def set_joint_positions(self, q: dict[str, float]) -> None:
        """Teleport joints to positions (zero velocity)."""
        for name, v in q.items():
            pb.resetJointState(self.body, self.joint[name], float(v), 0.0, physicsClientId=self.cid)
            if name in self.wheel_target:
                self.wheel_target[name] = float(v)

    def joint_states(self) -> tuple[np.ndarray, np.ndarray]:
        """Positions and velocities of the 12 actuators, in ACTUATORS order."""
        states = pb.getJointStates(self.body, [self.joint[a] for a in ACTUATORS], physicsClientId=self.cid)
        return np.array([s[0] for s in states]), np.array([s[1] for s in states])

    def command(self, name: str, mode: str, value: float) -> None:
        """Send one actuator a 'velocity' (rad/s), 'position' (rad) or 'off' set-point."""
        g, j = self.g, self.joint[name]
        torque = g.wheel_torque if name.startswith("w") else g.roll_torque if name == "J3" else \
            g.camera_torque if name == "J6" else g.joint_torque
        if mode == "velocity" and name.startswith("w"):
            # a wheel tracks the integral of its speed set-point (a geared motor does not creep under load)
            self.wheel_target[name] += float(value) * self.dt
            pb.setJointMotorControl2(self.body, j, pb.POSITION_CONTROL, targetPosition=self.wheel_target[name],
                                     targetVelocity=float(value), force=torque, positionGain=g.position_gain,
                                     velocityGain=g.velocity_gain, physicsClientId=self.cid)
        elif mode == "velocity":
            pb.setJointMotorControl2(self.body, j, pb.VELOCITY_CONTROL, targetVelocity=float(value), force=torque,
                                     physicsClientId=self.cid)
        elif mode == "position":
            pb.setJointMotorControl2(self.body, j, pb.POSITION_CONTROL, targetPosition=float(value), force=torque,
                                     positionGain=g.position_gain, velocityGain=g.velocity_gain,
                                     physicsClientId=self.cid)
        elif mode == "off":
            pb.setJointMotorControl2(self.body, j, pb.VELOCITY_CONTROL, targetVelocity=0.0, force=0.0,
                                     physicsClientId=self.cid)
        else:
            raise ValueError(f"unknown control mode {mode!r}; available: velocity, position, off")
