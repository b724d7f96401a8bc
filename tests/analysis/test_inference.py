"""Tests of analysis/stats.py's tests between methods, multiplicity correction and bootstrap CIs:
hand-enumerated small cases, and scipy's own implementation where scipy has the same test
(scipy.stats.permutation_test with n_resamples=np.inf enumerates every relabeling)."""
import numpy as np
import pytest
from scipy import stats as sps

from analysis import stats


def abs_mean_difference(x, y, axis=-1):
    return np.abs(np.mean(x, axis=axis) - np.mean(y, axis=axis))


def abs_mean_paired_difference(x, y, axis=-1):
    return np.abs(np.mean(x - y, axis=axis))


def scipy_exact(x, y, permutation_type):
    """scipy's exact p of |difference of means| (alternative "greater" on the absolute value is
    our two-sided definition; scipy's "two-sided" doubles the smaller tail instead)."""
    statistic = abs_mean_difference if permutation_type == "independent" else \
        abs_mean_paired_difference
    return sps.permutation_test((x, y), statistic, permutation_type=permutation_type,
                                n_resamples=np.inf, alternative="greater", vectorized=True).pvalue


# Seed sets of the pre-registered study and its committed files: 2 vs 2 up to 8 vs 8 (12 870
# relabelings), unequal sizes (IM3HRL's 8 seeds against a control's 4) included; scipy needs 2
# per sample (1 vs 3 is enumerated by hand below).
SIZES = [(2, 2), (3, 3), (2, 3), (3, 2), (2, 5), (4, 4), (8, 4), (5, 7), (8, 8)]
TIES = ([0.355, 0.355, 0.4, 0.3], [0.355, 0.285, 0.29, 0.28])


def test_permutation_test_hand_enumerated():
    # 2 vs 2: the 6 choices of x among (1, 2, 3, 4) give differences -2, -1, 0, 0, 1, 2; the
    # observed -2 and its mirror are as extreme: p = 2/6.
    r = stats.permutation_test([1, 2], [3, 4])
    assert (r["diff"], r["p"], r["method"], r["relabelings"]) == (-2.0, pytest.approx(1 / 3),
                                                                  "exact", 6)
    # 3 vs 3 separated: only (1, 2, 3) and (4, 5, 6) reach |3| of the 20 relabelings.
    r = stats.permutation_test([1, 2, 3], [4, 5, 6])
    assert (r["p"], r["relabelings"], r["n_x"], r["n_y"]) == (pytest.approx(0.1), 20, 3, 3)
    # 1 vs 3 (and 3 vs 1, which enumerates the other sample's index sets): x = 1, 2, 3, 4 give
    # -2, -2/3, 2/3, 2: p = 2/4.
    assert stats.permutation_test([4], [1, 2, 3])["p"] == pytest.approx(0.5)
    r = stats.permutation_test([1, 2, 3], [4])
    assert (r["diff"], r["p"]) == (-2.0, pytest.approx(0.5))
    # A tie: x = (1, 1) vs y = (1, 2); every relabeling has |difference| 0.5 -> p = 1.
    assert stats.permutation_test([1, 1], [1, 2])["p"] == pytest.approx(1.0)
    assert stats.permutation_test([0.3, 0.3], [0.3, 0.3])["p"] == 1.0  # all equal
    assert np.isnan(stats.permutation_test([], [1, 2])["p"])


@pytest.mark.parametrize("n, m", SIZES)
def test_permutation_test_equals_scipys_exact_enumeration(n, m):
    rng = np.random.default_rng(10 * n + m)
    x = np.round(rng.uniform(0.2, 0.6, n), 3)  # rounded: some values tie
    y = np.round(rng.uniform(0.1, 0.5, m), 3)
    r = stats.permutation_test(x, y)
    assert r["method"] == "exact"
    assert r["p"] == pytest.approx(scipy_exact(x, y, "independent"), rel=1e-12)
    if n == m:  # a symmetric null: scipy's doubled smaller tail is the same p
        two_sided = sps.permutation_test((x, y), lambda a, b, axis: np.mean(a, axis) - np.mean(
            b, axis), n_resamples=np.inf, vectorized=True).pvalue
        assert r["p"] == pytest.approx(two_sided, rel=1e-12)


