#!/usr/bin/python3
"""The pre-registered test of what FGRS's gain comes from (docs/studies.md, "Pre-registered").

  cd docs/results/paper_small && /usr/bin/python3 ../../../analysis/preregistered.py \
      fig10_8k.h5 fig10_8k_her.h5 fig10_8k_s23*.h5 fig10_8k_*_s[4-7].h5 fig10_controls_*.h5 \
      --out /tmp/preregistered

Pools the files' trials by method (a seed in two files is an error; the files' effective specs
are compared as compare_methods.py does, their differences listed) and writes
DIR/preregistered.md, as fixed before the confirmatory runs:
- per method and seed the primary metric (final success over the achievable modules, mean of the
  last 5 evaluations) and the secondary ones (Push final, AUC of the achievable mean, episodes
  until Push's trailing mean over 5 evaluations reaches 0.5, an unreached seed counted at its
  last evaluation), and the IQM over seeds x achievable modules with its stratified-bootstrap CI;
- the family of 7 primary comparisons, IM3HRL against IM3HRL-HER, CURIOUS and the five controls:
  the difference of means with its bootstrap CI, the exact permutation p, the exact sign-flip p
  over the seeds both ran, P(IM3HRL better) with its CI, and the permutation p Holm-adjusted over
  the family at alpha = 0.05. A control is compared with IM3HRL on the seeds the control ran (the
  paired design: a seed names every stream, so the env draws are the same); a comparison with no
  runs counts as p = 1 in the family, so the correction stays that of 7;
- the secondary metrics' comparisons, uncorrected and labelled so;
- the runs the pre-registration asks for that the files lack (then the output says it is
  interim), and the pre-registered readings: "the model matters" (IM3HRL above
  IM3HRL-untrained and above IM3HRL-noise, Holm p < 0.05 each); "fewer original goals explains
  it" (IM3HRL-HER-k24 not below IM3HRL: the CI of k24 - IM3HRL covers 0 and its point estimate
  is >= -0.02, while k24 is above IM3HRL-HER: the CI of k24 - HER is above 0); "harder goals
  near HER's explain it" likewise for IM3HRL-noise. A reading whose runs are missing says so,
  unless a comparison with all its runs in already decides it (one that fails before the
  correction fails after it);
- what each control matches: per method the range over its seeds of the train/ series
  original_goal_rows, positive_rows, fgrs_goal_shift and fgrs_positive, each averaged over the
  second half of a run's rows (what a control claims to match is checked there);
- not pre-registered, labelled so: each control against IM3HRL-HER on the control's seeds
  (difference of final success with its CI, permutation p uncorrected), the question a control
  that loses IM3HRL's gain raises: does it keep any of it?
A file it refuses, a missing file or a bad argument: one line on stderr, exit 2, nothing written.
"""
import argparse
import os
import sys

if not __package__:  # run by its path, not with -m: the repository root on sys.path once
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import numpy as np  # noqa: E402

from analysis import cli, report, stats  # noqa: E402
from analysis.results import ResultFileError, load  # noqa: E402
from analysis.spec_check import check_specs, spec_of  # noqa: E402
from analysis.study import method_measures  # noqa: E402

REFERENCE = "IM3HRL"
FAMILY = ["IM3HRL-HER", "CURIOUS", "IM3HRL-untrained", "IM3HRL-HER-k24", "IM3HRL-noise",
          "IM3HRL-h1", "IM3HRL-h5"]
CONTROLS = FAMILY[2:]
WINDOW, PUSH_LEVEL, ALPHA, NOT_BELOW = 5, 0.5, 0.05, -0.02
EXPLORATORY, CONFIRMATORY = range(0, 4), range(4, 8)
CLOSE = 0.05  # a control this close to IM3HRL on seeds 0-3 runs on seeds 4-7 too
# (name, higher is better); "final" is the primary metric.
MEASURES = [("final", True), ("push_final", True), ("auc", True), ("push_to_0.5", False)]
# train/ series a control matches or moves, averaged over a run's second half: (name, the
# report's column heading).
MATCHED = [("original_goal_rows", "original_goal_rows"), ("positive_rows", "positive_rows"),
           ("fgrs_goal_shift", "fgrs_goal_shift (m)"), ("fgrs_positive", "fgrs_positive")]


