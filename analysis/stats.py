"""Statistics of learning curves, computed from result-file series (numpy arrays).

Curve measures (one seed: `episodes` and `values`, same length, one value per evaluation):
  episodes_to_threshold    first episode whose trailing mean over `window` evaluations >= level
  episodes_to_fraction_of_max   the same for a level of `fraction` x the run's maximum (the
                           paper's "reaches its highest success at ...")
  area_under_curve         trapezoidal area over the episode span / that span: the mean success
  recovery_episodes        after a perturbation at episode t: episodes until the trailing mean is
                           back to the pre-perturbation level (mean of the `window` evaluations
                           before t), minus `tolerance`
  perturbation_response    the same with the level before and the lowest trailing mean after
  forgetting_events        evaluations at which competence has dropped by >= `drop` below its
                           running maximum of the last `window` evaluations (one event per drop)
  episodes_until_rise      episodes from an event until p rises by >= `rise` above its value there
Across seeds:
  sample_std               the sample standard deviation (ddof 1; NaN for fewer than 2 values)
  mean_std                 (mean, sample std) of the values that are not None: every "mean ±
                           std" the reports print
The rliable definitions (Agarwal et al. 2021):
  iqm                      interquartile mean: the mean of the middle 50 % (int(n/4) scores cut
                           from each end, as rliable's scipy.stats.trim_mean(..., 0.25))
  stratified_bootstrap_ci  percentile CI of a statistic, resampling runs with replacement within
                           each task (stratum) independently
  iqm_ci_over_runs_and_tasks   the IQM of all run x task scores with that CI (vectorised)
  probability_of_improvement   P(X > Y) + P(X = Y)/2 per task, averaged over tasks
  probability_of_improvement_ci   the same with a bootstrap CI stratified by method and task
  performance_profile      fraction of run x task scores above each threshold, with CI bands
Tests between two methods (seed counts are returned, so a 2-seed claim is visibly weak):
  welch_t_test, mann_whitney_u
  permutation_test         exact two-sided permutation test of the difference of means (every
                           relabeling of the pooled seeds; Monte Carlo above MAX_EXACT of them)
  paired_permutation_test  exact two-sided sign-flip test of the mean paired difference
  wilcoxon_signed_rank     Wilcoxon's signed-rank test of paired samples (exact where possible)
  bootstrap_ci_difference  percentile CI of mean(x) - mean(y), each sample resampled apart
  holm                     Holm-Bonferroni adjusted p-values of one family
The across-seed tests compare scores grouped within TIE_TOLERANCE: successes are stored in
float32, so two seeds whose final success is the same fraction of evaluation episodes (e.g.
0.725 / 3 from 0.225 + 0.25 + 0.25 and from 0.2 + 0.275 + 0.25) differ in the 8th digit, and a
rank test would otherwise order what is a tie.
"""
import warnings
from itertools import chain, combinations
from math import comb

import numpy as np
from scipy import stats as sps


TIE_TOLERANCE = 1e-6
MAX_EXACT = 200_000  # relabelings enumerated by permutation_test; above, Monte Carlo
MAX_EXACT_PAIRS = 20  # pairs whose 2^n sign flips paired_permutation_test enumerates
DRAWS = 100_000  # Monte Carlo relabelings / sign flips, from a fixed seed
P_TOLERANCE = 1e-12  # |null| >= |observed| - this counts as "at least as extreme"


