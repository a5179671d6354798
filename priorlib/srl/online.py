"""Chapter 4's State-Net learned online (§4.3.2, Fig. 4.8): the agent learns on the State-Net's states while the
State-Net is retrained, at given episodes, on the agent's own experience.

Two pieces: :class:`OnlineEncoderVecObs`, the learned-state VecEnv wrapper whose encoder can be swapped and
which keeps the raw observations of the last step, and :class:`OnlineStateNet`, an SB3 callback that mirrors
the agent's replay buffer in raw form, retrains the encoder at the configured episodes (counted over all
sub-envs), swaps it in and re-encodes every stored observation, the agent's current observation and the
transition being stored, so that no state the agent learns from afterwards is stale.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecEnv

from priorlib.srl.data import Transitions
from priorlib.srl.encoders import FusionEncoder
from priorlib.srl.trainer import SRLConfig, encode, train_srl
from priorlib.srl.wrapper import FrozenEncoderVecObs, frozen, standardisation, state_scaling


def _copy(obs: dict[str, np.ndarray], keys: Sequence[str]) -> dict[str, np.ndarray]:
    return {k: np.array(obs[k], copy=True) for k in keys}


class OnlineEncoderVecObs(FrozenEncoderVecObs):
    """:class:`~priorlib.srl.wrapper.FrozenEncoderVecObs` with a swappable encoder (:meth:`set_encoder`) that
    remembers the raw Dict entries it encoded at the last step: ``raw_prev`` (before the step), ``raw_next`` (after
    it, a finished episode's terminal observation in its row) and ``raw_obs`` (what the agent sees next)."""

    def __init__(self, venv: VecEnv, encoder: FusionEncoder, extra_keys: Sequence[str] = (), scale_extras: bool = False):
        super().__init__(venv, encoder, extra_keys, scale_extras)
        self.raw_keys = tuple(dict.fromkeys(tuple(self.encoder.keys) + self.extra_keys))
        self.raw_obs: dict[str, np.ndarray] | None = None
        self.raw_prev: dict[str, np.ndarray] | None = None
        self.raw_next: dict[str, np.ndarray] | None = None

    def set_encoder(self, encoder: FusionEncoder, shift: np.ndarray | None = None, scale: np.ndarray | None = None) -> None:
        """Encode with ``encoder`` from now on (same keys; frozen), its states standardised as
        (φ(o) − shift) / scale (none by default)."""
        if tuple(encoder.keys) != tuple(self.encoder.keys) or encoder.state_dim != self.encoder.state_dim:
            raise ValueError(f"the new encoder reads {encoder.keys} into {encoder.state_dim} dims; this wrapper's "
                             f"reads {self.encoder.keys} into {self.encoder.state_dim}")
        self.shift, self.scale = state_scaling(encoder.state_dim, shift, scale)
        self.encoder = frozen(encoder, self.venv.observation_space, self.extra_keys, "OnlineEncoderVecObs")

    def reset(self) -> np.ndarray:
        obs = self.venv.reset()
        self.raw_obs = _copy(obs, self.raw_keys)
        return self.convert(obs)

    def step_wait(self):
        obs, reward, done, infos = self.venv.step_wait()
        self.raw_prev = self.raw_obs
        nxt = _copy(obs, self.raw_keys)
        for i, info in enumerate(infos):
            if "terminal_observation" in info:
                for k in self.raw_keys:
                    nxt[k][i] = info["terminal_observation"][k]
        self.raw_next = nxt
        self.raw_obs = _copy(obs, self.raw_keys)
        return self.converted(obs, reward, done, infos)


class OnlineStateNet(BaseCallback):
    """Retrain the wrapper's State-Net on the agent's stored experience when ``update_episodes`` (e.g. (200, 400))
    training episodes have finished, over all sub-envs.

    The callback keeps, for every replay-buffer slot, the raw observation and next observation, the action, the
    reward and whether the episode ended there. An update trains on the latest ``memory`` transitions (each
    sub-env's in time order, so Δr never spans two episodes), starting from the current encoder's weights, then
    re-encodes the whole replay buffer, the agent's last observation and the transition of this step. With
    ``standardize`` (the default) the agent sees each new state standardised by its mean and standard deviation over
    the transitions it was trained on, as the true pose reaches it scaled to [-1, 1]: the State-Net's raw outputs
    sit wherever its losses left them (offsets of ±10 with spreads under 1 were measured).
    ``updates`` lists (episode, transitions used, final SRL loss) of each update; an update that finds fewer
    transitions than one SRL batch is skipped, and listed with ``skipped``."""

    def __init__(self, wrapper: OnlineEncoderVecObs, cfg: SRLConfig, update_episodes: Sequence[int] = (200, 400),
                 memory: int = 30_000, standardize: bool = True):
        super().__init__()
        if not isinstance(wrapper, OnlineEncoderVecObs):
            raise ValueError(f"OnlineStateNet needs an OnlineEncoderVecObs, got {type(wrapper).__name__}")
        eps = [int(e) for e in update_episodes]
        if any(e < 1 for e in eps) or eps != sorted(set(eps)):
            raise ValueError(f"update_episodes must be increasing positive episode counts, got {tuple(update_episodes)}")
        if memory < cfg.batch_size:
            raise ValueError(f"memory ({memory}) must hold at least one SRL batch ({cfg.batch_size})")
        if tuple(cfg.obs_keys) + tuple(cfg.passthrough_keys) != tuple(wrapper.encoder.keys) or \
                cfg.state_dim != wrapper.encoder.state_dim:
            raise ValueError(f"the SRL config reads {tuple(cfg.obs_keys) + tuple(cfg.passthrough_keys)} into "
                             f"{cfg.state_dim} dims; the wrapper's encoder reads {wrapper.encoder.keys} into "
                             f"{wrapper.encoder.state_dim}")
        self.wrapper, self.cfg, self.update_episodes, self.memory = wrapper, cfg, eps, int(memory)
        self.standardize = bool(standardize)
        self.episodes = 0
        self.updates: list[dict[str, Any]] = []
        self._raw: dict[str, np.ndarray] = {}
        self._raw_next: dict[str, np.ndarray] = {}

    # ---- the raw mirror of the replay buffer ------------------------------------------------------------
    def _on_training_start(self) -> None:
        buf = self.model.replay_buffer
        if getattr(buf, "optimize_memory_usage", False):
            raise ValueError("OnlineStateNet needs a replay buffer with separate next observations "
                             "(optimize_memory_usage=False)")
        size, n = buf.buffer_size, self.wrapper.num_envs
        space = self.wrapper.venv.observation_space
        for store in (self._raw, self._raw_next):
            for k in self.wrapper.raw_keys:
                store[k] = np.zeros((size, n) + space[k].shape, dtype=space[k].dtype)
        self._actions = np.zeros((size, n) + buf.actions.shape[2:], dtype=buf.actions.dtype)
        self._rewards = np.zeros((size, n))
        self._dones = np.zeros((size, n), dtype=bool)

    def _on_step(self) -> bool:
        buf, w = self.model.replay_buffer, self.wrapper
        pos = buf.pos                                      # the slot this step's transition is about to fill
        for k in w.raw_keys:
            self._raw[k][pos] = w.raw_prev[k]
            self._raw_next[k][pos] = w.raw_next[k]
        self._actions[pos] = np.asarray(self.locals["buffer_actions"]).reshape(self._actions.shape[1:])
        self._rewards[pos] = self.locals["rewards"]
        dones = np.asarray(self.locals["dones"], dtype=bool)
        self._dones[pos] = dones
        before, self.episodes = self.episodes, self.episodes + int(dones.sum())
        due = [e for e in self.update_episodes if before < e <= self.episodes]
        if due:
            self.update(due[-1], pos)
        return True

    def stored(self, pos: int | None = None) -> np.ndarray:
        """Slots in time order (oldest first) holding transitions, the current one ``pos`` included if given."""
        buf = self.model.replay_buffer
        end = buf.pos if pos is None else pos + 1
        if buf.full:
            return np.concatenate([np.arange(end, buf.buffer_size), np.arange(0, end)]) % buf.buffer_size
        return np.arange(end)

    def transitions(self, slots: np.ndarray) -> Transitions:
        """The mirrored transitions at ``slots`` (time order), sub-env after sub-env; each sub-env's last one ends
        its sequence, so a reward change never spans two sub-envs."""
        n_env = self.wrapper.num_envs
        cat = lambda a: np.concatenate([a[slots, e] for e in range(n_env)])  # noqa: E731
        dones = np.stack([self._dones[slots, e] for e in range(n_env)])
        dones[:, -1] = True
        nothing = np.zeros((len(slots) * n_env, 0))
        return Transitions({k: cat(v) for k, v in self._raw.items()}, {k: cat(v) for k, v in self._raw_next.items()},
                           cat(self._actions), cat(self._rewards), dones.reshape(-1), nothing, nothing, ())

    # ---- one update ------------------------------------------------------------------------------------
    def update(self, episode: int, pos: int) -> None:
        """Retrain the encoder on the latest ``memory`` transitions and re-encode what the agent holds."""
        w = self.wrapper
        slots = self.stored(pos)
        slots = slots[max(0, len(slots) - max(1, self.memory // w.num_envs)):]
        data = self.transitions(slots)
        if len(data) < self.cfg.batch_size:                 # too little experience for one batch: keep the encoder
            self.updates.append({"episode": int(episode), "transitions": len(data), "skipped": True,
                                 "step": int(self.num_timesteps)})
            return
        cfg = replace(self.cfg, seed=self.cfg.seed + len(self.updates))
        model, history = train_srl(data, w.venv.observation_space, self.model.action_space, cfg, init=w.encoder)
        shift = scale = None
        if self.standardize:                                # the agent sees the new state standardised over its data
            shift, scale = standardisation(encode(model.encoder, data.obs))
        w.set_encoder(model.encoder, shift, scale)
        self.reencode()
        self.updates.append({"episode": int(episode), "transitions": len(data), "skipped": False,
                             "final_loss": float(history["total"][-1]), "step": int(self.num_timesteps)})

    def _convert(self, raw: dict[str, np.ndarray], slots: np.ndarray) -> np.ndarray:
        n = len(slots) * self.wrapper.num_envs
        flat = {k: v[slots].reshape((n,) + v.shape[2:]) for k, v in raw.items()}
        out = np.concatenate([self.wrapper.convert({k: a[i:i + 4096] for k, a in flat.items()})
                              for i in range(0, n, 4096)])
        return out.reshape(len(slots), self.wrapper.num_envs, -1)

    def reencode(self) -> None:
        """Every stored observation, the agent's last observation and this step's new observation (and terminal
        observations) through the current encoder."""
        buf, w = self.model.replay_buffer, self.wrapper
        slots = self.stored()
        if len(slots):
            buf.observations[slots] = self._convert(self._raw, slots).astype(buf.observations.dtype)
            buf.next_observations[slots] = self._convert(self._raw_next, slots).astype(buf.next_observations.dtype)
        self.model._last_obs[...] = w.convert(w.raw_prev)           # the obs of the transition being stored
        self.locals["new_obs"][...] = w.convert(w.raw_obs)          # what the agent sees next
        for i, info in enumerate(self.locals["infos"]):
            if "terminal_observation" in info:
                info["terminal_observation"] = w.convert({k: v[i:i + 1] for k, v in w.raw_next.items()})[0]
