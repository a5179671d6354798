"""Chapter 6's learning probe: one E2 agent (latent TD3 on ours' representation, or DQN on MDP-H's) in one
environment, its representation trained first at the ``default`` profile's E1 budget (optionally overridden),
printing one JSON line: the representation's scores, the agent's steps/s, the mean training-episode length and the
share of episodes reaching the target per tenth of the budget, and a final greedy test from 50 random starts.

This is how chapter 6's default budgets are to be chosen (measure before fixing them):

    python benchmarks/ch06_learning.py td3_latent g14 15000 [--seed 0] [--set '{"srl_epochs": 60}']

Measured on an AMD EPYC before any default run (E1 at 2 000 transitions, thesis width 32 / 64).

**With the agents' state standardised** (the chapter's choice since these probes; (s̄ − mean) / std of the
representation's training states):
G6, 6 000 steps, seed 0: latent TD3 greedy 50 / 50 in 4.68 steps (training reach ratio 0.33, 0.29, then 0.99–1.0 per
tenth; 157 steps/s); DQN on MDP-H 50 / 50 in 4.68 (reaches 1.0 from the third tenth; 418 steps/s).
G14, 15 000 steps, seed 1: TD3 50 / 50 in 14.1 steps (mean training length per tenth 200, 175, 119, 25, 18, …);
DQN 50 / 50 in 8.96 (58, 14, 14, 13, …): DQN converges first, on this seed too.

**Unstandardised** (the first probes, which led to that choice):
G6, 6 000 steps: DQN on MDP-H learns at once (episodes reach the target from the third tenth on; greedy 50 / 50 in
4.68 steps; 373 steps/s); latent TD3 on ours does not (greedy 7 of 50, training reach ratio 0–0.33 per tenth;
161 steps/s), though ours' decoder is exact (accuracy 1.0) and splits the latent cube 0.14 / 0.28 / 0.18 / 0.40.
G14, 15 000 steps: both learn; DQN on MDP-H first (mean training-episode length per tenth 121, 18, 15, 50, 28, 13,
12, 13, 12, 12; greedy 50 / 50 in 8.96 steps against the optimal mean 8.87; 289 steps/s), latent TD3 later (154,
147, 52, 24, 18, 28, 19, 16, 19, 18; greedy 50 / 50 in 13.3 steps; 135 steps/s) on a representation whose decoder
was still only 0.63 accurate after 25 epochs. On this seed DQN converges faster: the opposite of Fig. 6.12b.
Unstandardised latent TD3 on G6 at 15 000 steps was still 7 / 50, its actor decoding to the same move (right) in all
36 cells; on G14, seed 1, it was 0 / 50.
Sizing ``default`` (standardised state; E1 at the default budget):
3-action arena, 12 000 steps, seed 0: neither agent learned. Latent TD3 greedy 0.16 of 50 starts (reach ratio per
tenth 0.09–0.40, no trend; 126 steps/s; its representation's KNN-MSE(x, y) 3.61 m²), DQN on MDP-H 0.16 (0.14 … 0.67,
then 0; 215 steps/s; KNN-MSE 3.78 m²); the random policy reaches 0.12 (8 actions: 0.08) of the same starts. E1 took
~60 s a unit there (2 000 camera transitions, 25 epochs). So ``default`` runs no agent in the arena.
Ours on G14 at 50 epochs (``srl_run``): seed 1 T 0.991, ρ 0.853, decoder 1.0; seed 2 T 0.995, ρ 0.892, decoder 1.0
(55 s a unit); ``default`` trains G14's representations 50 epochs.
E1 alone (``srl_run``): ours on G6 at 25 epochs recovers the grid (T 0.99, ρ 0.95); on G14 at 25 epochs it does not
(T 0.90, ρ 0.64, decoder 0.63) and at 60 epochs nearly (T 0.99, ρ 0.79, decoder 1.0); MDP-H on G14 at 25 epochs
does (T 0.93, ρ 0.81).
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import replace

import priorlib  # noqa: F401  (pins the numerical path before numpy and torch load)
import numpy as np

from priorlib.experiments import ch06


def main() -> None:
    from priorlib.agents.deep import make_agent
    from priorlib.agents.training import EpisodeLogger

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("algo", choices=ch06.RL_ALGOS)
    ap.add_argument("env", choices=ch06.ENVS)
    ap.add_argument("steps", type=int)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--set", default="{}", help="profile fields to override, as JSON")
    args = ap.parse_args()
    overrides = {k: tuple(v) if isinstance(v, list) else v for k, v in json.loads(args.set).items()}
    prof = replace(ch06.PROFILES["default"], **overrides)
    prof = replace(prof, envs=tuple(dict.fromkeys((*prof.envs, args.env))), rl_envs=(args.env,))  # keeps its model
    t0 = time.perf_counter()
    method = ch06.RL_METHOD[args.algo]
    met, curves = ch06.srl_run(ch06.SRLUnit(method, args.env, args.seed, prof))
    srl_s = time.perf_counter() - t0
    model = ch06.model_from_curves(curves.__getitem__, method, args.env, args.seed, prof)
    norm = {"shift": curves["state.shift"], "scale": curves["state.scale"]}
    env = ch06.rl_env(args.algo, args.env, model, **norm)
    agent = make_agent(ch06.agent_config(args.algo), env, seed=args.seed)
    log = EpisodeLogger()
    t1 = time.perf_counter()
    agent.learn(args.steps, callback=log)
    rl_s = time.perf_counter() - t1
    arr = log.arrays()
    end, lengths, outcomes = arr["end_steps"], arr["lengths"], arr["outcomes"]
    tenth = args.steps / 10
    bins = [(end > k * tenth) & (end <= (k + 1) * tenth) for k in range(10)]
    test = ch06.greedy_test(agent, ch06.rl_env(args.algo, args.env, model, **norm), 50)
    print(json.dumps({"benchmark": "ch06_learning", "algo": args.algo, "env": args.env, "seed": args.seed,
                      "overrides": {k: list(v) if isinstance(v, tuple) else v for k, v in overrides.items()},
                      "representation": {k: met[k] for k in met if k in ("trustworthiness", "rank_correlation",
                                                                        "decoder_accuracy", "knn_mse_xy", "spread")},
                      "srl_s": round(srl_s, 1), "rl_steps_per_s": round(args.steps / rl_s, 1),
                      "episodes": int(len(lengths)),
                      "mean_length_per_tenth": [round(float(lengths[b].mean()), 1) if b.any() else None for b in bins],
                      "reached_per_tenth": [round(float(np.mean(outcomes[b] == 0)), 2) if b.any() else None
                                            for b in bins],
                      "greedy_test": {"reached": test["success"], "mean_steps": test["mean_steps"]}}))


if __name__ == "__main__":
    main()
