"""The chapters' navigation tasks by name: map, robot, actions, sensors, reward and episode length, one entry each.

A task is the keyword set of a :class:`~priorlib.envs.task.NavConfig`. Every chapter takes its task from here
(adding a task is one :func:`register_task` call or one :data:`TASKS` entry); agents, SLAM and the chapters
build their envs from the same entry:

* ``ch4_env1`` — chapter 4's Env-1 (4 m × 4 m), TurtleBot3, three discrete commands, 40 beams, Eq. 4.6
  with η1 = 0.18 and ±50 terminal rewards (the public ch4 code's values; the thesis gives none), 600 steps,
  observed as LiDAR + target + previous command (the learning presets' task);
* ``ch4_srl`` — the same room as chapter 4's RL conditions see it: camera and LiDAR for the State-Net, the pose
  and target for the pose baseline, episodes from the map's fixed start to target 1 (the episode length is the
  chapter profile's);
* ``ch5_env1`` — the same room with continuous (v, ω), Eq. 5.6 with ζ = 10, ±10 and a timeout paid and
  ended like a crash, d_min = 0.4 m (the public ch5 code's values), 600 steps;
* ``ch5_srl`` — that room as chapter 5's runs see it (camera and LiDAR for the State-Net, target and previous
  command beside the learned state), random starts and targets;
* ``ch6_arena3`` / ``ch6_arena8`` — §6.5.2's camera arena (48 × 48 pixels, Pioneer), 3 or 8 commands, Eq. 6.14
  with the spec's constants, 200 steps;
* ``ch8_env1`` — chapter 8's Env-1 (4.5 m × 4 m, an internal wall and a box), Husarion, 100 beams at
  3 m, the TD agent's reward of Eq. 8.14: λ_TD · (d_{t−1} − d_t) with λ_TD = 10, ±100, a timeout paid and
  ended like a crash (the thesis gives no coefficient; these are the reproduction spec's decisions, A8.2),
  400 steps;
* ``ch9_explore`` — chapter 9's exploring Husarion in its Env-1: 80 beams to 10 m, no target, the proximity crash
  (0.2 m) at −100, nothing for a timeout (the map terms and the completion are the SLAM wrappers'), 500 steps;
* ``small_room`` / ``small_room_discrete`` — a 2 m × 2 m room with targets 0.5–1.2 m away, continuous or
  three discrete commands (tests: learning within a minute).

Light module: names and keywords load with numpy and the reward classes alone (the world, SB3 and torch load
when an env is built). :func:`fixed_pairs` draws a test set once from a seed; :func:`make_env` builds one robot,
:func:`make_train_env` a batch of robots stepped together.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from priorlib.rewards.navigation import WeightedSum

OBS_KEYS = ("lidar", "target_rel", "prev_action")
TEST_SEED = 20261215          # the seed every fixed test set is drawn from
TEST_PAIRS = 50

#: Eq. 4.6 (η1 = 0.18, the public code's distance multiplier) and Eq. 4.7's variant for Fig. 4.9. The thesis gives no
#: r_reached / r_crashed; ±200 (not the public code's 50) so that in every chapter-4 map reaching along the straight
#: line beats staying to the step limit, and staying beats crashing, by a clear margin in DQN's discounted return
#: (``ch04.reward_incentives``; with ±50 crashing at once was the optimal policy in Env-4 and paid better than
#: searching to the limit in Env-1).
CH4_REWARD_DISTANCE = dict(name="distance_exp", eta=0.18, r_reached=200.0, r_crashed=-200.0)
CH4_REWARD_ORIENTATION = dict(name="orientation_exp", eta=0.5, r_reached=200.0, r_crashed=-200.0)
CH4_TARGET_ID = 1
#: Eq. 5.6 with the public ch5 code's constants (ζ = 10, ±10, a timeout paid as a crash).
CH5_REWARD = dict(name="distance_difference", zeta=10.0, r_reached=10.0, r_crashed=-10.0, r_timeout=-10.0)
#: Eq. 6.14's constants (spec D4): a crash costs more than the longest drive's accumulated −ηd.
CH6_REWARD = dict(name="negative_distance", eta=0.05, r_reached=1.0, r_crashed=-10.0)
#: Chapter 9: the crash's reward, the proximity that counts as one, the LiDAR and what the learner observes.
CH9_R_CRASHED = -100.0
CH9_CRASH_RANGE = 0.20
CH9_LIDAR_BEAMS = 80
CH9_OBS_KEYS = ("lidar", "prev_action")

TASKS: dict[str, dict[str, Any]] = {
    "ch4_env1": dict(map="ch4_env1", robot="turtlebot3_waffle_pi", actions="discrete3", lidar_beams=40,
                     max_steps=600, d_min=0.3, obs_keys=OBS_KEYS, reward=dict(CH4_REWARD_DISTANCE)),
    "ch4_srl": dict(map="ch4_env1", robot="turtlebot3_waffle_pi", actions="discrete3", camera=True, lidar_beams=40,
                    visible_target=False, map_starts=True, map_target_ids=(CH4_TARGET_ID,), d_min=0.3,
                    obs_keys=("camera", "lidar", "pose", "target"), reward=CH4_REWARD_DISTANCE),
    "ch5_env1": dict(map="ch4_env1", robot="turtlebot3_waffle_pi", actions="continuous", lidar_beams=40,
                     max_steps=600, d_min=0.4, obs_keys=OBS_KEYS, reward=dict(CH5_REWARD)),
    "ch5_srl": dict(map="ch4_env1", robot="turtlebot3_waffle_pi", actions="continuous", camera=True, lidar_beams=40,
                    visible_target=False, d_min=0.4, max_steps=600, reward=CH5_REWARD,
                    obs_keys=("camera", "lidar", "pose", "target", "prev_action")),
    "ch8_env1": dict(map="ch8_env1", robot="husarion", actions="continuous", lidar_beams=100, lidar_max_range=3.0,
                     max_steps=400, obs_keys=OBS_KEYS,
                     reward=dict(name="distance_difference", zeta=10.0, r_reached=100.0, r_crashed=-100.0,
                                 r_timeout=-100.0)),
    "ch9_explore": {"map": "ch9_env1", "robot": "husarion", "actions": "continuous", "lidar_beams": CH9_LIDAR_BEAMS,
                    "lidar_min_range": 0.2, "lidar_max_range": 10.0, "max_steps": 500, "target_terminates": False,
                    "crash_range": CH9_CRASH_RANGE, "obs_keys": CH9_OBS_KEYS,
                    "reward": WeightedSum(terms=(), r_reached=0.0, r_crashed=CH9_R_CRASHED, r_timeout=None)},
    "small_room": dict(map="small_room", robot="husarion", actions="continuous", lidar_beams=20, lidar_max_range=2.0,
                       max_steps=60, d_min=0.2, min_target_distance=0.5, max_target_distance=1.2, obs_keys=OBS_KEYS,
                       reward=dict(name="distance_difference", zeta=10.0, r_reached=10.0, r_crashed=-10.0,
                                   r_timeout=-10.0)),
}
TASKS["small_room_discrete"] = {**TASKS["small_room"], "actions": "discrete3"}
for _n, _actions in (("ch6_arena3", "discrete3"), ("ch6_arena8", "discrete8")):
    TASKS[_n] = dict(map="ch6_arena", robot="pioneer_p3dx", camera=True, camera_width=48, camera_height=48,
                     obs_keys=("camera",), map_targets=True, max_steps=200, d_min=0.3, reward=CH6_REWARD,
                     actions=_actions)


def register_task(name: str, **kwargs: Any) -> None:
    """Add the task ``name`` (NavConfig keywords: at least a map, a robot and the actions); ValueError if the name
    is taken or a keyword is not NavConfig's."""
    from priorlib.envs.task import NavConfig

    if name in TASKS:
        raise ValueError(f"a navigation task {name!r} is registered already")
    missing = sorted({"map", "robot", "actions"} - set(kwargs))
    if missing:
        raise ValueError(f"task {name!r} needs {', '.join(missing)}")
    NavConfig.from_kwargs(**kwargs)          # names an unknown keyword or an impossible value
    TASKS[name] = dict(kwargs)


