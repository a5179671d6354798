"""Chapter 9's claim 9.cost: what one decision of each exploration planner costs, SLAM excluded (both share it).
Prints one JSON line.

* the learned planner: the DDPG actor of Table 9.1 (87 → 3 × 512 → 2) on one observation, as SB3's ``predict``
  runs it (``--width 256`` for the default profile's 3 × 256);
* the frontier planner (explore_lite semantics, ``priorlib.planning.frontier``): ``FrontierExplorer.act`` at every
  step of a whole run in Env-2 — frontier search and A* when it replans, DWA every step — timed around that call
  alone while ``explore`` drives the robot with the RBPF.

The baseline is the frontier planner's median decision measured in the same run; the ratio is frontier / actor.

    python benchmarks/ch09_decision_cost.py [--width 512] [--steps 600]
"""

from __future__ import annotations

import argparse
import json
import time

import priorlib  # noqa: F401  (pins the numerical path before numpy and torch load)
import numpy as np


def actor_times(width: int, n: int = 2000) -> np.ndarray:
    """Seconds per ``predict`` of a 3 × ``width`` DDPG actor on an 87-D observation, batch 1."""
    import gymnasium as gym
    import torch as th

    from priorlib.agents.config import AgentConfig
    from priorlib.agents.deep import make_agent
    from stable_baselines3.common.vec_env import DummyVecEnv

    th.set_num_threads(1)

    class Obs87(gym.Env):
        observation_space = gym.spaces.Box(-1, 1, (87,), np.float32)
        action_space = gym.spaces.Box(np.array([0, -1], np.float32), np.array([1, 1], np.float32))

        def reset(self, *, seed=None, options=None):
            return np.zeros(87, np.float32), {}

        def step(self, action):
            return np.zeros(87, np.float32), 0.0, False, False, {}

    model = make_agent(AgentConfig("ddpg", net_arch=(width,) * 3, critic_action_layer=1), DummyVecEnv([Obs87]), seed=0)
    obs = np.random.default_rng(0).uniform(-1, 1, (n, 87)).astype(np.float32)
    out = np.empty(n)
    for i in range(n):
        t0 = time.perf_counter()
        model.predict(obs[i], deterministic=True)
        out[i] = time.perf_counter() - t0
    return out


def frontier_times(steps: int) -> tuple[np.ndarray, dict]:
    """Seconds per ``FrontierExplorer.act`` over one frontier run in Env-2 (80 beams at 10 m, RBPF 30 particles)."""
    import gymnasium as gym

    import priorlib.envs  # noqa: F401 - registers the ids
    from priorlib.planning.frontier import FrontierExplorer, explore
    from priorlib.slam.mapper import Mapper, SlamConfig

    env = gym.make("priorlib/NavContinuous-v0", map="ch9_env2", robot="husarion", actions="continuous",
                   lidar_beams=80, lidar_min_range=0.2, lidar_max_range=10.0, max_steps=steps,
                   target_terminates=False, obs_keys=("lidar", "prev_action"))
    base = env.unwrapped
    lidar = base.task.lidar_cfg
    mapper = Mapper(SlamConfig(mode="rbpf", occupancy_threshold=0.6), base.task.spec, lidar.angles, lidar.max_range, 0)
    explorer = FrontierExplorer(base.task.robot)
    times: list[float] = []
    act = explorer.act

    def timed(*a, **k):
        t0 = time.perf_counter()
        out = act(*a, **k)
        times.append(time.perf_counter() - t0)
        return out

    explorer.act = timed
    log = explore(env, mapper, explorer, max_steps=steps, seed=0, start=base.task.spec.starts[0])
    env.close()
    return np.asarray(times), {"outcome": log["outcome"], "steps": log["steps"],
                               "completeness": round(log["completeness"], 3)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--width", type=int, default=512)
    ap.add_argument("--steps", type=int, default=600)
    args = ap.parse_args()
    a = actor_times(args.width)
    f, run = frontier_times(args.steps)
    print(json.dumps({"benchmark": "ch09_decision_cost", "baseline": "the frontier planner's decision, same run",
                      "actor": {"width": args.width, "median_ms": round(1e3 * float(np.median(a)), 4),
                                "mean_ms": round(1e3 * float(a.mean()), 4), "calls": len(a)},
                      "frontier": {"median_ms": round(1e3 * float(np.median(f)), 4),
                                   "mean_ms": round(1e3 * float(f.mean()), 4), "calls": len(f), "run": run},
                      "frontier_over_actor_median": round(float(np.median(f) / np.median(a)), 2),
                      "frontier_over_actor_mean": round(float(f.mean() / a.mean()), 2)}))


if __name__ == "__main__":
    main()