def tie_grouped(x, y):
    """x and y as float64, each run of values (over both samples, sorted) whose neighbours are
    within TIE_TOLERANCE replaced by the run's smallest: float32 noise cannot break a tie, even
    where rounding to a fixed decimal (or to a group's start) would split two equal values."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    both = np.concatenate([x.ravel(), y.ravel()])
    order = np.argsort(both, kind="stable")
    start = previous = None
    for i in order:
        if previous is None or not both[i] - previous <= TIE_TOLERANCE:  # a NaN starts a run
            start = both[i]
        previous = both[i]
        both[i] = start
    return both[:x.size].reshape(x.shape), both[x.size:].reshape(y.shape)


def trailing_mean(values, window):
    values = np.asarray(values, dtype=float)
    if window < 1:
        raise ValueError("window must be >= 1")
    # Direct means, not differences of a cumulative sum: a value must compare equal to itself
    # against a threshold (0.9 >= 0.9), which cumsum round-off would break.
    return np.array([np.mean(values[max(0, i + 1 - window):i + 1]) for i in range(len(values))])


def episodes_to_threshold(episodes, values, level, window=1):
    """First episode at which the trailing mean reaches `level`; None if it never does."""
    smooth = trailing_mean(values, window)
    hit = np.nonzero(smooth >= level)[0]
    return None if hit.size == 0 else int(np.asarray(episodes)[hit[0]])


def episodes_to_fraction_of_max(episodes, values, fraction=0.95, window=1):
    smooth = trailing_mean(values, window)
    if smooth.size == 0:
        return None
    return episodes_to_threshold(episodes, values, fraction * float(np.max(smooth)), window)


def area_under_curve(episodes, values):
    """Trapezoidal area / episode span: the curve's mean value over the run."""
    episodes = np.asarray(episodes, dtype=float)
    values = np.asarray(values, dtype=float)
    if episodes.size < 2 or episodes[-1] == episodes[0]:
        raise ValueError("need at least two evaluations at different episodes")
    area = np.sum((values[1:] + values[:-1]) * np.diff(episodes)) / 2.0
    return float(area / (episodes[-1] - episodes[0]))


def _after(episodes, perturbation_episode, until):
    after = episodes >= perturbation_episode
    if until is not None:
        after &= episodes < until
    return np.nonzero(after)[0]


def _trailing_after(episodes, values, perturbation_episode, window, until):
    """(index, trailing mean) for each evaluation from the perturbation until `until`, the mean
    formed from evaluations after it only."""
    after = _after(episodes, perturbation_episode, until)
    for k, i in enumerate(after):
        start = after[max(0, k + 1 - window)]
        yield i, float(np.mean(values[start:i + 1]))


def perturbation_response(episodes, values, perturbation_episode, window=1, tolerance=0.0,
                          until=None):
    """(level before, lowest trailing mean after, episodes to recover or None) of one curve
    (values without NaN), or None if no evaluation precedes or follows the perturbation. The
    level is the mean of the last `window` evaluations before it; recovery is the first trailing
    mean back at level - tolerance; the lowest is taken up to that evaluation (or the last one):
    the dip the recovery undoes. Evaluations from `until` on (a next perturbation) are not its."""
    episodes = np.asarray(episodes)
    values = np.asarray(values, dtype=float)
    before = np.nonzero(episodes < perturbation_episode)[0]
    if before.size == 0 or _after(episodes, perturbation_episode, until).size == 0:
        return None
    level = float(np.mean(values[before[-window:]]))
    lowest = np.inf
    for i, mean in _trailing_after(episodes, values, perturbation_episode, window, until):
        lowest = min(lowest, mean)
        if mean >= level - tolerance:
            return level, lowest, int(episodes[i] - perturbation_episode)
    return level, lowest, None


def recovery_episodes(episodes, values, perturbation_episode, window=1, tolerance=0.0):
    """Episodes after the perturbation until the trailing mean is back to the level before it;
    None if it never recovers (or nothing precedes the perturbation)."""
    response = perturbation_response(episodes, values, perturbation_episode, window, tolerance)
    return None if response is None else response[2]


def forgetting_events(competence, drop, window):
    """Indices of evaluations where competence is >= `drop` below the maximum of the previous
    `window` evaluations; consecutive such evaluations are one event (its first index)."""
    c = np.asarray(competence, dtype=float)
    events, inside = [], False
    for i in range(1, len(c)):
        peak = np.max(c[max(0, i - window):i])
        dropped = peak - c[i] >= drop
        if dropped and not inside:
            events.append(i)
        inside = dropped
    return events


def episodes_until_rise(episodes, p, index, rise):
    """Episodes from evaluation `index` until p exceeds its value there by >= `rise`."""
    p = np.asarray(p, dtype=float)
    for j in range(index + 1, len(p)):
        if p[j] - p[index] >= rise:
            return int(episodes[j] - episodes[index])
    return None


def sample_std(values):
    """The sample standard deviation of `values` (flattened): sqrt(sum((v - mean)^2) / (n - 1)),
    numpy's std with ddof=1, the estimate of the spread over seeds a "mean ± std" over a few seeds
    should print (the population std, ddof 0, understates it by sqrt((n - 1) / n): by 29 % with
    2 seeds). NaN for fewer than 2 values: one seed says nothing about the spread."""
    values = np.asarray(values, dtype=float).ravel()
    if values.size < 2:
        return float("nan")
    return float(np.std(values, ddof=1))


