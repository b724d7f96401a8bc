#!/usr/bin/python3
"""Every figure and table of the studies in result files, in one command.

  /usr/bin/python3 analysis/figures.py results/paper_small --out results/paper_small/figures
  /usr/bin/python3 analysis/figures.py docs/results/paper_small/*.h5 --out docs/results/paper_small

Each result file is one study (its experiment name); for each, in OUT/<name>/ as PNG and PDF:
  success         success per module and the mean over the achievable modules, mean +/- std
                  over seeds, one line per method (the paper's Figs. 6, 10-13)
  summary         per method: IQM of the final success with a stratified-bootstrap 95 % CI,
                  area under the curve (mean, sample std), episodes to --level (the ablation /
                  sweep panel)
  performance_profile   rliable's performance profile of the final comparison: per method the
                  fraction of runs (seed x achievable module) whose final success exceeds each
                  threshold tau in [0, 1], with 95 % stratified-bootstrap bands
  curriculum_<method>   C, |LP| and p_CLP per module of one seed (Fig. 7), for methods whose
                  selection moves
  forgetting_<method>   C per module with the detected forgetting drops marked, and p (Fig. 8)
  perturbation    when the spec has one (Fig. 9): the mean over the achievable modules and the
                  module hit hardest, the level before the shift and each seed's recovery
                  marked; success_perturbed: the success figure with the shift marked
  model_horizon, proposals_<method>, relabel   IM3HRL's own diagnostics (analysis/plot_im3hrl.py:
                  model error vs rollout horizon, the high level's proposals, FGRS vs HER rows)
and OUT/report.md with every table (also as OUT/*.csv): per method the final success, AUC,
episodes to --level and to 95 % of the run's maximum; per module the same; the reference method
(--reference, default IM3HRL when present) against each other method with Welch's t-test,
Mann-Whitney U and the probability of improvement, seed counts printed, then the difference of
means with its bootstrap CI, the exact permutation and paired sign-flip p, the Holm-adjusted p
and P(improvement)'s CI (analysis/report.py); forgetting events and
recovery after a perturbation, the model's achieved-goal error per horizon. Inputs may be files
or folders (their *.h5). A .part, a failed run, a file of another format version: one line on
stderr, exit 2 (--allow-partial draws unfinished runs).
--join NAME draws every input as one study NAME, a method's seeds pooled over the files: for a
figure whose points are runs of several studies (Fig. 12's epsilon = 0.4 is Fig. 10's IM3HRL).
The files must be runs of one study apart from names, seeds and methods (spec_check.py), else
exit 2; --any-spec joins them anyway (keys a later build added with their old behaviour as
default, say). A joined report.md ends with what the methods vary and, under --any-spec, where the
files disagree. --method picks the methods drawn (repeatable).
Also runs as /usr/bin/python3 -m analysis.figures ... from the repository root.
"""
import argparse
import glob
import os
import sys

if not __package__:  # run by its path (analysis/figures.py, from any folder), not with -m: the
    # repository root on sys.path once, so that analysis/ is imported as the package.
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from analysis import cli, plot_im3hrl, report, stats  # noqa: E402
from analysis import study as st  # noqa: E402
from analysis.plot_results import draw_curriculum  # noqa: E402
from analysis.results import ResultFileError, UsageError, stack_by_seed  # noqa: E402
from analysis.spec_check import check_specs, keep_tables, pick_methods  # noqa: E402


def save(fig, base, written):
    fig.tight_layout()
    fig.savefig(base + ".png", dpi=90)
    # No creation date: the same files give byte-identical PDFs.
    fig.savefig(base + ".pdf", metadata={"CreationDate": None})
    plt.close(fig)
    written.append(base + ".png")


def grid(panels, width=4.2, height=3.0):
    cols = min(panels, 3)
    rows = (panels + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(width * cols, height * rows), squeeze=False)
    for ax in axes.flat[panels:]:
        ax.axis("off")
    return fig, axes.flat


def band(ax, curve, label, **kw):
    episodes, mean, std = curve
    x = episodes / 1000.0
    (line,) = ax.plot(x, mean, label=label, **kw)
    ax.fill_between(x, mean - std, mean + std, color=line.get_color(), alpha=0.2)
    return line


def success_axes(ax, title):
    ax.set_title(title)
    ax.set_ylim(-0.05, 1.05)
    ax.set_xlabel("training episodes (x10^3)")
    ax.set_ylabel("success rate")
    ax.grid(alpha=0.3)


