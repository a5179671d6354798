"""Chapter 7's claim rules (priorlib.experiments.ch07_claims) on small stand-in records: each rule gives the verdict
its text promises, a learner that did not learn gives inconclusive, a condition not run gives not_run / untested."""

import dataclasses
import json

import numpy as np
import pytest

from priorlib.agents.outcomes import OUTCOME_CODES
from priorlib.experiments import ch07, ch07_claims
from priorlib.experiments.contract import ClaimInputs

TIMEOUT, COMPLETED = OUTCOME_CODES["timeout"], OUTCOME_CODES["completed"]


class Record:
    """What the judges read from an ExperimentRecord: per-seed metrics and per-seed training curves. ``metrics``:
    condition -> metric -> one value per seed (or one value for every seed); ``curves``: condition -> distance curve
    (every seed), its outcomes timeouts unless ``completed`` names the condition."""

    def __init__(self, metrics, curves, seeds, completed=()):
        self._m, self._c, self.seeds, self._done = metrics, curves, list(seeds), set(completed)

    def per_seed(self, cond, metric, seeds=None):
        v = self._m[cond][metric]
        return [v[self.seeds.index(s)] if isinstance(v, (list, tuple)) else v for s in self.seeds]

    def curve(self, key, name):
        c = np.asarray(self._c[key.condition], dtype=float)
        if name.endswith("episode_end_step"):
            return 100.0 * np.arange(1, len(c) + 1)
        if name.endswith("episode_outcome"):
            out = np.full(len(c), TIMEOUT)
            if key.condition in self._done:
                out[-1] = COMPLETED
            return out
        return c


class Baselines:
    """The no-op and random policies: about 0 m in every network."""

    def curve(self, key, name):
        return np.array([0.0, 0.01, -0.01, 0.0])


class Expert:
    def __init__(self, completed=True):
        self.completed = completed

    def metrics(self, key):
        return {"distance": 6.06, "completed": self.completed}


SEEDS = (0, 1, 2, 3)         # 4 of 4 completing is the least count whose Wilson interval lies above one half


@pytest.fixture(autouse=True)
def fewer_bootstrap_reps(monkeypatch):
    """The stand-in records' intervals separate by far: 200 bootstrap reps decide them as 2000 do, in a tenth of the
    time."""
    import functools

    from priorlib.report import checks as graded

    monkeypatch.setattr(graded, "difference_interval", functools.partial(graded.difference_interval, reps=200))
    monkeypatch.setattr(ch07, "aggregate", functools.partial(ch07.aggregate, reps=200))
RISING = np.r_[np.zeros(20), np.full(20, 3.0)]
FLAT = np.linspace(0.0, 0.01, 40)


def spread(x, n=len(SEEDS)):
    """``n`` per-seed values around ``x`` (a small spread, so that intervals separate)."""
    return [x + 0.01 * i for i in range(n)]


def profile(name="smoke", seeds=SEEDS, **kw):
    return dataclasses.replace(ch07.PROFILES[name], seeds=tuple(seeds), **kw)


def inputs(prof, fig78=None, fig79=None, expert=True):
    return ClaimInputs(prof, {"fig78": fig78, "fig79": fig79, "expert": Expert(expert), "baselines": Baselines()},
                       {"fig7.8": "fig78.png", "fig7.9": "fig79.png", "table7.4": "fig7.9.json"})


def fig78_record(seeds=SEEDS, visual=3.0, kinematic=0.1, lstm=3.0, visual_done=True, curve=RISING):
    n = len(seeds)
    m, c = {}, {}
    for o in ch07.OBS_SETS:
        for net in ch07.FIG78_NETWORKS:
            final = {"visual": visual, "kinematic": kinematic, "visual_lstm": lstm}[o] if net == "static3" else 0.5
            done = int(visual_done and o == "visual" and net == "static3")
            m[f"{o}/{net}"] = {"final_mean_distance": spread(final, n), "eval_completed": done,
                               "eval_runs": 1 if net == "static3" else 3}
            c[f"{o}/{net}"] = curve if o != "kinematic" else FLAT
    return Record(m, c, seeds, completed=("visual/static3",) if visual_done else ())


def fig79_record(seeds=SEEDS, final=None, dist=None, visual_done=True, curve=RISING, curves=None):
    n = len(seeds)
    final = final or {"srl_visual": 1.0, "hrl_simul": 2.0, "hrl_visual": 3.0}
    dist = dist or {"srl_visual": 2.0, "hrl_simul": 4.8, "hrl_visual": 6.6}
    m = {a: {"final_mean_distance": spread(final[a], n), "eval_distance": spread(dist[a], n),
             "eval_completed": bool(visual_done and a == "hrl_visual")} for a in ch07.AGENTS}
    return Record(m, curves or {a: curve for a in ch07.AGENTS}, seeds,
                  completed=("hrl_visual",) if visual_done else ())


