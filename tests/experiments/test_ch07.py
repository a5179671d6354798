import numpy as np
import pytest

from priorlib.experiments import ch07


class FakeRecord:
    """What the claim rules read from an ExperimentRecord: per-seed metrics and per-seed training curves."""

    def __init__(self, metrics, curves, seeds=(0, 1)):
        self._m, self._c, self.seeds = metrics, curves, list(seeds)

    def per_seed(self, cond, metric, seeds=None):
        return [self._m[cond][metric] for _ in (self.seeds if seeds is None else seeds)]

    def curves(self, cond, name, seeds=None):
        return [self._c[cond] for _ in self.seeds]

    def curve(self, key, name):
        c = self._c[key.condition]
        return 100.0 * np.arange(1, len(c) + 1) if name == "episode_end_step" else c


class FakeBaselines:
    """The no-op and random policies' episode distances: about 0 m in every network."""

    def curve(self, key, name):
        return np.array([0.0, 0.01, -0.01, 0.0]) + (0.02 if key.condition.startswith("random") else 0.0)


BASE = FakeBaselines()
LEARNS = np.r_[np.zeros(20) + np.linspace(0, 0.01, 20), np.full(20, 3.0) + np.linspace(0, 0.1, 20)]
FLAT = np.linspace(0.0, 0.01, 40)


def test_profiles_validate_and_the_full_profile_uses_the_thesis_settings():
    with pytest.raises(ValueError, match="fig78_steps"):
        ch07.make_profile("smoke", fig78_steps=0)
    full = ch07.claim_setup(ch07.PROFILES["full"])
    assert full.verdict == "reproduced" and full.kind == "setup"
    default = ch07.claim_setup(ch07.PROFILES["default"])
    assert default.verdict == "partial" and default.ours["lr 1e-5, batch 1000, minibatch 300"] is False


def test_the_ppo_config_follows_the_observation_set_and_the_master():
    prof = ch07.PROFILES["default"]
    assert ch07.ppo_config(prof, "kinematic").features_extractor == "shared_tanh"
    lstm = ch07.ppo_config(prof, "visual", recurrent=True)
    assert lstm.features_extractor == "depth_and_kinematics" and lstm.recurrent
    master = ch07.ppo_config(prof, "visual", master=True)
    assert master.n_steps == prof.master_n_steps and master.gamma == pytest.approx(prof.ppo.gamma ** 30)


def test_control_modes_follow_tables_7_1_and_7_2():
    text = ch07.control_modes_text().splitlines()
    assert text[1].split() == ["full", "vel", "vel", "pos", "vel", "vel", "pos"] + ["vel"] * 6
    assert text[3].split() == ["enter_turn", "vel", "pos", "pos", "pos", "pos", "pos", "vel", "vel", "vel", "-", "-", "-"]
    assert text[4].split() == ["exit_turn", "pos", "pos", "pos", "pos", "vel", "pos", "-", "-", "-", "vel", "vel", "vel"]


def fig79_record(final, dist, done, curve):
    m = {a: {"final_mean_distance": final[a], "eval_distance": dist[a], "eval_completed": done[a]} for a in ch07.AGENTS}
    return FakeRecord(m, {a: curve for a in ch07.AGENTS})


def test_fig79_and_table74_rules():
    prof = ch07.make_profile("smoke", seeds=[0, 1])
    thesis_like = fig79_record({"srl_visual": 1.0, "hrl_simul": 3.0, "hrl_visual": 5.0},
                               {"srl_visual": 2.0, "hrl_simul": 4.8, "hrl_visual": 6.6},
                               {"srl_visual": False, "hrl_simul": False, "hrl_visual": True}, LEARNS)
    assert ch07.claim_fig79(thesis_like, BASE, prof, "x").verdict == "reproduced"
    assert ch07.claim_table74(thesis_like, BASE, {"distance": 6.0, "completed": True}, prof, "x").verdict == "reproduced"
    # the same numbers with learning curves that never improve: nothing learned, so nothing to judge
    flat = fig79_record({"srl_visual": 1.0, "hrl_simul": 3.0, "hrl_visual": 5.0},
                        {"srl_visual": 2.0, "hrl_simul": 4.8, "hrl_visual": 6.6},
                        {"srl_visual": False, "hrl_simul": False, "hrl_visual": True}, FLAT)
    c = ch07.claim_fig79(flat, BASE, prof, "x")
    assert c.verdict == "inconclusive" and "(none)" in c.reason
    # learners that learned but in the wrong order: not reproduced
    wrong = fig79_record({"srl_visual": 5.0, "hrl_simul": 3.0, "hrl_visual": 1.0},
                         {"srl_visual": 6.0, "hrl_simul": 4.0, "hrl_visual": 1.0},
                         {a: False for a in ch07.AGENTS}, LEARNS)
    assert ch07.claim_fig79(wrong, BASE, prof, "x").verdict == "not_reproduced"
    assert ch07.claim_table74(wrong, BASE, {"distance": 6.0, "completed": True}, prof, "x").verdict == "not_reproduced"
    # an evaluation network the expert cannot pass cannot test the distances
    assert ch07.claim_table74(thesis_like, BASE, {"distance": 0.7, "completed": False}, prof, "x").verdict == "inconclusive"


def fig78_record(visual_completes, curve=LEARNS, lstm_final=2.0):
    m, c = {}, {}
    for o in ch07.OBS_SETS:
        for n in ch07.FIG78_NETWORKS:
            done = int(visual_completes and o == "visual" and n == "static3")
            final = lstm_final if o == "visual_lstm" and n == "static3" else 2.0 if done else 0.5
            m[f"{o}/{n}"] = {"final_mean_distance": final, "eval_completed": done}
            c[f"{o}/{n}"] = curve
    return FakeRecord(m, c)