def per_seed(info):
    """{seed: {measure: value}} of one method."""
    push = info["modules"].index("push") if "push" in info["modules"] else None
    achievable = [m for m, a in zip(info["modules"], info["achievable"]) if a]
    rows = {}
    for seed, m in method_measures(info, PUSH_LEVEL, WINDOW).items():
        row = {"final": m["final"], "auc": m["auc"], "modules": [
            m["modules"][name]["final"] for name in achievable]}
        if push is not None:
            p = m["modules"]["push"]
            row["push_final"] = p["final"]
            row["push_to_0.5"] = p["to_level"] if p["to_level"] is not None else m["episodes"]
        row["matched"] = second_half_means(info["trials"][seed])
        rows[seed] = row
    return rows


def second_half_means(trial):
    """{series: mean over the second half of the run's train/ rows} of the MATCHED series the
    trial records (NaN rows, cycles without FGRS, left out)."""
    if "train" not in trial or "episode" not in trial["train"]:
        return {}
    train = trial["train"]
    half = train["episode"].shape[0] // 2
    out = {}
    for name, _ in MATCHED:
        if name in train:
            values = np.asarray(train[name][half:], dtype=np.float64)
            values = values[np.isfinite(values)]
            if values.size:
                out[name] = float(values.mean())
    return out


def compare(x, y, higher_better):
    """report.inference of {seed: value} dicts, values None left out."""
    x = {k: v for k, v in x.items() if v is not None}
    y = {k: v for k, v in y.items() if v is not None}
    if len(x) < 1 or len(y) < 1:
        return None
    return report.inference(x, y, higher_better)


def family(seeds):
    """The 7 primary comparisons and the secondary ones: rows with method, measure, n, result."""
    ref = seeds.get(REFERENCE, {})
    rows = []
    for other in FAMILY:
        theirs = seeds.get(other, {})
        # A control against IM3HRL on the control's seeds (paired); the others on every seed.
        mine = {k: v for k, v in ref.items() if other not in CONTROLS or k in theirs}
        for measure, higher in MEASURES:
            x = {k: v.get(measure) for k, v in mine.items()}
            y = {k: v.get(measure) for k, v in theirs.items()}
            rows.append({"method": other, "measure": measure, "n": (len(x), len(y)),
                         "result": compare(x, y, higher) if theirs else None})
    primary = [r for r in rows if r["measure"] == "final"]
    adjusted = stats.holm([r["result"]["permutation_p"] if r["result"] else 1.0 for r in primary])
    for r, p in zip(primary, adjusted):
        r["holm_p"] = float(p)
    return rows


def difference(seeds, a, b):
    """(point, low, high) of mean final(a) - mean final(b) on the seeds a ran, or None."""
    if not seeds.get(a) or not seeds.get(b):
        return None
    xa = [v["final"] for v in seeds[a].values()]
    xb = [v["final"] for k, v in seeds[b].items() if k in seeds[a]]
    return stats.bootstrap_ci_difference(xa, xb, reps=report.REPS) if xb else None


def readings(seeds, rows):
    """The pre-registered readings, one line each."""
    holm = {r["method"]: r for r in rows if r["measure"] == "final"}

    def above(method):  # IM3HRL above `method` by the family's test
        r = holm[method]
        if r["result"] is None:
            return None
        return r["holm_p"] < ALPHA and r["result"]["difference"] > 0

    missing = {m.split(" seeds ")[0] for m in missing_runs(seeds)}

    def interim(*methods):  # a verdict on runs the pre-registration asks more of
        return " so far (interim: runs missing)" if missing & {REFERENCE, *methods} else ""

    def settled_against(method):  # all its runs in, and not above even before the correction
        r = holm[method]
        if r["result"] is None or missing & {REFERENCE, method}:
            return False
        return r["result"]["permutation_p"] >= ALPHA or r["result"]["difference"] <= 0

    lines = []
    model = [above("IM3HRL-untrained"), above("IM3HRL-noise")]
    # Holm's p is never below the raw p, so a complete comparison that fails uncorrected
    # decides the conjunction whatever the runs still missing give.
    settled = [m for m in ("IM3HRL-untrained", "IM3HRL-noise") if settled_against(m)]
    if settled:
        verdict = (f"not supported (IM3HRL vs {settled[0]} has all its runs and fails before the "
                   f"correction: no run still missing can change it)")
    else:
        verdict = ("not decidable: runs missing" if None in model else
                   ("supported" if all(model) else "not supported")
                   + interim("IM3HRL-untrained", "IM3HRL-noise"))
    lines.append(f"- The model matters (IM3HRL above IM3HRL-untrained and above IM3HRL-noise, "
                 f"Holm p < {ALPHA}): **{verdict}**.")
    for control, claim in (("IM3HRL-HER-k24", "Fewer original goals explain it"),
                           ("IM3HRL-noise", "Harder goals near HER's explain it")):
        vs_ref, vs_her = difference(seeds, control, REFERENCE), difference(seeds, control,
                                                                            "IM3HRL-HER")
        if vs_ref is None or vs_her is None:
            lines.append(f"- {claim}: **not decidable: runs missing**.")
            continue
        not_below = vs_ref[1] <= 0 <= vs_ref[2] and vs_ref[0] >= NOT_BELOW
        above_her = vs_her[1] > 0
        verdict = ("supported" if not_below and above_her else "not supported") + interim(
            control, "IM3HRL-HER")
        lines.append(
            f"- {claim} ({control} − IM3HRL {report.interval(*vs_ref)}: not below needs the CI "
            f"to cover 0 and the point ≥ {NOT_BELOW}; {control} − IM3HRL-HER "
            f"{report.interval(*vs_her)}: above needs the CI above 0): **{verdict}**.")
    return lines


