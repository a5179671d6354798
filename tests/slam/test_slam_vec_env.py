"""SLAM for batched robots: SlamWrapper's rewards and stats with one robot, one private map per robot, resets of
finished robots only, the map term's sign and its absence at terminal / truncated steps, FlattenVecObs and DDPG."""

import numpy as np
import pytest

from priorlib.envs.tasks import task_kwargs
from priorlib.envs.navigation import NavigationEnv
from priorlib.envs.vec import BatchedNavVecEnv, FlattenVecObs
from priorlib.slam.grid import LN2
from priorlib.slam.mapper import Mapper, SlamConfig
from priorlib.slam.vec import SlamVecEnv, make_slam_train_env
from priorlib.slam.wrapper import SlamWrapper

STATS = ("entropy", "entropy_8_13", "entropy_8_13_interior", "completeness", "updated")


def room(**overrides):
    """small_room with 30-step episodes: random actions crash, reach and time out within 200 steps."""
    return task_kwargs("small_room", **{"max_steps": 30, **overrides})


def random_actions(n_robots, steps, seed=0):
    return np.random.default_rng(seed).uniform([0, -1], [1, 1], (steps, n_robots, 2)).astype(np.float32)


# ---- one robot: exactly SlamWrapper ------------------------------------------------------------------
@pytest.mark.parametrize("slam, map_reward, on_trunc", [
    ({"mode": "known_pose"}, "entropy_8_13_interior", False),
    ({"mode": "known_pose", "rbpf_cadence": True}, "completeness_gain", True),
    ({"mode": "odometry"}, "entropy_8_13", True),
    ({"mode": "rbpf", "particles": 3}, "entropy_reduction", True),
])
def test_one_robot_pays_and_reports_what_slam_wrapper_does(slam, map_reward, on_trunc):
    """Same seed, same actions, SB3-style resets on both sides: same rewards, stats, poses and episode ends
    (the noisy LiDAR and odometry draw from one generator in the same order in both envs)."""
    kw = room(lidar_noise=0.01)
    wkw = dict(map_reward=map_reward, map_weight=2.0, seed=3, map_reward_on_truncation=on_trunc)
    single = SlamWrapper(NavigationEnv(**kw), slam, **wkw)
    vec = SlamVecEnv(BatchedNavVecEnv(1, **kw), slam, **wkw)
    vec.seed(7)
    vec.reset()
    single.reset(seed=7)
    assert vec.reset_infos[0]["slam"]["entropy"] == single.slam_info()["entropy"]
    ends = []
    for a in random_actions(1, 200)[:, 0]:
        _, r, done, infos = vec.step(a[None])
        _, r1, term, trunc, info1 = single.step(a)
        assert bool(done[0]) == (term or trunc)
        assert r[0] == pytest.approx(r1, rel=1e-6, abs=1e-6)          # float32 there, float here
        for k in STATS:
            assert infos[0]["slam"][k] == info1["slam"][k], k
        np.testing.assert_array_equal(infos[0]["slam"]["pose"], info1["slam"]["pose"])
        if term or trunc:
            ends.append(info1["outcome"])
            assert infos[0]["outcome"] == info1["outcome"]
            single.reset()                                             # what SB3's auto-reset does
            assert vec.slam_info(0)["entropy"] == single.slam_info()["entropy"]   # the new first scan, fresh map
            np.testing.assert_array_equal(vec.mappers[0].grid.visits, single.mapper.grid.visits)
    assert {"crashed", "timeout"} <= set(ends)                         # both kinds of end were compared


# ---- several robots: one map each ----------------------------------------------------------------------
def test_each_mapper_sees_only_its_own_robot():
    """Three robots turning at different rates from fixed starts (no noise, no episode ends): each robot's map
    is the one a one-robot env builds from the same start and actions, and the three maps differ."""
    kw = room(max_steps=500, target_terminates=False, odometry_noise=(0, 0, 0, 0))
    starts = [{"start": (0.6, 0.6, 0.0), "target": (1.5, 1.5)}, {"start": (1.4, 0.6, 1.0), "target": (0.5, 1.5)},
              {"start": (1.0, 1.4, -2.0), "target": (1.0, 0.4)}]
    actions = np.array([[0.0, 1.0], [0.0, -0.4], [0.0, 0.1]], np.float32)
    vec = SlamVecEnv(BatchedNavVecEnv(3, seed=0, **kw), map_reward="entropy_8_13_interior")
    vec.set_options(starts)
    vec.reset()
    for _ in range(12):
        _, _, done, _ = vec.step(actions)
        assert not done.any()
    for i in range(3):
        solo = SlamVecEnv(BatchedNavVecEnv(1, seed=0, **kw))
        solo.set_options([starts[i]])
        solo.reset()
        for _ in range(12):
            solo.step(actions[i][None])
        np.testing.assert_array_equal(vec.mappers[i].grid.visits, solo.mappers[0].grid.visits)
        np.testing.assert_array_equal(vec.mappers[i].grid.hits, solo.mappers[0].grid.hits)
    ent = [m.entropy for m in vec.mappers]
    assert len(set(ent)) == 3
    for i in range(3):
        for j in range(i):
            assert not np.array_equal(vec.mappers[i].grid.visits, vec.mappers[j].grid.visits)


