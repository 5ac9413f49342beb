"""Adam training of the black-box predictor on (inputs, targets) tensors: mean squared error in standardised units.

The step size decays from `lr` to `lr_final` over each run of epochs (cosine; lr_final = lr: constant).
At a constant 1e-3 the loss of the last 100 of 200 epochs swung between 0.001 and 0.06 (Adam's spikes at
small losses, measured on isolation + off-policy data), so the weights a fit ended with depended on
where a spike fell; the decay lets every fit end settled.

The loss averages the squared error over the 2T outputs, each standardised by its training-set std, so
accelerations and steering rates weigh alike. Minibatches are drawn by a generator seeded from the trial
seed and a tag, so the same config gives the same weights.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import torch
from tqdm.auto import tqdm

from hri_bench.learners.blackbox.network import Predictor, Standardizer
from hri_bench.validation import boolean, integer, known_keys, number


@dataclass(frozen=True)
class TrainingConfig:
    """Values of `learner.training` (conf/learner/mb_off.yaml documents each)."""

    lr: float = 1e-3
    lr_final: float = 1e-5
    batch_size: int = 64
    pretrain_epochs: int = 200
    epochs: int = 200
    weight_decay: float = 0.0
    min_std: float = 0.05
    init: str = "pretrained"
    mix_isolation: bool = True

    def __post_init__(self) -> None:
        for name in ("lr", "min_std"):
            number(above=0)(f"learner.training.{name}", getattr(self, name))
        if not (isinstance(self.lr_final, int | float) and 0 <= self.lr_final <= self.lr):
            raise ValueError(f"learner.training.lr_final must be a number in [0, lr={self.lr}], got {self.lr_final!r}")
        number(0)("learner.training.weight_decay", self.weight_decay)
        for name, low in (("batch_size", 1), ("pretrain_epochs", 0), ("epochs", 0)):
            integer(low)(f"learner.training.{name}", getattr(self, name))
        boolean()("learner.training.mix_isolation", self.mix_isolation)
        if self.init not in ("pretrained", "previous"):
            raise ValueError(f"learner.training.init must be 'pretrained' or 'previous', got {self.init!r}")

    @staticmethod
    def from_config(cfg: Mapping) -> TrainingConfig:
        known_keys(cfg, set(TrainingConfig.__dataclass_fields__), "learner.training")
        return TrainingConfig(**dict(cfg))


def loss(pred: Predictor, x: torch.Tensor, y: torch.Tensor) -> float:
    """Mean squared error of `pred` on (x, y) in its standardised output units (NaN for no rows)."""
    if x.shape[0] == 0:
        return float("nan")
    with torch.no_grad():
        return float(((pred.standardized(x) - pred.y_norm.apply(y)) ** 2).mean())


def train(pred: Predictor, x: torch.Tensor, y: torch.Tensor, cfg: TrainingConfig, epochs: int,
          generator: torch.Generator, progress: bool = False, desc: str = "fit") -> list[float]:
    """Fit `pred` in place by Adam on minibatches; returns the loss before training, then after each epoch.

    The per-epoch value is the mean minibatch loss of that epoch (free to compute; it lags the end-of-epoch
    loss slightly). Standardisation is taken from (x, y) before training, keeping `pred`'s function.
    """
    n = x.shape[0]
    pred.restandardize(Standardizer.of(x, cfg.min_std), Standardizer.of(y, cfg.min_std))
    z_x, z_y = pred.x_norm.apply(x), pred.y_norm.apply(y)
    curve = [loss(pred, x, y)]
    opt = torch.optim.Adam(pred.net.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    schedule = torch.optim.lr_scheduler.CosineAnnealingLR(opt, T_max=max(epochs, 1), eta_min=cfg.lr_final)
    pred.net.requires_grad_(True)
    for _ in tqdm(range(epochs), desc=desc, disable=not progress, leave=False):
        order = torch.randperm(n, generator=generator)
        total = 0.0
        for start in range(0, n, cfg.batch_size):
            rows = order[start:start + cfg.batch_size]
            batch_loss = ((pred.net(z_x[rows]) - z_y[rows]) ** 2).mean()
            opt.zero_grad(set_to_none=True)
            batch_loss.backward()
            opt.step()
            total += batch_loss.item() * len(rows)
        schedule.step()
        curve.append(total / n)
    return curve
