"""Black-box predictor: fit time per epoch and prediction error on held-out data of two distributions.

What is measured (one torch thread; CPU seconds by ``time.process_time``):

1. Fit time: CPU seconds per training epoch of the mb_* network (conf/learner/mb_off.yaml) on the
   isolation data plus off-policy data of the given size.
2. Prediction error: root mean squared error (raw units, over all T x 2 human controls) of three
   predictors on held-out data: the constant-velocity prediction (no influence), the network pre-trained on
   isolation data, and that network fitted on isolation + off-policy data (mb_off's model). Held-out sets:
   off-policy data (the training distribution of mb_off, other initial states) and idealized data (the
   robot planning with the true model: the merges the test episodes need).

Training data come through the trial's cache (``--cache``), so a second run does not recollect them.
Example: ``python benchmarks/bench_blackbox.py --n-off 500 --n-heldout 100``.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import torch
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from hri_bench.data.dataset import Dataset
from hri_bench.learners.base import TrialSetup
from hri_bench.learners.blackbox import train
from hri_bench.registry import LEARNERS
from hri_bench.trial import build_setup

ROOT = Path(__file__).resolve().parents[1]


def rmse(pred: torch.Tensor, target: torch.Tensor) -> float:
    return float(((pred - target) ** 2).mean().sqrt())


def constant_velocity(setup: TrialSetup, ds: Dataset) -> torch.Tensor:
    """The no-influence prediction for every segment start of ds: the human keeps speed and heading."""
    T = setup.planner.cfg.horizon
    rows = ds.segment_starts(T)
    x_H = torch.as_tensor(ds.x_H[rows])
    return setup.scenario.dynamics.constant_velocity_controls(x_H, T).reshape(len(rows), -1)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n-off", type=int, default=500, help="off-policy training steps")
    ap.add_argument("--n-heldout", type=int, default=100, help="steps of each held-out set")
    ap.add_argument("--epochs", type=int, default=None, help="fit epochs (default: the config's)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--cache", default="/tmp/bb_bench_cache")
    ap.add_argument("--out", default=None, help="also write the results as JSON here")
    args = ap.parse_args()
    torch.set_num_threads(1)
    overrides = ["learner=mb_off", f"n_samples={args.n_off}", f"seed={args.seed}", f"cache_dir={args.cache}"]
    if args.epochs is not None:
        overrides.append(f"learner.training.epochs={args.epochs}")
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = OmegaConf.to_container(compose("config", overrides=overrides), resolve=True)
    setup = build_setup(cfg)
    learner = LEARNERS.get("mb_off")(cfg["learner"], setup)
    enc, tcfg = learner.encoding, learner.training

    iso = learner.isolation()
    off = setup.dataset("off_policy", args.n_off, lambda: setup.collector.off_policy(args.n_off))  # mb_off's data
    x_iso, y_iso = enc.from_dataset(iso)
    pretrained, _ = learner.pretrain(x_iso, y_iso)
    x, y = enc.from_datasets([iso, off])
    fitted = pretrained.copy()
    t0 = time.process_time()
    curve = train(fitted, x, y, tcfg, tcfg.epochs, torch.Generator().manual_seed(args.seed))
    per_epoch = (time.process_time() - t0) / max(tcfg.epochs, 1)

    col = setup.collector
    heldout = {"off_policy": col.off_policy(args.n_heldout, tag="bench-heldout"),
               "idealized": col.idealized(args.n_heldout, tag="bench-heldout")}
    errors: dict[str, dict[str, float]] = {}
    for name, ds in heldout.items():
        xh, yh = enc.from_dataset(ds)
        preds: dict[str, torch.Tensor] = {"constant_velocity": constant_velocity(setup, ds)}
        for label, p in (("pretrained", pretrained), ("mb_off", fitted)):
            with torch.no_grad():
                preds[label] = p.raw(xh)
        errors[name] = {label: rmse(p, yh) for label, p in preds.items()}

    result = {"train_segments": int(x.shape[0]), "epochs": tcfg.epochs, "cpu_s_per_epoch": per_epoch,
              "final_train_loss": curve[-1], "rmse": errors}
    print(f"fit: {x.shape[0]} segments, {per_epoch * 1e3:.0f} ms CPU per epoch, final loss {curve[-1]:.4f}")
    for name, e in errors.items():
        print(f"held-out {name:10s} RMSE: " + ", ".join(f"{k} {v:.4f}" for k, v in e.items()))
    if args.out:
        Path(args.out).write_text(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