def plot_success(s, out, written, marks=(), name="success"):
    modules = next(iter(s.methods.values()))["modules"]
    fig, axes = grid(len(modules) + 1)
    for method, info in s.methods.items():
        label = f"{method} ({len(info['trials'])} seeds)"
        values, episodes = stack_by_seed(info["trials"], "eval/success")
        if values is None:
            continue
        for m in range(min(len(modules), values.shape[2])):
            band(axes[m], (episodes, np.nanmean(values[:, :, m], 0), np.nanstd(values[:, :, m], 0)),
                 label)
        curve = st.mean_curve(info, "eval/success_achievable")
        band(axes[len(modules)], curve, label)
    for i, title in enumerate(modules + ["mean over achievable modules"]):
        success_axes(axes[i], title)
        for episode in marks:
            axes[i].axvline(episode / 1000.0, color="k", linestyle="--", linewidth=0.8)
    axes[len(modules)].legend(fontsize=7)
    fig.suptitle(f"{s.name}: test success" + ("; dashed: perturbation" if marks else ""))
    save(fig, os.path.join(out, name), written)


def plot_perturbation(s, tables, at, out, written):
    """Fig. 9 for the perturbation at episode `at`: the mean over the achievable modules and the
    module the shift hits hardest (the largest mean dip in the recovery table), mean +/- std over
    seeds, with each method's level before the shift (dotted) and each seed's recovery (a
    triangle on that level)."""
    rows = [r for r in tables["recovery"]
            if r["study"] == s.name and r["perturbation_episode"] == at]
    dips = {}
    for r in rows:
        if r["module"] != st.MEAN:
            dips.setdefault(r["module"], []).append(r["level_before"] - r["lowest_after"])
    hit = max(dips, key=lambda m: np.mean(dips[m])) if dips else None
    curves = [(st.MEAN, "mean over achievable modules")]
    if hit is not None and np.mean(dips[hit]) > 0:  # else no module dipped: nothing to single out
        curves.append((hit, f"{hit}: the largest dip"))
    fig, axes = grid(len(curves), width=5.2, height=3.4)
    axes = list(axes)[:len(curves)]  # grid's flat iterator would be used up by the first zip
    for method, info in s.methods.items():
        values, episodes = stack_by_seed(info["trials"], "eval/success")
        if values is None:
            continue
        label = f"{method} ({values.shape[0]} seeds)"
        for ax, (curve, _) in zip(axes, curves):
            if curve == st.MEAN:
                line = band(ax, st.mean_curve(info, "eval/success_achievable"), label)
            else:
                m = info["modules"].index(curve)
                line = band(ax, (episodes, np.nanmean(values[:, :, m], 0),
                                 np.nanstd(values[:, :, m], 0)), label)
            mine = [r for r in rows if r["method"] == method and r["module"] == curve]
            if not mine:
                continue
            level = float(np.mean([r["level_before"] for r in mine]))
            ax.axhline(level, color=line.get_color(), linestyle=":", linewidth=1)
            back = [(at + r["recovery_episodes"]) / 1000.0 for r in mine
                    if r["recovery_episodes"] is not None]
            ax.plot(back, [level] * len(back), "v", color=line.get_color(), markersize=6)
    for ax, (_, title) in zip(axes, curves):
        success_axes(ax, title)
        ax.axvline(at / 1000.0, color="k", linestyle="--", linewidth=0.8)
    axes[0].legend(fontsize=7)
    which = "the perturbation" if len(s.perturbation_episodes()) == 1 else "the first perturbation"
    fig.suptitle(f"{s.name}: {which}, at episode {at} (dashed); dotted: the level "
                 "before it; triangles: a seed back to it", fontsize=9)
    save(fig, os.path.join(out, "perturbation"), written)


def plot_summary(s, tables, out, written):
    rows = [r for r in tables["methods"] if r["study"] == s.name]
    names = [r["method"] for r in rows]
    fig, axes = plt.subplots(1, 3, figsize=(4.2 * 3, 3.2))
    x = np.arange(len(rows))
    iqm = np.array([r["iqm_final"] for r in rows])
    err = np.array([[r["iqm_final"] - r["iqm_low"], r["iqm_high"] - r["iqm_final"]] for r in rows]).T
    axes[0].bar(x, iqm, yerr=err, capsize=4)
    axes[0].set_title("final success: IQM, 95 % CI")
    axes[0].set_ylim(0, 1.05)
    # One seed has no sample std (NaN, which matplotlib refuses): no bar then.
    axes[1].bar(x, [r["auc_mean"] for r in rows], capsize=4,
                yerr=np.nan_to_num([r["auc_std"] for r in rows], nan=0.0))
    axes[1].set_title("area under the curve (mean, sample std)")
    axes[1].set_ylim(0, 1.05)
    reached = [r["to_level_mean"] if r["to_level_mean"] is not None else np.nan for r in rows]
    axes[2].bar(x, np.array(reached) / 1000.0)
    for i, r in enumerate(rows):
        axes[2].annotate(f"{r['to_level_reached']}/{r['seeds']}", (i, 0), ha="center",
                         va="bottom", fontsize=8)
    axes[2].set_ylim(0, max(r["episodes"] for r in rows) / 1000.0 * 1.05)
    axes[2].set_title(f"episodes to {tables['level']:g} (x10^3; reached/seeds)")
    for ax in axes:
        ax.set_xticks(x, names, rotation=30, ha="right", fontsize=8)
        ax.grid(alpha=0.3, axis="y")
    fig.suptitle(f"{s.name}: per method")
    save(fig, os.path.join(out, "summary"), written)


