"""How many seeds and test episodes a comparison needs, from pilot runs (the variance components of its paired
differences, analysis.stats.components), for the verdict's t-test at a target power.

The mean difference of a seed-paired design of S seeds and E episodes has variance
sigma_seed^2/S + sigma_episode^2/E + sigma_residual^2/(S E) with Satterthwaite's df (Components.standard_error).
Power is that of the test the verdict uses (analysis.stats.decide) under a true difference `effect`, from the
noncentral t (scipy.stats.nct):
  superiority     P(two-sided test rejects 0 in the paper's direction) at difference `effect` (default: the margin,
                  the smallest difference the verdicts treat as relevant);
  equivalence     P(TOST shows |difference| < margin) at difference `effect` (default 0: the arms are equal);
  noninferiority  P(difference shown > -margin) at difference `effect` (default 0).
The verdict also needs the bootstrap interval to agree, so these are approximations (tests/test_stats.py checks
them against simulated verdicts).

    python -m analysis.power --results results --scale paper     # the plan of every comparison of the table
    python -m analysis.power --max-seeds 5000 --max-episodes 50000   # beyond one machine's reach: a cluster's plan
    python -m analysis.power --inconclusive   # only the rows the table leaves open, and what they cost in all

Each plan is given with its estimated cost in trial-hours (`Cost`): what the new trials would take at the pilot
trials' median wall time, the test episodes' part of it scaled to the plan's episodes along the measured curve of
the arm's planner (`EpisodeCurve`, a power law fitted to benchmarks/results/episode_cost.json): the planner runs a
trial's test episodes as one batch, so their time grows less than linearly. Where neither more seeds alone nor
more episodes alone reach the power, `cheapest` searches designs with more of both.
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats

from analysis.stats import ALPHA, INCONCLUSIVE, MARGIN, Components, compare, components

POWER = 0.8
MAX_SEEDS = 200
MAX_EPISODES = 2000
EPISODE_COST = Path(__file__).resolve().parent.parent / "benchmarks" / "results" / "episode_cost.json"
# The planner whose measured curve prices each learner's test episodes (the black boxes all plan through the
# network); a learner not named here (ppo: its policy's rollouts) scales linearly.
CURVE_OF = {"oracle": "oracle", "tom": "tom", "mb_off": "mb_off", "mb_on": "mb_off", "mb_i": "mb_off", "mb_n": "mb_off"}


def default_effect(kind: str, margin: float) -> float:
    """The true difference power is computed at: the margin for superiority, 0 for the margin claims."""
    return margin if kind == "superiority" else 0.0


def power(comp: Components, seeds: int, episodes: int, kind: str, margin: float = MARGIN,
          effect: float | None = None, alpha: float = ALPHA) -> float:
    """Probability that a seed-paired design of this size gives the verdict 'reproduced' when the truth is `effect`."""
    effect = default_effect(kind, margin) if effect is None else effect
    se, df = comp.standard_error(seeds, episodes)
    if se == 0:
        return 1.0 if _holds(kind, effect, margin) else 0.0
    if kind == "superiority":
        crit = stats.t.ppf(1 - alpha / 2, df)
        return float(stats.nct.sf(crit, df, effect / se))
    crit = stats.t.ppf(1 - alpha, df)
    above = float(stats.nct.sf(crit, df, (effect + margin) / se))  # shown > -margin
    if kind == "noninferiority":
        return above
    if kind != "equivalence":
        raise ValueError(f"unknown kind {kind!r}")
    below = float(stats.nct.cdf(-crit, df, (effect - margin) / se))  # shown < +margin
    return max(0.0, above + below - 1)


def _holds(kind: str, effect: float, margin: float) -> bool:
    """Whether the claim is true of a difference known exactly."""
    if kind == "superiority":
        return effect > 0
    return abs(effect) < margin if kind == "equivalence" else effect > -margin


def _smallest(ok, lo: int, hi: int, grid: int = 64) -> int | None:
    """The smallest n in [lo, hi] with ok(n) the search finds (None: none). Power is not monotone everywhere: with
    few episodes, more seeds shrink the seeds' share of the variance until Satterthwaite's df falls to the
    episodes' and the t's critical value grows, so power can rise and fall again. A geometric grid finds the first
    n that is ok, then bisection the smallest since the grid point before it (a window narrower than the grid's
    step, about 17% near the top, can be missed)."""
    if hi < lo:
        return None
    points = sorted({lo, hi, *(int(round(x)) for x in np.geomspace(lo, hi, grid))})
    first = next((i for i, n in enumerate(points) if ok(n)), None)
    if first is None:
        return None
    lo, hi = (points[first - 1] + 1, points[first]) if first else (lo, lo)
    while lo < hi:
        mid = (lo + hi) // 2
        lo, hi = (lo, mid) if ok(mid) else (mid + 1, hi)
    return lo


def seeds_needed(comp: Components, episodes: int, kind: str, margin: float = MARGIN, effect: float | None = None,
                 alpha: float = ALPHA, target: float = POWER, max_seeds: int = MAX_SEEDS) -> int | None:
    """The fewest seeds (>= 2) reaching `target` power at `episodes` episodes; None if more than max_seeds."""
    return _smallest(lambda s: power(comp, s, episodes, kind, margin, effect, alpha) >= target, 2, max_seeds)


def episodes_needed(comp: Components, seeds: int, kind: str, margin: float = MARGIN, effect: float | None = None,
                    alpha: float = ALPHA, target: float = POWER, max_episodes: int = MAX_EPISODES) -> int | None:
    """The fewest test episodes (>= 2) reaching `target` power at `seeds` seeds; None if more than max_episodes."""
    return _smallest(lambda e: power(comp, seeds, e, kind, margin, effect, alpha) >= target, 2, max_episodes)


@dataclass(frozen=True)
class EpisodeCurve:
    """A trial's test-episode seconds as a function of its episodes E, in "episodes at the 50-episode rate":
    50 (E / 50)^exponent, so that a 50-episode pilot's seconds per episode times curve(E) prices E episodes.
    The exponent is fitted to a planner's measured test CPU (`fit_exponent`); 1 is linear."""

    exponent: float

    def __post_init__(self) -> None:
        if not 0 < self.exponent <= 2:
            raise ValueError(f"an episode curve's exponent must be in (0, 2], got {self.exponent!r}")

    def __call__(self, e: float) -> float:
        return 50.0 * (float(e) / 50.0) ** self.exponent


