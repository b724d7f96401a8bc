"""A study = one result file: its methods, seeds and the per-seed measures the report tabulates.

load_study(path, allow_partial) -> Study, or ResultFileError (a .part, a failed run, an
unknown format version, a malformed file: results.load's checks plus the run status).
Measures per seed (analysis/stats.py does the arithmetic):
  final       mean success over the achievable modules, mean of the last `window` evaluations
  auc         area under that curve / episode span (the mean success over the run)
  to_level    episodes until its trailing mean (over `window` evaluations) first reaches `level`
  to_95max    the same for 95 % of the run's own maximum (the paper's "highest success at ...")
  per-module  the same final / to_level per module
Forgetting (paper Fig. 8) is read from the curriculum traces: competence C of a module falling
>= `drop` below its maximum over the previous `window` rows, and the episodes until that module's
selection probability p rises by >= `rise` (CLP's answer to forgetting). Drops before the
method's competence queues are expected full (queue_fill_episodes) are not counted: C over a
queue of a few self-evaluations jumps by 1/length, which is not forgetting.
model_error(trial, horizon, module, tail) -> one seed's dynamics-model error (report and plot).
"""
import os

import numpy as np

from analysis import stats
from analysis.results import ResultFileError, load, pool, stack_by_seed
from analysis.spec_check import spec_of


class Study:
    def __init__(self, path, handle, methods):
        self.path = path
        self.handle = handle  # the open h5py.File (the series are read lazily)
        self.methods = methods  # {method: {"modules", "achievable", "trials": {seed: group}}}
        attrs = handle.attrs
        self.status = str(attrs.get("status", ""))
        self.spec = spec_of(path, handle)
        self.name = self.spec.get("experiment", {}).get("name") or os.path.basename(path)
        self.build = str(attrs.get("build", "?"))
        self.cpu = str(attrs.get("cpu", "?"))
        self.commit = str(attrs.get("git_commit", "?"))[:12]
        if str(attrs.get("git_commit", "")).startswith("mixed"):
            # A merge of files from several builds (im3hrl merge --any-build): name each commit.
            commits = sorted({str(t.attrs.get("source_git_commit", "?"))[:12]
                              for info in methods.values() for t in info["trials"].values()})
            self.commit = "mixed (" + ", ".join(commits) + ")"
        self.overrides = str(attrs.get("overrides", "")).strip().replace("\n", " ")

    def method_spec(self, method):
        """The method's table of the effective spec ({} if the spec does not name it)."""
        for entry in self.spec.get("method", []):
            if isinstance(entry, dict) and entry.get("name") == method:
                return entry
        return {}

    def queue_fill_episodes(self, method, modules):
        """Training episodes until each module's competence queue of `window` self-evaluations
        is expected full: window * modules / p_eval with modules drawn uniformly for
        self-evaluation (0 if the spec does not say: no drop is then left out)."""
        m = self.method_spec(method)
        schedule = m.get("schedule", {})
        window, p_eval = m.get("window"), schedule.get("p_eval")
        if not isinstance(window, int) or not isinstance(p_eval, (int, float)) or p_eval <= 0:
            return 0
        if schedule.get("self_evaluation_modules", "uniform") != "uniform":
            return 0
        return int(np.ceil(window * modules / p_eval))

    def perturbations(self):
        """The spec's [[perturbation]] entries: at the top or in [env] as a spec file has them, or
        in a method's env as the effective spec the engine records does (each method carries its
        whole env there; the first that has them speaks for the study)."""
        env = self.spec.get("env", {})
        entries = env.get("perturbation", self.spec.get("perturbation"))
        if entries is None:
            in_methods = (m.get("env", {}).get("perturbation") for m in self.spec.get("method", []))
            entries = next((e for e in in_methods if e), None)
        return entries if isinstance(entries, list) else []

    def perturbation_episodes(self):
        """The episodes at which the spec's perturbations start, earliest first, each once."""
        return sorted({int(p.get("at_episode", 0)) for p in self.perturbations()})


def load_study(path, allow_partial=False):
    if path.endswith(".part") and not allow_partial:
        raise ResultFileError(path, "an unfinished run (.part); pass --allow-partial to draw it "
                                    "anyway")
    handle, methods = load(path, {})
    study = Study(path, handle, methods)
    if study.status == "failed":
        error = str(handle.attrs.get("error", ""))
        raise ResultFileError(path, f"a failed run ({error or 'no error recorded'}); nothing to "
                                    "report")
    if study.status != "complete" and not allow_partial:
        raise ResultFileError(path, f"run status is \"{study.status}\", not complete; pass "
                                    "--allow-partial")
    shard = str(handle.attrs.get("shard", ""))
    if shard and not allow_partial:
        raise ResultFileError(path, f"shard {shard} of a run, not the whole study; join the "
                                    "shards first (im3hrl merge SHARDS... --out FILE) or pass "
                                    "--allow-partial")
    if not any(info["trials"] for info in methods.values()):
        raise ResultFileError(path, "no trials in the file")
    return study


def join(studies, name):
    """One study named `name` of several files (figures.py --join): their methods' seeds pooled,
    the spec the first file's with every file's method tables; the caller has checked that
    the files are runs of one study (spec_check)."""
    methods, tables = {}, {}
    for s in studies:
        for method, info in s.methods.items():
            pool(methods, s.path, method, dict(info))  # a copy: pool rebinds its "trials"
        for t in s.spec.get("method", []):
            tables.setdefault(t.get("name"), t)
    first = studies[0]
    joined = Study(" + ".join(os.path.basename(s.path) for s in studies), first.handle, methods)
    joined.name = name
    joined.spec = {**first.spec, "method": list(tables.values())}
    joined.status = "complete" if all(s.status == "complete" for s in studies) else "partial"
    joined.commit = ", ".join(dict.fromkeys(s.commit for s in studies))
    joined.cpu = ", ".join(dict.fromkeys(s.cpu for s in studies))
    joined.overrides = "; ".join(dict.fromkeys(s.overrides for s in studies if s.overrides))
    return joined


