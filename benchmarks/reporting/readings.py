"""
A study's declared readings of its rows (``report: readings``), the tasks where every run stood still
(``stand_still``), as RESULTS.md words them.
"""

import numpy as np

from .aggregates import Records, final_return, runs_on, stands_still
from .records import Study
from .rules import relative_reading
from .tables import paragraph


READING_KINDS = ("ahead", "level", "behind", "cannot separate", "not all seeds yet")


def task_readings(study: Study, records: Records, envs: list[str]) -> dict[str, dict[str, tuple[str, float, float]]]:
    """
    The declared per-task reading (``report: readings``): on each task where both rows have every declared seed,
    ``ours`` is ahead of (behind) a row of ``against`` if its median final return is above (below) the row's by more
    than ``level_within`` times the row's median, level otherwise; a task of ``stand_still`` where every run of both
    rows stood still cannot separate them; a task where a row lacks seeds is ``"not all seeds yet"``.

    :param study: a study whose ``report`` declares ``readings: {ours, against, level_within, why}``
    :param records: row -> env -> finished runs
    :param envs: the study's tasks
    :return: row of ``against`` -> task -> (one of ``READING_KINDS``, our median, the row's median), for the tasks
        both rows have started
    """
    settings = study.report["readings"]
    ours, band = settings["ours"], float(settings["level_within"])
    still = study.report.get("stand_still", {})
    readings: dict[str, dict[str, tuple[str, float, float]]] = {}
    for theirs in settings["against"]:
        readings[theirs] = {}
        for env in envs:
            runs = {row: records.get(row, {}).get(env, []) for row in (ours, theirs)}
            if not all(runs.values()):
                continue  # not a task of both rows, or not started
            complete = all(set(study.seeds) <= {r["seed"] for r in runs[row]} for row in runs)
            runs = {row: runs_on(records, row, env, study.seeds) for row in runs}
            medians = {row: float(np.median([final_return(r) for r in row_runs])) for row, row_runs in runs.items()}
            if not complete:
                reading = "not all seeds yet"
            elif env in still and all(stood_still(still[env], r) for row_runs in runs.values() for r in row_runs):
                reading = "cannot separate"
            else:
                reading = relative_reading(medians[ours], medians[theirs], band)
            readings[theirs][env] = (reading, medians[ours], medians[theirs])
    return readings


def reading_lines(study: Study, records: Records, envs: list[str]) -> list[str]:
    """
    The declared per-task reading (``task_readings``) as text: the rule's reason, then per row of ``against`` the
    tasks of each reading with both medians.

    :param study: a study whose ``report`` declares ``readings: {ours, against, level_within, why}``
    :param records: row -> env -> finished runs
    :param envs: the study's tasks
    :return: Markdown lines: the rule's reason, one line per row of ``against``
    """
    ours = study.report["readings"]["ours"]
    lines = [*paragraph(study.report["readings"]["why"]), ""]
    for theirs, by_env in task_readings(study, records, envs).items():
        outcome: dict[str, list[str]] = {key: [] for key in READING_KINDS}
        for env, (reading, our_median, their_median) in by_env.items():
            still = ", every run stood still" if reading == "cannot separate" else ""
            outcome[reading].append(f"{env} {our_median:.0f} vs {their_median:.0f}{still}")
        if any(outcome.values()):
            lines.append(
                f"- `{ours}` vs `{theirs}`: "
                + "; ".join(f"{key} on {len(cells)} ({', '.join(cells)})" for key, cells in outcome.items() if cells)
            )
    return lines


def stood_still(settings: dict, run: dict) -> bool:
    """
    Whether ``run`` stood still by a study's ``stand_still`` band of its task (``aggregates.stands_still``).

    :param settings: ``episode_length`` and ``returns`` (``[low, high]``)
    :param run: a finished run's record
    """
    low, high = (float(value) for value in settings["returns"])
    return stands_still(run, int(settings["episode_length"]), low, high)


def stand_still_line(env: str, settings: dict, records: Records) -> str:
    """
    Whether ``env`` separates the rows: per row the runs that stood still (``aggregates.stands_still``); if every run
    of every row did (or of two rows or more: those), their returns differ by noise only and their ties and gaps there
    are no evidence.

    :param env: the task
    :param settings: ``episode_length``, ``returns`` (``[low, high]``) and ``why`` (what a return in that band means)
    :param records: row -> env -> finished runs
    """
    low, high = (float(value) for value in settings["returns"])
    length = int(settings["episode_length"])
    counts = {
        row: (sum(stood_still(settings, run) for run in by_env[env]), len(by_env[env]))
        for row, by_env in records.items()
        if by_env.get(env)
    }
    still = ", ".join(f"`{row}` {n} of {total}" for row, (n, total) in counts.items())
    rule = (
        f"{env}: runs that stood still (over the last half of the evaluations the median one ran {length} steps with "
        f"a mean return in [{low:g}, {high:g}]: {settings['why']}): {still}."
    )
    if len(counts) < 2:
        return f"{rule} One row has runs so far: nothing to separate yet."
    if all(n == total for n, total in counts.values()):
        return f"{rule} Every run stood still: this task cannot separate the rows at this budget (a tie by construction)."
    # The readings are pairwise: two rows whose every run stood still are a tie there even if a third row moved.
    still_rows = [f"`{row}`" for row, (n, total) in counts.items() if n == total]
    if len(still_rows) >= 2:
        return (
            f"{rule} Every run of {', '.join(still_rows)} stood still: this task cannot separate those rows at this budget "
            "(a tie by construction); the others are compared there as on any other task."
        )
    return f"{rule} Not every run stood still: the rows are compared there as on any other task."
