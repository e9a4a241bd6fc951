"""
A study's aggregate over its tasks (``report: aggregate``): per row the IQM of its normalised scores over tasks x
seeds and the probability that ``ours`` improves on it, each with rliable's stratified-bootstrap interval
(``field_statistics``), and the rows' performance profiles (a figure).

A score s of a run on a task is normalised by the declared ``normalise_by`` row's median m there: with
``random_scores`` (``benchmarks/random_scores.py``'s file: the uniform random policy's mean return r) as
(s − r) / (m − r), so that 0 is the random policy and 1 the row's median (MuJoCo); without, as s / m. A study that
names no ``normalise_by`` aggregates its scores as they are (POPGym's returns lie in [-1, 1] already).
"""

import json
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np

from .aggregates import Records, final_return, late_return, late_training_return, popgym_mmer, runs_on
from . import field_statistics
from .field_statistics import improvement_interval, iqm_interval, performance_profiles
from .figures import panels, save
from .records import COLORS, HERE, label
from .rules import has_every_seed

# The score of a run that ``aggregate: {score: ...}`` (or one of its ``checks``) names (default: final), and its words.
SCORES = {"final": final_return, "late": late_return, "popgym_mmer": popgym_mmer, "late_training": late_training_return}
SCORE_WORDS = {
    "final": "final returns",
    "late": "means of the last evaluations",
    "popgym_mmer": "POPGym's MMERs",
    "late_training": "means of the training episodes' last intervals",
}


def score_function(name: str) -> Callable[[dict], float]:
    """
    :param name: a score's name in a declaration's ``aggregate``
    :return: the score of a run
    :raises ValueError: naming the known scores, for another name
    """
    if name not in SCORES:
        raise ValueError(f"report: aggregate: score {name!r} is not one of {', '.join(SCORES)}")
    return SCORES[name]


Interval = tuple[float, float, float]  # (estimate, low, high)


class Aggregate(NamedTuple):
    """
    :param tasks: the tasks of the IQM (every row and the reference with every declared seed there), sorted
    :param left_out: complete tasks left out of the IQM, where the reference's median is not above the random
        policy's (or 0): no scale
    :param iqm: row -> its IQM with interval, ``ours`` first
    :param improvement: row -> P(``ours`` scores above it) with interval (not for ``ours``), over every complete task
        (``tasks`` and ``left_out``: the probability needs no scale, and is the same on normalised scores)
    :param scores: row -> its normalised scores, shape ``(runs, tasks)``
    """

    tasks: list[str]
    left_out: list[str]
    iqm: dict[str, Interval]
    improvement: dict[str, Interval]
    scores: dict[str, np.ndarray]

    @property
    def compared(self) -> list[str]:
        """The tasks of the probability of improvement: every complete task, sorted."""
        return sorted([*self.tasks, *self.left_out])


def read_random_scores(path: str | Path) -> tuple[dict[str, float], str]:
    """
    :param path: ``benchmarks/random_scores.py``'s file, relative to the repository root
    :return: env -> the uniform random policy's mean return, and the command that measured them
    """
    data = json.loads((HERE.parent / path).read_text())
    return {env: score["mean"] for env, score in data["scores"].items()}, data["command"]


def score_matrix(
    records: Records, row: str | Mapping[str, str], envs: Sequence[str], seeds: Sequence[int] | None, score: Callable
) -> np.ndarray:
    """
    :param records: row -> env -> job records
    :param row: the row, or the row on each task (a compared "row" may be another study row on another task)
    :param envs: the tasks, in the columns' order
    :param seeds: the runs' seeds to take (None: every run)
    :param score: a run's score (a value of ``SCORES``)
    :return: the scores as they are, shape ``(runs, tasks)``
    """
    on = (lambda env: row) if isinstance(row, str) else row.__getitem__
    return np.array([[score(r) for r in runs_on(records, on(env), env, seeds)] for env in envs]).T