def fit_exponent(seconds: dict[float, float], from_episodes: float = 50.0) -> float:
    """The least-squares slope of log seconds on log episodes over measured points {episodes: test seconds} at
    E >= `from_episodes` (the pilots' 50, from where follow-ups are priced) with positive seconds; a power law
    smooths the trials' CPU noise of a few seconds."""
    pts = [(float(e), float(t)) for e, t in seconds.items() if float(e) >= from_episodes and float(t) > 0]
    if len(pts) < 2:
        raise ValueError(f"fitting an episode curve needs two points at E >= {from_episodes:g} with positive "
                         f"seconds, got {seconds}")
    x, y = np.log([e for e, _ in pts]), np.log([t for _, t in pts])
    return float(np.polyfit(x, y, 1)[0])


def episode_curves(path: Path | None = None) -> dict[str, EpisodeCurve]:
    """Each planner's curve, fitted to its measured test CPU (`path`, default benchmarks/results/episode_cost.json:
    its `test_cpu_s`); {} without the file."""
    path = EPISODE_COST if path is None else path
    if not Path(path).is_file():
        return {}
    measured = json.loads(Path(path).read_text())["test_cpu_s"]
    return {name: EpisodeCurve(fit_exponent(pts)) for name, pts in measured.items()}


def curve_of(learner: str, curves: dict[str, EpisodeCurve] | None = None) -> EpisodeCurve | None:
    """The curve that prices `learner`'s test episodes (None: linear)."""
    curves = episode_curves() if curves is None else curves
    return curves.get(CURVE_OF.get(learner, ""))


@dataclass(frozen=True)
class TrialCost:
    """One arm's trial, from its pilot: seconds spent outside the test episodes, and per test episode (at the
    50-episode rate where `growth` is given, which then prices E episodes as per_episode * growth(E))."""

    fixed: float
    per_episode: float
    deterministic: bool = False  # one trial stands for every seed (the oracle)
    growth: EpisodeCurve | None = None  # None: linear in the episodes

    def seconds(self, episodes: int) -> float:
        return self.fixed + self.per_episode * (episodes if self.growth is None else self.growth(episodes))


