"""Where an SB3 training step's time goes on the LiDAR navigation env; prints one JSON line.

For SB3 DQN (discrete actions, 64-64 MLP) with the thesis's schedule — chapter 4 updates the Q-net at
every training step (``train_freq=1``) — and, for reference, with SB3's default of one gradient step
every 4 env steps; and for
DDPG (continuous actions, the thesis's actor/critic of §9.3.3: three 512-unit layers, the action fed at
the critic's second layer, one gradient step per env step) on ``priorlib/Nav…-v0`` (ch8 Env-1,
TurtleBot3, 100-beam LiDAR, target in the robot frame and the previous action, flattened by
``priorlib.envs.FlattenObs``): the time
spent inside the env and its wrappers (``priorlib.agents.throughput.time_split``: a timer around the VecEnv
SB3 wraps them in) as a share of the
wall time of ``model.learn``, and training steps per second. The baseline is the same model's own
training loop in the same run. Goal: env share ≤ 15 % for the thesis's configurations (the SB3-default
DQN figure is reported beside it, not judged).

``--part ch04`` (or ``all``) measures chapter 4's learners on its task (Env-1, 32×24 camera + 40-beam LiDAR,
``priorlib.experiments.ch04``): DQN on the State-Net's state (env + encoder forward inside the timed VecEnv,
1 robot and 4 robots stepped together) and end-to-end DQN (the State-Net trained by the TD loss). Goal: the
env + encoder share of a learned-state DQN step ≤ 25 %.

``--part ch05`` (or ``all``) measures chapter 5's DDPG (``priorlib.experiments.ch05``, Table 8.1, the action at the
critic's second layer) on its task (Env-1, continuous commands): on a frozen State-Net's state (camera + LiDAR
encoded inside the timed VecEnv) at 64-64, 256-256 and the thesis's 3 × 512, 1 robot at replay ratio 1 and 4 robots
at 0.25; and on the true pose. It is what chapter 5's default networks and budgets are sized from.

``--part ch08`` (or ``all``) measures chapter 8's learners (``priorlib.experiments.ch08``: TD3 and Table 8.1's DDPG
behind the Fig. 8.2 LiDAR convolutions, 8 robots) on Env-1 bare (the TD agent), with a known-pose mapper per robot at
the RBPF's update cadence (the entropy agent) and with the RBPF in the loop; ``mapping_share_of_a_step`` is
1 − (mapped rate / bare rate): the share of a mapped training step's time that the mapping adds. Goal: ≤ 10 % for
known-pose mapping.

``--part ch09`` (or ``all``) measures chapter 9's DDPG (Table 9.1, 3 × 256 and 3 × 512) on the Env-1 apartment with
the curiosity reward (``benchmarks/ch09_learning.py``'s task), 8 robots mapping with known_pose at the RBPF cadence or
with the RBPF.
"""

from __future__ import annotations

import argparse
import json

import gymnasium as gym
import torch as th

import priorlib.envs  # noqa: F401  (registers the ids)
from priorlib.agents.deep import AgentConfig, make_agent
from priorlib.agents.throughput import time_split
from priorlib.agents.training import train_logged
from priorlib.envs.wrappers import FlattenObs

STEPS = 4000
WARMUP = 1200
GOAL_ENV_SHARE = 0.15


def measure(env_id: str, cfg: AgentConfig) -> dict:
    """Env share of training time and training steps/s for one agent."""
    env = FlattenObs(gym.make(env_id, map="ch8_env1", max_steps=400, obs_keys=("lidar", "target_rel", "prev_action")))
    model = make_agent(cfg, env, seed=0)
    model.learn(WARMUP)                       # fill the buffer past learning_starts, compile kernels
    split = time_split(model, STEPS)          # the env's time: SB3's DummyVecEnv around it, and everything inside
    return {"steps_per_s": round(split["env_steps_per_s"], 1), "env_share": round(split["env_share"], 4),
            "env_steps_per_s_inside_training": round(split["env_steps_per_s"] / max(split["env_share"], 1e-9), 1)}


GOAL_CH04_SHARE = 0.25