def test_permutation_test_with_ties_where_mann_whitney_is_approximate():
    # Three seeds at 0.355 (float32 means of 5 evaluations): scipy's Mann-Whitney U sees ties and
    # switches from its exact distribution to the normal approximation; the permutation test
    # enumerates all 70 relabelings, the ties among them, and is exact.
    x, y = TIES
    r = stats.permutation_test(x, y)
    assert (r["method"], r["relabelings"]) == ("exact", 70)
    assert r["p"] == pytest.approx(scipy_exact(x, y, "independent"), rel=1e-12)
    assert r["diff"] == pytest.approx(0.3525 - 0.3025)
    mwu = sps.mannwhitneyu(x, y, alternative="two-sided")
    assert mwu.pvalue == pytest.approx(sps.mannwhitneyu(x, y, alternative="two-sided",
                                                        method="asymptotic").pvalue)
    assert stats.mann_whitney_u(x, y)["p"] == pytest.approx(mwu.pvalue)  # what the report shows
    # The same data as the engine stores them (float32, then means in float64) give the same p.
    x32 = np.array(x, dtype=np.float32).astype(float)
    y32 = np.array(y, dtype=np.float32).astype(float)
    assert stats.permutation_test(x32, y32)["p"] == pytest.approx(r["p"], rel=1e-12)


def test_permutation_test_beyond_the_exact_limit_is_monte_carlo_with_a_fixed_seed():
    rng = np.random.default_rng(3)
    x, y = rng.normal(0.4, 0.1, 12), rng.normal(0.3, 0.1, 12)  # C(24, 12) = 2 704 156
    r = stats.permutation_test(x, y)
    assert (r["method"], r["relabelings"]) == ("monte-carlo", 100_000)
    assert stats.permutation_test(x, y)["p"] == r["p"]  # reproducible
    reference = sps.permutation_test((x, y), abs_mean_difference, n_resamples=100_000,
                                     alternative="greater", vectorized=True, random_state=1)
    assert abs(r["p"] - reference.pvalue) < 0.01
    # Below the limit the same test is exact; forced to sample, it agrees within its error.
    x, y = x[:6], y[:6]
    exact, sampled = stats.permutation_test(x, y), stats.permutation_test(x, y, max_exact=100)
    assert (exact["method"], sampled["method"]) == ("exact", "monte-carlo")
    assert abs(exact["p"] - sampled["p"]) < 0.005


def test_paired_permutation_test_hand_enumerated():
    # d = (1, 2, 3): the 8 sign patterns sum to +-6, +-4, +-2, 0, 0; |6| twice: p = 2/8.
    r = stats.paired_permutation_test([1, 2, 3], [0, 0, 0])
    assert (r["mean_difference"], r["p"], r["method"], r["flips"], r["n"]) == (
        2.0, 0.25, "exact", 8, 3)
    # A zero difference counts as a pair but flips to itself: d = (0, 1, 2) sums to +-3 in 4 of
    # the 8 patterns.
    assert stats.paired_permutation_test([1, 1, 2], [1, 0, 0])["p"] == 0.5
    # 2 pairs can never give p < 1/2.
    assert stats.paired_permutation_test([0.9, 0.8], [0.1, 0.2])["p"] == 0.5
    with pytest.raises(ValueError):
        stats.paired_permutation_test([1, 2], [1])


@pytest.mark.parametrize("n", [2, 3, 4, 5, 8, 10])
def test_paired_permutation_test_equals_scipys_exact_sign_flips(n):
    rng = np.random.default_rng(n)
    x = np.round(rng.uniform(0.2, 0.6, n), 2)
    y = np.round(x + rng.normal(0.05, 0.05, n), 2)  # rounded: zero and tied differences occur
    r = stats.paired_permutation_test(x, y)
    assert r["p"] == pytest.approx(scipy_exact(x, y, "samples"), rel=1e-12)


def test_paired_permutation_test_beyond_20_pairs_is_monte_carlo():
    rng = np.random.default_rng(0)
    x = rng.normal(0, 1, 24)
    r = stats.paired_permutation_test(x + 0.3, x + rng.normal(0, 0.5, 24))
    assert (r["method"], r["flips"]) == ("monte-carlo", 100_000) and 0 < r["p"] <= 1


