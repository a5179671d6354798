"""Target-sequence runner (Fig. 8.8): move_base and a policy chain targets; records, smoothness, bad targets."""

import json

import gymnasium as gym
import numpy as np
import pytest

import priorlib.envs  # noqa: F401
from priorlib.envs.robots import CONTROL_DT
from priorlib.planning.sequence import (LEG_OUTCOMES, LegRecord, SequenceRecord, check_sequence, path_length,
                                        run_dwa_sequence, run_policy_sequence, smoothness)

START = (0.5, 0.5, 0.0)
TARGETS = [(2.0, 1.0), (3.3, 3.0), (1.0, 3.3), (0.8, 1.5)]
# the E8.3 proposal of the ch 8 spec (ch8_env1, Env-1)
ENV1_START = (0.4, 0.4, 0.0)
ENV1_TARGETS = [(2.0, 1.5), (3.8, 1.0), (3.8, 3.5), (2.0, 2.6), (0.5, 3.5)]
CAP = 150


def nav(map_name="square", **kw):
    return gym.make("priorlib/NavContinuous-v0", map=map_name, robot="husarion", lidar_max_range=3.0,
                    max_steps=kw.pop("max_steps", 600), **kw)


class Steer:
    """Turns towards ``target_rel`` and drives when roughly facing it."""

    def predict(self, obs, deterministic=True):
        x, y = obs["target_rel"]
        ang = float(np.arctan2(y, x))
        return np.array([max(0.0, np.cos(ang)) ** 4, np.clip(ang, -1.0, 1.0)], dtype=np.float32), None


class Const:
    """Always the same command."""

    def __init__(self, v, w):
        self.action = np.array([v, w], dtype=np.float32)

    def predict(self, obs, deterministic=True):
        return self.action.copy(), None


def straight_sums(rec):
    ends = rec.trajectory[[0] + [leg.end_index for leg in rec.legs], :2]
    pts = np.vstack([rec.start[:2], [leg.target for leg in rec.legs]])
    return (float(np.hypot(*np.diff(ends, axis=0).T).sum()), float(np.hypot(*np.diff(pts, axis=0).T).sum()))


def check_consistent(rec, n_targets):
    assert isinstance(rec, SequenceRecord) and len(rec.legs) == n_targets
    assert rec.trajectory.shape == (1 + sum(leg.steps for leg in rec.legs), 3)
    np.testing.assert_allclose(rec.trajectory[0], rec.start)
    assert rec.total_length == pytest.approx(sum(leg.length for leg in rec.legs))
    assert rec.total_length == pytest.approx(path_length(rec.trajectory))
    assert [leg.end_index for leg in rec.legs] == list(np.cumsum([leg.steps for leg in rec.legs]))
    for leg in rec.legs:
        assert leg.outcome in LEG_OUTCOMES and leg.reached == (leg.outcome == "reached")


def test_dwa_reaches_every_target_in_order():
    env = nav()
    rec = run_dwa_sequence(env, START, TARGETS, max_leg_steps=CAP)
    check_consistent(rec, len(TARGETS))
    assert rec.planner == "move_base_dwa" and rec.all_reached and rec.n_reached == len(TARGETS)
    d_min = env.unwrapped.cfg.d_min
    for leg, target in zip(rec.legs, TARGETS):
        assert leg.outcome == "reached" and 0 < leg.steps < CAP
        assert leg.final_distance <= d_min
        np.testing.assert_allclose(rec.trajectory[leg.end_index, :2], target, atol=d_min + 1e-9)
    by_ends, by_targets = straight_sums(rec)
    assert rec.total_length >= by_ends - 1e-9
    # each leg ends within d_min of its target, so the length is at least the target chain less 2 d_min a leg
    assert rec.total_length >= by_targets - 2 * d_min * len(TARGETS)
    assert rec.total_length <= 1.6 * by_targets       # and no detours in an empty room
    assert rec.mean_abs_dw >= 0 and rec.total_turn > 0


def test_dwa_leg_ends_at_the_envs_d_min():
    # the arrival tolerance of both planners is the env's d_min (not DWA's stock 0.1 m)
    env = nav(d_min=0.5)
    rec = run_dwa_sequence(env, START, [(2.5, 0.5)], max_leg_steps=CAP)
    assert rec.legs[0].reached and 0.4 < rec.legs[0].final_distance <= 0.5
    assert rec.total_length == pytest.approx(1.5, abs=0.12)


def test_steering_policy_follows_the_changing_target():
    env = nav()
    rec = run_policy_sequence(env, Steer(), START, TARGETS, max_leg_steps=CAP)
    check_consistent(rec, len(TARGETS))
    assert rec.planner == "learned" and rec.all_reached
    by_ends, _ = straight_sums(rec)
    assert by_ends - 1e-9 <= rec.total_length <= 1.3 * by_ends


def test_stopped_policy_times_out_every_leg():
    env = nav()
    rec = run_policy_sequence(env, Const(0.0, 0.0), START, TARGETS[:3], max_leg_steps=12)
    check_consistent(rec, 3)
    assert [leg.outcome for leg in rec.legs] == ["timeout"] * 3 and rec.n_reached == 0 and not rec.all_reached
    assert [leg.steps for leg in rec.legs] == [12] * 3 and rec.total_steps == 36
    np.testing.assert_allclose(rec.trajectory, np.tile(START, (37, 1)))
    assert rec.total_length == 0 and rec.mean_abs_dw == 0 and rec.total_turn == 0
    for leg, target in zip(rec.legs, TARGETS):
        assert leg.final_distance == pytest.approx(np.hypot(target[0] - START[0], target[1] - START[1]))