THRESHOLDS = np.linspace(0.0, 1.0, 101)


def performance_profile_figure(profiles, title):
    """rliable's performance profile: per method the fraction of its runs (seed x achievable
    module) with final success > tau against tau, its 95 % CI band shaded."""
    fig, ax = plt.subplots(figsize=(5.6, 3.8))
    for method, p in profiles.items():
        (line,) = ax.plot(p["thresholds"], p["profile"], label=f"{method} ({p['scores']} runs)")
        ax.fill_between(p["thresholds"], p["low"], p["high"], color=line.get_color(), alpha=0.2)
    ax.set_xlabel("final success threshold τ")
    ax.set_ylabel("fraction of runs with final success > τ")
    ax.set_xlim(0.0, 1.0)
    ax.set_ylim(-0.02, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title(title, fontsize=9)
    return fig


def plot_performance_profile(s, tables, out, written):
    """performance_profile.png / .pdf of a study: the final success per achievable module per
    seed (report.final_by_module), thresholds 0..1, stratified-bootstrap bands."""
    scores = {m: v for (name, m), v in tables["final_by_module"].items()
              if name == s.name and v.size}
    if not scores:
        return
    profiles = stats.performance_profile(scores, THRESHOLDS)
    fig = performance_profile_figure(
        profiles, f"{s.name}: performance profile\n(runs: seed × achievable module; "
                  "95 % stratified-bootstrap bands)")
    save(fig, os.path.join(out, "performance_profile"), written)


def plot_curriculum(s, method, info, seed, out, written):
    fig = draw_curriculum(info["trials"][seed], info, f"{s.name}: {method}, seed {seed}")
    if fig is not None:
        save(fig, os.path.join(out, f"curriculum_{method}"), written)


def plot_forgetting(s, method, info, seed, events, out, written):
    trial = info["trials"][seed]
    n = min(trial[d].shape[0] for d in ("curriculum/episode", "curriculum/C", "curriculum/p"))
    x = trial["curriculum/episode"][:n] / 1000.0
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.4))
    for m, name in enumerate(info["modules"]):
        if not info["achievable"][m]:
            continue
        (line,) = axes[0].plot(x, trial["curriculum/C"][:n, m], label=name)
        axes[1].plot(x, trial["curriculum/p"][:n, m], label=name, color=line.get_color())
        for module, episode, _ in events:
            if module == name:
                for ax in axes:
                    ax.axvline(episode / 1000.0, color=line.get_color(), linestyle="--",
                               linewidth=0.8)
    axes[0].set_title(f"competence C; dashed: drops ({len(events)} events)")
    axes[0].set_ylim(-0.05, 1.05)
    axes[1].set_title("selection probability p")
    for ax in axes:
        ax.set_xlabel("training episodes (x10^3)")
        ax.grid(alpha=0.3)
    axes[1].legend(fontsize=7)
    fig.suptitle(f"{s.name}: {method}, seed {seed}: forgetting")
    save(fig, os.path.join(out, f"forgetting_{method}"), written)


def plot_diagnostics(s, out, tail, written):
    methods = plot_im3hrl.im3hrl_methods(s.methods)
    if not methods:
        return
    both = lambda name: [os.path.join(out, f"{name}.png"), os.path.join(out, f"{name}.pdf")]
    if plot_im3hrl.plot_horizons(methods, tail, both("model_horizon")):
        written.append(os.path.join(out, "model_horizon.png"))
    for method, info in methods.items():
        plot_im3hrl.plot_proposals(method, info, both(f"proposals_{method}"))
        written.append(os.path.join(out, f"proposals_{method}.png"))
    plot_im3hrl.plot_relabel(methods, both("relabel"))
    written.append(os.path.join(out, "relabel.png"))


def inputs(paths, allow_partial):
    files = []
    for path in paths:
        if os.path.isdir(path):
            found = sorted(glob.glob(os.path.join(path, "*.h5")))
            if allow_partial:
                found += sorted(p for p in glob.glob(os.path.join(path, "*.h5.part"))
                                if not os.path.exists(p[:-5]))
            if not found:
                raise ResultFileError(path, "no result files (*.h5) in this folder")
            files += found
        else:
            files.append(path)
    return files


