"""The PIRATE physics world: a pipe network as static tiles, the robot placed on the centre line, stepping."""

from __future__ import annotations

import numpy as np
from priorlib.envs.pybullet_quiet import pb
from scipy.spatial.transform import Rotation

from priorlib.envs.pirate.pipes import INNER_DIAMETER, PipeNetwork
from priorlib.envs.pirate.robot import PirateGeometry, PirateRobot

#: s. pybullet's recommended step. At 1/120 s the contact solver squeezed the clamped robot out of tight bends and
#: let joint torque push its bars through the thin wall tiles: under random and adversarial commands it left the pipe
#: through a wall, and the scripted expert (12 settling steps) completed 9 of 20 random 5-junction networks once such
#: steps end the episode (priorlib.envs.pirate.task). At 1/240 s it leaves only by backing out of the open start, and
#: the same expert completes 11 of 20 (19 of 20 with the settling and easing of priorlib.envs.pirate.expert), at
#: twice the physics cost.
PHYSICS_DT = 1.0 / 240.0
TILES_PER_SHAPE = 16   # pybullet crashes on larger visual shape arrays


def quat_from_matrix(R: np.ndarray) -> list[float]:
    """(x, y, z, w) quaternion of a rotation matrix."""
    return list(Rotation.from_matrix(R).as_quat())


def clamp_angle(geometry: PirateGeometry, gap: float = 0.0) -> float:
    """Bar angle β (rad) at which a V section touches both walls of the pipe (wheel centres 2(R − r) apart)."""
    rise = INNER_DIAMETER - 2 * geometry.wheel_radius - gap
    return float(np.arcsin(np.clip(rise / geometry.bar, -1, 1)))


class PirateWorld:
    """One physics client holding a pipe network and the robot."""

    def __init__(self, network: PipeNetwork, geometry: PirateGeometry = PirateGeometry(), gui: bool = False):
        self.cid = pb.connect(pb.GUI if gui else pb.DIRECT)
        self.geometry = geometry
        self.network: PipeNetwork | None = None
        self.robot: PirateRobot | None = None
        self.build(network)

    def build(self, network: PipeNetwork, keep_tile=None) -> None:
        """Reset the simulation with a (new) network and a fresh robot (``keep_tile(centre, rotation)`` filters
        the pipe's tiles, for cut-away pictures)."""
        c = self.cid
        pb.resetSimulation(physicsClientId=c)
        pb.setGravity(0, 0, -9.81, physicsClientId=c)
        pb.setPhysicsEngineParameter(fixedTimeStep=PHYSICS_DT, numSolverIterations=20, physicsClientId=c)
        self.network = network
        tiles = network.tiles()
        if keep_tile is not None:
            tiles = [t for t in tiles if keep_tile(t[0], t[2])]
        self.pipe_bodies = []
        for k in range(0, len(tiles), TILES_PER_SHAPE):
            chunk = tiles[k:k + TILES_PER_SHAPE]
            kw = dict(shapeTypes=[pb.GEOM_BOX] * len(chunk), halfExtents=[list(t[1]) for t in chunk],
                      collisionFramePositions=[list(t[0]) for t in chunk],
                      collisionFrameOrientations=[quat_from_matrix(t[2]) for t in chunk])
            col = pb.createCollisionShapeArray(physicsClientId=c, **kw)
            vis = pb.createVisualShapeArray(shapeTypes=kw["shapeTypes"], halfExtents=kw["halfExtents"],
                                            visualFramePositions=kw["collisionFramePositions"],
                                            visualFrameOrientations=kw["collisionFrameOrientations"],
                                            rgbaColors=[[0.75, 0.78, 0.8, 1]] * len(chunk), physicsClientId=c)
            body = pb.createMultiBody(0, col, vis, physicsClientId=c)
            pb.changeDynamics(body, -1, lateralFriction=1.0, physicsClientId=c)
            self.pipe_bodies.append(body)
        self.robot = PirateRobot(c, self.geometry)

    def place(self, s: float, roll: float = 0.0, beta: float | None = None) -> None:
        """Put the robot at arc length ``s`` (its middle module), V plane rolled by ``roll`` about the pipe axis,
        both V sections opened to bar angle ``beta`` (default: just short of touching the top wall)."""
        g, net, r = self.geometry, self.network, self.robot
        p, R = net.frame_at(s)
        Rr = R @ np.array([[1, 0, 0], [0, np.cos(roll), -np.sin(roll)], [0, np.sin(roll), np.cos(roll)]])
        down = -(INNER_DIAMETER / 2 - g.wheel_radius - 0.001)
        pos = p + Rr[:, 2] * down
        pb.resetBasePositionAndOrientation(r.body, list(pos), quat_from_matrix(Rr), physicsClientId=self.cid)
        pb.resetBaseVelocity(r.body, [0, 0, 0], [0, 0, 0], physicsClientId=self.cid)
        b = clamp_angle(g, gap=0.004) if beta is None else beta
        r.set_joint_positions({"J2": -b, "J1": 2 * b, "J4": b, "J5": -2 * b, "J3": 0.0, "J6": 0.0,
                               **{w: 0.0 for w in ("w1", "w2", "w3", "w4", "w5", "w6")}})

    def step(self, n: int = 1) -> None:
        for _ in range(n):
            pb.stepSimulation(physicsClientId=self.cid)

    def link_position(self, name: str) -> np.ndarray:
        """World position of a link's frame ('base' for the middle module)."""
        if name == "base":
            return np.array(pb.getBasePositionAndOrientation(self.robot.body, physicsClientId=self.cid)[0])
        st = pb.getLinkState(self.robot.body, self.robot.link[name], computeForwardKinematics=True,
                             physicsClientId=self.cid)
        return np.array(st[4])

    def close(self) -> None:
        if self.cid is not None and pb.isConnected(self.cid):
            pb.disconnect(self.cid)
        self.cid = None
