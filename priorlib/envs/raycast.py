"""Compiled 2-D geometry kernels: rays against segments and circles, point-to-geometry distances."""

from __future__ import annotations

import numba
import numpy as np

_EPS = 1e-12


@numba.njit(cache=True, inline="always")
def _ray_segment(ox, oy, dx, dy, x1, y1, x2, y2):
    """Distance t >= 0 along the unit ray (o, d) to segment (x1, y1)-(x2, y2), or inf."""
    ex = x2 - x1
    ey = y2 - y1
    denom = dx * ey - dy * ex
    if abs(denom) < _EPS:
        return np.inf
    px = x1 - ox
    py = y1 - oy
    t = (px * ey - py * ex) / denom
    u = (px * dy - py * dx) / denom
    if t >= 0.0 and u >= 0.0 and u <= 1.0:
        return t
    return np.inf


@numba.njit(cache=True, inline="always")
def _ray_circle(ox, oy, dx, dy, cx, cy, r):
    """Distance t >= 0 along the unit ray (o, d) to the circle's boundary, or inf."""
    fx = ox - cx
    fy = oy - cy
    b = fx * dx + fy * dy
    c = fx * fx + fy * fy - r * r
    disc = b * b - c
    if disc < 0.0:
        return np.inf
    s = np.sqrt(disc)
    t = -b - s
    if t >= 0.0:
        return t
    t = -b + s
    if t >= 0.0:
        return 0.0 if c <= 0.0 else t
    return np.inf


@numba.njit(cache=True)
def point_clearance(px, py, segs, circles):
    """Distance from (px, py) to the nearest segment or circle boundary (0 inside a circle)."""
    best = np.inf
    for j in range(segs.shape[0]):
        x1 = segs[j, 0]
        y1 = segs[j, 1]
        ex = segs[j, 2] - x1
        ey = segs[j, 3] - y1
        ll = ex * ex + ey * ey
        u = 0.0
        if ll > 0.0:
            u = ((px - x1) * ex + (py - y1) * ey) / ll
            u = min(1.0, max(0.0, u))
        qx = x1 + u * ex - px
        qy = y1 + u * ey - py
        d = np.sqrt(qx * qx + qy * qy)
        if d < best:
            best = d
    for k in range(circles.shape[0]):
        qx = circles[k, 0] - px
        qy = circles[k, 1] - py
        d = max(0.0, np.sqrt(qx * qx + qy * qy) - circles[k, 2])
        if d < best:
            best = d
    return best


@numba.njit(cache=True)
def clearance(px, py, segs, circles, out):
    """Distance from each point to the nearest segment or circle boundary (0 inside a circle)."""
    for i in range(px.shape[0]):
        out[i] = point_clearance(px[i], py[i], segs, circles)


@numba.njit(cache=True, inline="always")
def _beam(ox, oy, a, segs, circles, max_range):
    """Range along the ray from (ox, oy) at angle a to the nearest segment or circle, capped at max_range."""
    dx = np.cos(a)
    dy = np.sin(a)
    best = max_range
    for j in range(segs.shape[0]):
        t = _ray_segment(ox, oy, dx, dy, segs[j, 0], segs[j, 1], segs[j, 2], segs[j, 3])
        if t < best:
            best = t
    for k in range(circles.shape[0]):
        t = _ray_circle(ox, oy, dx, dy, circles[k, 0], circles[k, 1], circles[k, 2])
        if t < best:
            best = t
    return best


@numba.njit(cache=True)
def scan(pose, rel_angles, segs, circles, max_range, out):
    """LiDAR ranges out[n, b] from pose[n] = (x, y, θ) along θ + rel_angles[b], capped at max_range."""
    for n in range(pose.shape[0]):
        for b in range(rel_angles.shape[0]):
            out[n, b] = _beam(pose[n, 0], pose[n, 1], pose[n, 2] + rel_angles[b], segs, circles, max_range)


