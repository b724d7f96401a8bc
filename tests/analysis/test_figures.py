"""Tests of analysis/figures.py on small result files written here with h5py (the schema of
docs/results-format.md) with curves whose measures are known by construction, plus one file
made by the engine when a build is present."""
import csv
import os
import subprocess
import sys

import h5py
import numpy as np
import pytest

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
FIGURES = os.path.join(ROOT, "analysis", "figures.py")
MODULES = ["reach", "push"]


def write_result(path, methods, spec_extra="", status="complete", version=1):
    """methods: {name: {seed: {"success": (n, 2) array, "C": (k, 2), "p": (k, 2)}}}
    Evaluations every 100 episodes from 0; curriculum rows every 10 episodes."""
    with h5py.File(path, "w") as f:
        f.attrs["format"] = "im3hrl-results"
        f.attrs["format_version"] = version
        f.attrs["status"] = status
        f.attrs["error"] = "worker 1 threw" if status == "failed" else ""
        f.attrs["spec"] = f'[experiment]\nname = "synthetic"\n{spec_extra}'
        f.attrs["git_commit"] = "0" * 40
        f.attrs["cpu"] = "test"
        for method, seeds in methods.items():
            g = f.create_group(f"trials/{method}")
            g.attrs["algorithm"] = "test"
            g["modules/name"] = np.array([m.encode() for m in MODULES])
            g["modules/achievable"] = np.array([1, 1], dtype=np.int8)
            for seed, data in seeds.items():
                t = g.create_group(f"seed_{seed}")
                t.attrs["algorithm"] = "test"
                success = np.asarray(data["success"], dtype=np.float32)
                n = success.shape[0]
                t["eval/episode"] = np.arange(n, dtype=np.int64) * 100
                t["eval/epoch"] = np.arange(n, dtype=np.int32) - 1
                t["eval/env_steps"] = np.arange(n, dtype=np.int64) * 5000
                t["eval/success"] = success
                t["eval/episodes"] = np.full(success.shape, 10, dtype=np.int32)
                t["eval/success_achievable"] = success.mean(axis=1)
                c = np.asarray(data.get("C", np.zeros((3, 2))), dtype=np.float32)
                p = np.asarray(data.get("p", np.full(c.shape, 0.5)), dtype=np.float32)
                t["curriculum/episode"] = np.arange(c.shape[0], dtype=np.int64) * 10
                t["curriculum/C"] = c
                t["curriculum/LP"] = np.zeros_like(c)
                t["curriculum/p"] = p
                train = data.get("train", {})
                rows = len(next(iter(train.values()))) if train else 0
                t["train/episode"] = np.arange(rows, dtype=np.int64) * 10
                for name, values in train.items():
                    t[f"train/{name}"] = np.asarray(values, dtype=np.float32)


def run(*args):
    return subprocess.run([sys.executable, FIGURES, *args], capture_output=True, text=True)


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def ramp(reach_at, n=10):
    """Reach success 0 until evaluation `reach_at`, then 1; push always 0.5."""
    reach = np.where(np.arange(n) >= reach_at, 1.0, 0.0)
    return np.stack([reach, np.full(n, 0.5)], axis=1)


@pytest.fixture
def two_methods(tmp_path):
    path = str(tmp_path / "study.h5")
    write_result(path, {"IM3HRL": {0: {"success": ramp(2)}, 1: {"success": ramp(4)}},
                        "CURIOUS": {0: {"success": ramp(6)}, 1: {"success": ramp(8)}}})
    return path


