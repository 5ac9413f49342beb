"""The verdict table: each of the paper's findings as declared comparisons of two arms, decided from the exported
per-episode results (analysis/export.py) by analysis.stats (pairing, bootstrap, test; the rule: stats.decide).

    python -m analysis.verdicts --results results --scale paper --out docs/verdicts.md
    python -m analysis.verdicts --scale paper --out docs/RESULTS.md   # replaces only the block between
                                                                      # <!-- verdicts:begin --> and <!-- verdicts:end -->

A comparison says which arm the paper finds better (a) and how: `superiority` (a better than b), `equivalence`
(within the margin of each other, e.g. "does not improve") or `noninferiority` (b does not beat a by the margin).
An arm's `n_samples` is a number or "max", the largest its sweep has, so one table serves every scale. The
margin (default 2.0 reward units, `--margin`) is where the paper is silent: the smallest test-reward difference
treated as relevant. In the 3-seed learner grid (benchmarks/results/learners.txt) one test episode in four
flipping between merging in front and behind moved a learner's mean by 3-5, so 2 is roughly one episode in eight.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass, field, replace
from pathlib import Path

import pandas as pd

from analysis import export, power
from analysis.stats import (
    ALPHA,
    INCONCLUSIVE,
    MARGIN,
    N_RESAMPLES,
    NOT_REPRODUCED,
    REPRODUCED,
    Paired,
    Result,
    compare,
    pair,
    wide,
)

RESULTS = export.RESULTS
BEGIN, END = "<!-- verdicts:begin -->", "<!-- verdicts:end -->"


@dataclass(frozen=True)
class Arm:
    """The trials of one learner in one sweep: one per seed, all on the same test episodes."""

    learner: str
    n_samples: int | str = 0  # a number, or "max": the largest n_samples the sweep has for this learner and human
    human: str = "default"
    sweep: str = "s0"
    train_human: str | None = None  # None: trained against its own human
    where: tuple[tuple[str, str], ...] = ()  # more keys, e.g. (("params.planner.starts", '["warm"]'),)
    deterministic: bool = False  # uses no data and no randomness (the oracle): its one trial stands for every seed

    def label(self) -> str:
        human = "" if self.human == "default" else f", {self.human}"
        train = f" (trained on {self.train_human})" if self.train_human and self.train_human != self.human else ""
        extra = "".join(f", {k.removeprefix('params.')}={v}" for k, v in self.where)
        n = "" if self.deterministic else f" n={self.n_samples}"
        return f"{self.learner}{n}{human}{train}{extra} [{self.sweep}]"


@dataclass(frozen=True)
class Comparison:
    """A claim of the paper as a comparison of arm a (the one it finds better, or equal) with arm b."""

    finding: str
    claim: str
    a: Arm
    b: Arm
    kind: str = "superiority"
    measure: str = "reward"
    # A powered follow-up: a sweep that re-runs both arms with the seeds or test episodes the power helper asked
    # for (e.g. sweeps/sweep/transfer_episodes.yaml). Once it holds both arms at every seed the declared row
    # pairs, the row is decided from it alone (Results.followed_up).
    follow_up: str | None = None
    # The follow-up's test episodes, where its sweep runs an arm at more than one size (transfer_episodes runs tom
    # on the default human for two rows): both arms are then taken at this n_test_episodes.
    follow_up_episodes: int | None = None
    # The seeds a follow-up with more seeds plans (its sweep file's design): until both arms hold that many, the
    # row stays as declared, so a follow-up still running is not looked at early.
    follow_up_seeds: int | None = None
    # Arm b's follow-up sweep where it is not a's: an arm two rows share runs once, in one follow-up
    # (row O's n = 0 baseline is Finding 3's, in s0_mb_off). None: the same sweep as a's.
    follow_up_b: str | None = None

    def __post_init__(self) -> None:
        if self.follow_up_seeds and (self.a.deterministic or self.b.deterministic):
            raise ValueError(f"{self.claim}: a deterministic arm has one trial; more seeds cannot follow it up")

    @property
    def label(self) -> str:
        op = {"superiority": ">", "equivalence": "≈", "noninferiority": "≥ (−m)"}[self.kind]
        return f"{self.a.label()} {op} {self.b.label()}"


FINDINGS = {
    "1": "ToM is better at 0 samples",
    "2": "ToM improves with off-policy data",
    "3": "MB-OFF and MB-ON do not improve",
    "4": "MB-I reaches ToM with more data",
    "5": "PPO needs orders of magnitude more data",
    "6": "ToM is robust to the modified humans",
    "7": "ToM transfers better",
    "U": "Without control bounds the s0 ordering holds",
    # Ablations (sweeps/sweep/ablation_*.yaml): what the paper's explanation of a finding predicts.
    "S": "Ablation, planner starts: Finding 1's mechanism (a single warm start)",
    "O": "Ablation, off-policy data: Findings 2 and 3 with the paper's mild off-policy data (robot behind or beside)",
    "H": "Ablation, horizon: ToM's edge against the aggressive human comes from the short planning horizon",
}
SIMMODS = ("obstructed_view", "lane_prediction", "myopic", "nonisotropic", "bounded_controls", "blindspot_protective",
           "panicking")
TRANSFER_BETTER = ("obstructed_view", "myopic", "bounded_controls", "panicking", "aggressive")  # paper: ToM better
TRANSFER_SAME = ("blindspot_protective", "lane_prediction")  # paper: both retain their original performance


def _comparisons() -> list[Comparison]:
    """The paper's findings (docs/RESULTS.md) as comparisons, in the order of the table."""
    M = "max"
    # Finding 3's mb_off row and row O's first share their n = 0 arm, run once in s0_mb_off: one size for both
    mb_off_size = {"follow_up_seeds": 254, "follow_up_episodes": 157}
    c = [
        Comparison("1", "ToM starts higher at 0 samples (every mb_* at n=0 is the same pre-trained network)",
                   Arm("tom", 0), Arm("mb_off", 0)),
        Comparison("2", "with off-policy data, ToM's reward improves", Arm("tom", M), Arm("tom", 0)),
        Comparison("3", "MB-OFF fails to improve", Arm("mb_off", M), Arm("mb_off", 0), "equivalence",
                   # more of both: 254 seeds x 157 test episodes (sweeps/sweep/s0_mb_off.yaml)
                   follow_up="s0_mb_off", **mb_off_size),
        Comparison("3", "MB-ON also fails to improve", Arm("mb_on", M), Arm("mb_on", 0), "equivalence"),
        Comparison("4", "MB-I improves with data", Arm("mb_i", M), Arm("mb_i", 0)),
        Comparison("4", "MB-I gets up to the ToM performance", Arm("mb_i", M), Arm("tom", M), "equivalence",
                   follow_up="s0_episodes"),  # more test episodes at the same seeds (sweeps/sweep/s0_episodes.yaml)
    ]
    # "not able to achieve anywhere near the performance of the other methods considered" (paper, Summary): each
    # model-based learner at its largest size against PPO at its largest budget (10^6 env steps at paper scale)
    c += [Comparison("5", "PPO, with orders of magnitude more data, does not match the model-based methods",
                     Arm(learner, M), Arm("ppo", M, sweep="s0_ppo")) for learner in ("tom", "mb_off", "mb_on", "mb_i")]
    # bounded_controls' is followed up with the 78 seeds x 329 episodes the power helper asked for, panicking's with
    # its 1195 seeds (sweeps/sweep/simmods_bounded.yaml, simmods_panicking.yaml)
    initially = {"bounded_controls": {"follow_up": "simmods_bounded", "follow_up_seeds": 78, "follow_up_episodes": 329},
                 "panicking": {"follow_up": "simmods_panicking", "follow_up_seeds": 1195}}
    for h in SIMMODS:
        more = initially.get(h, {})
        c.append(Comparison("6", "ToM performs better initially across the board",
                            Arm("tom", 0, h, "simmods"), Arm("mb_i", 0, h, "simmods"), **more))
    for h in SIMMODS:  # nonisotropic's is followed up with the 98 seeds the power helper asked for
        more = {"follow_up": "simmods_seeds", "follow_up_seeds": 98} if h == "nonisotropic" else {}
        c.append(Comparison("6", "the black box does not surpass ToM", Arm("tom", M, h, "simmods"),
                            Arm("mb_i", M, h, "simmods"), "noninferiority", **more))
    c += [
        Comparison("6", "against the aggressive human ToM does better", Arm("tom", M, "aggressive", "aggressive"),
                   Arm("mb_i", M, "aggressive", "aggressive")),
        Comparison("6", "against the aggressive human the black box fails to improve",
                   Arm("mb_i", M, "aggressive", "aggressive"), Arm("mb_i", 0, "aggressive", "aggressive"), "equivalence"),
    ]
    # bounded_controls' is followed up with the 102 seeds x 226 episodes the power helper asked for, panicking's with
    # its 5551 test episodes at the pilot's seeds (sweeps/sweep/transfer_bounded.yaml, transfer_panicking_episodes.yaml)
    better = {"bounded_controls": {"follow_up": "transfer_bounded", "follow_up_seeds": 102, "follow_up_episodes": 226},
              "panicking": {"follow_up": "transfer_panicking_episodes", "follow_up_episodes": 5551}}
    for h in TRANSFER_BETTER:
        more = better.get(h, {})
        c.append(Comparison("7", "trained on the original human, ToM does better against this one",
                            Arm("tom", M, h, "transfer", "default"), Arm("mb_i", M, h, "transfer", "default"), **more))
    # Three of these rows are followed up with more test episodes at the same seeds (sweeps/sweep/transfer_episodes.yaml),
    # each at the number the power helper asked for (tom on the default human runs there at two of them)
    more = {("mb_i", "blindspot_protective"): 102, ("tom", "lane_prediction"): 194, ("tom", "blindspot_protective"): 1310}
    for h in TRANSFER_SAME:
        for learner in ("tom", "mb_i"):
            c.append(Comparison("7", "this human is close enough to the original that the model keeps its performance",
                                Arm(learner, M, h, "transfer", "default"), Arm(learner, M, "default", "transfer", "default"),
                                "equivalence", follow_up="transfer_episodes" if (learner, h) in more else None,
                                follow_up_episodes=more.get((learner, h))))
    c += [
        Comparison("U", "ToM starts higher at 0 samples", Arm("tom", 0, sweep="s0_unbounded"),
                   Arm("mb_i", 0, sweep="s0_unbounded")),
        Comparison("U", "MB-I gets up to the ToM performance", Arm("mb_i", M, sweep="s0_unbounded"),
                   Arm("tom", M, sweep="s0_unbounded"), "equivalence"),
    ]
    # Planner starts: s0's trials are the warm+left arm (same seeds and test episodes), ablation_starts the
    # single warm start. The paper's explanation of Finding 1 (a black box with near-zero plan gradients lets
    # the human pass) predicts that without the steer-left start the black box loses and ToM does not.
    one = "ablation_starts"
    c += [
        Comparison("S", "with a single warm start, ToM starts higher at 0 samples", Arm("tom", 0, sweep=one),
                   Arm("mb_off", 0, sweep=one)),
        Comparison("S", "the black box at 0 samples needs the steer-left start", Arm("mb_off", 0),
                   Arm("mb_off", 0, sweep=one)),
        Comparison("S", "ToM at 0 samples does not need it", Arm("tom", 0), Arm("tom", 0, sweep=one), "equivalence"),
        Comparison("S", "with a single warm start, ToM stays ahead of MB-OFF with data", Arm("tom", M, sweep=one),
                   Arm("mb_off", M, sweep=one)),
        # not a prediction of the explanation: Findings 2-4 under the paper-like single-start planner. At n = 0
        # every black box is one pre-trained network per seed, but each learner's own n = 0 trials are its
        # baseline: mb_off's there ran on another machine, whose pre-training differs (RESULTS, top)
        Comparison("S", "(Finding 2 with a single warm start) ToM's reward improves with off-policy data",
                   Arm("tom", M, sweep=one), Arm("tom", 0, sweep=one),
                   follow_up="ablation_starts_episodes"),  # more test episodes at the same seeds
        Comparison("S", "(Finding 3 with a single warm start) MB-ON fails to improve", Arm("mb_on", M, sweep=one),
                   Arm("mb_on", 0, sweep=one), "equivalence",
                   # more seeds: 209 at 50 test episodes (sweeps/sweep/ablation_starts_mb_on.yaml)
                   follow_up="ablation_starts_mb_on", follow_up_seeds=209),
        Comparison("S", "(Finding 4 with a single warm start) MB-I improves with data", Arm("mb_i", M, sweep=one),
                   Arm("mb_i", 0, sweep=one),
                   # more of both: 121 seeds x 200 test episodes (sweeps/sweep/ablation_starts_mb_i_gain.yaml)
                   follow_up="ablation_starts_mb_i_gain", follow_up_seeds=121, follow_up_episodes=200),
        Comparison("S", "(Finding 4 with a single warm start) MB-I gets up to the ToM performance",
                   Arm("mb_i", M, sweep=one), Arm("tom", M, sweep=one), "equivalence",
                   # more of both: 53 seeds x 187 test episodes (sweeps/sweep/ablation_starts_mb_i.yaml)
                   follow_up="ablation_starts_mb_i", follow_up_seeds=53, follow_up_episodes=187),
    ]
    # Off-policy data: ablation_offpolicy collects the off-policy data with the robot only behind or beside the
    # human (the paper's "mild influence"); s0's trials are the wide arm, and its n = 0 trials (no off-policy
    # data) the start of both. The paper's data regime predicts its Findings 2 and 3 there: ToM improves, MB-OFF
    # does not; and if the wide distribution is why our MB-OFF improves (Finding 3 not reproduced), MB-OFF does
    # worse with mild data than with the wide data.
    mild = "ablation_offpolicy"
    c += [
        Comparison("O", "with mild off-policy data MB-OFF fails to improve (Finding 3)", Arm("mb_off", M, sweep=mild),
                   Arm("mb_off", 0), "equivalence",
                   # more of both: the mild arm at 254 seeds x 157 test episodes (ablation_offpolicy_mb_off), paired
                   # with Finding 3's follow-up's n = 0 trials
                   follow_up="ablation_offpolicy_mb_off", follow_up_b="s0_mb_off", **mb_off_size),
        Comparison("O", "MB-OFF's improvement comes from the wide data", Arm("mb_off", M), Arm("mb_off", M, sweep=mild)),
        Comparison("O", "with mild off-policy data ToM improves (Finding 2)", Arm("tom", M, sweep=mild), Arm("tom", 0)),
    ]
    # Horizon: ablation_horizon plans (robot and human alike) over 5 and 10 steps against the aggressive human,
    # tom at its largest size over the seeds and the oracle (one deterministic trial per horizon, paired with
    # every tom seed on the test episodes). The paper's explanation (ToM's wrong prediction that the human slows
    # down makes a 5-step planner merge, which pays over the episode) predicts that at T = 5 ToM does at least as
    # well as the true model, and that the longer horizon helps the true model and puts it ahead of ToM.
    def horizon(learner: str, n: int | str, t: int) -> Arm:
        return Arm(learner, n, "aggressive", "ablation_horizon", where=(("params.planner.horizon", str(t)),),
                   deterministic=learner == "oracle")

    c += [
        Comparison("H", "with the 5-step planner ToM does not do worse than the true model", horizon("tom", M, 5),
                   horizon("oracle", 0, 5), "noninferiority"),
        Comparison("H", "a 10-step planner helps the true model", horizon("oracle", 0, 10), horizon("oracle", 0, 5),
                   follow_up="ablation_horizon_episodes"),  # more test episodes (sweeps/sweep/ablation_horizon_episodes)
        Comparison("H", "with the 10-step planner the true model does better than ToM", horizon("oracle", 0, 10),
                   horizon("tom", M, 10)),
    ]
    return c


