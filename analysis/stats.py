"""Statistics of the study: per-episode results paired on the shared test starts, a two-way cluster bootstrap
over seeds x episodes, a variance-components t-test, TOST, and the verdict rule.

Design. Every trial of a comparison plays the same fixed test starts (`scenario.test_starts`), so a learner's
result is a matrix Y[seed, episode] and seeds and episodes are *crossed* random factors: a seed is one training
run (data, initialisation), an episode one draw from the test-start distribution, the same draw in every seed.

Pairing (`pair`). Two arms are paired by (seed, episode) on the seeds both have, when they share at least
`MIN_COMMON_SEEDS` (2) seeds or have the same single seed: D = Y_a - Y_b on those seeds (a seed's data and
pre-training are shared by the learners of that seed, so its two trials are not independent; the seeds only one
arm has are left out and the row's n says how many were used). Otherwise they are paired by episode only: each
arm keeps its own seeds, and the per-episode difference is the difference of the two arms' seed means.

Bootstrap (`bootstrap`): the two-way ("pigeonhole", Owen 2007) cluster bootstrap. A replicate draws the episodes
with replacement once, shared by both arms (they are the same starts), and the seeds with replacement (once for
a seed-paired D, independently per arm when paired by episode), and takes the mean difference over that
sub-matrix; the interval is the percentile interval of `N_RESAMPLES` replicates from a fixed generator seed.
Not the nested bootstrap (seeds, then episodes within each seed): it would draw each seed's episodes
independently although they are the same starts, so the shared episode effect would shrink by the number of
seeds and the interval would understate the uncertainty of the test set (tests/test_stats.py shows both).

Test (`t_test`): the same crossed model in closed form, D[s, e] = mu + a_s + b_e + c_se. The variance of the
mean is sigma_a^2/S + sigma_b^2/E + sigma_c^2/(S E), estimated from the two-way ANOVA mean squares (a seed
component that comes out negative is set to 0), with Satterthwaite's degrees of freedom; p from Student's t
(scipy.stats.t). A seed component cannot be estimated from one seed: with one seed in an arm there is no test,
unless both arms are deterministic (`Paired.seedless`, e.g. the oracle against itself under two settings): then
there is no seed component to estimate and the test is the paired t over the episodes.

Effect sizes: the mean paired difference (reward units) and d = that / the standard deviation of one paired
(seed, episode) difference, sqrt(sigma_a^2 + sigma_b^2 + sigma_c^2) from the same components.

Verdicts (`decide`): see its docstring; the word comes only from the interval and the test, both must agree.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy import stats

LEVEL = 0.95  # two-sided confidence of the reported intervals; alpha = 1 - LEVEL
ALPHA = 1 - LEVEL
N_RESAMPLES = 10_000
SEED = 0  # the bootstrap's generator seed: the same data give the same interval (a regenerated table has no diff)
MIN_COMMON_SEEDS = 2
MARGIN = 2.0  # reward units: the smallest difference treated as relevant (equivalence margin); see analysis/verdicts.py
KINDS = ("superiority", "equivalence", "noninferiority")
REPRODUCED, NOT_REPRODUCED, INCONCLUSIVE = "reproduced", "not reproduced", "inconclusive"


@dataclass(frozen=True)
class Block:
    """One matrix of per-(seed, episode) values entering the difference with `sign` (+1 arm a, -1 arm b)."""

    sign: float
    values: np.ndarray  # (seeds, episodes)


@dataclass(frozen=True)
class Paired:
    """The per-episode results of two arms paired on the test starts: one block D = a - b, or one per arm."""

    blocks: tuple[Block, ...]
    by_seed: bool
    seeds: tuple[tuple[int, ...], ...]  # the seeds of each block
    seedless: bool = False  # both arms are deterministic (one trial stands for every seed): no seed component

    @property
    def episodes(self) -> int:
        return int(self.blocks[0].values.shape[1])

    @property
    def n_seeds(self) -> tuple[int, ...]:
        return tuple(b.values.shape[0] for b in self.blocks)

    def episode_differences(self) -> np.ndarray:
        """(E,) the difference per test episode, each arm averaged over its seeds."""
        return sum(b.sign * b.values.mean(axis=0) for b in self.blocks)

    @property
    def effect(self) -> float:
        """The mean paired difference a - b."""
        return float(self.episode_differences().mean())

    def describe(self) -> str:
        """n as the table shows it: '5 x 50' (seed-paired) or '5+1 seeds x 50 (episode-paired)'."""
        if self.by_seed:
            return f"{self.n_seeds[0]} x {self.episodes}"
        return f"{'+'.join(map(str, self.n_seeds))} seeds x {self.episodes} (episode-paired)"


def wide(long: pd.DataFrame, value: str) -> pd.DataFrame:
    """A long per-episode frame (columns seed, episode, value) -> seeds x episodes (index seed, columns episode)."""
    if long.duplicated(["seed", "episode"]).any():
        raise ValueError("more than one trial per (seed, episode): the arm is not one trial per seed")
    return long.pivot(index="seed", columns="episode", values=value).sort_index().sort_index(axis=1)


def pair(a: pd.DataFrame, b: pd.DataFrame, pairing: str = "auto", min_common: int = MIN_COMMON_SEEDS) -> Paired:
    """Pair two seeds x episodes frames (see the module docstring); pairing 'auto', 'seed' or 'episode'."""
    if pairing not in ("auto", "seed", "episode"):
        raise ValueError(f"pairing must be auto, seed or episode, got {pairing!r}")
    if a.empty or b.empty:
        raise ValueError("an arm has no trials")
    if list(a.columns) != list(b.columns):
        raise ValueError(f"the arms were tested on different episodes ({a.shape[1]} and {b.shape[1]}): no pairing")
    if a.isna().any().any() or b.isna().any().any():
        raise ValueError("a trial lacks some test episodes")
    common = sorted(set(a.index) & set(b.index))
    same_single = len(a) == len(b) == 1 and common
    if pairing == "seed" or (pairing == "auto" and (len(common) >= min_common or same_single)):
        if not common:
            raise ValueError("pairing by seed, but the arms share no seed")
        d = a.loc[common].to_numpy(float) - b.loc[common].to_numpy(float)
        return Paired((Block(1.0, d),), True, (tuple(common),))
    return Paired((Block(1.0, a.to_numpy(float)), Block(-1.0, b.to_numpy(float))), False,
                  (tuple(a.index), tuple(b.index)))


def _weights(rng: np.random.Generator, n: int, size: int) -> np.ndarray:
    """(size, n) bootstrap weights: counts of n draws with replacement, divided by n."""
    return rng.multinomial(n, np.full(n, 1.0 / n), size=size) / n


def bootstrap(paired: Paired, n_resamples: int = N_RESAMPLES, seed: int = SEED) -> np.ndarray:
    """(n_resamples,) two-way cluster bootstrap replicates of the mean difference (episodes shared by the arms)."""
    rng = np.random.default_rng(seed)
    episode_w = _weights(rng, paired.episodes, n_resamples)
    out = np.zeros(n_resamples)
    for block in paired.blocks:
        seed_w = _weights(rng, block.values.shape[0], n_resamples)
        out += block.sign * np.einsum("bs,se,be->b", seed_w, block.values, episode_w)
    return out


def percentile_interval(replicates: np.ndarray, level: float = LEVEL) -> tuple[float, float]:
    lo, hi = np.quantile(replicates, [(1 - level) / 2, (1 + level) / 2])
    return float(lo), float(hi)


@dataclass(frozen=True)
class MeanSquares:
    """Two-way ANOVA mean squares of a seeds x episodes matrix (rows: seeds; NaN where not estimable)."""

    seeds: int
    episodes: int
    row: float  # between seeds, df S - 1
    col: float  # between episodes, df E - 1
    res: float  # seed x episode interaction, df (S - 1)(E - 1)

    @classmethod
    def of(cls, m: np.ndarray) -> MeanSquares:
        s, e = m.shape
        grand, rows, cols = m.mean(), m.mean(axis=1), m.mean(axis=0)
        row = e * ((rows - grand) ** 2).sum() / (s - 1) if s > 1 else np.nan
        col = s * ((cols - grand) ** 2).sum() / (e - 1) if e > 1 else np.nan
        resid = m - rows[:, None] - cols[None, :] + grand
        res = (resid ** 2).sum() / ((s - 1) * (e - 1)) if s > 1 and e > 1 else np.nan
        return cls(s, e, float(row), float(col), float(res))


def satterthwaite(terms: Sequence[tuple[float, float, float]]) -> tuple[float, float]:
    """(variance, df) of sum(c * ms) over terms (c, ms, df), with Satterthwaite's degrees of freedom."""
    var = sum(c * ms for c, ms, _ in terms)
    denom = sum((c * ms) ** 2 / df for c, ms, df in terms if df > 0)
    return float(var), float(var ** 2 / denom) if denom > 0 else float("inf")