def test_report_measures_match_the_constructed_curves(two_methods, tmp_path):
    out = str(tmp_path / "out")
    r = run(two_methods, "--out", out, "--level", "0.75", "--window", "1")
    assert r.returncode == 0, r.stderr
    rows = {row["method"]: row for row in read_csv(os.path.join(out, "methods.csv"))}
    # Mean over achievable = (reach + 0.5) / 2: 0.25 before the ramp, 0.75 from it on.
    assert float(rows["IM3HRL"]["final_mean"]) == pytest.approx(0.75)
    assert rows["IM3HRL"]["to_level_per_seed"] == "200 400"
    assert float(rows["IM3HRL"]["to_level_mean"]) == pytest.approx(300)
    assert rows["CURIOUS"]["to_level_per_seed"] == "600 800"
    # AUC of seed 0 of IM3HRL: 0.25 on [0, 100], a ramp to 0.75 over [100, 200], 0.75 to 900.
    auc0 = (0.25 * 100 + 0.5 * 100 + 0.75 * 700) / 900
    auc1 = (0.25 * 300 + 0.5 * 100 + 0.75 * 500) / 900
    assert float(rows["IM3HRL"]["auc_mean"]) == pytest.approx((auc0 + auc1) / 2, rel=1e-5)
    comparisons = [c for c in read_csv(os.path.join(out, "comparisons.csv"))
                   if c["measure"] == "to_level"]
    assert len(comparisons) == 1 and comparisons[0]["reference"] == "IM3HRL"
    # Both IM3HRL seeds are faster than both CURIOUS seeds: P(reference better) = 1.
    assert float(comparisons[0]["p_reference_better"]) == 1.0
    assert comparisons[0]["weak"] == "True"
    report = open(os.path.join(out, "report.md")).read()
    assert "2 vs 2" in report and "## synthetic" in report
    for name in ("success", "summary"):
        for ext in ("png", "pdf"):
            assert os.path.getsize(os.path.join(out, "synthetic", f"{name}.{ext}")) > 1000


def test_same_files_give_the_same_report_and_pdfs(two_methods, tmp_path):
    a, b = str(tmp_path / "a"), str(tmp_path / "b")
    assert run(two_methods, "--out", a).returncode == 0
    assert run(two_methods, "--out", b).returncode == 0
    for name in ("report.md", "methods.csv", "synthetic/success.pdf", "synthetic/summary.pdf"):
        assert open(os.path.join(a, name), "rb").read() == open(os.path.join(b, name), "rb").read()


def test_forgetting_drops_before_the_queues_fill_are_not_counted(tmp_path):
    # window 5 x 2 modules / p_eval 0.1 = 100 episodes: the drop at episode 50 (C over a few
    # self-evaluations) is left out, the one at episode 250 counted.
    k = 40
    c = np.zeros((k, 2))
    c[:, 0] = np.concatenate([[0.0, 0.5, 0.9, 0.9, 0.9], [0.2] * 5,
                              np.linspace(0.2, 0.9, 10), [0.9] * 5, [0.5] * 15])
    p = np.full((k, 2), 0.5)
    p[28:, 0] = 0.6  # a curriculum that moves (else there is no forgetting table)
    path = str(tmp_path / "f.h5")
    spec = '[[method]]\nname = "IM3HRL"\nwindow = 5\n[method.schedule]\np_eval = 0.1\n'
    write_result(path, {"IM3HRL": {0: {"success": ramp(2), "C": c, "p": p}}}, spec_extra=spec)
    out = str(tmp_path / "out")
    r = run(path, "--out", out, "--forget-drop", "0.3", "--forget-window", "10")
    assert r.returncode == 0, r.stderr
    [row] = read_csv(os.path.join(out, "forgetting.csv"))
    assert row["events"] == "1" and row["counted_from_episode"] == "100"
    # Without the spec's numbers nothing is left out: both drops count.
    write_result(path, {"IM3HRL": {0: {"success": ramp(2), "C": c, "p": p}}})
    r = run(path, "--out", out, "--forget-drop", "0.3", "--forget-window", "10")
    assert r.returncode == 0, r.stderr
    [row] = read_csv(os.path.join(out, "forgetting.csv"))
    assert row["events"] == "2" and row["counted_from_episode"] == "0"


def test_forgetting_drop_is_found_and_the_rise_of_p_timed(tmp_path):
    k = 40
    c = np.zeros((k, 2))
    c[:, 0] = np.concatenate([np.linspace(0, 0.9, 20), [0.9] * 5, [0.5] * 15])  # drop at row 25
    p = np.full((k, 2), 0.5)
    p[28:, 0] = 0.6  # p of reach rises by 0.1, 3 rows (30 episodes) after the drop
    path = str(tmp_path / "f.h5")
    write_result(path, {"IM3HRL": {0: {"success": ramp(2), "C": c, "p": p}}})
    out = str(tmp_path / "out")
    r = run(path, "--out", out, "--forget-drop", "0.3", "--forget-window", "10")
    assert r.returncode == 0, r.stderr
    [row] = read_csv(os.path.join(out, "forgetting.csv"))
    assert row["events"] == "1" and row["answered"] == "1"
    assert float(row["median_episodes_to_rise"]) == 30.0
    assert os.path.exists(os.path.join(out, "synthetic", "curriculum_IM3HRL.pdf"))
    assert os.path.exists(os.path.join(out, "synthetic", "forgetting_IM3HRL.png"))