COMPARISONS = _comparisons()


def _shown(path: Path) -> str:
    """A path relative to the repository when inside it (generated tables carry no machine's paths)."""
    p = Path(path).resolve()
    return str(p.relative_to(export.ROOT)) if p.is_relative_to(export.ROOT) else str(p)


@dataclass
class Results:
    """The exported sweeps of one scale, read on demand; arms of comparisons as seeds x episodes frames."""

    root: Path
    scale: str
    _sweeps: dict[str, tuple[pd.DataFrame, pd.DataFrame]] = field(default_factory=dict)

    def sweep(self, name: str) -> tuple[pd.DataFrame, pd.DataFrame]:
        """(trials with every param, long episodes) of an exported sweep; LookupError if it is not exported."""
        if name not in self._sweeps:
            if not export.exported(self.root, self.scale, name):
                raise LookupError(f"sweep {name} ({self.scale}) is not in the export {_shown(self.root)}/")
            _, trials, episodes = export._read(export.sweep_dir(self.root, self.scale, name))
            self._sweeps[name] = trials, episodes
        return self._sweeps[name]

    def _matching(self, arm: Arm) -> pd.DataFrame:
        """The sweep's trials of this learner, human, training human and extra keys (any n_samples)."""
        trials, _ = self.sweep(arm.sweep)
        trained = trials["train_human"].fillna(trials["human"])
        sel = trials[(trials["learner"] == arm.learner) & (trials["human"] == arm.human)
                     & (trained == (arm.train_human or arm.human))]
        for key, value in arm.where:
            sel = sel[sel[key] == value] if key in sel else sel.iloc[:0]
        return sel

    def resolve(self, arm: Arm) -> Arm:
        """The arm with n_samples "max" replaced by the number it stands for; LookupError if it has no trials."""
        sel = self._matching(arm)
        n = (int(sel["n_samples"].max()) if not sel.empty else None) if arm.n_samples == "max" else int(arm.n_samples)
        if n is None or not (sel["n_samples"] == n).any():
            raise LookupError(f"no trials of {arm.label()}")
        return replace(arm, n_samples=n)

    def trials(self, arm: Arm) -> pd.DataFrame:
        """The arm's trial rows (at the n_samples it resolves to); LookupError if it has none."""
        arm = self.resolve(arm)
        sel = self._matching(arm)
        return sel[sel["n_samples"] == arm.n_samples]

    def arm(self, arm: Arm, measure: str = "reward") -> pd.DataFrame:
        """The arm's per-episode `measure` as seeds x episodes; LookupError if it has no trials."""
        arm = self.resolve(arm)
        _, episodes = self.sweep(arm.sweep)
        sel = self.trials(arm)
        if sel["seed"].duplicated().any():
            params = [c for c in sel.columns if c.startswith(export.PARAM) and sel[c].nunique(dropna=False) > 1]
            raise ValueError(f"{arm.label()}: more than one trial per seed; they differ in {', '.join(params) or '?'} "
                             "(add these keys to the arm's `where`)")
        if arm.deterministic and len(sel) != 1:
            raise ValueError(f"{arm.label()}: a deterministic arm has one trial, this one has {len(sel)} "
                             f"(seeds {sorted(sel['seed'])})")
        if measure not in episodes:
            raise KeyError(f"no per-episode measure {measure!r} in sweep {arm.sweep}")
        long = episodes[episodes["trial_hash"].isin(sel["trial_hash"])].merge(sel[["trial_hash", "seed"]], on="trial_hash")
        return wide(long, measure)

    def followed_up(self, c: Comparison) -> Comparison:
        """The comparison on its follow-up sweep (arm b on `follow_up_b` where given) where the follow-up holds both
        arms at every seed the declared row pairs (the seeds its two arms share) and at as many seeds as it plans
        (a follow-up still running is not looked at early), else as declared."""
        if c.follow_up is None:
            return c
        size = () if c.follow_up_episodes is None else (("params.n_test_episodes", str(c.follow_up_episodes)),)
        moved = replace(c, a=replace(c.a, sweep=c.follow_up, where=c.a.where + size),
                        b=replace(c.b, sweep=c.follow_up_b or c.follow_up, where=c.b.where + size))
        try:
            pilot = self._seeds(c.a) & self._seeds(c.b)
            held = self._seeds(moved.a) & self._seeds(moved.b)
            if not pilot <= held or len(held) < (c.follow_up_seeds or 0):
                return c
        except LookupError:
            return c
        return moved

    def decided_on(self, c: Comparison) -> Comparison:
        """The comparison as it is decided: on its follow-up where that is complete, with n_samples "max" resolved
        to the number it stands for (what the table shows); LookupError if an arm has no trials."""
        c = self.followed_up(c)
        return replace(c, a=self.resolve(c.a), b=self.resolve(c.b))

    def _seeds(self, arm: Arm) -> set[int]:
        """The seeds of an arm's trials (at the n_samples it resolves to); LookupError if it has none."""
        return set(self.trials(arm)["seed"].astype(int))

    def paired(self, c: Comparison) -> Paired:
        """The two arms paired on the test episodes. A deterministic arm's one trial is repeated for each seed of
        the other arm (so the pair is by seed, and the seed variance is the other arm's); two deterministic arms
        form a seedless pair (only the episodes vary)."""
        a, b = self.arm(c.a, c.measure), self.arm(c.b, c.measure)
        if c.a.deterministic and c.b.deterministic:
            return replace(pair(a, b), seedless=True)
        if c.a.deterministic:
            a = _repeated(a, b.index)
        if c.b.deterministic:
            b = _repeated(b, a.index)
        return pair(a, b)


