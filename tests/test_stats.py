"""Verdicts from statistics (analysis.stats, analysis.power), on synthetic seeds x episodes data whose answer is known.

The model behind every example: reward[seed, episode] = arm effect + seed effect + episode effect (the same test
start in every seed and every arm) + noise.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd
import pytest
from scipy import stats as sps

from analysis import power
from analysis.stats import (
    INCONCLUSIVE,
    NOT_REPRODUCED,
    REPRODUCED,
    Block,
    Components,
    Paired,
    TTest,
    bootstrap,
    compare,
    components,
    decide,
    pair,
    t_test,
)


def arms(effect: float, seeds: int = 5, episodes: int = 50, sd_seed: float = 1.0, sd_episode: float = 5.0,
         sd_noise: float = 1.0, seed: int = 0, b_seeds: int | None = None) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Arms a and b (seeds x episodes frames) on the same test starts; a is better by `effect`."""
    rng = np.random.default_rng(seed)
    starts = rng.normal(0, sd_episode, episodes)  # shared by both arms: the same test episodes

    def arm(mu: float, n: int) -> pd.DataFrame:
        values = mu + starts + rng.normal(0, sd_seed, (n, 1)) + rng.normal(0, sd_noise, (n, episodes))
        return pd.DataFrame(values, index=range(n))

    return arm(-30 + effect, seeds), arm(-30.0, b_seeds or seeds)


# --- the verdict word ------------------------------------------------------------------------------------------

def test_a_clear_effect_in_the_papers_direction_is_reproduced():
    r = compare(pair(*arms(effect=4.0)))
    assert r.verdict == REPRODUCED and r.ci[0] > 0 and r.p < 0.05
    assert r.effect == pytest.approx(4.0, abs=1.5) and r.n == "5 x 50"


def test_a_clear_effect_the_other_way_is_not_reproduced():
    r = compare(pair(*arms(effect=-4.0)))
    assert r.verdict == NOT_REPRODUCED and r.ci[1] < 0 and r.reason == "b better than a"


def test_noise_is_inconclusive_and_the_power_helper_says_what_would_settle_it():
    a, b = arms(effect=1.5, seeds=3, sd_seed=3.0, seed=3)
    paired = pair(a, b)
    r = compare(paired)
    assert r.verdict == INCONCLUSIVE
    plan = power.plan(components(paired), 3, 50, "superiority")
    assert plan.seeds_needed is not None and plan.seeds_needed > 3  # more seeds than the pilot had


def test_equal_arms_are_equivalent_within_the_margin_by_tost():
    a, b = arms(effect=0.0, seeds=8, sd_seed=0.5, seed=4)
    r = compare(pair(a, b), "equivalence", margin=2.0)
    assert r.verdict == REPRODUCED and -2 < r.ci_tost[0] and r.ci_tost[1] < 2 and r.p < 0.05
    assert compare(pair(a, b), "superiority", margin=2.0).reason == "equivalent within 2"  # "a better": refuted


def test_does_not_improve_is_not_reproduced_when_it_improves_by_more_than_the_margin():
    r = compare(pair(*arms(effect=6.0, seeds=5)), "equivalence", margin=2.0)
    assert r.verdict == NOT_REPRODUCED and r.reason == "differ by more than 2"


@pytest.mark.parametrize("kind, ci, ci_tost, test, verdict", [
    # superiority: the interval and the test must agree
    ("superiority", (0.5, 2.0), (0.7, 1.8), TTest(1.2, 0.3, 10), REPRODUCED),
    ("superiority", (0.1, 2.0), (0.3, 1.8), TTest(1.2, 0.7, 4), INCONCLUSIVE),  # CI excludes 0, t-test does not
    ("superiority", (-2.0, -0.5), (-1.8, -0.7), TTest(-1.2, 0.3, 10), NOT_REPRODUCED),
    ("superiority", (-0.5, 2.5), (-0.3, 2.2), TTest(1.0, 0.7, 10), INCONCLUSIVE),
    # equivalence: TOST within (-m, m); refuted beyond the margin
    ("equivalence", (-0.9, 0.9), (-0.7, 0.7), TTest(0.0, 0.4, 20), REPRODUCED),
    ("equivalence", (2.5, 5.0), (2.8, 4.7), TTest(3.7, 0.5, 20), NOT_REPRODUCED),
    ("equivalence", (0.5, 3.0), (0.7, 2.8), TTest(1.7, 0.6, 20), INCONCLUSIVE),  # different from 0, not beyond 2
    # noninferiority: a not worse than b by m
    ("noninferiority", (-1.5, 1.0), (-1.2, 0.8), TTest(-0.2, 0.5, 20), REPRODUCED),
    ("noninferiority", (-5.0, -2.5), (-4.7, -2.8), TTest(-3.7, 0.5, 20), NOT_REPRODUCED),
    ("superiority", (0.5, 2.0), (0.7, 1.8), None, INCONCLUSIVE),  # one seed: no test, no verdict
])
def test_the_verdict_rule(kind, ci, ci_tost, test, verdict):
    assert decide(kind, ci, ci_tost, test, margin=2.0)[0] == verdict


