"""
One section of RESULTS.md per declared study, from its declaration alone: its title, what it asks, its rule and
outcome (and those of its probe rows), a table of its rows on its tasks (median, IQR and each seed's final return)
and its commands. What a study's ``report:`` settings ask for is computed above the table:

- ``rounds`` (with ``last``, ``margin``): a selection's score table and each round's choice (``choose_configuration``);
- ``pair`` (``ours``, ``theirs``, ``seeds``): the reading of two rows by their median final return and median mean of
  the last evaluations, once both have every one of ``seeds``, and the probability of improvement;
- ``mmer``: POPGym's MMER, median over seeds, per row and task;
- ``training_returns``: per row and task, the training episodes' returns (the sampling policy) beside the
  deterministic evaluation's, medians over seeds (``training_return_lines``);
- ``popgym_table``: the memory rows' summary table (median MMER and seconds per task, POPGym's normalised mean) and
  AISPPO's wins, ties and losses against each row; with ``done_when`` (``ours``, ``against``, ``at_least``, ``why``)
  also a declared condition read from that table (``memory.done_when_lines``);
- a declaration's ``rule_check`` (a function of ``rules.py``): the rule evaluated on the results so far;
- ``aggregate`` (``ours``, ``against``, ``normalise_by``): over the tasks where every one of those rows has every
  declared seed, the IQM of scores normalised by the median final return of ``normalise_by`` on each task, with a stratified
  bootstrap interval, and the probability that ``ours`` improves on each row (Agarwal et al., NeurIPS 2021);
- ``stand_still`` (task -> ``episode_length``, ``returns: [low, high]``, ``why``): per row, how many runs stood still
  (``aggregates.stands_still``), and whether the task can separate the rows at all (not if every run stood still);
- ``readings`` (``ours``, ``against``, ``level_within``, ``why``): per task with every declared seed, ``ours`` ahead
  of, level with or behind each row by median final return, level within a declared fraction of the row's median,
  and the ``stand_still`` tasks where no run of either row moved (``task_readings``; the README's MuJoCo table shows
  them in a last column and the ``aggregate`` in two last rows, ``readme_return_table``);
- ``readme_line`` (``lead``, ``labels``, optional ``against``: the rows it words, by default all of ``readings``'):
  the README bullet that begins with ``lead``, its ``readings`` in words (``readme_readings_line``), so that a README
  sentence about a study other than the table's is the rule's too;
- ``curves``: a figure of every row's learning curves, one panel per task (``figures.study_curves_figure``);
- ``time`` (``tasks``, ``at``): each row's best return by the time the ``at`` rows' jobs ended, and a figure of return
  against wall-clock seconds on ``tasks`` (``time_to_result``);
- ``rerun_of`` (a study's name): each job beside the job of that study with the same row, task and seed: the same
  returns or not, and the two wall times (``memory.rerun_section``; with ``section: rerun`` that table is the whole
  section, ``assemble.rerun_block``);
- ``digits``: decimals of the returns (default: 2 for a study of POPGym tasks only, else 0);
- ``level_within`` (``mujoco_300k``, ``section: learning``): the main table's win/loss band, read by ``assemble``
  (``main_table.mujoco_win_loss``).
"""

import re
import textwrap
from pathlib import Path

import numpy as np
from scipy.stats import trim_mean

from .aggregates import (
    LAST,
    choose_configuration,
    final_return,
    final_returns,
    iqm,
    late_return,
    mmer,
    probability_of_improvement,
)
from .aggregates import stands_still
from .figures import study_curves_figure
from .memory import REFERENCE_EPISODES, REFERENCE_EVALUATIONS, REFERENCE_POLICIES, POPGYM_TIE, done_when_lines
from .memory import memory_win_tie_loss, popgym_summary_lines
from .memory import reference_mmers, reference_policy_lines, rerun_section, unlearnt_task_line
from .records import STUDIES, Study, study_records
from .rules import relative_reading, rule_check_lines
from .time_to_result import job_days_line, time_figure, time_lines
from .tables import configuration_table

Records = dict[str, dict[str, list[dict]]]