@dataclass(frozen=True)
class Components:
    """Variance components of one paired (seed, episode) difference: seed, episode, and their interaction."""

    seed: float
    episode: float
    residual: float

    @property
    def total(self) -> float:
        return self.seed + self.episode + self.residual

    def standard_error(self, seeds: int, episodes: int) -> tuple[float, float]:
        """(SE, df) of the mean difference of a seed-paired design of this size (expected mean squares)."""
        s, e = seeds, episodes
        terms = [(1 / (s * e), self.residual + s * self.episode, e - 1)]
        if self.seed > 0:
            terms += [(1 / (s * e), self.residual + e * self.seed, s - 1), (-1 / (s * e), self.residual, (s - 1) * (e - 1))]
        var, df = satterthwaite(terms)
        return float(np.sqrt(max(var, 0.0))), df


def _estimable(paired: Paired) -> list[MeanSquares] | None:
    """The mean squares of the blocks that vary with the seed, or None when the crossed model cannot be fitted:
    one episode, or an arm with one seed (except in a seedless pair, whose one-seed blocks have no seed terms)."""
    squares = [MeanSquares.of(b.values) for b in paired.blocks]
    if paired.episodes < 2 or (not paired.seedless and any(sq.seeds < 2 for sq in squares)):
        return None
    return [sq for sq in squares if sq.seeds > 1]