def checks(claim, role="check"):
    return {c["key"]: c["outcome"] for c in claim.checks if c["role"] == role}


def test_the_claims_module_keeps_the_contract_and_the_chapter_module_no_claims():
    assert set(ch07_claims.CLAIM_RULES) == set(ch07_claims.JUDGES) and ch07_claims.RULES_VERSION == 2
    assert not hasattr(ch07, "CLAIM_RULES") and not hasattr(ch07, "evaluate_claims")
    for rule in ch07_claims.CLAIM_RULES.values():
        assert rule.thesis_lines and "thesis l. " in rule.rule, rule.id


def test_setup_compares_the_configuration_and_lists_the_profiles_deviations():
    full = ch07_claims.claim_setup(inputs(ch07.PROFILES["full"]))
    assert full.verdict == "reproduced" and full.kind == "setup"
    default = ch07_claims.claim_setup(inputs(ch07.PROFILES["default"]))
    assert default.verdict == "partial" and checks(default)["setup.ppo.lr_batch"] == "fails"
    assert all(c["method"].startswith("point: a constant") for c in default.checks)
    listed = default.ours["deviations from the thesis at this profile"]
    assert list(ch07.deviations(ch07.PROFILES["default"])) == listed
    assert "PPO learning rate 0.001 (thesis 1e-05)" in listed and "Fig. 7.9 agents left out: hrl_simul" in listed


def test_fig78_thesis_like_is_reproduced_and_its_negatives_need_the_positive_control():
    prof = profile()
    ok = ch07_claims.claim_fig78(inputs(prof, fig78=fig78_record()))
    assert ok.verdict == "reproduced", ok.reason
    assert checks(ok) == {"order.visual_gt_kinematic": "holds", "solves.visual_static3": "holds"}
    assert set(checks(ok, "negative")) == {"not_solved.kinematic_static3", "not_solved.kinematic/random3",
                                           "not_solved.visual/random3", "not_solved.visual_lstm/random3",
                                           "lstm.no_gain.static3", "lstm.no_gain.random3"}
    # VISUAL learns but never completes: the completion parts are untested at this budget, the negatives dropped
    no_done = ch07_claims.claim_fig78(inputs(prof, fig78=fig78_record(visual_done=False)))
    assert no_done.verdict == "partial" and "no Fig. 7.8 learner completed" in no_done.reason
    assert "budget estimates" in no_done.reason and "no positive control" in no_done.reason
    # an LSTM clearly above VISUAL is a gain: the no-gain check fails
    gain = ch07_claims.claim_fig78(inputs(prof, fig78=fig78_record(lstm=9.0)))
    assert gain.verdict == "partial" and checks(gain, "negative")["lstm.no_gain.static3"] == "fails"
    # KINEMATIC above VISUAL: the ordering fails
    wrong = ch07_claims.claim_fig78(inputs(prof, fig78=fig78_record(visual=1.0, kinematic=3.0)))
    assert checks(wrong)["order.visual_gt_kinematic"] == "fails"


def test_fig78_without_learning_is_inconclusive_and_without_its_visual_run_not_run():
    prof = profile()
    flat = ch07_claims.claim_fig78(inputs(prof, fig78=fig78_record(visual=0.01, curve=FLAT)))
    assert flat.verdict == "inconclusive" and "precondition not established: learned.visual/static3" in flat.reason
    # two seeds that disagree: the precondition is undetermined, and the reason says how many seeds would decide it
    two = ch07_claims.claim_fig78(inputs(profile(seeds=(0, 1)), fig78=Record(
        {c: {"final_mean_distance": [1.07, -0.16], "eval_completed": 0, "eval_runs": 1}
         for c in ("kinematic/static3", "visual/static3", "kinematic/random3", "visual/random3", "visual_lstm/static3",
                   "visual_lstm/random3")}, {c: RISING for c in ch07.fig78_conditions(ch07.PROFILES["smoke"])}, (0, 1))))
    assert two.verdict == "inconclusive" and "undetermined" in two.reason and "seeds per condition" in two.reason
    kin_only = profile(fig78_runs=(("kinematic", "static3"),))
    c = ch07_claims.claim_fig78(inputs(kin_only, fig78=fig78_record()))
    assert c.verdict == "not_run" and "VISUAL" in c.reason


