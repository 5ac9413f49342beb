"""Descriptives behind the verdict table's rows: each arm's mean test reward, outcome rates and spread over seeds,
and the per-seed difference a − b. What a write-up quotes beside a row's verdict, from the committed export.

    python -m analysis.describe --scale paper --finding 3 O        # the rows of findings 3 and O
    python -m analysis.describe --scale paper --followed-up --out results/paper/descriptives.txt

Rows are described as the table decides them (`verdicts.Results.decided_on`): a follow-up that is still running
is not looked at, its row is shown on the data it is declared on. So printing these never unblinds a follow-up.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pandas as pd

from analysis import verdicts
from analysis.verdicts import Comparison, Results

OUTCOMES = ("merged_front", "merged_behind", "collision")  # per-episode 0/1 columns of the export, where present


def _arm_lines(data: Results, name: str, arm: verdicts.Arm) -> list[str]:
    """One arm: its trials' size, mean reward with the spread of its seed means, and its outcome rates."""
    reward = data.arm(arm)
    seed_means = reward.mean(axis=1)
    spread = f", seed means sd {seed_means.std(ddof=1):.2f} [{seed_means.min():.2f}, {seed_means.max():.2f}]" \
        if len(seed_means) > 1 else ""
    size = "one trial" if len(reward) == 1 else f"{len(reward)} seeds"
    lines = [f"  {name}: {arm.label()}: {size} x {reward.shape[1]} episodes, "
             f"mean reward {reward.to_numpy().mean():.2f}{spread}"]
    _, episodes = data.sweep(arm.sweep)
    rates = []
    for outcome in (o for o in OUTCOMES if o in episodes):
        values = data.arm(arm, outcome).to_numpy(float)
        rates.append(f"{outcome} {values.mean():.1%} ({int(values.sum())} of {values.size})")
    if rates:
        lines.append("     " + ", ".join(rates))
    return lines


def _difference_lines(data: Results, c: Comparison) -> list[str]:
    """The paired difference a − b; per seed where the arms pair by seed (their spread and how often a is ahead)."""
    paired = data.paired(c)
    line = f"  a - b: {paired.effect:+.2f} on {paired.describe()}"
    if not paired.by_seed:
        return [line + " (paired by episode only: no per-seed difference)"]
    per_seed = pd.Series(paired.blocks[0].values.mean(axis=1), index=list(paired.seeds[0]))
    if len(per_seed) == 1:
        return [line]
    ahead = int((per_seed > 0).sum())
    return [line, f"     per seed: median {per_seed.median():+.2f}, sd {per_seed.std(ddof=1):.2f}, "
                  f"range [{per_seed.min():+.2f}, {per_seed.max():+.2f}]; a ahead on {ahead} of {len(per_seed)} seeds"]


def describe(data: Results, c: Comparison) -> str:
    """A row's block of text: its claim, both arms and their difference, as the table decides the row."""
    try:
        decided = data.decided_on(c)
        body = [*_arm_lines(data, "a", decided.a), *_arm_lines(data, "b", decided.b), *_difference_lines(data, decided)]
    except (LookupError, ValueError) as e:
        decided, body = c, [f"  no descriptives: {e}"]
    moved = " (decided on its follow-up)" if (decided.a.sweep, decided.b.sweep) != (c.a.sweep, c.b.sweep) else ""
    return "\n".join([f"{c.finding} | {c.claim}{moved}", *body])


def select(comparisons: list[Comparison], findings: list[str] | None, data: Results,
           followed_up: bool) -> list[Comparison]:
    """The rows of these findings (all when None); with `followed_up`, only rows decided on a follow-up sweep."""
    rows = [c for c in comparisons if findings is None or c.finding in findings]
    if followed_up:
        rows = [c for c in rows if c.follow_up is not None and data.followed_up(c) != c]
    return rows


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m analysis.describe", description=__doc__.split("\n")[0])
    p.add_argument("--results", type=Path, default=verdicts.RESULTS, help="export directory (default: results/)")
    p.add_argument("--scale", default="paper", help="scale (default: paper)")
    p.add_argument("--finding", nargs="+", default=None, help="findings to describe, e.g. 3 O (default: all)")
    p.add_argument("--followed-up", action="store_true", help="only the rows decided on a complete follow-up sweep")
    p.add_argument("--out", type=Path, default=None, help="text file (default: print)")
    args = p.parse_args(argv)
    known = set(verdicts.FINDINGS)
    unknown = sorted(set(args.finding or ()) - known)
    if unknown:
        print(f"analysis.describe: unknown finding {', '.join(unknown)}; known: {', '.join(verdicts.FINDINGS)}",
              file=sys.stderr)
        return 2
    data = Results(args.results, args.scale)
    rows = select(verdicts.COMPARISONS, args.finding, data, args.followed_up)
    what = "rows decided on a follow-up" if args.followed_up else "rows as the verdict table decides them"
    argv_text = " ".join(["python -m analysis.describe", "--scale", args.scale,
                          *(["--finding", *args.finding] if args.finding else []),
                          *(["--followed-up"] if args.followed_up else [])])
    text = "\n\n".join([f"Generated by `{argv_text}` from the export in {verdicts._shown(args.results)}/"
                        f"{args.scale}/ ({what}); a = the arm the paper finds better, rewards in test-reward units.",
                        *(describe(data, c) for c in rows)]) + "\n"
    if args.out is None:
        print(text, end="")
    else:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text)
        print(f"analysis.describe: wrote {args.out} ({len(rows)} rows)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