def measure_ch04(condition: str, n_envs: int, replay_ratio: float, steps: int = 3000) -> dict:
    """Chapter 4's DQN on its task: env (and, for the State-Net, encoder) share and training steps/s."""
    from dataclasses import replace

    from priorlib.experiments import ch04

    prof = replace(ch04.PROFILES["default"], n_envs=n_envs, replay_ratio=replay_ratio)
    config, env, callbacks = ch04.build_learner(prof, ch04.CONDITION_SPECS[condition], seed=0)
    model, _ = train_logged(config, env, 1200, 0, callbacks)
    split = time_split(model, steps)
    env.close()
    return {"steps_per_s": round(split["env_steps_per_s"], 1), "env_share": round(split["env_share"], 4),
            "update_share": round(split["update_share"], 4), "n_envs": n_envs, "replay_ratio": replay_ratio}


def ch04_part() -> dict:
    th.set_num_threads(1)
    out = {"learned_state_1env": measure_ch04("srl_fusion", 1, 1.0),
           "learned_state_4env": measure_ch04("srl_fusion", 4, 0.25),
           "true_pose_1env": measure_ch04("true_pose", 1, 1.0),
           "true_pose_4env": measure_ch04("true_pose", 4, 0.25),
           "end_to_end_1env": measure_ch04("end_to_end", 1, 1.0, steps=800),
           "end_to_end_4env": measure_ch04("end_to_end", 4, 0.25, steps=1500)}
    out["goal_env_share_max"] = GOAL_CH04_SHARE
    out["goals_met"] = {k: out[k]["env_share"] <= GOAL_CH04_SHARE for k in ("learned_state_1env", "learned_state_4env")}
    out["ratio_4env_vs_1env"] = round(out["learned_state_4env"]["steps_per_s"] / out["learned_state_1env"]["steps_per_s"], 2)
    return out


def measure_ch05(agent: str, net_arch: tuple[int, ...], n_envs: int, replay_ratio: float, steps: int = 3000) -> dict:
    """Chapter 5's DDPG on its task: env (and encoder) share and training steps/s (an untrained State-Net: its
    forward costs the same)."""
    from dataclasses import replace

    import numpy as np

    from priorlib.envs.vec import BatchedNavVecEnv
    from priorlib.experiments import ch05
    from priorlib.srl.encoders import make_encoder

    prof = replace(ch05.PROFILES["default"], net_arch=net_arch, n_envs=n_envs, replay_ratio=replay_ratio)
    enc = (None, None, None)
    if agent != "true_pose":
        space = BatchedNavVecEnv(1, seed=0, **{**ch05.TASK, "obs_keys": ch05.SENSORS + ch05.EXTRAS}).observation_space
        enc = (make_encoder(space, ch05.SENSORS, ch05.STATE_DIM), np.zeros(ch05.STATE_DIM), np.ones(ch05.STATE_DIM))
    env = ch05.rl_env(prof, agent, "ch4_env1", 0, n_envs, *enc)
    model = make_agent(ch05.ddpg_config(prof), env, seed=0)
    model.learn(1500)
    split = time_split(model, steps)
    env.close()
    return {"steps_per_s": round(split["env_steps_per_s"], 1), "env_share": round(split["env_share"], 4),
            "update_share": round(split["update_share"], 4), "net_arch": list(net_arch), "n_envs": n_envs,
            "replay_ratio": replay_ratio}


def ch05_part() -> dict:
    th.set_num_threads(1)
    out = {}
    for arch in ((64, 64), (256, 256), (512, 512, 512)):
        name = "x".join(map(str, arch))
        out[f"learned_state_{name}_1env"] = measure_ch05("ours", arch, 1, 1.0, steps=600 if len(arch) > 2 else 2000)
        out[f"learned_state_{name}_4env"] = measure_ch05("ours", arch, 4, 0.25)
    out["true_pose_256x256_4env"] = measure_ch05("true_pose", (256, 256), 4, 0.25)
    return out


def measure_ch08(agent: str, algo: str, steps: int = 3000) -> dict:
    """Chapter 8's learner (the Fig. 8.2 convolutions) on Env-1, 8 robots: env share (the SLAM mappers inside the timed
    VecEnv for the entropy agents) and training steps/s."""
    from dataclasses import replace

    from priorlib.experiments import ch08

    prof = replace(ch08.PROFILES["default"], algo=algo)
    env = ch08.train_env(agent, 0, prof.n_envs)
    model = make_agent(ch08.agent_config(prof), env, seed=0)
    model.learn(2500)
    split = time_split(model, steps)
    env.close()
    return {"steps_per_s": round(split["env_steps_per_s"], 1), "env_share": round(split["env_share"], 4),
            "update_share": round(split["update_share"], 4), "algo": algo, "n_envs": prof.n_envs}