def components(paired: Paired) -> Components | None:
    """The components a seed-paired design would have (per arm summed when paired by episode); None from one seed
    (a seedless pair of one-seed arms has only the episode component)."""
    squares = _estimable(paired)
    if squares is None:
        return None
    seed = sum(max(0.0, (sq.row - sq.res) / sq.episodes) for sq in squares)
    residual = sum(sq.res for sq in squares)
    episode_var = float(np.var(paired.episode_differences(), ddof=1))
    episode = max(0.0, episode_var - sum(sq.res / sq.seeds for sq in squares))
    return Components(seed, episode, residual)


@dataclass(frozen=True)
class TTest:
    """The mean difference, its standard error and Satterthwaite df under the crossed seeds x episodes model."""

    effect: float
    se: float
    df: float

    def above(self, x: float = 0.0) -> float:
        """One-sided p of H0: difference <= x (small: the difference is shown to exceed x)."""
        return float(stats.t.sf(_z(self.effect - x, self.se), self.df))

    def below(self, x: float = 0.0) -> float:
        """One-sided p of H0: difference >= x (small: the difference is shown to be below x)."""
        return float(stats.t.cdf(_z(self.effect - x, self.se), self.df))

    def two_sided(self) -> float:
        return min(1.0, 2 * min(self.above(), self.below()))

    def tost(self, margin: float) -> float:
        """TOST p of H0: |difference| >= margin (small: equivalent within the margin)."""
        return max(self.above(-margin), self.below(margin))