def versus_her(seeds):
    """Not pre-registered: each control's final success against IM3HRL-HER's on the control's
    seeds, rows with method, n and result (control − IM3HRL-HER), uncorrected."""
    her = seeds.get("IM3HRL-HER", {})
    rows = []
    for control in CONTROLS:
        theirs = seeds.get(control, {})
        paired = {k: v["final"] for k, v in her.items() if k in theirs}
        mine = {k: v["final"] for k, v in theirs.items()}
        rows.append({"method": control, "n": (len(mine), len(paired)),
                     "result": compare(mine, paired, True) if mine and paired else None})
    return rows


def versus_her_lines(rows):
    lines = ["| control | seeds (control, IM3HRL-HER) | control − IM3HRL-HER [95 % CI] | "
             "permutation p (uncorrected) |", "|---|---|---|---|"]
    for r in rows:
        res = r["result"]
        if res is None:
            lines.append(f"| {r['method']} | not run | | |")
            continue
        lines.append(
            f"| {r['method']} | {r['n'][0]}, {r['n'][1]} | "
            f"{report.interval(res['difference'], res['difference_low'], res['difference_high'])}"
            f" | {report.fmt(res['permutation_p'])} |")
    return lines


def matched_lines(seeds):
    """Per method, the range over its seeds of each MATCHED series' second-half mean."""
    methods = [m for m in [REFERENCE] + FAMILY if m in seeds]
    lines = ["| method | seeds | " + " | ".join(heading for _, heading in MATCHED) + " |",
             "|---" * (len(MATCHED) + 2) + "|"]
    for m in methods:
        cells = []
        for name, _ in MATCHED:
            values = [v["matched"][name] for v in seeds[m].values()
                      if name in v.get("matched", {})]
            low, high = (f"{min(values):.3f}", f"{max(values):.3f}") if values else ("", "")
            cells.append(low if low == high else f"{low}–{high}")
        if any(cells):  # CURIOUS records none of them
            lines.append(f"| {m} | {len(seeds[m])} | " + " | ".join(cells) + " |")
    return lines


def seed_lines(seeds):
    methods = [m for m in [REFERENCE] + FAMILY if m in seeds]
    all_seeds = sorted({s for m in methods for s in seeds[m]})
    lines = ["| seed | " + " | ".join(methods) + " |", "|---" * (len(methods) + 1) + "|"]
    for s in all_seeds:
        cells = []
        for m in methods:
            v = seeds[m].get(s)
            cells.append("" if v is None else f"{report.fmt(v['final'])} / "
                         f"{report.fmt(v.get('push_final'), 2)}")
        lines.append(f"| {s} | " + " | ".join(cells) + " |")
    lines.append("| IQM [95 % CI], seeds × modules | " + " | ".join(
        report.interval(*stats.iqm_ci_over_runs_and_tasks(
            np.array([v["modules"] for v in seeds[m].values()]), reps=report.REPS))
        for m in methods) + " |")
    return lines


