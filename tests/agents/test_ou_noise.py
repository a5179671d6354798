"""The OU exploration noise make_agent builds: with dt = 1 per control step (DDPG's form, Table 8.1's θ = 0.15,
σ = 0.2) it reaches its stationary spread σ/√(2θ) within an episode; with SB3's default dt = 0.01 it drifts so slowly
that over an episode it stays far weaker."""

import numpy as np
import pytest

from priorlib.agents.config import AgentConfig
from priorlib.agents.deep import make_agent
from priorlib.envs.tasks import make_train_env

SIGMA, THETA = 0.2, 0.15


def _noise_at(dt: float, step: int, episodes: int = 2000) -> np.ndarray:
    """The noise of the first action dimension at ``step`` steps after a reset, over many episodes."""
    env = make_train_env("small_room", 1, seed=0)
    model = make_agent(AgentConfig("ddpg", net_arch=(8,), action_noise="ou", noise_sigma=SIGMA, noise_theta=THETA,
                                   noise_dt=dt), env, seed=0)
    noise = model.action_noise
    np.random.seed(0)                      # SB3's OU noise draws from numpy's global generator
    out = np.empty(episodes)
    for e in range(episodes):
        noise.reset()
        for _ in range(step):
            x = noise()
        out[e] = x[0]
    return out


def test_ou_noise_with_dt_1_reaches_its_stationary_spread_within_an_episode():
    x = _noise_at(1.0, 60)
    # the discrete process x' = (1 − θ) x + σ ε has variance σ² / (1 − (1 − θ)²) at stationarity, 4 % above the
    # continuous-time σ² / (2θ); after 60 steps (1 − θ)^120 < 1e-8 of the start is left
    exact = SIGMA / np.sqrt(1 - (1 - THETA) ** 2)
    assert x.std() == pytest.approx(exact, rel=0.06)
    assert x.std() == pytest.approx(SIGMA / np.sqrt(2 * THETA), rel=0.1)
    assert abs(x.mean()) < 0.05


def test_ou_noise_with_sb3s_default_dt_stays_weak_over_an_episode():
    x = _noise_at(0.01, 60)
    # x' = (1 − θ dt) x + σ √dt ε: after 60 steps the variance is σ² dt Σ (1 − θ dt)^{2k} ≈ 60 σ² dt
    want = SIGMA * np.sqrt(0.01 * sum((1 - THETA * 0.01) ** (2 * k) for k in range(60)))
    assert x.std() == pytest.approx(want, rel=0.06)
    assert x.std() < 0.5 * SIGMA / np.sqrt(2 * THETA)