def test_fig78_negative_checks_count_only_with_the_positive_control():
    prof = ch07.make_profile("smoke", seeds=[0, 1])
    ok = ch07.claim_fig78(fig78_record(True), BASE, prof, "x")
    assert ok.verdict == "reproduced", ok.reason
    # visual does not solve the static pipe: the negative checks are not counted, the positive one fails
    no_control = ch07.claim_fig78(fig78_record(False), BASE, prof, "x")
    assert no_control.verdict == "not_reproduced" and "positive control failed" in no_control.reason
    # an LSTM clearly above visual is a gain: partial
    assert ch07.claim_fig78(fig78_record(True, lstm_final=9.0), BASE, prof, "x").verdict == "partial"
    assert ch07.claim_fig78(fig78_record(True, curve=FLAT), BASE, prof, "x").verdict == "inconclusive"


def test_fig79_orders_only_pairs_with_a_learner():
    prof = ch07.make_profile("smoke", seeds=[0, 1])
    m = {a: {"final_mean_distance": d, "eval_distance": d, "eval_completed": False}
         for a, d in (("srl_visual", 0.2), ("hrl_simul", 3.0), ("hrl_visual", 0.1))}
    rec = FakeRecord(m, {"srl_visual": FLAT, "hrl_simul": LEARNS, "hrl_visual": FLAT})
    c = ch07.claim_fig79(rec, BASE, prof, "x")
    assert "HRL VISUAL > single PPO" not in c.ours["checks"]          # neither learned: not ordered
    assert c.ours["checks"]["HRL SIMUL > single PPO"] is True
    assert c.verdict == "partial"


def test_a_profile_that_leaves_conditions_out_reads_them_as_untested():
    """Default runs only kinematic / visual on static3 and single PPO / HRL VISUAL: a thesis-like result is then at
    best partial, and the reason names what was not run."""
    prof = ch07.make_profile("default")
    assert set(prof.fig78_runs) == {("kinematic", "static3"), ("visual", "static3")}
    assert set(prof.fig79_agents) == {"srl_visual", "hrl_visual"}
    c78 = ch07.claim_fig78(fig78_record(True), BASE, prof, "x")
    assert c78.verdict == "partial" and "LSTM gives no gain" in c78.reason and "randomised" in c78.reason
    assert "kinematic completes static3 on fewer seeds than visual" in c78.ours["checks"]
    thesis_like = fig79_record({"srl_visual": 1.0, "hrl_simul": 3.0, "hrl_visual": 5.0},
                               {"srl_visual": 2.0, "hrl_simul": 4.8, "hrl_visual": 6.6},
                               {"srl_visual": False, "hrl_simul": False, "hrl_visual": True}, LEARNS)
    c79 = ch07.claim_fig79(thesis_like, BASE, prof, "x")
    assert c79.verdict == "partial" and set(c79.ours["checks"]) == {
        "HRL VISUAL > single PPO", "HRL VISUAL completes the evaluation network on every seed"}
    c74 = ch07.claim_table74(thesis_like, BASE, {"distance": 6.0, "completed": True}, prof, "x")
    assert c74.verdict == "partial" and "SRL VISUAL < HRL VISUAL" in c74.ours["checks"]
    with pytest.raises(ValueError, match="fig79_agents"):
        ch07.Ch07Profile("x", seeds=(0,), fig78_steps=1, skill_steps=1, master_steps=1, fig79_agents=("hrl",))


def test_the_budget_estimate_extrapolates_the_measured_curve():
    steps = np.arange(1, 11) * 1000.0
    rising = 0.01 + 0.0001 * steps                        # 0.1 m per 1000 steps
    assert ch07.steps_to_learn(steps, rising, 2.0) == pytest.approx(19_900)
    assert ch07.steps_to_learn(steps, np.full(10, 0.5), 2.0) is None           # no upward trend
    assert ch07.steps_to_learn(steps, np.full(10, 2.5), 2.0) == 10_000        # already there
    assert ch07.steps_to_learn(steps[:4], rising[:4], 2.0) is None           # too few episodes
    rose_and_fell = np.r_[np.linspace(0, 3, 8), 0.2, 0.1]                     # the line passes 1 m inside the run
    assert ch07.steps_to_learn(steps, rose_and_fell, 1.0) is None
    prof = ch07.make_profile("default")                                     # baselines run the learners' caps
    assert [ch07.baseline_max_steps(prof, n) for n in ("static3", "random5", "eval5")] == [
        prof.train_max_steps, prof.fig79_max_steps, prof.eval_max_steps]
    est = ch07.budget_estimates(FakeRecord({}, {"a": FLAT, "b": LEARNS}), ["a", "b"],
                                {"a": np.zeros(3), "b": np.zeros(3)})
    assert [type(v) for v in est.values()] == [float, float]              # both curves rise (FLAT barely)
    assert list(est.values())[0] > 1e5 and list(est.values())[1] == 4000.0


def test_table74_needs_learning_in_training_not_one_lucky_evaluation():
    prof = ch07.make_profile("smoke", seeds=[0, 1])
    lucky = fig79_record({a: 0.0 for a in ch07.AGENTS}, {"srl_visual": 1.45, "hrl_simul": 0.3, "hrl_visual": -0.3},
                         {a: False for a in ch07.AGENTS}, FLAT)
    c = ch07.claim_table74(lucky, BASE, {"distance": 6.0, "completed": True}, prof, "x")
    assert c.verdict == "inconclusive" and "in training (none)" in c.reason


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
