"""Chapter 7: PIRATE in pipe networks — single PPO on kinematic / visual / visual+LSTM observations
(Fig. 7.8), hierarchical RL with pre-trained or simultaneously trained skills (Fig. 7.9), distance travelled
in the evaluation network (Table 7.4) beside our scripted expert. The claim rules live in
:mod:`priorlib.experiments.ch07_claims`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from priorlib.agents.deep import AgentConfig, make_agent
from priorlib.agents.training import NoopPolicy, RandomPolicy, evaluate
from priorlib.experiments.contract import ExperimentRecord, Unit, UnitKey, condition, text_table
from priorlib.profiles import RunSettings
from priorlib.report import ResultStore
from priorlib.report.executors import run_units_parallel
from priorlib.stats import aggregate
from priorlib.experiments.ch07_profile import (Ch07Profile, DEFAULT_PPO, FULL_PPO_STEPS_PER_S, PROFILES,  # noqa: F401
                                             THESIS_PPO, deviations, deviations_text, full_estimate, make_profile,
                                             training_steps)  # (profiles live there)

CHAPTER = "ch07"
OBS_SETS = ("kinematic", "visual", "visual_lstm")
FIG78_NETWORKS = ("static3", "random3")
AGENTS = ("srl_visual", "hrl_simul", "hrl_visual")
SKILLS = ("clamp_drive", "enter_turn", "exit_turn")
#: the specialised environment and auxiliary reward of each skill (Section 7.4.2)
SKILL_TASKS = {"clamp_drive": {"network": "straight", "w_clamp": 0.002, "max_steps": 200},
               "enter_turn": {"network": "bend_entry", "w_depth": 0.01, "max_steps": 80},
               "exit_turn": {"network": "bend_exit", "w_clamp": 0.002, "max_steps": 80}}
TABLE_7_4_THESIS = {"srl_visual": 2.02, "hrl_simul": 4.83, "hrl_visual": 6.60, "human": 4.88}


# ---- agents ----------------------------------------------------------------------------------------
def ppo_config(prof: Ch07Profile, obs: str, recurrent: bool = False) -> AgentConfig:
    """The profile's PPO for an observation set ('kinematic' or 'visual'): the Fig. 7.5 / 7.6 feature extractor,
    and an LSTM for VISUAL + LSTM."""
    return dataclasses.replace(prof.ppo, recurrent=recurrent,
                               features_extractor="shared_tanh" if obs == "kinematic" else "depth_and_kinematics")


def master_config(prof: Ch07Profile, obs: str = "visual") -> AgentConfig:
    """The HRL master's PPO: :func:`ppo_config` with option-level rollouts of ``master_n_steps`` options and
    γ^option_steps per option."""
    cfg = ppo_config(prof, obs)
    return dataclasses.replace(cfg, n_steps=prof.master_n_steps, batch_size=min(cfg.batch_size, prof.master_n_steps),
                               gamma=cfg.gamma ** prof.option_steps)


def _ppo(env, obs: str, seed: int, prof: Ch07Profile, recurrent: bool = False):
    """PPO with the thesis's networks, built by :func:`~priorlib.agents.deep.make_agent`."""
    return make_agent(ppo_config(prof, obs, recurrent), env, seed=seed)


def _env(prof: Ch07Profile, **kw):
    from priorlib.envs.pirate.env import PirateEnv
    return PirateEnv(**{"max_steps": prof.train_max_steps, **kw})


def _curve(env) -> dict[str, np.ndarray]:
    """The training log of a PirateEnv: per episode its end step, distance and outcome (``OUTCOME_CODES``)."""
    from priorlib.agents.outcomes import OUTCOME_CODES
    return {"episode_end_step": np.array([e[0] for e in env.episodes], dtype=float),
            "episode_distance": np.array([e[1] for e in env.episodes], dtype=float),
            "episode_outcome": np.array([OUTCOME_CODES[e[2]] for e in env.episodes], dtype=np.int64)}


