#!/usr/bin/python3
"""Compares the methods of im3hrl result files: curves, episodes to a threshold, train traces.

  /usr/bin/python3 analysis/compare_methods.py docs/results/nn_precision/her_reach.h5 \
      --threshold 0.9 --out docs/results/nn_precision/her_reach

For every method (seeds pooled): the test success of the achievable modules (mean +/- std over
seeds, the population std, in the figure), the training episodes until the success first reaches
--threshold (per seed; the success is the mean over the achievable modules of the evaluation,
smoothed over --window consecutive evaluations), the final success (mean of the last --window
evaluations) and the train/ traces (critic loss, Q mean, ...) side by side. Writes
  curves.png      success (mean over achievable modules) and every train/ metric per method
  summary.md      one row per method: seeds, episodes to threshold (each seed, mean +/- sample
                  std), final success (each seed, mean +/- sample std)
When the methods' tables differ in one numeric key only, one value per method (a parameter
sweep: Figs. 12 and 13; not under --any-spec), also sweep.png (final success and episodes to
threshold against the key's value: each seed a dot, the mean +/- sample std a bar) and
summary.md's sweep table, ordered by the value.
With two methods, a Welch t-test and a Mann-Whitney U test of both measures (analysis/stats.py),
and under each the difference of means with its 95 % bootstrap CI, the exact permutation p, the
exact sign-flip p over the seeds both methods ran, P(first better) with its CI (report.inference),
then both permutation p Holm-adjusted as one family; with 2-3 seeds they can only flag a large
difference, never establish equality.
Files of several runs are compared as one study: a method in several files pools their seeds (a
seed twice is an error), and their effective specs must agree apart from the experiment's name,
seeds and methods, and a method's table wherever it appears (else exit 2; --any-spec compares
them anyway and lists the differences); --method picks the methods compared (repeatable, in
that order); --train-metric picks the train/ panels. summary.md says in which keys each
method's table differs from the first method's: what the comparison varies.
Files are read by analysis/results.py (it handles growing .h5.part files); a file it refuses,
a missing file or a bad argument is one line on stderr and exit 2. Also runs as
/usr/bin/python3 -m analysis.compare_methods ... from the repository root.
"""
import argparse
import os
import sys
import textwrap
import warnings

if not __package__:  # run by its path (analysis/compare_methods.py, from any folder), not with
    # -m: the repository root on sys.path once, so that analysis/ is imported as the package.
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from analysis import cli, report, stats  # noqa: E402
from analysis.results import ResultFileError, UsageError, load, stack_by_seed  # noqa: E402
from analysis.spec_check import (check_specs, keep_tables, pick_methods, spec_of,  # noqa: E402
                                 swept_key)
from analysis.study import evaluations  # noqa: E402


def per_seed(info, window, threshold):
    """{seed: (episodes to threshold or None, final success)}"""
    rows = {}
    for seed, trial in sorted(info["trials"].items()):
        # study.evaluations reads them in float64: a float32 mean rounds equal finals far apart
        # (0.355 as 0.35500002 and 0.35499996); stats.tie_grouped absorbs what storage leaves.
        episodes, success = evaluations(trial)
        if success.size == 0:
            continue
        reached = stats.episodes_to_threshold(episodes, success, threshold, window)
        final = float(np.mean(success[-window:]))
        rows[seed] = (reached, final)
    return rows


def mean_std_text(values):
    """stats.mean_std of the values that are not None as "mean +/- sample std (n=N)" (n/a for
    the std of one value), or "-"."""
    mean, std = stats.mean_std(values)
    if mean is None:
        return "-"
    spread = "n/a" if np.isnan(std) else f"{std:.2g}"
    return f"{mean:.4g} +/- {spread} (n={sum(v is not None for v in values)})"


def train_metrics(info):
    trial = next(iter(info["trials"].values()))
    if "train" not in trial:
        return []
    return [name for name in trial["train"] if name != "episode"]


def plot(methods, metrics, out_path, title):
    panels = 1 + len(metrics)
    cols = min(panels, 3)
    rows = (panels + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4.4 * cols, 3.1 * rows), squeeze=False)
    for k, (method, info) in enumerate(methods.items()):
        color = f"C{k % 10}"  # a method's colour in every panel, whichever panels it has
        series = [("eval/success_achievable", "success (achievable modules)")]
        series += [(f"train/{m}", m) for m in metrics]
        recorded = set(train_metrics(info))  # once per method, not once per panel
        for ax, (dataset, label) in zip(axes.flat, series):
            if dataset.startswith("train/") and dataset.split("/")[1] not in recorded:
                continue
            with warnings.catch_warnings():  # a metric NaN at every seed: a gap, not an error
                warnings.simplefilter("ignore", RuntimeWarning)
                values, episodes = stack_by_seed(info["trials"], dataset)
            if values is None:
                continue
            x = episodes / 1000.0
            with warnings.catch_warnings(), np.errstate(all="ignore"):
                warnings.simplefilter("ignore", RuntimeWarning)
                mean, std = np.nanmean(values, axis=0), np.nanstd(values, axis=0)
            ax.plot(x, mean, color=color, label=f"{method} ({values.shape[0]} seeds)")
            ax.fill_between(x, mean - std, mean + std, color=color, alpha=0.2)
            ax.set_title(label)
            ax.set_xlabel("training episodes (x10^3)")
            ax.grid(alpha=0.3)
    for i, ax in enumerate(axes.flat):
        if i >= panels:
            ax.axis("off")
    axes.flat[0].set_ylim(-0.05, 1.05)
    axes.flat[0].legend(fontsize=8)
    # The title names every input file's status and commit; a comparison of 5 files overran the
    # figure on one line. Wrapped to its width: ~14 characters an inch at 9 pt.
    fig.suptitle(textwrap.fill(title, int(14 * 4.4 * cols)), fontsize=9)
    fig.tight_layout()
    fig.savefig(out_path, dpi=90)
    plt.close(fig)


