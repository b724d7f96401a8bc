"""Tests of analysis/stats.py against hand-computed cases (run by scripts/test.sh via pytest)."""
import numpy as np
import pytest

from analysis import stats


def test_trailing_mean_averages_up_to_window_previous_values():
    assert np.allclose(stats.trailing_mean([1, 2, 3, 4], 2), [1, 1.5, 2.5, 3.5])
    assert np.allclose(stats.trailing_mean([1, 2, 3], 1), [1, 2, 3])
    with pytest.raises(ValueError):
        stats.trailing_mean([1], 0)


def test_episodes_to_threshold_with_and_without_smoothing():
    episodes, values = [100, 200, 300, 400], [0, 0.5, 0.9, 0.95]
    assert stats.episodes_to_threshold(episodes, values, 0.9) == 300
    # trailing means of 2: 0, 0.25, 0.7, 0.925
    assert stats.episodes_to_threshold(episodes, values, 0.9, window=2) == 400
    assert stats.episodes_to_threshold(episodes, values, 0.99) is None


def test_episodes_to_fraction_of_max():
    # max 1.0 -> level 0.95, first reached at 300
    assert stats.episodes_to_fraction_of_max([100, 200, 300, 400], [0, 0.5, 1.0, 0.8]) == 300


def test_area_under_curve_is_the_mean_over_the_episode_span():
    # (0+1)/2*10 + (1+1)/2*10 = 15 over a span of 20
    assert stats.area_under_curve([0, 10, 20], [0, 1, 1]) == pytest.approx(0.75)
    with pytest.raises(ValueError):
        stats.area_under_curve([5], [1])


def test_recovery_episodes_back_to_the_level_before_the_perturbation():
    episodes = [0, 10, 20, 30, 40, 50]
    values = [0.8, 0.8, 0.2, 0.5, 0.8, 0.9]
    # level 0.8; single evaluations: 0.8 again at episode 40
    assert stats.recovery_episodes(episodes, values, 20) == 20
    # pairs after the perturbation: 0.2, 0.35, 0.65, 0.85 -> episode 50
    assert stats.recovery_episodes(episodes, values, 20, window=2) == 30
    assert stats.recovery_episodes(episodes, [0.8, 0.8, 0.2, 0.3, 0.4, 0.5], 20) is None
    assert stats.recovery_episodes(episodes, values, 20, tolerance=0.35) == 10
    assert stats.recovery_episodes(episodes, values, 0) is None  # nothing before


def test_perturbation_response_level_dip_and_recovery():
    episodes = [0, 10, 20, 30, 40, 50]
    values = [0.8, 0.8, 0.2, 0.5, 0.8, 0.9]
    assert stats.perturbation_response(episodes, values, 20) == (0.8, 0.2, 20)
    level, lowest, back = stats.perturbation_response(episodes, values, 20, window=2)
    assert (level, back) == (0.8, 30) and lowest == pytest.approx(0.2)  # 0.2, 0.35, 0.65, 0.85
    # Never back: the lowest over every evaluation after it.
    assert stats.perturbation_response(episodes, [0.8, 0.8, 0.3, 0.2, 0.4, 0.5], 20) == (
        0.8, 0.2, None)
    # A later drop, after the recovery, is not the perturbation's dip.
    assert stats.perturbation_response(episodes, [0.8, 0.8, 0.5, 0.9, 0.1, 0.1], 20) == (
        0.8, 0.5, 10)
    assert stats.perturbation_response(episodes, values, 0) is None  # nothing before
    assert stats.perturbation_response(episodes, values, 60) is None  # nothing after yet


def test_forgetting_events_one_per_drop():
    c = [0.1, 0.5, 0.9, 0.9, 0.5, 0.4, 0.9, 0.3]
    # index 4: 0.9 -> 0.5 (event), 5 still down (same event), 6 recovered, 7: 0.9 -> 0.3
    assert stats.forgetting_events(c, drop=0.3, window=3) == [4, 7]
    assert stats.forgetting_events(c, drop=0.7, window=3) == []