def comparison_lines(rows):
    lines = ["| IM3HRL vs | measure | seeds (IM3HRL, other) | IM3HRL − other [95 % CI] | "
             "permutation p | sign-flip p (pairs) | Holm p (family of 7) | P(IM3HRL better) |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        res = r["result"]
        label = r["measure"] + ("" if r["measure"] == "final" else " (secondary, uncorrected)")
        if res is None:
            holm = report.fmt(r.get("holm_p")) if "holm_p" in r else ""
            lines.append(f"| {r['method']} | {label} | not run | | | | {holm} | |")
            continue
        paired = (f"{report.fmt(res['paired_p'])} ({res['paired_n']})"
                  if res["paired_p"] is not None else "n/a")
        lines.append(
            f"| {r['method']} | {label} | {r['n'][0]}, {r['n'][1]} | "
            f"{report.interval(res['difference'], res['difference_low'], res['difference_high'])}"
            f" | {report.fmt(res['permutation_p'])} | {paired} | "
            f"{report.fmt(r['holm_p']) if 'holm_p' in r else ''} | "
            f"[{report.fmt(res['p_reference_better_low'], 2)}, "
            f"{report.fmt(res['p_reference_better_high'], 2)}] |")
    return lines


def missing_runs(seeds):
    """The pre-registered runs not in the files, as "method seeds" strings: IM3HRL, IM3HRL-HER and
    CURIOUS on seeds 0-7; each control on seeds 0-3, and on 4-7 when its mean final success on
    seeds 0-3 is within CLOSE of IM3HRL's (undecided while either lacks a seed of 0-3)."""
    def mean_final(method):
        runs = seeds.get(method, {})
        if any(k not in runs for k in EXPLORATORY):
            return None
        return float(np.mean([runs[k]["final"] for k in EXPLORATORY]))

    missing = []
    for method in [REFERENCE] + FAMILY:
        plan = list(EXPLORATORY)
        if method not in CONTROLS:
            plan += list(CONFIRMATORY)
        else:
            mine, ref = mean_final(method), mean_final(REFERENCE)
            if mine is not None and ref is not None and abs(ref - mine) <= CLOSE:
                plan += list(CONFIRMATORY)
        lacking = [k for k in plan if k not in seeds.get(method, {})]
        if lacking:
            missing.append(f"{method} seeds {', '.join(map(str, lacking))}")
    return missing


def parse_args():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", nargs="+", help="result files of the study's methods")
    parser.add_argument("--out", required=True, help="folder for preregistered.md")
    return parser.parse_args()


def main():
    args = parse_args()
    for path in args.results:
        if not os.path.isfile(path):
            raise ResultFileError(path, "no such file")
    cli.check_out_folder(args.out)
    methods, specs = {}, []
    for path in args.results:
        f, _ = load(path, methods)
        specs.append(spec_of(path, f))
    if REFERENCE not in methods:
        raise ResultFileError(args.results[0], f"no {REFERENCE} trials in the files")
    notes = check_specs(args.results, specs, any_spec=True)
    seeds = {m: per_seed(info) for m, info in methods.items()}
    rows = family(seeds)
    lines = ["# The pre-registered FGRS study (docs/studies.md, \"Pre-registered\")", "",
             "Files: " + ", ".join(os.path.basename(p) for p in args.results) + ".", "",
             "Final success over the achievable modules / Push final, per seed:", ""]
    lines += seed_lines(seeds) + ["", "## The family and the secondary comparisons", ""]
    lines += comparison_lines(rows) + ["", "## The pre-registered readings", ""]
    missing = missing_runs(seeds)
    if missing:
        lines += ["**Interim**: the pre-registered runs are not all in; missing: "
                  + "; ".join(missing) + ". Nothing above is the pre-registered test yet.", ""]
    lines += readings(seeds, rows)
    lines += ["", "## What each control matches", "",
              "Each train/ series averaged over the second half of a run's rows; the range over "
              "the method's seeds:", ""] + matched_lines(seeds)
    lines += ["", "## Not pre-registered: each control against IM3HRL-HER", "",
              "Does a control that loses IM3HRL's gain keep any of it? Final success on the "
              "control's seeds, uncorrected (no reading rests on it):", ""]
    lines += versus_her_lines(versus_her(seeds))
    if notes:
        lines += ["", "## Where the files' specs differ", ""] + [f"- {n}" for n in notes]
    cli.make_out_folder(args.out)
    out = os.path.join(args.out, "preregistered.md")
    with open(out, "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))
    print("wrote " + out)


if __name__ == "__main__":
    cli.run(main)
