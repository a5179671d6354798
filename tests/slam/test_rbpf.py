"""RBPF SLAM: motion algebra, resampling, recovery of the true pose, beating dead reckoning, determinism."""

import gymnasium as gym
import numpy as np
import pytest

import priorlib.envs  # noqa: F401
from priorlib.planning.tour import tour
from priorlib.slam import Mapper, RBPFConfig, SlamConfig
from priorlib.slam.evaluation import ate_rmse, replay
from priorlib.slam.rbpf import compose, relative_motion, systematic_resample


def drive(map_name: str, steps: int, odometry_noise=(0.05, 0.02, 0.02, 0.05), lidar_noise=0.01, seed=0):
    env = gym.make("priorlib/NavContinuous-v0", map=map_name, robot="husarion", max_steps=10 ** 6,
                   target_terminates=False, lidar_max_range=3.0, lidar_noise=lidar_noise,
                   odometry_noise=odometry_noise, obs_keys=("lidar", "pose"))
    log = tour(env, steps, seed=seed)
    return env.unwrapped, log


def test_relative_motion_and_compose_are_inverse(rng):
    for _ in range(20):
        a = np.array([*rng.uniform(-3, 3, 2), rng.uniform(-np.pi, np.pi)])
        b = np.array([*rng.uniform(-3, 3, 2), rng.uniform(-np.pi, np.pi)])
        d = relative_motion(a, b)
        np.testing.assert_allclose(compose(a[None], d[None])[0], b, atol=1e-12)


def test_systematic_resampling(rng):
    assert (systematic_resample(np.array([0.0, 1.0, 0.0]), rng) == 1).all()
    assert (systematic_resample(np.full(5, 0.2), rng) == np.arange(5)).all()
    idx = systematic_resample(np.array([0.5, 0.25, 0.25, 0.0]), rng)
    assert sorted(np.bincount(idx, minlength=4).tolist()) == [0, 1, 1, 2]


def test_rbpf_recovers_the_true_pose_on_a_noiseless_drive():
    env, log = drive("ch8_env1", 400, odometry_noise=(0.0, 0.0, 0.0, 0.0), lidar_noise=0.0)
    m = Mapper(SlamConfig(rbpf=RBPFConfig(particles=10)), env.task.spec, env.task.lidar_cfg.angles, 3.0, seed=0)
    r = replay(log, m)
    assert r["ate_dead_reckoning"] < 1e-9
    assert r["updates"] > 30
    assert r["ate"] < 0.03
    assert np.hypot(*(r["estimate"][-1, :2] - log["true"][-1, :2])) < 0.03


def test_rbpf_beats_dead_reckoning_with_noisy_odometry():
    env, log = drive("ch8_env1", 1200, odometry_noise=(0.1, 0.05, 0.05, 0.1))
    dr = ate_rmse(log["true"], log["odom"])
    m = Mapper(SlamConfig(), env.task.spec, env.task.lidar_cfg.angles, 3.0, seed=0)
    r = replay(log, m)
    assert dr > 0.1                       # the drive really drifts
    assert r["ate"] < 0.5 * dr
    assert r["accuracy"]["accuracy"] > 0.95


def test_rbpf_is_deterministic_for_a_seed():
    env, log = drive("square", 150)
    runs = []
    for _ in range(2):
        m = Mapper(SlamConfig(rbpf=RBPFConfig(particles=8)), env.task.spec, env.task.lidar_cfg.angles, 3.0, seed=3)
        runs.append(replay(log, m)["estimate"])
    np.testing.assert_array_equal(*runs)


def test_resampling_copies_particle_maps():
    env, log = drive("square", 60)
    m = Mapper(SlamConfig(rbpf=RBPFConfig(particles=4)), env.task.spec, env.task.lidar_cfg.angles, 3.0)
    replay(log, m)
    g = m.grid
    before = g.hits[2].copy()
    g.take(np.array([2, 2, 0, 1]))
    np.testing.assert_array_equal(g.hits[0], before)
    np.testing.assert_array_equal(g.hits[1], before)


def test_bad_slam_configuration_is_refused():
    with pytest.raises(ValueError, match="unknown SLAM mode 'gmap'"):
        SlamConfig(mode="gmap")
    with pytest.raises(ValueError, match="particles must be >= 1"):
        RBPFConfig(particles=0)
    with pytest.raises(ValueError, match="unknown SLAM parameter"):
        SlamConfig.from_kwargs(particle=3)
    with pytest.raises(ValueError, match="resolution must be > 0"):
        SlamConfig(resolution=0.0)
    cfg = SlamConfig.from_kwargs(mode="rbpf", particles=5, srr=0.2)
    assert cfg.rbpf.particles == 5 and cfg.rbpf.srr == 0.2
