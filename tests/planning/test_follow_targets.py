"""follow_targets (Fig. 5.7): a policy drives through a target sequence without the robot being reset between
targets, and the run stops at the first target it does not reach."""

import gymnasium as gym
import numpy as np
import pytest

import priorlib.envs  # noqa: F401
from priorlib.planning.sequence import follow_targets


class GoTo:
    """Turn towards the target, then drive: a stand-in for a trained policy that reads pose and target."""

    def predict(self, obs, deterministic=True):
        x, y, th = obs["pose"]                                 # the world's (x, y, θ)
        tx, ty = obs["target"]
        err = (np.arctan2(ty - y, tx - x) - th + np.pi) % (2 * np.pi) - np.pi
        v = 1.0 if abs(err) < 0.3 else 0.0
        return np.array([v, np.clip(2 * err, -1, 1)], np.float32), None


def _env(max_steps=300):
    return gym.make("priorlib/NavContinuous-v0", map="ch4_env1", obs_keys=("pose", "target"), max_steps=max_steps)


def test_a_policy_reaches_every_target_in_turn_from_where_it_stopped():
    env = _env()
    targets = [(3.0, 1.0), (3.0, 3.0), (1.0, 3.0)]
    out = follow_targets(GoTo(), env, (1.0, 1.0, 0.0), targets)
    assert out["completed"] and out["reached"] == 3 and out["outcomes"] == ["reached"] * 3
    path = out["path"]
    assert len(path) == sum(out["steps"]) + 1 and out["reached_at"][-1] == len(path) - 1
    for k, t in zip(out["reached_at"], targets):
        assert np.hypot(*(path[k, :2] - t)) <= 0.3            # within d_min of each target when it was reached
    # no reset teleported the robot: every step moves it by at most v_max · dt
    assert np.hypot(*np.diff(path[:, :2], axis=0).T).max() < 0.03
    env.close()


def test_the_run_stops_at_the_first_target_not_reached():
    env = _env(max_steps=20)                                 # 20 steps cannot cover 2.8 m
    out = follow_targets(GoTo(), env, (1.0, 1.0, 0.0), [(3.0, 3.0), (1.0, 3.0)])
    assert out["outcomes"] == ["timeout"] and out["reached"] == 0 and not out["completed"]
    with pytest.raises(ValueError, match="at least one target"):
        follow_targets(GoTo(), env, (1.0, 1.0, 0.0), [])
    env.close()
