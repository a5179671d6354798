"""One trainer for every state-representation objective: auto-encoder, MDP-model losses, robotics priors, or any mix.

``SRLConfig.weights`` names the losses and their weights (Eqs 3.24 and 3.28 are weighted sums); the
presets are ``ae`` (reconstruction), ``mdp`` (forward + inverse + reward models), ``priors``
(temporal coherence + causality + proportionality + repeatability, Jonschkowski & Brock's pairs by
action) and ``reward_priors`` (chapter 4, Eq. 4.5: the same four terms weighted 3, 15, 15, 15, with
pairs by reward, see :mod:`priorlib.srl.losses`), ``jonschkowski`` (the four priors with their code's weights 1, 1, 5,
5) and ``action_priors`` (chapter 5, Eq. 5.5: the four terms weighted
1, 1, 1, 2 with random pairs weighted by action kernels, Eqs 5.1–5.4). ``SRLConfig.pairing`` says how prior pairs are
drawn ("action": equal actions, continuous ones binned by ``action_tolerance``; "action_distance": continuous
actions closer than ``action_similarity``, chapter 5's adaptation of [63]; "reward"; "kernel": random pairs, each
term weighted by e^{−α‖a‖} or e^{−β‖a1 − a2‖²}; by default the method's). L2 regularisation is the optimiser's weight decay
(Eq. 4.5's ω5 L_reg). Training is seeded and single-threaded.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from torch import nn

from priorlib.config import as_tuples, check_keywords
from priorlib.srl import losses as L
from priorlib.srl.data import Transitions
from priorlib.srl.encoders import FusionEncoder, make_encoder

LOSSES = ("reconstruction",) + L.MODEL_LOSSES + L.PRIORS
PRESETS: dict[str, dict[str, float]] = {
    "ae": {"reconstruction": 1.0},
    "mdp": {"forward": 1.0, "inverse": 1.0, "reward": 1.0},
    "priors": {"temporal": 1.0, "causality": 1.0, "proportionality": 1.0, "repeatability": 1.0},
    "reward_priors": {"temporal": 3.0, "proportionality": 15.0, "causality": 15.0, "repeatability": 15.0},
    # Jonschkowski & Brock's own weights (their code), the "original priors [63]" of chapters 4 and 5
    "jonschkowski": {"temporal": 1.0, "causality": 1.0, "proportionality": 5.0, "repeatability": 5.0},
    "action_priors": {"temporal": 1.0, "proportionality": 1.0, "repeatability": 1.0, "causality": 2.0},
}
PAIRINGS = ("action", "action_distance", "reward", "kernel")
#: The pairing a preset implies when ``SRLConfig.pairing`` is not given.
METHOD_PAIRING = {"reward_priors": "reward", "action_priors": "kernel"}


@dataclass(frozen=True)
class SRLConfig:
    """What to learn (``method`` preset or explicit ``weights``), the state size and the optimisation budget."""

    method: str = "priors"
    weights: dict[str, float] = field(default_factory=dict)   # overrides the preset when given
    state_dim: int = 5
    obs_keys: tuple[str, ...] = ("lidar",)
    passthrough_keys: tuple[str, ...] = ()   # entries fed straight into the encoder's last layer (Fig. 4.10's target)
    epochs: int = 20
    batch_size: int = 256
    learning_rate: float = 1e-3
    l2: float = 1e-4
    pairs_per_batch: int = 256
    action_tolerance: float = 0.1      # continuous actions closer than this in every component count as equal
    pairing: str | None = None         # "action", "action_distance", "reward" or "kernel" (see above); None: the method's
    reward_change_tolerance: float = 0.05   # reward pairing: |Δr_t1 − Δr_t2| below this counts as "Δr_t1 ∼ Δr_t2"
    reward_difference: float | None = None  # causality: |r_t1 − r_t2| above this counts as "r_t1 ≠ r_t2";
    #                                         None: 0 for action pairing (any difference), 0.5 for reward pairing
    action_similarity: float = 0.05    # action_distance pairing: ‖a_t1 − a_t2‖ below this counts as the same action
    alpha: float = 2.0                 # kernel pairing: temporal coherence weighted by e^{−α‖a_t‖} (Eq. 5.1)
    beta: float = 10.0                 # kernel pairing: pair terms weighted by e^{−β‖a_t1 − a_t2‖²} (Eqs 5.2–5.4)
    kernel_action_scale: float = 1.0   # kernel pairing: the kernels read the actions times this (α, β keep their
    #                                    meaning on the scale the method's constants were set for)
    seed: int = 0

    def __post_init__(self):
        if not self.weights and self.method not in PRESETS:
            raise ValueError(f"unknown SRL method {self.method!r}; presets: {', '.join(PRESETS)} (or give weights)")
        bad = [k for k in self.loss_weights if k not in LOSSES]
        if bad:
            raise ValueError(f"unknown SRL loss(es) {bad}; available: {', '.join(LOSSES)}")
        for name in ("state_dim", "epochs", "batch_size", "pairs_per_batch"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be >= 1, got {getattr(self, name)}")
        if not self.learning_rate > 0 or self.l2 < 0:
            raise ValueError(f"learning_rate must be > 0 and l2 >= 0, got {self.learning_rate}, {self.l2}")
        if self.pairing is not None and self.pairing not in PAIRINGS:
            raise ValueError(f"unknown pairing {self.pairing!r}; available: {', '.join(PAIRINGS)}")
        if not self.reward_change_tolerance > 0:
            raise ValueError(f"reward_change_tolerance must be > 0, got {self.reward_change_tolerance}")
        if self.reward_difference is not None and not self.reward_difference >= 0:
            raise ValueError(f"reward_difference must be >= 0, got {self.reward_difference}")
        if not self.action_similarity > 0:
            raise ValueError(f"action_similarity must be > 0, got {self.action_similarity}")
        if not (self.alpha >= 0 and self.beta >= 0):
            raise ValueError(f"alpha and beta must be >= 0, got {self.alpha}, {self.beta}")
        if not self.kernel_action_scale > 0:
            raise ValueError(f"kernel_action_scale must be > 0, got {self.kernel_action_scale}")

    @property
    def pairs_by(self) -> str:
        """How prior pairs are drawn: ``pairing`` if given, else the method's ("reward" for reward_priors)."""
        return self.pairing or METHOD_PAIRING.get(self.method, "action")

    @property
    def causality_threshold(self) -> float:
        """|r_t1 − r_t2| a causality pair must exceed."""
        if self.reward_difference is not None:
            return float(self.reward_difference)
        return 0.5 if self.pairs_by == "reward" else 0.0

    @property
    def loss_weights(self) -> dict[str, float]:
        return dict(self.weights) if self.weights else dict(PRESETS[self.method])

    @classmethod
    def from_kwargs(cls, **kwargs: Any) -> SRLConfig:
        """A config from keywords; ValueError names unknown ones."""
        check_keywords(cls, kwargs, "SRL")
        return cls(**as_tuples(kwargs, ("obs_keys", "passthrough_keys")))


