import numpy as np
import pytest

from priorlib.envs.maps import hex_rgb, load_map
from priorlib.envs.sensors import CameraConfig, LidarConfig, lidar_scan, render_camera
from tests_helpers import analytic_square


@pytest.mark.parametrize("pose", [(2.0, 2.0, 0.0), (2.0, 2.0, 0.3), (1.1, 2.9, -2.0)])
def test_lidar_matches_analytic_square_within_1mm(pose):
    cfg = LidarConfig(beams=100, max_range=10.0)
    ranges = lidar_scan(load_map("square").geometry, np.array(pose), cfg)[0]
    expected = analytic_square(pose[0], pose[1], pose[2] + cfg.angles)
    np.testing.assert_allclose(ranges, expected, atol=1e-3)


def test_lidar_clips_to_range_and_adds_seeded_noise():
    geom = load_map("square").geometry
    cfg = LidarConfig(beams=8, max_range=1.5, min_range=0.12)
    assert np.all(lidar_scan(geom, np.array([2.0, 2.0, 0.0]), cfg) == 1.5)
    noisy = LidarConfig(beams=40, max_range=10.0, noise_std=0.01)
    a = lidar_scan(geom, np.array([2.0, 2.0, 0.0]), noisy, np.random.default_rng(1))
    b = lidar_scan(geom, np.array([2.0, 2.0, 0.0]), noisy, np.random.default_rng(1))
    np.testing.assert_array_equal(a, b)
    assert 0.003 < np.std(a - analytic_square(2, 2, noisy.angles)) < 0.02
    with pytest.raises(ValueError, match="rng"):
        lidar_scan(geom, np.array([2.0, 2.0, 0.0]), noisy)


def test_limited_fov_beams_span_the_fov():
    cfg = LidarConfig(beams=5, fov_deg=180)
    np.testing.assert_allclose(cfg.angles, np.deg2rad([-90, -45, 0, 45, 90]))


@pytest.mark.parametrize("kwargs,match", [({"beams": 0}, "beams"), ({"fov_deg": 0}, "fov_deg"),
                                          ({"min_range": 3, "max_range": 2}, "min_range"),
                                          ({"noise_std": -1}, "noise_std")])
def test_bad_lidar_config(kwargs, match):
    with pytest.raises(ValueError, match=match):
        LidarConfig(**kwargs)


@pytest.mark.parametrize("heading,wall", [(0.0, 1), (np.pi / 2, 2), (np.pi, 3), (-np.pi / 2, 0)])
def test_camera_shows_the_colour_of_the_wall_in_front(heading, wall):
    m = load_map("square")
    cfg = CameraConfig(32, 24, shade=0.0)
    img = render_camera(m.geometry, np.array([2.0, 2.0, heading]), cfg, camera_height=0.2)[0]
    assert img.shape == (24, 32, 3) and img.dtype == np.uint8
    centre = img[12, 16].astype(int)
    np.testing.assert_array_equal(centre, hex_rgb(m.walls[wall][1]))
    assert tuple(img[-1, 16]) != tuple(centre)          # the bottom row is floor


def test_lights_off_darkens_the_image():
    geom = load_map("ch4_env1").geometry
    pose = np.array([1.0, 1.0, 0.7])
    on = render_camera(geom, pose, CameraConfig(), 0.2, light=1.0).astype(float)
    off = render_camera(geom, pose, CameraConfig(), 0.2, light=0.1).astype(float)
    assert off.mean() < 0.2 * on.mean()
    with pytest.raises(ValueError, match="light"):
        render_camera(geom, pose, CameraConfig(), 0.2, light=1.5)


def test_camera_sees_a_target_cylinder_in_front_of_the_wall():
    geom = load_map("square").geometry
    extra = np.array([[[3.0, 2.0, 0.1]]])
    img = render_camera(geom, np.array([2.0, 2.0, 0.0]), CameraConfig(shade=0.0), 0.2, extra,
                        np.array([[0.2]]), np.array([[[128.0, 0.0, 192.0]]]))[0]
    # centre column: target (purple) at mid-height, wall (green) above the target's top
    assert tuple(img[13, 16]) == (128, 0, 192)
    assert tuple(img[8, 16]) == hex_rgb("#40b040")


def test_nearer_walls_look_taller():
    geom = load_map("square").geometry
    cfg = CameraConfig(32, 48, shade=0.0)
    green = hex_rgb("#40b040")

    def wall_rows(x):
        img = render_camera(geom, np.array([x, 2.0, 0.0]), cfg, 0.2)[0]
        return int(np.sum(np.all(img[:, 16] == green, axis=1)))
    assert wall_rows(3.0) > wall_rows(2.0) > wall_rows(1.0) > 0


def test_noiseless_fast_scan_equals_the_clipped_float32_scan(rng):
    from priorlib.envs import raycast
    from priorlib.envs.maps import load_map
    from priorlib.envs.sensors import LidarConfig

    geom = load_map("ch9_env1").geometry
    cfg = LidarConfig(90, 360.0, 0.2, 4.0)
    poses = np.column_stack([rng.uniform(0.5, 9.5, 50), rng.uniform(0.5, 6.0, 50), rng.uniform(-3, 3, 50)])
    raw = np.empty((50, 90))
    raycast.scan(poses, cfg.angles, geom.segs, geom.circles, cfg.max_range, raw)
    fast = np.empty((50, 90), dtype=np.float32)
    raycast.scan_clipped(poses, cfg.angles, geom.segs, geom.circles, cfg.min_range, cfg.max_range, fast)
    np.testing.assert_array_equal(fast, np.clip(raw, cfg.min_range, cfg.max_range).astype(np.float32))
