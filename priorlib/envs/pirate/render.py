"""Pictures of PIRATE: a cut-away view of the robot in its pipe (the pipe's near half removed)."""

from __future__ import annotations

import numpy as np
from priorlib.envs.pybullet_quiet import pb

from priorlib.envs.pirate.world import PirateWorld


def robot_view(world: PirateWorld, width: int = 480, height: int = 320, distance: float = 0.5, yaw: float = 50.0,
               pitch: float = -30.0) -> np.ndarray:
    """An RGB image of the robot's current pose, looking at its middle module from outside the pipe."""
    c, r = world.cid, world.robot
    target = world.link_position("base")
    view = pb.computeViewMatrixFromYawPitchRoll(target.tolist(), distance, yaw, pitch, 0, 2, physicsClientId=c)
    eye = -np.linalg.inv(np.asarray(view).reshape(4, 4).T[:3, :3]) @ np.asarray(view).reshape(4, 4).T[:3, 3]
    # a copy of the scene without the tiles that face the camera
    copy = PirateWorld.__new__(PirateWorld)
    copy.cid = pb.connect(pb.DIRECT)
    copy.geometry = world.geometry
    copy.build(world.network, keep_tile=lambda centre, rot: np.dot(rot[:, 2], eye - centre) < 0.01)
    pos, orn = pb.getBasePositionAndOrientation(r.body, physicsClientId=c)
    pb.resetBasePositionAndOrientation(copy.robot.body, pos, orn, physicsClientId=copy.cid)
    q, _ = r.joint_states()
    copy.robot.set_joint_positions(dict(zip(r.joint, q)))
    proj = pb.computeProjectionMatrixFOV(50, width / height, 0.01, 5.0, physicsClientId=copy.cid)
    _, _, rgba, _, _ = pb.getCameraImage(width, height, view, proj, renderer=pb.ER_TINY_RENDERER,
                                         lightDirection=[0.4, -0.3, 1.0], physicsClientId=copy.cid)
    copy.close()
    return np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[..., :3].copy()
