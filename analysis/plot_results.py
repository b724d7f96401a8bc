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
Files are read by analysis/results.py; a file it refuses is one line on stderr and exit 2.
Also runs as /usr/bin/python3 -m analysis.plot_results ... from the repository root.
"""
import argparse
import os
import sys

if not __package__:  # run by its path (analysis/plot_results.py, from any folder), not with -m:
    # the repository root on sys.path once, so that analysis/ is imported as the package.
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from analysis import cli  # noqa: E402
from analysis.results import load, stack_by_seed  # noqa: E402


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
    cli.check_out_folder(out)
    methods, statuses = {}, []
    for path in args.results:
        f, methods = load(path, methods)
        statuses.append(f"{os.path.basename(path)}: {f.attrs.get('status')}")
    cli.make_out_folder(out)  # only once every input has been read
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
    cli.run(main)
