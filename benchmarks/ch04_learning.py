"""Chapter 4's learning probe: one DQN condition of ``priorlib.experiments.ch04`` trained for N episodes at the
``default`` profile (optionally overridden), printing one JSON line: wall time, env steps, the success and crash
ratio per 100 episodes, the State-Net updates and the spread of the states the agent stored.

This is how the default's budgets and the standardised learned state were chosen (seed 0, before the first
default run): ``python benchmarks/ch04_learning.py srl_fusion 700`` (standardised: success 0.2, 0.6, 0.41, 0.76,
0.66 per 100 episodes from episode 200) and ``python benchmarks/ch04_learning.py true_pose 600``.

    python benchmarks/ch04_learning.py CONDITION EPISODES [--seed S] [--set '{"srl_update_episodes": [50, 100]}']
        [--map ch4_env4] [--agent '{"learning_rate": 2.5e-4}']

``--map`` runs the condition on another map's task (its start, its target 1). Env-4, after the default run's
transfer policy learned nothing: ``python benchmarks/ch04_learning.py true_pose 800 --map ch4_env4`` (seeds 0 and 1,
at 9a3e7ff: success 0.00 and at most 0.04 per 100 episodes, crash ratio 0.86-1.0: even DQN on the true pose does
not learn that task; ``ch04.reward_incentives(prof, "ch4_env4")`` says why). Under the ±200 terminals (c8d5be1),
``python benchmarks/ch04_learning.py true_pose 1200 --seed 103 --map ch4_env4`` at a1e57ed: success 0.00, 0.00,
0.00, 0.01, 0.07, 0.04, 0.11, 0.10, 0.12, 0.10, 0.21, 0.39 per 100 episodes (crash ratio 0.79-0.96, then 0.54), 176 s:
it starts to learn Env-4 after ~1000 episodes, so no State-Net policy transfers from Env-4 at default.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace

import numpy as np
import torch as th

from priorlib.agents.training import train_logged
from priorlib.experiments import ch04


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("condition", choices=sorted(ch04.CONDITION_SPECS))
    ap.add_argument("episodes", type=int)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--set", default="{}", help="profile fields to override, as JSON")
    ap.add_argument("--map", default=None, help="run the condition on this map's task instead of its own")
    ap.add_argument("--agent", default="{}", help="DQN settings to override (AgentConfig fields), as JSON")
    args = ap.parse_args()
    overrides = {k: tuple(v) if isinstance(v, list) else v for k, v in json.loads(args.set).items()}
    prof = replace(ch04.PROFILES["default"], **overrides)
    th.set_num_threads(1)
    cond = ch04.CONDITION_SPECS[args.condition]
    if args.map is not None:
        from priorlib.envs.maps import available_maps
        if args.map not in available_maps():
            ap.error(f"unknown map {args.map!r}; available: {', '.join(available_maps())}")
        cond = replace(cond, map=args.map)
    config, env, callbacks = ch04.build_learner(prof, cond, args.seed)
    agent = json.loads(args.agent)
    config = replace(config, **agent)
    model, log = train_logged(config, env, args.episodes * prof.max_steps + prof.n_envs, args.seed, callbacks,
                              episodes=args.episodes)       # as ch04.rl_run trains
    wall = log.train_s
    o = log.arrays()["outcomes"]
    buf = model.replay_buffer
    out = {"benchmark": "ch04_learning", "condition": args.condition, "map": cond.map, "seed": args.seed,
           "overrides": overrides, "agent": agent,
           "wall_s": round(wall, 1), "env_steps": int(model.num_timesteps), "episodes": int(len(o)),
           "success_per_100": [round(float(np.mean(o[k:k + 100] == 0)), 2) for k in range(0, len(o), 100)],
           "crash_per_100": [round(float(np.mean(o[k:k + 100] == 1)), 2) for k in range(0, len(o), 100)],
           "srl_updates": [(u["episode"], u["transitions"], u.get("skipped")) for u in
                           (callbacks[0].updates if callbacks else [])]}
    if not isinstance(buf.observations, dict):
        n = buf.buffer_size if buf.full else buf.pos
        states = buf.observations[:n].reshape(-1, buf.observations.shape[-1])
        out["stored_state_mean"] = np.round(states.mean(0), 3).tolist()
        out["stored_state_std"] = np.round(states.std(0), 3).tolist()
    env.close()
    print(json.dumps(out))


if __name__ == "__main__":
    main()
