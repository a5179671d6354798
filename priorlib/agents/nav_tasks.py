"""The chapters' navigation tasks for off-policy learners: batched training envs, fixed test sets, batched tests.

A task is the keyword set of a :class:`~priorlib.envs.task.NavConfig` (map, robot, actions, sensors, reward,
episode length). :data:`TASKS` holds the LiDAR + target versions of the chapter tasks the later chapters
build on (they add their own representations on top), and a small room for the learning tests:

* ``ch4_env1`` — chapter 4's Env-1 (4 m × 4 m), TurtleBot3, three discrete commands, 40 beams, Eq. 4.6
  with η1 = 0.18 and ±50 terminal rewards (the public ch4 code's values; the thesis gives none), 600 steps;
* ``ch5_env1`` — the same room with continuous (v, ω), Eq. 5.6 with ζ = 10, ±10 and a timeout paid and
  ended like a crash, d_min = 0.4 m (the public ch5 code's values), 600 steps;
* ``ch8_env1`` — chapter 8's Env-1 (4.5 m × 4 m, an internal wall and a box), Husarion, 100 beams at
  3 m, the TD agent's reward of Eq. 8.14: λ_TD · (d_{t−1} − d_t) with λ_TD = 10, ±100, a timeout paid and
  ended like a crash (the thesis gives no coefficient; these are the reproduction spec's decisions, A8.2),
  400 steps;
* ``small_room`` / ``small_room_discrete`` — a 2 m × 2 m room with targets 0.5–1.2 m away, continuous or
  three discrete commands (tests: learning within a minute).

Light module: task names and keywords load with numpy alone (the world, SB3 and torch load when used).

Every task observes the LiDAR, the target in the robot frame and the previous command; training and test
episodes draw random (start, target) pairs. :func:`fixed_pairs` draws a test set once from a seed, and
:func:`success_on_pairs` runs a policy greedily on every pair at once in a batched env.
"""

from __future__ import annotations

from typing import Any

import numpy as np


OBS_KEYS = ("lidar", "target_rel", "prev_action")
TEST_SEED = 20261215          # the seed every fixed test set is drawn from
TEST_PAIRS = 50

TASKS: dict[str, dict[str, Any]] = {
    "ch4_env1": dict(map="ch4_env1", robot="turtlebot3_waffle_pi", actions="discrete3", lidar_beams=40,
                     max_steps=600, d_min=0.3, obs_keys=OBS_KEYS,
                     reward=dict(name="distance_exp", eta=0.18, r_reached=50.0, r_crashed=-50.0)),
    "ch5_env1": dict(map="ch4_env1", robot="turtlebot3_waffle_pi", actions="continuous", lidar_beams=40,
                     max_steps=600, d_min=0.4, obs_keys=OBS_KEYS,
                     reward=dict(name="distance_difference", zeta=10.0, r_reached=10.0, r_crashed=-10.0,
                                 r_timeout=-10.0)),
    "ch8_env1": dict(map="ch8_env1", robot="husarion", actions="continuous", lidar_beams=100, lidar_max_range=3.0,
                     max_steps=400, obs_keys=OBS_KEYS,
                     reward=dict(name="distance_difference", zeta=10.0, r_reached=100.0, r_crashed=-100.0,
                                 r_timeout=-100.0)),
    "small_room": dict(map="small_room", robot="husarion", actions="continuous", lidar_beams=20, lidar_max_range=2.0,
                       max_steps=60, d_min=0.2, min_target_distance=0.5, max_target_distance=1.2, obs_keys=OBS_KEYS,
                       reward=dict(name="distance_difference", zeta=10.0, r_reached=10.0, r_crashed=-10.0,
                                   r_timeout=-10.0)),
}
TASKS["small_room_discrete"] = {**TASKS["small_room"], "actions": "discrete3"}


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


def success_on_pairs(model: Any, task: str, pairs: list[dict[str, Any]], deterministic: bool = True,
                     **overrides: Any) -> dict[str, Any]:
    """Run ``model`` (SB3 ``predict``) once from every pair, all pairs stepped together; returns the outcome
    of each episode, its length in steps, and the share of each outcome ('success' = reached)."""
    if not pairs:
        raise ValueError("success_on_pairs needs at least one pair")
    env = make_train_env(task, len(pairs), seed=0, **overrides)
    try:
        return greedy_on_pairs(model, env, pairs, deterministic)
    finally:
        env.close()


def greedy_on_pairs(model: Any, env: Any, pairs: list[dict[str, Any]], deterministic: bool = True) -> dict[str, Any]:
    """:func:`success_on_pairs` on a VecEnv the caller built (one robot per pair, any observation wrapper on a
    :class:`~priorlib.envs.vec.BatchedNavVecEnv`, e.g. a learned state); the caller closes it. Besides outcomes and
    steps it returns each episode's true path length in metres (``path_lengths``)."""
    if env.num_envs != len(pairs):
        raise ValueError(f"the env steps {env.num_envs} robots for {len(pairs)} pairs; it needs one per pair")
    base = env
    while not hasattr(base, "task") and hasattr(base, "venv"):
        base = base.venv
    env.set_options([dict(p) for p in pairs])
    obs = env.reset()
    n = len(pairs)
    outcome: list[str | None] = [None] * n
    length = np.zeros(n, dtype=np.int64)
    travelled = np.zeros(n)
    steps = 0
    while any(o is None for o in outcome):
        before = base.task.world.pose[:, :2].copy()
        action, _ = model.predict(obs, deterministic=deterministic)
        obs, _, done, infos = env.step(action)
        after = base.task.world.pose[:, :2].copy()
        for i in np.flatnonzero(done):
            after[i] = infos[i]["terminal_pose"][:2]
        open_ = np.array([o is None for o in outcome])
        travelled[open_] += np.hypot(*(after - before)[open_].T)
        steps += 1
        for i in np.flatnonzero(done):
            if outcome[i] is None:
                outcome[i] = infos[i]["outcome"]
                length[i] = steps
    res: dict[str, Any] = {"episodes": n, "outcomes": outcome, "lengths": length.tolist(),
                           "path_lengths": travelled.tolist()}
    for name in ("reached", "crashed", "timeout"):
        res[f"{name}_ratio"] = outcome.count(name) / n
    res["success"] = res["reached_ratio"]
    return res
