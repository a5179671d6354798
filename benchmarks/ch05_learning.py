"""Chapter 5's learning probe: one Fig. 5.6 DDPG agent of ``priorlib.experiments.ch05`` (representation pre-trained,
frozen, then DDPG) trained for N env steps at the ``default`` profile (optionally overridden), printing one JSON
line: wall time, episodes, the training success / crash ratio per 10 000 env steps, and the final greedy test on
the map's fixed pairs.

This is how chapter 5's default DDPG budget is chosen (measure before fixing it):

    python benchmarks/ch05_learning.py AGENT STEPS [--seed S] [--map ch4_env1] [--set '{"net_arch": [64, 64]}']
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import replace

import numpy as np

from priorlib.experiments import ch05


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("agent", choices=ch05.RL_AGENTS)
    ap.add_argument("steps", type=int)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--map", default="ch4_env1", choices=ch05.RL_MAPS + (ch05.TRANSFER_MAP,))
    ap.add_argument("--set", default="{}", help="profile fields to override, as JSON")
    args = ap.parse_args()
    overrides = {k: tuple(v) if isinstance(v, list) else v for k, v in json.loads(args.set).items()}
    prof = replace(ch05.PROFILES["default"], rl_steps=args.steps, **overrides)
    t0 = time.perf_counter()
    metrics, curves = ch05.rl_run(ch05.RLUnit(args.agent, args.map, args.seed, prof))
    wall = time.perf_counter() - t0
    o, end = curves["episode_outcome"], curves["episode_end_step"]
    chunk = 10_000
    bins = [(o[(end > k) & (end <= k + chunk)]) for k in range(0, args.steps, chunk)]
    print(json.dumps({"benchmark": "ch05_learning", "agent": args.agent, "map": args.map, "seed": args.seed,
                      "overrides": {k: list(v) if isinstance(v, tuple) else v for k, v in overrides.items()},
                      "wall_s": round(wall, 1), "steps_per_s": round(args.steps / wall, 1),
                      "episodes": metrics["episodes"],
                      "success_per_10k": [round(float(np.mean(b == 0)), 2) if len(b) else None for b in bins],
                      "crash_per_10k": [round(float(np.mean(b == 1)), 2) if len(b) else None for b in bins],
                      "test": {k: metrics[k] for k in ("test_success", "test_crashed", "test_timeout")},
                      **{k: metrics[k] for k in ("transfer", "sequence") if k in metrics}}))


if __name__ == "__main__":
    main()