def trial_cost(trials: pd.DataFrame, episodes: int | pd.Series, deterministic: bool = False,
               growth: EpisodeCurve | None = None) -> TrialCost:
    """An arm's trial cost from its pilot trials (`episodes`: their test episodes, one number or one per trial): the
    median eval_time per test episode and the median of wall_time less eval_time (the rest); medians, so
    that the first trials of a machine, which compile kernels, do not set it. A pilot whose models came from the
    cache paid no training: where a new trial must train, the estimate is low; a one-trial arm (the oracle) whose
    trial compiled its kernels makes it high. With `growth` (`curve_of` the arm's learner) each trial's test time
    is brought to the 50-episode rate along it, so pilots of different sizes agree; without, it is linear."""
    wall = trials["wall_time"].astype(float) if "wall_time" in trials else pd.Series(np.nan, index=trials.index)
    test = trials["eval_time"].astype(float) if "eval_time" in trials else pd.Series(np.nan, index=trials.index)
    if test.isna().all():  # no split recorded: all of it scales with the episodes (unknown wall: no hours shown)
        test = wall
    gaps = (wall - test).dropna()  # each trial's time outside its test episodes
    rest = max(float(gaps.median()), 0.0) if len(gaps) else 0.0
    ran = np.broadcast_to(np.asarray(episodes, dtype=float), (len(trials),))  # by position: any index on `episodes`
    scale = ran if growth is None else np.array([growth(e) for e in ran])
    per = test.to_numpy(dtype=float) / scale
    return TrialCost(rest, float(np.nanmedian(per)) if np.isfinite(per).any() else float("nan"), deterministic, growth)


def design_hours(a: TrialCost, b: TrialCost, seeds: int, episodes: int, pilot_seeds: int, pilot_episodes: int) -> float:
    """Estimated trial-hours of the new trials a design needs: at the pilot's episodes, the seeds it adds; at more
    episodes, every trial of both arms run again (a follow-up sweep; a deterministic arm once). A design no larger
    than the pilot in either needs none."""
    if seeds <= pilot_seeds and episodes <= pilot_episodes:
        return 0.0
    if episodes <= pilot_episodes:
        added = max(seeds - pilot_seeds, 0)
        return added * sum(c.seconds(episodes) for c in (a, b) if not c.deterministic) / 3600
    return sum(c.seconds(episodes) * (1 if c.deterministic else seeds) for c in (a, b)) / 3600


@dataclass(frozen=True)
class Cost:
    """Estimated trial-hours of a plan's two alternatives (`design_hours`): more seeds, or more episodes."""

    more_seeds: float | None
    more_episodes: float | None

    @classmethod
    def of(cls, plan: Plan, a: TrialCost, b: TrialCost) -> Cost:
        s0, e0 = plan.seeds, plan.episodes
        more_seeds = None if plan.seeds_needed is None else design_hours(a, b, plan.seeds_needed, e0, s0, e0)
        more_episodes = None if plan.episodes_needed is None else design_hours(a, b, s0, plan.episodes_needed, s0, e0)
        return cls(more_seeds, more_episodes)


@dataclass(frozen=True)
class Design:
    """A design of both more seeds and more episodes, and its estimated trial-hours."""

    seeds: int
    episodes: int
    hours: float

    def describe(self) -> str:
        return f"{self.seeds} seeds x {self.episodes} ep{_hours(self.hours)}"


def cheapest(comp: Components, seeds: int, episodes: int, kind: str, a: TrialCost, b: TrialCost,
             margin: float = MARGIN, effect: float | None = None, alpha: float = ALPHA, target: float = POWER,
             max_seeds: int = MAX_SEEDS, max_episodes: int = MAX_EPISODES, grid: int = 40) -> Design | None:
    """The least costly design of at least the pilot's seeds and episodes that reaches `target` power (None: none
    within the bounds). More seeds do not shrink the test episodes' share of the variance, nor more episodes the
    seeds' share, so a comparison with both may need both. Seeds are searched on a geometric grid (the fewest
    episodes for each), so the answer is the grid's best; where the trials' cost is unknown (NaN), the design of
    fewest seed x episode evaluations."""
    top = max(max_seeds, seeds)
    counts = sorted({seeds, top, *(int(round(x)) for x in np.geomspace(seeds, top, grid))})
    best, best_key = None, float("inf")
    for s in counts:
        e = episodes_needed(comp, s, kind, margin, effect, alpha, target, max_episodes)
        if e is None:
            continue
        e = max(e, episodes)  # the pilot's test episodes are run already
        h = design_hours(a, b, s, e, seeds, episodes)
        key = h if not np.isnan(h) else float(s * e)
        if key < best_key:
            best, best_key = Design(s, e, h), key
        if e == episodes:  # more seeds than this only cost more
            break
    return best


