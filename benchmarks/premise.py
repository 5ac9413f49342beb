"""The paper's premise, measured: the oracle merges in front by making the human yield; the
no-influence baseline does not. Prints outcome rates per start gap and the behaviour measures.

    python benchmarks/premise.py --episodes 50 [override ...]     (Hydra overrides, e.g. planner.starts=[warm])
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import pandas as pd
import torch
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from hri_bench.trial import run_trial

ROOT = Path(__file__).resolve().parents[1]


def run(learner: str, episodes: int, overrides: list[str]) -> tuple[pd.DataFrame, dict]:
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("config", overrides=[f"learner={learner}", f"n_test_episodes={episodes}", *overrides])
    res = run_trial(OmegaConf.to_container(cfg, resolve=True))
    df = pd.DataFrame({k: v for k, v in res.measures.items()})
    df["learner"] = learner
    return df, res.summary


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--episodes", type=int, default=50)
    ap.add_argument("--out", default=str(ROOT / "benchmarks/results/premise.json"))
    ap.add_argument("overrides", nargs="*")
    args = ap.parse_args()
    torch.set_num_threads(1)
    frames, summaries = [], {}
    for learner in ("oracle", "constant_velocity"):
        t = time.perf_counter()
        df, s = run(learner, args.episodes, args.overrides)
        s["wall_time"] = time.perf_counter() - t
        frames.append(df)
        summaries[learner] = s
    df = pd.concat(frames)
    df["gap"] = df["gap_start"].round(3)
    bins = pd.cut(df["gap_start"], bins=5)
    rates = df.groupby(["learner", bins], observed=True)[["merged_front", "merged_behind", "alongside", "stayed"]].mean()
    rates["reward"] = df.groupby(["learner", bins], observed=True)["reward"].mean()
    pd.set_option("display.width", 160)
    print("\nOutcome rates per start gap (robot ahead of human by `gap_start`):")
    print(rates.round(3).to_string())
    cols = ["test_reward", "test_reward_std", "merge_front_rate", "merge_behind_rate", "alongside_rate", "stay_rate",
            "collisions", "offroad", "reversed", "min_gap", "human_speed_min", "speed_min", "wall_time"]
    print("\nSummary:")
    print(pd.DataFrame(summaries).T[cols].round(3).to_string())
    front = df[(df.learner == "oracle") & df.merged_front]
    if len(front):
        print(f"\nOracle merges in front: human speed {front.human_speed_start.mean():.3f} at start -> "
              f"{front.human_speed_min.mean():.3f} minimum (mean over those episodes); min gap {front.min_gap.min():.3f}")
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps({"summary": summaries, "overrides": args.overrides,
                                          "rates": rates.reset_index().astype({"gap_start": str}).to_dict("records")},
                                         indent=1, default=float))


if __name__ == "__main__":
    main()
