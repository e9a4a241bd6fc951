"""
The scores of one run (on the evaluation curves of job files, ``record["returns"]``: one list of episode returns per
evaluation, and on the training episodes, ``record["training_returns"]``), which rows are compared, and the selection
rule. The statistics over runs and tasks (IQM, probability of improvement, their intervals) are rliable's:
``field_statistics``.
"""

import numpy as np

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


def training_means(record: dict) -> list[float]:
    """
    The mean return of the training episodes (sampled actions) that ended in each 10k-step interval of a run, POPGym's
    bins, in order; intervals in which no episode ended are left out.

    :param record: a job file: ``training_returns``, one mean per evaluation interval of ``eval_freq`` steps, None
        where no episode ended in it (``benchmarks/learning.py``'s ``training_episode_returns``)
    :return: the intervals' means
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
    return means


def popgym_mmer(record: dict) -> float:
    """
    POPGym's MMER of one run (its baselines' and the FFM paper's): the maximum over the run of the mean return of the
    training episodes (sampled actions) that ended in each 10k-step interval (``training_means``). POPGym's returns lie
    in [-1, 1] already, so nothing is normalised.

    :param record: a job file with ``training_returns``
    :return: the MMER
    """
    return float(max(training_means(record)))


def late_training_return(record: dict, last: int = LAST) -> float:
    """
    The mean of the last ``last`` interval means of a run's training episodes (``training_means``): the episodes of
    POPGym's MMER without its maximum over the run, which favours a row whose interval means are noisy.

    :param record: a job file with ``training_returns``
    :param last: how many of the last intervals (with an episode) to average
    :return: the mean
    """
    return float(np.mean(training_means(record)[-last:]))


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