# --- pairing ---------------------------------------------------------------------------------------------------

def test_pairing_on_the_shared_test_starts_reveals_an_effect_the_episode_spread_hides():
    a, b = arms(effect=2.0, seeds=5, episodes=30, sd_seed=0.3, sd_episode=10.0, sd_noise=0.5, seed=5)
    unpaired = sps.ttest_ind(a.to_numpy().ravel(), b.to_numpy().ravel())  # ignores that the starts are shared
    assert unpaired.pvalue > 0.05
    r = compare(pair(a, b))
    assert r.verdict == REPRODUCED and r.p < 0.01


def test_arms_pair_by_seed_where_they_share_seeds_else_by_episode():
    a, b = arms(effect=1.0, seeds=5)
    assert pair(a, b).by_seed and pair(a, b).n_seeds == (5,)
    assert pair(a, b.iloc[:4]).describe() == "4 x 50"  # the common seeds only
    one = pair(a, b.iloc[:1])  # a deterministic baseline run once: each arm keeps its seeds, paired by episode
    assert not one.by_seed and one.describe() == "5+1 seeds x 50 (episode-paired)"
    assert one.effect == pytest.approx(a.to_numpy().mean() - b.iloc[0].mean())
    assert compare(one).verdict == INCONCLUSIVE  # one seed of b: its seed variance is unknown, so no test
    with pytest.raises(ValueError, match="different episodes"):
        pair(a, b.iloc[:, :10])


def test_two_deterministic_arms_are_tested_over_the_episodes_alone():
    rng = np.random.default_rng(8)
    a, b = (pd.DataFrame(rng.normal(mu, 3.0, (1, 40))) for mu in (1.5, 0.0))  # one trial each: no seed to vary
    assert t_test(pair(a, b)) is None  # one seed of an arm that could vary: its seed variance is unknown
    seedless = replace(pair(a, b), seedless=True)
    ref = sps.ttest_rel(a.iloc[0], b.iloc[0])
    test = t_test(seedless)
    assert test.df == 39 and test.two_sided() == pytest.approx(ref.pvalue)
    assert compare(seedless).p == pytest.approx(ref.pvalue)
    plan = power.plan(components(seedless), 1, 40, "superiority", seedless=True)
    assert plan.seeds_needed is None and plan.episodes_needed > 40  # only more episodes can settle it
    assert plan.describe() == f"{plan.episodes_needed} ep (deterministic arms: seeds add nothing)"


# --- the bootstrap and the test --------------------------------------------------------------------------------

def nested_bootstrap(d: np.ndarray, n: int, rng: np.random.Generator) -> np.ndarray:
    """Seeds, then episodes independently within each seed: what stats.bootstrap deliberately does not do."""
    s, e = d.shape
    rows = rng.integers(0, s, (n, s))
    cols = rng.integers(0, e, (n, s, e))
    return d[rows[..., None], cols].mean(axis=(1, 2))


def test_the_two_way_bootstrap_keeps_the_shared_episode_effect_the_nested_one_loses():
    rng = np.random.default_rng(6)
    d = np.tile(rng.normal(0, 1.0, 40), (5, 1)) + rng.normal(0, 0.1, (5, 40))  # the same starts in every seed
    paired = Paired((Block(1.0, d),), True, ((),))
    crossed = bootstrap(paired).std()
    true_se = d.mean(axis=0).std(ddof=1) / np.sqrt(40)  # the test set's sampling error
    assert crossed == pytest.approx(true_se, rel=0.1)
    assert t_test(paired).se == pytest.approx(true_se, rel=0.05)
    assert nested_bootstrap(d, 4000, rng).std() < crossed / 2  # shrunk by ~sqrt(5 seeds)


