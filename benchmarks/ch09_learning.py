"""Chapter 9's learning probe: an off-policy agent that steers the robot so that its map of the Env-1 apartment is
completed (Eqs 9.2–9.6), with one of the chapter's rewards, printing one JSON line: env steps/s, episodes, and per
tenth of the budget the episodes' final map completeness ζ, completion share (ζ >= 0.93), crash share and length.

This is how chapter 9's default budget is to be chosen (measure before fixing it):

    python benchmarks/ch09_learning.py curiosity 60000 [--start random|fixed] [--algo td3|ddpg] [--seed 0]
        [--watch N] [--r-crashed R] [--sigma S] [--actor-lr A] [--critic-lr C] [--pre-tanh-penalty W]

The task (reproduction spec ``ch08_ch09.md`` §2, its decisions): Env-1 (65 m²), the Husarion, 80 LiDAR beams over
360° at 0.2–10 m, observation [LiDAR, previous action, SLAM pose estimate, map left 1 − ζ, steps left] (Eq. 9.1, 87
values; the pose estimate relative to the episode's start since the chapter module, before: the world frame), 500
steps, a crash at a reading ≤ 0.20 m (before the chapter module: 0.25 m) (−100), +100 and the end at ζ ≥ 0.93, no timeout penalty (the
timeout is terminal for the learner: the steps left are in the state); the map from the true pose at the RBPF's
update cadence (known_pose). Rewards: ``sparse`` nothing else; ``oracle`` 100 · Δζ; ``infogain`` 100 · (H_{t−1} −
H_t) / (ln 2 · N_interior); ``curiosity`` Eq. 9.3 (k 1.8 m, E 50, α 1 / m, no reward within 0.5 m of a wall, the
buffer reset every episode). Starts: ``random`` one of the map's 4, ``fixed`` the middle of the bottom-left room
(2.7, 2.2). The learner: TD3 (or DDPG) 3 × 256 with the action at the critic's second layer, the ch8 learning preset's
settings (8 robots, batch 128 at replay ratio 0.5, τ 0.005, Gaussian noise σ 0.2, learning rate 1e-3) and, since
the probes at the end of this text, the actor's pre-tanh penalty (w = 1; the measurements before them ran without it).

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

The chapter's first published default (12k env steps per agent) was sized from this; its learning claims were
inconclusive by their precondition.

**Why they stop: the actor saturates** (``--watch 10000 --pre-tanh-penalty 0``, fixed start, seed 0, 100 000 env steps, AMD EPYC, two
probes at once, ~150-165 env steps/s). ``--watch`` prints the actor's linear-velocity command v on the last 500
stored observations and its pre-tanh activation:

* the chapter's TD3 without the penalty: the pre-tanh v activation is −18.6 at 4 000 env steps (learning starts at 2 000) and −17.5 at
  100 000; tanh's gradient there is ~1e-15, so no critic signal moves the actor off v = 0 again. The stored (noisy)
  actions average v = 0.04; no step pays a positive reward after the first tenth; ζ 0.39, then 0.45 in every tenth.
  In the first tenth 85 % of the episodes crash, within ~100 steps, and curiosity pays on 0.5 % of the steps (~1.9
  each): the critic learns that moving costs, and Adam takes v to its bound in ~1 000 gradient steps;
* a crash at −10 instead of −100 (``--r-crashed -10``): the same (ζ 0.39 → 0.45 fixed; random start 0.40 → 0.37).
  The crash's scale is not what stops it;
* the actor's learning rate at 1e-4 (``--actor-lr 1e-4``, critic 1e-3): pre-tanh −7.5 at 10k, −2.2 at 20-30k (it
  moves a little), −10 at 50k, −8.7 at 100k; ζ per tenth 0.39 … 0.59, 0.54, no completion. Seed 1: −11.4 from 20k
  on, ζ 0.45 flat. It only slows the saturation down;
* Table 9.1's DDPG (``--thesis``, 30 000 steps): saturated at the other bound, pre-tanh **+28** (v = 1, full speed)
  from 5 000 steps on; 95-100 % of its episodes crash, ζ 0.39-0.43;
* **a penalty on the pre-tanh activations** (``--pre-tanh-penalty 1``: w / 2 · their squared batch mean joins the
  actor's loss, ``AgentConfig.actor_pre_tanh_penalty``): the actor stays in tanh's working range (pre-tanh −0.1 to
  −0.3, v 0.36-0.47 throughout). ζ per tenth **0.456, 0.599, 0.597, 0.599, 0.696, 0.706, 0.721, 0.713, 0.714,
  0.725**; the crash share falls from 0.99 to 0.10-0.35 and the episodes lengthen to ~460 steps; no completion
  (ζ ≥ 0.93) yet. With w = 0.1: ζ 0.456 → 0.71, but 0.94-1.0 of the last episodes crash. From random starts
  (w = 1, 40 000 steps): ζ 0.389, 0.444, 0.507, 0.573, 0.543, 0.648, 0.649, 0.638, 0.584, 0.488, crashes 0.6-1.0.

So the chapter's learner carries the penalty at w = 1 (``ch09.ACTOR_PRE_TANH_PENALTY``, not in the thesis), and the
default trains every agent 40 000 env steps (``priorlib/experiments/ch09_profile.py``).
"""

