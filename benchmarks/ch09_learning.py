"""Chapter 9's learning probe: an off-policy agent that steers the robot so that its map of the Env-1 apartment is
completed (Eqs 9.2–9.6), with one of the chapter's rewards, printing one JSON line: env steps/s, episodes, and per
tenth of the budget the episodes' final map completeness ζ, completion share (ζ >= 0.93), crash share and length.

This is how chapter 9's default budget is to be chosen (measure before fixing it):

    python benchmarks/ch09_learning.py curiosity 60000 [--start random|fixed] [--algo td3|ddpg] [--seed 0]

The task (reproduction spec ``ch08_ch09.md`` §2, its decisions): Env-1 (65 m²), the Husarion, 80 LiDAR beams over
360° at 0.2–10 m, observation [LiDAR, previous action, SLAM pose estimate, map left 1 − ζ, steps left] (Eq. 9.1, 87
values; the pose estimate relative to the episode's start since the chapter module, before: the world frame), 500
steps, a crash at a reading ≤ 0.20 m (before the chapter module: 0.25 m) (−100), +100 and the end at ζ ≥ 0.93, no timeout penalty (the
timeout is terminal for the learner: the steps left are in the state); the map from the true pose at the RBPF's
update cadence (known_pose). Rewards: ``sparse`` nothing else; ``oracle`` 100 · Δζ; ``infogain`` 100 · (H_{t−1} −
H_t) / (ln 2 · N_interior); ``curiosity`` Eq. 9.3 (k 1.8 m, E 50, α 1 / m, no reward within 0.5 m of a wall, the
buffer reset every episode). Starts: ``random`` one of the map's 4, ``fixed`` the middle of the bottom-left room
(2.7, 2.2). The learner: TD3 (or DDPG) 3 × 256 with the action at the critic's second layer, the ch8 learning preset's
settings (8 robots, batch 128 at replay ratio 0.5, τ 0.005, Gaussian noise σ 0.2, learning rate 1e-3).

First measurements (AMD EPYC, 2 cores, two probes at once, seed 0, TD3, 100 000 env steps, ~300 episodes; the thesis
trains 400): **nothing learned to explore.**

* ``curiosity``, random start: 200 env steps/s, 325 episodes; final ζ per tenth 0.31 → 0.34 (flat), no completion,
  crash share 0.84 → 0.13, episodes 100 → 435 steps: it learned not to crash, not to map.
* ``oracle``, random start: 213 steps/s, 333 episodes; ζ 0.30 → 0.30, no completion, crash 0.87 → 0.31.
* ``curiosity``, fixed start (2.7, 2.2): 210 steps/s, 294 episodes; ζ 0.36, then 0.45 in every tenth, no crash and
  every episode 500 steps from the second tenth on: it stays where the first scans leave it (the "circling" the thesis
  reports for Sparse and Oracle). With −100 for a crash against a few units of curiosity per novel position, not
  moving is a local optimum this learner does not leave in 100k steps.

* ``curiosity``, fixed start, ``--thesis`` (Table 9.1's DDPG with OU noise, τ 1e-3, critic L2 1e-2, batch 64, one
  update per env step): 166 steps/s, 6534 episodes of ~15 steps: it crashes in 99.7 % of its episodes from start to
  end and never learns to avoid the walls.

* 300 000 steps (~870 episodes, twice the thesis's 400), random start: ``curiosity`` 194 steps/s, 859 episodes, ζ
  0.31 → 0.32, crash 0.62 → 0.22, no completion; ``infogain`` 195 steps/s, 883 episodes, ζ 0.31 → 0.30, crash 0.63 →
  0.34, no completion. A longer budget does not help this learner.

The first scans from a start map ~30 % of the apartment (one room). Going further means passing 0.9–1.0 m doors with
a crash at 0.25 m from any wall (0.4 m of play for the robot's centre); the frontier planner does pass them (the
published worlds run completes 98.9 % of Env-2).

**Two findings that make these probes a weak test (checked after them; nothing changed yet):**

* the map's second start, (7.0, 1.0), lies 0.206 m from the box beside it, inside the 0.25 m crash range: a quarter
  of the random-start episodes crash at their first step (part of the crash shares above);
* with the 0.25 m crash range even the frontier planner (move_base with DWA) crashes: from start 0 after 49 steps at
  ζ 0.51; without it, it maps 97 % of Env-1 (ζ 0.94 at 500 steps). The spec's z_min = 0.25 m (A9.3) measured from
  the LiDAR, i.e. 9 cm from the Husarion's body, is tighter than our reconstructed doors and furniture allow. At
  0.20 m (Table 9.1's minimum range: a reading at the sensor's clip) the frontier planner runs 1500 steps from starts
  0, 2 and 3 without a crash (ζ 0.97 / 0.995 / 0.97); at 0.22 m it crashes once (start 2, step 240).

**After the fixes (0.20 m, the start moved; world-frame pose), random start, 100 000 env steps, seed 0, two probes at
once:** ``curiosity`` 62.8 env steps/s, 235 episodes; ζ per tenth 0.397, 0.405, 0.373, … 0.374 (flat), no completion;
crash share 0.73 in the first tenth, then 0 with every episode 500 steps long. ``oracle``: the same to the third
decimal (63.1 steps/s, 235 episodes, crash 0.73 then 0): both learned to stop and wait out the episode, so each
episode's ζ is what the first scans from its start show (the random starts come in the same order). **No learner maps
Env-1 at 100k steps**, and at ~63 env steps/s (3 × 256 TD3 at replay ratio 0.5: ~24 ms per gradient step on this CPU;
the env itself runs 3 900–6 500 steps/s with 8 robots) a budget that might (the thesis's 400 episodes of ≤ 500 steps,
8 agents) costs ~14 core-hours: ``full``, not ``default``.

The chapter's default (``priorlib/experiments/ch09_profile.py``) was sized from this: its learning claims are
inconclusive by their precondition.
"""