def test_the_t_test_is_students_on_seed_means_when_only_seeds_vary():
    rng = np.random.default_rng(7)
    seed_effects = rng.normal(1.0, 1.0, 6)
    a = pd.DataFrame(np.tile(seed_effects[:, None], (1, 20)))
    test = t_test(pair(a, a * 0.0))
    ref = sps.ttest_1samp(seed_effects, 0.0)
    assert test.df == pytest.approx(5) and test.two_sided() == pytest.approx(ref.pvalue)


def test_effect_sizes_are_the_mean_difference_and_it_over_the_sd_of_one_paired_difference():
    a, b = arms(effect=3.0, seeds=20, episodes=200, sd_seed=1.0, sd_episode=4.0, sd_noise=2.0, seed=8)
    r = compare(pair(a, b), n_resamples=2000)
    comp = components(pair(a, b))
    assert comp.seed == pytest.approx(2.0, rel=0.6) and comp.residual == pytest.approx(8.0, rel=0.2)
    assert comp.episode < 0.3  # pairing removed the shared starts: sd 4 in each arm, ~0 in the difference
    assert r.d == pytest.approx(3.0 / np.sqrt(10.0), rel=0.25)  # two arms' seed (1+1) and noise (4+4) variances


# --- power -----------------------------------------------------------------------------------------------------

def test_power_of_a_seed_only_design_matches_the_one_sample_t_test_table():
    # d = 1 (effect 2, sd 2) needs n = 10 for 80% power, two-sided alpha 0.05 (one-sample / paired t-test).
    assert power.seeds_needed(Components(seed=4.0, episode=0.0, residual=0.0), 50, "superiority", margin=2.0) == 10
    assert power.episodes_needed(Components(seed=0.0, episode=4.0, residual=0.0), 5, "superiority", margin=2.0) == 10
    assert power.seeds_needed(Components(0.0, 100.0, 0.0), 4, "superiority", margin=2.0) is None  # episodes bind


def test_a_plan_beyond_the_search_bounds_is_found_with_larger_ones_and_costed_in_trial_hours():
    comp = Components(seed=400.0, episode=0.0, residual=0.0)  # sd 20 per seed: d = 0.1 at effect 2
    assert power.plan(comp, 5, 50, "superiority").describe() == "> 200 seeds at 50 ep, or > 2000 ep at 5 seeds"
    pl = power.plan(comp, 5, 50, "superiority", max_seeds=5000)
    assert pl.seeds_needed == power.seeds_needed(comp, 50, "superiority", max_seeds=5000) > 200
    # tom: 100 s a trial, 80 of them on the 50 test episodes; mb_i: 300 s, 50 on them
    tom = power.trial_cost(pd.DataFrame({"wall_time": [100.0, 100.0, 900.0], "eval_time": [80.0, 80.0, 880.0]}), 50)
    mb_i = power.trial_cost(pd.DataFrame({"wall_time": [300.0], "eval_time": [50.0]}), 50)
    assert (tom.fixed, tom.per_episode, mb_i.seconds(100)) == (20.0, 1.6, 350.0)  # medians: the 900 s compile ignored
    cost = power.Cost.of(power.Plan(50, 5, 41, 150), tom, mb_i)
    assert cost.more_seeds == pytest.approx(36 * 400 / 3600)  # 36 new seeds of both arms at 50 episodes
    assert cost.more_episodes == pytest.approx(5 * (20 + 1.6 * 150 + 250 + 150) / 3600)  # both re-run at 150
    assert power.Plan(50, 5, 41, 150).describe(cost) == "41 seeds x 50 ep (~4 trial-h), or 5 seeds x 150 ep (~0.92 trial-h)"
    oracle = power.TrialCost(0.0, 2.0, deterministic=True)
    assert power.Cost.of(power.Plan(50, 5, 6, 100), tom, oracle).more_episodes == pytest.approx((5 * 180 + 200) / 3600)
    assert power.Plan(50, 5, 3, None).describe(power.Cost.of(power.Plan(50, 5, 3, None), tom, mb_i)) == \
        "3 seeds x 50 ep (no new trials), or > 2000 ep at 5 seeds"
    small = power.Plan(50, 5, 3, 30)  # the pilot has the power already (inconclusive by chance): neither needs trials
    assert small.describe(power.Cost.of(small, tom, mb_i)) == "3 seeds x 50 ep (no new trials), or 5 seeds x 30 ep " \
        "(no new trials)"
    unknown = power.trial_cost(pd.DataFrame({"wall_time": [100.0], "eval_time": [float("nan")]}), 50)
    assert (unknown.fixed, unknown.per_episode) == (0.0, 2.0)  # no split recorded: all of it scales with episodes
    # pilots of different sizes (a follow-up's trials beside the 50-episode ones): per trial, then the median
    mixed = power.trial_cost(pd.DataFrame({"wall_time": [70.0, 120.0, 130.0], "eval_time": [50.0, 100.0, 110.0]}),
                             pd.Series([50, 500, 500]))
    assert (mixed.fixed, mixed.per_episode) == (20.0, pytest.approx(0.22))  # 1.0, 0.2 and 0.22 s per episode
    # the rest is each trial's own wall less test time (80, 10, 20 s): not the median wall less the median test time
    apart = power.trial_cost(pd.DataFrame({"wall_time": [100.0, 110.0, 300.0], "eval_time": [20.0, 100.0, 280.0]}),
                             pd.Series([50, 500, 500]))
    assert apart.fixed == 20.0