def _flat_dim(sp: spaces.Box) -> int:
    return int(np.prod(sp.shape))


def _normalise(key: str, x: th.Tensor, sp: spaces.Box) -> th.Tensor:
    """A modality scaled to roughly [0, 1] and flattened (the auto-encoder's target)."""
    if key == "camera":
        return x.float().flatten(1) / 255.0
    if key == "lidar":
        return x.float().flatten(1) / float(np.max(sp.high))
    return x.float().flatten(1)


class SRLModel(nn.Module):
    """The encoder and whatever heads the losses need (decoders, forward / inverse / reward models)."""

    def __init__(self, obs_space: spaces.Dict, action_space: spaces.Space, cfg: SRLConfig):
        super().__init__()
        self.cfg, self.obs_space, self.action_space = cfg, obs_space, action_space
        self.encoder: FusionEncoder = make_encoder(obs_space, cfg.obs_keys, cfg.state_dim, cfg.passthrough_keys)
        self.discrete = isinstance(action_space, spaces.Discrete)
        self.action_dim = int(action_space.n) if self.discrete else _flat_dim(action_space)
        n, w, h = cfg.state_dim, cfg.loss_weights, 64
        if "reconstruction" in w:
            self.decoders = nn.ModuleDict({k: nn.Sequential(nn.Linear(n, 128), nn.ReLU(),
                                                            nn.Linear(128, _flat_dim(obs_space[k])))
                                           for k in cfg.obs_keys})
        if "forward" in w:
            self.forward_model = nn.Sequential(nn.Linear(n + self.action_dim, h), nn.ReLU(), nn.Linear(h, n))
        if "inverse" in w:
            self.inverse_model = nn.Sequential(nn.Linear(2 * n, h), nn.ReLU(), nn.Linear(h, self.action_dim))
        if "reward" in w:
            self.reward_model = nn.Sequential(nn.Linear(n + self.action_dim, h), nn.ReLU(), nn.Linear(h, 1))

    def action_input(self, a: th.Tensor) -> th.Tensor:
        if self.discrete:
            return nn.functional.one_hot(a.long().reshape(-1), self.action_dim).float()
        return a.float().reshape(len(a), -1)

    def losses(self, o: dict[str, th.Tensor], o2: dict[str, th.Tensor], a: th.Tensor, r: th.Tensor,
               pairs: dict[str, th.Tensor]) -> dict[str, th.Tensor]:
        """Each configured loss on one batch."""
        w = self.cfg.loss_weights
        s, s2 = self.encoder(o), self.encoder(o2)
        out: dict[str, th.Tensor] = {}
        if "reconstruction" in w:
            out["reconstruction"] = sum(L.reconstruction(_normalise(k, o[k], self.obs_space[k]), self.decoders[k](s))
                                        for k in self.cfg.obs_keys)
        ai = self.action_input(a)
        if "forward" in w:
            out["forward"] = L.forward_model(s2, self.forward_model(th.cat([s, ai], dim=1)))
        if "inverse" in w:
            out["inverse"] = L.inverse_model(a if self.discrete else ai, self.inverse_model(th.cat([s, s2], dim=1)),
                                             self.discrete)
        if "reward" in w:
            out["reward"] = L.reward_model(r, self.reward_model(th.cat([s, ai], dim=1)))
        if self.cfg.pairs_by == "kernel":              # chapter 5: random pairs weighted by action kernels
            alpha, beta = self.cfg.alpha, self.cfg.beta
            ai = ai * self.cfg.kernel_action_scale
            if "temporal" in w:
                out["temporal"] = L.kernel_temporal_coherence(s, s2, ai, alpha)
            if "causality" in w:
                out["causality"] = L.kernel_causality(s, ai, pairs["causality"], beta)
            if "proportionality" in w:
                out["proportionality"] = L.kernel_proportionality(s, s2, ai, pairs["similar"], beta)
            if "repeatability" in w:
                out["repeatability"] = L.kernel_repeatability(s, s2, ai, pairs["similar"], beta)
            return out
        if "temporal" in w:
            out["temporal"] = L.temporal_coherence(s, s2)
        if "causality" in w:
            out["causality"] = L.causality(s, pairs["causality"])
        if "proportionality" in w:
            out["proportionality"] = L.proportionality(s, s2, pairs["similar"])
        if "repeatability" in w:
            out["repeatability"] = L.repeatability(s, s2, pairs["similar"])
        return out


