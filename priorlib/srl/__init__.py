"""State representation learning: encoders, transition datasets, AE / MDP-model / robotics-prior losses, one
trainer, a frozen-encoder wrapper, and the GTC / KNN-MSE / LRE metrics."""

from priorlib.srl.data import Transitions, collect_random, navigation_state
from priorlib.srl.encoders import CameraCNN, FusionEncoder, LidarConv1D, VectorMLP, image_encoder, make_encoder
from priorlib.srl.metrics import correlation_table, gtc, knn_mse, lre, pca_summary, principal_components, tsne_embedding
from priorlib.srl.trainer import LOSSES, PRESETS, SRLConfig, SRLModel, encode, train_srl
from priorlib.srl.wrapper import FrozenEncoderObs, FrozenEncoderVecObs

__all__ = ["CameraCNN", "FrozenEncoderObs", "FrozenEncoderVecObs", "FusionEncoder", "LOSSES", "LidarConv1D", "PRESETS", "SRLConfig",
           "SRLModel", "Transitions", "VectorMLP", "collect_random", "correlation_table", "encode", "gtc",
           "image_encoder", "knn_mse", "lre", "make_encoder", "navigation_state", "pca_summary",
           "principal_components", "train_srl", "tsne_embedding"]