def test_recovery_after_a_perturbation(tmp_path):
    success = np.ones((10, 2))
    success[5:8, 0] = 0.0  # reach lost at the perturbation (episode 500), back at 800
    path = str(tmp_path / "p.h5")
    spec = ('[env]\n[[env.perturbation]]\nat_episode = 500\nobject = "cube2"\n'
            'shift = [0.05, 0.0, 0.0]\n')
    write_result(path, {"IM3HRL": {0: {"success": success}}}, spec_extra=spec)
    out = str(tmp_path / "out")
    assert run(path, "--out", out, "--window", "1").returncode == 0
    rows = {r["module"]: r for r in read_csv(os.path.join(out, "recovery.csv"))}
    assert rows["reach"]["recovery_episodes"] == "300"
    assert float(rows["reach"]["lowest_after"]) == 0.0
    assert rows["push"]["recovery_episodes"] == "0"
    assert float(rows["push"]["lowest_after"]) == 1.0  # untouched: no dip
    # The paper's measure: the mean over the achievable modules, down to 0.5 while reach is lost.
    mean = rows["achievable mean"]
    assert (float(mean["level_before"]), float(mean["lowest_after"])) == (1.0, 0.5)
    assert mean["recovery_episodes"] == "300" and mean["observed_after"] == "400"
    assert os.path.exists(os.path.join(out, "synthetic", "perturbation.png"))
    assert os.path.exists(os.path.join(out, "synthetic", "success_perturbed.png"))


def test_recovery_is_compared_between_methods_with_unrecovered_seeds_censored(tmp_path):
    # IM3HRL's mean is back 100 and 300 episodes after the perturbation at 500; MHA's first
    # seed after 300 and its second not by the last evaluation (900): counted as the 400
    # episodes it was observed for, so MHA's mean is 350 (300 if that seed were dropped).
    def lost(first, back):
        success = np.ones((10, 2))
        success[first:back, 0] = 0.0
        return {"success": success}
    path = str(tmp_path / "p.h5")
    spec = ('[env]\n[[env.perturbation]]\nat_episode = 500\nobject = "cube2"\n'
            'shift = [0.05, 0.0, 0.0]\n')
    write_result(path, {"IM3HRL": {0: lost(5, 6), 1: lost(5, 8)},
                        "MHA": {0: lost(5, 8), 1: lost(5, 10)}}, spec_extra=spec)
    out = str(tmp_path / "out")
    r = run(path, "--out", out, "--window", "1")
    assert r.returncode == 0, r.stderr
    comparisons = read_csv(os.path.join(out, "comparisons.csv"))
    [row] = [c for c in comparisons if c["measure"] == "recovery"]
    assert (row["reference"], row["method"]) == ("IM3HRL", "MHA")
    assert float(row["reference_mean"]) == 200.0 and float(row["method_mean"]) == 350.0
    assert (row["n_reference"], row["n_method"], row["weak"]) == ("2", "2", "True")
    # -100 > -300, -400; -300 = -300 (half); -300 > -400: 3.5 of 4 pairs
    assert float(row["p_reference_better"]) == 0.875
    with open(os.path.join(out, "report.md")) as f:
        report = f.read()
    assert "| MHA | 1 | achievable mean | 500 | 1 | 0.5 | not within 400 |" in report, report


def test_a_perturbation_in_the_methods_env_as_the_engine_records_it(tmp_path):
    # The engine's effective spec carries the env, perturbations included, in each [[method]].
    success = np.ones((10, 2))
    success[5:7, 0] = 0.0
    path = str(tmp_path / "p.h5")
    spec = ('[[method]]\nname = "IM3HRL"\n[[method.env.perturbation]]\nat_episode = 500\n'
            'object = "cube2"\nshift = [0.05, 0.0, 0.0]\n')
    write_result(path, {"IM3HRL": {0: {"success": success}}}, spec_extra=spec)
    out = str(tmp_path / "out")
    r = run(path, "--out", out, "--window", "1")
    assert r.returncode == 0, r.stderr
    rows = {r["module"]: r for r in read_csv(os.path.join(out, "recovery.csv"))}
    assert rows["reach"]["recovery_episodes"] == "200"
    assert os.path.exists(os.path.join(out, "synthetic", "perturbation.png"))


