"""scripts/run-study.sh: argument errors exit 2 before anything runs; a tiny two-spec study
runs in order and ends with its figures and report (when a build is present)."""
import os
import subprocess

import pytest

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
SCRIPT = os.path.join(ROOT, "scripts", "run-study.sh")
ENGINE = os.path.join(ROOT, "build", "im3hrl")
TINY = """[experiment]
name = "{name}"
seeds = [0, 1]
[env]
type = "point_mass"
modules = ["reach", "distractor"]
episode_steps = 20
[schedule]
epochs = 3
cycles = 2
workers = 2
envs_per_worker = 1
updates = 0
eval_episodes = 8
[[method]]
name = "random-lp"
algorithm = "random"
selection = "lp"
"""


def run(args, tmp_path, **env):
    full = dict(os.environ, IM3HRL_STUDIES=str(tmp_path / "studies"),
                IM3HRL_RESULTS=str(tmp_path / "results"), **env)
    return subprocess.run([SCRIPT, *args], capture_output=True, text=True, env=full, cwd=ROOT)


@pytest.fixture
def study(tmp_path):
    folder = tmp_path / "studies" / "tiny"
    folder.mkdir(parents=True)
    for name in ("fig01_a", "fig02_b"):
        (folder / f"{name}.toml").write_text(TINY.format(name=f"tiny_{name}"))
    return tmp_path


def test_argument_errors_exit_2(study):
    assert run([], study).returncode == 2
    r = run(["nope"], study)
    assert r.returncode == 2 and "no study" in r.stderr and "tiny" in r.stderr
    r = run(["tiny", "--only", "fig99"], study)
    assert r.returncode == 2 and "matches fig99" in r.stderr
    r = run(["tiny"], study, IM3HRL="/nonexistent/im3hrl")
    assert r.returncode == 2 and "build first" in r.stderr
    assert not (study / "results").exists()


def test_a_bad_spec_stops_the_study_before_anything_runs(study):
    if not os.path.exists(ENGINE):
        pytest.skip("no build/im3hrl")
    (study / "studies" / "tiny" / "fig03_bad.toml").write_text("[experiment]\nname = 3\n")
    r = run(["tiny"], study)
    assert r.returncode == 2 and "fig03_bad.toml" in r.stderr
    assert not list((study / "results").glob("tiny/*.h5"))


def test_runs_the_specs_in_order_then_draws_the_report(study):
    if not os.path.exists(ENGINE):
        pytest.skip("no build/im3hrl")
    r = run(["tiny", "--only", "fig02", "--quiet"], study)
    assert r.returncode == 0, r.stderr
    results = study / "results" / "tiny"
    assert sorted(p.name for p in results.glob("*.h5")) == ["fig02_b.h5"]
    # --force: fig02's file is current (kept) only in a clean checkout, rerun otherwise.
    r = run(["tiny", "--force"], study)
    assert r.returncode == 0, r.stderr
    assert r.stdout.index("fig01_a") < r.stdout.index("fig02_b")
    assert (results / "fig01_a.h5").exists()
    assert (results / "figures" / "report.md").exists()
    assert (results / "figures" / "tiny_fig01_a" / "success.pdf").exists()


def test_keep_complete_keeps_the_files_of_an_earlier_build(study):
    if not os.path.exists(ENGINE):
        pytest.skip("no build/im3hrl")
    assert run(["tiny", "--quiet"], study).returncode == 0
    r = run(["tiny", "--keep-complete"], study)
    assert r.returncode == 0, r.stderr
    assert r.stderr.count("is complete from the same spec") == 2


def test_an_interrupted_spec_resumes_from_its_checkpoints(study):
    if not os.path.exists(ENGINE):
        pytest.skip("no build/im3hrl")
    # A checkpoint folder left by an interrupted run: the script passes --resume, so the engine
    # reads it (and refuses this one, which is no checkpoint) rather than starting over.
    # The folder carries the engine's marker, as every checkpoint folder it makes does.
    results = study / "results" / "tiny"
    (results / "fig01_a.h5.ckpt").mkdir(parents=True)
    (results / "fig01_a.h5.ckpt" / "IM3HRL_CHECKPOINTS").write_text("made by im3hrl\n")
    (results / "fig01_a.h5.ckpt" / "trial_0.h5").write_text("not a checkpoint")
    r = run(["tiny", "--only", "fig01", "--quiet"], study)
    assert r.returncode == 2 and "trial_0.h5: cannot open as a checkpoint" in r.stderr, r.stderr
    # Without a checkpoint folder --resume starts every trial afresh; given twice it is one.
    (results / "fig01_a.h5.ckpt" / "trial_0.h5").unlink()
    r = run(["tiny", "--only", "fig01", "--quiet", "--resume"], study)
    assert r.returncode == 0, r.stderr
    assert (results / "fig01_a.h5").exists()
