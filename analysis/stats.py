"""Mean and 95% confidence interval over seeds (Student t), used both for tables and as seaborn's errorbar."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd
from scipy import stats

LEVEL = 0.95


def t_interval(values: Sequence[float], level: float = LEVEL) -> tuple[float, float]:
    """(low, high) of the t confidence interval of the mean; a single value gives a zero-width interval."""
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    if len(x) == 0:
        return float("nan"), float("nan")
    m = float(x.mean())
    if len(x) < 2:
        return m, m
    half = float(stats.t.ppf((1 + level) / 2, len(x) - 1) * x.std(ddof=1) / np.sqrt(len(x)))
    return m - half, m + half


def summarize(frame: pd.DataFrame, by: Sequence[str], value: str = "test_reward") -> pd.DataFrame:
    """One row per group of `by`: mean, ci_low, ci_high and n (the number of seeds) of `value`."""
    if value not in frame:
        raise KeyError(f"no column {value!r} to summarize; columns: {', '.join(map(str, frame.columns))}")
    rows = []
    for key, group in frame.groupby(list(by), sort=True, dropna=False):
        lo, hi = t_interval(group[value])
        key = key if isinstance(key, tuple) else (key,)
        rows.append({**dict(zip(by, key, strict=True)), "mean": float(group[value].mean()), "ci_low": lo,
                     "ci_high": hi, "n": int(group[value].notna().sum())})
    return pd.DataFrame(rows, columns=[*by, "mean", "ci_low", "ci_high", "n"])
