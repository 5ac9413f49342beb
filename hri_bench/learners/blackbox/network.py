"""The black-box predictor: input encoding, standardisation with training-set statistics, and the MLP.

The paper's network: "three fully connected layers, each with 128 neurons and ReLU activations". Read
here as three hidden ReLU layers (sizes in `learner.network.hidden`) followed by a linear output layer
that gives the T x 2 human controls. float64 like the rest of the world (a small net on CPU).
"""

from __future__ import annotations

import copy
import pickle
from dataclasses import dataclass
from pathlib import Path

import torch
from torch import nn

from hri_bench.learners.blackbox.encoding import Encoding
from hri_bench.world.dynamics import DTYPE
from hri_bench.world.scenario import Situation


def mlp(inputs: int, hidden: list[int], outputs: int) -> nn.Sequential:
    """Fully connected ReLU layers of the given widths and a linear output layer (float64)."""
    layers: list[nn.Module] = []
    width = inputs
    for h in hidden:
        layers += [nn.Linear(width, h, dtype=DTYPE), nn.ReLU()]
        width = h
    layers.append(nn.Linear(width, outputs, dtype=DTYPE))
    return nn.Sequential(*layers)


@dataclass
class Standardizer:
    """z = (x - mean) / std per column; std floored at `min_std` so inputs the data never varied (the robot's
    steering in isolation and off-policy data) map to moderate values instead of blowing up."""

    mean: torch.Tensor
    std: torch.Tensor

    @staticmethod
    def identity(size: int) -> Standardizer:
        return Standardizer(torch.zeros(size, dtype=DTYPE), torch.ones(size, dtype=DTYPE))

    @staticmethod
    def of(x: torch.Tensor, min_std: float) -> Standardizer:
        """Statistics of the rows of x (N, D)."""
        if x.shape[0] == 0:
            raise ValueError("black-box model: no training segments to standardise (dataset too short for T steps)")
        std = x.std(dim=0, unbiased=False) if x.shape[0] > 1 else torch.zeros(x.shape[1], dtype=x.dtype)
        return Standardizer(x.mean(dim=0), std.clamp(min=min_std))

    def apply(self, x: torch.Tensor) -> torch.Tensor:
        return (x - self.mean) / self.std

    def invert(self, z: torch.Tensor) -> torch.Tensor:
        return z * self.std + self.mean


class Predictor:
    """u_H = f(H_R, H_H, x_R, x_H, u_R): raw inputs -> standardise -> MLP -> de-standardise -> (B, T, 2)."""

    def __init__(self, encoding: Encoding, hidden: list[int], net: nn.Sequential | None = None,
                 x_norm: Standardizer | None = None, y_norm: Standardizer | None = None) -> None:
        self.encoding, self.hidden = encoding, list(hidden)
        self.net = net if net is not None else mlp(encoding.size, self.hidden, encoding.output_size)
        self.x_norm = x_norm or Standardizer.identity(encoding.size)
        self.y_norm = y_norm or Standardizer.identity(encoding.output_size)

    @staticmethod
    def initial(encoding: Encoding, hidden: list[int], seed: int) -> Predictor:
        """A freshly initialised network (PyTorch's default init) drawn under `seed`, global RNG untouched."""
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(seed)
            return Predictor(encoding, hidden)

    # ------------------------------------------------------------------ prediction
    def standardized(self, x: torch.Tensor) -> torch.Tensor:
        """Network output in standardised units for raw inputs x (N, D) (what the training loss compares)."""
        return self.net(self.x_norm.apply(x))

    def raw(self, x: torch.Tensor) -> torch.Tensor:
        """Predicted human controls (N, 2T) in raw units for raw inputs x (N, D)."""
        return self.y_norm.invert(self.standardized(x))

    def __call__(self, sit: Situation, u_R: torch.Tensor) -> torch.Tensor:
        """Predicted human plans (B, T, 2) for situations `sit` under robot plans u_R (B, T, 2)."""
        out = self.raw(self.encoding.from_situation(sit, u_R))
        return out.view(-1, self.encoding.horizon, 2)

    # ------------------------------------------------------------------ statistics
    def restandardize(self, x_norm: Standardizer, y_norm: Standardizer) -> None:
        """Switch to new statistics *without changing the function*: the first and last layers absorb the
        change, so a fit on new data starts exactly from the network it was given."""
        first, last = self.net[0], self.net[-1]
        old_x, old_y = self.x_norm, self.y_norm
        with torch.no_grad():
            ratio = x_norm.std / old_x.std
            first.bias += first.weight @ ((x_norm.mean - old_x.mean) / old_x.std)
            first.weight *= ratio[None, :]
            last.weight *= (old_y.std / y_norm.std)[:, None]
            last.bias.copy_((last.bias * old_y.std + old_y.mean - y_norm.mean) / y_norm.std)
        self.x_norm, self.y_norm = x_norm, y_norm

    def copy(self) -> Predictor:
        return copy.deepcopy(self)

    def frozen(self) -> Predictor:
        """A copy for planning: parameters need no gradient (the planner differentiates in u_R only)."""
        p = self.copy()
        p.net.requires_grad_(False)
        return p

    # ------------------------------------------------------------------ files
    def save(self, path: Path) -> None:
        torch.save({
            "state": self.net.state_dict(), "hidden": self.hidden, "history": self.encoding.history,
            "horizon": self.encoding.horizon, "x_mean": self.x_norm.mean, "x_std": self.x_norm.std,
            "y_mean": self.y_norm.mean, "y_std": self.y_norm.std,
        }, path)

    @staticmethod
    def load(path: Path) -> Predictor:
        """A predictor saved by `save`; a missing or foreign file raises ValueError naming it."""
        try:
            d = torch.load(path, weights_only=True)
            p = Predictor(Encoding(int(d["history"]), int(d["horizon"])), [int(h) for h in d["hidden"]],
                          x_norm=Standardizer(d["x_mean"], d["x_std"]), y_norm=Standardizer(d["y_mean"], d["y_std"]))
            p.net.load_state_dict(d["state"])
        except (OSError, RuntimeError, KeyError, TypeError, ValueError, EOFError, pickle.UnpicklingError) as e:
            raise ValueError(f"{path}: not a saved black-box model ({type(e).__name__}: {e})") from None
        return p