def _repeated(fixed: pd.DataFrame, seeds: pd.Index) -> pd.DataFrame:
    """A deterministic arm's one trial (a 1 x episodes frame) as one row per seed in `seeds`."""
    return pd.DataFrame([fixed.iloc[0].to_numpy()] * len(seeds), index=seeds, columns=fixed.columns)


@dataclass(frozen=True)
class Row:
    comparison: Comparison
    result: Result | None  # None: no data
    note: str  # why there is no result, or the power an inconclusive one would need

    @property
    def verdict(self) -> str:
        return self.result.verdict if self.result else INCONCLUSIVE


def evaluate(data: Results, comparisons: list[Comparison] = COMPARISONS, margin: float = MARGIN,
             alpha: float = ALPHA, n_resamples: int = N_RESAMPLES, target: float = power.POWER) -> list[Row]:
    """A row per comparison: its result, and for an inconclusive one the seeds and episodes it would need."""
    rows = []
    for c in comparisons:
        try:
            c = data.decided_on(c)
            paired = data.paired(c)
        except LookupError as e:
            rows.append(Row(c, None, f"no data: {e}"))
            continue
        except ValueError as e:  # e.g. arms on different test episodes, or an arm with two trials per seed
            rows.append(Row(c, None, f"cannot compare: {e}"))
            continue
        result = compare(paired, c.kind, margin, alpha, n_resamples)
        note = ""
        if result.verdict == INCONCLUSIVE:
            found = power.advise_on(data, c, paired, margin, alpha=alpha, target=target)
            plan = found.text if found else None
            note = f"{target:.0%} power needs {plan}" if plan else "needs at least 2 seeds per arm for a test"
            if plan and power.powered(paired, c.kind, margin, alpha, target):
                # the row already has the planned size: say so, and at which true difference it was planned
                note = (f"already has the size for {target:.0%} power at a true difference of "
                        f"{power.default_effect(c.kind, margin):g}: {plan}")
        rows.append(Row(c, result, note))
    return rows


