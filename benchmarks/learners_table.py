"""Issue-3 acceptance table from an MLflow store: test reward and merge-in-front rate, mean ± std over seeds.

Run the trials first (any sweep into one store), e.g.
    python -m hri_bench -m learner=tom,mb_off,mb_on,mb_i n_samples=0,200,1000 seed=0,1,2 n_test_episodes=4 \
        tracking.uri=sqlite:////abs/path/mlflow.db
then: python benchmarks/learners_table.py --uri sqlite:////abs/path/mlflow.db --out benchmarks/results/learners
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import mlflow
import pandas as pd


def load(uri: str, experiment: str) -> pd.DataFrame:
    """FINISHED trial runs (not sweep parents), one row each."""
    mlflow.set_tracking_uri(uri)
    df = mlflow.search_runs(experiment_names=[experiment], filter_string="attributes.status = 'FINISHED'")
    df = df[df["tags.learner"].notna()]
    out = pd.DataFrame({
        "learner": df["tags.learner"], "human": df["tags.human"], "n_samples": df["tags.n_samples"].astype(int),
        "seed": df["tags.seed"].astype(int), "episodes": df["params.n_test_episodes"].astype(int),
        "test_reward": df["metrics.test_reward"], "merge_front_rate": df["metrics.merge_front_rate"],
        "collisions": df["metrics.collisions"], "wall_time": df["metrics.wall_time"], "fit_time": df["metrics.fit_time"],
        "start_time": df["start_time"],
    })
    # a trial run twice (e.g. under an older commit, whose config hash differs): its latest run counts
    out = out.sort_values("start_time").drop_duplicates(["learner", "human", "n_samples", "seed", "episodes"],
                                                        keep="last")
    return out.drop(columns="start_time").sort_values(["learner", "n_samples", "seed"])


def table(df: pd.DataFrame) -> pd.DataFrame:
    g = df.groupby(["human", "learner", "n_samples", "episodes"])
    t = g.agg(seeds=("seed", "nunique"), reward_mean=("test_reward", "mean"), reward_std=("test_reward", "std"),
              front_mean=("merge_front_rate", "mean"), front_std=("merge_front_rate", "std"),
              collisions=("collisions", "sum"), wall_mean=("wall_time", "mean"), wall_max=("wall_time", "max"))
    return t.reset_index()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--uri", required=True)
    ap.add_argument("--experiment", default="hri_bench")
    ap.add_argument("--out", type=Path, default=None, help="write <out>.txt / <out>.json")
    args = ap.parse_args()
    df = load(args.uri, args.experiment)
    t = table(df)
    pd.set_option("display.width", 200)
    text = t.to_string(index=False, float_format=lambda v: f"{v:.3f}")
    trials = df.to_string(index=False, float_format=lambda v: f"{v:.3f}")
    print(text)
    if args.out:
        args.out.with_suffix(".txt").write_text(f"{text}\n\nper trial:\n{trials}\n")
        args.out.with_suffix(".json").write_text(json.dumps({"table": t.to_dict("records"),
                                                             "trials": df.to_dict("records")}, indent=1))


if __name__ == "__main__":
    main()
