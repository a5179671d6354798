"""Learning and speed of the navigation presets; prints one JSON line.

For each preset (``priorlib.agents.nav_presets``): the greedy success ratio on its task's 50 fixed (start, target)
pairs after 25 %, 50 % and 100 % of its budget (env steps sized to about 10 minutes of one core), the env steps and
gradient steps done, the wall seconds, and its update against the roofline (``priorlib.agents.throughput.roofline``:
SB3's ``train`` against a plain torch forward/backward of the same networks and batch, timed in the same process).

Throughput before / after on the ch8 Env-1 task, measured in the same run: "before" is the set-up of the
navigation probe (one env, 64-64 networks, batch 64, one gradient step per env step, SB3 DDPG with Table 8.1's
optimiser settings), "after" each learning preset of that task (256-256 networks); both report env steps / s,
gradient steps / s, where the time goes (env, update, the rest of SB3's collection) and the roofline ratio, plus
the same for the TD3 learner on one env at replay ratio 1 (its update without batched collection).

    python benchmarks/learning.py                         # every learning and thesis preset, seed 0 (~1.5 h)
    python benchmarks/learning.py --presets ch8_env1/td3 --jobs 2 --seeds 0,1
    python benchmarks/learning.py --throughput-only       # before / after speed only (~2 min)
    python benchmarks/learning.py --presets ch8_env1/td3 --agent batch_size=256,replay_ratio=0.25 --no-throughput

``--jobs`` runs presets in that many processes at once (each single-threaded: one core per preset).

The learned-state tasks of chapters 4 and 5 (a State-Net pre-trained on camera + LiDAR, then DQN / DDPG on its
state) have their own probes, which run the chapters' units themselves: ``benchmarks/ch04_learning.py`` and
``benchmarks/ch05_learning.py`` (steps / s, success per 10 000 env steps, the final greedy test).
"""

from __future__ import annotations

import argparse
import multiprocessing
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace

import priorlib  # noqa: F401  (pins the numerics)
from priorlib.agents.config import AgentConfig
from priorlib.agents.nav_presets import PRESETS, TABLE_8_1, NavPreset
from priorlib.experiments.agents_profile import LEARNING, MORE_LEARNERS, THESIS

THROUGHPUT_STEPS = 4000     # env steps timed per set-up (after learning_starts)


def _before() -> NavPreset:
    """The navigation probe's set-up: one env, 64-64, batch 64, replay ratio 1 (the issue's 'before')."""
    kw = dict(TABLE_8_1, net_arch=(64, 64), critic_action_layer=1, noise_dt=0.01)
    return NavPreset("ch8_env1", "probe-64x64", "ch8_env1", AgentConfig(algo="ddpg", buffer_size=100_000, **kw),
                     n_envs=1, env_steps=THROUGHPUT_STEPS, thesis=False, deviations=("the probe's set-up",))


def _one_env() -> NavPreset:
    """The ch8 TD3 learner (256-256, batch 128) on one env at replay ratio 1: the update without batched collection."""
    p = PRESETS["ch8_env1/td3"]
    return replace(p, variant="td3-1env", n_envs=1, agent=replace(p.agent, replay_ratio=1.0))


def throughput(p: NavPreset) -> dict:
    from priorlib.agents.nav_learning import build
    from priorlib.agents.throughput import roofline, time_split

    model = build(p, seed=0)
    model.learn(max(p.agent.learning_starts or 0, 100) + 8 * p.n_envs)
    split = time_split(model, THROUGHPUT_STEPS)
    roof = roofline(model, steps=200)
    return {"preset": p.name, "n_envs": p.n_envs, "net_arch": list(p.agent.net_arch), "batch": p.agent.batch_size,
            "replay_ratio": p.agent.replay_ratio, **{k: round(v, 4) for k, v in split.items()},
            "roofline": {k: round(v, 6) for k, v in roof.items()}}


def with_agent_overrides(p: NavPreset, overrides: dict) -> NavPreset:
    """``p`` with AgentConfig fields replaced (a variant to compare; the name says so)."""
    if not overrides:
        return p
    agent = AgentConfig.from_kwargs(**{**{f: getattr(p.agent, f) for f in p.agent.__dataclass_fields__}, **overrides})
    tag = ",".join(f"{k}={v}" for k, v in overrides.items())
    return replace(p, variant=f"{p.variant}+{tag}", agent=agent, thesis=False, deviations=p.deviations + (tag,))


TUPLE_FIELDS = ("net_arch", "critic_arch")


