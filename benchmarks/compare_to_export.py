"""Same config, same numbers? Compare the trials of an MLflow store with the committed export's trials of the same
learner, human, n_samples and seed, episode by episode (for a refactor's before/after: rerun a few of the
export's trials on the new code into a fresh store and cache, then run this).

    python benchmarks/compare_to_export.py --store sqlite:////tmp/after/mlflow.db --sweep s0 [--scale paper]

Prints, per trial, test_reward before (export) and after (store), the largest per-episode reward difference and
whether every episode's outcome (merged in front) is the same. The export keeps 10 significant digits
(analysis/export.py FLOAT_FORMAT), so differences below ~1e-7 are its rounding.
"""

from __future__ import annotations

import argparse
import json
import sqlite3
import sys
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from analysis import export  # noqa: E402


def store_trials(uri: str) -> list[dict]:
    """Every trial run of a sqlite MLflow store: its tags, test_reward and per-episode table."""
    db = uri.removeprefix("sqlite:///")
    with sqlite3.connect(db) as c:
        runs = c.execute("SELECT run_uuid, artifact_uri FROM runs WHERE status = 'FINISHED'").fetchall()
        out = []
        for run, art in runs:
            tags = dict(c.execute("SELECT key, value FROM tags WHERE run_uuid = ?", (run,)).fetchall())
            if "trial_hash" not in tags:
                continue
            (reward,) = c.execute("SELECT value FROM metrics WHERE run_uuid = ? AND key = 'test_reward'",
                                  (run,)).fetchone()
            episodes = json.loads((Path(art.removeprefix("file://")) / "episodes.json").read_text())
            out.append({"tags": tags, "test_reward": reward, "episodes": episodes})
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--store", required=True, help="sqlite:////path/to/mlflow.db of the rerun trials")
    p.add_argument("--sweep", default="s0")
    p.add_argument("--scale", default="paper")
    p.add_argument("--results", type=Path, default=export.RESULTS)
    args = p.parse_args(argv)
    _, trials, episodes = export._read(export.sweep_dir(args.results, args.scale, args.sweep))
    for t in store_trials(args.store):
        tags = t["tags"]
        key = (tags.get("learner"), tags.get("human"), int(tags.get("n_samples", -1)), int(tags.get("seed", -1)))
        sel = trials[(trials["learner"] == key[0]) & (trials["human"] == key[1]) & (trials["n_samples"] == key[2])
                     & (trials["seed"] == key[3])]
        if sel.empty:
            print(f"{key}: not in the export of {args.sweep} ({args.scale})")
            continue
        before = episodes[episodes["trial_hash"] == sel["trial_hash"].iloc[0]].sort_values("episode")
        after = np.asarray(t["episodes"]["reward"])
        front = np.asarray(t["episodes"]["merged_front"], bool)
        same = bool((before["merged_front"].to_numpy().astype(bool) == front).all())
        print(f"{key[0]} | {key[1]} | n={key[2]} | seed={key[3]}: test_reward export "
              f"{float(sel['test_reward'].iloc[0]):.10g} store {t['test_reward']:.10g}; max |episode difference| "
              f"{np.abs(before['reward'].to_numpy() - after).max():.1e}; outcomes {'equal' if same else 'DIFFER'}")
    return 0


if __name__ == "__main__":
    pd.set_option("display.width", 200)
    sys.exit(main())