def task_kwargs(task: str, **overrides: Any) -> dict[str, Any]:
    """The NavConfig keywords of ``task`` (with ``overrides``); ValueError names an unknown task."""
    if task not in TASKS:
        raise ValueError(f"unknown navigation task {task!r}; available: {', '.join(TASKS)}")
    return {**TASKS[task], **overrides}


def timeout_is_terminal(task: str, **overrides: Any) -> bool:
    """Whether the task's reward pays a terminal value at a timeout (Eq. 5.6 ends it like a crash): then the
    replay buffer must not bootstrap through timeouts."""
    from priorlib.envs.task import NavConfig
    from priorlib.rewards.navigation import make_reward

    return make_reward(NavConfig.from_kwargs(**task_kwargs(task, **overrides)).reward).r_timeout is not None


def env_id(actions: str, backend: str = "2d") -> str:
    """The Gymnasium id of one robot with ``actions`` in the 2-D world (``"2d"``) or the pybullet twin."""
    from priorlib.envs.navigation import ENV_IDS

    if backend not in ("2d", "pybullet"):
        raise ValueError(f"backend must be '2d' or 'pybullet', got {backend!r}")
    for name, kw in ENV_IDS.items():
        if kw["actions"] == actions and kw.get("backend", "2d") == backend:
            return name
    raise ValueError(f"no navigation env has actions {actions!r}; available: "
                     f"{', '.join(sorted({kw['actions'] for kw in ENV_IDS.values()}))}")


