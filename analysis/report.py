"""The report's tables (rows of plain values) from studies, and their markdown and CSV files.

tables(studies, args) -> {"level", "window", "methods", "modules", "comparisons", "forgetting",
                          "recovery", "model_error", "forgetting_events", "final_by_module"}
write(tables, studies, out) -> paths written: report.md and one CSV per table.
Every "mean ± std" is the mean and the sample std (ddof 1) over the seeds. Each comparison of the
reference with another method (stats.py) has, besides Welch's t-test, Mann-Whitney U and
P(reference better): the difference of means with its 95 % bootstrap CI (each method's seeds
resampled apart), the exact permutation p, the exact paired sign-flip p over the seeds both
methods ran (a seed names every random stream, so equal seeds pair runs), the permutation p
Holm-adjusted over the table's comparisons of the same measure (one family per measure and
study: the reference against each other method) and P(reference better)'s CI. The methods table
has the IQM over the seeds' final success (one task) and over seeds x achievable modules, each
with its stratified-bootstrap CI; final_by_module ({(study, method): seeds x achievable modules
final success}) is what figures.py's performance profile draws.
Episodes to a level that a seed never reaches are censored at the seed's last evaluation for the
tests (the seed is at least that slow); the tables say how many seeds reached it. Recovery
after a perturbation (Fig. 9) is compared on the mean over the achievable modules, a seed not
back by its last evaluation censored at the episodes it was observed after the perturbation.
"""
import csv
import os
import re

import numpy as np

from analysis import stats
from analysis import study as st

WEAK_SEEDS = 5  # below this many seeds per side a test can only flag a large difference
REPS = 10_000  # bootstrap resamplings of the differences, P(improvement) and the modules' IQM
HORIZON = re.compile(r"model_ag_error_h(\d+)_(.+)")


def final_by_module(info, measures):
    """(seeds, achievable modules) array of each seed's final success per achievable module."""
    names = [n for n, a in zip(info["modules"], info["achievable"]) if a]
    return np.array([[measures[k]["modules"][n]["final"] or 0.0 for n in names]
                     for k in sorted(measures)]).reshape(len(measures), len(names))


def method_row(s, method, info, measures, level):
    seeds = sorted(measures)
    # One task, the mean over the achievable modules: pooling the modules as rliable pools tasks
    # would trim the easy and the unlearned modules away, and they differ in scale, not noise.
    scores = np.array([[measures[k]["final"] or 0.0] for k in seeds])
    iqm, low, high = stats.stratified_bootstrap_ci(scores)
    final_mean, final_std = stats.mean_std([measures[k]["final"] for k in seeds])
    auc_mean, auc_std = stats.mean_std([measures[k]["auc"] for k in seeds])
    reached = [measures[k]["to_level"] for k in seeds if measures[k]["to_level"] is not None]
    to_max_mean, _ = stats.mean_std([measures[k]["to_95max"] for k in seeds])
    return {
        "study": s.name, "method": method, "algorithm": info["trials"][seeds[0]].attrs.get(
            "algorithm", ""), "seeds": len(seeds),
        "episodes": min(measures[k]["episodes"] for k in seeds),
        "final_mean": final_mean, "final_std": final_std,
        "final_per_seed": " ".join(f"{measures[k]['final']:.3f}" for k in seeds),
        "iqm_final": iqm, "iqm_low": low, "iqm_high": high,
        "auc_mean": auc_mean, "auc_std": auc_std,
        "to_level_reached": len(reached),
        "to_level_mean": float(np.mean(reached)) if reached else None,
        "to_level_per_seed": " ".join(str(measures[k]["to_level"] or "-") for k in seeds),
        "to_95max_mean": to_max_mean,
        # rliable's aggregate over runs x tasks: every seed's final success on every achievable
        # module pooled (appended: the CSV's earlier columns keep their places).
        **dict(zip(("iqm_modules", "iqm_modules_low", "iqm_modules_high"),
                   iqm_modules(final_by_module(info, measures)))),
    }


