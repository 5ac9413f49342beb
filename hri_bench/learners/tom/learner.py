"""tom: IRL of the human's reward weights (CIOC), then nested planning against best responses under them.

Data: the shared isolation data set (pre-training) and the trial's n_samples of off-policy interaction
data, both from TrialSetup.dataset, so they are cached and the same as the black-box learners'.
Pre-training fits the isolation data alone; the final fit maximises the posterior of the *union* of
isolation and off-policy segments, warm-started from the pre-trained weights. The objective is concave
in theta, so the warm start only saves iterations; the union keeps the isolation evidence on lane
keeping, speed and walls instead of replacing it with the (smaller, interaction-heavy) off-policy set.

Saved: `weights.json` (shape weights the robot plans with, rationality, pre-trained weights),
`learned.json` (`weight.<feature>`, `pretrain.weight.<feature>`, `irl.*` scalars) and `curves.json`
(log posterior per segment by Newton iteration of each fit).
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from hri_bench.data.dataset import Dataset
from hri_bench.irl import (
    FeatureDerivatives,
    FitResult,
    IRLConfig,
    IRLError,
    LaplaceObjective,
    ShapePrior,
    cut_segments,
    feature_derivatives,
    fit_weights,
)
from hri_bench.learners.base import TrainedLearner, TrialSetup, write_json
from hri_bench.learners.tom.model import tom_model, tom_reward
from hri_bench.registry import register_learner
from hri_bench.robots import PlanningRobot, Robot
from hri_bench.validation import integer, known_keys, number
from hri_bench.world.dynamics import DTYPE
from hri_bench.world.scenario import Scenario

KEYS = {"name", "prior_mean", "prior_std", "reference", "hessian_reg", "segment_stride", "derivative_chunk",
        "optimiser"}


@dataclass(frozen=True)
class ToMSettings:
    """The `learner` config of tom, checked (conf/learner/tom.yaml documents each value)."""

    prior: ShapePrior
    hessian_reg: float
    stride: int
    chunk: int
    optimiser: IRLConfig

    @staticmethod
    def from_config(cfg: Mapping, scenario: Scenario) -> ToMSettings:
        known_keys(cfg, KEYS, "learner tom", IRLError)
        if not isinstance(cfg["prior_mean"], Mapping):
            raise IRLError(f"learner.prior_mean must be a mapping feature: number, got {cfg['prior_mean']!r}")
        mean = scenario.unbounded(dict(cfg["prior_mean"]))  # control -> effort where the scenario has no bounds
        try:
            names = tuple(tom_reward(scenario, mean).names)  # checks the feature names and values
            std = cfg["prior_std"]
            prior = ShapePrior.from_config(names, str(cfg["reference"]), mean,
                                           dict(std) if isinstance(std, Mapping) else std, DTYPE)
        except (IRLError, ValueError, TypeError) as e:
            raise IRLError(f"learner (tom) prior_mean / prior_std / reference: {e}") from None
        stride, chunk, reg = cfg["segment_stride"], cfg["derivative_chunk"], cfg["hessian_reg"]
        integer(1)("learner.segment_stride", stride)
        integer(1)("learner.derivative_chunk", chunk)
        number(0)("learner.hessian_reg", reg)
        opt = dict(cfg["optimiser"])
        known = set(IRLConfig.__dataclass_fields__)
        if set(opt) - known:
            raise IRLError(f"learner tom: unknown optimiser key(s) {sorted(set(opt) - known)}; "
                           f"known: {', '.join(sorted(known))}")
        try:
            optimiser = IRLConfig(**opt)
        except (IRLError, ValueError, TypeError) as e:
            raise IRLError(f"learner.optimiser: {e}") from None
        return ToMSettings(prior, float(reg), stride, chunk, optimiser)


@register_learner("tom")
class ToM(TrainedLearner):
    """Theory of mind: IRL of the weights (pre-trained on isolation data), best-response human model."""

    def __init__(self, cfg: Mapping, setup: TrialSetup) -> None:
        super().__init__(cfg, setup)
        self.settings = ToMSettings.from_config(cfg, setup.scenario)  # config errors before any data

    def spec(self) -> dict:
        """The trial's spec with the planner reduced to its horizon: the IRL uses nothing else of it (the
        planner's other settings act at test time, through `load`), so one fit serves every planner setting."""
        return {**self.setup.base_spec(), "planner": {"horizon": self.setup.planner.cfg.horizon}}

    def datasets(self) -> tuple[Dataset, Dataset | None]:
        """The shared isolation data and the trial's off-policy data (None without a budget)."""
        s = self.setup
        n_iso, n = s.settings.data.isolation_samples, s.n_samples
        iso = s.dataset("isolation", n_iso, lambda: s.collector.isolation(n_iso))
        off = s.dataset("off_policy", n, lambda: s.collector.off_policy(n)) if n > 0 else None
        return iso, off

    def derivatives(self, data: Dataset) -> FeatureDerivatives:
        """Feature derivatives of the planner-horizon segments of `data` (they do not depend on the weights)."""
        st, s = self.settings, self.setup
        reward = tom_reward(s.scenario, {n: float(v) for n, v in zip(st.prior.names, st.prior.mean, strict=True)})
        seg = cut_segments(data, s.planner.cfg.horizon, st.stride)
        return feature_derivatives(reward, seg, st.chunk, progress=s.progress)

    def fit_irl(self) -> tuple[FitResult, FitResult]:
        """Pre-trained fit (isolation) and final fit (isolation + off-policy)."""
        st = self.settings
        iso, off = self.datasets()
        d_iso = self.derivatives(iso)
        pre = fit_weights(LaplaceObjective(d_iso, st.hessian_reg), st.prior, st.prior.mean, st.optimiser)
        if off is None:
            return pre, pre
        union = FeatureDerivatives.concat([d_iso, self.derivatives(off)])
        return pre, fit_weights(LaplaceObjective(union, st.hessian_reg), st.prior, pre.theta, st.optimiser)

    def train(self, out: Path) -> None:
        pre, final = self.fit_irl()
        write_json(out / "weights.json", {"weights": final.weights(), "rationality": final.rationality,
                                          "pretrain_weights": pre.weights(), "pretrain_rationality": pre.rationality})
        learned = {f"weight.{k}": v for k, v in final.weights().items()}
        learned.update({f"pretrain.weight.{k}": v for k, v in pre.weights().items()})
        for tag, r in (("irl", final), ("pretrain", pre)):
            learned.update({f"{tag}.rationality": r.rationality, f"{tag}.segments": float(r.segments),
                            f"{tag}.iterations": float(r.iterations), f"{tag}.converged": float(r.converged)})
        write_json(out / "learned.json", learned)
        write_json(out / "curves.json", {"irl_pretrain_objective": _per_segment(pre),
                                         "irl_objective": _per_segment(final)})

    def load(self, path: Path) -> Robot:
        weights = json.loads((path / "weights.json").read_text())["weights"]
        return PlanningRobot(self.setup.planner, tom_model(self.setup.scenario, self.setup.planner, weights))


def _per_segment(r: FitResult) -> list[float]:
    """The log posterior by iteration, per segment (comparable across data sizes)."""
    return [v / max(r.segments, 1) for v in r.objective]