def _z(diff: float, se: float) -> float:
    if se > 0:
        return diff / se
    return 0.0 if diff == 0 else float(np.copysign(np.inf, diff))


def t_test(paired: Paired) -> TTest | None:
    """The variance-components t-test of the mean difference; None when an arm has one seed (or one episode),
    except in a seedless pair, where one-seed arms add no seed terms (two of them: scipy.stats.ttest_rel's t)."""
    squares = _estimable(paired)
    if squares is None:
        return None
    e = paired.episodes
    terms = [(1 / e, float(np.var(paired.episode_differences(), ddof=1)), e - 1)]
    for sq in squares:
        if sq.row > sq.res:  # a negative seed component is set to 0 (its two terms dropped)
            c = 1 / (sq.seeds * sq.episodes)
            terms += [(c, sq.row, sq.seeds - 1), (-c, sq.res, (sq.seeds - 1) * (sq.episodes - 1))]
    var, df = satterthwaite(terms)
    return TTest(paired.effect, float(np.sqrt(max(var, 0.0))), df)


@dataclass(frozen=True)
class Result:
    """Everything a verdict row shows about one comparison of arm a against arm b (a - b)."""

    kind: str
    margin: float
    n: str
    effect: float
    d: float  # standardised: effect / SD of one paired (seed, episode) difference
    ci: tuple[float, float]  # LEVEL two-sided bootstrap interval
    ci_tost: tuple[float, float]  # 1 - 2 alpha interval (TOST, one-sided bounds at alpha)
    test: str
    p: float
    verdict: str
    reason: str


def decide(kind: str, ci: tuple[float, float], ci_tost: tuple[float, float], test: TTest | None, margin: float,
           alpha: float = ALPHA) -> tuple[str, str]:
    """(verdict, reason) for the difference a - b, a being the arm the paper says is better (or equal).

    Both the bootstrap interval and the t-test must agree; anything else is inconclusive. With `ci` the
    two-sided 1 - alpha interval, `ci_tost` the 1 - 2 alpha one (its ends are one-sided bounds at alpha),
    p the t-test's and m the margin:
      superiority (a better than b):
        reproduced      ci low > 0 and two-sided p < alpha (difference > 0);
        not reproduced  ci high < 0 and two-sided p < alpha (b is better), or equivalence within m is
                        shown (ci_tost inside (-m, m) and TOST p < alpha);
      equivalence (a and b within m of each other, e.g. "does not improve"):
        reproduced      ci_tost inside (-m, m) and TOST p < alpha;
        not reproduced  ci_tost low > m and p(diff <= m) < alpha, or ci_tost high < -m and p(diff >= -m) < alpha
                        (the difference is shown to lie beyond the margin);
      noninferiority (a not worse than b by m or more, e.g. "b never surpasses a"):
        reproduced      ci_tost low > -m and p(diff <= -m) < alpha;
        not reproduced  ci_tost high < -m and p(diff >= -m) < alpha;
      inconclusive otherwise, and always when there is no test (an arm with one seed).
    """
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {', '.join(KINDS)}, got {kind!r}")
    if test is None:
        return INCONCLUSIVE, "one seed: the seed variance cannot be estimated, no test"
    lo, hi = ci
    tlo, thi = ci_tost
    equivalent = -margin < tlo and thi < margin and test.tost(margin) < alpha
    if kind == "superiority":
        if lo > 0 and test.effect > 0 and test.two_sided() < alpha:
            return REPRODUCED, "a better than b"
        if hi < 0 and test.effect < 0 and test.two_sided() < alpha:
            return NOT_REPRODUCED, "b better than a"
        if equivalent:
            return NOT_REPRODUCED, f"equivalent within {margin:g}"
    elif kind == "equivalence":
        if equivalent:
            return REPRODUCED, f"equivalent within {margin:g}"
        if (tlo > margin and test.above(margin) < alpha) or (thi < -margin and test.below(-margin) < alpha):
            return NOT_REPRODUCED, f"differ by more than {margin:g}"
    else:
        if tlo > -margin and test.above(-margin) < alpha:
            return REPRODUCED, f"a not worse than b by {margin:g}"
        if thi < -margin and test.below(-margin) < alpha:
            return NOT_REPRODUCED, f"a worse than b by more than {margin:g}"
    return INCONCLUSIVE, "the interval and test do not settle it"