from __future__ import annotations

import argparse
import json
import time

import priorlib  # noqa: F401  (pins the numerical path before numpy and torch load)
import numpy as np

def make_env(reward: str, start: str, n_envs: int, seed: int, mapping: str = "known_pose",
             r_crashed: float | None = None):
    """The chapter's training env (``priorlib.experiments.ch09.train_env``: the task, the rewards, the start modes)."""
    from priorlib.experiments import ch09

    return ch09.train_env(reward, start, seed, n_envs, mapping,
                          r_crashed=ch09.R_CRASHED if r_crashed is None else r_crashed)


def actor_watch(every: int):
    """A callback that, every ``every`` env steps, prints (stderr) one JSON row on the actor over the last 500 stored
    observations: its linear-velocity command v ∈ [0, 1] (mean, share below 0.05), the mean pre-tanh activation of v
    (below about −5 the tanh's gradient has vanished: the actor cannot leave v = 0), the critic's Q there, the stored
    (noisy) actions' mean v, and the share and mean of the positive rewards over the last 500 steps of every robot."""
    import sys

    import torch as th
    from stable_baselines3.common.callbacks import BaseCallback

    class ActorWatch(BaseCallback):
        def __init__(self):
            super().__init__()
            self.rows: list[dict] = []
            self.rewards: list[np.ndarray] = []

        def _on_step(self) -> bool:
            self.rewards = (self.rewards + [np.asarray(self.locals["rewards"], float).copy()])[-500:]
            if self.num_timesteps % every >= self.training_env.num_envs:
                return True
            buf, actor = self.model.replay_buffer, self.model.actor
            idx = np.arange(max(0, buf.pos - 500), buf.pos) if buf.pos else np.arange(0)
            if not len(idx):
                return True
            obs = th.as_tensor(buf.observations[idx, 0], dtype=th.float32)
            with th.no_grad():
                pre = actor.mu[:-1](actor.extract_features(obs, actor.features_extractor))
                act = th.tanh(pre)
                q = float(self.model.critic.q1_forward(obs, act).mean())
            v, r = (act[:, 0].numpy() + 1) / 2, np.concatenate(self.rewards)
            row = {"t": int(self.num_timesteps), "v_mean": round(float(v.mean()), 3),
                   "v_below_0.05": round(float((v < 0.05).mean()), 2), "pre_tanh_v_mean": round(float(pre[:, 0].mean()), 2),
                   "q_mean": round(q, 2), "stored_v_mean": round(float(((buf.actions[idx, 0, 0] + 1) / 2).mean()), 3),
                   "positive_reward_share": round(float((r > 0).mean()), 4),
                   "positive_reward_mean": round(float(r[r > 0].mean()), 2) if (r > 0).any() else 0.0}
            self.rows.append(row)
            print(json.dumps(row), file=sys.stderr, flush=True)
            return True

    return ActorWatch()