def paragraph(text: str) -> list[str]:
    """Prose wrapped at 120 characters (words and inline code kept whole)."""
    return textwrap.wrap(text, width=120, break_long_words=False, break_on_hyphens=False)


def study_section(study: Study, figures: Path | None = None) -> list[str]:
    """
    The study's section: heading, description, rules and outcomes, ``report:`` extras, its table and commands.

    :param study: a declared study
    :param figures: where its figures go (``report: time``), relative to RESULTS.md as ``figures/`` (None: none)
    :return: Markdown lines (empty until one of its own jobs has finished)
    """
    records, finished, declared = study_records(study)
    every_task = records  # the rule check judges rows on every declared task, not only those with runs so far
    own = {cell.row.name for cell in study.cells() if cell.runs}
    envs = sorted({env for name in own for env in records.get(name, {})})
    if not envs:
        return []
    records = {name: {env: runs for env, runs in by_env.items() if env in envs} for name, by_env in records.items()}
    lines = [f"## {study.title}", "", *paragraph(study.description), ""]
    if study.rule:
        lines += [*paragraph(f"Rule (written before its jobs ran): {study.rule}"), ""]
    probes = [row for row in study.rows if row.rule]
    if probes:
        lines += ["Rows with a rule of their own (written before their jobs ran):", ""]
        for row in probes:
            tasks = f" ({', '.join(row.tasks)})" if row.tasks else ""
            outcome = f" Outcome: {row.outcome}" if row.outcome else " Outcome: not yet."
            lines.append(f"- `{row.name}`{tasks}: {row.rule}{outcome}")
        lines.append("")
    lines += [*paragraph(f"Outcome: {study.outcome}" if study.outcome else "Outcome: not yet."), ""]
    if finished < declared:
        lines += [f"Jobs finished so far: {finished} of {declared}.", ""]
    if study.rule_check:
        lines += [*rule_check_lines(study.rule_check, every_task, [task.env for task in study.tasks]), ""]
    lines += report_table_lines(study, records, envs)
    labels = {row.name: row.label for row in study.rows}
    if "time" in study.report:
        rows = [row.name for row in study.rows if row.name in records]
        tasks = [env for env in study.report["time"]["tasks"] if env in envs]
        lines += [*time_lines(records, envs, rows, list(study.report["time"]["at"]), labels), ""]
        if figures is not None and tasks:
            time_figure(records, tasks, rows, figures / f"time_{study.name}.png", labels)
            lines += [f"![return against wall-clock seconds](figures/time_{study.name}.png)", ""]
            lines += [job_days_line(records, tasks, rows), ""]
    if study.report.get("curves") and figures is not None:
        _, baselines = reference_policy_lines(REFERENCE_POLICIES)
        study_curves_figure(records, envs, figures / f"curves_{study.name}.png", labels, baselines)
        lines += [f"![learning curves](figures/curves_{study.name}.png)", ""]
    references = tuple(row.name for row in study.rows if row.name not in own)
    digits = study.report.get("digits")
    return [
        *lines,
        *configuration_table(records, labels, references=references, digits=None if digits is None else int(digits)),
    ]


def report_table_lines(study: Study, records: Records, envs: list[str]) -> list[str]:
    """The computed paragraphs and tables a study's ``report:`` asks for, each followed by a blank line."""
    lines: list[str] = []
    if "rounds" in study.report:
        lines += [*selection_lines(study, records, envs), ""]
    if "pair" in study.report:
        lines += [*pair_lines(study, records, envs), ""]
    if study.report.get("mmer"):
        lines += [*mmer_lines(study, records, envs), ""]
    training = training_return_lines(records, envs) if study.report.get("training_returns") else []
    if training:
        lines += [*training, ""]
    if study.report.get("popgym_table"):
        lines += [*popgym_table_lines(study, records), ""]
    if "aggregate" in study.report:
        lines += [*aggregate_lines(study.report["aggregate"], records, envs, study.seeds), ""]
    if "rerun_of" in study.report:
        labels = {row.name: row.label for row in study.rows}
        twins = rerun_section(study.results, STUDIES[study.report["rerun_of"]].results, labels)
        if twins:
            lines += [
                *paragraph(
                    f"Each job beside its twin in `{study.report['rerun_of']}` (same row, task and seed; "
                    '"first run" is the twin, with its commit):'
                ),
                "",
                *twins,
                "",
            ]
    for env, settings in study.report.get("stand_still", {}).items():
        if env in envs:
            lines += [*paragraph(stand_still_line(env, settings, records)), ""]
    if "readings" in study.report:
        lines += [*reading_lines(study, records, envs), ""]
    return lines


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
            runs = {row: _runs_on(records, row, env, study.seeds) for row in runs}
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


