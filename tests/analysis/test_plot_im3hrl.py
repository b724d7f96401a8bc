"""Tests of analysis/plot_im3hrl.py's seed aggregation on hand-made series (a trial is any
mapping of dataset paths to arrays, as an h5py group is)."""
import numpy as np
import pytest

from analysis import plot_im3hrl


def trial(values):
    values = np.asarray(values, dtype=float)
    return {"train/episode": np.arange(len(values)) * 100, "train/x": values}


def test_seed_band_is_the_mean_min_and_max_over_the_rows_every_seed_holds():
    # Seed 1 is 3 rows longer (a growing .part file): the band stops where seed 0 ends.
    info = {"trials": {0: trial(np.ones(12)), 1: trial(np.full(15, 3.0))}}
    x, mean, lo, hi, seeds = plot_im3hrl.seed_band(info, "x")
    assert seeds == 2 and len(x) == 12 and x[-1] == pytest.approx(1.1)  # x10^3 episodes
    assert np.allclose(mean, 2.0) and np.allclose(lo, 1.0) and np.allclose(hi, 3.0)


def test_seed_band_smooths_each_seed_then_skips_rows_no_seed_has():
    # k = 2: each seed's row i is the mean of its rows i-1 and i, NaN rows left out of it.
    nan = np.nan
    info = {"trials": {0: trial([nan, nan, 2.0, 4.0]), 1: trial([nan, nan, nan, 8.0])}}
    _, mean, lo, hi, _ = plot_im3hrl.seed_band(info, "x", k=2)
    assert np.isnan(mean[0]) and np.isnan(lo[1]) and np.isnan(hi[1])
    assert mean[2] == pytest.approx(2.0)  # seed 1 has no value yet
    assert (mean[3], lo[3], hi[3]) == (pytest.approx(5.5), 3.0, 8.0)  # seeds 3 and 8


def test_seed_band_of_a_series_no_seed_records_or_all_nan_is_none_and_titles_count_the_seeds():
    assert plot_im3hrl.seed_band({"trials": {0: trial([1.0])}}, "y") is None
    assert plot_im3hrl.seed_band({"trials": {0: trial([np.nan] * 3)}}, "x") is None
    # A seed of a growing .part with no rows yet does not hide the others'.
    _, mean, _, _, seeds = plot_im3hrl.seed_band(
        {"trials": {0: trial([]), 1: trial([2.0, 2.0])}}, "x")
    assert seeds == 1 and np.allclose(mean, 2.0)
    assert plot_im3hrl.seeds_title([]) == ""  # nothing drawn
    assert plot_im3hrl.seeds_title([1, 1]) == "1 seed"
    assert plot_im3hrl.seeds_title([2, 3, 2]) == "mean of 2/3 seeds, band min-max"