def iqm_modules(scores):
    """(IQM, low, high) over seeds x achievable modules, or Nones without an achievable module."""
    if scores.size == 0:
        return None, None, None
    return stats.iqm_ci_over_runs_and_tasks(scores, reps=REPS)


def censored_to_level(measures):
    return {k: m["to_level"] if m["to_level"] is not None else m["episodes"]
            for k, m in measures.items()}


def per_seed_scores(measures, measure):
    """{seed: score} of one measure, the seeds that have it."""
    if measure == "to_level":
        return censored_to_level(measures)
    if measure == "recovery":  # the earliest perturbation's, already censored
        return {k: m["recovery"] for k, m in measures.items() if "recovery" in m}
    return {k: m[measure] for k, m in measures.items() if m[measure] is not None}


def inference(x, y, higher_better):
    """The comparison columns after Welch's and Mann-Whitney's, of x and y ({seed: score} of the
    reference and of the other method): the difference of means (reference - method) with its
    95 % bootstrap CI, the exact permutation test, the sign-flip test over the seeds both have
    (None with fewer than 2), and P(reference better) with its CI. holm_p and holm_family are
    set over the family by holm_rows."""
    xs, ys = list(x.values()), list(y.values())
    sign = 1.0 if higher_better else -1.0
    difference = stats.bootstrap_ci_difference(xs, ys, reps=REPS)
    permutation = stats.permutation_test(xs, ys)
    common = sorted(set(x) & set(y))
    paired = (stats.paired_permutation_test([x[k] for k in common], [y[k] for k in common])
              if len(common) >= 2 else None)
    _, better_low, better_high = stats.probability_of_improvement_ci(
        sign * np.array(xs, dtype=float), sign * np.array(ys, dtype=float), reps=REPS)
    return {"difference": difference[0], "difference_low": difference[1],
            "difference_high": difference[2], "permutation_p": permutation["p"],
            "permutation_method": permutation["method"],
            "paired_n": len(common) if paired else 0, "paired_p": paired["p"] if paired else None,
            "holm_p": None, "holm_family": "",
            "p_reference_better_low": better_low, "p_reference_better_high": better_high}


def holm_rows(rows):
    """Sets holm_p, the permutation p Holm-adjusted over the rows of the same measure (one
    study's table: the reference against each other method on that measure), and holm_family."""
    for measure in dict.fromkeys(r["measure"] for r in rows):
        family = [r for r in rows if r["measure"] == measure]
        for r, p in zip(family, stats.holm([r["permutation_p"] for r in family])):
            r["holm_p"] = float(p)
            r["holm_family"] = family_size(measure, len(family))
    return rows


def comparison_rows(s, reference, measures):
    rows = []
    ref = measures[reference]
    for method, other in measures.items():
        if method == reference:
            continue
        for measure, higher_better in (("final", True), ("auc", True), ("to_level", False),
                                       ("recovery", False)):
            xd, yd = per_seed_scores(ref, measure), per_seed_scores(other, measure)
            x, y = list(xd.values()), list(yd.values())
            if not x or not y:
                continue
            sign = 1.0 if higher_better else -1.0
            welch, mwu = stats.welch_t_test(x, y), stats.mann_whitney_u(x, y)
            rows.append({
                "study": s.name, "reference": reference, "method": method, "measure": measure,
                "reference_mean": float(np.mean(x)), "method_mean": float(np.mean(y)),
                "n_reference": len(x), "n_method": len(y),
                "welch_p": welch["p"], "mannwhitney_p": mwu["p"],
                "p_reference_better": stats.probability_of_improvement(
                    sign * np.array(x)[:, None], sign * np.array(y)[:, None]),
                "weak": len(x) < WEAK_SEEDS or len(y) < WEAK_SEEDS,
                **inference(xd, yd, higher_better),  # appended: old CSV readers keep working
            })
    return holm_rows(rows)