def readme_reading_cell(readings: dict[str, dict[str, tuple[str, float, float]]], env: str, names: dict[str, str]) -> str:
    """
    The README table's reading of one task: the rows ``ours`` is ahead of, level with and behind (or cannot be
    separated from), of those whose reading there is complete; ``seeds missing`` while none is.

    :param readings: ``task_readings``'s result
    :param env: the task
    :param names: row -> its name in the README
    :return: the cell's text, e.g. ``ahead of PPO; level with GRU-PPO``
    """
    words = {"ahead": "ahead of", "level": "level with", "behind": "behind", "cannot separate": "not separable from"}
    by_kind: dict[str, list[str]] = {kind: [] for kind in words}
    for theirs, by_env in readings.items():
        if env in by_env and by_env[env][0] in by_kind:
            by_kind[by_env[env][0]].append(names.get(theirs, theirs))
    if not any(by_kind.values()):
        return "seeds missing"
    return "; ".join(f"{words[kind]} {', '.join(rows)}" for kind, rows in by_kind.items() if rows)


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


def popgym_table_lines(study: Study, records: Records) -> list[str]:
    """
    The memory rows' summary table (``memory.popgym_summary_lines``) and AISPPO's wins, ties and losses.

    :param study: a study with ``report: {popgym_table: true}``
    :param records: its rows' finished runs (row -> env -> runs)
    :return: Markdown lines (empty until a POPGym job has finished)
    """
    labels = {row.name: row.label for row in study.rows}
    table, medians = _study_popgym_summary(study, records, seconds=True)
    if not table:
        return []
    envs = sorted(medians)
    lines = [
        f"Median MMER over the seeds run ({len(study.seeds)} unless said) and median seconds per job; last row: POPGym's "
        "normalised mean (the mean over the tasks, for columns with every seed) and the seconds summed:",
        "",
        *table,
    ]
    outcomes = memory_win_tie_loss(medians, envs, [name for name in labels if name in records], labels)
    if outcomes:
        lines += ["", f"AISPPO against each row, on the tasks where both have every seed (a tie within {POPGYM_TIE}):", ""]
        lines += outcomes
    done_when = study.report.get("done_when")
    if done_when:
        lines += ["", *paragraph(done_when["why"]), ""]
        lines += done_when_lines(
            medians, [task.env for task in study.tasks if task.env.startswith("popgym-")], done_when["ours"],
            list(done_when["against"]),
            int(done_when["at_least"]), labels,
        )  # fmt: skip
    unlearnt = unlearnt_task_line(medians, _reference_mmers(study))
    if unlearnt:
        lines += ["", *paragraph(unlearnt)]
    return lines


def _reference_mmers(study: Study) -> dict[str, float]:
    # Uniform random actions' MMER on the study's tasks that are evaluated as the reference file assumes.
    evaluated = {
        task.env
        for task in study.tasks
        if task.budget // task.eval_freq == REFERENCE_EVALUATIONS and task.eval_episodes == REFERENCE_EPISODES
    }
    return {env: mmer for env, mmer in reference_mmers(REFERENCE_POLICIES).items() if env in evaluated}


def _study_popgym_summary(study: Study, records: Records, seconds: bool) -> tuple[list[str], dict[str, dict[str, float]]]:
    # The declared tasks and seeds: a row is compared on a task once it has every seed, and has a mean once on all.
    labels = {row.name: row.label for row in study.rows}
    tasks = [task.env for task in study.tasks]
    # The column of random actions' MMER where the reference file scores the study's tasks as the study evaluates.
    random_mmers = _reference_mmers(study)
    return popgym_summary_lines(records, labels, tasks, len(study.seeds), seconds=seconds, random_mmers=random_mmers or None)


