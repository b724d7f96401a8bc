"""Tests of analysis/preregistered.py on synthetic result files: the family of 7 with missing
comparisons counted at p = 1, a control compared on its own seeds, the readings' rules, the
missing runs listed, and bad input refused."""
import os
import subprocess
import sys

import numpy as np
import pytest

from test_figures import write_result

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
TOOL = os.path.join(ROOT, "analysis", "preregistered.py")
sys.path.insert(0, ROOT)

from analysis import preregistered, stats  # noqa: E402


def flat(final):
    """Ten evaluations ending at `final` in both modules (reach, push)."""
    return {"success": np.outer(np.linspace(0, 1, 10), [final, final])}


def write(path, finals):
    """finals: {method: {seed: final}}"""
    write_result(path, {m: {s: flat(f) for s, f in seeds.items()} for m, seeds in finals.items()})


def run(*args):
    return subprocess.run([sys.executable, TOOL, *args], capture_output=True, text=True)


def seeds_of(finals):
    """per_seed's shape for the pure functions: {method: {seed: measures}}."""
    return {m: {s: {"final": f, "push_final": f, "auc": f / 2, "push_to_0.5": 1000.0,
                    "modules": [f, f]} for s, f in runs.items()} for m, runs in finals.items()}


def test_the_family_holds_seven_comparisons_and_counts_a_missing_one_at_one():
    ref = {s: 0.5 + 0.01 * s for s in range(8)}
    seeds = seeds_of({"IM3HRL": ref, "IM3HRL-HER": {s: 0.3 for s in range(8)}})
    rows = preregistered.family(seeds)
    primary = [r for r in rows if r["measure"] == "final"]
    assert [r["method"] for r in primary] == preregistered.FAMILY
    her = primary[0]
    # 8 vs 8, every IM3HRL seed above: the exact permutation p is 2 / C(16, 8).
    assert abs(her["result"]["permutation_p"] - 2 / 12870) < 1e-12
    # Holm over 7: the one test run is multiplied by 7, the six missing ones count as p = 1.
    assert abs(her["holm_p"] - 7 * 2 / 12870) < 1e-12
    assert all(r["result"] is None and r["holm_p"] == 1.0 for r in primary[1:])


def test_a_control_is_compared_on_the_seeds_it_ran():
    ref = {s: 0.5 for s in range(8)}
    ref[7] = 0.9  # a seed the control did not run must not move the comparison
    seeds = seeds_of({"IM3HRL": ref, "IM3HRL-noise": {0: 0.4, 1: 0.4, 2: 0.4, 3: 0.4}})
    noise = [r for r in preregistered.family(seeds)
             if r["method"] == "IM3HRL-noise" and r["measure"] == "final"][0]
    assert noise["n"] == (4, 4)
    assert abs(noise["result"]["difference"] - 0.1) < 1e-12
    assert noise["result"]["paired_n"] == 4


def test_the_readings_follow_the_preregistered_rules():
    ref = {s: 0.40 + 0.02 * (s % 4) for s in range(8)}  # mean 0.43
    her = {s: 0.30 + 0.01 * (s % 2) for s in range(8)}
    # k24 a little below IM3HRL everywhere (-0.01, within the -0.02 bound); noise far below.
    finals = {"IM3HRL": ref, "IM3HRL-HER": her,
              "IM3HRL-HER-k24": {s: v - 0.01 for s, v in ref.items()},
              "IM3HRL-noise": {s: 0.31 for s in range(8)},
              "IM3HRL-untrained": {s: 0.20 for s in range(4)}}
    seeds = seeds_of(finals)
    lines = preregistered.readings(seeds, preregistered.family(seeds))
    # Every run these readings use is in (h1 and h5 are missing, but no reading uses them).
    assert "**not supported**." in lines[0]  # untrained is far below, noise is not
    assert "Fewer original goals explain it" in lines[1] and "**supported**" in lines[1]
    assert "Harder goals" in lines[2] and "**not supported**" in lines[2]
    # A reading whose runs the plan asks more of says so.
    del finals["IM3HRL-untrained"][3]
    seeds = seeds_of(finals)
    lines = preregistered.readings(seeds, preregistered.family(seeds))
    assert "so far (interim: runs missing)" in lines[0]
    assert "interim" not in lines[1]
    # A complete comparison that fails before the correction settles "the model matters" while
    # another of its runs is missing (Holm's p is never below the raw one).
    finals["IM3HRL-noise"] = {s: v - 0.005 for s, v in ref.items()}
    seeds = seeds_of(finals)
    lines = preregistered.readings(seeds, preregistered.family(seeds))
    assert "**not supported (IM3HRL vs IM3HRL-noise has all its runs" in lines[0], lines[0]
    assert "interim" not in lines[0]
    finals["IM3HRL-noise"] = {s: 0.31 for s in range(8)}
    # The verdict rests on the CI of k24 − IM3HRL (-0.01, unpaired bootstrap) covering 0.
    low, high = stats.bootstrap_ci_difference(list(finals["IM3HRL-HER-k24"].values()),
                                              list(ref.values()), reps=10_000)[1:]
    assert low <= 0 <= high