def test_envs_step_limit_times_a_leg_out():
    rec = run_policy_sequence(nav(max_steps=5), Const(0.0, 0.0), START, TARGETS[:2], max_leg_steps=CAP)
    assert [(leg.outcome, leg.steps) for leg in rec.legs] == [("timeout", 5), ("timeout", 5)]


def test_crash_ends_the_run_and_skips_the_rest():
    rec = run_policy_sequence(nav(), Const(1.0, 0.0), (0.5, 2.0, np.pi), TARGETS[:3], max_leg_steps=CAP)
    check_consistent(rec, 3)
    assert [leg.outcome for leg in rec.legs] == ["crashed", "skipped", "skipped"]
    assert rec.legs[0].steps < 5 and rec.legs[1].steps == rec.legs[2].steps == 0


def test_target_already_reached_costs_no_step():
    rec = run_policy_sequence(nav(), Const(0.0, 0.0), START, [(0.6, 0.6), (0.5, 0.55)], max_leg_steps=CAP)
    assert [(leg.outcome, leg.steps) for leg in rec.legs] == [("reached", 0), ("reached", 0)]


@pytest.mark.parametrize("map_name, targets, bad", [
    ("square", [(2.0, 1.0), (2.0, 4.5)], 1),           # off the floor
    ("square", [(0.02, 2.0), (2.0, 1.0)], 0),          # in the west wall
    ("ch8_env1", ENV1_TARGETS[:2] + [(2.0, 2.0)], 2),  # on Env-1's internal wall
    ("square", [(2.0, 1.0), (np.nan, 1.0)], 1),
])
def test_bad_targets_raise_naming_the_target(map_name, targets, bad):
    env = nav(map_name)
    for run in (lambda: run_dwa_sequence(env, START, targets), lambda: run_policy_sequence(env, Steer(), START, targets)):
        with pytest.raises(ValueError, match=f"sequence target {bad}"):
            run()


def test_bad_start_empty_sequence_and_discrete_env_raise():
    env = nav()
    with pytest.raises(ValueError, match="sequence start"):
        run_dwa_sequence(env, (0.05, 2.0, 0.0), TARGETS)
    with pytest.raises(ValueError, match="at least one target"):
        run_policy_sequence(env, Steer(), START, [])
    with pytest.raises(ValueError, match="max_leg_steps"):
        run_policy_sequence(env, Steer(), START, TARGETS, max_leg_steps=0)
    with pytest.raises(ValueError, match="continuous"):
        run_dwa_sequence(gym.make("priorlib/NavDiscrete-v0", robot="husarion"), START, TARGETS)


def test_spec_sequence_for_env1_is_valid():
    p0, targets = check_sequence(nav("ch8_env1"), ENV1_START, ENV1_TARGETS)
    np.testing.assert_allclose(p0, ENV1_START)
    assert targets.shape == (5, 2)


def test_dwa_reaches_the_spec_sequence_in_env1():
    rec = run_dwa_sequence(nav("ch8_env1", max_steps=500), ENV1_START, ENV1_TARGETS, max_leg_steps=300)
    check_consistent(rec, 5)
    assert rec.all_reached
    assert rec.total_length >= straight_sums(rec)[0]


def test_smoothness_of_known_motions():
    n = 20
    line = np.column_stack([np.linspace(0, 2, n), np.zeros(n), np.zeros(n)])
    assert smoothness(line) == (0.0, 0.0) and path_length(line) == pytest.approx(2.0)
    w = 1.5                                           # constant turn: no Δω, heading change w·t (across ±π)
    th = np.arange(n) * w * CONTROL_DT + 2.0
    arc = np.column_stack([np.zeros(n), np.zeros(n), (th + np.pi) % (2 * np.pi) - np.pi])
    dw, turn = smoothness(arc)
    assert dw == pytest.approx(0.0, abs=1e-9) and turn == pytest.approx(w * CONTROL_DT * (n - 1))
    zig = np.zeros((5, 3))
    zig[:, 2] = [0.0, 0.1, 0.0, 0.1, 0.0]             # ω = +1, −1, +1, −1 rad/s: |Δω| = 2 each
    assert smoothness(zig) == (pytest.approx(2.0), pytest.approx(0.4))


def test_records_are_json_ready_with_the_trajectory_as_an_array():
    rec = run_policy_sequence(nav(), Steer(), START, TARGETS[:2], max_leg_steps=CAP)
    d = rec.as_dict()
    traj = d.pop("trajectory")
    assert isinstance(traj, np.ndarray) and traj.dtype == float and traj.shape == (rec.total_steps + 1, 3)
    assert json.loads(json.dumps(d)) == d
    assert set(d) == {"planner", "start", "targets", "legs", "n_targets", "n_reached", "all_reached", "total_steps",
                      "total_length", "mean_abs_dw", "total_turn"}
    assert d["targets"] == [list(t) for t in TARGETS[:2]] and d["n_targets"] == 2
    for name, kind in (("n_reached", int), ("total_steps", int), ("all_reached", bool), ("total_length", float),
                       ("mean_abs_dw", float), ("total_turn", float), ("planner", str)):
        assert type(d[name]) is kind, name
    leg = d["legs"][0]
    assert set(leg) == {f.name for f in LegRecord.__dataclass_fields__.values()}
    for name, kind in (("reached", bool), ("outcome", str), ("steps", int), ("length", float),
                       ("final_distance", float), ("end_index", int)):
        assert type(leg[name]) is kind, name