def popgym_readme_table(study: Study, records: Records | None = None) -> list[str]:
    """
    The README's version of a study's ``popgym_table``: median MMER only (the seconds are in RESULTS.md's).

    :param study: the memory test study
    :param records: its rows' finished runs, if already read (None: ``study_records``)
    :return: Markdown lines (empty until a POPGym job has finished)
    """
    records = study_records(study)[0] if records is None else records
    return _study_popgym_summary(study, records, seconds=False)[0]


def readme_return_table(study: Study, records: Records | None = None) -> list[str]:
    """
    The README's table of a study whose tasks have returns on scales of their own (MuJoCo): per task, each row's
    median final return over the seeds run so far; ``*``: fewer than the row's declared seeds, ``not run``: none yet,
    ``—``: the row does not run on the task. Columns are named by ``report: {readme_table: {labels: {row: name}}}``
    where given (the README's lines are short), else by the rows' labels. A study that declares ``readings`` gets a
    last column: the declared reading of each task (``readme_reading_cell``), so that the README's claims are the rule's.

    :param study: the study
    :param records: its rows' finished runs, if already read (None: ``study_records``)
    :return: Markdown lines of the table
    """
    records = study_records(study)[0] if records is None else records
    names = study.report.get("readme_table", {}).get("labels", {})
    names = {row.name: names.get(row.name, row.label) for row in study.rows}
    settings = study.report.get("readings")
    readings = task_readings(study, records, [task.env for task in study.tasks]) if settings else {}
    reading_header = (
        [f"{names[settings['ours']]}'s reading (level: ±{float(settings['level_within']):.0%})"] if settings else []
    )
    lines = [
        "| task | " + " | ".join([*names.values(), *reading_header]) + " |",
        "|---|" + "---|" * (len(study.rows) + len(reading_header)),
    ]
    ours_row = next(row for row in study.rows if row.name == settings["ours"]) if settings else None
    for task in study.tasks:
        cells = []
        for row in study.rows:
            runs = records.get(row.name, {}).get(task.env, [])
            if not row.shows(task.env):
                cells.append("—")
            elif not runs:
                cells.append("not run")
            else:
                short = "*" if len(runs) < len(row.seeds_on(task.env, study.seeds)) else ""
                cells.append(f"{np.median(final_returns(runs)):.0f}{short}")
        if ours_row is not None:
            cells.append(readme_reading_cell(readings, task.env, names) if ours_row.shows(task.env) else "—")
        lines.append(f"| {task.env} | " + " | ".join(cells) + " |")
    if "aggregate" in study.report:
        lines += readme_aggregate_rows(study, records, names, len(reading_header))
    return lines


def readme_aggregate_rows(study: Study, records: Records, names: dict[str, str], extra_columns: int) -> list[str]:
    """
    The README table's last two rows for a study that declares ``aggregate``: per row the IQM of final returns
    normalised by the reference row's median on each task, with its 95% interval in brackets, and the probability
    that ``ours`` ends above the row (``aggregate_scores``), over the tasks complete so far; ``—`` for rows the
    aggregate does not read.

    :param study: the study
    :param records: its rows' finished runs
    :param names: row -> its column's name
    :param extra_columns: columns after the rows' (the reading's)
    :return: two Markdown lines, or none while no task is complete
    """
    settings = study.report["aggregate"]
    tasks, _, by_row = aggregate_scores(settings, records, [task.env for task in study.tasks], study.seeds)
    if not tasks:
        return []
    iqm, improvement = [], []
    for row in study.rows:
        if row.name not in by_row:
            iqm.append("—")
            improvement.append("—")
            continue
        value, low, high, better = by_row[row.name]
        iqm.append(f"{value:.2f} [{low:.2f}, {high:.2f}]")
        improvement.append("" if better is None else f"{better:.2f}")
    filler = ["—"] * extra_columns
    return [
        f"| **IQM** ({len(tasks)} of {len(study.tasks)} tasks) | " + " | ".join(iqm + filler) + " |",
        f"| **P({names[settings['ours']]} ends above)** | " + " | ".join(improvement + filler) + " |",
    ]


