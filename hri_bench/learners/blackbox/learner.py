"""The common black-box learner: pre-train on isolation data, then rounds of collect -> fit; cached as a model dir.

Subclasses (mb_off, mb_on, mb_i, mb_n) say only how the interaction budget splits into rounds
(`budgets`) and what each round collects (`collect`). Every round's data is added to the training set,
and the network is fitted again on all of it (plus the isolation data, with `training.mix_isolation`),
starting from the pre-trained weights (`training.init: pretrained`, the default: every fit, of every
learner, is the same fine-tuning of the same pre-trained net, only the data differ) or from the previous
round's fit (`init: previous`). The saved directory holds:

- ``model.pt``        network weights, widths, history length, horizon and the standardisation statistics;
- ``curves.json``     training loss by epoch (``pretrain_loss``, ``fit<k>_loss`` for round k), the loss of
                      the model on each round's new data before fitting it (``new_data_loss``: covariate
                      shift), and the samples collected per round (``round_samples``);
- ``learned.json``    final training loss, number of training segments, interaction samples;
- ``interaction.npz`` the interaction data the final fit saw (executed steps only).
"""

from __future__ import annotations

import dataclasses
import json
from abc import abstractmethod
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import torch

from hri_bench.data.collect import generator
from hri_bench.data.dataset import Dataset
from hri_bench.learners.base import MODEL_SCHEMA, TrainedLearner, TrialSetup, write_json
from hri_bench.learners.blackbox.encoding import Encoding
from hri_bench.learners.blackbox.model import NetworkHumanModel
from hri_bench.learners.blackbox.network import Predictor, Standardizer
from hri_bench.learners.blackbox.training import TrainingConfig, loss, train
from hri_bench.planning.human_model import HumanModel
from hri_bench.robots import PlanningRobot, Robot
from hri_bench.validation import integer, known_keys


def _hidden(widths: object) -> list[int]:
    if not isinstance(widths, list | tuple) or not widths or not all(
            isinstance(w, int) and not isinstance(w, bool) and w >= 1 for w in widths):
        raise ValueError(f"learner.network.hidden must be a non-empty list of positive integers, got {widths!r}")
    return list(widths)