def test_episodes_until_rise():
    episodes, p = [0, 10, 20, 30], [0.1, 0.1, 0.2, 0.5]
    assert stats.episodes_until_rise(episodes, p, 0, 0.3) == 30
    assert stats.episodes_until_rise(episodes, p, 0, 0.5) is None


def test_iqm_cuts_a_quarter_from_each_end():
    assert stats.iqm([1, 2, 3, 4, 5, 6, 7, 8]) == pytest.approx(4.5)  # mean of 3..6
    assert stats.iqm([1, 2, 3, 100]) == pytest.approx(2.5)  # the outlier is cut
    assert stats.iqm([[1, 2], [3, 4]]) == pytest.approx(2.5)  # flattened


def test_stratified_bootstrap_resamples_within_each_task():
    # Runs are resampled per task: each task column keeps its constant value, so the mean of
    # every resample is 0.5 exactly. An unstratified resampling of all six scores would vary.
    scores = np.array([[0.0, 1.0], [0.0, 1.0], [0.0, 1.0]])
    point, low, high = stats.stratified_bootstrap_ci(scores, statistic=np.mean, reps=200)
    assert (point, low, high) == (0.5, 0.5, 0.5)
    # A varying task gives a proper interval around the point estimate.
    scores = np.array([[0.0], [1.0], [2.0], [3.0]])
    point, low, high = stats.stratified_bootstrap_ci(scores, statistic=np.mean, reps=2000)
    assert point == pytest.approx(1.5)
    assert 0.0 <= low < point < high <= 3.0
    # Reproducible for a seed.
    assert stats.stratified_bootstrap_ci(scores, reps=300, seed=3) == \
        stats.stratified_bootstrap_ci(scores, reps=300, seed=3)


def test_probability_of_improvement_counts_ties_as_half():
    # 9 pairs: 4 greater, 1 equal -> (4 + 0.5) / 9
    assert stats.probability_of_improvement([1, 2, 3], [0, 2, 4]) == pytest.approx(0.5)
    assert stats.probability_of_improvement([2, 3], [1, 1]) == pytest.approx(1.0)
    x = np.array([[2, 1], [3, 2], [4, 3]])
    y = np.array([[1, 0], [1, 2], [1, 4]])
    # task 0: all greater -> 1; task 1: pairs (1,0)>,(1,2)<,(1,4)<,(2,0)>,(2,2)=,(2,4)<,
    # (3,0)>,(3,2)>,(3,4)< -> (4 + 0.5)/9 = 0.5; mean 0.75
    assert stats.probability_of_improvement(x, y) == pytest.approx(0.75)


def test_welch_t_test_hand_computed():
    # means 2 and 5, variances 1 and 1: t = -3 / sqrt(1/3 + 1/3) = -3.674; df = 4
    result = stats.welch_t_test([1, 2, 3], [4, 5, 6])
    assert result["t"] == pytest.approx(-3.0 / np.sqrt(2.0 / 3.0))
    assert 0.020 < result["p"] < 0.023  # two-sided p of t = 3.674 at 4 degrees of freedom
    assert (result["n_x"], result["n_y"]) == (3, 3)
    assert np.isnan(stats.welch_t_test([1], [2, 3])["p"])
    # Two constant samples (two seeds that both end at 0.25 vs both at 0.255): no variance to
    # test against, so no p (scipy would say 0, i.e. certainty).
    assert np.isnan(stats.welch_t_test([0.255, 0.255], [0.25, 0.25])["p"])


def test_mann_whitney_exact_for_separated_samples():
    # U = 0; exact two-sided p = 2 / C(6, 3) = 0.1
    result = stats.mann_whitney_u([1, 2, 3], [4, 5, 6])
    assert result["u"] == 0
    assert result["p"] == pytest.approx(0.1)
    assert (result["n_x"], result["n_y"]) == (3, 3)


