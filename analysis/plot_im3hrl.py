#!/usr/bin/python3
"""Draws IM3HRL's own diagnostics from the train/ series of a result file (docs/im3hrl.md).

  /usr/bin/python3 analysis/plot_im3hrl.py results/im3hrl_4_small.h5 --out results/im3hrl_4_small

Only methods that record them (algorithms im3hrl, im3hrl_her, mha) are drawn. Writes
  model_horizon.png   achieved-goal prediction error of the dynamics model vs rollout horizon,
                      per module, on held-out real episodes (mean over the last --tail cycles
                      and the seeds), and its evolution at horizons 1, 10, 30
  proposals_<method>.png  per module: the high level's proposals per cycle, their success at T
                      and the spread (std) of the proposed goals: a collapse shows as spread -> 0
  relabel.png         fraction of successful (r = 0) rows among FGRS- and HER-relabeled rows,
                      the mean ||g_FGRS - g_HER|| and the mean imagined steps
Series over training are the seeds' mean, with their min-max range shaded (2-4 seeds: a std band
would claim a spread the data cannot estimate). Files are read by analysis/results.py (it
handles growing .h5.part files); a file it refuses is one line on stderr and exit 2. figures.py
draws the same diagnostics per study. Also runs as /usr/bin/python3 -m analysis.plot_im3hrl ...
from the repository root.
"""
import argparse
import os
import re
import sys
import warnings

if not __package__:  # run by its path (analysis/plot_im3hrl.py, from any folder), not with -m:
    # the repository root on sys.path once, so that analysis/ is imported as the package.
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from analysis import cli  # noqa: E402
from analysis import study as st  # noqa: E402
from analysis.results import ResultFileError, load  # noqa: E402

warnings.filterwarnings("ignore", "Mean of empty slice")

HORIZON = re.compile(r"model_ag_error_h(\d+)_(.+)")


def save_all(fig, out_path):
    """out_path: one path, or several (one drawing saved as PNG and PDF, say)."""
    for path in [out_path] if isinstance(out_path, str) else out_path:
        fig.savefig(path, dpi=90, **({"metadata": {"CreationDate": None}}
                                     if path.endswith(".pdf") else {}))


def series(trial, name):
    n = min(trial["train/" + name].shape[0], trial["train/episode"].shape[0])
    return trial["train/episode"][:n] / 1000.0, trial["train/" + name][:n]


def smooth(y, k=10):
    if len(y) < k:
        return y
    out = np.full_like(y, np.nan, dtype=float)
    for i in range(len(y)):
        window = y[max(0, i - k + 1): i + 1]
        out[i] = np.nanmean(window) if np.any(np.isfinite(window)) else np.nan
    return out


def seed_band(info, name, k=10):
    """The seeds' mean of one train/ series (each smoothed over k cycles first) and their min and
    max, cut to the rows every seed holds: (x, mean, lo, hi, seeds), or None when no seed has a
    finite value of it (an older build's file; a method without that part, MHA's model).
    A method's seeds share its schedule, so row i is the same episode in each."""
    runs = [series(t, name) for t in info["trials"].values() if "train/" + name in t]
    runs = [r for r in runs if len(r[0])]  # a seed of a growing .part without rows yet
    if not runs:
        return None
    n = min(len(x) for x, _ in runs)
    ys = np.stack([smooth(np.asarray(y[:n], dtype=float), k) for _, y in runs])
    finite = np.isfinite(ys).any(axis=0)
    if not finite.any():
        return None
    mean, lo, hi = (np.full(n, np.nan) for _ in range(3))
    mean[finite] = np.nanmean(ys[:, finite], axis=0)
    lo[finite] = np.nanmin(ys[:, finite], axis=0)
    hi[finite] = np.nanmax(ys[:, finite], axis=0)
    return runs[0][0][:n], mean, lo, hi, len(runs)


def plot_band(ax, band, style="-", label=None):
    """The mean as a line and, over two or more seeds, the min-max range as a shaded band."""
    x, mean, lo, hi, seeds = band
    (line,) = ax.plot(x, mean, style, label=label)
    if seeds > 1:
        ax.fill_between(x, lo, hi, color=line.get_color(), alpha=0.15, linewidth=0)
    return seeds


def seeds_title(counts):
    """'mean of 2 seeds, band min-max' for the seed counts of the lines drawn in one figure."""
    counts = sorted(set(counts))
    if not counts:
        return ""
    if counts == [1]:
        return "1 seed"
    return f"mean of {'/'.join(map(str, counts))} seeds, band min-max"


def im3hrl_methods(methods):
    """The methods that record IM3HRL's train/ series; ResultFileError if one of those series is
    not a 1-D numeric series."""
    chosen = {m: i for m, i in methods.items()
              if i["trials"] and "train/fgrs_rows" in next(iter(i["trials"].values()))}
    for method, info in chosen.items():  # the train/ series drawn here: 1-D numbers each
        for seed, trial in info["trials"].items():
            for name, d in trial["train"].items():
                if getattr(d, "ndim", None) != 1 or d.dtype.kind not in "iuf":
                    raise ResultFileError(
                        trial.file.filename, f"malformed result file: dataset trials/{method}/"
                        f"seed_{seed}/train/{name} is not a 1-D numeric series")
    return chosen