def model_error_rows(s, method, info, tail):
    """Mean over the seeds of each seed's model error (study.model_error: the median of its last
    `tail` rows), per module and horizon, in metres."""
    trial0 = next(iter(info["trials"].values()))
    if "train" not in trial0:
        return []
    keys = sorted((int(m.group(1)), m.group(2)) for k in trial0["train"]
                  if (m := HORIZON.match(k)))
    rows = []
    for horizon, module in keys:
        per_seed = [e for t in info["trials"].values()
                    if (e := st.model_error(t, horizon, module, tail)) is not None]
        if per_seed:
            rows.append({"study": s.name, "method": method, "module": module, "horizon": horizon,
                         "seeds": len(per_seed), "error_m": float(np.mean(per_seed)),
                         "tail_rows": tail})
    return rows


def pick_reference(s, requested, measured):
    """--reference if the study has it, else IM3HRL, else the first of the spec's methods that
    the file holds (the spec lists the method a figure is about first; HDF5 sorts by name)."""
    if requested and requested in measured:
        return requested
    if "IM3HRL" in measured:
        return "IM3HRL"
    for method in s.spec.get("method", []):
        if method.get("name") in measured:
            return method["name"]
    return next(iter(measured))


def module_rows(s, method, info, measures):
    """One row per module of a method: final success and episodes to the level over the seeds."""
    rows = []
    for m, name in enumerate(info["modules"]):
        per_seed = [measures[k]["modules"][name] for k in sorted(measures)]
        final, final_std = stats.mean_std([r["final"] for r in per_seed])
        reached = [r["to_level"] for r in per_seed if r["to_level"] is not None]
        rows.append({
            "study": s.name, "method": method, "module": name,
            "achievable": bool(info["achievable"][m]), "final_mean": final,
            "final_std": final_std, "to_level_reached": len(reached),
            "seeds": len(per_seed),
            "to_level_mean": float(np.mean(reached)) if reached else None})
    return rows


def forgetting_row(s, method, events, settle):
    """The forgetting table's row of a method from its events per seed (study.forgetting)."""
    counts = [len(e) for e in events.values()]
    rises = [r for e in events.values() for (_, _, r) in e if r is not None]
    total = sum(counts)
    return {"study": s.name, "method": method, "seeds": len(counts),
            "events_per_seed": float(np.mean(counts)), "events": total,
            "counted_from_episode": settle,
            "answered": len(rises),
            "median_episodes_to_rise": float(np.median(rises)) if rises else None}


def recovery_rows(s, method, info, window, measures):
    """Rows per seed, curve and perturbation (each measured until the next); sets the measures'
    "recovery" of the seeds, from the first perturbation, for comparison_rows."""
    rows = []
    starts = s.perturbation_episodes()
    for k, at in enumerate(starts):
        until = starts[k + 1] if k + 1 < len(starts) else None
        for seed, per_curve in st.recovery(info, at, window, until).items():
            for curve, (level, lowest, episodes, observed) in per_curve.items():
                rows.append({
                    "study": s.name, "method": method, "seed": seed, "module": curve,
                    "perturbation_episode": at, "level_before": level,
                    "lowest_after": lowest, "recovery_episodes": episodes,
                    "observed_after": observed})
                if k == 0 and curve == st.MEAN and seed in measures:
                    # Compared as the paper's Fig. 9 does (one perturbation): a seed not back
                    # by the end counts with the episodes it was observed for, a lower bound,
                    # rather than leave the slowest seeds out.
                    measures[seed]["recovery"] = episodes if episodes is not None else observed
    return rows


