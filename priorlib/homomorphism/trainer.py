"""One trainer for the five representations chapter 6 compares (§6.5.3): ours, MDP-H [87], D-MDP [62], JSAE [101]
and JSAE-C, on a data set of random transitions (o, a, r, o′).

Which losses and which action input each method uses is the table :data:`METHOD_LOSSES` (spec ``ch06.md`` §1; the
JSAE rows are the spec's reading of "an adaptation of [101]": latent, no reward loss, D11). Every weight ω is 1 unless
given (D3). The hinge's negatives are a permutation of the batch's next observations; a negative whose image equals
its positive's is masked out (D2).

Unique-image batching: grid observations repeat (a 14×14 grid has 196 images), so each batch encodes every distinct
image once and gathers the states. The encoder has no dropout or batch norm, so the gradients equal plain batching's
(tested); it cuts the encoder's cost several-fold on the grids.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces

from priorlib.config import as_tuples, check_keywords
from priorlib.homomorphism import losses as L
from priorlib.homomorphism.models import HomomorphismModel, state_encoder
from priorlib.srl.data import Transitions
from priorlib.srl.trainer import fit_epochs

#: Method → the loss terms it trains on (Eq. 6.11's subsets, §6.5.3).
METHOD_LOSSES: dict[str, tuple[str, ...]] = {
    "ours": ("transition", "reward", "hinge", "action"),
    "mdp_h": ("transition", "reward", "hinge"),
    "d_mdp": ("transition", "reward"),
    "jsae": ("transition", "action"),
    "jsae_c": ("transition", "hinge", "action"),
}
METHODS = tuple(METHOD_LOSSES)


@dataclass(frozen=True)
class HomConfig:
    """A method and its budget: latent sizes (Table 6.1: state 10, action 5), the hidden layers of ψe, δd, T̄ and R̄,
    φe's convolutions, the loss weights ω (1 each unless given), the hinge ε, Adam's learning rate, batch and epochs."""

    method: str = "ours"
    obs_key: str = "image"
    state_dim: int = 10
    action_dim: int = 5
    hidden: tuple[int, ...] = (64, 32)
    channels: tuple[int, ...] = (32, 64)
    kernels: tuple[int, ...] = (3, 5)
    strides: tuple[int, ...] = (2, 2)
    weights: dict[str, float] = field(default_factory=dict)
    hinge: float = 1.0
    learning_rate: float = 5e-4
    batch_size: int = 256
    epochs: int = 100
    unique_images: bool = True
    seed: int = 0

    def __post_init__(self) -> None:
        if self.method not in METHOD_LOSSES:
            raise ValueError(f"unknown method {self.method!r}; available: {', '.join(METHODS)}")
        bad = [k for k in self.weights if k not in L.LOSS_TERMS]
        if bad:
            raise ValueError(f"unknown loss term(s) {bad} in weights; terms: {', '.join(L.LOSS_TERMS)}")
        for name in ("state_dim", "action_dim", "batch_size", "epochs"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be >= 1, got {getattr(self, name)}")
        if not self.learning_rate > 0 or not self.hinge > 0:
            raise ValueError(f"learning_rate and hinge must be > 0, got {self.learning_rate}, {self.hinge}")

    @property
    def terms(self) -> tuple[str, ...]:
        """The loss terms this method trains on."""
        return METHOD_LOSSES[self.method]

    def loss_weights(self) -> dict[str, float]:
        """ω of each of the method's terms (1 unless ``weights`` says otherwise)."""
        return {k: float(self.weights.get(k, 1.0)) for k in self.terms}

    @classmethod
    def from_kwargs(cls, **kwargs: Any) -> HomConfig:
        """A config from keywords; ValueError names unknown ones."""
        check_keywords(cls, kwargs, "homomorphism")
        return cls(**as_tuples(kwargs, ("hidden", "channels", "kernels", "strides")))

    def record(self) -> dict[str, Any]:
        """The config as plain values (for result files)."""
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.__dict__.items()} | \
            {"terms": list(self.terms), "weights": self.loss_weights()}


def image_ids(*images: np.ndarray) -> tuple[np.ndarray, list[np.ndarray]]:
    """The distinct images among the arrays (each (N_i, H, W, 3)) and each array's index into them."""
    allimg = np.concatenate(images)
    flat = np.ascontiguousarray(allimg.reshape(len(allimg), -1))
    _, first, inv = np.unique(flat.view(np.dtype((np.void, flat.shape[1]))).ravel(), return_index=True,
                              return_inverse=True)
    splits = np.cumsum([len(x) for x in images])[:-1]
    return allimg[first], np.split(inv.reshape(-1), splits)


def encode_ids(encoder: th.nn.Module, images: th.Tensor, ids: th.Tensor, unique: bool = True) -> th.Tensor:
    """φe of ``images[ids]``; with ``unique`` each distinct image is encoded once and its state gathered (the same
    values and gradients without dropout or batch norm, at the cost of the distinct images only)."""
    if unique:
        uniq, inv = th.unique(ids, return_inverse=True)
        return encoder(images[uniq])[inv]
    return encoder(images[ids])