@numba.njit(cache=True)
def scan_clipped(pose, rel_angles, segs, circles, min_range, max_range, out):
    """:func:`scan` clipped to [min_range, max_range] into a float32 ``out`` (the noiseless LiDAR in one call)."""
    for n in range(pose.shape[0]):
        for b in range(rel_angles.shape[0]):
            out[n, b] = max(_beam(pose[n, 0], pose[n, 1], pose[n, 2] + rel_angles[b], segs, circles, max_range),
                            min_range)


@numba.njit(cache=True)
def render_columns(ox, oy, oth, col_angles, row_tan, cam_h, segs, seg_h, seg_rgb, circles, circ_h, circ_rgb,
                   extra, extra_h, extra_rgb, floor_rgb, ceil_rgb, light, shade, max_dist, out):
    """Ray-cast a pinhole camera, one ray per image column, for robot n at (ox[n], oy[n], oth[n]).

    col_angles: (W,) column angles relative to the heading (left positive); row_tan: (H,) tan of the
    elevation of each row (top positive). Primitives: segments (walls, box sides), circles (cylinders)
    and per-robot extra circles extra[n] (targets, distractors), each with a height and an RGB colour.
    A pixel shows the nearest primitive whose height covers the pixel's ray at that distance, else
    the floor or the ceiling. Colours are scaled by light / (1 + shade * distance). Writes uint8 out[n].
    """
    n_seg = segs.shape[0]
    n_circ = circles.shape[0]
    n_ext = extra.shape[1]
    n_prim = n_seg + n_circ + n_ext
    W = col_angles.shape[0]
    H = row_tan.shape[0]
    dist = np.empty(n_prim)
    for n in range(ox.shape[0]):
        for w in range(W):
            a = oth[n] + col_angles[w]
            dx = np.cos(a)
            dy = np.sin(a)
            cos_off = np.cos(col_angles[w])
            for j in range(n_seg):
                dist[j] = _ray_segment(ox[n], oy[n], dx, dy, segs[j, 0], segs[j, 1], segs[j, 2], segs[j, 3])
            for k in range(n_circ):
                dist[n_seg + k] = _ray_circle(ox[n], oy[n], dx, dy, circles[k, 0], circles[k, 1], circles[k, 2])
            for k in range(n_ext):
                dist[n_seg + n_circ + k] = _ray_circle(ox[n], oy[n], dx, dy, extra[n, k, 0], extra[n, k, 1],
                                                       extra[n, k, 2])
            order = np.argsort(dist)
            for h in range(H):
                painted = False
                for q in range(n_prim):
                    p = order[q]
                    t = dist[p]
                    if t > max_dist:
                        break
                    depth = max(t * cos_off, 1e-6)
                    z = cam_h + depth * row_tan[h]
                    if p < n_seg:
                        top = seg_h[p]
                    elif p < n_seg + n_circ:
                        top = circ_h[p - n_seg]
                    else:
                        top = extra_h[n, p - n_seg - n_circ]
                    if z >= 0.0 and z <= top:
                        f = light / (1.0 + shade * t)
                        for c in range(3):
                            if p < n_seg:
                                v = seg_rgb[p, c]
                            elif p < n_seg + n_circ:
                                v = circ_rgb[p - n_seg, c]
                            else:
                                v = extra_rgb[n, p - n_seg - n_circ, c]
                            out[n, h, w, c] = np.uint8(min(255.0, v * f))
                        painted = True
                        break
                    if z < 0.0:
                        break
                if not painted:
                    if row_tan[h] < 0.0:
                        # floor: shade by the distance at which this row meets the ground
                        t = cam_h / (-row_tan[h]) / cos_off
                        f = light / (1.0 + shade * t)
                        for c in range(3):
                            out[n, h, w, c] = np.uint8(min(255.0, floor_rgb[c] * f))
                    else:
                        for c in range(3):
                            out[n, h, w, c] = np.uint8(min(255.0, ceil_rgb[c] * light))
