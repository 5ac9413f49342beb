"""IRL parameter recovery from data of the default human: learned vs true weights, prediction, identifiability.

For each training set (isolation only; isolation + n off-policy steps; off-policy only) the tom learner's fit
is run (pre-train on isolation, then the union, hri_bench/learners/tom/learner.py), and reported are:

- learned shape weights next to the true ones, both normalised to the reference weight (progress = prior
  mean): best responses depend only on the direction of the weights; the rationality (overall scale) is
  the max-ent noise level, not a property of the simulated human, which is deterministic;
- prediction errors on held-out data (isolation and off-policy, other seeds): best responses under learned,
  true and prior-mean weights against the human's executed actions, the first action and all T (the human
  replans every step, so even the true weights miss the later ones);
- identifiability: eigenvalues and eigenvectors of the negative Hessian of the log-likelihood (no prior) at
  the optimum in phi = (log rationality, free shape weights), and the Laplace posterior std of each shape
  weight. A zero eigenvalue means the data say nothing along its eigenvector.

    python benchmarks/irl_recovery.py [--iso 1000] [--sizes 0 200 1000] [--held-out 500] [override ...]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import torch
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from hri_bench.irl import FeatureDerivatives, FitResult, LaplaceObjective, cut_segments, fit_weights
from hri_bench.irl.predict import prediction_error
from hri_bench.learners.tom import ToM
from hri_bench.learners.tom.model import tom_reward
from hri_bench.trial import build_setup
from hri_bench.world.dynamics import DTYPE

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"


def save_section(name: str, data: dict, report: str) -> None:
    """Store `data` and its printed `report` under `name` in results/irl.json; irl.txt holds every report."""
    RESULTS.mkdir(exist_ok=True)
    path = RESULTS / "irl.json"
    sections = json.loads(path.read_text()) if path.exists() else {}
    sections[name] = {"data": data, "report": report}
    path.write_text(json.dumps(sections, indent=1, sort_keys=True))
    order = sorted(sections, key=lambda k: (k != "recovery", k))
    (RESULTS / "irl.txt").write_text("\n\n".join(sections[k]["report"].rstrip() for k in order) + "\n")


def make_learner(overrides: list[str]) -> ToM:
    """A tom learner on the composed trial config (no cache: the script collects its own data)."""
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = OmegaConf.to_container(compose("config", overrides=["learner=tom", "cache_dir=null", *overrides]),
                                     resolve=True)
    setup = build_setup(cfg)
    return ToM(cfg["learner"], setup)


def fit(learner: ToM, d_iso: FeatureDerivatives, d_off: FeatureDerivatives | None) -> tuple[FitResult, float]:
    """The learner's two-stage fit (isolation, then the union warm-started) and its CPU time."""
    st = learner.settings
    t = time.process_time()
    pre = fit_weights(LaplaceObjective(d_iso, st.hessian_reg), st.prior, st.prior.mean, st.optimiser)
    if d_off is None:
        return pre, time.process_time() - t
    data = FeatureDerivatives.concat([d_iso, d_off]) if len(d_iso) else d_off
    r = fit_weights(LaplaceObjective(data, st.hessian_reg), st.prior, pre.theta, st.optimiser)
    return r, time.process_time() - t


