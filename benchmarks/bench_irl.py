"""CPU time of the tom learner's IRL per 1,000 samples, one torch thread: the feature-derivative
precomputation and the Newton fit separately, on data of the default human.

Timed (``time.process_time``, median of ``--repeats``), for each size n in ``--sizes``:

- derivatives: cutting T-step segments of n executed steps and the batched autograd gradients and Hessians
  of every feature (hri_bench/irl/derivatives.py), for isolation and off-policy data;
- fit: Newton on the log posterior of the n off-policy segments alone, from the prior mean, and the
  learner's two-stage fit (pre-train on the isolation data, then the union warm-started);
- the learner's IRL in total for a trial with n_samples = n (derivatives of both sets + both fits).

Data collection is not timed (it is the simulator's cost, shared with every learner).

    python benchmarks/bench_irl.py [--sizes 1000] [--repeats 3] [override ...]
"""

from __future__ import annotations

import argparse
import platform
import statistics
import time
from collections.abc import Callable

import torch
from irl_recovery import make_learner, save_section

from hri_bench.irl import FeatureDerivatives, LaplaceObjective, fit_weights


def cpu(fn: Callable[[], object], repeats: int) -> tuple[float, object]:
    """Median CPU seconds of fn() over `repeats` calls, and the last result."""
    times, out = [], None
    for _ in range(repeats):
        t = time.process_time()
        out = fn()
        times.append(time.process_time() - t)
    return statistics.median(times), out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", type=int, nargs="+", default=[1000])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--no-save", action="store_true")
    ap.add_argument("overrides", nargs="*")
    args = ap.parse_args()
    torch.set_num_threads(1)
    learner = make_learner(args.overrides)
    st, c = learner.settings, learner.setup.collector
    rows = []
    for n in args.sizes:
        iso, off = c.isolation(n, tag="bench"), c.off_policy(n, tag="bench")
        t_iso, d_iso = cpu(lambda iso=iso: learner.derivatives(iso), args.repeats)
        t_off, d_off = cpu(lambda off=off: learner.derivatives(off), args.repeats)

        def fit_off(d_off: FeatureDerivatives = d_off):
            return fit_weights(LaplaceObjective(d_off, st.hessian_reg), st.prior, st.prior.mean, st.optimiser)

        def two_stage(d_iso: FeatureDerivatives = d_iso, d_off: FeatureDerivatives = d_off):
            pre = fit_weights(LaplaceObjective(d_iso, st.hessian_reg), st.prior, st.prior.mean, st.optimiser)
            union = FeatureDerivatives.concat([d_iso, d_off])
            return fit_weights(LaplaceObjective(union, st.hessian_reg), st.prior, pre.theta, st.optimiser)

        t_fit_off, r_off = cpu(fit_off, args.repeats)
        t_two, r_two = cpu(two_stage, args.repeats)
        rows.append({"n": n, "segments_isolation": len(d_iso), "segments_off_policy": len(d_off),
                     "derivatives_isolation_s": t_iso, "derivatives_off_policy_s": t_off,
                     "fit_off_policy_s": t_fit_off, "fit_off_policy_iterations": r_off.iterations,
                     "fit_two_stage_s": t_two, "fit_two_stage_iterations": r_two.iterations,
                     "learner_irl_total_s": t_iso + t_off + t_two})
    data = {"rows": rows, "repeats": args.repeats, "overrides": args.overrides, "torch": torch.__version__,
            "threads": torch.get_num_threads(), "python": platform.python_version()}
    out = ["IRL fit time (benchmarks/bench_irl.py): CPU seconds, one torch thread, median of "
           f"{args.repeats}; torch {torch.__version__}",
           f"{'n':>6}{'segments':>10}{'deriv. iso':>12}{'deriv. off':>12}{'fit off':>10}{'(iters)':>8}"
           f"{'fit 2-stage':>13}{'(iters)':>8}{'tom IRL total':>15}{'per 1000 samples':>18}"]
    for r in rows:
        out.append(f"{r['n']:>6}{r['segments_off_policy']:>10}{r['derivatives_isolation_s']:>12.3f}"
                   f"{r['derivatives_off_policy_s']:>12.3f}{r['fit_off_policy_s']:>10.3f}{r['fit_off_policy_iterations']:>8}"
                   f"{r['fit_two_stage_s']:>13.3f}{r['fit_two_stage_iterations']:>8}{r['learner_irl_total_s']:>15.3f}"
                   f"{1000 * r['learner_irl_total_s'] / (2 * r['n']):>18.3f}")
    out.append("  deriv. = segments + feature gradients/Hessians of n steps; fit off = Newton on n off-policy steps from "
               "the prior; fit 2-stage = pre-train on n isolation steps, then the union; tom IRL total = both "
               "derivatives + 2-stage fit (a trial with n_samples = n and n isolation steps); per 1000 samples = "
               "total / (2n / 1000)")
    report = "\n".join(out)
    print(report)
    if not args.no_save:
        save_section("timing", data, report)


if __name__ == "__main__":
    main()
