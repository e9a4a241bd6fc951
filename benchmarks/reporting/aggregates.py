"""
The statistics of the report, on the evaluation curves of job files (``record["returns"]``: one list of episode returns
per evaluation).

The interquartile mean (IQM) with a percentile-bootstrap confidence interval over runs and the probability of
improvement are those of Agarwal et al., "Deep RL at the edge of the statistical precipice" (NeurIPS 2021); rliable
implements the same, but its dependency ``arch`` fails to import with pandas 3.
"""

from collections.abc import Callable

import numpy as np
from scipy.stats import trim_mean

Records = dict[str, dict[str, list[dict]]]  # row -> env -> finished runs
# How many of a run's last evaluations ``late_return`` averages (less noisy than the final one for choosing).
LAST = 5


def final_return(record: dict) -> float:
    """The mean return of a run's last evaluation."""
    return float(np.mean(record["returns"][-1]))


def final_returns(records: list[dict]) -> np.ndarray:
    """
    :param records: the job files of one algorithm in one study
    :return: each run's final return: the mean over the episodes of its last evaluation, shape ``(runs,)``
    """
    return np.array([final_return(r) for r in records])


def late_return(record: dict, last: int = LAST) -> float:
    """The mean return of a run's last ``last`` evaluations (less noisy than the final one for choosing)."""
    return float(np.mean([np.mean(returns) for returns in record["returns"][-last:]]))


def best_evaluation(record: dict) -> float:
    """
    The best of a run's deterministic evaluations (the maximum over evaluations of the mean return): what the
    memory studies called MMER before they read POPGym's (``popgym_mmer``). The maximum of many noisy means favours
    a noisy row, so it is shown only for studies whose jobs lack the training episodes, labelled as the former metric.
    """
    return float(max(np.mean(returns) for returns in record["returns"]))


# POPGym's MMER bins the training episodes by the 10k-step interval in which they end.
POPGYM_INTERVAL = 10_000


def popgym_mmer(record: dict) -> float:
    """
    POPGym's MMER of one run (its baselines' and the FFM paper's): the maximum over the run of the mean return of the
    training episodes (sampled actions) that ended in each 10k-step interval. POPGym's returns lie in [-1, 1]
    already, so nothing is normalised.

    :param record: a job file: ``training_returns``, one mean per evaluation interval of ``eval_freq`` steps, None
        where no episode ended in it (``benchmarks/learning.py``'s ``training_episode_returns``)
    :return: the MMER
    :raises ValueError: saying what is wrong, if the job recorded no training returns, its intervals are not 10k
        steps, or no training episode ended in any interval
    """
    job = f"job {record.get('algo')} on {record.get('env')}, seed {record.get('seed')}"
    training = record.get("training_returns")
    if not training:
        raise ValueError(f"{job} recorded no training returns (it ran before learning.py recorded them): no POPGym MMER")
    if record["eval_freq"] != POPGYM_INTERVAL:
        raise ValueError(
            f"{job} recorded its training returns per {record['eval_freq']} steps; POPGym's MMER takes the mean over "
            f"each {POPGYM_INTERVAL} steps"
        )
    means = [mean for mean in training if mean is not None]  # None: no episode ended in that interval
    if not means:
        raise ValueError(f"{job}: no training episode ended in any interval")
    return float(max(means))


def stands_still(record: dict, episode_length: int, low: float, high: float) -> bool:
    """
    Whether a run stood still: over the last half of its evaluations, the median evaluation's episodes ran the full
    ``episode_length`` steps and its mean return lay in ``[low, high]`` (on Hopper-v5 the healthy reward of 1 a step,
    earned by not falling and not moving: return ≈ 1000 in 1000 steps).

    :param record: a job file (``returns`` and ``episode_lengths``: one list per evaluation)
    :param episode_length: the task's time limit
    :param low: the lowest mean return of a run standing still
    :param high: the highest
    """
    half = len(record["returns"]) // 2
    lengths = [np.mean(lengths) for lengths in record["episode_lengths"][half:]]
    returns = [np.mean(returns) for returns in record["returns"][half:]]
    return bool(np.median(lengths) >= episode_length and low <= np.median(returns) <= high)


def iqm(scores: np.ndarray) -> float:
    """The interquartile mean: the mean of the middle half of all scores (25% trimmed from each end)."""
    return float(trim_mean(np.asarray(scores, dtype=float).reshape(-1), 0.25))