def with_readme_table(readme: str, heading: str, study: Study, table: list[str], finished: int, declared: int) -> str:
    """
    ``readme`` with the first table after ``heading`` replaced by ``table`` and, in that section, its "N of its M
    jobs" count by ``finished`` and ``declared`` (with its status word, ``job_count``); the rest unchanged.

    :param readme: the README's text
    :param heading: the section's heading line, e.g. ``"## Results: memory tasks"`` (matched as a prefix)
    :param study: the study the table is of (named in errors)
    :param table: the new table's lines
    :param finished: the study's finished jobs
    :param declared: its declared jobs
    :return: the new text
    :raises ValueError: if the README has no such section or table, or the table is empty
    """
    start_of_section = readme.find(heading)
    next_heading = readme.find("\n## ", start_of_section + 1) if start_of_section >= 0 else -1
    section_end = len(readme) if next_heading < 0 else next_heading
    start = readme.find("\n| task |", start_of_section, section_end) if start_of_section >= 0 else -1
    if start < 0:
        raise ValueError(f"the README has no table under a {heading!r} heading")
    if not table:
        raise ValueError(f"study {study.name} has no finished job: the README's table is left as it is")
    end = readme.find("\n\n", start + 1, section_end)
    end = section_end if end < 0 else end
    section = COUNT.sub(lambda match: job_count(match, finished, declared), readme[start_of_section:start])
    return readme[:start_of_section] + section + "\n" + "\n".join(table) + readme[end:]


# A README's "N of its M jobs" count, optionally with its status word before it and "so far" after it; the count may
# be wrapped over two lines (the README's 120-character limit), so the whitespace in it is kept as it is.
COUNT = re.compile(r"(?P<status>\*\*Incomplete\*\*: |Complete: )?\d+(?P<space> of its\s+)\d+ jobs(?P<so_far> so far)?")


def job_count(match: re.Match, finished: int, declared: int) -> str:
    """
    A ``COUNT`` match with ``finished`` of ``declared``; where it has a status word, the word (and "so far") says
    whether every job has finished.

    :param match: the match
    :param finished: the study's finished jobs
    :param declared: its declared jobs
    :return: the replacement text
    """
    count = f"{finished}{match['space']}{declared} jobs"
    if match["status"] is None:
        return count + (match["so_far"] or "")
    return f"Complete: {count}" if finished == declared else f"**Incomplete**: {count} so far"


def readme_readings_line(study: Study, records: Records, finished: int, declared: int) -> list[str]:
    """
    A README bullet of a study's declared ``readings``: ``report: {readme_line: {lead, labels, against}}``'s lead, the
    study's finished and declared jobs, then ``ours`` and per row of ``against`` (the readme_line's, else the
    readings') the tasks of each complete reading with both medians ("not separable" where every run of both stood
    still) and the tasks whose seeds are missing.

    :param study: a study that declares ``readings`` and ``readme_line``
    :param records: its rows' finished runs
    :param finished: its finished jobs
    :param declared: its declared jobs
    :return: the bullet, wrapped at 120 characters (continuation lines indented by two spaces)
    """
    settings = study.report["readme_line"]
    names = {row.name: settings.get("labels", {}).get(row.name, row.label) for row in study.rows}
    envs = [task.env for task in study.tasks]
    read_against = study.report["readings"]["against"]
    shown = settings.get("against", read_against)
    if not set(shown) <= set(read_against):
        raise ValueError(f"study {study.name}: readme_line's against {shown} names rows its readings do not read against")
    readings = task_readings(study, records, envs)
    parts = []
    for theirs in shown:
        by_env = readings[theirs]
        cells: dict[str, list[str]] = {kind: [] for kind in READING_KINDS}
        for env in envs:
            reading, our_median, their_median = by_env.get(env, ("not all seeds yet", 0.0, 0.0))
            complete = reading != "not all seeds yet"
            cells[reading].append(f"{env} ({our_median:.0f} vs {their_median:.0f})" if complete else env)
        words = [
            f"{'not separable' if kind == 'cannot separate' else kind} on {', '.join(tasks)}"
            for kind, tasks in cells.items()
            if tasks and kind != "not all seeds yet"
        ]
        if cells["not all seeds yet"]:
            words.append(f"seeds missing on {', '.join(cells['not all seeds yet'])}")
        parts.append(f"vs {names[theirs]}: {', '.join(words)}")
    ours = names[study.report["readings"]["ours"]]
    text = f"- {settings['lead']}, {finished} of its {declared} jobs: {ours} " + "; ".join(parts) + "."
    return textwrap.wrap(text, width=120, subsequent_indent="  ", break_long_words=False, break_on_hyphens=False)