def tables(studies, args):
    out = {"level": args.level, "window": args.window, "methods": [], "modules": [],
           "comparisons": [], "forgetting": [], "recovery": [], "model_error": [],
           "forgetting_events": {}, "final_by_module": {}}
    for s in studies:
        measures = {}
        for method, info in s.methods.items():
            if not info["trials"]:
                continue
            measures[method] = st.method_measures(info, args.level, args.window)
            if not measures[method]:
                del measures[method]
                continue
            out["methods"].append(method_row(s, method, info, measures[method], args.level))
            out["final_by_module"][(s.name, method)] = final_by_module(info, measures[method])
            out["modules"] += module_rows(s, method, info, measures[method])
            out["model_error"] += model_error_rows(s, method, info, args.tail)
            settle = s.queue_fill_episodes(method, len(info["modules"]))
            events = st.forgetting(info, args.forget_drop, args.forget_window, args.rise, settle)
            out["forgetting_events"][(s.name, method)] = events
            if st.has_curriculum(info):
                out["forgetting"].append(forgetting_row(s, method, events, settle))
            out["recovery"] += recovery_rows(s, method, info, args.window, measures[method])
        if len(measures) > 1:
            reference = pick_reference(s, args.reference, measures)
            out["comparisons"] += comparison_rows(s, reference, measures)
    return out


def fmt(value, digits=3):
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else ""
    if isinstance(value, float):
        if np.isnan(value):
            return "n/a"
        if abs(value) < 1e-6:  # float32 round-off of a zero spread, not a number to read
            return "0"
        return f"{value:.{digits}g}" if abs(value) < 1000 else f"{value:.0f}"
    return str(value)


def spaced(n):
    """10000 -> "10 000", as the docs write numbers."""
    return f"{n:,}".replace(",", " ")


def interval(point, low, high):
    return f"{fmt(point)} [{fmt(low)}, {fmt(high)}]"


def markdown_table(rows, columns):
    lines = ["| " + " | ".join(title for title, _ in columns) + " |",
             "|" + "---|" * len(columns)]
    for r in rows:
        lines.append("| " + " | ".join(fmt(get(r)) for _, get in columns) + " |")
    return lines


def header_lines(level, window):
    return ["# Study report", "",
            f"Final success: mean over the achievable modules, mean of the last {window} "
            f"evaluations. Episodes to {level:g}: first evaluation whose trailing mean over "
            f"{window} evaluations reaches it. Mean ± sample std (ddof 1) over the seeds. IQM "
            "and its 95 % CI: rliable's definitions over the seeds' final success (one task; "
            "percentile bootstrap, 2000 resamplings) and over seeds × achievable modules "
            "(stratified bootstrap, seeds resampled within each module, "
            f"{spaced(REPS)} resamplings). "
            f"Tests with fewer than {WEAK_SEEDS} seeds per side are marked weak.", ""]


def method_lines(rows, modules, level):
    """The per-method table and the per-module table of one study."""
    lines = markdown_table(rows, [
        ("method", lambda r: r["method"]), ("seeds", lambda r: r["seeds"]),
        ("episodes", lambda r: r["episodes"]),
        ("final success (mean ± sample std)",
         lambda r: f"{fmt(r['final_mean'])} ± {fmt(r['final_std'])}"),
        ("per seed", lambda r: r["final_per_seed"]),
        ("IQM [95 % CI]", lambda r: f"{fmt(r['iqm_final'])} [{fmt(r['iqm_low'])}, "
                                    f"{fmt(r['iqm_high'])}]"),
        ("IQM seeds × modules [95 % CI]", lambda r: interval(
            r["iqm_modules"], r["iqm_modules_low"], r["iqm_modules_high"])),
        ("AUC (mean ± sample std)", lambda r: f"{fmt(r['auc_mean'])} ± {fmt(r['auc_std'])}"),
        (f"episodes to {level:g} (reached)",
         lambda r: f"{fmt(r['to_level_mean'])} ({r['to_level_reached']}/{r['seeds']})"),
        ("per seed", lambda r: r["to_level_per_seed"]),
        ("episodes to 95 % of max", lambda r: r["to_95max_mean"])]) + [""]
    return lines + ["Per module:", ""] + markdown_table(modules, [
        ("method", lambda r: r["method"]), ("module", lambda r: r["module"]),
        ("final success (mean ± sample std)",
         lambda r: f"{fmt(r['final_mean'])} ± {fmt(r['final_std'])}"),
        (f"episodes to {level:g} (reached)",
         lambda r: f"{fmt(r['to_level_mean'])} ({r['to_level_reached']}/{r['seeds']})")]) + [""]


