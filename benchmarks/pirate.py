"""Control steps/s (20 Hz control, 12 physics steps each) of the PIRATE env, kinematic and visual (32x32 depth),
random actions in the static 3-junction network, and of the scripted expert on the evaluation network, one core;
and PPO's training rate (env steps/s, ``default``'s PPO with the thesis's networks and its rollout, split over the
envs) on static3 with one env and with a SubprocVecEnv of 2 (the ratio is the second over the first, measured in
the same run), and ``full``'s PPO (the thesis's settings) with one env.
Prints one JSON line. ``--quick`` trains 2000 steps instead of 4000."""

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


def _task(obs: str):
    return PirateEnv(obs=obs, network="static3", max_steps=500)


def ppo_rate(obs: str, n_envs: int, steps: int, profile: str = "default") -> float:
    """Env steps/s of the profile's PPO learning ``steps`` steps on static3 (the profile's rollout in all, split over
    the envs)."""
    import dataclasses
    from functools import partial

    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    from priorlib.agents.deep import make_agent
    from priorlib.experiments.ch07 import ppo_config
    from priorlib.experiments.ch07_profile import make_profile

    cfg = ppo_config(make_profile(profile), obs)
    cfg = dataclasses.replace(cfg, n_steps=cfg.n_steps // n_envs)
    fns = [partial(_task, obs)] * n_envs
    venv = DummyVecEnv(fns) if n_envs == 1 else SubprocVecEnv(fns, start_method="spawn")
    model = make_agent(cfg, venv, seed=0)
    t0 = time.perf_counter()
    model.learn(steps)
    wall = time.perf_counter() - t0
    venv.close()
    return steps / wall


def main() -> None:
    import sys

    import torch
    torch.set_num_threads(1)
    steps = 2000 if "--quick" in sys.argv else 4000
    kin, vis = rate("kinematic", 600), rate("visual", 300)
    ppo = {obs: {f"envs{n}": round(ppo_rate(obs, n, steps), 1) for n in (1, 2)} for obs in ("kinematic", "visual")}
    for r in ppo.values():
        r["ratio_subproc2_over_1"] = round(r["envs2"] / r["envs1"], 2)
    ppo["visual_thesis_ppo"] = {"envs1": round(ppo_rate("visual", 1, steps, "full"), 1)}   # full's settings
    print(json.dumps({"benchmark": "pirate", "unit": "control steps/s", "control_hz": 20,
                      "physics_hz": round(1 / PHYSICS_DT),
                      "kinematic": round(kin, 1), "visual_depth32": round(vis, 1),
                      "expert_eval5": expert_rate(), "ppo_train_static3": ppo, "ppo_train_steps": steps,
                      "goal_kinematic": GOAL_KINEMATIC, "goal_met": bool(kin >= GOAL_KINEMATIC)}))


if __name__ == "__main__":
    main()
