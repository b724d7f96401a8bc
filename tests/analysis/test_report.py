"""Tests of the report's statistics columns (analysis/report.py) and the performance profile
(analysis/figures.py) on small result files whose numbers are known by construction."""
import argparse
import os

import h5py
import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

from analysis import figures, report, stats  # noqa: E402
from analysis import study as st  # noqa: E402
from test_figures import ramp, read_csv, run, write_result  # noqa: E402

OLD_COMPARISON_COLUMNS = [
    "study", "reference", "method", "measure", "reference_mean", "method_mean", "n_reference",
    "n_method", "welch_p", "mannwhitney_p", "p_reference_better", "weak"]
NEW_COMPARISON_COLUMNS = [
    "difference", "difference_low", "difference_high", "permutation_p", "permutation_method",
    "paired_n", "paired_p", "holm_p", "holm_family", "p_reference_better_low",
    "p_reference_better_high"]


def constant(reach, push, n=10):
    """A seed whose success is `reach` and `push` at every evaluation."""
    return {"success": np.tile([reach, push], (n, 1))}


def tables_of(path, level=0.75, window=1):
    args = argparse.Namespace(level=level, window=window, reference=None, tail=100,
                              forget_drop=0.2, forget_window=20, rise=0.05)
    return report.tables([st.load_study(path)], args)


@pytest.fixture
def three_methods(tmp_path):
    # IM3HRL (seeds 0, 1) reaches 0.75 at 200 and 400 episodes, CURIOUS (same seeds) at 600 and
    # 800, MHA (seeds 5, 6: no seed in common with IM3HRL) at 600 and 700.
    path = str(tmp_path / "study.h5")
    write_result(path, {"IM3HRL": {0: {"success": ramp(2)}, 1: {"success": ramp(4)}},
                        "CURIOUS": {0: {"success": ramp(6)}, 1: {"success": ramp(8)}},
                        "MHA": {5: {"success": ramp(6)}, 6: {"success": ramp(7)}}})
    return path


def test_comparison_columns_are_appended_after_the_old_ones(three_methods, tmp_path):
    out = str(tmp_path / "out")
    r = run(three_methods, "--out", out, "--level", "0.75", "--window", "1")
    assert r.returncode == 0, r.stderr
    rows = read_csv(os.path.join(out, "comparisons.csv"))
    assert list(rows[0]) == OLD_COMPARISON_COLUMNS + NEW_COMPARISON_COLUMNS
    with open(os.path.join(out, "report.md")) as f:
        text = f.read()
    header = next(line for line in text.splitlines() if line.startswith("| method | measure |"))
    assert header.startswith("| method | measure | IM3HRL | method's | n | Welch p | "
                             "Mann-Whitney p | P(reference better) | weak | difference [95 % CI] "
                             "| permutation p | paired p (n) | Holm p | "
                             "P(reference better) [95 % CI] |")
    assert "Holm-adjusted within the family of this table's comparisons of the same measure " \
           "(final: 2 comparisons, auc: 2 comparisons, to_level: 2 comparisons)" in text


def test_comparison_numbers_by_hand(three_methods):
    rows = {(r["method"], r["measure"]): r for r in tables_of(three_methods)["comparisons"]}
    curious = rows[("CURIOUS", "to_level")]
    # 200, 400 against 600, 800: difference -400. The resampled means are 200/300/400 and
    # 600/700/800, so the difference spans -600..-200; each end has probability 1/16 > 2.5 %.
    assert curious["difference"] == -400.0
    assert (curious["difference_low"], curious["difference_high"]) == (-600.0, -200.0)
    # Of the 6 relabelings of (200, 400, 600, 800) two are as extreme: p = 1/3.
    assert curious["permutation_p"] == pytest.approx(1 / 3)
    assert curious["permutation_method"] == "exact"
    # Seeds 0 and 1 pair the runs: differences -400, -400; 2 of the 4 sign patterns reach |400|.
    assert (curious["paired_n"], curious["paired_p"]) == (2, 0.5)
    # IM3HRL is faster in every seed pair, in every resampling: P = 1 [1, 1].
    assert (curious["p_reference_better"], curious["p_reference_better_low"],
            curious["p_reference_better_high"]) == (1.0, 1.0, 1.0)
    mha = rows[("MHA", "to_level")]
    assert (mha["paired_n"], mha["paired_p"]) == (0, None)  # no seed in common: not paired
    # Holm over the family of one measure: the two to_level comparisons.
    adjusted = stats.holm([curious["permutation_p"], mha["permutation_p"]])
    assert (curious["holm_p"], mha["holm_p"]) == (adjusted[0], adjusted[1])
    assert curious["holm_family"] == mha["holm_family"] == "to_level: 2 comparisons"
    # Both finals are 0.75 for every seed: no difference, p = 1.
    final = rows[("CURIOUS", "final")]
    assert (final["difference"], final["permutation_p"], final["paired_p"]) == (0.0, 1.0, 1.0)