def finding_verdict(rows: list[Row]) -> str:
    """A finding is reproduced if all its comparisons are, not reproduced if any is not, else inconclusive."""
    verdicts = [r.verdict for r in rows]
    if verdicts and all(v == REPRODUCED for v in verdicts):
        return REPRODUCED
    return NOT_REPRODUCED if NOT_REPRODUCED in verdicts else INCONCLUSIVE


def _num(x: float, signed: bool = True) -> str:
    return "—" if pd.isna(x) else (f"{x:+.2f}" if signed else f"{x:.2f}")


def _p(p: float) -> str:
    return "—" if pd.isna(p) else ("< 0.0001" if p < 1e-4 else f"{p:.2g}" if p < 0.01 else f"{p:.3f}")


def table(rows: list[Row], scale: str, source: str, margin: float, alpha: float) -> str:
    """The verdict block as markdown: findings first, then one row per comparison."""
    lines = [f"Generated by `python -m analysis.verdicts --results {source} --scale {scale}` from the export in "
             f"`{source}/{scale}/`; do not edit by hand. Difference = a − b in test reward (the robot's summed reward "
             f"over an episode); the paper finds a better (>), equal (≈, within ±{margin:g}) or not worse (≥, by "
             f"less than {margin:g}). alpha = {alpha:g}; interval: {1 - alpha:.0%} two-way bootstrap over seeds × "
             "episodes; test: variance-components t (Satterthwaite df); d: difference / SD of one paired "
             "(seed, episode) difference. Rules: `analysis/stats.py` (`decide`); a finding is reproduced if all its "
             "comparisons are, not reproduced if any is not.", "",
             "| finding | verdict | comparisons (reproduced / not / inconclusive) |", "|---|---|---|"]
    for key, name in FINDINGS.items():
        mine = [r for r in rows if r.comparison.finding == key]
        if mine:
            counts = [sum(r.verdict == v for r in mine) for v in (REPRODUCED, NOT_REPRODUCED, INCONCLUSIVE)]
            lines.append(f"| {key}. {name} | **{finding_verdict(mine)}** | {' / '.join(map(str, counts))} |")
    lines += ["", "| finding | paper | comparison (a vs b) | n (seeds × episodes) | difference (d) | "
              f"{1 - alpha:.0%} CI | test, p | verdict |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        c, res = r.comparison, r.result
        head = f"| {c.finding} | {c.claim} | {c.label} |"
        if res is None:
            lines.append(f"{head} 0 | — | — | — | **{INCONCLUSIVE}** ({r.note}) |")
            continue
        verdict = f"**{res.verdict}**" + (f" ({r.note})" if r.note else f" ({res.reason})")
        lines.append(f"{head} {res.n} | {_num(res.effect)} ({_num(res.d)}) | [{_num(res.ci[0])}, {_num(res.ci[1])}] | "
                     f"{res.test}, p {_p(res.p)} | {verdict} |")
    return "\n".join(lines) + "\n"


def write(text: str, out: Path) -> None:
    """Write the block: into the markers of an existing file, else as the whole file."""
    if out.is_file():
        old = out.read_text()
        if BEGIN in old and END in old:
            head, rest = old.split(BEGIN, 1)
            out.write_text(f"{head}{BEGIN}\n{text}{END}{rest.split(END, 1)[1]}")
            return
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(f"# Verdicts\n\n{BEGIN}\n{text}{END}\n")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m analysis.verdicts", description=__doc__.split("\n")[0])
    p.add_argument("--results", type=Path, default=RESULTS, help="export directory (default: results/)")
    p.add_argument("--scale", default="paper", help="scale to judge (default: paper)")
    p.add_argument("--out", type=Path, default=None, help="markdown file (default: print)")
    p.add_argument("--margin", type=float, default=MARGIN, help=f"equivalence margin, reward units (default {MARGIN:g})")
    p.add_argument("--alpha", type=float, default=ALPHA, help=f"significance level (default {ALPHA:g})")
    p.add_argument("--resamples", type=int, default=N_RESAMPLES, help=f"bootstrap resamples (default {N_RESAMPLES})")
    args = p.parse_args(argv)
    rows = evaluate(Results(args.results, args.scale), margin=args.margin, alpha=args.alpha, n_resamples=args.resamples)
    text = table(rows, args.scale, _shown(args.results), args.margin, args.alpha)
    if args.out is None:
        print(text, end="")
    else:
        write(text, args.out)
        print(f"analysis.verdicts: wrote {args.out} ({len(rows)} comparisons)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
