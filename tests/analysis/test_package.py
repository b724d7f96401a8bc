"""analysis/ as a package: its library modules raise ResultFileError / UsageError (never exit);
each command-line tool turns them into one line on stderr and exit 2; the tools run with -m from
the repository root and by their path from any folder."""
import ast
import os
import subprocess
import sys

import h5py
import numpy as np
import pytest

from analysis import results, spec_check, study
from analysis.results import InputError, ResultFileError, UsageError
from test_figures import ramp, write_result

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
TOOLS = ["figures", "compare_methods", "plot_results", "plot_im3hrl", "preregistered"]
LIBRARY = ["results", "stats", "study", "report", "spec_check"]


@pytest.fixture
def good(tmp_path):
    path = str(tmp_path / "good.h5")
    write_result(path, {"M": {0: {"success": ramp(2)}}})
    return path


def bad_file(tmp_path, kind, good):
    """A missing, empty, non-HDF5, truncated or incomplete (a dataset missing) result file."""
    path = str(tmp_path / f"{kind}.h5")
    if kind == "empty":
        open(path, "wb").close()
    elif kind == "garbage":
        with open(path, "wb") as f:
            f.write(b"not hdf5 at all")
    elif kind == "truncated":
        with open(good, "rb") as f:
            data = f.read()
        with open(path, "wb") as f:
            f.write(data[:len(data) // 2])
    elif kind == "incomplete":
        write_result(path, {"M": {0: {"success": ramp(2)}}})
        with h5py.File(path, "a") as f:
            del f["trials/M/seed_0/curriculum/p"]
    return path


BAD = {"missing": "no such file", "empty": "not an HDF5 file (it is empty)",
       "garbage": "not an HDF5 file (no HDF5 signature)", "truncated": "truncated HDF5 file",
       "incomplete": "dataset trials/M/seed_0/curriculum/p is missing"}


@pytest.mark.parametrize("kind", sorted(BAD))
def test_the_reader_raises_result_file_error_naming_the_file(tmp_path, good, kind):
    path = bad_file(tmp_path, kind, good)
    for read in (results.load, study.load_study):
        with pytest.raises(ResultFileError) as caught:  # not SystemExit
            read(path)
        assert caught.value.path == path and BAD[kind] in caught.value.problem
        assert str(caught.value) == f"{path}: {caught.value.problem}"
        assert isinstance(caught.value, InputError)


def test_study_checks_raise_too(tmp_path):
    part = str(tmp_path / "r.h5.part")
    write_result(part, {"M": {0: {"success": ramp(2)}}}, status="running")
    with pytest.raises(ResultFileError, match="unfinished run"):
        study.load_study(part)
    failed = str(tmp_path / "failed.h5")
    write_result(failed, {"M": {0: {"success": ramp(2)}}}, status="failed")
    with pytest.raises(ResultFileError, match=r"a failed run \(worker 1 threw\)"):
        study.load_study(failed)
    assert study.load_study(part, allow_partial=True).status == "running"


def test_a_seed_twice_a_bad_spec_and_an_unknown_method_raise(tmp_path, good):
    _, methods = results.load(good)
    with pytest.raises(ResultFileError, match="M seed 0 is in an earlier file too"):
        results.load(good, methods)
    bad_spec = str(tmp_path / "spec.h5")
    write_result(bad_spec, {"M": {0: {"success": ramp(2)}}})
    with h5py.File(bad_spec, "a") as f:
        f.attrs["spec"] = "not = [toml"
    with h5py.File(bad_spec, "r") as f, pytest.raises(ResultFileError, match="is not TOML"):
        spec_check.spec_of(bad_spec, f)
    with pytest.raises(UsageError, match="--method X: not in the files"):
        spec_check.pick_methods(["X"], ["M"])
    a = {"experiment": {"name": "a"}, "method": [{"name": "M", "schedule": {"epochs": 1}}]}
    b = {"experiment": {"name": "b"}, "method": [{"name": "N", "schedule": {"epochs": 2}}]}
    with pytest.raises(ResultFileError, match="b.h5: its spec differs from a.h5's"):
        spec_check.check_specs(["a.h5", "b.h5"], [a, b], any_spec=False)
    assert spec_check.check_specs(["a.h5", "b.h5"], [a, b], any_spec=True)[0].startswith(
        "b.h5: its spec differs from a.h5's in protocol.schedule.epochs")


@pytest.mark.parametrize("module", LIBRARY)
def test_library_modules_never_exit_or_print(module):
    with open(os.path.join(ROOT, "analysis", f"{module}.py")) as f:
        tree = ast.parse(f.read())
    names = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)}
    attributes = {n.attr for n in ast.walk(tree) if isinstance(n, ast.Attribute)}
    assert "print" not in names and "exit" not in attributes and "exit" not in names
    assert "sys" not in names  # no sys.exit, no sys.path changes