def test_the_report_shows_the_new_columns(three_methods, tmp_path):
    out = str(tmp_path / "out")
    assert run(three_methods, "--out", out, "--level", "0.75", "--window", "1").returncode == 0
    with open(os.path.join(out, "report.md")) as f:
        lines = f.read().splitlines()
    curious = next(line for line in lines if line.startswith("| CURIOUS | to_level |"))
    assert curious.endswith("| -400 [-600, -200] | 0.333 | 0.5 (2) | 0.667 | 1 [1, 1] |"), curious
    mha = next(line for line in lines if line.startswith("| MHA | to_level |"))
    assert "| - |" in mha  # no paired test


def test_methods_table_has_the_iqm_over_seeds_and_modules_and_the_sample_std(tmp_path):
    # Per seed (reach, push): the 8 scores pooled are 0, 0.1, 0.2, 0.4, 0.6, 0.8, 0.9, 1; the
    # IQM cuts two from each end: mean(0.2, 0.4, 0.6, 0.8) = 0.5.
    path = str(tmp_path / "m.h5")
    per_seed = [(1.0, 0.2), (0.8, 0.4), (0.6, 0.0), (0.9, 0.1)]
    write_result(path, {"IM3HRL": {k: constant(*v) for k, v in enumerate(per_seed)}})
    t = tables_of(path)
    [row] = t["methods"]
    scores = t["final_by_module"][("synthetic", "IM3HRL")]
    assert scores.shape == (4, 2)
    assert scores == pytest.approx(np.array(per_seed))
    assert row["iqm_modules"] == pytest.approx(0.5)
    assert (row["iqm_modules"], row["iqm_modules_low"], row["iqm_modules_high"]) == \
        stats.iqm_ci_over_runs_and_tasks(scores, reps=report.REPS)
    assert list(row)[-3:] == ["iqm_modules", "iqm_modules_low", "iqm_modules_high"]
    # Final success per seed: 0.6, 0.6, 0.3, 0.5; "± std" is the sample std (ddof 1).
    assert row["final_std"] == pytest.approx(np.std([0.6, 0.6, 0.3, 0.5], ddof=1))
    out = str(tmp_path / "out")
    assert run(path, "--out", out, "--window", "1").returncode == 0
    with open(os.path.join(out, "report.md")) as f:
        text = f.read()
    assert "| IQM [95 % CI] | IQM seeds × modules [95 % CI] | AUC (mean ± sample std) |" in text
    assert "Mean ± sample std (ddof 1) over the seeds." in text
    assert "| final success (mean ± sample std) |" in text


def test_only_achievable_modules_are_scored(tmp_path):
    path = str(tmp_path / "a.h5")
    write_result(path, {"M": {0: constant(0.9, 0.0), 1: constant(0.7, 0.0)}})
    with h5py.File(path, "a") as f:
        f["trials/M/modules/achievable"][...] = np.array([1, 0], dtype=np.int8)
    scores = tables_of(path)["final_by_module"][("synthetic", "M")]
    assert scores == pytest.approx(np.array([[0.9], [0.7]]))


def test_a_single_seed_has_no_sample_std(tmp_path):
    path = str(tmp_path / "one.h5")
    write_result(path, {"M": {0: constant(0.5, 0.5)}})
    out = str(tmp_path / "out")
    r = run(path, "--out", out)
    assert r.returncode == 0, r.stderr
    [row] = read_csv(os.path.join(out, "methods.csv"))
    assert row["final_std"] == "nan"
    with open(os.path.join(out, "report.md")) as f:
        assert "| 0.5 ± n/a |" in f.read()


def test_the_performance_profile_is_drawn_per_study(three_methods, tmp_path):
    out = str(tmp_path / "out")
    r = run(three_methods, "--out", out, "--level", "0.75", "--window", "1")
    assert r.returncode == 0, r.stderr
    for ext in ("png", "pdf"):
        assert os.path.getsize(os.path.join(out, "synthetic", f"performance_profile.{ext}")) > 1000
    assert f"wrote {os.path.join(out, 'synthetic', 'performance_profile.png')}" in r.stdout


def test_the_performance_profile_figure_has_its_axes_and_a_line_per_method():
    scores = {"A": np.array([[0.2, 1.0], [0.6, 0.0]]), "B": np.full((3, 2), 0.5)}
    profiles = stats.performance_profile(scores, figures.THRESHOLDS)
    fig = figures.performance_profile_figure(profiles, "t")
    [ax] = fig.axes
    assert ax.get_xlabel() == "final success threshold τ"
    assert ax.get_ylabel() == "fraction of runs with final success > τ"
    assert ax.get_xlim() == (0.0, 1.0)
    assert [line.get_label() for line in ax.get_lines()] == ["A (4 runs)", "B (6 runs)"]
    x, y = ax.get_lines()[0].get_data()
    assert list(x) == list(figures.THRESHOLDS) and y[0] == 0.75 and y[-1] == 0.0
    matplotlib.pyplot.close(fig)
