"""Tests of analysis/compare_methods.py across several result files: seeds of one method pooled,
a seed twice refused, runs of another protocol refused, and what each method varies listed."""
import os
import subprocess
import sys

import h5py
import numpy as np

from test_figures import write_result

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
COMPARE = os.path.join(ROOT, "analysis", "compare_methods.py")


def spec(methods, epochs=10):
    """An effective spec as the engine writes it: each method's table holds its schedule."""
    text = '[experiment]\nname = "synthetic"\nseeds = [0]\n'
    for name, epsilon in methods.items():
        text += (f'\n[[method]]\nname = "{name}"\nalgorithm = "im3hrl"\nepsilon = {epsilon}\n'
                 f'[method.schedule]\nepochs = {epochs}\n')
    return text


def write(path, methods, seeds, finals, spec_text):
    """One result file: each method's seeds end at the given final success (both modules)."""
    data = {m: {s: {"success": np.outer(np.linspace(0, 1, 10), [f, f])}
                for s, f in zip(seeds, finals)} for m in methods}
    write_result(path, data)
    with h5py.File(path, "a") as f:
        f.attrs["spec"] = spec_text


def run(*args):
    return subprocess.run([sys.executable, COMPARE, *args], capture_output=True, text=True)


def test_seeds_of_one_method_in_two_files_are_pooled(tmp_path):
    a, b = str(tmp_path / "a.h5"), str(tmp_path / "b.h5")
    write(a, ["IM3HRL"], [0, 1], [0.2, 0.4], spec({"IM3HRL": 0.4}))
    write(b, ["IM3HRL"], [2, 3], [0.6, 0.8], spec({"IM3HRL": 0.4}))
    r = run(a, b, "--window", "1", "--out", str(tmp_path / "out"))
    assert r.returncode == 0, r.stderr
    row = next(line for line in r.stdout.splitlines() if line.startswith("| IM3HRL |"))
    # Before, the second file's seeds replaced the first's: 2 seeds, mean 0.7.
    assert "| 4 |" in row and "0.200, 0.400, 0.600, 0.800" in row and "0.5 +/-" in row


def test_a_seed_in_two_files_is_refused(tmp_path):
    a, b = str(tmp_path / "a.h5"), str(tmp_path / "b.h5")
    write(a, ["IM3HRL"], [0, 1], [0.2, 0.4], spec({"IM3HRL": 0.4}))
    write(b, ["IM3HRL"], [1, 2], [0.6, 0.8], spec({"IM3HRL": 0.4}))
    r = run(a, b, "--out", str(tmp_path / "out"))
    assert r.returncode == 2
    assert "IM3HRL seed 1 is in an earlier file too" in r.stderr
    assert "Traceback" not in r.stderr


def test_runs_of_another_schedule_are_refused_unless_asked(tmp_path):
    a, b = str(tmp_path / "a.h5"), str(tmp_path / "b.h5")
    write(a, ["IM3HRL"], [0], [0.2], spec({"IM3HRL": 0.4}, epochs=10))
    write(b, ["IM3HRL-eps0_2"], [0], [0.4], spec({"IM3HRL-eps0_2": 0.2}, epochs=20))
    r = run(a, b, "--out", str(tmp_path / "out"))
    assert r.returncode == 2
    assert "protocol.schedule.epochs" in r.stderr and "--any-spec" in r.stderr
    r = run(a, b, "--any-spec", "--out", str(tmp_path / "out"))
    assert r.returncode == 0, r.stderr
    assert "its spec differs from" in r.stdout and "protocol.schedule.epochs" in r.stdout


def test_a_method_with_another_table_in_another_file_is_refused(tmp_path):
    a, b = str(tmp_path / "a.h5"), str(tmp_path / "b.h5")
    write(a, ["IM3HRL"], [0], [0.2], spec({"IM3HRL": 0.4}))
    write(b, ["IM3HRL"], [1], [0.4], spec({"IM3HRL": 0.3}))
    r = run(a, b, "--out", str(tmp_path / "out"))
    assert r.returncode == 2
    assert "method IM3HRL differs from" in r.stderr and "epsilon" in r.stderr