def test_wilcoxon_signed_rank_against_scipy():
    # No zeros, no ties: scipy's exact distribution.
    x, y = [0.41, 0.52, 0.33, 0.65, 0.47, 0.58], [0.30, 0.55, 0.21, 0.44, 0.40, 0.29]
    r = stats.wilcoxon_signed_rank(x, y)
    reference = sps.wilcoxon(x, y, method="exact")
    assert (r["method"], r["statistic"]) == ("exact", reference.statistic)
    assert r["p"] == pytest.approx(reference.pvalue, rel=1e-12)
    # A zero difference is dropped ("wilcox") and the rest tested exactly; scipy 1.10's "exact"
    # would switch to the normal approximation for it.
    x0, y0 = x + [0.5], y + [0.5]
    r = stats.wilcoxon_signed_rank(x0, y0)
    assert (r["n"], r["n_nonzero"], r["method"]) == (7, 6, "exact")
    assert r["p"] == pytest.approx(reference.pvalue, rel=1e-12)
    # Many pairs without ties: scipy's exact distribution up to 50, its normal approximation above.
    rng = np.random.default_rng(1)
    d = rng.normal(0.1, 1, 60)
    assert stats.wilcoxon_signed_rank(d[:30], np.zeros(30))["p"] == pytest.approx(
        sps.wilcoxon(d[:30], method="exact").pvalue)
    r = stats.wilcoxon_signed_rank(d, np.zeros(60))
    assert r["method"] == "approx"
    assert r["p"] == pytest.approx(sps.wilcoxon(d, method="approx").pvalue)


def test_wilcoxon_signed_rank_with_tied_differences_is_exact_given_the_midranks():
    # d = (1, 1, 2): midranks 1.5, 1.5, 3, all positive (W- = 0); of the 8 sign patterns of the
    # ranks only all + and all - reach |6|: p = 2/8.
    r = stats.wilcoxon_signed_rank([1, 1, 2], [0, 0, 0])
    assert (r["statistic"], r["p"], r["method"]) == (0.0, 0.25, "exact (midranks)")
    # Against scipy's exact sign-flip enumeration of the signed midranks.
    x, y = TIES
    d = np.array(x) - np.array(y)
    d = d[d != 0]
    signed = np.sign(d) * sps.rankdata(np.round(np.abs(d), 9))
    reference = sps.permutation_test((signed,), lambda s, axis: np.abs(np.sum(s, axis=axis)),
                                     permutation_type="samples", n_resamples=np.inf,
                                     alternative="greater", vectorized=True)
    r = stats.wilcoxon_signed_rank(x, y)
    assert (r["n"], r["n_nonzero"]) == (4, 3)  # 0.355 - 0.355 dropped
    assert r["p"] == pytest.approx(reference.pvalue, rel=1e-12)
    assert np.isnan(stats.wilcoxon_signed_rank([0.3, 0.4], [0.3, 0.4])["p"])  # nothing to rank


def test_holm_adjusts_monotonically_caps_at_1_and_passes_nan():
    # sorted 0.01, 0.03, 0.04: 3 x 0.01, 2 x 0.03, max(0.06, 1 x 0.04)
    assert stats.holm([0.01, 0.04, 0.03]) == pytest.approx([0.03, 0.06, 0.06])
    assert stats.holm([0.04, 0.01]) == pytest.approx([0.04, 0.02])
    assert list(stats.holm([0.5, 0.6])) == [1.0, 1.0]
    adjusted = stats.holm([0.01, np.nan, 0.04])  # m = 2: the NaN is no hypothesis
    assert adjusted[0] == pytest.approx(0.02) and np.isnan(adjusted[1])
    assert adjusted[2] == pytest.approx(0.04)
    rng = np.random.default_rng(0)
    p = rng.uniform(0, 0.2, 7)
    adjusted = stats.holm(p)
    order = np.argsort(p)
    assert np.all(np.diff(adjusted[order]) >= 0) and np.all(adjusted >= p)
    assert stats.holm([]).size == 0