def comparison_lines(comparisons, level):
    if not comparisons:
        return []
    lines = [f"{comparisons[0]['reference']} against each method (episodes to {level:g}: "
             "unreached seeds counted at their last evaluation"
             + ("; recovery: the achievable mean's episodes to recover, a seed not back "
                "counted at the episodes it was observed after the perturbation"
                if any(r["measure"] == "recovery" for r in comparisons) else "")
             + "). Difference: reference − method mean, 95 % percentile bootstrap CI "
             f"({spaced(REPS)} resamplings, each method's seeds resampled apart). Permutation "
             "p: exact "
             "two-sided test of the difference of means over every relabeling of the pooled "
             f"seeds (MC: {spaced(stats.DRAWS)} random ones, above {spaced(stats.MAX_EXACT)} "
             "relabelings)"
             ". Paired p: exact "
             "sign-flip test over the seeds both methods ran (n pairs). Holm p: the permutation "
             "p Holm-adjusted within the family of this table's comparisons of the same measure "
             f"({holm_families(comparisons)}). P(reference better): rliable's probability of "
             "improvement, its 95 % CI from the stratified bootstrap.", ""]
    return lines + markdown_table(comparisons, [
        ("method", lambda r: r["method"]), ("measure", lambda r: r["measure"]),
        (comparisons[0]["reference"], lambda r: r["reference_mean"]),
        ("method's", lambda r: r["method_mean"]),
        ("n", lambda r: f"{r['n_reference']} vs {r['n_method']}"),
        ("Welch p", lambda r: r["welch_p"]), ("Mann-Whitney p", lambda r: r["mannwhitney_p"]),
        ("P(reference better)", lambda r: r["p_reference_better"]),
        ("weak", lambda r: r["weak"]),
        ("difference [95 % CI]", lambda r: interval(r["difference"], r["difference_low"],
                                                    r["difference_high"])),
        ("permutation p", lambda r: r["permutation_p"]
         if r["permutation_method"] == "exact" else f"{fmt(r['permutation_p'])} (MC)"),
        ("paired p (n)", lambda r: f"{fmt(r['paired_p'])} ({r['paired_n']})"
         if r["paired_p"] is not None else "-"),
        ("Holm p", lambda r: r["holm_p"]),
        ("P(reference better) [95 % CI]", lambda r: interval(
            r["p_reference_better"], r["p_reference_better_low"],
            r["p_reference_better_high"]))]) + [""]


def holm_families(comparisons):
    """"final: 3, auc: 3, ..." — the comparisons in each measure's Holm family."""
    sizes = {}
    for r in comparisons:
        sizes[r["measure"]] = sizes.get(r["measure"], 0) + 1
    return ", ".join(family_size(m, n) for m, n in sizes.items())


def family_size(measure, n):
    return f"{measure}: {n} comparison{'s' if n != 1 else ''}"


def forgetting_lines(forgetting):
    if not forgetting:
        return []
    lines = ["Forgetting (competence drops in the curriculum traces, counted from the "
             "episode each method's competence queues are expected full: window x "
             "modules / p_eval):", ""]
    return lines + markdown_table(forgetting, [
        ("method", lambda r: r["method"]), ("seeds", lambda r: r["seeds"]),
        ("counted from episode", lambda r: r["counted_from_episode"]),
        ("events per seed", lambda r: r["events_per_seed"]),
        ("answered by a rise of p", lambda r: f"{r['answered']}/{r['events']}"),
        ("median episodes to the rise", lambda r: r["median_episodes_to_rise"])]) + [""]


