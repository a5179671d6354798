"""Compiled per-step motion kernels: unicycle driving with footprint collisions, and noisy odometry."""

from __future__ import annotations

import numba
import numpy as np

from priorlib.envs.raycast import point_clearance


@numba.njit(cache=True, inline="always")
def _wrap(a):
    return (a + np.pi) % (2.0 * np.pi) - np.pi


@numba.njit(cache=True)
def drive(pose, v, w, dt, radius, segs, circles, crashed):
    """Integrate (v[i], ω[i]) exactly for dt from pose[i] in place; a robot whose footprint would touch
    geometry stays put and gets crashed[i] = True."""
    for i in range(pose.shape[0]):
        x, y, th = pose[i, 0], pose[i, 1], pose[i, 2]
        th1 = th + w[i] * dt
        if abs(w[i]) < 1e-9:
            x1 = x + v[i] * dt * np.cos(th)
            y1 = y + v[i] * dt * np.sin(th)
        else:
            x1 = x + v[i] / w[i] * (np.sin(th1) - np.sin(th))
            y1 = y - v[i] / w[i] * (np.cos(th1) - np.cos(th))
        if point_clearance(x1, y1, segs, circles) < radius:
            crashed[i] = True
        else:
            crashed[i] = False
            pose[i, 0] = x1
            pose[i, 1] = y1
            pose[i, 2] = _wrap(th1)


@numba.njit(cache=True)
def odometry(before, after, odom_pose, srr, srt, str_, stt, normals, inc):
    """Noisy odometry increments inc[i] = (δrot1, δtrans, δrot2) of before[i] -> after[i], with the
    gmapping-style error model and pre-drawn standard normals[i]; odom_pose[i] is advanced in place."""
    for i in range(before.shape[0]):
        dx = after[i, 0] - before[i, 0]
        dy = after[i, 1] - before[i, 1]
        trans = np.sqrt(dx * dx + dy * dy)
        rot1 = _wrap(np.arctan2(dy, dx) - before[i, 2]) if trans > 1e-9 else 0.0
        rot2 = _wrap(after[i, 2] - before[i, 2] - rot1)
        s_trans = srr * trans + srt * (abs(rot1) + abs(rot2))
        n_rot1 = rot1 + (stt * abs(rot1) + str_ * trans) * normals[i, 0]
        n_trans = trans + s_trans * normals[i, 1]
        n_rot2 = rot2 + (stt * abs(rot2) + str_ * trans) * normals[i, 2]
        inc[i, 0] = n_rot1
        inc[i, 1] = n_trans
        inc[i, 2] = n_rot2
        th = odom_pose[i, 2] + n_rot1
        odom_pose[i, 0] += n_trans * np.cos(th)
        odom_pose[i, 1] += n_trans * np.sin(th)
        odom_pose[i, 2] = _wrap(th + n_rot2)


@numba.njit(cache=True)
def target_geometry(pose, target, dist, heading):
    """Distance dist[i] from robot i to its target and |heading error| heading[i] (rad) towards it."""
    for i in range(pose.shape[0]):
        dx = target[i, 0] - pose[i, 0]
        dy = target[i, 1] - pose[i, 1]
        dist[i] = np.sqrt(dx * dx + dy * dy)
        heading[i] = abs(_wrap(np.arctan2(dy, dx) - pose[i, 2]))


@numba.njit(cache=True)
def target_in_robot_frame(pose, target, out):
    """The target of each robot in its own frame (x forward, y left) into float32 ``out``."""
    for i in range(pose.shape[0]):
        dx = target[i, 0] - pose[i, 0]
        dy = target[i, 1] - pose[i, 1]
        c = np.cos(pose[i, 2])
        s = np.sin(pose[i, 2])
        out[i, 0] = c * dx + s * dy
        out[i, 1] = -s * dx + c * dy
