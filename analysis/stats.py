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
  probability_of_improvement   P(X > Y) + P(X = Y)/2 per task, averaged over tasks
Tests between two methods (seed counts are returned, so a 2-seed claim is visibly weak):
  welch_t_test, mann_whitney_u
The across-seed tests compare scores grouped within TIE_TOLERANCE: successes are stored in
float32, so two seeds whose final success is the same fraction of evaluation episodes (e.g.
0.725 / 3 from 0.225 + 0.25 + 0.25 and from 0.2 + 0.275 + 0.25) differ in the 8th digit, and a
rank test would otherwise order what is a tie.
"""
import warnings

import numpy as np
from scipy import stats as sps


TIE_TOLERANCE = 1e-6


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


def probability_of_improvement(x, y):
    """x: (runs_x, tasks), y: (runs_y, tasks). Mean over tasks of P(X > Y) + P(X = Y)/2."""
    x = np.array(x, dtype=float)  # copies: the ties are written into them
    y = np.array(y, dtype=float)
    if x.ndim == 1:
        x, y = x[:, None], y[:, None]
    per_task = []
    for t in range(x.shape[1]):
        x[:, t], y[:, t] = tie_grouped(x[:, t], y[:, t])  # ties within a task only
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