class BlackBoxLearner(TrainedLearner):
    """An MLP human model u_H = f(H_R, H_H, x_R, x_H, u_R), planned through by the trial's nested planner."""

    def __init__(self, cfg: Mapping, setup: TrialSetup) -> None:
        super().__init__(cfg, setup)
        net = cfg["network"]
        known_keys(net, {"hidden", "history"}, "learner.network")
        history = net["history"]
        integer(0)("learner.network.history", history)
        self.encoding = Encoding(history, setup.planner.cfg.horizon)
        self.hidden = _hidden(net["hidden"])
        self.training = TrainingConfig.from_config(cfg["training"])

    # ------------------------------------------------------------------ what subclasses decide
    @abstractmethod
    def budgets(self) -> list[int]:
        """Interaction steps collected in each round; they sum to n_samples."""

    @abstractmethod
    def collect(self, k: int, n: int, model: HumanModel) -> list[Dataset]:
        """Round k's new data, exactly n executed steps in all; `model` is the current network's human model."""

    # ------------------------------------------------------------------ data and training
    def isolation(self) -> Dataset:
        """The pre-training data: the human alone (cached, shared with every learner that pre-trains on it)."""
        s = self.setup
        n_iso = s.settings.data.isolation_samples
        return s.dataset("isolation", n_iso, lambda: s.collector.isolation(n_iso))

    def _generator(self, *tags: object) -> torch.Generator:
        return generator(self.setup.seed, "blackbox", *tags)

    def pretrain(self, x: torch.Tensor, y: torch.Tensor) -> tuple[Predictor, list[float]]:
        """A network drawn under the trial seed and fitted to the isolation pairs (untrained if there are none)."""
        pred = Predictor.initial(self.encoding, self.hidden, self._generator("init").initial_seed())
        if x.shape[0] == 0 or self.training.pretrain_epochs == 0:
            return pred, []
        pred.x_norm, pred.y_norm = Standardizer.of(x, self.training.min_std), Standardizer.of(y, self.training.min_std)
        curve = train(pred, x, y, self.training, self.training.pretrain_epochs, self._generator("pretrain"),
                      self.setup.progress, "pre-train epochs")
        return pred, curve

    def pretrain_spec(self) -> dict[str, Any]:
        """What determines the pre-trained network: the isolation data, the net, its pre-training, the seed.

        Not the learner's name, schedule or fine-tuning settings, so mb_off, mb_on, mb_i and mb_n trials of
        one seed (at any n_samples) share one cached pre-training (it is deterministic under the seed).
        """
        s = self.setup.settings
        fields = {k: v for k, v in dataclasses.asdict(self.training).items()
                  if k not in ("epochs", "init", "mix_isolation")}
        return {"schema": MODEL_SCHEMA, "scenario": s.scenario, "human": s.data_human.config, "data": s.data.config,
                "history": self.encoding.history, "horizon": self.encoding.horizon, "hidden": self.hidden,
                "pretraining": fields, "seed": s.seed}

    def pretrained(self, x: torch.Tensor, y: torch.Tensor) -> tuple[Predictor, list[float]]:
        """`pretrain(x, y)` through the cache (kind `pretrained`): built once, then loaded bit for bit."""
        def build(out: Path) -> None:
            pred, curve = self.pretrain(x, y)
            pred.save(out / "model.pt")
            write_json(out / "curve.json", {"pretrain_loss": curve})

        def load(path: Path) -> tuple[Predictor, list[float]]:
            return Predictor.load(path / "model.pt"), json.loads((path / "curve.json").read_text())["pretrain_loss"]

        return self.setup.cache.get_or_build("pretrained", self.pretrain_spec(), build, load=load)

    def train(self, out: Path) -> None:
        cfg = self.training
        iso = self.isolation()
        x, y = self.encoding.from_dataset(iso)
        pretrained, curve = self.pretrained(x, y)
        curves: dict[str, list[float]] = {"pretrain_loss": curve, "new_data_loss": [], "round_samples": []}
        pred, data = pretrained, []
        segments, final = x.shape[0], (curve or [float("nan")])[-1]
        for k, n in enumerate(self.budgets()):
            if n == 0:
                continue
            new = self.collect(k, n, NetworkHumanModel(pred))
            got = sum(len(d) for d in new)
            if got != n:
                raise RuntimeError(f"{self.cfg['name']}: round {k} collected {got} steps, its budget is {n}")
            curves["new_data_loss"].append(loss(pred, *self.encoding.from_datasets(new)))
            curves["round_samples"].append(float(n))
            data += new
            x, y = self.encoding.from_datasets(([iso] if cfg.mix_isolation else []) + data)
            if x.shape[0] == 0:  # too few steps for one T-step segment: nothing to fit yet
                continue
            pred = (pretrained if cfg.init == "pretrained" else pred).copy()
            curves[f"fit{k}_loss"] = fit = train(pred, x, y, cfg, cfg.epochs, self._generator("fit", k),
                                                 self.setup.progress, f"fit {k} epochs")
            segments, final = x.shape[0], (fit or [float("nan")])[-1]
        pred.save(out / "model.pt")
        write_json(out / "curves.json", curves)
        write_json(out / "learned.json", {"final_train_loss": final, "train_segments": float(segments),
                                          "interaction_samples": float(sum(len(d) for d in data))})
        if data:
            Dataset.concat(data).save(out / "interaction.npz")

    def load(self, path: Path) -> Robot:
        pred = Predictor.load(path / "model.pt")
        if pred.encoding != self.encoding or pred.hidden != self.hidden:
            raise ValueError(f"{path}: saved model has history {pred.encoding.history}, horizon {pred.encoding.horizon}, "
                             f"hidden {pred.hidden}; this trial wants {self.encoding.history}, "
                             f"{self.encoding.horizon}, {self.hidden}")
        return PlanningRobot(self.setup.planner, NetworkHumanModel(pred))