def mean_std(values):
    """(mean, sample std) of the values that are not None as floats (sample_std: ddof 1, NaN for
    a single value); (None, None) when there are none: a measure no seed has, e.g. a level never
    reached."""
    values = [v for v in values if v is not None]
    if not values:
        return None, None
    return float(np.mean(values)), sample_std(values)


def iqm(scores):
    """Interquartile mean of all scores (flattened)."""
    return float(sps.trim_mean(np.asarray(scores, dtype=float).ravel(), proportiontocut=0.25))


def stratified_bootstrap_ci(scores, statistic=iqm, reps=2000, confidence=0.95, seed=0):
    """scores: (runs, tasks) array. Returns (point, low, high): the statistic of the scores and
    the percentile interval over `reps` resamplings of the runs, independently per task."""
    scores = np.asarray(scores, dtype=float)
    if scores.ndim == 1:
        scores = scores[:, None]
    rng = np.random.default_rng(seed)
    runs, tasks = scores.shape
    samples = np.empty(reps)
    for r in range(reps):
        idx = rng.integers(0, runs, size=(runs, tasks))
        samples[r] = statistic(np.take_along_axis(scores, idx, axis=0))
    alpha = (1.0 - confidence) / 2.0
    return (float(statistic(scores)), float(np.quantile(samples, alpha)),
            float(np.quantile(samples, 1.0 - alpha)))


def _grouped_per_task(x, y):
    """(runs, tasks) float copies of x and y, ties (tie_grouped) grouped within each task."""
    x = np.array(x, dtype=float)  # copies: the ties are written into them
    y = np.array(y, dtype=float)
    if x.ndim == 1:
        x, y = x[:, None], y[:, None]
    for t in range(x.shape[1]):
        x[:, t], y[:, t] = tie_grouped(x[:, t], y[:, t])  # ties within a task only
    return x, y


def probability_of_improvement(x, y):
    """x: (runs_x, tasks), y: (runs_y, tasks). Mean over tasks of P(X > Y) + P(X = Y)/2."""
    x, y = _grouped_per_task(x, y)
    per_task = []
    for t in range(x.shape[1]):
        greater = (x[:, t][:, None] > y[:, t][None, :]).mean()
        equal = (x[:, t][:, None] == y[:, t][None, :]).mean()
        per_task.append(greater + 0.5 * equal)
    return float(np.mean(per_task))


def welch_t_test(x, y):
    """Two-sided Welch t-test: {t, p, n_x, n_y}; p is nan with fewer than 2 runs per side or when
    both sides are constant."""
    x, y = tie_grouped(x, y)
    # Both sides constant: t is 0/0 or x/0, and scipy's p of 0 would read as certainty.
    if len(x) < 2 or len(y) < 2 or (np.ptp(x) == 0 and np.ptp(y) == 0):
        return {"t": float("nan"), "p": float("nan"), "n_x": len(x), "n_y": len(y)}
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # near-constant samples: p stays valid
        result = sps.ttest_ind(x, y, equal_var=False)
    return {"t": float(result.statistic), "p": float(result.pvalue), "n_x": len(x), "n_y": len(y)}


def mann_whitney_u(x, y):
    """Two-sided Mann-Whitney U: {u, p, n_x, n_y} (exact p for small samples without ties)."""
    x, y = tie_grouped(x, y)
    if len(x) < 1 or len(y) < 1:
        return {"u": float("nan"), "p": float("nan"), "n_x": len(x), "n_y": len(y)}
    result = sps.mannwhitneyu(x, y, alternative="two-sided")
    return {"u": float(result.statistic), "p": float(result.pvalue), "n_x": len(x), "n_y": len(y)}


def _percentile(samples, point, confidence):
    """(point, low, high): the percentile interval of bootstrap samples."""
    alpha = (1.0 - confidence) / 2.0
    return (float(point), float(np.quantile(samples, alpha)),
            float(np.quantile(samples, 1.0 - alpha)))


def _extreme_fraction(null, observed, scale):
    """How many null statistics are at least as far from 0 as the observed one: |null| >=
    |observed| - P_TOLERANCE x max(1, scale), the tolerance relative for values above 1 (episode
    counts) so that a relabeling equal to the observed one up to round-off is counted."""
    return int(np.sum(np.abs(null) >= abs(observed) - P_TOLERANCE * max(1.0, scale)))