def bootstrap_ci(
    scores: np.ndarray,
    statistic: Callable[[np.ndarray], np.ndarray],
    reps: int = 2000,
    seed: int = 0,
    level: float = 0.95,
) -> tuple[float, float]:
    """
    A percentile-bootstrap interval of ``statistic``, resampling runs (the first axis of ``scores``) with replacement.

    :param scores: shape ``(runs, ...)``
    :param statistic: maps a batch of resamples, shape ``(reps, runs * ...)``, to one value per resample
    :param reps: bootstrap resamples
    :param seed: seed of the resampling
    :param level: coverage of the interval
    :return: ``(low, high)``
    """
    scores = np.asarray(scores, dtype=float)
    rng = np.random.default_rng(seed)
    runs = rng.integers(0, len(scores), (reps, len(scores)))
    resampled = statistic(scores[runs].reshape(reps, -1))
    tail = round(50 * (1 - level), 10)  # 2.5 for 95%, without 1 - 0.95's rounding error
    low, high = np.percentile(resampled, [tail, 100 - tail])
    return float(low), float(high)


def iqm_with_ci(scores: np.ndarray, reps: int = 2000, seed: int = 0) -> tuple[float, float, float]:
    """
    Interquartile mean of all scores (runs x episodes) and a 95% percentile-bootstrap interval, resampling runs.

    :param scores: final evaluation returns, shape ``(runs, episodes)``
    :param reps: bootstrap resamples
    :param seed: seed of the resampling
    :return: ``(iqm, low, high)``
    """
    # All resamples in one call: scipy's trim_mean costs milliseconds per call, reps calls per row dominated the report.
    low, high = bootstrap_ci(scores, lambda batch: trim_mean(batch, 0.25, axis=1), reps=reps, seed=seed)
    return iqm(scores), low, high


def probability_of_improvement(ours: np.ndarray, theirs: np.ndarray) -> float:
    """
    P(X > Y) for a run X of ours and a run Y of theirs drawn at random, ties counting one half: the Mann-Whitney U
    statistic over all pairs, divided by their number (Agarwal et al.'s probability of improvement on one task).

    :param ours: one score per run
    :param theirs: one score per run
    :return: a probability in [0, 1]; 0.5 when neither is ahead
    """
    ours, theirs = np.asarray(ours, dtype=float).reshape(-1, 1), np.asarray(theirs, dtype=float).reshape(1, -1)
    if not ours.size or not theirs.size:
        raise ValueError("probability of improvement needs at least one run on each side")
    return float(np.mean((ours > theirs) + 0.5 * (ours == theirs)))


def fullest_seeds(by_algo: dict[str, list[dict]]) -> set[int]:
    """
    :param by_algo: algo -> finished runs on one task
    :return: the seeds of the row with the most finished seeds (empty without runs)
    """
    return max(({r["seed"] for r in runs} for runs in by_algo.values()), key=len, default=set())


def complete_rows(by_algo: dict[str, list[dict]]) -> set[str]:
    """
    The rows of one task that have every seed the task's fullest row has: only they are compared (wins, ties,
    losses, normalised mean), so that a comparison is always over the same seeds.

    :param by_algo: algo -> finished runs on one task
    :return: the algorithms whose seeds include every seed of the fullest row
    """
    fullest = fullest_seeds(by_algo)
    return {algo for algo, runs in by_algo.items() if {r["seed"] for r in runs} >= fullest}


def normalised_means(medians: dict[str, dict[str, float]], popgym_envs: list[str], rows: list[str]) -> dict[str, float]:
    """
    POPGym's normalised mean of each row: the mean over the POPGym tasks of its median MMER, for the rows compared on
    every task (their returns already lie on POPGym's normalised scale, about [-1, 1]).

    :param medians: env -> algo -> median MMER, compared rows only (``complete_rows``)
    :param popgym_envs: the POPGym tasks
    :param rows: the memory study's rows
    :return: algo -> normalised mean, only for rows with a compared median on every POPGym task
    """
    return {
        algo: float(np.mean([medians[env][algo] for env in popgym_envs]))
        for algo in rows
        if popgym_envs and all(algo in medians.get(env, {}) for env in popgym_envs)
    }