def test_the_summary_says_what_each_method_varies(tmp_path):
    a, b = str(tmp_path / "a.h5"), str(tmp_path / "b.h5")
    write(a, ["IM3HRL"], [0, 1], [0.2, 0.4], spec({"IM3HRL": 0.4}))
    write(b, ["IM3HRL-eps0_2"], [0, 1], [0.6, 0.8], spec({"IM3HRL-eps0_2": 0.2}))
    r = run(a, b, "--window", "1", "--out", str(tmp_path / "out"))
    assert r.returncode == 0, r.stderr
    with open(tmp_path / "out" / "summary.md") as f:
        summary = f.read()
    assert "- IM3HRL-eps0_2 differs from IM3HRL in epsilon = 0.2 (vs 0.4)" in summary
    assert "IM3HRL vs IM3HRL-eps0_2" in summary  # two methods: the tests are run


def test_method_picks_the_methods_compared(tmp_path):
    a, b = str(tmp_path / "a.h5"), str(tmp_path / "b.h5")
    write(a, ["IM3HRL", "CURIOUS"], [0, 1], [0.2, 0.4], spec({"IM3HRL": 0.4, "CURIOUS": 0.4}))
    write(b, ["IM3HRL-eps0_2"], [0, 1], [0.6, 0.8], spec({"IM3HRL-eps0_2": 0.2}))
    r = run(a, b, "--method", "IM3HRL-eps0_2", "--method", "IM3HRL", "--out",
            str(tmp_path / "out"))
    assert r.returncode == 0, r.stderr
    assert "| CURIOUS |" not in r.stdout and "IM3HRL-eps0_2 vs IM3HRL" in r.stdout
    r = run(a, b, "--method", "MHA", "--out", str(tmp_path / "out"))
    assert r.returncode == 2 and "--method MHA: not in the files" in r.stderr


def test_train_metric_must_be_recorded(tmp_path):
    a = str(tmp_path / "a.h5")
    write(a, ["IM3HRL"], [0], [0.2], spec({"IM3HRL": 0.4}))
    r = run(a, "--train-metric", "critic_loss", "--out", str(tmp_path / "out"))
    assert r.returncode == 2 and "--train-metric critic_loss: no method records it" in r.stderr


def test_a_one_parameter_sweep_gets_its_table_and_figure_in_value_order(tmp_path):
    # Three files, one value each, listed out of order: the table orders them by epsilon.
    paths, out = [str(tmp_path / f"{n}.h5") for n in "abc"], str(tmp_path / "out")
    for path, (name, epsilon, finals) in zip(paths, [("E5", 0.5, [0.3, 0.5]),
                                                     ("E2", 0.2, [0.1, 0.2]),
                                                     ("E4", 0.4, [0.6, 0.8])]):
        write(path, [name], [0, 1], finals, spec({name: epsilon}))
    r = run(*paths, "--window", "1", "--threshold", "0.5", "--out", out)
    assert r.returncode == 0, r.stderr
    table = r.stdout[r.stdout.index("Sweep over epsilon"):].splitlines()
    rows = [line for line in table if line.startswith("| 0.")]
    assert [row.split(" | ")[1] for row in rows] == ["E2", "E4", "E5"]
    # E4's finals 0.6, 0.8: sample std 0.14 (the population std printed before was 0.1)
    assert "0.7 +/- 0.14 (n=2)" in rows[1]
    assert rows[0].endswith("| - |")  # E2 never reaches 0.5
    assert os.path.getsize(os.path.join(out, "sweep.png")) > 0


def test_methods_differing_in_a_non_numeric_key_are_no_sweep(tmp_path):
    a, out = str(tmp_path / "a.h5"), str(tmp_path / "out")
    text = spec({"A": 0.4, "B": 0.4}).replace('name = "B"\nalgorithm = "im3hrl"',
                                              'name = "B"\nalgorithm = "mha"')
    assert 'algorithm = "mha"' in text  # else A and B are equal and the test proves nothing
    write(a, ["A", "B"], [0, 1], [0.2, 0.4], text)
    r = run(a, "--out", out)
    assert r.returncode == 0, r.stderr
    assert "Sweep over" not in r.stdout and not os.path.exists(os.path.join(out, "sweep.png"))


