#!/usr/bin/python3
"""Draws the figures of an im3hrl result file (any file following docs/results-format.md).

  /usr/bin/python3 analysis/plot_results.py results/quick.h5 --out results/quick
  /usr/bin/python3 analysis/plot_results.py results/curious_8_small.h5 results/mg_me_8_small.h5 --out cmp

Several files are drawn together (their methods side by side).

writes
  success.png      success rate per module: mean +/- std over seeds, one line per method
  curriculum_<method>.png   competence C, |LP| and selection probability p per module
                            (one seed, as the paper's Fig. 7)
Unfinished files (.h5.part) are read in SWMR mode, so a run can be watched while it grows.
"""
import argparse
import os
import signal
import sys
import time

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"


def fail(message):
    """Bad input: one line on stderr, exit 2 (the im3hrl program's contract)."""
    print(f"{os.path.basename(sys.argv[0])}: {message}", file=sys.stderr)
    sys.exit(2)


def check_file(path):
    """What h5py would report with a traceback, or not at all: a truncated file makes HDF5's
    SWMR reader retry for minutes. Checked from the superblock before h5py opens the file."""
    if not os.path.exists(path):
        fail(f"{path}: no such file")
    if os.path.isdir(path):
        fail(f"{path}: is a directory")
    if not os.path.isfile(path):
        fail(f"{path}: not a regular file")
    try:
        with open(path, "rb") as f:
            head = f.read(64)
    except OSError as e:
        fail(f"{path}: cannot open: {e.strerror}")
    size = os.path.getsize(path)
    if len(head) < 8 or head[:8] != HDF5_SIGNATURE:
        fail(f"{path}: not an HDF5 file ({'it is empty' if size == 0 else 'no HDF5 signature'})")
    version = head[8]
    offset_size = head[13] if version <= 1 else head[9]
    base_at = 24 if version == 0 else (28 if version == 1 else 12)
    eof_at = base_at + 2 * offset_size
    if offset_size not in (4, 8) or len(head) < eof_at + offset_size:
        fail(f"{path}: not a readable HDF5 file")
    base = int.from_bytes(head[base_at:base_at + offset_size], "little")
    eof = int.from_bytes(head[eof_at:eof_at + offset_size], "little")
    if base + eof > size:
        fail(f"{path}: truncated HDF5 file ({size} bytes of the {base + eof} its superblock "
             "records)")


def check_out_folder(out):
    """The output folder must be creatable and writable; nothing is created here."""
    if os.path.exists(out) and not os.path.isdir(out):
        fail(f"--out {out}: exists and is not a folder")
    parent = out
    while not os.path.exists(parent):
        parent = os.path.dirname(parent) or "."
    if not os.path.isdir(parent) or not os.access(parent, os.W_OK | os.X_OK):
        fail(f"--out {out}: cannot write in {parent}")


def read_everything(path):
    """Opens the file and reads every attribute and dataset (what the figures may touch)."""
    f = open_results_unchecked(path)

    def read(_, obj):  # returns None: anything else would stop visititems
        dict(obj.attrs.items())
        if isinstance(obj, h5py.Dataset):
            obj[()]

    dict(f.attrs.items())
    f.visititems(read)


def probe(path):
    """Reads the whole file once in a forked child: HDF5 1.10 itself can crash on some corrupt
    files (found by fuzzing the C++ reader), and a dataset can fail to read only when the
    figures reach it; either becomes one line and exit 2, before anything is drawn."""
    read_end, write_end = os.pipe()
    pid = os.fork()
    if pid == 0:
        os.close(read_end)
        os.dup2(os.open(os.devnull, os.O_WRONLY), 2)
        code = 0
        try:
            read_everything(path)
        except BaseException as e:  # noqa: B902 - any failure is reported by the parent
            os.write(write_end, str(e).encode()[:500])
            code = 2
        os._exit(code)
    os.close(write_end)
    # Bounded: some corrupt files keep HDF5 busy for minutes (found by fuzzing the C++ reader).
    deadline = time.monotonic() + 30
    done, status = os.waitpid(pid, os.WNOHANG)
    while done == 0 and time.monotonic() < deadline:
        time.sleep(0.01)
        done, status = os.waitpid(pid, os.WNOHANG)
    if done == 0:
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
        fail(f"{path}: malformed result file: reading it did not finish within 30 s")
    with os.fdopen(read_end, "rb") as r:
        message = r.read().decode(errors="replace")
    if os.WIFSIGNALED(status):
        fail(f"{path}: malformed result file: the HDF5 library crashed reading it "
             f"(signal {os.WTERMSIG(status)})")
    if os.WEXITSTATUS(status) != 0 and message:
        fail(f"{path}: malformed result file: {message}")


def open_results(path):
    check_file(path)
    probe(path)
    return open_results_unchecked(path)