def parse_args():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("results", nargs="+", help="result files or folders of them")
    parser.add_argument("--out", required=True, help="output folder")
    parser.add_argument("--level", type=float, default=0.8, help="success threshold (0.8)")
    parser.add_argument("--window", type=int, default=5,
                        help="evaluations averaged for final success and thresholds (5)")
    parser.add_argument("--reference", help="method the others are compared with")
    parser.add_argument("--forget-drop", type=float, default=0.2,
                        help="competence drop that counts as forgetting (0.2)")
    parser.add_argument("--forget-window", type=int, default=20,
                        help="curriculum rows over which the drop is measured (20)")
    parser.add_argument("--rise", type=float, default=0.05,
                        help="rise of p that answers a forgetting event (0.05)")
    parser.add_argument("--seed", type=int, help="seed of the trace figures (default: first)")
    parser.add_argument("--tail", type=int, default=100,
                        help="last train/ rows averaged for the model-error table and plot (100)")
    parser.add_argument("--allow-partial", action="store_true",
                        help="also draw unfinished (.part) and running files")
    parser.add_argument("--join", metavar="NAME",
                        help="draw every input as one study NAME (runs of one study, checked: "
                        "specs equal apart from names, seeds and methods)")
    parser.add_argument("--method", action="append", default=[],
                        help="draw only this method (repeatable; default: every method)")
    parser.add_argument("--any-spec", action="store_true",
                        help="with --join: join files whose specs differ beyond names, seeds and "
                        "methods too; the differences are listed at the end of report.md")
    args = parser.parse_args()
    if args.any_spec and not args.join:
        raise UsageError("--any-spec is for --join (the files it joins)")
    if not 0.0 < args.level <= 1.0:
        raise UsageError(f"--level {args.level}: must be in (0, 1]")
    for name in ("window", "forget_window", "tail"):
        if getattr(args, name) < 1:
            raise UsageError(f"--{name.replace('_', '-')} {getattr(args, name)}: must be >= 1")
    return args


def load_studies(args):
    """The studies drawn: one per input file, or their --join; only the --method methods."""
    studies, names = [], set()
    for path in inputs(args.results, args.allow_partial):
        s = st.load_study(path, args.allow_partial)
        if s.name in names and not args.join:  # two files of one experiment: keep both, apart
            s.name = f"{s.name}-{os.path.basename(path).split('.')[0]}"
        names.add(s.name)
        studies.append(s)
    if args.method:
        pick_methods(args.method, sorted({m for s in studies for m in s.methods}))
        for s in studies:
            s.methods = {m: s.methods[m] for m in args.method if m in s.methods}
            keep_tables(s.spec, s.methods)
        studies = [s for s in studies if s.methods]
    notes = []
    if args.join:
        notes = check_specs([s.path for s in studies], [s.spec for s in studies], args.any_spec)
        studies = [st.join(studies, args.join)]
    return studies, notes


def draw_study(s, tables, args, written):
    """Every figure of one study, in OUT/<its name>/."""
    out = os.path.join(args.out, s.name)
    os.makedirs(out, exist_ok=True)
    marks = s.perturbation_episodes()
    plot_success(s, out, written)
    plot_summary(s, tables, out, written)
    plot_performance_profile(s, tables, out, written)
    if marks:  # the success figure with the shift marked, and Fig. 9's own panels
        plot_success(s, out, written, marks, name="success_perturbed")
        plot_perturbation(s, tables, marks[0], out, written)
    for method, info in s.methods.items():
        if not info["trials"] or not st.has_curriculum(info):
            continue
        seed = args.seed if args.seed in info["trials"] else min(info["trials"])
        plot_curriculum(s, method, info, seed, out, written)
        events = tables["forgetting_events"][(s.name, method)].get(seed, [])
        plot_forgetting(s, method, info, seed, events, out, written)
    plot_diagnostics(s, out, args.tail, written)


def main():
    args = parse_args()
    cli.check_out_folder(args.out)
    studies, notes = load_studies(args)
    cli.make_out_folder(args.out)  # only once every input has been read
    tables = report.tables(studies, args)
    written = []
    for s in studies:
        draw_study(s, tables, args, written)
    written += report.write(tables, studies, args.out)
    if notes:  # what the methods vary, and (--any-spec) where the files disagree
        with open(os.path.join(args.out, "report.md"), "a") as f:
            f.write("\n## Where the joined specs differ (method from method; with --any-spec, "
                    "file from file)\n\n")
            f.write("".join(f"- {n}\n" for n in notes))
    for path in written:
        print(f"wrote {path}")


if __name__ == "__main__":
    cli.run(main)