def identifiability(r: FitResult, prior_std: torch.Tensor, ref: int) -> dict:
    """Eigen-decomposition of -Hessian of the log-likelihood in phi, and Laplace posterior stds of the shape."""
    h = -r.likelihood_hessian_phi
    lam, vec = torch.linalg.eigh(0.5 * (h + h.T))
    prec = h + torch.diag(torch.where(torch.arange(len(h)) == ref, torch.zeros_like(prior_std), prior_std**-2.0))
    post_std = torch.sqrt(torch.diagonal(torch.linalg.pinv(prec)))
    names = ["log_rationality" if i == ref else n for i, n in enumerate(r.names)]
    return {"coordinates": names, "eigenvalues": lam.tolist(), "eigenvectors": vec.T.tolist(),
            "posterior_std": {n: float(s) for n, s in zip(names, post_std, strict=True)}}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--iso", type=int, default=None, help="isolation steps (default: data.isolation.n_samples)")
    ap.add_argument("--sizes", type=int, nargs="+", default=[0, 200, 1000], help="off-policy steps with isolation")
    ap.add_argument("--held-out", type=int, default=500)
    ap.add_argument("--no-save", action="store_true")
    ap.add_argument("overrides", nargs="*")
    args = ap.parse_args()
    torch.set_num_threads(1)
    learner = make_learner(args.overrides)
    s, st = learner.setup, learner.settings
    n_iso = args.iso if args.iso is not None else s.settings.data.isolation_samples
    T, names, ref = s.planner.cfg.horizon, st.prior.names, st.prior.ref
    c = s.collector
    t0 = time.process_time()
    iso, off = c.isolation(n_iso), c.off_policy(max(args.sizes))
    held = {"isolation": c.isolation(args.held_out, tag="held_out"),
            "off_policy": c.off_policy(args.held_out, tag="held_out")}
    t_collect = time.process_time() - t0
    reward = tom_reward(s.scenario, dict(zip(names, st.prior.mean.tolist(), strict=True)))
    true_w = s.human.reward
    true_theta = torch.tensor([true_w.theta[true_w.names.index(n)] for n in names], dtype=DTYPE)
    true_shape = true_theta * st.prior.mean[ref] / true_theta[ref]
    held_seg = {k: cut_segments(v, T, st.stride) for k, v in held.items()}
    d_iso = learner.derivatives(iso)
    train_sets: list[tuple[str, FeatureDerivatives, FeatureDerivatives | None, int]] = []
    for n in args.sizes:
        d_off = learner.derivatives(off.take(n)) if n > 0 else None
        train_sets.append((f"isolation {n_iso} + off-policy {n}", d_iso, d_off, n))
    n_max = max(args.sizes)
    train_sets.append((f"off-policy {n_max} only", FeatureDerivatives.empty(names, 2 * T, DTYPE),
                       learner.derivatives(off), n_max))

    def errors(theta: torch.Tensor) -> dict:
        return {k: prediction_error(reward, seg, theta, s.planner.cfg.inner_tol, s.planner.cfg.inner_max_iter).as_dict()
                for k, seg in held_seg.items()}

    reference = {"true": errors(true_theta), "prior": errors(st.prior.mean)}
    rows = []
    for label, di, do, n in train_sets:
        r, t_fit = fit(learner, di, do)
        rows.append({"data": label, "off_policy": n, "segments": r.segments, "weights": r.weights(),
                     "rationality": r.rationality, "iterations": r.iterations, "converged": r.converged,
                     "fit_cpu_s": t_fit, "prediction": errors(r.theta),
                     "identifiability": identifiability(r, st.prior.std, ref)})
    prior_std = {n: float(v) for i, (n, v) in enumerate(zip(names, st.prior.std, strict=True)) if i != ref}
    config = {"n_isolation": n_iso, "sizes": args.sizes, "held_out": args.held_out, "overrides": args.overrides,
              "prior_mean": dict(zip(names, st.prior.mean.tolist(), strict=True)), "prior_std": prior_std,
              "reference": names[ref], "hessian_reg": st.hessian_reg, "stride": st.stride}
    data = {"config": config, "true_shape": dict(zip(names, true_shape.tolist(), strict=True)),
            "true_weights": dict(zip(names, true_theta.tolist(), strict=True)), "reference_errors": reference,
            "fits": rows, "collect_cpu_s": t_collect, "torch_threads": torch.get_num_threads()}
    report = render(data, names, ref)
    print(report)
    if not args.no_save:
        save_section("recovery", data, report)


def render(data: dict, names: tuple[str, ...], ref: int) -> str:
    out = ["IRL parameter recovery (benchmarks/irl_recovery.py): data of the default human, one torch thread",
           f"config: {data['config']}",
           "",
           "Shape weights (reference weight progress = prior mean; best responses depend only on the direction):",
           f"{'data':<34}" + "".join(f"{n:>10}" for n in names) + f"{'ration.':>10}{'iters':>6}{'fit CPU s':>10}",
           f"{'true (normalised)':<34}" + "".join(f"{data['true_shape'][n]:>10.3f}" for n in names),
           f"{'prior mean':<34}" + "".join(f"{data['config']['prior_mean'][n]:>10.3f}" for n in names)]
    for r in data["fits"]:
        out.append(f"{r['data']:<34}" + "".join(f"{r['weights'][n]:>10.3f}" for n in names)
                   + f"{r['rationality']:>10.1f}{r['iterations']:>6}{r['fit_cpu_s']:>10.3f}")
    out += ["", "Prediction error on held-out data: RMS over segments of the (a, omega) error of the best response,",
            "first action / all T actions (converged fraction of the best responses):",
            f"{'weights':<34}{'isolation first':>16}{'isolation T':>12}{'off-pol. first':>16}{'off-pol. T':>12}"]

    def line(label: str, e: dict) -> str:
        i, o = e["isolation"], e["off_policy"]
        return (f"{label:<34}{i['first_action_rmse']:>16.4f}{i['plan_rmse']:>12.4f}{o['first_action_rmse']:>16.4f}"
                f"{o['plan_rmse']:>12.4f}   ({min(i['converged'], o['converged']):.2f})")

    out.append(line("true", data["reference_errors"]["true"]))
    out.append(line("prior mean", data["reference_errors"]["prior"]))
    for r in data["fits"]:
        out.append(line(f"learned: {r['data']}", r["prediction"]))
    out += ["", "Identifiability: eigenvalues of -d2 logL / d phi2 at the optimum (phi = log rationality, free shape",
            "weights), the eigenvector of the smallest, and the Laplace posterior std of each coordinate:"]
    for r in data["fits"]:
        idf = r["identifiability"]
        coords = idf["coordinates"]
        lam = ", ".join(f"{v + 0.0:.3g}" for v in idf["eigenvalues"])  # + 0.0: no "-0"
        vec = ", ".join(f"{c}={v:+.2f}" for c, v in zip(coords, idf["eigenvectors"][0], strict=True) if abs(v) >= 0.05)
        std = ", ".join(f"{c}={v:.3g}" for c, v in idf["posterior_std"].items())
        out += [f"{r['data']}:", f"  eigenvalues [{lam}]", f"  weakest direction: {vec}", f"  posterior std: {std}"]
    out.append(f"\ncollection CPU {data['collect_cpu_s']:.1f} s")
    return "\n".join(out)


if __name__ == "__main__":
    main()