def parse_overrides(text: str) -> dict:
    """``"batch_size=128,replay_ratio=0.5"`` → typed values: int, float, true / false, none; ``net_arch`` and
    ``critic_arch`` as layer widths joined by ``|`` (``net_arch=128|128``, ``net_arch=256``)."""
    out: dict = {}
    for item in filter(None, text.split(",")):
        key, _, value = item.partition("=")
        if not key or not value:
            sys.exit(f"--agent needs key=value pairs, got {item!r}")
        if key in TUPLE_FIELDS:
            try:
                out[key] = tuple(int(v) for v in value.split("|"))
            except ValueError:
                sys.exit(f"--agent {key} needs integer layer widths joined by '|', got {value!r}")
            continue
        lowered = value.lower()
        if lowered in ("true", "false", "none"):
            out[key] = {"true": True, "false": False, "none": None}[lowered]
            continue
        for cast in (int, float):
            try:
                out[key] = cast(value)
                break
            except ValueError:
                continue
        else:
            out[key] = value
    return out


def learn(name: str, seed: int, scale: float, overrides: dict | None = None) -> dict:
    from priorlib.agents.nav_learning import CHECKPOINTS, learning_curve
    from priorlib.agents.throughput import roofline
    from priorlib.experiments.agents import scaled

    p = with_agent_overrides(PRESETS[name], overrides or {})
    name = p.name
    steps = scaled(p, scale)
    t0 = time.perf_counter()
    model, curve = learning_curve(p, seed, env_steps=steps, checkpoints=CHECKPOINTS)
    wall = time.perf_counter() - t0
    try:
        roof = roofline(model, steps=100)
    except ValueError as err:                 # e.g. a budget too small to fill one batch: keep the curve
        roof = {"ratio": float("nan"), "sb3_gflops": float("nan"), "error": str(err)}
    return {"preset": name, "task": p.task, "algo": p.agent.algo, "thesis": p.thesis, "seed": seed,
            "env_steps_budget": steps, "wall_s": round(wall, 1),
            "checkpoints": [{k: (round(v, 3) if isinstance(v, float) else v) for k, v in c.items()}
                            for c in curve["checkpoints"]],
            "roofline_ratio": round(roof["ratio"], 3), "update_gflops": round(roof["sb3_gflops"], 2),
            **({"roofline_error": roof["error"]} if "error" in roof else {})}


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--presets", default=",".join(LEARNING + MORE_LEARNERS + THESIS), help="comma-separated preset names")
    ap.add_argument("--seeds", default="0", help="comma-separated seeds")
    ap.add_argument("--budget-scale", type=float, default=1.0, help="multiple of each preset's env-step budget")
    ap.add_argument("--jobs", type=int, default=1, help="presets trained at once, one core each")
    ap.add_argument("--throughput-only", action="store_true", help="only the before / after speed measurement")
    ap.add_argument("--agent", default="", help="AgentConfig overrides for every preset, e.g. "
                    "'batch_size=128,replay_ratio=0.5' or 'net_arch=128|128' (a variant, named as such)")
    ap.add_argument("--no-throughput", action="store_true", help="skip the before / after speed measurement")
    args = ap.parse_args(argv)
    names = [n for n in args.presets.split(",") if n]
    bad = [n for n in names if n not in PRESETS]
    if bad:
        sys.exit(f"unknown preset(s) {bad}; available: {', '.join(PRESETS)}")
    seeds = [int(s) for s in args.seeds.split(",")]
    if args.jobs < 1 or args.budget_scale <= 0:
        sys.exit("--jobs must be >= 1 and --budget-scale > 0")
    overrides = parse_overrides(args.agent)
    out: dict = {"benchmark": "learning",
                 "baseline": "before = the probe's one-env 64-64 DDPG; roofline = plain torch fwd/bwd of the same "
                             "shapes, timed in the same process"}
    if not args.no_throughput:
        out["throughput_ch8_env1"] = {
            "before": throughput(_before()), "one_env": throughput(_one_env()),
            "after": [throughput(PRESETS[n]) for n in LEARNING + MORE_LEARNERS if PRESETS[n].task == "ch8_env1"]}
    if not args.throughput_only:
        jobs = [(n, s, args.budget_scale, overrides) for n in names for s in seeds]
        with ProcessPoolExecutor(args.jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
            out["learning"] = list(pool.map(learn, *zip(*jobs)))
    print(json.dumps(out))


if __name__ == "__main__":
    main()