def open_results_unchecked(path):
    try:
        return h5py.File(path, "r")
    except OSError:
        pass
    try:
        return h5py.File(path, "r", libver="latest", swmr=True)
    except OSError as e:
        fail(f"{path}: cannot open as an HDF5 file ({e})")


def strings(dataset):
    return [v.decode() if isinstance(v, bytes) else str(v) for v in dataset[()]]


SERIES = {  # dataset: (rank, columns are modules)
    "eval/episode": (1, False), "eval/success": (2, True), "eval/success_achievable": (1, False),
    "curriculum/episode": (1, False), "curriculum/C": (2, True), "curriculum/LP": (2, True),
    "curriculum/p": (2, True), "train/episode": (1, False),
}


def check_trial(path, where, trial, modules, finished=False):
    """Ranks, types and module columns of every series; in a finished run (every row whole) also
    equal lengths within each group, which the readers otherwise cut to the shortest."""
    for name, (rank, by_module) in SERIES.items():
        if name not in trial:
            fail(f"{path}: malformed result file: dataset {where}/{name} is missing")
        d = trial[name]
        if not isinstance(d, h5py.Dataset) or d.ndim != rank or d.dtype.kind not in "iuf" or (
                by_module and d.shape[1] != modules):
            fail(f"{path}: malformed result file: dataset {where}/{name} has shape {d.shape} "
                 f"and type {getattr(d, 'dtype', '?')}, expected rank {rank}"
                 + (f" with {modules} columns" if by_module else ""))
    if finished:
        for group in ("eval", "curriculum"):
            lengths = {n: trial[n].shape[0] for n in SERIES if n.startswith(group + "/")}
            if len(set(lengths.values())) > 1:
                fail(f"{path}: malformed result file: the {group} series of the finished trial "
                     f"{where} differ in length ({lengths})")


def require_hard_links(path, group, where=""):
    """Exit 2 if anything under `group` is a soft or external link: the engine writes neither, and
    an external link would make this script open whatever file a crafted result names."""
    for name in group.keys():
        link = group.get(name, getlink=True)
        if not isinstance(link, h5py.HardLink):
            kind = "link to another file" if isinstance(link, h5py.ExternalLink) else "soft link"
            fail(f"{path}: {where}{name} is a {kind}; result files hold only plain groups and "
                 "datasets")
        child = group[name]
        if isinstance(child, h5py.Group):
            require_hard_links(path, child, f"{where}{name}/")


def pool(methods, path, method, info):
    """Adds one file's `info` of `method` to `methods`: a method already there (read from an
    earlier file) gains these seeds; a seed in both, or other modules, is an error."""
    if method not in methods:
        methods[method] = info
        return
    known = methods[method]
    if known["modules"] != info["modules"] or list(known["achievable"]) != list(
            info["achievable"]):
        fail(f"{path}: method {method} has other modules here ({info['modules']}) than in "
             f"an earlier file ({known['modules']})")
    twice = sorted(set(known["trials"]) & set(info["trials"]))
    if twice:
        fail(f"{path}: {method} seed {twice[0]} is in an earlier file too")
    known["trials"] = dict(sorted({**known["trials"], **info["trials"]}.items()))


def load(path, methods=None):
    """{method: {"modules": [...], "achievable": [...], "trials": {seed: group}}}, added to
    `methods`: a method already there gains this file's seeds (a seed in both, or other modules,
    is an error). Exits 2 with one line for a file that is not a readable im3hrl result."""
    methods = {} if methods is None else methods
    f = open_results(path)
    try:
        if f.attrs.get("format") != "im3hrl-results":
            fail(f"{path}: not an im3hrl result file (no format=\"im3hrl-results\")")
        if f.attrs.get("format_version") != 1:
            fail(f"{path}: result format_version {f.attrs.get('format_version')} is not "
                 "supported (this script reads version 1)")
        require_hard_links(path, f)
        if "trials" not in f:
            fail(f"{path}: malformed result file: no group trials")
        for method, group in f["trials"].items():
            modules = strings(group["modules/name"])
            achievable = list(group["modules/achievable"][()])
            if not modules or len(achievable) != len(modules):
                fail(f"{path}: malformed result file: trials/{method}/modules")
            trials = {}
            for name, trial in group.items():
                if name.startswith("seed_"):
                    check_trial(path, f"trials/{method}/{name}", trial, len(modules),
                                finished=f.attrs.get("status") == "complete")
                    trials[int(name[5:])] = trial
            pool(methods, path, method,
                 {"modules": modules, "achievable": achievable, "trials": trials})
    except (KeyError, OSError, ValueError, TypeError, AttributeError, IndexError) as e:
        fail(f"{path}: malformed result file: {e}")
    return f, methods