def test_more_test_episodes_are_priced_along_the_measured_curve_of_the_arms_planner():
    # measured test seconds that grow as E^0.8: 4x the episodes cost 4^0.8 = 3.03x the time
    measured = {e: 0.5 * e ** 0.8 for e in (50, 100, 200, 400, 800)}
    curve = power.EpisodeCurve(power.fit_exponent({1: 99.0, 25: 99.0, **measured}))  # fitted from E = 50 up
    assert curve.exponent == pytest.approx(0.8)
    assert (curve(50), curve(200)) == (50.0, pytest.approx(50 * 4 ** 0.8))  # episodes at the 50-episode rate
    tom = power.trial_cost(pd.DataFrame({"wall_time": [100.0], "eval_time": [80.0]}), 50, growth=curve)
    assert tom.seconds(200) == pytest.approx(20.0 + 1.6 * 50 * 4 ** 0.8)  # 262 s; linear would say 340
    assert power.TrialCost(20.0, 1.6).seconds(200) == pytest.approx(340.0)
    # pilots of different sizes agree once each is brought to the 50-episode rate: 80 s at 50, 80 * 4^0.8 at 200
    mixed = power.trial_cost(pd.DataFrame({"wall_time": [100.0, 20.0 + 80 * 4 ** 0.8], "eval_time": [80.0, 80 * 4 ** 0.8]}),
                             pd.Series([50, 200]), growth=curve)
    assert (mixed.fixed, mixed.per_episode) == (pytest.approx(20.0), pytest.approx(1.6))
    with pytest.raises(ValueError, match="two points at E >= 50"):
        power.fit_exponent({1: 10.0, 25: 15.0, 50: 20.0})


def test_the_episode_curves_are_fitted_to_the_benchmarks_measurements_and_cover_every_planning_learner(tmp_path):
    path = tmp_path / "episode_cost.json"
    path.write_text('{"test_cpu_s": {"tom": {"50": 20.0, "200": 40.0}}}')  # 4x the episodes, 2x the time
    curves = power.episode_curves(path)
    assert curves["tom"].exponent == pytest.approx(0.5)
    assert power.curve_of("tom", curves) is curves["tom"] and power.curve_of("mb_i", curves) is None
    assert power.episode_curves(tmp_path / "missing.json") == {}  # without the file: linear
    committed = power.episode_curves()  # benchmarks/results/episode_cost.json
    assert set(power.CURVE_OF.values()) <= set(committed)
    assert power.curve_of("ppo", committed) is None  # a policy's rollouts: linear


def test_the_fewest_seeds_are_found_where_power_rises_and_falls_again_with_more_seeds():
    comp = Components(seed=1.78, episode=0.152, residual=0.192)  # at 2 episodes the df falls to 1 with many seeds
    assert power.power(comp, 7, 2, "equivalence") >= 0.8 > power.power(comp, 200, 2, "equivalence")
    assert power.seeds_needed(comp, 2, "equivalence") == 7 and power.power(comp, 6, 2, "equivalence") < 0.8
    tight = Components(seed=0.01, episode=0.01, residual=0.01)
    assert power.seeds_needed(tight, 50, "equivalence") == 2  # the grid's first point already suffices
    assert power.seeds_needed(comp, 2, "equivalence", max_seeds=6) is None  # none of 2..6 does
    assert power.seeds_needed(comp, 50, "equivalence", max_seeds=1) is None  # an empty search