def compare(paired: Paired, kind: str = "superiority", margin: float = MARGIN, alpha: float = ALPHA,
            n_resamples: int = N_RESAMPLES, seed: int = SEED) -> Result:
    """Effect, standardised effect, bootstrap intervals, test and verdict of a - b (see `decide`)."""
    reps = bootstrap(paired, n_resamples, seed)
    ci, ci_tost = percentile_interval(reps, 1 - alpha), percentile_interval(reps, 1 - 2 * alpha)
    test = t_test(paired)
    verdict, reason = decide(kind, ci, ci_tost, test, margin, alpha)
    comp = components(paired)
    d = paired.effect / np.sqrt(comp.total) if comp is not None and comp.total > 0 else float("nan")
    if test is None:
        name, p = "none (one seed)", float("nan")
    elif kind == "superiority":
        name, p = f"t({test.df:.1f}), two-sided", test.two_sided()
    elif kind == "equivalence":
        name, p = f"TOST t({test.df:.1f}), margin {margin:g}", test.tost(margin)
    else:
        name, p = f"t({test.df:.1f}) vs -{margin:g}, one-sided", test.above(-margin)
    return Result(kind, margin, paired.describe(), paired.effect, float(d), ci, ci_tost, name, p, verdict, reason)


# --- intervals of one arm, for the figures and their tables --------------------------------------------------

def arm_interval(values: np.ndarray, level: float = LEVEL, n_resamples: int = N_RESAMPLES,
                 seed: int = SEED) -> tuple[float, float, float]:
    """(mean, low, high) of one arm's seeds x episodes matrix: the two-way bootstrap; no interval from one seed."""
    m = np.asarray(values, dtype=float)
    mean = float(m.mean())
    if m.shape[0] < 2:
        return mean, float("nan"), float("nan")
    lo, hi = percentile_interval(bootstrap(Paired((Block(1.0, m),), True, ((),)), n_resamples, seed), level)
    return mean, lo, hi


def summarize(frame: pd.DataFrame, by: Sequence[str], value: str = "episode_rewards",
              level: float = LEVEL) -> pd.DataFrame:
    """One row per group of `by`: mean, ci_low, ci_high (two-way bootstrap over its trials x episodes; NaN from
    one seed), seeds and episodes. `value` holds each trial's per-episode values (a sequence per row). Two trials
    of one seed in a group are an error naming the `params.*` columns they differ in (pooled, one seed would
    count twice): group by those keys too."""
    if value not in frame:
        raise KeyError(f"no column {value!r} to summarize; columns: {', '.join(map(str, frame.columns))}")
    rows = []
    for key, group in frame.groupby(list(by), sort=True, dropna=False):
        if "seed" in group and group["seed"].duplicated().any():
            differ = [c for c in group.columns if c.startswith("params.") and group[c].astype(str).nunique() > 1]
            raise ValueError(f"group {key}: more than one trial per seed (seeds {sorted(group['seed'])}); they "
                             f"differ in {', '.join(differ) or '?'} (draw them apart or drop one)")
        lengths = {len(v) for v in group[value]}
        if len(lengths) != 1:
            raise ValueError(f"group {key}: trials with different numbers of test episodes {sorted(lengths)}")
        mean, lo, hi = arm_interval(np.vstack([np.asarray(v, float) for v in group[value]]), level)
        key = key if isinstance(key, tuple) else (key,)
        rows.append({**dict(zip(by, key, strict=True)), "mean": mean, "ci_low": lo, "ci_high": hi,
                     "seeds": len(group), "episodes": lengths.pop()})
    return pd.DataFrame(rows, columns=[*by, "mean", "ci_low", "ci_high", "seeds", "episodes"])