def make_model(cfg: HomConfig, obs_space: spaces.Dict, n_actions: int) -> HomomorphismModel:
    """The method's networks for the image entry ``cfg.obs_key`` and ``n_actions`` discrete actions (seeded)."""
    th.manual_seed(cfg.seed)
    enc = state_encoder(obs_space, cfg.obs_key, cfg.state_dim, channels=cfg.channels, kernels=cfg.kernels,
                        strides=cfg.strides, hidden=cfg.hidden)
    return HomomorphismModel(cfg.method, enc, n_actions, cfg.action_dim, cfg.hidden)


def batch_losses(model: HomomorphismModel, cfg: HomConfig, s: th.Tensor, s_next: th.Tensor, a: th.Tensor,
                 r: th.Tensor, perm: th.Tensor, neg_ok: th.Tensor) -> dict[str, th.Tensor]:
    """Each of the method's loss terms on one batch of encoded states s = φe(o), s_next = φe(o′)."""
    a_in = model.action_input(s, a)
    s_pred = model.transition(s, a_in)
    parts: dict[str, th.Tensor] = {}
    for term in cfg.terms:
        if term == "transition":
            parts[term] = L.transition_loss(s_next, s_pred)
        elif term == "reward":
            parts[term] = L.reward_loss(r, model.reward(s, a_in))
        elif term == "hinge":
            parts[term] = L.hinge_loss(s_next[perm], s_pred, cfg.hinge, neg_ok)
        elif term == "action":
            parts[term] = L.action_loss(a, model.action_decoder(a_in))
    return parts


def train_homomorphism(data: Transitions, obs_space: spaces.Dict, n_actions: int,
                       cfg: HomConfig) -> tuple[HomomorphismModel, dict[str, list[float]]]:
    """Train ``cfg.method`` on the transitions; the model and each term's (and the total's) mean per epoch."""
    key = cfg.obs_key
    if key not in data.obs:
        raise ValueError(f"the data have no observation {key!r}; they have {', '.join(data.obs)}")
    n = len(data)
    if n < 2:
        raise ValueError(f"need at least 2 transitions, got {n}")
    acts = np.asarray(data.actions).reshape(-1)
    if acts.min() < 0 or acts.max() >= n_actions:
        raise ValueError(f"actions must lie in 0..{n_actions - 1}, got {acts.min()}..{acts.max()}")
    th.set_num_threads(1)
    model = make_model(cfg, obs_space, n_actions)
    opt = th.optim.Adam(model.parameters(), lr=cfg.learning_rate)
    rng = np.random.default_rng(cfg.seed)
    images, (obs_id, next_id) = image_ids(data.obs[key], data.next_obs[key])
    images_t = th.as_tensor(images)
    obs_id_t, next_id_t = th.as_tensor(obs_id), th.as_tensor(next_id)
    a_t = th.as_tensor(acts, dtype=th.long)
    r_t = th.as_tensor(np.asarray(data.rewards, dtype=np.float32))
    weights = cfg.loss_weights()
    batch = min(cfg.batch_size, n)

    def batch_loss(order_part: np.ndarray) -> tuple[dict[str, th.Tensor], th.Tensor]:
        idx = th.as_tensor(order_part)
        z = encode_ids(model.encoder, images_t, th.cat([obs_id_t[idx], next_id_t[idx]]), cfg.unique_images)
        s, s_next = z[:batch], z[batch:]
        perm = th.as_tensor(rng.permutation(batch))
        neg_ok = next_id_t[idx][perm] != next_id_t[idx]
        parts = batch_losses(model, cfg, s, s_next, a_t[idx], r_t[idx], perm, neg_ok)
        return parts, L.total_loss(parts, weights)

    history = fit_epochs(opt, n, batch, cfg.epochs, rng, batch_loss, cfg.terms)
    model.eval()
    return model, history


def latent_actions(model: HomomorphismModel, states: np.ndarray) -> dict[str, np.ndarray]:
    """For every state × discrete action: the latent action ψe(s̄, a) (latent-action methods), the latent change
    ΔT̄(s̄, ā), the decoded action (argmax δd), and the action and state index of each row."""
    k = model.n_actions
    s = th.as_tensor(np.asarray(states, dtype=np.float32)).repeat_interleave(k, dim=0)
    a = th.arange(k).repeat(len(states))
    out: dict[str, np.ndarray] = {"action": a.numpy(), "state_index": np.repeat(np.arange(len(states)), k)}
    with th.no_grad():
        a_in = model.action_input(s, a)
        out["delta"] = model.transition.delta(s, a_in).numpy().astype(np.float64)
        if model.latent_actions:
            out["latent_action"] = a_in.numpy().astype(np.float64)
            out["decoded"] = model.action_decoder.decode(a_in).numpy()
    return out