def recovery_lines(recovery, window):
    if not recovery:
        return []
    lines = [f"Recovery after the perturbation, per seed, of the {st.MEAN} (the "
             "paper's Fig. 9 measure) and of each achievable module: the level is the "
             f"mean of the last {window} evaluations before it, the lowest the lowest "
             f"trailing mean ({window} evaluations after it) until it is back; a module "
             "the perturbation does not touch shows no dip.", ""]
    return lines + markdown_table(recovery, [
        ("method", lambda r: r["method"]), ("seed", lambda r: r["seed"]),
        ("curve", lambda r: r["module"]),
        ("at episode", lambda r: r["perturbation_episode"]),
        ("level before", lambda r: r["level_before"]),
        ("lowest after", lambda r: r["lowest_after"]),
        ("episodes to recover", lambda r: r["recovery_episodes"]
         if r["recovery_episodes"] is not None else f"not within {r['observed_after']}")
    ]) + [""]


def model_error_lines(s, errors):
    if not errors:
        return []
    horizons = sorted({r["horizon"] for r in errors})
    keyed = {(r["method"], r["module"], r["horizon"]): r["error_m"] for r in errors}
    pairs = sorted({(r["method"], r["module"]) for r in errors}, key=lambda p: (
        list(s.methods).index(p[0]), s.methods[p[0]]["modules"].index(p[1])
        if p[1] in s.methods[p[0]]["modules"] else 0))
    # Modules whose achieved goal is the same quantity (Push, Pick & Place and Stack all
    # track cube 1) have the same errors: one row names them all (the CSV keeps each).
    merged = {}
    for method, module in pairs:
        values = tuple(keyed.get((method, module, h)) for h in horizons)
        merged.setdefault((method, values), []).append(module)
    lines = [f"Dynamics model: achieved-goal error (m) of open-loop rollouts on held-out "
             f"real episodes by horizon: median of the last {errors[0]['tail_rows']} "
             "cycles, mean over the seeds:", ""]
    return lines + markdown_table(list(merged.items()), [
        ("method", lambda m: m[0][0]), ("module", lambda m: ", ".join(m[1]))] +
        [(f"h = {h}", lambda m, i=i: m[0][1][i]) for i, h in enumerate(horizons)]) + [""]


def study_lines(t, s):
    """report.md's section of one study."""
    mine = {name: [r for r in t[name] if r["study"] == s.name]
            for name in ("methods", "modules", "comparisons", "forgetting", "recovery",
                         "model_error")}
    lines = [f"## {s.name}", "",
             f"`{os.path.basename(s.path)}`: status {s.status}; commit {s.commit}; "
             f"cpu {s.cpu}; overrides: {s.overrides or 'none'}", ""]
    lines += method_lines(mine["methods"], [r for r in mine["modules"] if r["achievable"]],
                          t["level"])
    lines += comparison_lines(mine["comparisons"], t["level"])
    lines += forgetting_lines(mine["forgetting"])
    lines += recovery_lines(mine["recovery"], t["window"])
    return lines + model_error_lines(s, mine["model_error"])


def write(t, studies, out):
    lines = header_lines(t["level"], t["window"])
    for s in studies:
        lines += study_lines(t, s)
    written = [os.path.join(out, "report.md")]
    with open(written[0], "w") as f:
        f.write("\n".join(lines) + "\n")
    for name in ("methods", "modules", "comparisons", "forgetting", "recovery", "model_error"):
        path = os.path.join(out, f"{name}.csv")
        rows = t[name]
        with open(path, "w", newline="") as f:
            if rows:
                writer = csv.DictWriter(f, fieldnames=list(rows[0]))
                writer.writeheader()
                writer.writerows(rows)
        written.append(path)
    return written
