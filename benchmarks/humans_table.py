"""Behaviour table of the human simulators: the oracle robot against each human on the first N fixed test
episodes. Per human: the human's mean speed, the minimum robot-human gap, human lane changes, the oracle's
test reward and merge-in-front rate (plus collisions, solver health and wall time).

    python benchmarks/humans_table.py --episodes 6 [--humans default,myopic] [override ...]

Writes benchmarks/results/humans.{json,txt}. Hydra overrides (e.g. planner.starts=[warm]) apply to every
trial. Runs the trials one after another on one thread (wall times include contention with anything else
running on the machine).
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

import pandas as pd
import torch
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from hri_bench.trial import run_trial

ROOT = Path(__file__).resolve().parents[1]
HUMANS = ("default", "obstructed_view", "lane_prediction", "myopic", "nonisotropic", "bounded_controls",
          "blindspot_protective", "panicking", "aggressive")
COLUMNS = ("mean_speed", "min_gap", "lane_changes", "test_reward", "merge_front_rate", "merge_behind_rate",
           "collisions", "offroad", "model_error", "human_unconverged_rate", "planner_unconverged_rate", "cpu_time",
           "wall_time")


def trial_config(human: str, episodes: int, overrides: list[str]) -> dict:
    """The resolved config of an oracle trial against `human` on the first `episodes` test episodes."""
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("config", overrides=["learner=oracle", f"human={human}", f"n_test_episodes={episodes}",
                                           f"cache_dir={ROOT / '.hri_cache'}", *overrides])  # compiled kernels kept
    return OmegaConf.to_container(cfg, resolve=True)


def row(human: str, episodes: int, overrides: list[str]) -> dict[str, float]:
    """One oracle trial against `human`: the table's measures."""
    cfg = trial_config(human, episodes, overrides)
    t, c = time.perf_counter(), time.process_time()
    res = run_trial(cfg)
    m, s = res.measures, res.summary
    return {
        "mean_speed": float(res.episodes.human[..., 2].mean()),
        "min_gap": float(m["min_gap"].min()),
        "lane_changes": float(m["human_lane_changes"].mean()),
        "test_reward": s["test_reward"], "merge_front_rate": s["merge_front_rate"],
        "merge_behind_rate": s["merge_behind_rate"], "collisions": s["collisions"], "offroad": s["offroad"],
        # the oracle's predicted first human control against the executed one: 0 where its model is exact
        "model_error": s["prediction_error"],
        "human_unconverged_rate": s.get("human_unconverged_rate", float("nan")),
        "planner_unconverged_rate": s.get("planner_unconverged_rate", float("nan")),
        "cpu_time": time.process_time() - c, "wall_time": time.perf_counter() - t,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--episodes", type=int, default=50, help="the first N fixed test episodes (N >= 1)")
    ap.add_argument("--humans", default=",".join(HUMANS), help="comma-separated human config names")
    ap.add_argument("--out", default=str(ROOT / "benchmarks/results/humans"), help="output path without suffix")
    ap.add_argument("--update", action="store_true", help="keep the other humans' rows of an existing table")
    ap.add_argument("overrides", nargs="*", help="Hydra overrides for every trial")
    args = ap.parse_args()
    if args.episodes < 1:
        ap.error(f"--episodes must be >= 1, got {args.episodes}")
    torch.set_num_threads(1)
    out = Path(args.out)
    rows = {}
    if args.update and out.with_suffix(".json").exists():
        old = json.loads(out.with_suffix(".json").read_text())
        if old["episodes"] != args.episodes or old["overrides"] != args.overrides:
            ap.error(f"--update: {out}.json has episodes={old['episodes']} overrides={old['overrides']}")
        rows = old["rows"]
    for human in args.humans.split(","):
        rows[human] = row(human, args.episodes, args.overrides)
        print(f"{human:22s} " + " ".join(f"{k}={v:.3f}" for k, v in rows[human].items()), flush=True)
        save(out, args, rows)  # after every human: an interrupted run resumes with --update
    text = save(out, args, rows)
    print("\n" + text)


def save(out: Path, args: argparse.Namespace, rows: dict[str, dict[str, float]]) -> str:
    """Write the table (txt, json) of the rows so far; returns the text."""
    order = [h for h in HUMANS if h in rows] + [h for h in rows if h not in HUMANS]
    table = pd.DataFrame(rows).T.loc[order, list(COLUMNS)]
    steps = trial_config("default", args.episodes, args.overrides)["scenario"]["episode_steps"]
    header = (f"oracle robot vs each human, first {args.episodes} fixed test episodes of {steps} steps; "
              f"overrides: {args.overrides or 'none'}\n"
              f"torch {torch.__version__} threads=1 python {platform.python_version()}\n"
              "mean_speed: human's mean speed over all steps; min_gap: smallest robot-human centre distance; "
              "lane_changes: human lane changes per episode; test_reward: oracle's mean cumulative reward; "
              "model_error: max |oracle's predicted - executed| first human control; "
              "cpu/wall_time in s (wall inflated by other jobs on the machine)\n")
    text = header + table.round(3).to_string()
    out.parent.mkdir(parents=True, exist_ok=True)
    out.with_suffix(".txt").write_text(text + "\n")
    out.with_suffix(".json").write_text(json.dumps({"episodes": args.episodes, "overrides": args.overrides,
                                                    "rows": rows}, indent=1))
    return text


if __name__ == "__main__":
    main()