def test_bootstrap_ci_of_the_difference_resamples_each_method_apart():
    # Each method's seeds redrawn within the method: constant methods give a point interval (a
    # pooled resampling would mix them).
    assert stats.bootstrap_ci_difference([0.0, 0.0, 0.0], [1.0, 1.0]) == (-1.0, -1.0, -1.0)
    # x = (0, 1), y = (0): the resampled mean of x is 0, 0.5 or 1 with probability 1/4, 1/2, 1/4,
    # so the 2.5 and 97.5 % percentiles are 0 and 1.
    assert stats.bootstrap_ci_difference([0.0, 1.0], [0.0]) == (0.5, 0.0, 1.0)
    x, y = [0.41, 0.52, 0.33, 0.65], [0.30, 0.55, 0.21, 0.44]
    point, low, high = stats.bootstrap_ci_difference(x, y)
    assert point == pytest.approx(np.mean(x) - np.mean(y)) and low < point < high
    narrow = stats.bootstrap_ci_difference(x, y, confidence=0.5)
    assert low < narrow[1] < narrow[2] < high
    assert stats.bootstrap_ci_difference(x, y, seed=4) == stats.bootstrap_ci_difference(x, y,
                                                                                       seed=4)
    assert all(np.isnan(v) for v in stats.bootstrap_ci_difference([], y))


def test_probability_of_improvement_ci():
    assert stats.probability_of_improvement_ci([2, 3], [1, 1]) == (1.0, 1.0, 1.0)
    assert stats.probability_of_improvement_ci([1, 1], [1, 1]) == (0.5, 0.5, 0.5)  # ties: half
    # Stratified by task: task 0 always 1, task 1 always 0, whatever runs are redrawn.
    x, y = [[2, 0], [2, 0]], [[1, 1], [1, 1]]
    assert stats.probability_of_improvement_ci(x, y) == (0.5, 0.5, 0.5)
    x, y = [0.41, 0.52, 0.33, 0.65], [0.30, 0.55, 0.21, 0.44]
    point, low, high = stats.probability_of_improvement_ci(x, y)
    # 0.41 > 2 of y, 0.52 > 3, 0.33 > 2, 0.65 > 4: 11 of 16 pairs
    assert point == stats.probability_of_improvement(x, y) == 11 / 16
    assert 0.0 <= low < point < high <= 1.0
    # Float32 ties stay ties in every resampling.
    a = float(np.mean(np.array([0.225, 0.25, 0.25], dtype=np.float32).astype(float)))
    b = float(np.mean(np.array([0.2, 0.275, 0.25], dtype=np.float32).astype(float)))
    assert stats.probability_of_improvement_ci([a], [b]) == (0.5, 0.5, 0.5)


def test_iqm_over_runs_and_tasks_with_the_stratified_bootstrap():
    scores = np.random.default_rng(1).random((6, 3))
    # rliable's IQM of the 18 pooled scores, its CI the same resamplings as the loop version.
    point, low, high = stats.iqm_ci_over_runs_and_tasks(scores, reps=500, seed=2)
    assert point == pytest.approx(sps.trim_mean(scores.ravel(), 0.25))
    assert (point, low, high) == stats.stratified_bootstrap_ci(scores, stats.iqm, reps=500, seed=2)
    # Runs redrawn within each task: tasks that are constant over the runs keep their scores, so
    # every resampling has the same IQM (a pooled resampling would not).
    constant = np.array([[0.0, 0.5, 1.0, 1.0]] * 4)
    assert stats.iqm_ci_over_runs_and_tasks(constant) == (0.75, 0.75, 0.75)


def test_performance_profile_fraction_above_each_threshold():
    scores = np.array([[0.2, 1.0], [0.6, 0.0]])
    profiles = stats.performance_profile({"A": scores, "B": np.full((3, 2), 0.3, np.float32)},
                                         [0.0, 0.3, 0.5, 1.0])
    a, b = profiles["A"], profiles["B"]
    assert list(a["profile"]) == [0.75, 0.5, 0.5, 0.0] and a["scores"] == 4
    assert np.all(a["low"] <= a["profile"]) and np.all(a["profile"] <= a["high"])
    # 0.3 in float32 (0.30000001) is not above 0.3; constant tasks give a band of zero width.
    assert list(b["profile"]) == [1.0, 0.0, 0.0, 0.0]
    assert list(b["low"]) == list(b["high"]) == list(b["profile"])
    # A method's band does not depend on the other methods drawn.
    alone = stats.performance_profile({"A": scores}, [0.0, 0.3, 0.5, 1.0])["A"]
    assert list(alone["low"]) == list(a["low"]) and list(alone["high"]) == list(a["high"])
