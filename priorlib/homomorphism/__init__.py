"""Learned state and action representations that behave like MDP homomorphisms (chapter 6): the observation and
action encoders, the latent transition and reward models, their losses (Eqs 6.6–6.11), one trainer for the five
compared methods, the grid-structure and latent-action metrics, and the latent-action environment TD3 acts in."""

from priorlib.homomorphism.losses import LOSS_TERMS, action_loss, hinge_loss, reward_loss, total_loss, transition_loss
from priorlib.homomorphism.metrics import (ActionStructure, GridStructure, action_structure, cell_means,
                                           decoder_partition, grid_structure, pc_ranges, recovers_grid)
from priorlib.homomorphism.models import (LATENT_ACTION_METHODS, ActionDecoder, ActionEncoder, HomomorphismModel,
                                          LatentReward, LatentTransition, StateEncoder, state_encoder)
from priorlib.homomorphism.trainer import (METHOD_LOSSES, METHODS, HomConfig, encode_ids, image_ids, latent_actions,
                                           make_model, train_homomorphism)
from priorlib.homomorphism.wrappers import CachedEncoderObs, LatentActionEnv

__all__ = [
    "LATENT_ACTION_METHODS", "LOSS_TERMS", "METHODS", "METHOD_LOSSES", "ActionDecoder", "ActionEncoder",
    "ActionStructure", "GridStructure", "action_structure", "cell_means", "decoder_partition", "grid_structure",
    "pc_ranges", "recovers_grid",
    "CachedEncoderObs", "HomConfig", "HomomorphismModel", "LatentActionEnv", "LatentReward", "LatentTransition",
    "StateEncoder", "action_loss", "encode_ids", "hinge_loss", "image_ids", "latent_actions", "make_model",
    "reward_loss", "state_encoder", "total_loss", "train_homomorphism", "transition_loss",
]