def test_equal_final_successes_tie_whatever_the_float32_rounding_of_their_evaluations(tmp_path):
    # Both means are 0.355 exactly; summed in float32 they came out 0.35500002 and 0.35499996,
    # which made the rank test see a strict order (U = 1 instead of a tie's 0.5; seen with
    # fig12_8k_eps0_3.h5 against fig10_8k.h5).
    a, out = str(tmp_path / "a.h5"), str(tmp_path / "out")
    curves = {"A": [0.375, 0.375, 0.325, 0.4, 0.3], "B": [0.375, 0.375, 0.275, 0.45, 0.3]}
    write_result(a, {m: {0: {"success": np.outer(v, [1.0, 1.0])}} for m, v in curves.items()})
    with h5py.File(a, "a") as f:
        f.attrs["spec"] = spec({"A": 0.4, "B": 0.3})
    r = run(a, "--window", "5", "--out", out)
    assert r.returncode == 0, r.stderr
    line = next(line for line in r.stdout.splitlines() if line.startswith("- final success"))
    assert "Mann-Whitney U = 0.5," in line, line


def test_no_sweep_when_two_methods_share_a_value_or_a_file_has_no_spec(tmp_path):
    a, b, out = str(tmp_path / "a.h5"), str(tmp_path / "b.h5"), str(tmp_path / "out")
    # E4 and F4 both at epsilon 0.4 (a rerun under another name): no single sweep axis.
    write(a, ["E2", "E4", "F4"], [0, 1], [0.2, 0.4], spec({"E2": 0.2, "E4": 0.4, "F4": 0.4}))
    r = run(a, "--out", out)
    assert r.returncode == 0, r.stderr
    assert "Sweep over" not in r.stdout and not os.path.exists(os.path.join(out, "sweep.png"))
    # A method read from a file without a spec attribute has no value: no sweep, no traceback.
    write(b, ["G"], [0, 1], [0.2, 0.4], spec({"G": 0.3}))
    with h5py.File(b, "a") as f:
        del f.attrs["spec"]
    r = run(a, b, "--method", "E2", "--method", "E4", "--method", "G", "--out", out)
    assert r.returncode == 0 and "Traceback" not in r.stderr, r.stderr
    assert "Sweep over" not in r.stdout


def test_a_missing_file_exits_2_before_anything_is_written(tmp_path):
    # It exited 1 (sys.exit with a message), unlike every other bad input of the tools.
    a, out = str(tmp_path / "a.h5"), str(tmp_path / "out")
    write(a, ["IM3HRL"], [0], [0.2], spec({"IM3HRL": 0.4}))
    r = run(a, str(tmp_path / "missing.h5"), "--out", out)
    assert r.returncode == 2, r.stderr
    assert r.stderr == f"compare_methods.py: {tmp_path / 'missing.h5'}: no such file\n"
    assert not os.path.exists(out)


def test_two_methods_get_the_permutation_paired_and_holm_lines(tmp_path):
    # Finals 0.2, 0.4 (A, seeds 0, 1) against 0.6, 0.8 (B, the same seeds): difference -0.4;
    # 2 of the 6 relabelings as extreme (p = 1/3); paired differences -0.4, -0.4 (p = 1/2);
    # B better in every pair. No seed reaches 0.9: episodes to threshold has no test, so the
    # Holm family is the final success alone.
    a, b = str(tmp_path / "a.h5"), str(tmp_path / "b.h5")
    write(a, ["A"], [0, 1], [0.2, 0.4], spec({"A": 0.4}))
    write(b, ["B"], [0, 1], [0.6, 0.8], spec({"B": 0.2}))
    r = run(a, b, "--window", "1", "--out", str(tmp_path / "out"))
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    below = lines[lines.index(next(line for line in lines if line.startswith("- final success")))
                  + 1]
    assert below.startswith("  difference A - B = -0.4 [95 % CI -0.6, -0.2]; permutation p = "
                            "0.333; paired sign-flip p = 0.5 over the 2 seeds both ran; "
                            "P(A better) = 0 [0, 0]"), below
    assert "- Holm over the 1 permutation test above: final success p = 0.333" in lines
    assert "| method | seeds | episodes to threshold, per seed | mean +/- sample std |" in r.stdout