def test_each_perturbation_is_measured_until_the_next_and_the_first_is_compared(tmp_path):
    # Shifts at 300 and 600. IM3HRL's reach: 0.5 from 300, 0 at 600-700, 1 from 800: the first
    # is not undone before the second (its lowest 0.75 and 200 observed, not the second's dip);
    # the second, from a level of 0.75, is undone at 800. MHA's reach: untouched by the first,
    # lost at 600-800.
    im3hrl = np.ones((10, 2))
    im3hrl[3:6, 0], im3hrl[6:8, 0] = 0.5, 0.0
    mha = np.ones((10, 2))
    mha[6:9, 0] = 0.0
    path = str(tmp_path / "p.h5")
    spec = "[env]\n" + "".join(f'[[env.perturbation]]\nat_episode = {at}\nobject = "cube2"\n'
                               'shift = [0.05, 0.0, 0.0]\n' for at in (600, 300))
    write_result(path, {"IM3HRL": {0: {"success": im3hrl}}, "MHA": {0: {"success": mha}}},
                 spec_extra=spec)
    out = str(tmp_path / "out")
    r = run(path, "--out", out, "--window", "1")
    assert r.returncode == 0, r.stderr
    rows = {(r["method"], r["perturbation_episode"]): r
            for r in read_csv(os.path.join(out, "recovery.csv"))
            if r["module"] == "achievable mean"}
    first, second = rows[("IM3HRL", "300")], rows[("IM3HRL", "600")]
    assert (float(first["lowest_after"]), first["recovery_episodes"]) == (0.75, "")
    assert first["observed_after"] == "200"
    assert (float(second["level_before"]), float(second["lowest_after"])) == (0.75, 0.5)
    assert (second["recovery_episodes"], second["observed_after"]) == ("200", "300")
    assert rows[("MHA", "300")]["recovery_episodes"] == "0"
    # Compared on the earliest shift (the spec lists it second): 200 observed vs 0.
    [row] = [c for c in read_csv(os.path.join(out, "comparisons.csv"))
             if c["measure"] == "recovery"]
    assert (float(row["reference_mean"]), float(row["method_mean"])) == (200.0, 0.0)
    assert os.path.exists(os.path.join(out, "synthetic", "perturbation.png"))


@pytest.mark.parametrize("case, message", [
    ("part", "unfinished run"), ("failed", "a failed run (worker 1 threw)"),
    ("version", "format_version 2"), ("garbage", "not an HDF5 file"),
    ("running", "not complete"), ("shard", "shard 0/2 of a run"),
    ("uneven", "the eval series of the finished trial trials/M/seed_0 differ in length"),
])
def test_bad_result_files_exit_2_with_one_line(tmp_path, case, message):
    path = str(tmp_path / ("r.h5.part" if case == "part" else "r.h5"))
    data = {"M": {0: {"success": ramp(2)}}}
    if case == "garbage":
        open(path, "wb").write(b"not hdf5 at all")
    else:
        write_result(path, data, status={"failed": "failed", "running": "running"}.get(
            case, "complete"), version=2 if case == "version" else 1)
        if case == "shard":
            with h5py.File(path, "a") as f:
                f.attrs["shard"] = "0/2"
        if case == "uneven":  # a complete file with one value missing: damaged, not cut
            with h5py.File(path, "a") as f:
                values = f["trials/M/seed_0/eval/success_achievable"][:-1]
                del f["trials/M/seed_0/eval/success_achievable"]
                f["trials/M/seed_0/eval/success_achievable"] = values
    out = str(tmp_path / "out")
    r = run(path, "--out", out)
    assert r.returncode == 2
    assert message in r.stderr and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert not os.path.exists(out)  # nothing written for a bad input


def test_links_to_other_files_and_soft_links_are_refused(tmp_path):
    other = str(tmp_path / "other.h5")
    write_result(other, {"M": {0: {"success": ramp(2)}}})
    for kind, message in (("external", "trials/M/seed_1 is a link to another file"),
                          ("soft", "trials/M/seed_1 is a soft link")):
        path = str(tmp_path / f"{kind}.h5")
        write_result(path, {"M": {0: {"success": ramp(2)}}})
        with h5py.File(path, "a") as f:
            f["trials/M/seed_1"] = (h5py.ExternalLink(other, "/trials/M/seed_0")
                                    if kind == "external" else h5py.SoftLink("/trials/M/seed_0"))
        r = run(path, "--out", str(tmp_path / "out"))
        assert r.returncode == 2 and message in r.stderr, r.stderr
        assert "Traceback" not in r.stderr