def test_a_finished_episode_resets_only_that_robots_map():
    """Robot 0 drives into the west wall, robot 1 turns on the spot: at robot 0's crash its info still holds the
    old map's stats, then its mapper holds only the new episode's first scan; robot 1's map keeps growing."""
    kw = room(max_steps=500, target_terminates=False)
    vec = SlamVecEnv(BatchedNavVecEnv(2, seed=0, **kw), map_reward="entropy_8_13_interior")
    vec.set_options([{"start": (0.5, 1.0, np.pi), "target": (1.5, 1.0)},
                     {"start": (1.5, 1.0, 0.0), "target": (0.5, 1.0)}])
    obs = vec.reset()
    actions = np.array([[1.0, 0.0], [0.0, 1.0]], np.float32)
    for step in range(1, 30):
        before = [m.grid.visits.sum() for m in vec.mappers]
        obs, _, done, infos = vec.step(actions)
        if done[0]:
            break
        assert not done[1]
    assert done[0] and infos[0]["outcome"] == "crashed" and not done[1] and step > 1
    assert infos[0]["slam"]["entropy"] < vec.reset_infos[0]["slam"]["entropy"]   # the finished map, not a new one
    task = vec.venv.task
    fresh = Mapper(SlamConfig(mode="known_pose"), task.spec, task.lidar_cfg.angles, task.lidar_cfg.max_range)
    fresh.reset(task.world.pose[0], np.asarray(obs["lidar"][0], float))
    np.testing.assert_array_equal(vec.mappers[0].grid.visits, fresh.grid.visits)
    assert vec.slam_info(0)["entropy"] == fresh.entropy
    assert vec.mappers[1].grid.visits.sum() > before[1] > 0                 # robot 1 just added a scan
    assert vec.slam_info(1)["entropy"] == infos[1]["slam"]["entropy"] < fresh.entropy


# ---- the map term: where it is paid, and its sign ---------------------------------------------------------
@pytest.mark.parametrize("weight, on_trunc", [(1.0, False), (-1.0, False), (0.5, True)])
def test_map_term_sign_and_no_term_at_terminal_or_truncated_steps(weight, on_trunc):
    """Against the same batch without SLAM: + weight · r3_int on running steps (weight > 0: a penalty), nothing on
    terminated steps, and on truncated ones only with map_reward_on_truncation."""
    kw = room(max_steps=20)
    bare = BatchedNavVecEnv(4, seed=5, **kw)
    vec = SlamVecEnv(BatchedNavVecEnv(4, seed=5, **kw), map_reward="entropy_8_13_interior", map_weight=weight,
                     map_reward_on_truncation=on_trunc)
    bare.reset()
    vec.reset()
    seen = {"running": 0, "terminated": 0, "truncated": 0}
    for a in random_actions(4, 60, seed=1):
        _, r0, d0, i0 = bare.step(a)
        _, r, d, infos = vec.step(a)
        np.testing.assert_array_equal(d, d0)
        for i in range(4):
            extra, r3 = float(r[i]) - float(r0[i]), infos[i]["slam"]["entropy_8_13_interior"]
            assert -0.5 * LN2 <= r3 < 0
            kind = "running" if not d[i] else "truncated" if infos[i]["TimeLimit.truncated"] else "terminated"
            seen[kind] += 1
            paid = kind == "running" or (kind == "truncated" and on_trunc)
            assert extra == pytest.approx(weight * r3 if paid else 0.0, abs=2e-5), kind
            if paid:
                assert np.sign(extra) == -np.sign(weight)     # +λ_H: a penalty; −λ_H (literal Eq. 8.14): a bonus
            if d[i]:
                assert infos[i]["episode"]["r"] == pytest.approx(i0[i]["episode"]["r"] + infos[i]["episode"]["map_r"])
    assert min(seen.values()) > 0