def _batch(data: Transitions, idx: np.ndarray, keys: tuple[str, ...]):
    o = {k: th.as_tensor(data.obs[k][idx]) for k in keys}
    o2 = {k: th.as_tensor(data.next_obs[k][idx]) for k in keys}
    return o, o2, th.as_tensor(data.actions[idx]), th.as_tensor(data.rewards[idx], dtype=th.float32)


def prior_pairs(cfg: SRLConfig, groups: np.ndarray, rewards: np.ndarray, reward_change: np.ndarray | None,
                rng: np.random.Generator, actions: np.ndarray | None = None) -> dict[str, th.Tensor]:
    """One batch's prior pairs: "similar" (proportionality, repeatability) and "causality".

    Action pairing: the same action, and causality also different rewards. Action-distance pairing: the same with
    "same" meaning ``‖a_t1 − a_t2‖ < action_similarity`` (needs ``actions``). Reward pairing (Eqs 4.2–4.4): similar
    reward changes, and different rewards, whatever the actions. Kernel pairing (Eqs 5.2–5.4): one set of random
    pairs for every term."""
    n, eps_r = cfg.pairs_per_batch, cfg.causality_threshold
    if cfg.pairs_by == "action":
        return {"similar": th.as_tensor(L.sample_pairs(groups, rewards, n, rng)),
                "causality": th.as_tensor(L.sample_pairs(groups, rewards, n, rng, different_reward=True,
                                                         reward_difference=eps_r))}
    if cfg.pairs_by in ("action_distance", "kernel") and actions is None:
        raise ValueError(f"{cfg.pairs_by} pairing needs the batch's actions")
    if cfg.pairs_by == "action_distance":
        eps_a = cfg.action_similarity
        return {"similar": th.as_tensor(L.similar_action_pairs(actions, n, rng, eps_a)),
                "causality": th.as_tensor(L.similar_action_pairs(actions, n, rng, eps_a, rewards, eps_r))}
    if cfg.pairs_by == "kernel":
        pairs = th.as_tensor(L.random_pairs(len(actions), n, rng))
        return {"similar": pairs, "causality": pairs}
    return {"similar": th.as_tensor(L.threshold_pairs(reward_change, n, rng, cfg.reward_change_tolerance, similar=True)),
            "causality": th.as_tensor(L.threshold_pairs(rewards, n, rng, eps_r, similar=False))}


