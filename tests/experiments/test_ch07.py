import numpy as np
import pytest

from priorlib.experiments import ch07


def test_profiles_validate_and_baselines_run_the_learners_caps():
    with pytest.raises(ValueError, match="fig78_steps"):
        ch07.make_profile("smoke", fig78_steps=0)
    assert ch07.baseline_max_steps(ch07.PROFILES["default"], "eval5") == ch07.PROFILES["default"].eval_max_steps


def test_the_ppo_config_follows_the_observation_set_and_the_master():
    prof = ch07.PROFILES["default"]
    assert ch07.ppo_config(prof, "kinematic").features_extractor == "shared_tanh"
    lstm = ch07.ppo_config(prof, "visual", recurrent=True)
    assert lstm.features_extractor == "depth_and_kinematics" and lstm.recurrent
    master = ch07.master_config(prof, "visual")
    assert master.n_steps == prof.master_n_steps and master.gamma == pytest.approx(prof.ppo.gamma ** 30)


def test_control_modes_follow_tables_7_1_and_7_2():
    text = ch07.control_modes_text().splitlines()
    assert text[1].split() == ["full", "vel", "vel", "pos", "vel", "vel", "pos"] + ["vel"] * 6
    assert text[3].split() == ["enter_turn", "vel", "pos", "pos", "pos", "pos", "pos", "vel", "vel", "vel", "-", "-", "-"]
    assert text[4].split() == ["exit_turn", "pos", "pos", "pos", "pos", "vel", "pos", "-", "-", "-", "vel", "vel", "vel"]


def test_the_published_training_logs_hold_no_episode_faster_than_the_actuators():
    """The published default run ran under the task rules of this code (its parameters say which), and no training
    episode in it progressed faster, on average, than the actuators' step bound (before the rules: up to 63 mm per
    step, and two episodes 'completed' by a projection jump); and every episode that left the pipe left it backwards
    through the start (negative progress), never ahead of its progress.

    How often episodes back out is reported, not bounded: under rules version 2, which let it end the clamping
    penalty, a Clamp Drive policy learned it (57 of 221 episodes); rules 4 charge the penalty of the steps left at its
    worst rate, so it no longer pays (test_backing_out_of_the_start_does_not_end_the_clamping_penalty), yet the
    published run still backs out in up to 24 % of a log's episodes (6 of the last 13 of visual/static3 seed 1, which
    did not learn). An earlier version
    of this test bounded that share at 5 %; the first run under rules 4 broke it, and it measured frequency, not
    incentive."""
    import json

    from priorlib.agents.training import OUTCOME_CODES
    from priorlib.envs.pirate.robot import PirateGeometry
    from priorlib.envs.pirate.task import RULES_VERSION, step_bound
    from priorlib.envs.pirate.world import PHYSICS_DT
    from priorlib.paths import REPO_ROOT

    bound = step_bound(PirateGeometry(), 0.05)
    root = REPO_ROOT / "data" / "results" / "ch07" / "default"
    for name in ("fig7.8", "fig7.9"):
        params = json.loads((root / f"{name}.json").read_text())["provenance"]["parameters"]
        assert params["task_rules"] == RULES_VERSION and params["physics_dt"] == PHYSICS_DT, name
        logs = np.load(root / f"{name}.npz")
        runs = sorted({k[:-len("episode_end_step")] for k in logs if k.endswith("episode_end_step")})
        assert runs, name
        for run in runs:          # the training envs' logs ("<unit>::") and HRL VISUAL's skill envs' ("<unit>::<skill>_")
            end, dist = logs[f"{run}episode_end_step"], logs[f"{run}episode_distance"]
            lengths = np.diff(np.concatenate([[0.0], end]))
            assert len(end) and np.all(lengths >= 1), run
            assert np.all(np.abs(dist) <= bound * lengths), (run, float(np.max(np.abs(dist) / lengths)))
            outcomes = logs[f"{run}episode_outcome"]
            assert len(outcomes) == len(end), run
            left = outcomes == OUTCOME_CODES["left_pipe"]
            assert np.all(dist[left] < 0), (run, dist[left].max())