def aggregate_scores(settings: dict, records: Records, envs: list[str], seeds: tuple[int, ...] | None = None) -> Aggregate:
    """
    The ``aggregate`` reading's numbers.

    :param settings: the declaration's ``aggregate``: ``ours``, ``against``, optional ``normalise_by``,
        ``random_scores`` and ``score`` (a key of ``SCORES``)
    :param records: row -> env -> job records
    :param envs: the study's tasks
    :param seeds: the study's declared seeds: a task enters once every row and the reference have all of them (and
        only those runs count; an interval over fewer runs than declared would claim what one seed cannot say).
        None: once they have the same seeds
    :return: the aggregate (no tasks, and no rows, while no task is complete)
    :raises ValueError: for a task the random scores do not cover
    """
    ours, reference = settings["ours"], settings.get("normalise_by")
    rows = [ours, *[row for row in settings["against"] if row != ours]]
    score = score_function(settings.get("score", "final"))
    random = read_random_scores(settings["random_scores"])[0] if "random_scores" in settings else {}
    tasks, left_out, offset, scale = [], [], {}, {}
    # Sorted: the bootstrap's draws then do not depend on the caller's task order (README and RESULTS.md).
    for env in sorted(envs):
        have = [{r["seed"] for r in records.get(row, {}).get(env, [])} for row in {*rows, *([reference] if reference else [])}]
        if seeds is not None and not all(set(seeds) <= row_seeds for row_seeds in have):
            continue
        if seeds is None and not (all(have) and all(row_seeds == have[0] for row_seeds in have)):
            continue
        if reference is None:
            offset[env], scale[env] = 0.0, 1.0
        else:
            if random and env not in random:
                raise ValueError(f"{settings['random_scores']} has no random score of {env}: run benchmarks/random_scores.py")
            offset[env] = random.get(env, 0.0)
            scale[env] = float(np.median([score(r) for r in runs_on(records, reference, env, seeds)])) - offset[env]
            if scale[env] <= 0:  # a reference at or below the random policy (or 0) gives no scale
                left_out.append(env)
                continue
        tasks.append(env)
    scores = {
        row: np.array([[(score(r) - offset[env]) / scale[env] for r in runs_on(records, row, env, seeds)] for env in tasks]).T
        for row in (rows if tasks else [])
    }
    iqm = {row: iqm_interval(row_scores) for row, row_scores in scores.items()}
    # On the scores as they are: a positive per-task rescaling changes no comparison of two runs, so the probability
    # is that of the normalised scores, and a task without a scale still counts.
    compared = sorted([*tasks, *left_out])
    raw = {row: score_matrix(records, row, compared, seeds, score) for row in rows}
    improvement = {row: improvement_interval(raw[ours], raw[row]) for row in rows if row != ours} if compared else {}
    return Aggregate(tasks, left_out, iqm, improvement, scores)


# Interval ends within this of 0.5 hold it: rliable's mean over tasks of U / (n m) lands a float's rounding off 0.5.
_HOLDS_HALF = 1e-9


def improvement_reading(low: float, high: float) -> str:
    """
    The reading of a probability of improvement's 95% interval (``aggregate: {reading: interval}``): ``"ahead of"``
    where it lies wholly above 0.5, ``"behind"`` where wholly below, ``"level with"`` where it holds 0.5.

    :param low: the interval's lower end
    :param high: its upper end
    :return: the reading, as the words before the row's name
    """
    return "ahead of" if low > 0.5 + _HOLDS_HALF else "behind" if high < 0.5 - _HOLDS_HALF else "level with"


class Verdict(NamedTuple):
    """
    :param reading: ``improvement_reading``'s words
    :param improvement: P(a run of ``ours`` scores above one of the row on the same task) and its 95% interval
    """

    reading: str
    improvement: Interval


def row_verdicts(settings: dict, records: Records, envs: list[str], seeds: tuple[int, ...]) -> dict[str, Verdict | None]:
    """
    The declared verdict (``aggregate: {reading: interval}``) of ``ours`` against each row of ``against``, over every
    task. A row's verdict is read once it and ``ours`` have every declared seed on every task, without waiting for the
    other rows: it compares those two rows' runs alone, and is the number it will be when every row has finished (the
    aggregate's probability, ``aggregate_scores``, once every row is complete).

    :param settings: the declaration's ``aggregate``
    :param records: row -> env -> job records
    :param envs: the study's tasks
    :param seeds: the study's declared seeds
    :return: row -> its verdict, or None while it or ``ours`` lacks a seed on a task
    """
    ours, score = settings["ours"], score_function(settings.get("score", "final"))
    verdicts: dict[str, Verdict | None] = {}
    for row in [row for row in settings["against"] if row != ours]:
        if not (has_every_seed(records, ours, envs, seeds) and has_every_seed(records, row, envs, seeds)):
            verdicts[row] = None
            continue
        # Sorted tasks, as aggregate_scores: the bootstrap's draws then match its interval.
        verdicts[row] = verdict(*(score_matrix(records, name, sorted(envs), seeds, score) for name in (ours, row)))
    return verdicts


