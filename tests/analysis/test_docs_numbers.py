"""docs/studies.md's Fig. 10 table (per seed: final success over the achievable modules / Push
final), its table of what each control matches and its table of the pre-registered family's
comparisons equal what analysis/ computes from the committed result files, every cell; and the
committed report of the pre-registered test is what analysis/preregistered.py writes from them
now: a number in the docs cannot drift from the files it quotes."""
import glob
import os
import re
import subprocess
import sys

import numpy as np

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
sys.path.insert(0, ROOT)

from analysis import preregistered, stats  # noqa: E402
from analysis.results import load  # noqa: E402

# Half a unit of the third decimal, and float32 storage noise (0.3625 is stored as 0.36249999).
HALF_UNIT = 5e-4 + 1e-6
RESULTS = os.path.join(ROOT, "docs", "results", "paper_small")


def study_files():
    names = ["fig10_8k.h5", "fig10_8k_her.h5", "fig10_8k_s23.h5", "fig10_8k_s23_her.h5"]
    paths = [os.path.join(RESULTS, n) for n in names]
    paths += sorted(glob.glob(os.path.join(RESULTS, "fig10_8k_*_s[4-7].h5")))
    return paths + sorted(glob.glob(os.path.join(RESULTS, "fig10_controls_*.h5")))


def study_seeds():
    """per_seed of every method in the study's files."""
    methods = {}
    for path in study_files():
        load(path, methods)
    return {m: preregistered.per_seed(info) for m, info in methods.items()}


def docs_table(first_line="| seed | IM3HRL |"):
    """(header methods, {row label: [cell, ...]}) of the table whose header starts so."""
    with open(os.path.join(ROOT, "docs", "studies.md")) as f:
        lines = f.read().splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(first_line))
    header = [c.strip() for c in lines[start].strip("|").split("|")][1:]
    rows = {}
    for line in lines[start + 2:]:
        if not line.startswith("|"):
            break
        cells = [c.strip() for c in line.strip("|").split("|")]
        rows[cells[0]] = cells[1:]
    return header, rows


def test_the_fig10_table_equals_the_committed_files():
    seeds = study_seeds()
    header, rows = docs_table()
    checked = 0
    for label, cells in rows.items():
        if not label.isdigit():
            continue
        seed = int(label)
        for method, cell in zip(header, cells):
            run = seeds.get(method, {}).get(seed)
            if not cell:
                assert run is None, f"{method} seed {seed} is in the files, not in the table"
                continue
            final, push = (float(v) for v in cell.split("/"))
            assert run is not None, f"{method} seed {seed}: in the table, not in the files"
            assert abs(run["final"] - final) < HALF_UNIT, (method, seed, run["final"], final)
            assert abs(run["push_final"] - push) < 10 * HALF_UNIT, (method, seed, run["push_final"])
            checked += 1
    assert checked >= 30
    # The mean ± sample std of seeds 0-3, where a method has all four (else the mean of those).
    means = rows[next(k for k in rows if k.startswith("mean"))]
    for method, cell in zip(header, means):
        values = [seeds[method][s]["final"] for s in range(4) if s in seeds[method]]
        numbers = [float(v) for v in re.findall(r"\d+\.\d+", cell)]
        assert abs(np.mean(values) - numbers[0]) < HALF_UNIT, (method, values, cell)
        if len(numbers) > 1:
            assert abs(stats.sample_std(values) - numbers[1]) < HALF_UNIT, (method, cell)


def close(quoted, value):
    """A number quoted with d decimals (a Unicode minus allowed) is value rounded to d decimals."""
    quoted = quoted.replace("\u2212", "-").lstrip("+")
    decimals = len(quoted.split(".")[1]) if "." in quoted else 0
    return abs(float(quoted) - value) <= 0.5 * 10 ** -decimals + 1e-6


def test_the_family_table_equals_the_committed_files():
    rows = preregistered.family(study_seeds())
    final = {r["method"]: r for r in rows if r["measure"] == "final"}
    push = {r["method"]: r for r in rows if r["measure"] == "push_final"}
    _, table = docs_table("| IM3HRL vs | seeds (IM3HRL, other) |")
    assert len(table) >= 5
    for method, cells in table.items():
        res = final[method]["result"]
        assert res is not None, f"{method}: in the table, not run"
        assert cells[0] == f"{final[method]['n'][0]}, {final[method]['n'][1]}", (method, cells[0])
        point, low, high = re.match(r"(\S+) \[(\S+), (\S+)\]", cells[1]).groups()
        assert close(point, res["difference"]), (method, point, res["difference"])
        assert close(low, res["difference_low"]), (method, low, res["difference_low"])
        assert close(high, res["difference_high"]), (method, high, res["difference_high"])
        assert close(cells[2], push[method]["result"]["difference"]), (method, cells[2])
        assert close(cells[3], res["permutation_p"]), (method, cells[3], res["permutation_p"])
        assert close(cells[4], final[method]["holm_p"]), (method, cells[4])


def test_the_committed_report_is_what_the_files_give(tmp_path):
    committed = os.path.join(RESULTS, "preregistered", "preregistered.md")
    names = [os.path.relpath(p, RESULTS) for p in study_files()]
    script = os.path.join(ROOT, "analysis", "preregistered.py")
    # Run from the files' folder, as the redraw script runs it (the report names the files).
    subprocess.run([sys.executable, script, *names, "--out", str(tmp_path / "out")], cwd=RESULTS,
                   check=True, stdout=subprocess.DEVNULL)
    with open(committed) as a, open(tmp_path / "out" / "preregistered.md") as b:
        assert a.read() == b.read(), "redraw: scripts/redraw-paper-small.sh"


def test_the_matched_quantities_table_equals_the_committed_files():
    with open(os.path.join(ROOT, "docs", "studies.md")) as f:
        lines = f.read().splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("| method | seeds | orig"))
    quoted = []
    for line in lines[start:]:
        if not line.startswith("|"):
            break
        quoted.append(line)
    assert quoted == preregistered.matched_lines(study_seeds())