def with_readme_line(readme: str, study: Study) -> str:
    """
    ``readme`` with the bullet that begins with ``study``'s ``readme_line`` lead replaced by ``readme_readings_line``
    (the bullet ends at the next bullet, blank line or heading; a lead longer than a line is found across its wrap),
    the rest unchanged.

    :param readme: the README's text
    :param study: a study that declares ``readings`` and ``readme_line``
    :return: the new text
    :raises ValueError: if no bullet of the README begins with the lead
    """
    lead = f"- {study.report['readme_line']['lead']}"
    lines = readme.split("\n")

    def bullet_end(start: int) -> int:
        end = start + 1
        while end < len(lines) and lines[end].startswith("  "):
            end += 1
        return end

    # A bullet's words as one line: the wrap that `make report` wrote may split the lead.
    bullets = [(i, bullet_end(i)) for i, line in enumerate(lines) if line.startswith("- ")]
    found = [(start, end) for start, end in bullets if " ".join(line.strip() for line in lines[start:end]).startswith(lead)]
    if not found:
        raise ValueError(f"the README has no bullet beginning {lead!r} (study {study.name}'s readme_line)")
    start, end = found[0]
    records, finished, declared = study_records(study)
    return "\n".join([*lines[:start], *readme_readings_line(study, records, finished, declared), *lines[end:]])


def with_readme_memory_table(readme: str, study: Study) -> str:
    """
    ``readme`` with its memory section's table (the first table after the ``## Results: memory tasks`` heading) and
    its "N of its M jobs" count replaced by ``study``'s (``popgym_readme_table``), the rest unchanged.

    :param readme: the README's text
    :param study: the memory test study
    :return: the new text
    :raises ValueError: if the README has no such section or table
    """
    records, finished, declared = study_records(study)
    table = popgym_readme_table(study, records)
    return with_readme_table(readme, "## Results: memory tasks", study, table, finished, declared)


def with_readme_mujoco_table(readme: str, study: Study) -> str:
    """
    ``readme`` with its MuJoCo section's table (the first after the ``## Results: MuJoCo`` heading) and its "N of
    its M jobs" count replaced by ``study``'s (``readme_return_table``), the rest unchanged.

    :param readme: the README's text
    :param study: the fresh-seed MuJoCo study
    :return: the new text
    :raises ValueError: if the README has no such section or table
    """
    records, finished, declared = study_records(study)
    table = readme_return_table(study, records) if finished else []
    return with_readme_table(readme, "## Results: MuJoCo", study, table, finished, declared)