def verdict(ours: np.ndarray, theirs: np.ndarray) -> Verdict:
    """
    :param ours: our row's scores, shape ``(runs, tasks)``
    :param theirs: the other row's on the same tasks in the same order
    :return: P(a run of ours scores above one of theirs on the same task) with its 95% interval, and its reading
    """
    value, low, high = improvement_interval(ours, theirs)
    return Verdict(improvement_reading(low, high), (value, low, high))


def normalisation_words(settings: dict) -> str:
    """:return: how the aggregate's scores are normalised, in words"""
    what = SCORE_WORDS[settings.get("score", "final")]
    reference = settings.get("normalise_by")
    if reference is None:
        return f"{what} as they are"
    if "random_scores" not in settings:
        return f"{what} divided by `{reference}`'s median on each task"
    command = read_random_scores(settings["random_scores"])[1]
    return (
        f"{what} as (score − random) / (`{reference}`'s median − random) on each task (random: the uniform random "
        f"policy's mean return, `{command}`)"
    )


def aggregate_lines(
    settings: dict,
    records: Records,
    envs: list[str],
    seeds: tuple[int, ...] | None = None,
    figure: Path | None = None,
    labels: dict[str, str] | None = None,
) -> list[str]:
    """
    The ``aggregate`` reading (``aggregate_scores``) as text: per row the IQM with its interval and the probability
    that ``ours`` improves on it with its interval, and the rows' performance profiles where ``figure`` is given.

    :param settings: the declaration's ``aggregate``
    :param records: row -> env -> job records
    :param envs: the study's tasks
    :param seeds: the study's declared seeds (``aggregate_scores``)
    :param figure: where to draw the performance profiles (relative to RESULTS.md as ``figures/``; None: none)
    :param labels: the study's own row labels, for the figure's legend (``label``)
    :return: Markdown lines
    """
    ours, reference = settings["ours"], settings.get("normalise_by")
    aggregate = aggregate_scores(settings, records, envs, seeds)
    below = "the random policy's" if "random_scores" in settings else "0"
    skipped = (
        f" (left out: {', '.join(aggregate.left_out)}, where `{reference}`'s median is not above {below})"
        if aggregate.left_out
        else ""
    )
    if not aggregate.compared:
        rows = [ours, *[row for row in settings["against"] if row != ours]]
        wanted = "every declared seed" if seeds is not None else "the same seeds"
        # The declared reading does not wait for every row: each row's is read once it and ours are complete.
        waiting = f"Aggregate: no task yet where {', '.join(f'`{row}`' for row in rows)} have {wanted}{skipped}."
        return [waiting, *reading_lines(settings, records, envs, seeds)]
    compared_words = (
        f"; the probability over {len(aggregate.compared)} task(s), those left out included" if aggregate.left_out else ""
    )
    lines = [
        f"Aggregate over {len(aggregate.tasks)} task(s) ({', '.join(aggregate.tasks)}){skipped}: "
        f"{normalisation_words(settings)}; rliable's IQM over tasks x seeds and probability that a run of `{ours}` scores "
        "above one of the row on the same task (ties half, averaged over the tasks), each with a 95% stratified-bootstrap "
        f"interval ({field_statistics.BOOTSTRAP_REPS} replications, seed {field_statistics.BOOTSTRAP_SEED}){compared_words}.",
        "",
        f"| row | IQM (95% CI) | P(`{ours}` > row) (95% CI) |",
        "|---|---|---|",
    ]
    for row in [ours, *aggregate.improvement]:
        iqm, improvement = aggregate.iqm.get(row), aggregate.improvement.get(row)
        iqm_shown = "—" if iqm is None else "{:.2f} ({:.2f} to {:.2f})".format(*iqm)
        shown = "" if improvement is None else "{:.2f} ({:.2f} to {:.2f})".format(*improvement)
        lines.append(f"| `{row}` | {iqm_shown} | {shown} |")
    lines += reading_lines(settings, records, envs, seeds)
    if figure is not None and aggregate.tasks:
        profile_figure(aggregate, figure, labels, normalised=reference is not None)
        lines += ["", f"![performance profiles](figures/{figure.name})"]
    return lines