def make_env(task: str, backend: str = "2d", flatten: bool = True, **overrides: Any) -> Any:
    """One robot of ``task`` (with ``overrides``) in the 2-D world or the pybullet twin: the raw Dict observation
    (``flatten=False``) or the task's observation keys flattened and scaled to [-1, 1], as the training robots see
    theirs."""
    import gymnasium as gym

    import priorlib.envs  # noqa: F401 - registers the ids
    from priorlib.envs.wrappers import FlattenObs

    kw = task_kwargs(task, **overrides)
    env = gym.make(env_id(kw.get("actions", "discrete3"), backend), **kw)
    return FlattenObs(env, keys=kw["obs_keys"], scale=True) if flatten else env


def make_train_env(task: str, n_envs: int, seed: int, **overrides: Any) -> Any:
    """``n_envs`` robots of ``task`` stepped together (a :class:`~priorlib.envs.vec.BatchedNavVecEnv`),
    observations flattened and scaled to [-1, 1] (:class:`~priorlib.envs.vec.FlattenVecObs`). Its
    ``timeouts_terminal`` says whether the reward pays a timeout as a terminal value; ``make_agent`` then tells the
    replay buffer not to bootstrap through timeouts."""
    from priorlib.envs.vec import BatchedNavVecEnv, FlattenVecObs   # SB3 (and torch) load only here
    if n_envs < 1:
        raise ValueError(f"n_envs must be >= 1, got {n_envs}")
    kw = task_kwargs(task, **overrides)
    env = FlattenVecObs(BatchedNavVecEnv(n_envs, seed=seed, **kw), keys=kw["obs_keys"])
    env.timeouts_terminal = timeout_is_terminal(task, **overrides)   # make_agent's replay buffer reads it
    return env


def fixed_pairs(task: str, n: int = TEST_PAIRS, seed: int = TEST_SEED, **overrides: Any
                ) -> list[dict[str, tuple[float, ...]]]:
    """``n`` (start, target) pairs drawn once from the task's own episode sampler with ``seed``: a test set
    that every agent and seed of a task shares, as reset options ``{"start": (x, y, θ), "target": (x, y)}``."""
    from priorlib.envs.task import NavConfig, NavTask

    if n < 1:
        raise ValueError(f"n must be >= 1, got {n}")
    task_obj = NavTask(NavConfig.from_kwargs(**task_kwargs(task, **overrides)), 1)
    rng = np.random.default_rng(seed)
    pairs = []
    for _ in range(n):
        start, target = task_obj.sample_episode(rng)
        pairs.append({"start": tuple(float(v) for v in start), "target": tuple(float(v) for v in target)})
    task_obj.world.close()
    return pairs


def straight_line_clear(task: str, pairs: list[dict[str, Any]], samples: int = 200) -> list[bool]:
    """Per pair, whether the straight segment from start to target keeps the robot's footprint clear of every
    wall and obstacle: pairs where it does not need a detour, which a greedy distance-reducing policy (the
    local minima chapter 8's Env-1 is built with) does not find."""
    from priorlib.envs.maps import load_map
    from priorlib.envs.robots import robot_profile

    kw = task_kwargs(task)
    spec, radius = load_map(kw["map"]), robot_profile(kw["robot"]).radius
    t = np.linspace(0.0, 1.0, samples)[:, None]
    out = []
    for p in pairs:
        a, b = np.asarray(p["start"][:2], dtype=float), np.asarray(p["target"], dtype=float)
        out.append(bool(spec.geometry.clearance(a + t * (b - a)).min() >= radius))
    return out