def test_refuses_what_it_cannot_map():
    with pytest.raises(ValueError, match="unknown map_reward 'entropy'; available: none, entropy_reduction"):
        SlamVecEnv(BatchedNavVecEnv(1, **room()), map_reward="entropy")
    with pytest.raises(ValueError, match="observes only target_rel"):
        SlamVecEnv(BatchedNavVecEnv(1, **room(obs_keys=("target_rel",))))
    flat = FlattenVecObs(BatchedNavVecEnv(1, **room()))
    with pytest.raises(ValueError, match="needs the batched env.s Dict observations .put it inside FlattenVecObs"):
        SlamVecEnv(flat)
    with pytest.raises(ValueError, match="unknown SLAM mode"):
        SlamVecEnv(BatchedNavVecEnv(1, **room()), {"mode": "gmapping"})


# ---- in the training stack ---------------------------------------------------------------------------------
def test_under_flatten_obs_the_mapper_gets_metres_and_the_agent_scaled_values():
    env = make_slam_train_env("small_room", 2, seed=0)
    obs = env.reset()
    slam = env.venv
    assert isinstance(slam, SlamVecEnv) and slam.map_reward == "entropy_8_13_interior"
    assert not slam.map_reward_on_truncation and slam.slam_cfg.mode == "known_pose"
    assert obs.shape == (2, 24) and obs.min() >= -1 and obs.max() <= 1
    lo, hi = slam.observation_space["lidar"].low[0], slam.observation_space["lidar"].high[0]
    task = slam.venv.task
    metres = task.world.scan(task.lidar_cfg, None)                     # no LiDAR noise: the scan observed
    np.testing.assert_allclose(lo + (obs[:, :20] + 1) * (hi - lo) / 2, metres, atol=1e-5)   # what the agent sees
    first = Mapper(slam.slam_cfg, task.spec, task.lidar_cfg.angles, hi)
    first.reset(task.world.pose[0], metres[0])
    np.testing.assert_array_equal(first.grid.visits, slam.mappers[0].grid.visits)      # what the mapper saw
    for _ in range(40):
        obs, _, done, infos = env.step(np.tile([1.0, 0.3], (2, 1)).astype(np.float32))
        for i in np.flatnonzero(done):
            assert infos[i]["terminal_observation"].shape == (24,) and "slam" in infos[i]


def test_ddpg_learns_on_batched_slam_robots():
    from priorlib.agents.config import AgentConfig
    from priorlib.agents.deep import make_agent
    from priorlib.agents.training import EpisodeLogger

    env = make_slam_train_env("small_room", 4, seed=0)
    model = make_agent(AgentConfig("ddpg", net_arch=(8,), learning_starts=100), env, seed=0)
    log = EpisodeLogger()
    model.learn(500, callback=log)
    assert model.num_timesteps >= 500 and log.episodes > 0
    assert all(-0.5 * LN2 <= m.entropy_8_13_interior < 0 for m in env.venv.mappers)
    env.close()


# ---- chapter 9: SLAM observation keys and the completion stop ----------------------------------------
@pytest.mark.parametrize("complete_at", [0.8, 0.9])
def test_one_robot_observes_and_completes_as_slam_wrapper_does(complete_at):
    """slam_pose / map_left / steps_left and the stop at ζ >= complete_at (paying r_complete alone): the same
    observations, rewards and ends as SlamWrapper's, including the terminal observations of finished episodes."""
    kw = room(lidar_noise=0.01, max_steps=40)
    keys = ("slam_pose", "map_left", "steps_left")
    wkw = dict(map_reward="completeness_gain", map_weight=100.0, seed=3, obs_keys=keys, complete_at=complete_at,
               r_complete=50.0)
    single = SlamWrapper(NavigationEnv(**kw), {"mode": "known_pose"}, **wkw)
    vec = SlamVecEnv(BatchedNavVecEnv(1, **kw), {"mode": "known_pose"}, **wkw)
    vec.seed(7)
    obs = vec.reset()
    obs1, _ = single.reset(seed=7)
    for k in keys:
        np.testing.assert_array_equal(obs[k][0], obs1[k])
    ends = []
    for a in random_actions(1, 400, seed=1)[:, 0]:
        obs, r, done, infos = vec.step(a[None])
        obs1, r1, term, trunc, info1 = single.step(a)
        assert bool(done[0]) == (term or trunc) and r[0] == pytest.approx(r1, rel=1e-6, abs=1e-6)
        if term or trunc:
            ends.append(info1["outcome"])
            assert infos[0]["outcome"] == info1["outcome"]
            for k in keys:
                np.testing.assert_array_equal(infos[0]["terminal_observation"][k], obs1[k])
            if info1["outcome"] == "map_completed":
                assert r[0] == 50.0 and not infos[0]["TimeLimit.truncated"]
            obs1, _ = single.reset()
        for k in keys:
            np.testing.assert_array_equal(obs[k][0], obs1[k])
    assert "map_completed" in ends and len(set(ends)) >= 2