def selection_lines(study: Study, records: Records, envs: list[str]) -> list[str]:
    """
    A selection's score table (per row and task the mean over seeds of the mean return of the last ``last``
    evaluations; the score is the mean over tasks) and, for each of ``rounds``, the row the rule chooses.
    """
    last, margin = int(study.report.get("last", LAST)), float(study.report.get("margin", 0.05))
    complete = [row.name for row in study.rows if row.name in records and all(records[row.name].get(env) for env in envs)]
    lines = [
        f"Score: mean over tasks and seeds of the mean return of the last {last} evaluations.",
        "",
        "| configuration | " + " | ".join(envs) + " | score |",
        "|---|" + "---|" * (len(envs) + 1),
    ]
    scores = {}
    for name in complete:
        per_env = [np.mean([late_return(r, last) for r in records[name][env]]) for env in envs]
        scores[name] = float(np.mean(per_env))
        lines.append(f"| `{name}` | " + " | ".join(f"{v:.3f}" for v in per_env) + f" | {scores[name]:.3f} |")
    seeds = sorted({r["seed"] for by_env in records.values() for runs in by_env.values() for r in runs})
    for number, round_ in enumerate(study.report["rounds"], start=1):
        shipped = round_["against"]
        entrants = {name: scores[name] for name in (shipped, *round_["changes"]) if name in scores}
        if shipped in entrants and len(entrants) > 1:
            chosen, why = choose_configuration(entrants, shipped=shipped, margin=margin)
            lines += ["", f"Round {number}, against `{shipped}` ({len(envs)} tasks, seeds {seeds}): **`{chosen}`**: {why}."]
    missing = [row.name for row in study.rows if row.name not in complete]
    if missing:
        lines += ["", f"Not on every task yet: {', '.join(f'`{name}`' for name in missing)}."]
    return lines


def pair_lines(study: Study, records: Records, envs: list[str]) -> list[str]:
    """
    Two rows on one task, by the rule of ``pair``: ``ours`` is ahead of (behind) ``theirs`` if both its median final
    return and its median mean of the last ``LAST`` evaluations are above (below) theirs, over the seeds both have and
    only once they have every one of ``seeds``; otherwise they are not separated.
    """
    pair = study.report["pair"]
    ours, theirs = pair["ours"], pair["theirs"]
    lines = []
    for env in envs:
        if not (records.get(ours, {}).get(env) and records.get(theirs, {}).get(env)):
            continue
        common = {r["seed"] for r in records[ours][env]} & {r["seed"] for r in records[theirs][env]}
        if not common:
            lines += [f"{env}: `{ours}` and `{theirs}` share no seed yet.", ""]
            continue
        runs = {name: [r for r in records[name][env] if r["seed"] in common] for name in (ours, theirs)}
        finals = {name: float(np.median([final_return(r) for r in runs[name]])) for name in runs}
        lates = {name: float(np.median([late_return(r) for r in runs[name]])) for name in runs}
        lines += [
            f"Mean of the last {LAST} evaluations per seed (seed {min(common)} first): "
            + "; ".join(
                f"`{name}` " + ", ".join(f"{late_return(r):.0f}" for r in runs[name]) + f" (median {lates[name]:.0f})"
                for name in runs
            )
            + ".",
            "",
        ]
        if common != set(pair["seeds"]):
            reading = f"seeds {sorted(common)} so far; the rule reads the rows once both have seeds {list(pair['seeds'])}."
        elif finals[ours] > finals[theirs] and lates[ours] > lates[theirs]:
            reading = f"`{ours}` is ahead of `{theirs}` (median final return and median of the last evaluations both higher)."
        elif finals[ours] < finals[theirs] and lates[ours] < lates[theirs]:
            reading = f"`{ours}` is behind `{theirs}` (median final return and median of the last evaluations both lower)."
        else:
            reading = "not separated: the median final return and the median of the last evaluations disagree."
        improvement = probability_of_improvement(*([final_return(r) for r in runs[name]] for name in (ours, theirs)))
        lines += [
            f"Reading on {env} (median final return {finals[ours]:.0f} vs {finals[theirs]:.0f}, last {LAST} evaluations "
            f"{lates[ours]:.0f} vs {lates[theirs]:.0f}): {reading} Probability that a seed of `{ours}` ends above one of "
            f"`{theirs}` (final returns, ties half): {improvement:.2f}.",
        ]
    return lines


def mmer_lines(study: Study, records: Records, envs: list[str]) -> list[str]:
    """POPGym's MMER, median over seeds, of every row on every POPGym task it has runs on, in one line."""
    return [
        "MMER, median over seeds: "
        + "; ".join(
            f"`{row.name}` {env.removeprefix('popgym-')} {np.median([mmer(r) for r in records[row.name][env]]):.2f}"
            for row in study.rows
            if row.name in records
            for env in envs
            if env.startswith("popgym-") and records[row.name].get(env)
        )
        + "."
    ]


