"""docs/studies.md's Fig. 10 table (per seed: final success over the achievable modules / Push
final) equals what analysis/ computes from the committed result files, every cell and the mean
± sample std row: a number in the docs cannot drift from the files it quotes."""
import glob
import os
import re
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


def docs_table():
    """(header methods, {row label: [cell, ...]}) of the table that starts "| seed | IM3HRL"."""
    with open(os.path.join(ROOT, "docs", "studies.md")) as f:
        lines = f.read().splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("| seed | IM3HRL |"))
    header = [c.strip() for c in lines[start].strip("|").split("|")][1:]
    rows = {}
    for line in lines[start + 2:]:
        if not line.startswith("|"):
            break
        cells = [c.strip() for c in line.strip("|").split("|")]
        rows[cells[0]] = cells[1:]
    return header, rows


def test_the_fig10_table_equals_the_committed_files():
    methods = {}
    for path in study_files():
        f, _ = load(path, methods)
    seeds = {m: preregistered.per_seed(info) for m, info in methods.items()}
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