def test_finals_equal_up_to_float32_storage_are_ties():
    # Two seeds' last three evaluations as the engine stores them (float32): both sum to 0.725,
    # but their float64 means differ in the 8th digit (seen in nn_precision/quick.h5).
    a = float(np.mean(np.array([0.225, 0.25, 0.25], dtype=np.float32).astype(float)))
    b = float(np.mean(np.array([0.2, 0.275, 0.25], dtype=np.float32).astype(float)))
    assert a != b
    assert stats.mann_whitney_u([a], [b])["u"] == 0.5  # a tie, not an order
    assert stats.probability_of_improvement([a], [b]) == 0.5
    assert np.isnan(stats.welch_t_test([a, a], [b, b])["p"])  # both constant
    # Equal values near a 6th-decimal boundary (307/570: 190 evaluation episodes, window 3) a
    # float32 step apart: rounding to 6 decimals split them (0.538596 / 0.538597), grouping not.
    c = 307 / 570
    assert stats.mann_whitney_u([c], [c + 1.5e-8])["u"] == 0.5
    # Neighbours within the tolerance are one tie even when the run spans more than it (a
    # group measured from its start would split 0.5 + 0.8e-6 and 0.5 + 1.5e-6).
    assert stats.mann_whitney_u([0.5, 0.5 + 1.5e-6], [0.5 + 0.8e-6])["u"] == 1.0
    # Per task, and the caller's arrays are left as they were.
    x, y = np.array([[0.3, 0.7]]), np.array([[0.3 + 1e-8, 0.1]])
    assert stats.probability_of_improvement(x, y) == 0.75
    assert x[0, 0] == 0.3 and y[0, 0] == 0.3 + 1e-8
    # A real difference of 1e-4 (far above float32 noise, far below one evaluation's 1/40) stays.
    assert stats.probability_of_improvement([0.2501], [0.25]) == 1.0
    assert stats.probability_of_improvement([0.25, 0.26], [0.2600004, 0.3]) == 0.125


def test_mean_std_leaves_out_none_and_has_none_without_values():
    # The sample std (ddof 1) since the reports say "mean ± sample std": sqrt(0.5), where the
    # population std (ddof 0) printed before was 0.5.
    assert stats.mean_std([1.0, None, 2.0]) == (1.5, pytest.approx(np.sqrt(0.5)))
    assert stats.mean_std([None, None]) == (None, None)
    assert stats.mean_std([]) == (None, None)
    assert all(type(v) is float for v in stats.mean_std([1, 2, 4]))


def test_sample_std_is_numpys_ddof_1_and_undefined_for_one_value():
    assert stats.sample_std([1.0, 2.0]) == pytest.approx(np.sqrt(0.5))
    assert stats.sample_std([2, 4, 4, 4, 5, 5, 7, 9]) == pytest.approx(np.sqrt(32 / 7))
    assert np.isnan(stats.sample_std([0.5])) and np.isnan(stats.sample_std([]))
    mean, std = stats.mean_std([0.2, None, 0.4])
    assert (mean, std) == (pytest.approx(0.3), pytest.approx(np.std([0.2, 0.4], ddof=1)))
    mean, std = stats.mean_std([0.7])
    assert mean == 0.7 and np.isnan(std)  # printed n/a: one seed has no spread to estimate


def test_compare_methods_prints_mean_and_sample_std():
    from analysis import compare_methods
    # Sample std (ddof 1): 212 and 0.046; with the population std before, 1.5e+02 and 0.033.
    assert compare_methods.mean_std_text([1200, None, 1500]) == "1350 +/- 2.1e+02 (n=2)"
    assert compare_methods.mean_std_text([0.355, 0.42]) == "0.3875 +/- 0.046 (n=2)"
    assert compare_methods.mean_std_text([0.5]) == "0.5 +/- n/a (n=1)"  # no spread from one seed
    assert compare_methods.mean_std_text([None]) == "-"
