"""
The field's statistics for few runs per task (Agarwal et al., "Deep RL at the edge of the statistical precipice",
NeurIPS 2021), computed by their library, rliable: the interquartile mean (IQM) over runs x tasks and the probability
of improvement, each with a 95% stratified-bootstrap interval (runs resampled within each task, so that every
resample keeps every task), and performance profiles. The bootstrap's replications and seed are fixed: a report made
twice from the same job files is the same, figures included.
"""

import contextlib
from collections.abc import Callable, Iterator

import numpy as np
from rliable import library as rly
from rliable import metrics

BOOTSTRAP_REPS = 2000
BOOTSTRAP_SEED = 0
CONFIDENCE = 0.95


@contextlib.contextmanager
def _seeded() -> Iterator[None]:
    """numpy's global generator seeded with ``BOOTSTRAP_SEED`` inside, as it was outside."""
    # rliable's bootstraps draw their indices from np.random itself (its random_state reaches arch, which draws none).
    state = np.random.get_state()
    np.random.seed(BOOTSTRAP_SEED)
    try:
        yield
    finally:
        np.random.set_state(state)


# (statistic, replications, each array's shape and bytes) -> its estimate: README and RESULTS.md read the same aggregates.
_INTERVALS: dict[tuple, tuple[float, float, float]] = {}


def _interval(statistic: Callable[..., float], *scores: np.ndarray) -> tuple[float, float, float]:
    """rliable's point estimate of ``statistic`` on ``scores`` (each ``(runs, tasks)``) and its bootstrap interval."""
    key = (statistic.__qualname__, BOOTSTRAP_REPS, *((score.shape, score.tobytes()) for score in scores))
    if key not in _INTERVALS:
        data = {"scores": scores[0] if len(scores) == 1 else list(scores)}  # a list: each array resampled on its own
        with _seeded():  # seeded per call: an interval does not depend on which ones were bootstrapped before it
            points, intervals = rly.get_interval_estimates(
                data,
                lambda *resampled: np.array([statistic(*resampled)]),
                reps=BOOTSTRAP_REPS,
                confidence_interval_size=CONFIDENCE,
            )
        point, (low, high) = float(points["scores"][0]), intervals["scores"][:, 0]
        _INTERVALS[key] = (point, float(low), float(high))
    return _INTERVALS[key]


def iqm(scores: np.ndarray) -> float:
    """:return: rliable's IQM (the mean of the middle half) of ``scores``, shape ``(runs, tasks)``, over runs x tasks"""
    return float(metrics.aggregate_iqm(_matrix(scores)))


def iqm_interval(scores: np.ndarray) -> tuple[float, float, float]:
    """
    :param scores: one row's scores, shape ``(runs, tasks)``
    :return: rliable's IQM over runs x tasks (the mean of the middle half) and its 95% stratified-bootstrap interval,
        ``(iqm, low, high)``
    """
    return _interval(metrics.aggregate_iqm, _matrix(scores))


def improvement_interval(ours: np.ndarray, theirs: np.ndarray) -> tuple[float, float, float]:
    """
    :param ours: our row's scores, shape ``(runs, tasks)``
    :param theirs: the other row's, shape ``(other runs, tasks)``, the same tasks in the same order
    :return: rliable's probability of improvement (P(a run of ours ends above a run of theirs on the same task, ties
        half), averaged over the tasks) and its 95% interval, each row's runs resampled within each task on their own
    """
    ours, theirs = _matrix(ours), _matrix(theirs)
    if ours.shape[1] != theirs.shape[1]:
        raise ValueError(f"probability of improvement over different tasks: {ours.shape[1]} against {theirs.shape[1]}")
    return _interval(metrics.probability_of_improvement, ours, theirs)


def probability_of_improvement(ours: np.ndarray, theirs: np.ndarray) -> float:
    """
    :param ours: one score per run of ours on one task
    :param theirs: one score per run of theirs on the task
    :return: rliable's probability of improvement on one task: P(X > Y) for a run X of ours and Y of theirs, ties half
    """
    ours, theirs = np.asarray(ours, dtype=float).reshape(-1, 1), np.asarray(theirs, dtype=float).reshape(-1, 1)
    if not ours.size or not theirs.size:
        raise ValueError("probability of improvement needs at least one run on each side")
    return float(metrics.probability_of_improvement(ours, theirs))


def performance_profiles(
    scores: dict[str, np.ndarray], taus: np.ndarray
) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """
    :param scores: row -> its scores, shape ``(runs, tasks)``
    :param taus: the thresholds
    :return: row -> the fraction of its runs (over every task) scoring above each threshold, and row -> the 95%
        stratified-bootstrap interval of that fraction, shape ``(2, len(taus))``
    """
    profiles, intervals = {}, {}
    for row, row_scores in scores.items():
        with _seeded():
            point, interval = rly.get_interval_estimates(
                {row: _matrix(row_scores)},
                lambda resampled: rly.score_distributions(resampled, taus),
                reps=BOOTSTRAP_REPS,
                confidence_interval_size=CONFIDENCE,
            )
        profiles[row], intervals[row] = point[row], interval[row]
    return profiles, intervals


def _matrix(scores: np.ndarray) -> np.ndarray:
    scores = np.asarray(scores, dtype=float)
    if scores.ndim != 2 or not scores.size:
        raise ValueError(f"scores must be a non-empty (runs, tasks) matrix, got shape {scores.shape}")
    return scores