def _hours(h: float | None) -> str:
    if h is None or np.isnan(h):
        return ""
    return " (no new trials)" if h == 0 else f" (~{h:.2g} trial-h)" if h < 10 else f" (~{h:.0f} trial-h)"


@dataclass(frozen=True)
class Plan:
    """What a comparison needs at `target` power: seeds at the pilot's episodes, episodes at the pilot's seeds."""

    episodes: int
    seeds: int
    seeds_needed: int | None
    episodes_needed: int | None
    seedless: bool = False  # both arms deterministic (stats.Paired.seedless): more seeds change nothing
    max_seeds: int = MAX_SEEDS  # the search's bounds ("> max" where they do not suffice)
    max_episodes: int = MAX_EPISODES

    def describe(self, cost: Cost | None = None) -> str:
        """The plan as the verdict table shows it; with `cost`, each alternative's estimated trial-hours."""
        seeds_h, episodes_h = (cost.more_seeds, cost.more_episodes) if cost else (None, None)
        if self.seedless:
            return (f"{self.episodes_needed} ep{_hours(episodes_h)}" if self.episodes_needed else
                    f"> {self.max_episodes} ep") + " (deterministic arms: seeds add nothing)"
        at_s = (f"{self.seeds} seeds x {self.episodes_needed} ep" + _hours(episodes_h)) if self.episodes_needed else \
            f"> {self.max_episodes} ep at {self.seeds} seeds"
        at_e = (f"{self.seeds_needed} seeds x {self.episodes} ep" + _hours(seeds_h)) if self.seeds_needed else \
            f"> {self.max_seeds} seeds at {self.episodes} ep"
        return f"{at_e}, or {at_s}"


def plan(comp: Components | None, seeds: int, episodes: int, kind: str, margin: float = MARGIN,
         effect: float | None = None, alpha: float = ALPHA, target: float = POWER, seedless: bool = False,
         max_seeds: int = MAX_SEEDS, max_episodes: int = MAX_EPISODES) -> Plan | None:
    """The design a comparison needs from its pilot's components (None: no pilot with two seeds). A seedless
    pilot (two deterministic arms) needs only episodes: its seeds are not searched."""
    if comp is None:
        return None
    more_seeds = None if seedless else seeds_needed(comp, episodes, kind, margin, effect, alpha, target, max_seeds)
    more_episodes = episodes_needed(comp, seeds, kind, margin, effect, alpha, target, max_episodes)
    return Plan(episodes, seeds, more_seeds, more_episodes, seedless, max_seeds, max_episodes)


@dataclass(frozen=True)
class Advice:
    """A comparison's plan as the table prints it (`text`) and the estimated trial-hours of its cheapest design
    (`hours`: 0 where it needs no new trials, None where no design within the bounds has a price)."""

    text: str
    hours: float | None


def advice(comp: Components | None, seeds: int, episodes: int, kind: str, a: TrialCost, b: TrialCost,
           margin: float = MARGIN, effect: float | None = None, alpha: float = ALPHA, target: float = POWER,
           seedless: bool = False, max_seeds: int = MAX_SEEDS, max_episodes: int = MAX_EPISODES) -> Advice | None:
    """A comparison's plan (None: no pilot with two seeds): more seeds, or more episodes, each with its estimated
    trial-hours, and the cheapest design with more of both where neither alone suffices or where it costs less
    than either; its `hours` are those of the cheapest design the line offers."""
    pl = plan(comp, seeds, episodes, kind, margin, effect, alpha, target, seedless, max_seeds, max_episodes)
    if pl is None:
        return None
    cost = Cost.of(pl, a, b)
    text = pl.describe(cost)
    alone = [h for h in (cost.more_seeds, cost.more_episodes) if h is not None and not np.isnan(h)]
    if seedless:
        return Advice(text, min(alone, default=None))
    both = cheapest(comp, seeds, episodes, kind, a, b, margin, effect, alpha, target, max_seeds, max_episodes)
    priced = both is not None and not np.isnan(both.hours)
    if pl.seeds_needed is None and pl.episodes_needed is None:
        return Advice(f"{text}; both: {both.describe() if both else 'beyond these bounds'}",
                      both.hours if priced else None)
    cheaper = priced and both.seeds > seeds and both.episodes > episodes and alone and both.hours < min(alone)
    if cheaper:
        return Advice(f"{text}; both: {both.describe()}", both.hours)
    return Advice(text, min(alone, default=None))


