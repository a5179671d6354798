"""Control steps/s (20 Hz control, 12 physics steps each) of the PIRATE env, kinematic and visual (32x32 depth),
random actions in the static 3-junction network, and of the scripted expert on the evaluation network; one core.
Prints one JSON line."""

from __future__ import annotations

import json
import time

import numpy as np

from priorlib.envs.pirate.env import PirateEnv
from priorlib.envs.pirate.expert import ScriptedExpert
from priorlib.envs.pirate.world import PHYSICS_DT

GOAL_KINEMATIC = 300


def rate(obs: str, steps: int, repeats: int = 3) -> float:
    best = 0.0
    for _ in range(repeats):
        env = PirateEnv(obs=obs, network="static3", max_steps=10 * steps)
        env.reset(seed=0)
        actions = np.random.default_rng(0).uniform(-1, 1, (steps, 12)).astype(np.float32)
        t0 = time.perf_counter()
        for a in actions:
            _, _, term, trunc, _ = env.step(a)
            if term or trunc:            # a fall or a throw ends an episode (priorlib.envs.pirate.task)
                env.reset()
        best = max(best, steps / (time.perf_counter() - t0))
        env.close()
    return best


def expert_rate() -> dict:
    env = PirateEnv(network="eval5")
    env.reset(seed=0)
    t0 = time.perf_counter()
    res = ScriptedExpert(env).run(4000)
    wall = time.perf_counter() - t0
    env.close()
    return {"steps_per_s": round(res["steps"] / wall, 1), "distance_m": round(res["distance"], 3),
            "steps": res["steps"], "outcome": res["outcome"]}


def main() -> None:
    import torch
    torch.set_num_threads(1)
    kin, vis = rate("kinematic", 600), rate("visual", 300)
    print(json.dumps({"benchmark": "pirate", "unit": "control steps/s", "control_hz": 20,
                      "physics_hz": round(1 / PHYSICS_DT),
                      "kinematic": round(kin, 1), "visual_depth32": round(vis, 1),
                      "expert_eval5": expert_rate(), "goal_kinematic": GOAL_KINEMATIC,
                      "goal_met": bool(kin >= GOAL_KINEMATIC)}))


if __name__ == "__main__":
    main()