def choose_configuration(scores: dict[str, float], shipped: str = "ais_ppo", margin: float = 0.05) -> tuple[str, str]:
    """
    The selection rule: the best-scoring configuration if it beats the shipped one by more than ``margin``, else the
    shipped one.

    :param scores: configuration -> score (higher is better); must contain ``shipped``
    :param shipped: the configuration that is kept unless another one beats it clearly
    :param margin: how much better a change must be
    :return: the chosen configuration and a sentence saying why
    """
    if shipped not in scores:
        raise ValueError(f"the shipped configuration {shipped!r} has no score (scores: {sorted(scores)})")
    best = max(scores, key=scores.__getitem__)
    gain = scores[best] - scores[shipped]
    if best != shipped and gain > margin:
        return best, f"`{best}` beats the entry as it was by {gain:.3f} (> {margin})"
    return shipped, f"no change beats the entry as it was by more than {margin} (best: `{best}`, {gain:+.3f})"


def runs_on(records: Records, row: str, env: str, seeds: tuple[int, ...] | None) -> list[dict]:
    # A row's runs on a task, only those of the declared seeds where there are declared seeds.
    return [r for r in records[row][env] if seeds is None or r["seed"] in seeds]


def stratified_iqm_ci(scores: list[np.ndarray], reps: int = 2000, seed: int = 0) -> tuple[float, float, float]:
    """
    IQM of all runs of all tasks and a 95% bootstrap interval that resamples runs within each task (rliable's
    stratified bootstrap), so that every resample keeps every task.

    :param scores: one array of per-run scores per task
    :param reps: bootstrap resamples
    :param seed: seed of the resampling
    :return: ``(iqm, low, high)``
    """
    rng = np.random.default_rng(seed)
    resampled = np.concatenate([task[rng.integers(0, len(task), (reps, len(task)))] for task in scores], axis=1)
    low, high = np.percentile(trim_mean(resampled, 0.25, axis=1), [2.5, 97.5])
    return iqm(np.concatenate(scores)), float(low), float(high)


def aggregate_scores(
    settings: dict, records: Records, envs: list[str], seeds: tuple[int, ...] | None = None
) -> tuple[list[str], list[str], dict[str, tuple[float, float, float, float | None]]]:
    """
    The ``aggregate`` reading's numbers: per row the IQM of final returns normalised by the reference row's median on
    each task, its 95% stratified-bootstrap interval, and the probability that a run of ``ours`` ends above one of the
    row on the same task (ties half), averaged over the tasks.

    :param settings: the declaration's ``aggregate`` (``ours``, ``against``, ``normalise_by``)
    :param records: row -> env -> job records
    :param envs: the study's tasks
    :param seeds: the study's declared seeds: a task enters once every row and the reference have all of them (and
        only those runs count; an interval over fewer runs than declared would claim what one seed cannot say).
        None: once they have the same seeds
    :return: the tasks aggregated, the complete tasks left out because the reference's median is not above 0, and
        row -> (IQM, interval's low, interval's high, probability of improvement; None for ``ours``), ``ours`` first
        (empty while no task is complete)
    """
    ours, against, reference = settings["ours"], list(settings["against"]), settings["normalise_by"]
    rows = [ours, *[row for row in against if row != ours]]
    tasks, non_positive = [], []
    # Sorted: the stratified bootstrap's draws then do not depend on the caller's task order (README and RESULTS.md).
    for env in sorted(envs):
        have = [{r["seed"] for r in records.get(row, {}).get(env, [])} for row in {*rows, reference}]
        if seeds is not None and not all(set(seeds) <= row_seeds for row_seeds in have):
            continue
        if seeds is None and not (all(have) and all(row_seeds == have[0] for row_seeds in have)):
            continue
        # Normalising divides by the reference's median: a ratio to a median at or below 0 means nothing.
        if np.median([final_return(r) for r in runs_on(records, reference, env, seeds)]) <= 0:
            non_positive.append(env)
        else:
            tasks.append(env)
    scale = {env: float(np.median([final_return(r) for r in runs_on(records, reference, env, seeds)])) for env in tasks}

    def scores(row: str) -> list[np.ndarray]:
        return [np.array([final_return(r) for r in runs_on(records, row, env, seeds)]) / scale[env] for env in tasks]

    by_row: dict[str, tuple[float, float, float, float | None]] = {}
    ours_scores = scores(ours) if tasks else []
    for row in rows if tasks else []:
        improvement = (
            None
            if row == ours
            else float(np.mean([probability_of_improvement(a, b) for a, b in zip(ours_scores, scores(row))]))
        )
        by_row[row] = (*stratified_iqm_ci(scores(row)), improvement)
    return tasks, non_positive, by_row
