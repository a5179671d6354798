import gymnasium as gym
import pytest
from gymnasium.utils.env_checker import check_env

from priorlib.mdp import GRIDWORLD_ID, GridWorldEnv, thesis_gridworld


def test_registered_env_passes_check_env():
    env = gym.make(GRIDWORLD_ID)
    check_env(env.unwrapped)


def test_transition_frequencies_match_P():
    g = thesis_gridworld(success_prob=0.7)
    env = GridWorldEnv(g)
    s = g.state_of((0, 0))
    env.reset(seed=3)
    hits = 0
    for _ in range(4000):
        env.reset(options={"state": s})
        s2, r, term, _, _ = env.step(3)  # right, towards the target
        hits += s2 == g.state_of(g.target)
        assert r == (10.0 if term else -1.0)
    assert hits / 4000 == pytest.approx(0.7, abs=0.03)


def test_same_seed_same_episode():
    def rollout(seed):
        env = GridWorldEnv(thesis_gridworld())
        out = [env.reset(seed=seed)[0]]
        for a in [0, 3, 1, 2, 0, 0, 3]:
            out.append(env.step(a)[0])
        return out
    assert rollout(7) == rollout(7)


def test_truncation_and_bad_input():
    env = GridWorldEnv(thesis_gridworld(), max_steps=2, start=(0, 2))
    env.reset(seed=0)
    assert env.step(1)[3] is False  # down into the wall: stays
    assert env.step(1)[3] is True   # truncated at max_steps
    with pytest.raises(ValueError, match="action must be an integer in \\[0, 4\\)"):
        env.step(7)
    with pytest.raises(ValueError, match="is a terminal state"):
        env.reset(options={"state": thesis_gridworld().state_of((1, 0))})
    with pytest.raises(ValueError, match="unknown reset option"):
        env.reset(options={"start": 0})
    with pytest.raises(ValueError, match="not a free cell"):
        GridWorldEnv(thesis_gridworld(), start=(1, 1))
