"""Chapter 6's representation cost; prints one JSON line.

For the thesis's φe width (convolutions 32 / 64) and a narrower one (16 / 32), on 50 × 50 grid images and 48 × 48
camera images: milliseconds per training batch of Eq. 6.11 (batch 256: o and o′ encoded, ours' four losses, Adam
step), with every image encoded (plain batching) and with each distinct image encoded once (the grids have 36
(6 × 6), 25 (5 × 5) and 196 (14 × 14) images; a batch of 512 observations holds at most that many), and the images
per second each gives. One torch thread, as every worker runs.

Then the RL side (§6.5.4): env steps per second of TD3 acting in the 5-D latent action space (``LatentActionEnv``,
decoded by δd) and of DQN, both on a frozen φe's state, in G14 (each distinct image encoded once:
``CachedEncoderObs``) and in the 48 × 48 camera arena with 3 actions (one φe forward per step). Table 6.2's settings
(2 × 256 networks, batch 64, one gradient step per env step, Adam 5e-4); untrained networks, since the rate does not
depend on what they learned.

    python benchmarks/homomorphism.py [--reps 20] [--rl-steps 3000]
"""

from __future__ import annotations

import argparse
import json
import time

import priorlib  # noqa: F401  (pins the numerical path before numpy and torch load)
import numpy as np
import torch as th
from gymnasium import spaces

from priorlib.homomorphism.trainer import HomConfig, batch_losses, encode_ids, make_model
from priorlib.homomorphism import losses as L
from priorlib.report.provenance import _cpu_model


def batch_ms(size: int, channels: tuple[int, int], distinct: int, unique: bool, reps: int, batch: int = 256) -> float:
    """Milliseconds per Eq. 6.11 training batch over ``distinct`` different images."""
    th.manual_seed(0)
    space = spaces.Dict({"image": spaces.Box(0, 255, (size, size, 3), np.uint8)})
    cfg = HomConfig(channels=channels, batch_size=batch)
    model = make_model(cfg, space, 8)
    opt = th.optim.Adam(model.parameters(), lr=cfg.learning_rate)
    rng = np.random.default_rng(0)
    images = th.as_tensor(rng.integers(0, 256, (distinct, size, size, 3), dtype=np.uint8))
    weights = cfg.loss_weights()

    def step() -> None:
        ids = th.as_tensor(rng.integers(0, distinct, 2 * batch))
        z = encode_ids(model.encoder, images, ids, unique)
        s, s2 = z[:batch], z[batch:]
        perm = th.as_tensor(rng.permutation(batch))
        parts = batch_losses(model, cfg, s, s2, th.as_tensor(rng.integers(0, 8, batch)), th.zeros(batch), perm,
                             ids[batch:][perm] != ids[batch:])
        loss = L.total_loss(parts, weights)
        opt.zero_grad()
        loss.backward()
        opt.step()

    for _ in range(2):
        step()
    t = time.perf_counter()
    for _ in range(reps):
        step()
    return (time.perf_counter() - t) / reps * 1e3


#: The 48 × 48 camera arena of §6.5.2 with 3 actions (reward constants: spec D4).
ARENA = dict(map="ch6_arena", robot="pioneer_p3dx", actions="discrete3", camera=True, camera_width=48,
             camera_height=48, obs_keys=("camera",), map_targets=True, max_steps=200, d_min=0.3,
             reward=dict(name="negative_distance", eta=0.05, r_reached=1.0, r_crashed=-10.0))


def rl_rate(algo: str, where: str, steps: int) -> float:
    """Env steps per second of ``algo`` (td3 on latent actions, dqn) on a frozen φe's state in ``where``."""
    import gymnasium as gym

    import priorlib.envs  # noqa: F401 - registers the navigation ids
    from priorlib.agents.config import AgentConfig
    from priorlib.agents.deep import make_agent
    from priorlib.homomorphism import CachedEncoderObs, LatentActionEnv
    from priorlib.mdp.pixel_grid import PixelGridEnv, grid_config
    from priorlib.srl.wrapper import FrozenEncoderObs

    if where == "g14":
        base = PixelGridEnv(grid_config("g14"))
        key, wrap = "image", CachedEncoderObs
    else:
        base = gym.make("priorlib/NavDiscrete-v0", **ARENA)
        key, wrap = "camera", FrozenEncoderObs
    model = make_model(HomConfig(obs_key=key, method="ours" if algo == "td3" else "mdp_h"), base.observation_space,
                       int(base.action_space.n))
    env = wrap(base, model.encoder)
    if algo == "td3":
        env = LatentActionEnv(env, model.action_decoder)
        cfg = AgentConfig("td3", net_arch=(256, 256), learning_rate=5e-4, critic_learning_rate=5e-4, batch_size=64,
                          buffer_size=100_000, learning_starts=500, tau=0.005, noise_sigma=0.35)
    else:
        cfg = AgentConfig("dqn", net_arch=(256, 256), learning_rate=5e-4, batch_size=64, buffer_size=100_000,
                          learning_starts=500, target_update_interval=500, train_freq=1, gradient_steps=1,
                          exploration_fraction=1e-6, exploration_final_eps=0.25,
                          extra={"exploration_initial_eps": 0.25})
    agent = make_agent(cfg, env, seed=0)
    agent.learn(600)                                     # past learning_starts: every later step trains
    t = time.perf_counter()
    agent.learn(steps, reset_num_timesteps=False)
    return steps / (time.perf_counter() - t)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=20)
    ap.add_argument("--rl-steps", type=int, default=3000)
    args = ap.parse_args()
    th.set_num_threads(1)
    rows = []
    for size, name, distinct in ((50, "grid 14x14", 196), (50, "grid 6x6", 36), (48, "camera 48x48", 512)):
        for channels in ((32, 64), (16, 32)):
            plain = batch_ms(size, channels, distinct, False, args.reps)
            uniq = batch_ms(size, channels, distinct, True, args.reps) if distinct < 512 else plain
            rows.append({"input": name, "channels": list(channels), "distinct_images": distinct,
                         "ms_per_batch_plain": round(plain, 1), "ms_per_batch_unique": round(uniq, 1),
                         "unique_speedup": round(plain / uniq, 2),
                         "images_per_s_plain": round(512 / plain * 1e3)})
    rl = {f"{algo}/{where}": round(rl_rate(algo, where, args.rl_steps), 1)
          for where in ("g14", "arena3") for algo in ("td3", "dqn")}
    print(json.dumps({"benchmark": "homomorphism", "cpu": _cpu_model(),
                      "torch_threads": th.get_num_threads(), "batch": 256, "rows": rows,
                      "rl_steps_per_s": rl, "rl_steps": args.rl_steps}))


if __name__ == "__main__":
    main()