def test_where_neither_more_seeds_nor_more_episodes_alone_suffice_the_cheapest_design_has_more_of_both():
    comp = Components(seed=16.0, episode=400.0, residual=100.0)  # 50 episodes leave sd 2.8; 5 seeds leave sd 1.8
    pl = power.plan(comp, 5, 50, "superiority", max_seeds=10**6, max_episodes=10**7)
    assert pl.seeds_needed is None and pl.episodes_needed is None  # each alone is bounded away from 80%
    tom = power.TrialCost(fixed=20.0, per_episode=1.0)
    both = power.cheapest(comp, 5, 50, "superiority", tom, tom)
    assert both.seeds > 5 and both.episodes > 50 and power.power(comp, both.seeds, both.episodes, "superiority") >= 0.8
    assert both.hours == pytest.approx(power.design_hours(tom, tom, both.seeds, both.episodes, 5, 50))
    grid = sorted({5, 200, *(int(round(x)) for x in np.geomspace(5, 200, 40))})  # every design the search weighs
    costs = [power.design_hours(tom, tom, s, max(e, 50), 5, 50) for s in grid
             if (e := power.episodes_needed(comp, s, "superiority")) is not None]
    assert both.hours == min(costs) and len(costs) > 3
    line = power.advice(comp, 5, 50, "superiority", tom, tom).text
    assert line.endswith(f"; both: {both.describe()}") and line.startswith("> 200 seeds at 50 ep, or > 2000 ep")


def test_a_design_with_more_of_both_is_offered_where_it_costs_less_than_either_alone():
    comp = Components(seed=1.0, episode=20.0, residual=200.0)  # either alone can do it: 56 seeds, or 447 episodes
    cheap = power.TrialCost(fixed=1.0, per_episode=0.5)  # re-running a trial costs little
    assert power.advice(comp, 5, 50, "superiority", cheap, cheap).text == \
        "56 seeds x 50 ep (~0.74 trial-h), or 5 seeds x 447 ep (~0.62 trial-h); both: 10 seeds x 110 ep (~0.31 trial-h)"
    dear = power.TrialCost(fixed=1000.0, per_episode=0.5)  # a trial trains for 1000 s: more episodes alone win
    assert power.advice(comp, 5, 50, "superiority", dear, dear).text == \
        "56 seeds x 50 ep (~29 trial-h), or 5 seeds x 447 ep (~3.4 trial-h)"
    assert power.advice(comp, 5, 50, "superiority", cheap, cheap).hours == pytest.approx(0.31, abs=0.005)  # both
    assert power.advice(comp, 5, 50, "superiority", dear, dear).hours == pytest.approx(3.4, abs=0.05)  # the cheaper
    assert power.total([power.advice(comp, 5, 50, "superiority", c, c) for c in (cheap, dear)] + [None]) == \
        "# in all: ~4 trial-hours for the 2 rows with a priced plan (2 of them need new trials); 1 row without one " \
        "(beyond these bounds, one seed, no pilot, or an unknown trial cost)"


@pytest.mark.parametrize("kind, effect", [("superiority", 1.0), ("equivalence", 0.0)])
def test_the_planned_design_reaches_the_target_power_in_simulated_verdicts(kind, effect):
    comp = Components(seed=1.0, episode=1.0, residual=4.0)
    seeds = power.seeds_needed(comp, 20, kind, margin=1.0)
    assert 3 <= seeds <= 40 and power.power(comp, seeds - 1, 20, kind, margin=1.0) < 0.8  # the fewest that do
    rng = np.random.default_rng(9)
    hits = 0
    for _ in range(200):
        d = effect + rng.normal(0, 1, (seeds, 1)) + rng.normal(0, 1, (1, 20)) + rng.normal(0, 2, (seeds, 20))
        hits += compare(pair(pd.DataFrame(d), pd.DataFrame(np.zeros_like(d))), kind, margin=1.0, n_resamples=1000,
                        seed=int(rng.integers(1 << 30))).verdict == REPRODUCED
    assert 0.7 <= hits / 200 <= 0.92