def test_the_missing_runs_follow_the_plan():
    ref = {s: 0.4 for s in range(8)}
    finals = {"IM3HRL": ref, "IM3HRL-HER": {s: 0.3 for s in range(8)},
              "CURIOUS": {s: 0.3 for s in range(6)},
              "IM3HRL-HER-k24": {s: 0.38 for s in range(4)},   # within 0.05: 4-7 needed
              "IM3HRL-untrained": {s: 0.2 for s in range(4)},  # far below: 0-3 enough
              "IM3HRL-noise": {0: 0.4}}                        # undecided: 1-3 first
    missing = preregistered.missing_runs(seeds_of(finals))
    assert "CURIOUS seeds 6, 7" in missing
    assert "IM3HRL-HER-k24 seeds 4, 5, 6, 7" in missing
    assert "IM3HRL-noise seeds 1, 2, 3" in missing
    assert not any(m.startswith("IM3HRL-untrained") for m in missing)
    assert "IM3HRL-h1 seeds 0, 1, 2, 3" in missing


def test_the_tool_writes_its_table_and_refuses_a_seed_twice(tmp_path):
    a, b, out = str(tmp_path / "a.h5"), str(tmp_path / "b.h5"), str(tmp_path / "out")
    write(a, {"IM3HRL": {0: 0.5, 1: 0.6}, "IM3HRL-HER": {0: 0.3, 1: 0.3}})
    write(b, {"IM3HRL-HER-k24": {0: 0.45, 1: 0.5}})
    done = run(a, b, "--out", out)
    assert done.returncode == 0, done.stderr
    text = open(os.path.join(out, "preregistered.md")).read()
    assert "| IM3HRL-HER-k24 | final | 2, 2 |" in text
    assert "**Interim**" in text and "CURIOUS seeds 0, 1, 2, 3, 4, 5, 6, 7" in text
    twice = run(a, a, "--out", str(tmp_path / "again"))
    assert twice.returncode == 2 and "seed 0 is in an earlier file too" in twice.stderr
    assert not os.path.exists(str(tmp_path / "again"))
    missing = run(str(tmp_path / "none.h5"), "--out", str(tmp_path / "x"))
    assert missing.returncode == 2 and "no such file" in missing.stderr


def test_matched_series_are_second_half_means_and_their_range_over_seeds(tmp_path):
    # Four train/ rows: the second half is rows 2-3; a NaN row (a cycle without FGRS) is left out.
    train = {"original_goal_rows": [0.5, 0.5, 0.04, 0.04],
             "fgrs_goal_shift": [1.0, 1.0, 0.10, float("nan")],
             "positive_rows": [0.0, 0.0, 0.30, 0.50]}
    other = dict(train, positive_rows=[0.0, 0.0, 0.60, 0.60])
    path = str(tmp_path / "m.h5")
    write_result(path, {"IM3HRL": {0: dict(flat(0.4), train=train), 1: dict(flat(0.4),
                                                                               train=other)},
                        "CURIOUS": {0: flat(0.3)}})
    from analysis.results import load
    _, methods = load(path)
    seeds = {m: preregistered.per_seed(info) for m, info in methods.items()}
    assert seeds["IM3HRL"][0]["matched"] == pytest.approx(
        {"original_goal_rows": 0.04, "fgrs_goal_shift": 0.10, "positive_rows": 0.40}, rel=1e-6)
    assert seeds["CURIOUS"][0]["matched"] == {}
    lines = preregistered.matched_lines(seeds)
    # Equal to 3 decimals: one value; else the range; a series not recorded: an empty cell; a
    # method with none of them: no row.
    assert lines[2] == "| IM3HRL | 2 | 0.040 | 0.400–0.600 | 0.100 |  |"
    assert len(lines) == 3


def test_each_control_against_her_is_on_the_controls_seeds():
    her = {s: 0.30 for s in range(8)}
    her[6] = 0.9  # a seed h1 did not run must not move its comparison
    seeds = seeds_of({"IM3HRL": {s: 0.5 for s in range(8)}, "IM3HRL-HER": her,
                      "IM3HRL-h1": {0: 0.32, 1: 0.32, 2: 0.32, 3: 0.32}})
    rows = {r["method"]: r for r in preregistered.versus_her(seeds)}
    assert rows["IM3HRL-h1"]["n"] == (4, 4)
    assert abs(rows["IM3HRL-h1"]["result"]["difference"] - 0.02) < 1e-12
    # Every h1 seed above every HER seed it pairs with: 1 / C(8, 4) each way, two-sided.
    assert abs(rows["IM3HRL-h1"]["result"]["permutation_p"] - 2 / 70) < 1e-12
    assert rows["IM3HRL-noise"]["result"] is None
    assert "| IM3HRL-noise | not run | | |" in preregistered.versus_her_lines(rows.values())