def train_srl(data: Transitions, obs_space: spaces.Dict, action_space: spaces.Space, cfg: SRLConfig,
              progress: Any = None, init: FusionEncoder | None = None) -> tuple[SRLModel, dict[str, list[float]]]:
    """Fit an :class:`SRLModel` on ``data`` (its encoder starting from ``init``'s weights when given, else random);
    returns it and the per-epoch mean of each loss (and the total)."""
    if len(data) < cfg.batch_size:
        raise ValueError(f"dataset of {len(data)} transitions is smaller than batch_size {cfg.batch_size}")
    if cfg.pairs_by in ("kernel", "action_distance") and not isinstance(action_space, spaces.Box):
        raise ValueError(f"{cfg.pairs_by} pairing is for continuous (Box) actions, got {action_space}")
    th.manual_seed(cfg.seed)
    th.set_num_threads(1)
    rng = np.random.default_rng(cfg.seed)
    model = SRLModel(obs_space, action_space, cfg)
    if init is not None:                                  # continue from a trained encoder (online SRL)
        model.encoder.load_state_dict(init.state_dict())
    opt = th.optim.Adam(model.parameters(), lr=cfg.learning_rate, weight_decay=cfg.l2)
    weights = cfg.loss_weights
    groups = L.action_groups(data.actions, cfg.action_tolerance)
    reward_change = L.reward_change(data.rewards, data.dones) if cfg.pairs_by == "reward" else None
    def batch_loss(idx: np.ndarray) -> tuple[dict[str, th.Tensor], th.Tensor]:
        o, o2, a, r = _batch(data, idx, model.encoder.keys)
        pairs = prior_pairs(cfg, groups[idx], data.rewards[idx],
                            None if reward_change is None else reward_change[idx], rng, actions=data.actions[idx])
        parts = model.losses(o, o2, a, r, pairs)
        return parts, sum(weights[k] * v for k, v in parts.items())

    history = fit_epochs(opt, len(data), cfg.batch_size, cfg.epochs, rng, batch_loss, list(weights), progress)
    model.eval()
    return model, history


def fit_epochs(opt: th.optim.Optimizer, n: int, batch: int, epochs: int, rng: np.random.Generator,
               batch_loss: Callable[[np.ndarray], tuple[dict[str, th.Tensor], th.Tensor]], terms: Sequence[str],
               progress: Any = None) -> dict[str, list[float]]:
    """The minibatch loop of the representation trainers: each epoch a fresh permutation of the ``n`` samples from
    ``rng``, cut into whole batches of ``batch`` (a last partial batch is dropped); ``batch_loss(indices)`` returns
    each term's loss and the total, which is minimised. Returns each term's (and the total's) mean per epoch;
    ``progress`` (a bar) is advanced once per epoch."""
    history: dict[str, list[float]] = {k: [] for k in (*terms, "total")}
    for _ in range(epochs):
        order = rng.permutation(n)
        sums = dict.fromkeys(history, 0.0)
        batches = 0
        for start in range(0, n - batch + 1, batch):
            parts, total = batch_loss(order[start:start + batch])
            opt.zero_grad()
            total.backward()
            opt.step()
            for k, v in parts.items():
                sums[k] += float(v.detach())
            sums["total"] += float(total.detach())
            batches += 1
        for k in history:
            history[k].append(sums[k] / max(1, batches))
        if progress is not None:
            progress.update(1)
    return history


def encode(model: SRLModel | FusionEncoder, obs: dict[str, np.ndarray], batch: int = 2048) -> np.ndarray:
    """Learned states (N, state_dim) of a batch of observation dicts."""
    enc = model.encoder if isinstance(model, SRLModel) else model
    n = len(next(iter(obs.values())))
    out = []
    with th.no_grad():
        for i in range(0, n, batch):
            out.append(enc({k: th.as_tensor(obs[k][i:i + batch]) for k in enc.keys}).numpy())
    return np.concatenate(out).astype(np.float64)