def plot_sweep(key, values, rows, threshold, out_path, title):
    """rows: {method: per_seed rows}. Each seed a dot, the mean +/- sample std over seeds a bar
    (no bar for one seed); seeds that never reach the threshold are left out of the right panel
    and counted beside its axis."""
    fig, axes = plt.subplots(1, 2, figsize=(9.0, 3.4))
    for ax, column, label in ((axes[0], 1, "final success (achievable modules)"),
                              (axes[1], 0, f"training episodes to {threshold:g}")):
        for method in sorted(rows, key=lambda m: values[m]):
            ys = [r[column] for r in rows[method].values() if r[column] is not None]
            never = len(rows[method]) - len(ys)
            x = values[method]
            ax.plot([x] * len(ys), ys, "o", color="0.55", markersize=4)
            if ys:
                mean, std = stats.mean_std(ys)
                ax.errorbar([x], [mean], yerr=None if np.isnan(std) else [std], fmt="s",
                            color="C0", capsize=4)
            if never:
                ax.annotate(f"{never} never", (x, 0.02), xycoords=("data", "axes fraction"),
                            fontsize=7, xytext=(4, 0), textcoords="offset points")
        ax.set_xlabel(key)
        ax.set_title(label, fontsize=10)
        ax.set_xticks(sorted(set(values.values())))
        ax.grid(alpha=0.3)
    fig.suptitle(textwrap.fill(title, 130), fontsize=7)
    fig.tight_layout()
    fig.savefig(out_path, dpi=90)
    plt.close(fig)


def sweep_lines(key, values, rows):
    lines = ["", f"Sweep over {key} (the only key in which the methods' tables differ):", "",
             f"| {key} | method | seeds | final success, mean +/- sample std | "
             "episodes to threshold, mean +/- sample std |", "|---|---|---|---|---|"]
    for method in sorted(rows, key=lambda m: values[m]):
        finals = [r[1] for r in rows[method].values()]
        reached = [r[0] for r in rows[method].values()]
        lines.append(f"| {values[method]} | {method} | {len(finals)} | {mean_std_text(finals)} | "
                     f"{mean_std_text(reached)} |")
    return lines


def parse_args():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("results", nargs="+", help="result files (.h5 or .h5.part)")
    parser.add_argument("--out", required=True, help="output folder")
    parser.add_argument("--threshold", type=float, default=0.9,
                        help="success level for 'episodes to threshold' (default 0.9)")
    parser.add_argument("--window", type=int, default=3,
                        help="evaluations averaged for the threshold and the final success")
    parser.add_argument("--method", action="append", default=[],
                        help="compare only this method (repeatable; default: every method)")
    parser.add_argument("--train-metric", action="append", default=[],
                        help="draw only this train/ metric (repeatable; default: every one)")
    parser.add_argument("--any-spec", action="store_true",
                        help="compare runs whose specs differ beyond names, seeds and methods")
    return parser.parse_args()


def read(paths):
    """(methods pooled over the files, each file's status line, each file's spec)"""
    methods, statuses, specs = {}, [], []
    for path in paths:
        f, methods = load(path, methods)
        commit = str(f.attrs.get("git_commit", "?"))
        statuses.append(f"{os.path.basename(path)}: {f.attrs.get('status')}, commit "
                        + (commit if commit.startswith("mixed") else commit[:7]))
        specs.append(spec_of(path, f))
    return methods, statuses, specs


def pick_metrics(methods, requested):
    """The train/ metrics drawn: every one any method records, or the --train-metric ones."""
    metrics = []
    for info in methods.values():
        metrics += [m for m in train_metrics(info) if m not in metrics]
    if requested:
        unknown = [m for m in requested if m not in metrics]
        if unknown:
            raise UsageError(f"--train-metric {unknown[0]}: no method records it (train/: "
                             f"{', '.join(metrics)})")
        metrics = requested
    return metrics