def test_partial_files_are_drawn_on_request(tmp_path):
    path = str(tmp_path / "r.h5.part")
    write_result(path, {"M": {0: {"success": ramp(2)}}}, status="running")
    r = run(path, "--out", str(tmp_path / "out"), "--allow-partial")
    assert r.returncode == 0, r.stderr


def test_a_file_made_by_the_engine(tmp_path):
    engine = os.path.join(ROOT, "build", "im3hrl")
    if not os.path.exists(engine):
        pytest.skip("no build/im3hrl")
    path = str(tmp_path / "quick.h5")
    made = subprocess.run(
        [engine, "run", os.path.join(ROOT, "experiments", "quick.toml"), "--quiet", "--out", path,
         "--set", "schedule.epochs=2", "--set", "schedule.cycles=2", "--set", "schedule.updates=2",
         "--set", "schedule.eval_episodes=8", "--threads", "2"], capture_output=True, text=True)
    assert made.returncode == 0, made.stderr
    out = str(tmp_path / "out")
    r = run(path, "--out", out)
    assert r.returncode == 0, r.stderr
    [row] = read_csv(os.path.join(out, "methods.csv"))
    assert row["method"] == "CURIOUS" and row["seeds"] == "2" and row["episodes"] == "16"
    assert os.path.exists(os.path.join(out, "quick", "success.pdf"))


def test_model_error_table_takes_the_median_of_the_last_rows_then_the_seeds_mean(tmp_path):
    rows = 150
    def train(offset, push_shift=0.0):
        series = {"fgrs_rows": np.ones(rows)}
        for h in (1, 10):
            for module in MODULES:
                values = np.full(rows, 9.0)  # early rows, outside the last 100
                values[-100:] = 0.01 * h + offset + (push_shift if module == "push" else 0.0)
                values[-7:] = 1e27  # a few diverged rollouts: the median ignores them
                series[f"model_ag_error_h{h}_{module}"] = values
        return series
    path = str(tmp_path / "m.h5")
    # In IM3HRL both modules' errors are equal (as for modules tracking the same cube); in
    # "Shifted" push's are 0.5 m larger.
    write_result(path, {"IM3HRL": {0: {"success": ramp(2), "train": train(0.0)},
                                   1: {"success": ramp(2), "train": train(0.002)}},
                        "Shifted": {0: {"success": ramp(2), "train": train(0.0, 0.5)}}})
    out = str(tmp_path / "out")
    r = run(path, "--out", out, "--tail", "100")
    assert r.returncode == 0, r.stderr
    errors = {(e["method"], e["module"], e["horizon"]): float(e["error_m"])
              for e in read_csv(os.path.join(out, "model_error.csv"))}
    assert errors[("IM3HRL", "push", "10")] == pytest.approx(0.101)  # (0.1 + 0.102) / 2
    assert errors[("IM3HRL", "reach", "1")] == pytest.approx(0.011)
    assert errors[("Shifted", "push", "1")] == pytest.approx(0.51)
    # The report prints equal modules as one row, different ones apart; the CSV keeps each.
    with open(os.path.join(out, "report.md")) as f:
        report = f.read()
    assert "| IM3HRL | reach, push | 0.011 | 0.101 |" in report, report
    assert "| Shifted | reach | 0.01 | 0.1 |" in report, report
    assert "| Shifted | push | 0.51 | 0.6 |" in report, report
    assert os.path.exists(os.path.join(out, "synthetic", "model_horizon.png"))
    assert os.path.exists(os.path.join(out, "synthetic", "proposals_IM3HRL.pdf"))


def test_a_seed_without_finite_model_errors_is_left_out_without_warnings(tmp_path):
    # Seed 1's model was never evaluated (all NaN): the plot and the table use seed 0 alone and
    # numpy warns of nothing (an All-NaN median warning reached the user before).
    def train(value):
        return {"fgrs_rows": np.ones(20), **{f"model_ag_error_h{h}_{m}": np.full(20, value * h)
                                             for h in (1, 10) for m in MODULES}}
    path, out = str(tmp_path / "m.h5"), str(tmp_path / "out")
    write_result(path, {"IM3HRL": {0: {"success": ramp(2), "train": train(0.01)},
                                   1: {"success": ramp(2), "train": train(np.nan)}}})
    r = subprocess.run([sys.executable, "-W", "error::RuntimeWarning", FIGURES, path, "--out", out],
                       capture_output=True, text=True)
    assert r.returncode == 0 and "Warning" not in r.stderr, r.stderr
    errors = {(e["module"], e["horizon"]): (float(e["error_m"]), e["seeds"])
              for e in read_csv(os.path.join(out, "model_error.csv"))}
    assert errors[("push", "10")] == (pytest.approx(0.1), "1")
    assert os.path.exists(os.path.join(out, "synthetic", "model_horizon.png"))


