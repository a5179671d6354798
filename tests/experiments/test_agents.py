import dataclasses

import numpy as np
import pytest

from priorlib.agents.nav_presets import PRESETS
from priorlib.experiments import agents
from priorlib.report import ResultStore


def test_profiles_validate_their_fields():
    assert agents.make_profile("smoke", seeds=[3], presets=["ch8_env1/td3"]).presets == ("ch8_env1/td3",)
    with pytest.raises(ValueError, match="unknown navigation preset 'ch8_env1/sac'"):
        agents.make_profile("smoke", presets=["ch8_env1/sac"])
    with pytest.raises(ValueError, match="wrong list"):
        agents.make_profile("smoke", presets=["ch8_env1/ddpg-thesis"])
    with pytest.raises(ValueError, match="budget_scale must be > 0"):
        agents.make_profile("smoke", budget_scale=0.0)
    base = agents.PROFILES["smoke"]
    with pytest.raises(ValueError, match="checkpoints must be increasing fractions"):
        dataclasses.replace(base, checkpoints=(0.5, 0.9))
    with pytest.raises(ValueError, match="thesis_seeds"):
        dataclasses.replace(base, thesis_seeds=2)


def test_default_covers_every_chapter_task_with_a_learner_and_the_thesis_settings():
    prof = agents.PROFILES["default"]
    for task in ("ch4_env1", "ch5_env1", "ch8_env1"):
        assert any(PRESETS[n].task == task for n in prof.presets), task
        assert any(PRESETS[n].task == task for n in prof.thesis_presets), task
    units = agents.learn_units(prof)
    assert len(units) == len(prof.presets) * len(prof.seeds) + len(prof.thesis_presets) * prof.thesis_seeds
    for u in units:                    # the learners at their own budget, the thesis's settings at half theirs
        assert u.env_steps % u.preset.n_envs == 0
        assert u.env_steps == (u.preset.env_steps // 2 if u.preset.thesis else u.preset.env_steps), u.key
    assert len({u.key for u in units}) == len(units)


def test_learning_runs_records_curves_and_resumes(tmp_path, monkeypatch):
    prof = dataclasses.replace(agents.PROFILES["smoke"], budget_scale=0.02, thesis_scale=0.002, test_pairs=4)
    store = ResultStore("agents", "smoke", root=tmp_path)
    rec = agents.run_learning(store, prof)
    units = agents.learn_units(prof)
    assert [u.env_steps for u in units] == [400, 280]
    assert agents.scaled(PRESETS["small_room/td3"], 0.0101) == 200   # whole vector steps of its 8 robots
    for u in units:
        m = rec.metrics(u.key)
        assert m["checkpoint_env_steps"][-1] == u.env_steps and len(m["success"]) == len(prof.checkpoints)
        assert all(0 <= v <= 1 for v in m["success"] + m["crashed"] + m["timeout"])
        assert np.all(np.diff(m["checkpoint_grad_steps"]) >= 0)
        assert len(rec.curve(u.key, "episode_outcome")) == m["episodes"]
    assert set(rec.summary) == set(prof.presets + prof.thesis_presets)
    table = agents.learning_table(rec, prof)
    assert "small_room/td3" in table and "ch8_env1/ddpg-thesis" in table
    monkeypatch.setenv("PRIORLIB_FIGURES_ONLY", "1")        # a rerun computes nothing: every unit is stored
    again = agents.run_learning(ResultStore("agents", "smoke", root=tmp_path), prof)
    assert again.units == rec.units
    assert "the thesis's settings" in agents.deviations_text(prof.thesis_presets)