def ch08_part() -> dict:
    """TD3 (the chapter's learner) and Table 8.1's DDPG, bare (TD), with known-pose mapping at the RBPF cadence and
    with the RBPF in the loop; the mapping's share is the entropy agent's env share minus the bare one's."""
    th.set_num_threads(1)
    out = {f"{algo}_{agent}": measure_ch08(agent, algo, steps=1000 if agent == "entropy_rbpf" else 3000)
           for algo in ("td3", "ddpg") for agent in ("td", "entropy", "entropy_rbpf")}
    for algo in ("td3", "ddpg"):
        bare = 1 / out[f"{algo}_td"]["steps_per_s"]
        for agent in ("entropy", "entropy_rbpf"):
            out[f"{algo}_{agent}"]["mapping_share_of_a_step"] = round(1 - bare * out[f"{algo}_{agent}"]["steps_per_s"],
                                                                      4)
    out["goal_known_pose_mapping_share_max"] = 0.10
    return out


def measure_ch09(width: int, mode: str, steps: int = 2000) -> dict:
    """Chapter 9's DDPG (Table 9.1: 3 × ``width``, the action at the critic's second layer, Table 8.1's other settings)
    on the Env-1 apartment with the curiosity reward, 8 robots, each mapping with ``mode`` (known_pose at the RBPF
    cadence, or rbpf): env (+ SLAM + curiosity) share and training steps/s."""
    from ch09_learning import make_env

    from priorlib.agents.nav_presets import TABLE_8_1

    env = make_env("curiosity", "random", 8, 0, mapping=mode)
    model = make_agent(AgentConfig("ddpg", net_arch=(width,) * 3, critic_action_layer=1, **TABLE_8_1), env, seed=0)
    model.learn(1500)
    split = time_split(model, steps)
    env.close()
    return {"steps_per_s": round(split["env_steps_per_s"], 1), "env_share": round(split["env_share"], 4),
            "update_share": round(split["update_share"], 4), "width": width, "mapping": mode, "n_envs": 8}


def ch09_part() -> dict:
    th.set_num_threads(1)
    return {f"ddpg_3x{w}_{m}": measure_ch09(w, m, steps=800 if m == "rbpf" else 2000)
            for w in (256, 512) for m in ("known_pose", "rbpf")}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--part", choices=("all", "nav", "ch04", "ch05", "ch08", "ch09"), default="all")
    part = ap.parse_args().part
    parts = {"ch04": ch04_part, "ch05": ch05_part, "ch08": ch08_part, "ch09": ch09_part}
    if part in parts:
        print(json.dumps({"benchmark": "agents", "baseline": "the same model's training loop (model.learn wall time)",
                          part: parts[part]()}))
        return
    th.set_num_threads(1)
    dqn = measure("priorlib/NavDiscrete-v0", AgentConfig("dqn", net_arch=(64, 64), learning_starts=1000, train_freq=1))
    dqn_sb3 = measure("priorlib/NavDiscrete-v0", AgentConfig("dqn", net_arch=(64, 64), learning_starts=1000))
    ddpg = measure("priorlib/NavContinuous-v0",
                   AgentConfig("ddpg", net_arch=(512, 512, 512), critic_action_layer=1, learning_rate=1e-3,
                               critic_learning_rate=1e-4, critic_l2=1e-2, action_noise="ou", noise_sigma=0.2,
                               batch_size=64, tau=0.001, learning_starts=1000))
    out = {"benchmark": "agents", "baseline": "the same model's training loop (model.learn wall time)",
           "env": "ch8_env1, turtlebot3, 100-beam LiDAR + target_rel + prev_action, flattened", "steps": STEPS,
           "dqn": dqn, "ddpg": ddpg, "dqn_sb3_default_train_freq4": dqn_sb3, "goal_env_share_max": GOAL_ENV_SHARE,
           "goals_met": {k: v["env_share"] <= GOAL_ENV_SHARE for k, v in (("dqn", dqn), ("ddpg", ddpg))}}
    if part == "all":
        out["ch04"] = ch04_part()
        out["ch05"] = ch05_part()
        out["ch08"] = ch08_part()
        out["ch09"] = ch09_part()
    print(json.dumps(out))


if __name__ == "__main__":
    main()