def method_tables(names, epochs=10):
    """Effective-spec [[method]] tables as the engine writes them (the schedule inside)."""
    return "".join(f'\n[[method]]\nname = "{n}"\nalgorithm = "test"\n[method.schedule]\n'
                   f'epochs = {epochs}\n' for n in names)


def test_join_draws_several_files_as_one_study(tmp_path):
    # Seeds 0, 1 of IM3HRL and CURIOUS in one file, seeds 2, 3 of IM3HRL and a variant in another.
    a, b, out = str(tmp_path / "a.h5"), str(tmp_path / "b.h5"), str(tmp_path / "out")
    write_result(a, {"IM3HRL": {0: {"success": ramp(2)}, 1: {"success": ramp(4)}},
                     "CURIOUS": {0: {"success": ramp(6)}, 1: {"success": ramp(8)}}},
                 method_tables(["IM3HRL", "CURIOUS"]))
    write_result(b, {"IM3HRL": {2: {"success": ramp(3)}, 3: {"success": ramp(5)}},
                     "IM3HRL-x": {0: {"success": ramp(7)}}}, method_tables(["IM3HRL", "IM3HRL-x"]))
    r = run(a, b, "--join", "joined", "--method", "IM3HRL", "--method", "IM3HRL-x", "--out", out,
            "--level", "0.75", "--window", "1")
    assert r.returncode == 0, r.stderr
    rows = {row["method"]: row for row in read_csv(os.path.join(out, "methods.csv"))}
    assert set(rows) == {"IM3HRL", "IM3HRL-x"} and rows["IM3HRL"]["study"] == "joined"
    assert rows["IM3HRL"]["to_level_per_seed"] == "200 400 300 500"  # seeds 0-3, in seed order
    assert os.path.exists(os.path.join(out, "joined", "success.pdf"))
    assert "`a.h5 + b.h5`" in open(os.path.join(out, "report.md")).read()


def test_join_refuses_runs_of_another_schedule_or_a_seed_twice(tmp_path):
    a, b, out = str(tmp_path / "a.h5"), str(tmp_path / "b.h5"), str(tmp_path / "out")
    write_result(a, {"IM3HRL": {0: {"success": ramp(2)}}}, method_tables(["IM3HRL"]))
    write_result(b, {"IM3HRL-x": {0: {"success": ramp(2)}}}, method_tables(["IM3HRL-x"], 20))
    r = run(a, b, "--join", "joined", "--out", out)
    assert r.returncode == 2 and "protocol.schedule.epochs" in r.stderr
    write_result(b, {"IM3HRL": {0: {"success": ramp(2)}}}, method_tables(["IM3HRL"]))
    r = run(a, b, "--join", "joined", "--out", out)
    assert r.returncode == 2 and "IM3HRL seed 0 is in an earlier file too" in r.stderr
    r = run(a, "--method", "MHA", "--out", out)
    assert r.returncode == 2 and "--method MHA: not in the files" in r.stderr
    assert not os.path.exists(out)


def test_any_spec_joins_files_whose_specs_differ_and_lists_how(tmp_path):
    a, b, out = str(tmp_path / "a.h5"), str(tmp_path / "b.h5"), str(tmp_path / "out")
    write_result(a, {"IM3HRL": {0: {"success": ramp(2)}}}, method_tables(["IM3HRL"]))
    write_result(b, {"IM3HRL": {1: {"success": ramp(3)}}}, method_tables(["IM3HRL"], 20))
    assert run(a, b, "--join", "joined", "--out", out).returncode == 2
    r = run(a, b, "--join", "joined", "--any-spec", "--out", out)
    assert r.returncode == 0, r.stderr
    report = open(os.path.join(out, "report.md")).read()
    assert "## Where the joined specs differ" in report and "epochs" in report
    r = run(a, "--any-spec", "--out", str(tmp_path / "other"))
    assert r.returncode == 2 and "--any-spec is for --join" in r.stderr