def reading_lines(settings: dict, records: Records, envs: list[str], seeds: tuple[int, ...] | None) -> list[str]:
    """
    The declared verdict (``aggregate: {reading: interval}``, ``row_verdicts``) in words, then its ``checks``.

    :param settings: the declaration's ``aggregate``
    :param records: row -> env -> job records
    :param envs: the study's tasks
    :param seeds: the study's declared seeds (None: no declared verdict is read)
    :return: Markdown lines (none without a declared verdict)
    """
    if settings.get("reading") != "interval" or seeds is None:
        return []
    ours = settings["ours"]
    declared = (
        f"Reading (declared: ahead where the interval of P(`{ours}` > row) lies above 0.5, behind where it lies below,"
        f" level where it holds 0.5; over all {len(envs)} tasks, each row once it and `{ours}` have every seed)"
    )
    words = _verdict_words(ours, row_verdicts(settings, records, envs, seeds), intervals=False)
    return ["", f"{declared}: {words}.", *check_lines(settings, records, envs, seeds)]


def verdict_phrases(
    verdicts: dict[str, Verdict | None], name: Callable[[str], str] = "`{}`".format, intervals: bool = True
) -> list[str]:
    """
    :param verdicts: ``row_verdicts``'s result
    :param name: how a row is named (default: its name in backticks)
    :param intervals: give each reading's P(``ours`` > row) and its interval
    :return: each read verdict as "<reading> <row> (P [low, high])" (rows still missing seeds left out)
    """
    phrases = []
    for row, verdict in verdicts.items():
        if verdict is not None:
            interval = " ({:.2f} [{:.2f}, {:.2f}])".format(*verdict.improvement) if intervals else ""
            phrases.append(f"{verdict.reading} {name(row)}{interval}")
    return phrases


def _verdict_words(ours: str, verdicts: dict[str, Verdict | None], intervals: bool) -> str:
    """``row_verdicts``'s readings in words: the rows read (with their intervals), then those still missing seeds."""
    read = verdict_phrases(verdicts, intervals=intervals)
    waiting = [f"`{row}`" for row, verdict in verdicts.items() if verdict is None]
    words = [f"`{ours}` is {', '.join(read)}"] if read else []
    words += [f"seeds missing for {', '.join(waiting)}"] if waiting else []
    return "; ".join(words)


def check_lines(settings: dict, records: Records, envs: list[str], seeds: tuple[int, ...]) -> list[str]:
    """
    The declared verdict's reading again on each of ``aggregate: {checks: [{score, why}]}``'s other scores: whether the
    verdict holds when a run is scored another way (a check beside the verdict, never in its place).

    :param settings: the declaration's ``aggregate``
    :param records: row -> env -> job records
    :param envs: the study's tasks
    :param seeds: the study's declared seeds
    :return: Markdown lines, one paragraph per check (none without checks)
    """
    lines = []
    for check in settings.get("checks", []):
        verdicts = row_verdicts({**settings, "score": check["score"]}, records, envs, seeds)
        words = _verdict_words(settings["ours"], verdicts, intervals=True)
        lines += ["", f"Check, by {SCORE_WORDS[check['score']]} ({check['why']}): {words}."]
    return lines


def profile_figure(aggregate: Aggregate, path: Path, labels: dict[str, str] | None = None, normalised: bool = True) -> None:
    """
    The rows' performance profiles (rliable's score distributions): the fraction of runs, over every task, whose
    (normalised) score is above each threshold, with its 95% interval shaded.

    :param aggregate: ``aggregate_scores``'s result (with tasks)
    :param path: the PNG to write
    :param labels: the study's own row labels (``label``)
    :param normalised: the scores are normalised by a reference row (else they are as the runs scored them)
    """
    every = np.concatenate([scores.reshape(-1) for scores in aggregate.scores.values()])
    if normalised:
        # Up to the 90th percentile of every score (at least 2): one task far above the others would squeeze the rest.
        taus = np.linspace(min(0.0, every.min()), max(2.0, np.quantile(every, 0.9)), 101)
    else:
        taus = np.linspace(every.min(), every.max(), 101)
    profiles, intervals = performance_profiles(aggregate.scores, taus)
    figure, axes = panels(1, columns=1)
    ax = axes.flat[0]
    for row, profile in profiles.items():
        (line,) = ax.plot(taus, profile, color=COLORS.get(row), label=label(row, labels))
        ax.fill_between(taus, *intervals[row], color=line.get_color(), alpha=0.15)
    ax.set_xlabel("normalised score τ (1: the reference row's median)" if normalised else "score τ")
    ax.set_ylabel("fraction of runs with score > τ")
    ax.set_title(f"performance profiles, {len(aggregate.tasks)} tasks")
    ax.legend(fontsize=7)
    save(figure, path)
