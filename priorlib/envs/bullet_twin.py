"""The pybullet twin of the 2-D world: the same map extruded to 3-D and a wheeled robot driven by wheel speeds.

It stands in for the thesis's real robot. The chassis is a cylinder of the footprint radius on two
driven wheels and two frictionless casters; (v, ω) commands become wheel velocity targets tracked
by motors with a torque limit, so wheels slip and the robot under- or overshoots. LiDAR is a batch
of ray tests, the camera is pybullet's TinyRenderer. One robot per physics client.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from priorlib.envs.pybullet_quiet import pb

from priorlib.envs.distractors import DISTRACTOR_HEIGHT, DISTRACTOR_RADIUS, DISTRACTOR_RGB
from priorlib.envs.maps import MapSpec, hex_rgb
from priorlib.envs.robots import CONTROL_DT, RobotProfile
from priorlib.envs.sensors import CameraConfig, LidarConfig

PHYSICS_DT = 1.0 / 240.0
WALL_THICKNESS = 0.004
CHASSIS_HEIGHT = 0.12
MOVING_OBSTACLE_SIZE = (0.3, 0.3, 0.4)


def _rgba(rgb: Any, alpha: float = 1.0) -> list[float]:
    return [float(c) / 255.0 for c in rgb] + [alpha]


class BulletWorld:
    """One robot in a pybullet world built from a MapSpec; the same interface as World2D."""

    backend = "pybullet"

    def __init__(self, spec: MapSpec, robot: RobotProfile, cfg: Any = None, wheel_friction: float = 0.9):
        self.spec, self.robot, self.n, self.cfg = spec, robot, 1, cfg
        self.wheel_friction = wheel_friction
        self.moving_obstacle = bool(getattr(cfg, "moving_obstacle", False))
        self.appears_at = getattr(cfg, "obstacle_on_path_at", None)   # None: the box moves from the episode's start
        self.substeps = int(round(CONTROL_DT / PHYSICS_DT))
        self.cid = pb.connect(pb.DIRECT)
        self._build()

    def _build(self) -> None:
        """(Re)build the whole world in a fresh simulation, so that every episode starts from the same physics."""
        c, cfg = self.cid, self.cfg
        pb.resetSimulation(physicsClientId=c)
        pb.setGravity(0, 0, -9.81, physicsClientId=c)
        pb.setPhysicsEngineParameter(fixedTimeStep=PHYSICS_DT, numSubSteps=1, physicsClientId=c)
        plane = pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=c)
        w, h = self.spec.size
        floor_vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=[w / 2 + 5, h / 2 + 5, 0.001],
                                         rgbaColor=[0.35, 0.35, 0.35, 1], physicsClientId=c)
        self.floor = pb.createMultiBody(0, plane, floor_vis, basePosition=[w / 2, h / 2, 0], physicsClientId=c)
        pb.changeDynamics(self.floor, -1, lateralFriction=1.0, physicsClientId=c)
        self.obstacles: list[int] = []
        self._build_map()
        self._moving: int | None = None
        self._moving_ab = np.zeros(4)
        self._moving_t = 0
        self._moving_on = False          # the box is in the room and moving
        self.moving_placed: np.ndarray | None = None   # where it appeared across the path (its two end points)
        if self.moving_obstacle:
            hx, hy, hz = (s / 2 for s in MOVING_OBSTACLE_SIZE)
            col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[hx, hy, hz], physicsClientId=c)
            vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=[hx, hy, hz], rgbaColor=[0.9, 0.45, 0.1, 1],
                                       physicsClientId=c)
            self._moving = pb.createMultiBody(0, col, vis, basePosition=[-10, -10, hz], physicsClientId=c)
            self.obstacles.append(self._moving)
        self._obstacle_set = set(self.obstacles)
        self._build_robot(self.wheel_friction)
        styles = []   # targets and distractors: seen by the camera, not by LiDAR or contacts
        if cfg is not None and cfg.visible_target:
            styles.append((cfg.target_radius, cfg.target_height, hex_rgb(cfg.target_colour)))
        styles += [(DISTRACTOR_RADIUS, DISTRACTOR_HEIGHT, DISTRACTOR_RGB)] * (cfg.distractors if cfg is not None else 0)
        self._visuals: list[int] = []
        for rad, hgt, rgb in styles:
            vis = pb.createVisualShape(pb.GEOM_CYLINDER, radius=rad, length=hgt, rgbaColor=_rgba(rgb), physicsClientId=c)
            self._visuals.append(pb.createMultiBody(0, -1, vis, basePosition=[-10, -10, hgt / 2], physicsClientId=c))
        self._stepped = False

    # ---- construction ---------------------------------------------------------------------------
    def _static_box(self, centre, half, yaw, rgb) -> int:
        c = self.cid
        col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=c)
        vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=half, rgbaColor=_rgba(rgb), physicsClientId=c)
        return pb.createMultiBody(0, col, vis, basePosition=centre,
                                  baseOrientation=pb.getQuaternionFromEuler([0, 0, yaw]), physicsClientId=c)

    def _build_map(self) -> None:
        c, s = self.cid, self.spec
        for (x1, y1, x2, y2), colour in s.walls:
            length = float(np.hypot(x2 - x1, y2 - y1))
            self.obstacles.append(self._static_box([(x1 + x2) / 2, (y1 + y2) / 2, s.wall_height / 2],
                                                   [length / 2 + WALL_THICKNESS / 2, WALL_THICKNESS / 2, s.wall_height / 2],
                                                   float(np.arctan2(y2 - y1, x2 - x1)), hex_rgb(colour)))
        for cx, cy, bw, bd, ang, colour in s.boxes:
            self.obstacles.append(self._static_box([cx, cy, s.obstacle_height / 2],
                                                   [bw / 2, bd / 2, s.obstacle_height / 2], np.deg2rad(ang),
                                                   hex_rgb(colour)))
        for cx, cy, r, colour in s.cylinders:
            col = pb.createCollisionShape(pb.GEOM_CYLINDER, radius=r, height=s.obstacle_height, physicsClientId=c)
            vis = pb.createVisualShape(pb.GEOM_CYLINDER, radius=r, length=s.obstacle_height,
                                       rgbaColor=_rgba(hex_rgb(colour)), physicsClientId=c)
            self.obstacles.append(pb.createMultiBody(0, col, vis, basePosition=[cx, cy, s.obstacle_height / 2],
                                                     physicsClientId=c))

    def _build_robot(self, wheel_friction: float) -> None:
        c, r = self.cid, self.robot
        rw = r.wheel_radius
        z_base = rw + 0.005 + CHASSIS_HEIGHT / 2
        rc = (rw + 0.005) / 2                       # caster sphere radius: touches the ground under the chassis
        base_col = pb.createCollisionShape(pb.GEOM_CYLINDER, radius=r.radius, height=CHASSIS_HEIGHT, physicsClientId=c)
        base_vis = pb.createVisualShape(pb.GEOM_CYLINDER, radius=r.radius, length=CHASSIS_HEIGHT,
                                        rgbaColor=[0.15, 0.15, 0.15, 1], physicsClientId=c)
        wheel_col = pb.createCollisionShape(pb.GEOM_CYLINDER, radius=rw, height=0.03, physicsClientId=c)
        wheel_vis = pb.createVisualShape(pb.GEOM_CYLINDER, radius=rw, length=0.03, rgbaColor=[0.05, 0.05, 0.05, 1],
                                         physicsClientId=c)
        caster_col = pb.createCollisionShape(pb.GEOM_SPHERE, radius=rc, physicsClientId=c)
        wheel_orn = pb.getQuaternionFromEuler([np.pi / 2, 0, 0])   # cylinder axis along the robot's y axis
        half = r.wheel_base / 2
        self.body = pb.createMultiBody(
            baseMass=r.mass, baseCollisionShapeIndex=base_col, baseVisualShapeIndex=base_vis,
            basePosition=[0, 0, z_base],
            linkMasses=[0.05 * r.mass, 0.05 * r.mass, 0.01, 0.01],
            linkCollisionShapeIndices=[wheel_col, wheel_col, caster_col, caster_col],
            linkVisualShapeIndices=[wheel_vis, wheel_vis, -1, -1],
            linkPositions=[[0, half, rw - z_base], [0, -half, rw - z_base],
                           [0.6 * r.radius, 0, rc - z_base], [-0.6 * r.radius, 0, rc - z_base]],
            linkOrientations=[wheel_orn, wheel_orn, [0, 0, 0, 1], [0, 0, 0, 1]],
            linkInertialFramePositions=[[0, 0, 0]] * 4, linkInertialFrameOrientations=[[0, 0, 0, 1]] * 4,
            linkParentIndices=[0, 0, 0, 0],
            linkJointTypes=[pb.JOINT_REVOLUTE, pb.JOINT_REVOLUTE, pb.JOINT_FIXED, pb.JOINT_FIXED],
            linkJointAxis=[[0, 0, 1], [0, 0, 1], [0, 0, 1], [0, 0, 1]], physicsClientId=c)
        self.z_base = z_base
        for link in (0, 1):
            pb.changeDynamics(self.body, link, lateralFriction=wheel_friction, rollingFriction=0.0,
                              spinningFriction=0.0, physicsClientId=c)
        for link in (2, 3):
            pb.changeDynamics(self.body, link, lateralFriction=0.0, rollingFriction=0.0, spinningFriction=0.0,
                              physicsClientId=c)
        self.max_torque = 2.0 * r.mass * 9.81 * rw
        for j in (0, 1):
            pb.setJointMotorControl2(self.body, j, pb.VELOCITY_CONTROL, targetVelocity=0, force=self.max_torque,
                                     physicsClientId=c)

    # ---- state ----------------------------------------------------------------------------------
    @property
    def pose(self) -> np.ndarray:
        """(1, 3) true pose (x, y, yaw) from the physics engine."""
        pos, orn = pb.getBasePositionAndOrientation(self.body, physicsClientId=self.cid)
        yaw = pb.getEulerFromQuaternion(orn)[2]
        return np.array([[pos[0], pos[1], yaw]])

    def set_pose(self, idx: np.ndarray, poses: np.ndarray) -> None:
        """Teleport the robot (at rest) to poses[0]."""
        x, y, th = (float(v) for v in np.atleast_2d(poses)[0])
        if self._stepped:
            self._build()
        c = self.cid
        pb.resetBasePositionAndOrientation(self.body, [x, y, self.z_base], pb.getQuaternionFromEuler([0, 0, th]),
                                           physicsClientId=c)
        pb.resetBaseVelocity(self.body, [0, 0, 0], [0, 0, 0], physicsClientId=c)
        for j in (0, 1):
            pb.resetJointState(self.body, j, 0.0, 0.0, physicsClientId=c)

    def reset_dynamic(self, rng: np.random.Generator, keep_clear: np.ndarray | None = None) -> None:
        """New path for the moving obstacle (two free points away from ``keep_clear`` (x, y) points)."""
        if self._moving is None:
            return
        self.moving_placed = None
        if self.appears_at is not None:                  # parked outside the room until it appears on the path
            self._moving_on = False
            pb.resetBasePositionAndOrientation(self._moving, [-10, -10, MOVING_OBSTACLE_SIZE[2] / 2], [0, 0, 0, 1],
                                               physicsClientId=self.cid)
            return
        self._moving_on = True
        for _ in range(100):
            ab = self.spec.sample_free(rng, 2, 0.45).ravel()
            if keep_clear is None or min(np.hypot(*(keep_clear - ab[:2]).T).min(),
                                         np.hypot(*(keep_clear - ab[2:]).T).min()) > 0.9:
                break
        self._moving_ab, self._moving_t = ab, 0
        self._place_moving()

    def place_moving_across(self, robot_xy: np.ndarray, target_xy: np.ndarray, half_sweep: float = 0.5) -> bool:
        """Put the moving box on the robot–target segment, halfway, sliding across it (±``half_sweep`` m, starting on
        the path). Skipped (False) when the robot is under 1 m from the target: the box would land on it."""
        if self._moving is None:
            raise ValueError("place_moving_across needs moving_obstacle=True")
        d = np.asarray(target_xy, float) - np.asarray(robot_xy, float)
        dist = float(np.hypot(*d))
        if dist < 1.0:
            return False
        mid = np.asarray(robot_xy, float) + 0.5 * d
        u = np.array([-d[1], d[0]]) / dist
        self._moving_ab = np.concatenate([mid - half_sweep * u, mid + half_sweep * u])
        self._moving_t = int(round(np.pi / 2 / 0.05))      # s = 1/2: the middle of the sweep, on the path
        self._moving_on = True
        self.moving_placed = self._moving_ab.copy()
        self._place_moving()
        return True

    def _place_moving(self) -> None:
        a, b = self._moving_ab[:2], self._moving_ab[2:]
        s = 0.5 - 0.5 * np.cos(0.05 * self._moving_t)
        p = a + s * (b - a)
        pb.resetBasePositionAndOrientation(self._moving, [p[0], p[1], MOVING_OBSTACLE_SIZE[2] / 2], [0, 0, 0, 1],
                                           physicsClientId=self.cid)

    # ---- acting ---------------------------------------------------------------------------------
    def move(self, v: np.ndarray, w: np.ndarray) -> np.ndarray:
        """Track (v, ω) with the wheel motors for one control step; True if the chassis touched an obstacle."""
        c, r = self.cid, self.robot
        v, w = float(np.ravel(v)[0]), float(np.ravel(w)[0])
        # joint axis z of a wheel rotated +90° about x points along -y: positive speed rolls backwards
        left = -(v - w * r.wheel_base / 2) / r.wheel_radius
        right = -(v + w * r.wheel_base / 2) / r.wheel_radius
        pb.setJointMotorControlArray(self.body, [0, 1], pb.VELOCITY_CONTROL, targetVelocities=[left, right],
                                     forces=[self.max_torque] * 2, physicsClientId=c)
        if self._moving is not None and self._moving_on:
            self._moving_t += 1
            self._place_moving()
        crashed = False
        self._stepped = True
        for k in range(self.substeps):
            pb.stepSimulation(physicsClientId=c)
            if k % 4 == 3 or k == self.substeps - 1:
                if any(cp[2] in self._obstacle_set for cp in pb.getContactPoints(bodyA=self.body, physicsClientId=c)):
                    crashed = True
                    break
        return np.array([crashed])

    # ---- sensing --------------------------------------------------------------------------------
    def scan(self, cfg: LidarConfig, rng: np.random.Generator | None, idx: np.ndarray | None = None) -> np.ndarray:
        """(1, beams) LiDAR ranges by a batch of ray tests from the chassis centre (rays start at its rim)."""
        x, y, th = self.pose[0]
        z = min(self.z_base + CHASSIS_HEIGHT / 2 + 0.02, self.spec.wall_height * 0.9)
        ang = th + cfg.angles
        d = np.column_stack([np.cos(ang), np.sin(ang)])
        start_off = self.robot.radius + 0.005
        starts = np.column_stack([x + start_off * d[:, 0], y + start_off * d[:, 1], np.full(len(ang), z)])
        ends = np.column_stack([x + cfg.max_range * d[:, 0], y + cfg.max_range * d[:, 1], np.full(len(ang), z)])
        hits = pb.rayTestBatch(starts.tolist(), ends.tolist(), physicsClientId=self.cid)
        frac = np.array([h[2] if h[0] >= 0 else 1.0 for h in hits])
        dist = start_off + frac * (cfg.max_range - start_off)
        if cfg.noise_std > 0:
            dist = dist + cfg.noise_std * rng.standard_normal(dist.shape)
        return np.clip(dist, cfg.min_range, cfg.max_range)[None].astype(np.float32)

    def _place_visuals(self, extra: np.ndarray, extra_h: np.ndarray) -> None:
        for k in range(min(extra.shape[1], len(self._visuals))):
            x, y, _ = (float(v) for v in extra[0, k])
            pb.resetBasePositionAndOrientation(self._visuals[k], [x, y, float(extra_h[0, k]) / 2], [0, 0, 0, 1],
                                               physicsClientId=self.cid)

    def image(self, cfg: CameraConfig, extra: np.ndarray, extra_h: np.ndarray, extra_rgb: np.ndarray,
              light: float, idx: np.ndarray | None = None) -> np.ndarray:
        """(1, H, W, 3) uint8 TinyRenderer image from the camera at the robot's centre, camera height, heading."""
        self._place_visuals(extra, extra_h)
        x, y, th = self.pose[0]
        hgt = self.robot.camera_height
        eye = [x, y, hgt]
        tgt = [x + np.cos(th), y + np.sin(th), hgt]
        view = pb.computeViewMatrix(eye, tgt, [0, 0, 1], physicsClientId=self.cid)
        vfov = np.rad2deg(2 * np.arctan(np.tan(np.deg2rad(cfg.fov_deg) / 2) * cfg.height / cfg.width))
        proj = pb.computeProjectionMatrixFOV(vfov, cfg.width / cfg.height, self.robot.radius + 0.01,
                                             cfg.max_distance, physicsClientId=self.cid)
        _, _, rgba, _, seg = pb.getCameraImage(
            cfg.width, cfg.height, view, proj, renderer=pb.ER_TINY_RENDERER, shadow=0,
            lightDirection=[0.3, 0.2, 1.0], lightColor=[1, 1, 1], lightAmbientCoeff=0.6 * light,
            lightDiffuseCoeff=0.4 * light, lightSpecularCoeff=0.0, physicsClientId=self.cid)
        img = np.asarray(rgba, dtype=np.uint8).reshape(cfg.height, cfg.width, 4)[..., :3].copy()
        if light < 1:      # the renderer's background (no geometry: above the walls) is no lamp: it dims too
            bg = np.asarray(seg).reshape(cfg.height, cfg.width) < 0
            img[bg] = np.round(img[bg] * light).astype(np.uint8)
        return img[None]

    def close(self) -> None:
        """Disconnect the physics client."""
        if self.cid is not None and pb.isConnected(self.cid):
            pb.disconnect(self.cid)
        self.cid = None

    def __del__(self):
        try:
            self.close()
        except Exception:  # noqa: BLE001 - interpreter shutdown
            pass