def permutation_test(x, y, max_exact=MAX_EXACT, draws=DRAWS, seed=0):
    """Two-sided permutation test of the difference of means, mean(x) - mean(y).

    Under the null hypothesis the n_x + n_y scores are exchangeable between the samples: the test
    statistic is recomputed for every relabeling (every choice of which n_x of the pooled scores
    are called x), and p is the fraction of relabelings whose |difference of means| is at least
    the observed one (within P_TOLERANCE; the observed labelling is one of them, so p > 0). Exact
    over all C(n_x + n_y, n_x) relabelings when that is <= max_exact; otherwise `draws` random
    relabelings from a fixed seed, p = (1 + at least as extreme) / (1 + draws). Ties need no
    special treatment (they are simply relabeled with the rest); scores equal within
    TIE_TOLERANCE are made equal first (tie_grouped). Returns {diff, p, method ("exact",
    "monte-carlo" or "none" when a sample is empty), relabelings, n_x, n_y}."""
    x, y = (v.ravel() for v in tie_grouped(x, y))
    n, m = x.size, y.size
    result = {"diff": float("nan"), "p": float("nan"), "method": "none", "relabelings": 0,
              "n_x": n, "n_y": m}
    if n == 0 or m == 0:
        return result
    pooled = np.concatenate([x, y])
    total, scale = pooled.sum(), float(np.max(np.abs(pooled)))
    result["diff"] = float(np.mean(x) - np.mean(y))
    count = comb(n + m, n)
    if count <= max_exact:
        k = min(n, m)  # enumerate the smaller sample's index sets (lexicographic order)
        idx = np.fromiter(chain.from_iterable(combinations(range(n + m), k)), dtype=np.intp,
                          count=count * k).reshape(count, k)
        sums = pooled[idx].sum(axis=1)
        sum_x = sums if k == n else total - sums
        null = sum_x / n - (total - sum_x) / m
        observed = null[0] if k == n else null[-1]  # x = the first n, y = the last m scores
        result.update(p=_extreme_fraction(null, observed, scale) / count, method="exact",
                      relabelings=count)
        return result
    rng = np.random.default_rng(seed)
    observed = pooled[:n].sum() / n - pooled[n:].sum() / m
    extreme = 0
    for start in range(0, draws, 10_000):
        relabeled = rng.permuted(np.tile(pooled, (min(10_000, draws - start), 1)), axis=1)
        null = relabeled[:, :n].sum(axis=1) / n - relabeled[:, n:].sum(axis=1) / m
        extreme += _extreme_fraction(null, observed, scale)
    result.update(p=(1 + extreme) / (1 + draws), method="monte-carlo", relabelings=draws)
    return result


def _sign_flips(d, max_exact_pairs, draws, seed):
    """(p, method, flips) of the two-sided sign-flip test of mean(d) = 0."""
    n = d.size
    scale = float(np.max(np.abs(d)))
    if n <= max_exact_pairs:
        sums = np.zeros(1)
        for v in d:  # every sign pattern; index 0 is all +, the observed one
            sums = np.concatenate([sums + v, sums - v])
        null = sums / n
        return _extreme_fraction(null, null[0], scale) / null.size, "exact", null.size
    rng = np.random.default_rng(seed)
    extreme = 0
    for start in range(0, draws, 10_000):
        signs = rng.choice([-1.0, 1.0], size=(min(10_000, draws - start), n))
        extreme += _extreme_fraction((signs * d).sum(axis=1) / n, d.sum() / n, scale)
    return (1 + extreme) / (1 + draws), "monte-carlo", draws


def _paired(x, y):
    x, y = (v.ravel() for v in tie_grouped(x, y))
    if x.size != y.size:
        raise ValueError(f"paired samples differ in length ({x.size} vs {y.size})")
    return x, y