def main() -> None:
    from dataclasses import replace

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
    what_if = ap.add_argument_group("what-ifs (not the chapter's settings)")
    what_if.add_argument("--r-crashed", type=float, default=None, help="the crash's reward (the chapter: -100)")
    what_if.add_argument("--sigma", type=float, default=None, help="the exploration noise's σ (the chapter: 0.2)")
    what_if.add_argument("--actor-lr", type=float, default=None, help="the actor's learning rate (the chapter: 1e-3)")
    what_if.add_argument("--pre-tanh-penalty", type=float, default=None, metavar="W", help="W / 2 · the actor's "
                         "squared pre-tanh activations in its loss (the chapter: 1, --thesis: none; 0: none)")
    what_if.add_argument("--critic-lr", type=float, default=None, help="the critic's learning rate (the chapter: "
                         "the actor's)")
    ap.add_argument("--watch", type=int, default=0, metavar="N", help="every N env steps print the actor's v and its "
                    "pre-tanh activation to stderr (0: off)")
    args = ap.parse_args()
    for name in ("steps", "n_envs"):
        if getattr(args, name) < 1:
            ap.error(f"--{name.replace('_', '-')} must be >= 1, got {getattr(args, name)}")
    for name in ("sigma", "actor_lr", "critic_lr"):
        if getattr(args, name) is not None and not getattr(args, name) > 0:
            ap.error(f"--{name.replace('_', '-')} must be > 0, got {getattr(args, name)}")
    if args.pre_tanh_penalty is not None and not args.pre_tanh_penalty >= 0:
        ap.error(f"--pre-tanh-penalty must be >= 0, got {args.pre_tanh_penalty}")
    if args.thesis:
        from priorlib.agents.nav_presets import TABLE_8_1

        cfg = AgentConfig("ddpg", net_arch=(256, 256, 256), critic_action_layer=1, **TABLE_8_1)
        args.algo = "ddpg-thesis"
    else:
        cfg = ch09.agent_config(ch09.make_profile("default"))
        if args.algo != "td3":
            cfg = replace(cfg, algo=args.algo)
    changes = {k: v for k, v in (("noise_sigma", args.sigma), ("learning_rate", args.actor_lr),
                                 ("critic_learning_rate", args.critic_lr),
                                 ("actor_pre_tanh_penalty", args.pre_tanh_penalty)) if v is not None}
    if args.actor_lr is not None and args.critic_lr is None and cfg.critic_learning_rate is None:
        changes["critic_learning_rate"] = cfg.learning_rate        # a what-if on the actor alone
    cfg = replace(cfg, **changes)
    env = make_env(args.reward, args.start, args.n_envs, args.seed, r_crashed=args.r_crashed)
    log, maps = EpisodeLogger(), EpisodeMapLogger()
    callbacks = [log, maps] + ([actor_watch(args.watch)] if args.watch else [])
    with flushed_denormals():
        model = make_agent(cfg, env, seed=args.seed)
        t0 = time.perf_counter()
        model.learn(args.steps, callback=CallbackList(callbacks))
        wall = time.perf_counter() - t0
    arr = log.arrays()
    end, out, zeta, length = arr["end_steps"], arr["outcomes"], np.asarray(maps.completeness), arr["lengths"]
    tenth = args.steps / 10
    bins = [(end > k * tenth) & (end <= (k + 1) * tenth) for k in range(10)]

    def per(values, fn):
        return [round(float(fn(values[b])), 3) if b.any() else None for b in bins]

    print(json.dumps({"benchmark": "ch09_learning", "reward": args.reward, "start": args.start, "algo": args.algo,
                      "seed": args.seed, "n_envs": args.n_envs,
                      "what_ifs": {"r_crashed": args.r_crashed, **changes},
                      "env_steps": int(model.num_timesteps),
                      "wall_s": round(wall, 1), "steps_per_s": round(model.num_timesteps / wall, 1),
                      "episodes": int(len(out)), "zeta_per_tenth": per(zeta, np.mean),
                      "completed_per_tenth": per(out == 5, np.mean), "crashed_per_tenth": per(out == 1, np.mean),
                      "length_per_tenth": per(length, np.mean),
                      "actor_last": callbacks[-1].rows[-1] if args.watch and callbacks[-1].rows else None}))


if __name__ == "__main__":
    main()
