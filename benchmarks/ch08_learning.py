"""Chapter 8's learning probe: DDPG on chapter 8's Env-1 with one of the chapter's rewards (Eqs 8.11–8.14), the
``ch8_env1/ddpg`` learning preset (8 robots stepped together), printing one JSON line: env steps/s, episodes, the
training crash / success share per tenth of the budget and the greedy test on the task's 50 fixed pairs at each
checkpoint.

This is how chapter 8's default budget is to be chosen (measure before fixing it):

    python benchmarks/ch08_learning.py td 192000 [--algo td3] [--seed 0] [--extractor lidar_conv]

Rewards (the reproduction spec's coefficients, A8.2): ``td`` = 10 · (d_{t−1} − d_t), ``oa_td`` = that − 0.05 ·
1/d_min² within 0.6 m of an obstacle; both ±100 at the end (a timeout pays −100 and ends like a crash); ``entropy`` = oa_td + 1.0 · r3_int, the
interior-normalised Eq. 8.13 term of a known-pose map built at the RBPF update cadence (``priorlib.slam.vec``; the
spec's primary sign: a penalty on the entropy left), no map term at a crash, arrival or timeout.

Measured on an AMD EPYC (2 cores, two probes at once), seed 0, 192 000 env steps, 400-step episodes:

* DDPG (``ch8_env1/ddpg``), ``td``: 733 episodes, 220 env steps/s; training reach share per tenth 0.03, 0.16, 0.24,
  0.20, 0.34, 0.27, 0.37, 0.29, 0.45, 0.48 (crash 0.74 → 0.26); **greedy test 0.04, 0.00, 0.00, 0.06** at 48k / 96k /
  144k / 192k (timeouts 0.90–1.00): with its exploration noise it reaches half the targets, greedily it stalls.
* DDPG, ``oa_td``: 729 episodes, 221 steps/s; reach 0.03 → 0.45, crash 0.71 → 0.05; greedy 0.02, 0.06, 0.02, 0.04
  (timeouts 0.92–0.98).
* For comparison, the published ``00_agents`` run (Intel): TD3 (``ch8_env1/td3``) on ``td`` reaches greedy 0.66 and
  0.76 (seeds 0, 1) at 192k.
* TD3 (``--algo td3``), ``td``: 775 episodes, 232 steps/s; reach per tenth 0.04 → 0.55; greedy 0.04, 0.10, 0.30, 0.32
  (crash 0.20, timeout 0.48 at the end).
* TD3, ``entropy`` (known-pose maps at the RBPF cadence, 8 robots): 1296 episodes, 224 steps/s (the mapping costs
  ~3 %); reach per tenth 0.09, 0.14, 0.38, 0.43, 0.58, 0.75, 0.76, 0.82, 0.87, 0.88 (crash 0.68 → 0.10); **greedy
  0.24, 0.48, 0.70, 0.64**. One seed each: the ordering entropy > TD is Table 8.3's, but the entropy term is also a
  per-step penalty TD does not get (the spec's confound), and one seed says nothing about the spread.
* With the Fig. 8.2 LiDAR convolutions (``--extractor lidar_conv``; the chapter's learner), TD3, 96 000 steps, two
  probes at once: ``entropy`` 474 episodes, 232 env steps/s, reach per tenth 0.01 → 0.69, crash 0.87 → 0.10, **greedy
  0.10, 0.20, 0.62, 0.60** at 24k / 48k / 72k / 96k; ``td`` 597 episodes, 235 steps/s, reach 0.00 → 0.74, crash 0.84 →
  0.21, greedy 0.06, 0.24, 0.48, 0.46. The convolutions learn faster than the MLP (entropy 0.24 / 0.48 at 48k / 96k)
  at the same speed; chapter 8's default trains 72k steps.
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import replace

import priorlib  # noqa: F401  (pins the numerical path before numpy and torch load)
import numpy as np


def reward(name: str):
    from priorlib.rewards.navigation import ObstacleAwareness, TargetDriven, WeightedSum

    terms = ((10.0, TargetDriven()),) if name == "td" else ((10.0, TargetDriven()), (-0.05, ObstacleAwareness(0.6)))
    return WeightedSum(terms=terms, r_reached=100.0, r_crashed=-100.0, r_timeout=-100.0)


def main() -> None:
    from stable_baselines3.common.callbacks import CallbackList

    from priorlib.agents.deep import flushed_denormals, make_agent
    from priorlib.agents.nav_learning import CheckpointTests
    from priorlib.agents.nav_presets import preset
    from priorlib.envs.tasks import fixed_pairs, make_train_env
    from priorlib.agents.training import EpisodeLogger

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("reward", choices=("td", "oa_td", "entropy"))
    ap.add_argument("steps", type=int)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--algo", default="ddpg", choices=("ddpg", "td3"), help="the ch8_env1 learning preset")
    ap.add_argument("--extractor", default=None, help="a features extractor name (e.g. lidar_conv: Fig. 8.2)")
    args = ap.parse_args()
    pre = preset(f"ch8_env1/{args.algo}")
    cfg = pre.agent if args.extractor is None else \
        replace(pre.agent, features_extractor=args.extractor,
                features_kwargs={"lidar_beams": 100} if args.extractor == "lidar_conv" else None)
    if args.reward == "entropy":
        from priorlib.slam.vec import make_slam_train_env

        env = make_slam_train_env(pre.task, pre.n_envs, seed=args.seed, slam={"rbpf_cadence": True},
                                  map_reward="entropy_8_13_interior", map_weight=1.0, reward=reward("oa_td"))
    else:
        env = make_train_env(pre.task, pre.n_envs, seed=args.seed, reward=reward(args.reward))
    n = pre.n_envs
    budget = max(n, args.steps // n * n)
    fr = (0.25, 0.5, 0.75, 1.0)
    targets = [(f, max(n, int(round(f * budget / n)) * n)) for f in fr]
    log, tests = EpisodeLogger(), CheckpointTests(pre.task, fixed_pairs(pre.task), targets)
    with flushed_denormals():
        model = make_agent(cfg, env, seed=args.seed)
        t0 = time.perf_counter()
        model.learn(budget, callback=CallbackList([log, tests]))
        wall = time.perf_counter() - t0
    arr = log.arrays()
    end, outcomes = arr["end_steps"], arr["outcomes"]
    tenth = budget / 10
    bins = [(end > k * tenth) & (end <= (k + 1) * tenth) for k in range(10)]
    print(json.dumps({"benchmark": "ch08_learning", "reward": args.reward, "algo": args.algo, "seed": args.seed,
                      "extractor": args.extractor, "env_steps": budget, "wall_s": round(wall, 1),
                      "steps_per_s_incl_tests": round(budget / wall, 1), "episodes": int(len(outcomes)),
                      "crashed_per_tenth": [round(float(np.mean(outcomes[b] == 1)), 2) if b.any() else None
                                            for b in bins],
                      "reached_per_tenth": [round(float(np.mean(outcomes[b] == 0)), 2) if b.any() else None
                                            for b in bins],
                      "greedy_tests": [{k: p[k] for k in ("env_steps", "wall_s", "success", "crashed", "timeout")}
                                       for p in tests.points]}))


if __name__ == "__main__":
    main()