def paired_permutation_test(x, y, max_exact_pairs=MAX_EXACT_PAIRS, draws=DRAWS, seed=0):
    """Two-sided sign-flip (paired permutation) test of the mean paired difference.

    x[i] and y[i] are one pair (here: the same seed, which names every random stream, run by two
    methods). Under the null hypothesis each difference d_i = x_i - y_i is as likely to have
    either sign: p is the fraction of the 2^n sign patterns whose |mean| is at least the observed
    |mean(d)| (within P_TOLERANCE, the observed pattern included). Exact for n <= max_exact_pairs,
    else `draws` random patterns from a fixed seed (p = (1 + extreme) / (1 + draws)). Zero
    differences flip to themselves: they count as pairs (n) but cannot move the statistic.
    Scores equal within TIE_TOLERANCE are made equal first. Returns {mean_difference, p, method
    ("exact", "monte-carlo" or "none" without pairs), flips, n}."""
    x, y = _paired(x, y)
    d = x - y
    result = {"mean_difference": float("nan"), "p": float("nan"), "method": "none", "flips": 0,
              "n": int(d.size)}
    if d.size == 0:
        return result
    p, method, flips = _sign_flips(d, max_exact_pairs, draws, seed)
    result.update(mean_difference=float(np.mean(d)), p=float(p), method=method, flips=flips)
    return result


def wilcoxon_signed_rank(x, y, max_exact_pairs=MAX_EXACT_PAIRS):
    """Two-sided Wilcoxon signed-rank test of paired samples: {statistic, p, method, n,
    n_nonzero}; the statistic is min(W+, W-), the smaller sum of the ranks of |x_i - y_i| by
    sign, as scipy's.

    Zero differences are dropped before ranking (Wilcoxon's own rule, scipy's
    zero_method="wilcox"; "zsplit" gives half-integer rank sums, for which no exact distribution
    is tabulated). Then, with n_nonzero the pairs left:
      no ties among the |differences| (within TIE_TOLERANCE), n_nonzero <= 50: scipy's exact
        distribution (method="exact");
      ties, n_nonzero <= max_exact_pairs: the exact conditional distribution given the midranks,
        from all 2^n_nonzero sign patterns (scipy 1.10's "exact" would truncate a midrank sum and
        fall back to the normal approximation for zeros);
      otherwise scipy's normal approximation with its tie correction (method="approx").
    No non-zero difference: p is NaN (nothing to rank)."""
    x, y = _paired(x, y)
    d = x - y
    d = d[d != 0]
    result = {"statistic": float("nan"), "p": float("nan"), "method": "none", "n": int(x.size),
              "n_nonzero": int(d.size)}
    if d.size == 0:
        return result
    magnitude, _ = tie_grouped(np.abs(d), np.empty(0))
    d = np.sign(d) * magnitude  # |d| equal within TIE_TOLERANCE are one tie
    tied = np.unique(magnitude).size < magnitude.size
    if not tied and d.size <= 50:
        r = sps.wilcoxon(d, zero_method="wilcox", method="exact")
        result.update(statistic=float(r.statistic), p=float(r.pvalue), method="exact")
    elif d.size <= max_exact_pairs:
        ranks = sps.rankdata(magnitude)
        signed = np.sign(d) * ranks
        p, _, _ = _sign_flips(signed, max_exact_pairs, DRAWS, 0)
        result.update(statistic=float(min(ranks[d > 0].sum(), ranks[d < 0].sum())), p=float(p),
                      method="exact (midranks)")
    else:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # "too small for the approximation"
            r = sps.wilcoxon(d, zero_method="wilcox", method="approx")
        result.update(statistic=float(r.statistic), p=float(r.pvalue), method="approx")
    return result


def holm(pvalues):
    """Holm-Bonferroni adjusted p-values of one family, in the input order (numpy array).

    The m p-values that are not NaN are sorted, p_(1) <= ... <= p_(m); the adjusted p_(i) is
    max over j <= i of min(1, (m - j + 1) p_(j)): monotone in the raw p, capped at 1, and a
    hypothesis is rejected at level alpha by Holm's step-down procedure exactly when its adjusted
    p <= alpha. NaN (a comparison without a test) passes through and is not counted in m."""
    p = np.asarray(pvalues, dtype=float).ravel()
    adjusted = np.full(p.shape, np.nan)
    valid = np.nonzero(~np.isnan(p))[0]
    m = valid.size
    running = 0.0
    for rank, i in enumerate(valid[np.argsort(p[valid], kind="stable")]):
        running = max(running, min(1.0, (m - rank) * p[i]))
        adjusted[i] = running
    return adjusted