def _training_summary(curves: dict[str, np.ndarray]) -> dict[str, Any]:
    """Episodes run and the mean distance of the last fifth of them."""
    d = curves["episode_distance"]
    tail = d[-max(1, len(d) // 5):] if len(d) else np.zeros(1)
    return {"episodes": int(len(d)), "final_mean_distance": float(np.mean(tail))}


def evaluation(model, env, options: list[dict[str, Any] | None]) -> list[dict[str, Any]]:
    """The deterministic policy on fixed episodes: distance travelled, steps and completion of each."""
    ev = evaluate(model, env, options, seed=0, info_keys=("distance",))
    return [{"distance": float(d), "steps": int(n), "completed": o == "completed"}
            for d, n, o in zip(ev["distance"], ev["lengths"], ev["outcomes"])]


@dataclass(frozen=True)
class Fig78Unit(Unit):
    """One single-PPO run of Fig. 7.8: an observation set, a network, a seed and the profile's settings it reads."""

    condition_fields = ("obs_set", "network")
    reads = ("eval_max_steps", "fig78_steps", "ppo", "train_max_steps")

    obs_set: str
    network: str
    seed: int
    settings: RunSettings


def fig78_unit(spec: Fig78Unit) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Train one single PPO (observation set, network, seed) and evaluate it deterministically."""
    obs_set, network, seed, prof = spec.obs_set, spec.network, spec.seed, spec.settings
    obs = "kinematic" if obs_set == "kinematic" else "visual"
    env = _env(prof, network=network, obs=obs)
    model = _ppo(env, obs, seed, prof, recurrent=obs_set == "visual_lstm")
    model.learn(prof.fig78_steps)
    curves = _curve(env)
    from priorlib.envs.pirate.env import PirateEnv, make_network
    nets = [None] if network == "static3" else list(range(100, 103))   # random networks: three fixed draws
    eval_env = PirateEnv(network=network, obs=obs, max_steps=prof.eval_max_steps // 2)
    evals = evaluation(model, eval_env, [None if k is None else {"network": make_network(network,
                                                                                         np.random.default_rng(k))}
                                         for k in nets])
    eval_env.close()
    env.close()
    d = curves["episode_distance"]
    return {**_training_summary(curves), "best_distance": float(d.max()) if len(d) else 0.0,
            "eval_distance": float(np.mean([e["distance"] for e in evals])),
            "eval_completed": int(sum(e["completed"] for e in evals)), "eval_runs": len(evals)}, curves


def fig78_conditions(prof: Ch07Profile) -> list[str]:
    """The condition keys of the profile's Fig. 7.8 runs."""
    return [condition(o, n) for o, n in prof.fig78_runs]


def run_fig78(store: ResultStore, prof: Ch07Profile) -> ExperimentRecord:
    """Single PPO on the profile's observation set / network pairs (``full``: three observation sets, static and
    randomised 3-junction networks), every seed."""
    rec = store.experiment("fig7.8", _params(prof, "fig78_steps", "train_max_steps", "eval_max_steps") |
                           {"runs": [list(r) for r in prof.fig78_runs]}, list(prof.seeds))
    units = [Fig78Unit(o, n, s, prof) for o, n in prof.fig78_runs for s in prof.seeds]
    run_units_parallel(store, rec, units, fig78_unit)
    rec.finish({c: {k: rec.mean_over_seeds(c, k) for k in ("final_mean_distance", "eval_distance", "eval_completed")}
                for c in fig78_conditions(prof)})
    return rec


def simulation() -> dict[str, Any]:
    """What every chapter-7 result depends on besides its profile: the physics step and the task rules (a store
    holding results of another simulation reruns them)."""
    from priorlib.envs.pirate.task import RULES_VERSION
    from priorlib.envs.pirate.world import PHYSICS_DT
    return {"physics_dt": PHYSICS_DT, "task_rules": RULES_VERSION}


def _params(prof: Ch07Profile, *names: str) -> dict[str, Any]:
    """The experiment's parameters: the simulation, the PPO settings, option length and the named profile fields."""
    ppo = {k: getattr(prof.ppo, k) for k in ("learning_rate", "n_steps", "batch_size", "n_epochs", "clip_range",
                                             "gae_lambda", "ent_coef", "gamma", "log_std_init", "extra")}
    return simulation() | ppo | {k: getattr(prof, k) for k in ("option_steps",) + names}


# ---- hierarchical agents ---------------------------------------------------------------------------
def _skill_models(prof: Ch07Profile, seed: int, envs: dict[str, Any]) -> dict[str, Any]:
    return {sk: _ppo(envs[sk], "visual", seed + 10 * i, prof) for i, sk in enumerate(SKILLS)}


def _hrl_eval(prof: Ch07Profile, master, skills: dict[str, Any]) -> dict[str, Any]:
    """The master over deterministic skills in the evaluation network: distance, steps, completion, options."""
    from priorlib.agents.hrl import OptionsEnv, policy_fn
    from priorlib.envs.pirate.env import PirateEnv
    task = PirateEnv(network="eval5", obs="visual", max_steps=prof.eval_max_steps)
    env = OptionsEnv(task, SKILLS, [policy_fn(skills[s], True) for s in SKILLS], prof.option_steps, prof.ppo.gamma)
    out = evaluation(master, env, [None])[0]
    out["steps"] = task.steps                         # low-level steps, not options
    out["options"] = [SKILLS[k] for k in env.chosen]
    task.close()
    return out


@dataclass(frozen=True)
class Fig79Unit(Unit):
    """One agent of Fig. 7.9 (single PPO, HRL SIMUL or HRL VISUAL) for a seed and the profile's settings it reads."""

    condition_fields = ("agent",)
    reads = ("eval_max_steps", "fig79_max_steps", "master_n_steps", "master_steps", "option_steps", "ppo",
             "simul_rounds", "skill_steps", "train_max_steps")

    agent: str
    seed: int
    settings: RunSettings


def fig79_unit(spec: Fig79Unit) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Train one Fig. 7.9 agent on randomised 5-junction networks and evaluate it in the evaluation network.

    Every agent simulates ``prof.fig79_steps`` control steps in all: single PPO all of them in the full network;
    HRL VISUAL ``skill_steps`` in each skill's own env and ``master_steps`` in the full network; HRL SIMUL all of
    them in the full network, where each skill's share counts the steps the master gave the other, frozen skills
    (:func:`~priorlib.agents.hrl.learn_for_task_steps`). The expert's warm starts of the bend envs are not counted
    (no policy acts in them)."""
    agent, seed, prof = spec.agent, spec.seed, spec.settings
    from priorlib.agents.hrl import OptionsEnv, SkillInTaskEnv, learn_for_task_steps, policy_fn
    from priorlib.envs.pirate.env import PirateEnv
    task = _env(prof, network="random5", obs="visual", max_steps=prof.fig79_max_steps)
    if agent == "srl_visual":
        model = _ppo(task, "visual", seed, prof)
        model.learn(prof.fig79_steps)
        curves = _curve(task)
        ev = evaluation(model, PirateEnv(network="eval5", obs="visual", max_steps=prof.eval_max_steps), [None])[0]
        extra: dict[str, Any] = {"simulated_steps": task.total_steps}
    else:
        skill_envs = {sk: _env(prof, obs="visual", skill=sk, **SKILL_TASKS[sk]) for sk in SKILLS}
        skills = _skill_models(prof, seed, skill_envs)
        opts = OptionsEnv(task, SKILLS, [policy_fn(skills[s]) for s in SKILLS], prof.option_steps, prof.ppo.gamma)
        master = make_agent(master_config(prof), opts, seed=seed + 100)
        if agent == "hrl_visual":       # skills first, each in its specialised environment; then the master
            for sk in SKILLS:
                skills[sk].learn(prof.skill_steps)
            learn_for_task_steps(master, task, prof.master_steps)
        else:                           # all four together, in the full network, in alternating rounds
            spaces = [skill_envs[s].action_space for s in SKILLS]
            for i, sk in enumerate(SKILLS):
                skills[sk].set_env(SkillInTaskEnv(task, SKILLS, [policy_fn(skills[s]) for s in SKILLS], i,
                                                  lambda o: int(master.predict(o)[0]), prof.option_steps, spaces))
            for r in range(prof.simul_rounds):  # every learn starts a fresh episode: the others moved the robot
                learn_for_task_steps(master, task, max(1, prof.master_steps // prof.simul_rounds))
                for sk in SKILLS:
                    learn_for_task_steps(skills[sk], task, max(1, prof.skill_steps // prof.simul_rounds))
        curves = _curve(task)
        ev = _hrl_eval(prof, master, skills)
        extra = {"eval_options": ev.pop("options"),
                 "skill_env_episodes": {s: len(skill_envs[s].episodes) for s in SKILLS},
                 "simulated_steps": task.total_steps + sum(e.total_steps for e in skill_envs.values())}
        for sk, e in skill_envs.items():
            if agent == "hrl_visual":
                curves |= {f"{sk}_{k}": v for k, v in _curve(e).items()}
            e.close()
    task.close()
    return {**_training_summary(curves), "eval_distance": ev["distance"], "eval_completed": ev["completed"], "eval_steps": ev["steps"],
            **extra}, curves


def run_fig79(store: ResultStore, prof: Ch07Profile) -> ExperimentRecord:
    """The profile's Fig. 7.9 agents (``full``: single PPO, HRL SIMUL, HRL VISUAL) on randomised 5-junction
    networks, every seed."""
    rec = store.experiment("fig7.9", _params(prof, "skill_steps", "master_steps", "fig79_max_steps", "eval_max_steps",
                                             "simul_rounds", "master_n_steps") | {"agents": list(prof.fig79_agents)},
                           list(prof.seeds))
    run_units_parallel(store, rec, [Fig79Unit(a, s, prof) for a in prof.fig79_agents for s in prof.seeds], fig79_unit)
    rec.finish({a: {k: rec.mean_over_seeds(a, k) for k in ("final_mean_distance", "eval_distance", "eval_completed")}
                for a in prof.fig79_agents})
    return rec


def run_expert(store: ResultStore, prof: Ch07Profile) -> ExperimentRecord:
    """The scripted expert (privileged: it knows the network) in the evaluation network."""
    from priorlib.envs.pirate.env import PirateEnv
    from priorlib.envs.pirate.expert import ScriptedExpert
    rec = store.experiment("expert", simulation() | {"eval_max_steps": prof.eval_max_steps}, seeds=[])

    def unit(_):
        env = PirateEnv(network="eval5", obs="kinematic", max_steps=prof.eval_max_steps)
        env.reset(seed=0)
        ex = ScriptedExpert(env)
        res = ex.run(prof.eval_max_steps)
        skills = {s: ex.skill_log.count(s) for s in SKILLS}
        env.close()
        return {**res, "skill_steps": skills}, None
    store.run_units(rec, {UnitKey("eval5"): None}, unit)
    rec.finish({})
    return rec


# ---- baselines ------------------------------------------------------------------------------------
BASELINE_POLICIES = ("noop", "random")
#: The networks the learners train in and the evaluation network; :func:`baseline_max_steps` gives each its cap.
BASELINE_NETWORKS = ("static3", "random3", "random5", "eval5")


def baseline_max_steps(prof: Ch07Profile, network: str) -> int:
    """A baseline's episode cap in ``network``: the learners' there (Fig. 7.8's in the 3-junction networks, Fig.
    7.9's in the 5-junction ones) and the evaluation cap in the evaluation network."""
    return {"eval5": prof.eval_max_steps, "random5": prof.fig79_max_steps}.get(network, prof.train_max_steps)


@dataclass(frozen=True)
class BaselineUnit(Unit):
    """A policy that learns nothing — zero commands ('noop') or uniform random ones ('random') — in one network."""

    condition_fields = ("policy", "network")

    policy: str
    network: str
    episodes: int
    max_steps: int


def baseline_unit(spec: BaselineUnit) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Distance travelled in each of ``episodes`` seeded episodes (kinematic observations: the policy ignores them)."""
    from priorlib.envs.pirate.env import PirateEnv

    env = PirateEnv(network=spec.network, obs="kinematic", max_steps=spec.max_steps)
    policy = NoopPolicy(env.action_space) if spec.policy == "noop" else RandomPolicy(env.action_space, 0)
    ev = evaluation(policy, env, [None] * spec.episodes)
    env.close()
    d = np.array([e["distance"] for e in ev])
    return {"mean_distance": float(d.mean()), "completed": int(sum(e["completed"] for e in ev))}, {"distance": d}


def run_baselines(store: ResultStore, prof: Ch07Profile) -> ExperimentRecord:
    """The no-op and the random policy in every network: the same-run baselines of the learning claims."""
    rec = store.experiment("baselines", simulation() | {"episodes": prof.baseline_episodes,
                                                        "train_max_steps": prof.train_max_steps,
                                                        "fig79_max_steps": prof.fig79_max_steps,
                                                        "eval_max_steps": prof.eval_max_steps}, seeds=[])
    units = [BaselineUnit(p, n, prof.baseline_episodes if n != "eval5" else 1, baseline_max_steps(prof, n))
             for p in BASELINE_POLICIES for n in BASELINE_NETWORKS]
    run_units_parallel(store, rec, units, baseline_unit)
    rec.finish({u.key.condition: rec.metrics(u.key)["mean_distance"] for u in units})
    return rec


def baseline_distances(baselines: ExperimentRecord, network: str) -> np.ndarray:
    """The episode distances of the stronger of the two baselines (the one that travels further) in ``network``."""
    runs = [baselines.curve(UnitKey(condition(p, network)), "distance") for p in BASELINE_POLICIES]
    return max(runs, key=lambda d: float(np.mean(d)))


def _iqm(rec: ExperimentRecord, cond: str, metric: str) -> Any:
    """The IQM over seeds of ``cond``'s ``metric``, with its 95 % interval."""
    return aggregate(np.asarray(rec.per_seed(cond, metric), dtype=float))


# ---- text ------------------------------------------------------------------------------------------
FIGURE_NAMES = {"fig7.2": "fig7.2_pirate_model.png", "fig7.9b": "fig7.9b_evaluation_network.png",
                "fig7.8": "fig7.8_observation_sets.png", "fig7.9": "fig7.9_hrl_vs_ppo.png",
                "fig7.4": "fig7.4_skill_pretraining.png",
                "table7.4": "table7.4_distance.png"}
FIGURE_SOURCES = {"fig7.2": ("priorlib/envs/pirate/robot.py", "priorlib/envs/pirate/world.py"),
                  "fig7.9b": ("priorlib/envs/pirate/pipes.py",), "fig7.8": ("fig7.8",), "fig7.9": ("fig7.9",),
                  "fig7.4": ("fig7.9",),
                  "table7.4": ("fig7.9", "expert", "baselines")}



def control_modes_text() -> str:
    """Tables 7.1 and 7.2 as our env implements them: control mode of each actuator per policy."""
    from priorlib.envs.pirate.env import CONTROL_MODES
    from priorlib.envs.pirate.robot import ACTUATORS
    short = {"velocity": "vel", "position": "pos", "off": "-"}
    rows = [(skill, *(short[CONTROL_MODES[skill][a]] for a in ACTUATORS))
            for skill in ("full", "clamp_drive", "enter_turn", "exit_turn")]
    return text_table(("policy", *ACTUATORS), rows)


def table_7_4_text(fig79: ExperimentRecord, expert: ExperimentRecord) -> str:
    """Table 7.4: the thesis's distances beside ours per seed (* = completed the network)."""
    names = {"srl_visual": "SRL VISUAL (single PPO)", "hrl_simul": "HRL SIMUL", "hrl_visual": "HRL VISUAL"}
    run = fig79.parameters["agents"]
    rows = [(names[a], TABLE_7_4_THESIS[a], ", ".join(f"{x:.2f}" + ("*" if c else "") for x, c in
                                                      zip(fig79.per_seed(a, "eval_distance"),
                                                          fig79.per_seed(a, "eval_completed")))
             if a in run else "not run at this profile")
            for a in AGENTS]
    ex = expert.metrics("eval5")
    rows.append(("HUMAN (thesis) / scripted", TABLE_7_4_THESIS["human"],
                 f"{ex['distance']:.2f}" + ("*" if ex["completed"] else "")))
    return text_table(("method", "thesis (m)", "ours (m), per seed"), rows, ("", ".2f", "")) + \
        "\n* completed the network"


def fig78_text(rec: ExperimentRecord) -> str:
    """Per observation set and network: final training and evaluation distance (IQM [95 % CI]) and completions."""
    rows = []
    for o, n in rec.parameters["runs"]:
        c = condition(o, n)
        rows.append((o, n, str(_iqm(rec, c, "final_mean_distance")), str(_iqm(rec, c, "eval_distance")),
                     f"{sum(rec.per_seed(c, 'eval_completed'))}/{sum(rec.per_seed(c, 'eval_runs'))}"))
    return text_table(("observations", "network", "final train distance (m), IQM [95% CI]",
                       "eval distance (m), IQM [95% CI]", "completed"), rows, align="<<>>>")


def training_episodes(rec: ExperimentRecord, conds: list[str]) -> dict[str, dict[str, Any]]:
    """Per training log, over all seeds: how its episodes ended (counts per outcome) and the fastest episode's
    progress per control step (m), the check that no episode beat the actuators' bound. The logs are each
    condition's (keyed by the condition) and, for HRL VISUAL, each skill's in its own env ("hrl_visual: clamp_drive")."""
    from priorlib.agents.outcomes import OUTCOME_CODES
    names = {v: k for k, v in OUTCOME_CODES.items()}
    out = {}
    for c in conds:
        for prefix in ("",) + tuple(f"{sk}_" for sk in SKILLS):
            counts: dict[str, int] = {}
            fastest, found = 0.0, False
            for s in rec.seeds:
                try:
                    codes = rec.curve(UnitKey(c, s), f"{prefix}episode_outcome")
                except KeyError:
                    continue
                found = True
                for code in codes:
                    counts[names[int(code)]] = counts.get(names[int(code)], 0) + 1
                end = rec.curve(UnitKey(c, s), f"{prefix}episode_end_step")
                dist = rec.curve(UnitKey(c, s), f"{prefix}episode_distance")
                if len(end):
                    lengths = np.diff(np.concatenate([[0.0], end]))
                    fastest = max(fastest, float(np.max(np.abs(dist) / lengths)))
            if found:
                out[f"{c}: {prefix[:-1]}" if prefix else c] = {"episodes": sum(counts.values()), "outcomes": counts,
                                                               "fastest_m_per_step": fastest}
    return out


def simulated_steps_text(rec: ExperimentRecord) -> str:
    """Per Fig. 7.9 agent and seed, the control steps it simulated in all (its budget, the skills' unseen steps
    included), beside the profile's 3 × skill steps + master steps."""
    target = 3 * rec.parameters["skill_steps"] + rec.parameters["master_steps"]
    rows = [(a, ", ".join(f"{int(x):,}" for x in rec.per_seed(a, "simulated_steps")), f"{target:,}")
            for a in rec.parameters["agents"]]
    return text_table(("agent", "simulated control steps, per seed", "budget"), rows)


def check_step_bound(recs: dict[str, tuple[ExperimentRecord, list[str]]]) -> float:
    """The fastest training episode's progress per control step (m) over the experiments; RuntimeError naming the
    condition when one beats the actuators' step bound (the task rules let no step earn more)."""
    from priorlib.envs.pirate.env import CONTROL_DT
    from priorlib.envs.pirate.robot import PirateGeometry
    from priorlib.envs.pirate.task import step_bound
    bound = step_bound(PirateGeometry(), CONTROL_DT)
    worst = 0.0
    for name, (rec, conds) in recs.items():
        for c, t in training_episodes(rec, conds).items():
            if t["fastest_m_per_step"] > bound + 1e-12:
                raise RuntimeError(f"{name} {c}: a training episode made {1000 * t['fastest_m_per_step']:.1f} mm per "
                                   f"step, above the actuators' {1000 * bound:.1f} mm")
            worst = max(worst, t["fastest_m_per_step"])
    return worst


def training_episodes_text(recs: dict[str, tuple[ExperimentRecord, list[str]]]) -> str:
    """:func:`training_episodes` of several experiments as one table, with the step bound."""
    from priorlib.envs.pirate.env import CONTROL_DT
    from priorlib.envs.pirate.robot import PirateGeometry
    from priorlib.envs.pirate.task import OUTCOMES, step_bound
    cols = OUTCOMES + ("interrupted",)
    rows = []
    for name, (rec, conds) in recs.items():
        for c, t in training_episodes(rec, conds).items():
            rows.append((name, c, t["episodes"], *(t["outcomes"].get(o, 0) for o in cols),
                         1000 * t["fastest_m_per_step"]))
    bound = 1000 * step_bound(PirateGeometry(), CONTROL_DT)
    return text_table(("experiment", "condition", "episodes", *cols, "fastest (mm/step)"), rows,
                      ("", "", "d", *("d" for _ in cols), ".1f"), "<<" + ">" * (len(cols) + 2)) + \
        f"\nstep bound (the actuators' most per control step): {bound:.1f} mm"


def baselines_text(baselines: ExperimentRecord) -> str:
    """Distance per episode of the no-op and the random policy in each network (mean over its episodes)."""
    rows = [(n, *(baselines.metrics(UnitKey(condition(p, n)))["mean_distance"] for p in BASELINE_POLICIES),
             len(baselines.curve(UnitKey(condition("noop", n)), "distance"))) for n in BASELINE_NETWORKS]
    return text_table(("network", "no-op (m)", "random (m)", "episodes"), rows, ("", ".3f", ".3f", "d"))