def plot_horizons(methods, tail, out_path):
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.6))
    drawn = False
    counts = []
    for method, info in methods.items():
        trial0 = next(iter(info["trials"].values()))
        names = [k for k in trial0["train"].keys() if HORIZON.match(k)]
        if not names:
            continue
        for m, module in enumerate(info["modules"]):
            if not info["achievable"][m]:
                continue
            hs = sorted({int(HORIZON.match(k).group(1)) for k in names
                         if HORIZON.match(k).group(2) == module})
            values = []
            for h in hs:
                # As report.py's table: a seed without a finite error is left out.
                per_seed = [e for t in info["trials"].values()
                            if (e := st.model_error(t, h, module, tail)) is not None]
                values.append(np.mean(per_seed) if per_seed else np.nan)
            if hs and np.any(np.isfinite(values)):
                axes[0].plot(hs, values, marker="o", label=f"{method}: {module}")
                drawn = True
        module = info["modules"][1] if len(info["modules"]) > 1 else info["modules"][0]
        for h in (1, 10, 30):
            band = seed_band(info, f"model_ag_error_h{h}_{module}")
            if band is not None:
                counts.append(plot_band(axes[1], band, label=f"{method}: {module}, h={h}"))
    if not drawn:
        plt.close(fig)
        return False
    axes[0].set_xlabel("rollout horizon (env steps)")
    axes[0].set_ylabel("achieved-goal error (m)")
    axes[0].set_yscale("log")
    axes[0].set_title(f"model error vs horizon (median of the last {tail} cycles)")
    axes[1].set_xlabel("training episodes (x10^3)")
    axes[1].set_yscale("log")
    axes[1].set_title(f"during training ({seeds_title(counts)})")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6)
    fig.tight_layout()
    save_all(fig, out_path)
    plt.close(fig)
    return True


def plot_proposals(method, info, out_path):
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.4))
    counts = []
    for m, module in enumerate(info["modules"]):
        style = "-" if info["achievable"][m] else ":"
        for ax, key in zip(axes, ("proposals_", "proposal_success_", "proposal_spread_")):
            band = seed_band(info, key + module)
            if band is not None:
                counts.append(plot_band(ax, band, style, label=module))
    titles = ("proposals per cycle", "proposal success at T", "proposal spread (std, m)")
    for ax, title in zip(axes, titles):
        ax.set_title(title)
        ax.set_xlabel("training episodes (x10^3)")
        ax.grid(alpha=0.3)
    axes[1].set_ylim(-0.05, 1.05)
    if axes[2].get_legend_handles_labels()[0]:
        axes[2].legend(fontsize=7)
    fig.suptitle(f"{method}: the high level's proposals ({seeds_title(counts)}, 10-cycle means)")
    fig.tight_layout()
    save_all(fig, out_path)
    plt.close(fig)


def plot_relabel(methods, out_path):
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.4))
    counts = []
    for method, info in methods.items():
        for key, ax, label in (("fgrs_positive", axes[0], "FGRS"), ("her_positive", axes[0], "HER"),
                               ("fgrs_goal_shift", axes[1], None), ("fgrs_steps", axes[2], None)):
            band = seed_band(info, key)
            if band is not None:
                counts.append(plot_band(ax, band, label=f"{method} {label or ''}".strip()))
    axes[0].set_title("successful relabeled rows (r = 0)")
    axes[1].set_title("mean ||g_FGRS - g_HER|| (m)")
    axes[1].set_yscale("log")
    axes[2].set_title("mean imagined steps per FGRS row")
    for ax in axes:
        ax.set_xlabel("training episodes (x10^3)")
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    fig.suptitle(f"relabeling ({seeds_title(counts)}, 10-cycle means)")
    fig.tight_layout()
    save_all(fig, out_path)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("results", nargs="+", help="result files (.h5 or .h5.part)")
    parser.add_argument("--out", help="output folder (default: next to the file)")
    parser.add_argument("--tail", type=int, default=50, help="cycles averaged for model_horizon")
    args = parser.parse_args()
    out = args.out or os.path.splitext(args.results[0].replace(".part", ""))[0]
    cli.check_out_folder(out)
    methods = {}
    for path in args.results:
        _, methods = load(path, methods)
    cli.make_out_folder(out)  # only once every input has been read
    methods = im3hrl_methods(methods)
    written = []
    path = os.path.join(out, "model_horizon.png")
    if plot_horizons(methods, args.tail, path):
        written.append(path)
    for method, info in methods.items():
        path = os.path.join(out, f"proposals_{method}.png")
        plot_proposals(method, info, path)
        written.append(path)
    if methods:
        path = os.path.join(out, "relabel.png")
        plot_relabel(methods, path)
        written.append(path)
    for path in written:
        print(f"wrote {path}")


if __name__ == "__main__":
    cli.run(main)