def bootstrap_ci_difference(x, y, reps=10_000, seed=0, confidence=0.95):
    """(point, low, high): mean(x) - mean(y) and its percentile bootstrap CI. Each resampling
    draws len(x) of x's scores and, independently, len(y) of y's, with replacement (stratified
    by method: each method keeps its seed count). (nan, nan, nan) when a sample is empty."""
    x = np.asarray(x, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    if x.size == 0 or y.size == 0:
        return float("nan"), float("nan"), float("nan")
    rng = np.random.default_rng(seed)
    bx = x[rng.integers(0, x.size, size=(reps, x.size))].mean(axis=1)
    by = y[rng.integers(0, y.size, size=(reps, y.size))].mean(axis=1)
    return _percentile(bx - by, np.mean(x) - np.mean(y), confidence)


def probability_of_improvement_ci(x, y, reps=10_000, seed=0, confidence=0.95):
    """(point, low, high): probability_of_improvement(x, y) (rliable's P(X > Y) + P(X = Y)/2 per
    task, averaged over tasks; x: (runs_x, tasks), y: (runs_y, tasks), or 1-D for one task) and
    its percentile CI from rliable's stratified bootstrap: in each resampling each method's runs
    are redrawn with replacement, independently per task."""
    point = probability_of_improvement(x, y)
    x, y = _grouped_per_task(x, y)  # resampling makes no new values: grouping once is the same
    rng = np.random.default_rng(seed)
    samples = np.zeros(reps)
    for t in range(x.shape[1]):
        xs = x[rng.integers(0, x.shape[0], size=(reps, x.shape[0])), t]
        ys = y[rng.integers(0, y.shape[0], size=(reps, y.shape[0])), t]
        samples += ((xs[:, :, None] > ys[:, None, :]).mean(axis=(1, 2))
                    + 0.5 * (xs[:, :, None] == ys[:, None, :]).mean(axis=(1, 2)))
    return _percentile(samples / x.shape[1], point, confidence)


def _resampled_runs(scores, reps, rng, chunk):
    """Batches of (batch, runs, tasks) resamplings of the runs, independently per task (the
    same random stream as stratified_bootstrap_ci's one draw per resampling)."""
    runs, tasks = scores.shape
    for start in range(0, reps, chunk):
        idx = rng.integers(0, runs, size=(min(chunk, reps - start), runs, tasks))
        yield scores[idx, np.arange(tasks)]


def _runs_by_tasks(scores):
    scores = np.asarray(scores, dtype=float)
    return scores[:, None] if scores.ndim == 1 else scores


def iqm_ci_over_runs_and_tasks(scores, reps=10_000, seed=0, confidence=0.95):
    """(point, low, high): rliable's IQM of all runs x tasks scores (scores: (runs, tasks), here
    seeds x achievable modules; the interquartile mean of the pooled scores, iqm) and its
    percentile CI from rliable's stratified bootstrap: each resampling redraws the runs with
    replacement independently within each task. The same numbers as stratified_bootstrap_ci(
    scores, iqm, reps, confidence, seed), vectorised."""
    scores = _runs_by_tasks(scores)
    rng = np.random.default_rng(seed)
    samples = np.concatenate([
        sps.trim_mean(batch.reshape(batch.shape[0], -1), proportiontocut=0.25, axis=1)
        for batch in _resampled_runs(scores, reps, rng, 1000)])
    return _percentile(samples, iqm(scores), confidence)


def performance_profile(scores_by_method, thresholds, reps=2000, seed=0, confidence=0.95):
    """rliable's score distributions (performance profiles): for each method (scores: (runs,
    tasks), here seeds x achievable modules) and threshold tau, the fraction of its run x task
    scores above tau, with pointwise percentile CI bands from the stratified bootstrap (runs
    redrawn per task; the same `seed` for every method, so a method's band does not depend on
    which others are drawn). A score within TIE_TOLERANCE of tau is not above it (float32
    storage: 0.3 is stored as 0.30000001). Returns {method: {"thresholds", "profile", "low",
    "high", "scores" (runs x tasks)}}, arrays over the thresholds."""
    thresholds = np.asarray(thresholds, dtype=float).ravel()
    alpha = (1.0 - confidence) / 2.0
    profiles = {}
    for method, scores in scores_by_method.items():
        scores = _runs_by_tasks(scores)
        above = lambda s: (s[..., None] > thresholds + TIE_TOLERANCE).mean(axis=(-3, -2))
        rng = np.random.default_rng(seed)
        samples = np.concatenate([above(b) for b in _resampled_runs(scores, reps, rng, 200)])
        profiles[method] = {"thresholds": thresholds, "profile": above(scores),
                            "low": np.quantile(samples, alpha, axis=0),
                            "high": np.quantile(samples, 1.0 - alpha, axis=0),
                            "scores": scores.size}
    return profiles