def evaluations(trial, dataset="eval/success_achievable"):
    """(episodes, values) of one seed, cut to the rows both series hold."""
    n = min(trial["eval/episode"].shape[0], trial[dataset].shape[0])
    return trial["eval/episode"][:n].astype(np.int64), trial[dataset][:n].astype(float)


def model_error(trial, horizon, module, tail):
    """One seed's median over the finite values among its last `tail` train/ rows of the model's
    achieved-goal error at this horizon (metres), or None when none is finite (a model not yet
    evaluated on the module). The median, because an open-loop rollout that diverges on a few
    held-out episodes (seen: up to 1e27 m in 11 % of the cycles, the median 0.15 m) would
    otherwise decide the mean."""
    name = f"train/model_ag_error_h{horizon}_{module}"
    n = min(trial[name].shape[0], trial["train/episode"].shape[0])
    values = trial[name][:n].astype(float)[-tail:]
    values = values[np.isfinite(values)]
    return float(np.median(values)) if values.size else None


def curve_measures(episodes, values, level, window):
    """The per-seed measures of one success curve (NaN values, i.e. unvisited modules, are 0)."""
    values = np.nan_to_num(values, nan=0.0)
    if values.size == 0:
        return {"final": None, "auc": None, "to_level": None, "to_95max": None}
    return {
        "final": float(np.mean(values[-window:])),
        "auc": stats.area_under_curve(episodes, values) if episodes.size >= 2 else None,
        "to_level": stats.episodes_to_threshold(episodes, values, level, window),
        "to_95max": stats.episodes_to_fraction_of_max(episodes, values, 0.95, window),
    }


def method_measures(info, level, window):
    """{seed: {"final", "auc", "to_level", "to_95max", "modules": {name: measures}}} for the
    seeds evaluated at least once"""
    rows = {}
    for seed, trial in sorted(info["trials"].items()):
        episodes, values = evaluations(trial)
        if episodes.size == 0:  # an unfinished file: this seed has not been evaluated yet
            continue
        row = curve_measures(episodes, values, level, window)
        n = min(trial["eval/episode"].shape[0], trial["eval/success"].shape[0])
        per_module = trial["eval/success"][:n].astype(float)
        row["modules"] = {
            name: curve_measures(episodes[:n], per_module[:, m], level, window)
            for m, name in enumerate(info["modules"])
        }
        row["episodes"] = int(episodes[-1]) if episodes.size else 0
        rows[seed] = row
    return rows


def forgetting(info, drop, window, rise, settle=0):
    """Per seed: [(module, episode of the drop, episodes until p rises or None)], drops at
    episodes before `settle` left out."""
    result = {}
    for seed, trial in sorted(info["trials"].items()):
        n = min(trial[d].shape[0] for d in ("curriculum/episode", "curriculum/C", "curriculum/p"))
        episodes = trial["curriculum/episode"][:n]
        c, p = trial["curriculum/C"][:n], trial["curriculum/p"][:n]
        events = []
        for m, name in enumerate(info["modules"]):
            if not info["achievable"][m]:
                continue
            for i in stats.forgetting_events(c[:, m], drop, window):
                if episodes[i] < settle:
                    continue
                events.append((name, int(episodes[i]),
                               stats.episodes_until_rise(episodes, p[:, m], i, rise)))
        result[seed] = events
    return result


MEAN = "achievable mean"  # recovery's name for the mean over the achievable modules


def recovery(info, at_episode, window, until=None):
    """Per seed: {MEAN or an achievable module: (level before, lowest trailing mean after, episodes
    to recover or None, episodes evaluated after the perturbation)} (stats.perturbation_response,
    up to the next perturbation at `until`); a seed with no evaluation on both sides of it has
    none. The paper's Fig. 9 measure is MEAN's. Unvisited modules' NaN evaluations count as 0, as
    in curve_measures."""
    result = {}
    for seed, trial in sorted(info["trials"].items()):
        episodes, mean = evaluations(trial)
        mean = np.nan_to_num(mean, nan=0.0)
        n = min(episodes.shape[0], trial["eval/success"].shape[0])
        success = np.nan_to_num(trial["eval/success"][:n].astype(float), nan=0.0)
        curves = [(MEAN, episodes, mean)] + [
            (name, episodes[:n], success[:, m]) for m, name in enumerate(info["modules"])
            if info["achievable"][m]]
        per_curve = {}
        for name, x, y in curves:
            response = stats.perturbation_response(x, y, at_episode, window, until=until)
            if response is not None:
                seen = x[x < until] if until is not None else x
                per_curve[name] = (*response, int(seen[-1] - at_episode))
        result[seed] = per_curve
    return result


def has_curriculum(info):
    """Whether any seed recorded a curriculum that moves (CLP / LP selection, not uniform)."""
    for trial in info["trials"].values():
        p = trial["curriculum/p"][()]
        if p.shape[0] > 1 and float(np.nanmax(np.nanstd(p, axis=0))) > 1e-6:
            return True
    return False


def mean_curve(info, dataset):
    """(episodes, mean, std) over seeds of an eval/ or curriculum/ series; None if empty."""
    values, episodes = stack_by_seed(info["trials"], dataset)
    if values is None:
        return None
    values = values.astype(float)
    return episodes, np.nanmean(values, axis=0), np.nanstd(values, axis=0)