def summary_lines(args, statuses, notes, seeds):
    """summary.md's header, the notes of check_specs and one row per method."""
    lines = [f"# {'; '.join(statuses)}", "",
             f"Episodes to a success of {args.threshold} (mean of {args.window} consecutive "
             f"evaluations over the achievable modules) and final success (mean of the last "
             f"{args.window} evaluations), per seed.", "",
             "| method | seeds | episodes to threshold, per seed | mean +/- sample std | "
             "final success, per seed | mean +/- sample std |", "|---|---|---|---|---|---|"]
    lines[1:1] = [""] + [f"- {n}" for n in notes]
    for method, rows in seeds.items():
        reached = [rows[s][0] for s in rows]
        finals = [rows[s][1] for s in rows]
        lines.append(
            f"| {method} | {len(rows)} | "
            + ", ".join("never" if r is None else str(r) for r in reached)
            + f" | {mean_std_text(reached)} | " + ", ".join(f"{v:.3f}" for v in finals)
            + f" | {mean_std_text(finals)} |")
    return lines


def inference_line(names, x, y, higher_better):
    """The line under a measure's Welch / Mann-Whitney line: report.inference of its seeds."""
    r = report.inference(x, y, higher_better)
    paired = (f"paired sign-flip p = {r['paired_p']:.3g} over the {r['paired_n']} seeds both ran"
              if r["paired_p"] is not None else "no paired test (fewer than 2 seeds in common)")
    kind = "" if r["permutation_method"] == "exact" else ", Monte Carlo"
    return r, (f"  difference {names[0]} - {names[1]} = {r['difference']:.4g} [95 % CI "
               f"{r['difference_low']:.4g}, {r['difference_high']:.4g}]; permutation p = "
               f"{r['permutation_p']:.3g}{kind}; {paired}; P({names[0]} better) = "
               f"{stats.probability_of_improvement(*signed(x, y, higher_better)):.3g} "
               f"[{r['p_reference_better_low']:.3g}, {r['p_reference_better_high']:.3g}]")


def signed(x, y, higher_better):
    sign = 1.0 if higher_better else -1.0
    return (sign * np.array(list(x.values()), dtype=float),
            sign * np.array(list(y.values()), dtype=float))


def significance_lines(names, seeds):
    """Welch and Mann-Whitney of both measures between two methods; under each the difference
    with its CI, the permutation and paired tests and P(improvement); then both permutation p
    Holm-adjusted as one family."""
    a, b = (seeds[m] for m in names)
    lines = ["", f"{names[0]} vs {names[1]} (two-sided; seed counts in brackets):", ""]
    tested = []
    for label, column, higher_better in (("episodes to threshold", 0, False),
                                         ("final success", 1, True)):
        x = {k: r[column] for k, r in a.items() if r[column] is not None}
        y = {k: r[column] for k, r in b.items() if r[column] is not None}
        welch = stats.welch_t_test(list(x.values()), list(y.values()))
        mwu = stats.mann_whitney_u(list(x.values()), list(y.values()))
        lines.append(f"- {label}: Welch t = {welch['t']:.3g}, p = {welch['p']:.3g}; "
                     f"Mann-Whitney U = {mwu['u']:.3g}, p = {mwu['p']:.3g} "
                     f"[{welch['n_x']} vs {welch['n_y']}]")
        if x and y:
            r, line = inference_line(names, x, y, higher_better)
            lines.append(line)
            tested.append((label, r["permutation_p"]))
    if tested:
        adjusted = stats.holm([p for _, p in tested])
        plural = "s" if len(tested) != 1 else ""
        lines.append(f"- Holm over the {len(tested)} permutation test{plural} above: " + "; ".join(
            f"{label} p = {p:.3g}" for (label, _), p in zip(tested, adjusted)))
    return lines


def main():
    args = parse_args()
    for path in args.results:  # before --out is created
        if not os.path.isfile(path):
            raise ResultFileError(path, "no such file")
    cli.check_out_folder(args.out)
    cli.make_out_folder(args.out)
    methods, statuses, specs = read(args.results)
    if args.method:
        pick_methods(args.method, methods)
        methods = {m: methods[m] for m in args.method}
        specs = [keep_tables(spec, methods) for spec in specs]
    notes = check_specs(args.results, specs, args.any_spec)
    metrics = pick_metrics(methods, args.train_metric)
    plot(methods, metrics, os.path.join(args.out, "curves.png"), "; ".join(statuses))
    seeds = {m: per_seed(info, args.window, args.threshold) for m, info in methods.items()}
    lines = summary_lines(args, statuses, notes, seeds)
    names = list(methods)
    written = [os.path.join(args.out, "curves.png")]
    # Under --any-spec the files may disagree beyond the swept key: no sweep is claimed then.
    if not args.any_spec and (sweep := swept_key(specs, names)):
        key, values = sweep
        lines += sweep_lines(key, values, seeds)
        written.append(os.path.join(args.out, "sweep.png"))
        plot_sweep(key, values, seeds, args.threshold, written[-1], "; ".join(statuses))
    if len(names) == 2:
        lines += significance_lines(names, seeds)
    with open(os.path.join(args.out, "summary.md"), "w") as out:
        out.write("\n".join(lines) + "\n")
    print("\n".join(lines))
    print("wrote " + ", ".join(written + [os.path.join(args.out, "summary.md")]))


if __name__ == "__main__":
    cli.run(main)