def advise_on(data, c, paired, margin: float = MARGIN, effect: float | None = None, alpha: float = ALPHA,
              target: float = POWER, max_seeds: int = MAX_SEEDS, max_episodes: int = MAX_EPISODES) -> Advice | None:
    """`advice` for a verdict row: comparison `c` of `data` (verdicts.Results), paired as `paired`, its arms'
    trial costs from their pilot trials (what verdicts.evaluate and main both print)."""
    a, b = (trial_cost(data.trials(arm), paired.episodes, arm.deterministic, curve_of(arm.learner))
            for arm in (c.a, c.b))
    return advice(components(paired), max(paired.n_seeds), paired.episodes, c.kind, a, b, margin, effect, alpha,
                  target, paired.seedless, max_seeds, max_episodes)


def powered(paired, kind: str, margin: float = MARGIN, alpha: float = ALPHA, target: float = POWER) -> bool:
    """Whether a verdict row's own size (`paired`, as `advise_on` reads it) already gives `target` power at the
    difference it is planned at (`default_effect`): then its plan asks for no new trials, and an inconclusive
    verdict is chance, or a true difference away from the planned one (e.g. near the margin)."""
    comp = components(paired)
    return comp is not None and power(comp, max(paired.n_seeds), paired.episodes, kind, margin, alpha=alpha) >= target


def total(plans: list[Advice | None]) -> str:
    """The closing line: the summed trial-hours of the rows' cheapest designs (None: a row without a plan), and
    the rows left out of the sum."""
    hours = [a.hours for a in plans if a is not None and a.hours is not None]
    unpriced = sum(a is None or a.hours is None for a in plans)
    return (f"# in all: ~{sum(hours):.0f} trial-hours for the {_rows(len(hours))} with a priced plan "
            f"({sum(h > 0 for h in hours)} of them need new trials); {_rows(unpriced)} without one "
            "(beyond these bounds, one seed, no pilot, or an unknown trial cost)")


def _rows(n: int) -> str:
    return f"{n} row" + ("" if n == 1 else "s")


def main(argv: list[str] | None = None) -> int:
    """Print the seeds and episodes every comparison of the verdict table needs, from an export as the pilot (with
    --inconclusive: only the rows it leaves open, and the total trial-hours of their plans)."""
    from analysis import verdicts

    p = argparse.ArgumentParser(prog="python -m analysis.power", description=main.__doc__)
    p.add_argument("--results", type=Path, default=verdicts.RESULTS, help="export directory (default: results/)")
    p.add_argument("--scale", default="paper", help="scale of the pilot runs (default: paper)")
    p.add_argument("--margin", type=float, default=MARGIN, help=f"equivalence margin, reward units (default {MARGIN})")
    p.add_argument("--effect", type=float, default=None,
                   help="true difference to power superiority at (default: the margin; margin claims: 0)")
    p.add_argument("--power", type=float, default=POWER, help=f"target power (default {POWER})")
    p.add_argument("--max-seeds", type=int, default=MAX_SEEDS,
                   help=f"largest number of seeds searched (default {MAX_SEEDS})")
    p.add_argument("--max-episodes", type=int, default=MAX_EPISODES,
                   help=f"largest number of test episodes searched (default {MAX_EPISODES})")
    p.add_argument("--inconclusive", action="store_true",
                   help="only the rows the verdict table leaves inconclusive (runs its tests: ~20 s)")
    args = p.parse_args(argv)
    data = verdicts.Results(args.results, args.scale)
    print(f"# seeds and episodes for {args.power:.0%} power (alpha {ALPHA:g}, margin {args.margin:g}), "
          f"pilot: {verdicts._shown(args.results)}/{args.scale}" + (", inconclusive rows" if args.inconclusive else ""))
    shown = []
    for c in verdicts.COMPARISONS:
        try:
            c = data.decided_on(c)  # its follow-up where complete, n_samples "max" resolved
            paired = data.paired(c)
        except (LookupError, ValueError) as e:
            print(f"{c.finding}\t{c.label}\tno pilot: {e}")
            shown.append(None)
            continue
        if args.inconclusive and compare(paired, c.kind, args.margin).verdict != INCONCLUSIVE:
            continue
        found = advise_on(data, c, paired, args.margin, args.effect, target=args.power, max_seeds=args.max_seeds,
                          max_episodes=args.max_episodes)
        shown.append(found)
        print(f"{c.finding}\t{c.label}\tpilot {paired.describe()}\t{found.text if found else 'pilot has one seed'}")
    if args.inconclusive:  # the sum of the open rows' plans (over every row it would add up decided ones too)
        print(total(shown))
    return 0


if __name__ == "__main__":
    sys.exit(main())