def run_tool(tool, *args, module=False, cwd=ROOT):
    command = ["-m", f"analysis.{tool}"] if module else [os.path.join(ROOT, "analysis",
                                                                      f"{tool}.py")]
    return subprocess.run([sys.executable, *command, *args], capture_output=True, text=True,
                          cwd=cwd)


@pytest.mark.parametrize("tool", TOOLS)
@pytest.mark.parametrize("kind", ["missing", "garbage", "incomplete"])
def test_each_tool_maps_a_result_file_error_to_exit_2(tmp_path, good, tool, kind):
    path, out = bad_file(tmp_path, kind, good), str(tmp_path / "out")
    r = run_tool(tool, path, "--out", out)
    assert r.returncode == 2, r.stderr
    assert r.stderr.startswith(f"{tool}.py: {path}: ") and BAD[kind] in r.stderr
    assert len(r.stderr.splitlines()) == 1 and "Traceback" not in r.stderr


@pytest.mark.parametrize("tool", TOOLS)
def test_each_tool_maps_a_usage_error_to_exit_2(tmp_path, good, tool):
    r = run_tool(tool, good, "--out", good)  # --out is a file
    assert r.returncode == 2, r.stderr
    assert r.stderr == f"{tool}.py: --out {good}: exists and is not a folder\n"


def test_a_train_series_of_another_shape_names_its_file(tmp_path):
    path = str(tmp_path / "m.h5")
    write_result(path, {"IM3HRL": {0: {"success": ramp(2), "train": {"fgrs_rows": np.ones(5)}}}})
    with h5py.File(path, "a") as f:
        f["trials/IM3HRL/seed_0/train/fgrs_steps"] = np.ones((5, 2))
    for tool in ("plot_im3hrl", "figures"):
        r = run_tool(tool, path, "--out", str(tmp_path / "out"))
        assert r.returncode == 2 and "Traceback" not in r.stderr, r.stderr
        assert (f"{tool}.py: {path}: malformed result file: dataset "
                "trials/IM3HRL/seed_0/train/fgrs_steps is not a 1-D numeric series") in r.stderr


@pytest.mark.parametrize("tool", TOOLS)
def test_tools_run_with_dash_m_from_the_root_and_by_path_from_any_folder(tmp_path, tool):
    as_module = run_tool(tool, "--help", module=True)
    by_path = run_tool(tool, "--help", cwd=str(tmp_path))
    assert as_module.returncode == 0 and by_path.returncode == 0, as_module.stderr + by_path.stderr
    assert as_module.stdout == by_path.stdout and f"usage: {tool}.py" in by_path.stdout


def test_figures_draws_the_same_by_path_and_with_dash_m(tmp_path, good):
    a, b = str(tmp_path / "a"), str(tmp_path / "b")
    assert run_tool("figures", good, "--out", a, cwd=str(tmp_path)).returncode == 0
    assert run_tool("figures", good, "--out", b, module=True).returncode == 0
    for name in ("report.md", "methods.csv", "synthetic/success.png", "synthetic/success.pdf"):
        with open(os.path.join(a, name), "rb") as x, open(os.path.join(b, name), "rb") as y:
            assert x.read() == y.read(), name
