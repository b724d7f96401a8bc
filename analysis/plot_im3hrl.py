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
Reuses plot_results.load (its reader handles growing .h5.part files).
"""
import argparse
import os
import re
import sys
import warnings

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_results import check_out_folder, fail, load  # noqa: E402
import study as st  # noqa: E402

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


def im3hrl_methods(methods):
    chosen = {m: i for m, i in methods.items()
              if i["trials"] and "train/fgrs_rows" in next(iter(i["trials"].values()))}
    for method, info in chosen.items():  # the train/ series drawn here: 1-D numbers each
        for seed, trial in info["trials"].items():
            for name, d in trial["train"].items():
                if getattr(d, "ndim", None) != 1 or d.dtype.kind not in "iuf":
                    fail(f"malformed result file: dataset trials/{method}/seed_{seed}/train/"
                         f"{name} is not a 1-D numeric series")
    return chosen


def plot_horizons(methods, tail, out_path):
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.6))
    drawn = False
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
        t = next(iter(info["trials"].values()))
        module = info["modules"][1] if len(info["modules"]) > 1 else info["modules"][0]
        for h in (1, 10, 30):
            key = f"model_ag_error_h{h}_{module}"
            if "train/" + key in t:
                x, y = series(t, key)
                axes[1].plot(x, smooth(y), label=f"{method}: {module}, h={h}")
    if not drawn:
        plt.close(fig)
        return False
    axes[0].set_xlabel("rollout horizon (env steps)")
    axes[0].set_ylabel("achieved-goal error (m)")
    axes[0].set_yscale("log")
    axes[0].set_title(f"model error vs horizon (median of the last {tail} cycles)")
    axes[1].set_xlabel("training episodes (x10^3)")
    axes[1].set_yscale("log")
    axes[1].set_title("model error during training (first seed)")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6)
    fig.tight_layout()
    save_all(fig, out_path)
    plt.close(fig)
    return True


def plot_proposals(method, info, out_path):
    trial = next(iter(info["trials"].values()))
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.4))
    for m, module in enumerate(info["modules"]):
        style = "-" if info["achievable"][m] else ":"
        for ax, key in zip(axes, ("proposals_", "proposal_success_", "proposal_spread_")):
            if "train/" + key + module not in trial:
                continue
            x, y = series(trial, key + module)
            ax.plot(x, smooth(y), style, label=module)
    titles = ("proposals per cycle", "proposal success at T", "proposal spread (std, m)")
    for ax, title in zip(axes, titles):
        ax.set_title(title)
        ax.set_xlabel("training episodes (x10^3)")
        ax.grid(alpha=0.3)
    axes[1].set_ylim(-0.05, 1.05)
    if axes[2].get_legend_handles_labels()[0]:
        axes[2].legend(fontsize=7)
    fig.suptitle(f"{method}: the high level's proposals (first seed, 10-cycle means)")
    fig.tight_layout()
    save_all(fig, out_path)
    plt.close(fig)


def plot_relabel(methods, out_path):
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.4))
    for method, info in methods.items():
        trial = next(iter(info["trials"].values()))
        for key, ax, label in (("fgrs_positive", axes[0], "FGRS"), ("her_positive", axes[0], "HER"),
                               ("fgrs_goal_shift", axes[1], None), ("fgrs_steps", axes[2], None)):
            if "train/" + key not in trial:  # a file of an older build
                continue
            x, y = series(trial, key)
            if np.any(np.isfinite(y)):
                ax.plot(x, smooth(y), label=f"{method} {label or ''}".strip())
    axes[0].set_title("successful relabeled rows (r = 0)")
    axes[1].set_title("mean ||g_FGRS - g_HER|| (m)")
    axes[1].set_yscale("log")
    axes[2].set_title("mean imagined steps per FGRS row")
    for ax in axes:
        ax.set_xlabel("training episodes (x10^3)")
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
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
    check_out_folder(out)
    methods = {}
    for path in args.results:
        _, methods = load(path, methods)
    try:  # only once every input has been read
        os.makedirs(out, exist_ok=True)
    except OSError as e:
        fail(f"--out {out}: {e.strerror}")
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
    main()
