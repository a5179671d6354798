"""Chapter 6's representation cost; prints one JSON line.

For the thesis's φe width (convolutions 32 / 64) and a narrower one (16 / 32), on 50 × 50 grid images and 48 × 48
camera images: milliseconds per training batch of Eq. 6.11 (batch 256: o and o′ encoded, ours' four losses, Adam
step), with every image encoded (plain batching) and with each distinct image encoded once (the grids have 36
(6 × 6), 25 (5 × 5) and 196 (14 × 14) images; a batch of 512 observations holds at most that many), and the images
per second each gives. One torch thread, as every worker runs.

    python benchmarks/homomorphism.py [--reps 20]
"""

from __future__ import annotations

import argparse
import json
import time

import priorlib  # noqa: F401  (pins the numerical path before numpy and torch load)
import numpy as np
import torch as th
from gymnasium import spaces

from priorlib.homomorphism.trainer import HomConfig, batch_losses, encode_ids, make_model
from priorlib.homomorphism import losses as L
from priorlib.report.provenance import _cpu_model


def batch_ms(size: int, channels: tuple[int, int], distinct: int, unique: bool, reps: int, batch: int = 256) -> float:
    """Milliseconds per Eq. 6.11 training batch over ``distinct`` different images."""
    th.manual_seed(0)
    space = spaces.Dict({"image": spaces.Box(0, 255, (size, size, 3), np.uint8)})
    cfg = HomConfig(channels=channels, batch_size=batch)
    model = make_model(cfg, space, 8)
    opt = th.optim.Adam(model.parameters(), lr=cfg.learning_rate)
    rng = np.random.default_rng(0)
    images = th.as_tensor(rng.integers(0, 256, (distinct, size, size, 3), dtype=np.uint8))
    weights = cfg.loss_weights()

    def step() -> None:
        ids = th.as_tensor(rng.integers(0, distinct, 2 * batch))
        z = encode_ids(model.encoder, images, ids, unique)
        s, s2 = z[:batch], z[batch:]
        perm = th.as_tensor(rng.permutation(batch))
        parts = batch_losses(model, cfg, s, s2, th.as_tensor(rng.integers(0, 8, batch)), th.zeros(batch), perm,
                             ids[batch:][perm] != ids[batch:])
        loss = L.total_loss(parts, weights)
        opt.zero_grad()
        loss.backward()
        opt.step()

    for _ in range(2):
        step()
    t = time.perf_counter()
    for _ in range(reps):
        step()
    return (time.perf_counter() - t) / reps * 1e3


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=20)
    args = ap.parse_args()
    th.set_num_threads(1)
    rows = []
    for size, name, distinct in ((50, "grid 14x14", 196), (50, "grid 6x6", 36), (48, "camera 48x48", 512)):
        for channels in ((32, 64), (16, 32)):
            plain = batch_ms(size, channels, distinct, False, args.reps)
            uniq = batch_ms(size, channels, distinct, True, args.reps) if distinct < 512 else plain
            rows.append({"input": name, "channels": list(channels), "distinct_images": distinct,
                         "ms_per_batch_plain": round(plain, 1), "ms_per_batch_unique": round(uniq, 1),
                         "unique_speedup": round(plain / uniq, 2),
                         "images_per_s_plain": round(512 / plain * 1e3)})
    print(json.dumps({"benchmark": "homomorphism", "cpu": _cpu_model(),
                      "torch_threads": th.get_num_threads(), "batch": 256, "rows": rows}))


if __name__ == "__main__":
    main()