def training_return_lines(records: Records, envs: list[str], last: int = LAST) -> list[str]:
    """
    The training episodes' returns (the policy as it samples its actions) beside the deterministic evaluation's.

    :param records: row -> env -> job records; a record without ``training_returns`` (jobs before learning.py
        recorded them) is left out
    :param envs: the tasks
    :param last: how many of the last evaluation intervals the late means average over
    :return: a table: per row and task, the number of seeds and the medians over seeds of the mean of the last
        ``last`` intervals and of the best interval, for the training episodes and for the evaluations (no lines
        where no job recorded training returns)
    """
    lines = [
        f"Training episodes (sampled actions) against the deterministic evaluation, medians over seeds; late: the mean "
        f"of the last {last} intervals, best: the best interval's mean (the MMER of the training episodes).",
        "",
        "| row | task | seeds | training, late | training, best | evaluation, late | evaluation, best |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, by_env in records.items():
        for env in envs:
            runs = [run for run in by_env.get(env, []) if run.get("training_returns")]
            if not runs:
                continue
            training = [np.array([np.nan if r is None else r for r in run["training_returns"]]) for run in runs]
            evaluation = [np.mean(run["returns"], axis=1) for run in runs]
            cells = [np.median([np.nanmean(curve[-last:]) for curve in curves]) for curves in (training, evaluation)]
            best = [np.median([np.nanmax(curve) for curve in curves]) for curves in (training, evaluation)]
            lines.append(
                f"| `{name}` | {env} | {len(runs)} | {cells[0]:.2f} | {best[0]:.2f} | {cells[1]:.2f} | {best[1]:.2f} |"
            )
    return lines if len(lines) > 4 else []


def _runs_on(records: Records, row: str, env: str, seeds: tuple[int, ...] | None) -> list[dict]:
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
        if np.median([final_return(r) for r in _runs_on(records, reference, env, seeds)]) <= 0:
            non_positive.append(env)
        else:
            tasks.append(env)
    scale = {env: float(np.median([final_return(r) for r in _runs_on(records, reference, env, seeds)])) for env in tasks}

    def scores(row: str) -> list[np.ndarray]:
        return [np.array([final_return(r) for r in _runs_on(records, row, env, seeds)]) / scale[env] for env in tasks]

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


def aggregate_lines(settings: dict, records: Records, envs: list[str], seeds: tuple[int, ...] | None = None) -> list[str]:
    """
    The ``aggregate`` reading (``aggregate_scores``) as text: normalised IQM with its interval per row, and ``ours``'s
    probability of improvement.

    :param settings: the declaration's ``aggregate`` (``ours``, ``against``, ``normalise_by``)
    :param records: row -> env -> job records
    :param envs: the study's tasks
    :param seeds: the study's declared seeds (``aggregate_scores``)
    :return: Markdown lines
    """
    ours, reference = settings["ours"], settings["normalise_by"]
    tasks, non_positive, by_row = aggregate_scores(settings, records, envs, seeds)
    skipped = f" (left out: {', '.join(non_positive)}, where `{reference}`'s median is not above 0)" if non_positive else ""
    if not tasks:
        rows = [ours, *[row for row in settings["against"] if row != ours]]
        wanted = "every declared seed" if seeds is not None else "the same seeds"
        return [f"Aggregate: no task yet where {', '.join(f'`{row}`' for row in rows)} have {wanted}{skipped}."]
    lines = [
        f"Aggregate over {len(tasks)} task(s) ({', '.join(tasks)}){skipped}: final returns divided by `{reference}`'s median "
        "on each task; IQM with a 95% stratified-bootstrap interval; probability that a run of "
        f"`{ours}` ends above one of the row on the same task (ties half), averaged over the tasks.",
        "",
        "| row | IQM (95% CI) | P(`" + ours + "` > row) |",
        "|---|---|---|",
    ]
    for row, (value, low, high, improvement) in by_row.items():
        shown = "" if improvement is None else f"{improvement:.2f}"
        lines.append(f"| `{row}` | {value:.2f} ({low:.2f} to {high:.2f}) | {shown} |")
    return lines