def stack_by_seed(trials, dataset):
    """Rows common to every seed: (seeds, rows, ...) plus the episode axis of that length.
    Rows are appended field by field, so a growing or crashed file may hold one more value in
    some series: everything is cut to the shortest."""
    group = dataset.split("/")[0]
    series, episodes = [], []
    for t in trials.values():
        n = min(t[dataset].shape[0], t[group + "/episode"].shape[0])
        if n > 0:
            series.append(t[dataset][:n])
            episodes.append(t[group + "/episode"][:n])
    if not series:
        return None, None
    n = min(s.shape[0] for s in series)
    return np.stack([s[:n] for s in series]), episodes[0][:n]


def plot_success(methods, title, out_path):
    modules = next(iter(methods.values()))["modules"]
    panels = len(modules) + 1
    cols = min(panels, 3)
    rows = (panels + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.0 * rows), squeeze=False)
    for method, info in methods.items():
        success, episodes = stack_by_seed(info["trials"], "eval/success")
        achievable, _ = stack_by_seed(info["trials"], "eval/success_achievable")
        if success is None:
            continue
        x = episodes / 1000.0
        label = f"{method} ({len(info['trials'])} seeds)"
        for m, name in enumerate(info["modules"]):
            if m >= panels - 1:
                break
            ax = axes.flat[m]
            mean = np.nanmean(success[:, :, m], axis=0)
            std = np.nanstd(success[:, :, m], axis=0)
            (line,) = ax.plot(x, mean, label=label)
            ax.fill_between(x, mean - std, mean + std, color=line.get_color(), alpha=0.2)
        ax = axes.flat[panels - 1]
        mean = np.nanmean(achievable, axis=0)
        std = np.nanstd(achievable, axis=0)
        (line,) = ax.plot(x, mean, label=label)
        ax.fill_between(x, mean - std, mean + std, color=line.get_color(), alpha=0.2)
    names = modules + ["mean over achievable modules"]
    for i, ax in enumerate(axes.flat):
        if i >= panels:
            ax.axis("off")
            continue
        ax.set_title(names[i])
        ax.set_ylim(-0.05, 1.05)
        ax.set_xlabel("training episodes (x10^3)")
        ax.set_ylabel("success rate")
        ax.grid(alpha=0.3)
    axes.flat[panels - 1].legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out_path, dpi=90)
    plt.close(fig)


def draw_curriculum(trial, info, title):
    """C, |LP| and p per module of one trial (the paper's Fig. 7), or None without rows."""
    if trial["curriculum/episode"].shape[0] == 0:
        return None
    n = min(trial[d].shape[0] for d in ("curriculum/episode", "curriculum/C", "curriculum/LP",
                                         "curriculum/p"))
    x = trial["curriculum/episode"][:n] / 1000.0
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.4))
    series = [("curriculum/C", "competence C"), ("curriculum/LP", "|LP|"),
              ("curriculum/p", "selection probability p")]
    for ax, (dataset, label) in zip(axes, series):
        values = trial[dataset][:n]
        if dataset.endswith("LP"):
            values = np.abs(values)
        for m, name in enumerate(info["modules"]):
            ax.plot(x, values[:, m], label=name, linestyle="-" if info["achievable"][m] else ":")
        ax.set_title(label)
        ax.set_xlabel("training episodes (x10^3)")
        ax.grid(alpha=0.3)
    axes[0].set_ylim(-0.05, 1.05)
    axes[2].legend(fontsize=7, ncol=2)
    fig.suptitle(title)
    return fig


def plot_curriculum(method, info, seed, out_path):
    fig = draw_curriculum(info["trials"][seed], info, f"{method}, seed {seed}")
    if fig is None:
        return False
    fig.tight_layout()
    fig.savefig(out_path, dpi=90)
    plt.close(fig)
    return True


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("results", nargs="+", help="result files (.h5 or .h5.part)")
    parser.add_argument("--out", help="output folder (default: next to the file)")
    parser.add_argument("--seed", type=int, help="seed for the curriculum plots (default: first)")
    args = parser.parse_args()
    out = args.out or os.path.splitext(args.results[0].replace(".part", ""))[0]
    check_out_folder(out)
    methods, statuses = {}, []
    for path in args.results:
        f, methods = load(path, methods)
        statuses.append(f"{os.path.basename(path)}: {f.attrs.get('status')}")
    # Only once every input has been read: a bad file leaves no empty folder behind.
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as e:
        fail(f"--out {out}: {e.strerror}")
    title = ", ".join(statuses)
    written = [os.path.join(out, "success.png")]
    plot_success(methods, title, written[0])
    for method, info in methods.items():
        if not info["trials"]:
            continue
        seed = args.seed if args.seed in info["trials"] else min(info["trials"])
        path = os.path.join(out, f"curriculum_{method}.png")
        if plot_curriculum(method, info, seed, path):
            written.append(path)
    for path in written:
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