from __future__ import annotations

import argparse
import json
import time

import priorlib  # noqa: F401  (pins the numerical path before numpy and torch load)
import numpy as np

def make_env(reward: str, start: str, n_envs: int, seed: int, mapping: str = "known_pose"):
    """The chapter's training env (``priorlib.experiments.ch09.train_env``: the task, the rewards, the start modes)."""
    from priorlib.experiments import ch09

    return ch09.train_env(reward, start, seed, n_envs, mapping)


def main() -> None:
    from priorlib.agents.config import AgentConfig
    from priorlib.agents.deep import flushed_denormals, make_agent
    from priorlib.experiments import ch09
    from stable_baselines3.common.callbacks import CallbackList

    from priorlib.agents.training import EpisodeLogger, EpisodeMapLogger

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("reward", choices=("sparse", "oracle", "infogain", "curiosity"))
    ap.add_argument("steps", type=int)
    ap.add_argument("--start", default="random", choices=("random", "fixed"))
    ap.add_argument("--algo", default="td3", choices=("td3", "ddpg"))
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--n-envs", type=int, default=8)
    ap.add_argument("--thesis", action="store_true", help="Table 9.1's DDPG with Table 8.1's other settings (OU noise "
                    "σ 0.2 θ 0.15 dt 1, τ 1e-3, critic lr 1e-4 and L2 1e-2, batch 64, one update per env step)")
    args = ap.parse_args()
    if args.thesis:
        from priorlib.agents.nav_presets import TABLE_8_1

        cfg = AgentConfig("ddpg", net_arch=(256, 256, 256), critic_action_layer=1, **TABLE_8_1)
        args.algo = "ddpg-thesis"
    else:
        cfg = ch09.agent_config(ch09.make_profile("default"))
        if args.algo != "td3":
            from dataclasses import replace

            cfg = replace(cfg, algo=args.algo)
    env = make_env(args.reward, args.start, args.n_envs, args.seed)
    log, maps = EpisodeLogger(), EpisodeMapLogger()
    with flushed_denormals():
        model = make_agent(cfg, env, seed=args.seed)
        t0 = time.perf_counter()
        model.learn(args.steps, callback=CallbackList([log, maps]))
        wall = time.perf_counter() - t0
    arr = log.arrays()
    end, out, zeta, length = arr["end_steps"], arr["outcomes"], np.asarray(maps.completeness), arr["lengths"]
    tenth = args.steps / 10
    bins = [(end > k * tenth) & (end <= (k + 1) * tenth) for k in range(10)]

    def per(values, fn):
        return [round(float(fn(values[b])), 3) if b.any() else None for b in bins]

    print(json.dumps({"benchmark": "ch09_learning", "reward": args.reward, "start": args.start, "algo": args.algo,
                      "seed": args.seed, "n_envs": args.n_envs, "env_steps": int(model.num_timesteps),
                      "wall_s": round(wall, 1), "steps_per_s": round(model.num_timesteps / wall, 1),
                      "episodes": int(len(out)), "zeta_per_tenth": per(zeta, np.mean),
                      "completed_per_tenth": per(out == 5, np.mean), "crashed_per_tenth": per(out == 1, np.mean),
                      "length_per_tenth": per(length, np.mean)}))


if __name__ == "__main__":
    main()