def test_fig79_orders_learners_and_tests_completion_only_when_something_completed():
    prof = profile()
    ok = ch07_claims.claim_fig79(inputs(prof, fig79=fig79_record()))
    assert ok.verdict == "reproduced", ok.reason
    assert checks(ok) == {"order.hrl_visual_gt_srl": "holds", "order.hrl_simul_gt_srl": "holds",
                          "order.hrl_visual_gt_hrl_simul": "holds", "solves.hrl_visual": "holds"}
    wrong = ch07_claims.claim_fig79(inputs(prof, fig79=fig79_record(
        final={"srl_visual": 3.0, "hrl_simul": 2.0, "hrl_visual": 1.0}, visual_done=False)))
    assert wrong.verdict == "not_reproduced" and "failed: order.hrl_visual_gt_srl" in wrong.reason
    assert "no Fig. 7.9 agent completed" in wrong.reason
    # an agent that did not learn: each compared learner must beat the baselines
    lazy = ch07_claims.claim_fig79(inputs(prof, fig79=fig79_record(
        final={"srl_visual": 0.0, "hrl_simul": 2.0, "hrl_visual": 3.0})))
    assert lazy.verdict == "inconclusive" and "learned.srl_visual" in lazy.reason
    # default leaves HRL SIMUL out: its orderings are untested, the verdict at best partial
    default = profile("default")
    c = ch07_claims.claim_fig79(inputs(default, fig79=fig79_record()))
    assert c.verdict == "partial" and "HRL SIMUL not run" in c.reason
    assert set(checks(c)) == {"order.hrl_visual_gt_srl", "solves.hrl_visual"}


def test_table74_needs_the_expert_and_learning_in_training():
    prof = profile()
    ok = ch07_claims.claim_table74(inputs(prof, fig79=fig79_record()))
    assert ok.verdict == "reproduced", ok.reason
    assert set(checks(ok)) == {"order.eval.hrl_simul_gt_srl_visual", "order.eval.hrl_visual_gt_hrl_simul",
                               "completes.hrl_visual"}
    blocked = ch07_claims.claim_table74(inputs(prof, fig79=fig79_record(), expert=False))
    assert blocked.verdict == "inconclusive" and "expert.completes" in blocked.reason
    # one lucky evaluation without learning in training: inconclusive
    lucky = ch07_claims.claim_table74(inputs(prof, fig79=fig79_record(
        final={a: 0.0 for a in ch07.AGENTS}, curve=FLAT)))
    assert lucky.verdict == "inconclusive" and "learned." in lucky.reason
    default = ch07_claims.claim_table74(inputs(profile("default"), fig79=fig79_record()))
    assert default.verdict == "partial" and set(checks(default)) == {"order.eval.hrl_visual_gt_srl_visual",
                                                                     "completes.hrl_visual"}


def test_the_budget_estimate_extrapolates_the_measured_curve():
    steps = np.arange(1, 11) * 1000.0
    rising = 0.01 + 0.0001 * steps                        # 0.1 m per 1000 steps
    assert ch07_claims.steps_to_learn(steps, rising, 2.0) == pytest.approx(19_900)
    assert ch07_claims.steps_to_learn(steps, np.full(10, 0.5), 2.0) is None           # no upward trend
    assert ch07_claims.steps_to_learn(steps, np.full(10, 2.5), 2.0) == 10_000        # already there
    assert ch07_claims.steps_to_learn(steps[:4], rising[:4], 2.0) is None           # too few episodes
    rose_and_fell = np.r_[np.linspace(0, 3, 8), 0.2, 0.1]                     # the line passes 1 m inside the run
    assert ch07_claims.steps_to_learn(steps, rose_and_fell, 1.0) is None
    est = ch07_claims.budget_estimates(Record({}, {"a": FLAT, "b": RISING}, (0, 1)), ["a", "b"],
                                       {"a": 0.4, "b": 0.4}, "learn")
    assert [type(v) for v in est.values()] == [float, float]              # both curves rise (FLAT barely)
    assert list(est.values())[0] > 1e5 and list(est.values())[1] == 4000.0
    assert ch07_claims.completion_distance("eval5") == pytest.approx(6.606 - 0.25, abs=0.01)


def test_the_published_claims_are_graded_and_the_notebook_quotes_only_their_numbers():
    from priorlib.paths import REPO_ROOT
    from priorlib.report.reading import reading_cells, unmatched_numbers

    doc = json.loads((REPO_ROOT / "data" / "results" / "ch07" / "default" / "claims.json").read_text())
    rows = {c["id"]: c for c in doc["claims"]}
    assert set(rows) == set(ch07_claims.CLAIM_RULES)
    for c in doc["claims"]:
        assert c["rules_version"] == ch07_claims.RULES_VERSION, c["id"]
        for k in c["checks"]:
            assert "ungraded" not in k["method"], (c["id"], k["key"])
            if c["kind"] == "result" and k["method"].startswith("point"):
                assert k["key"] == "expert.completes", (c["id"], k["key"])
        if c["verdict"] == "reproduced":
            assert all(k["outcome"] == "holds" for k in c["checks"]), c["id"]
    cells = reading_cells(REPO_ROOT / "notebooks" / "ch07_pirate_hrl.ipynb")
    assert cells and unmatched_numbers("\n".join(cells), doc) == []