def test_the_curiosity_reward_is_paid_on_the_estimated_pose():
    """CuriosityVecEnv adds, per robot, exactly what a CuriosityReward fed the same estimates and scans pays, and
    nothing on a crash; its buffer restarts from the new episode's start."""
    from priorlib.rewards.curiosity import CuriosityConfig, CuriosityReward
    from priorlib.slam.vec import CuriosityVecEnv

    kw = room(max_steps=60, target_terminates=False)
    cfg = CuriosityConfig(k=0.4, wall_distance=0.2)
    plain = SlamVecEnv(BatchedNavVecEnv(2, seed=0, **kw))
    cur = CuriosityVecEnv(SlamVecEnv(BatchedNavVecEnv(2, seed=0, **kw)), cfg)
    plain.reset()
    cur.reset()
    mirror = [CuriosityReward(cfg, i) for i in range(2)]
    for i, m in enumerate(mirror):
        m.start(plain.slam_info(i)["pose"][:2])
    paid, crashes = 0.0, 0
    for a in random_actions(2, 150, seed=2):
        obs, r0, done, info0 = plain.step(a)
        _, r, done1, infos = cur.step(a)
        assert np.array_equal(done, done1)
        for i in range(2):
            if done[i] and infos[i]["outcome"] == "crashed":
                expect, crashes = 0.0, crashes + 1
            else:
                scan = infos[i]["terminal_observation"]["lidar"] if done[i] else obs["lidar"][i]
                expect, _ = mirror[i].step(np.asarray(info0[i]["slam"]["pose"][:2]), float(np.min(scan)))
            assert r[i] - r0[i] == pytest.approx(expect, abs=1e-5)
            paid += expect
            if done[i]:
                mirror[i].start(plain.slam_info(i)["pose"][:2])
    assert paid > 0 and crashes >= 1


def test_make_slam_train_env_flattens_the_slam_keys_and_adds_curiosity():
    from priorlib.slam.vec import CuriosityVecEnv

    env = make_slam_train_env("small_room", 2, seed=0, map_reward="none", slam_obs_keys=("slam_pose", "map_left",
                                                                                        "steps_left"),
                              complete_at=0.93, curiosity=True)
    assert isinstance(env.venv, CuriosityVecEnv)
    base = task_kwargs("small_room")
    assert env.observation_space.shape == (base["lidar_beams"] + 2 + 2 + 3 + 1 + 1,)
    obs = env.reset()
    assert obs.shape == (2, env.observation_space.shape[0]) and np.all(np.abs(obs) <= 1.0 + 1e-6)
    env.close()
    with pytest.raises(ValueError, match="unknown SLAM obs_keys"):
        make_slam_train_env("small_room", 1, seed=0, slam_obs_keys=("map",))


def test_the_map_logger_records_each_training_episodes_final_completeness():
    from priorlib.agents.config import AgentConfig
    from priorlib.agents.deep import make_agent
    from priorlib.agents.training import EpisodeLogger, EpisodeMapLogger
    from stable_baselines3.common.callbacks import CallbackList

    env = make_slam_train_env("small_room", 2, seed=0, map_reward="completeness_gain", map_weight=100.0,
                              slam_obs_keys=("map_left",), complete_at=0.9)
    model = make_agent(AgentConfig("td3", net_arch=(16, 16), learning_starts=50, batch_size=16), env, seed=0)
    log, maps = EpisodeLogger(), EpisodeMapLogger()
    model.learn(300, callback=CallbackList([log, maps]))
    out = log.arrays()["outcomes"]
    assert len(maps.completeness) == len(out) > 2
    z = np.asarray(maps.completeness)
    assert np.all((0 <= z) & (z <= 1))
    assert np.all(z[out == 5] >= 0.9)                # map_completed episodes ended at ζ >= complete_at
    assert np.all(z[out != 5] < 0.9)
