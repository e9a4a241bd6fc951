"""
The README's generated parts, each between its markers (``markers.py``): per study that declares ``readme_table``
its table (``readme_table: {labels}``: median final returns with the declared readings and aggregate; a study with
``popgym_table``: median MMERs) and its job count, per study that declares ``readme_line`` its bullet, per study that
declares ``readme_verdict`` the bullet of its declared verdict, per study that declares ``readme_pair`` the bullet
of its ``pair`` rule, per study that declares ``readme_hidden_state`` the bullets of its readings by kind of hidden
state, and the AIS-weight study's computed rule.
"""

import textwrap

import numpy as np

from .aggregate import SCORE_WORDS, aggregate_scores, row_verdicts, verdict_phrases
from .aggregates import Records, final_returns
from .hidden_state import readme_hidden_state_lines
from .markers import write_between_markers
from .popgym import popgym_tables
from .readings import READING_KINDS, task_readings
from .records import Study, study_records
from .rules import pair_reading
from .weight_curve import weight_readme_lines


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


def popgym_readme_table(study: Study, records: Records | None = None) -> list[str]:
    """
    The README's version of a study's ``popgym_table``: its two tables (the study's MMER and the deterministic
    evaluation) without the seconds (those are in RESULTS.md's), ``*`` where seeds are missing; with
    ``readme_table: {mmer: false}`` the evaluation's alone (a study whose jobs did not all record training episodes).

    :param study: the memory test study
    :param records: its rows' finished runs, if already read (None: ``study_records``)
    :return: Markdown lines (empty until a POPGym job has finished)
    """
    records = study_records(study)[0] if records is None else records
    with_mmer = bool(study.report.get("readme_table", {}).get("mmer", True))
    return popgym_tables(study, records, seconds=False, with_mmer=with_mmer)[0]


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
    The README table's last two rows for a study that declares ``aggregate`` (``aggregate.aggregate_scores``, over
    the tasks complete so far): per row its IQM and the probability that ``ours`` ends above it, each with its 95%
    interval in brackets, and with ``reading: interval`` the declared verdict's reading (``ahead``, ``level``,
    ``behind``; ``aggregate.row_verdicts``) once the row and ``ours`` have every seed of every task; ``—`` for rows the
    aggregate does not read.

    :param study: the study
    :param records: its rows' finished runs
    :param names: row -> its column's name
    :param extra_columns: columns after the rows' (the reading's)
    :return: two Markdown lines, or none while no task is complete
    """
    settings = study.report["aggregate"]
    envs = [task.env for task in study.tasks]
    aggregate = aggregate_scores(settings, records, envs, study.seeds)
    if not aggregate.tasks:
        return []
    shown = "{:.2f} [{:.2f}, {:.2f}]".format
    iqm = [shown(*aggregate.iqm[row.name]) if row.name in aggregate.iqm else "—" for row in study.rows]
    improvement = [
        shown(*aggregate.improvement[row.name])
        if row.name in aggregate.improvement
        else ""
        if row.name in aggregate.iqm
        else "—"
        for row in study.rows
    ]
    if settings.get("reading") == "interval":  # each row's declared verdict, once it and ours have every seed
        verdicts = row_verdicts(settings, records, envs, study.seeds)
        improvement = [
            f"{cell}: {verdicts[row.name].reading.split()[0]}" if verdicts.get(row.name) else cell
            for row, cell in zip(study.rows, improvement)
        ]
    filler = ["—"] * extra_columns
    return [
        f"| **IQM** ({len(aggregate.tasks)} of {len(study.tasks)} tasks) | " + " | ".join(iqm + filler) + " |",
        f"| **P({names[settings['ours']]} ends above)** | " + " | ".join(improvement + filler) + " |",
    ]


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


def readme_verdict_line(study: Study, records: Records, finished: int, declared: int) -> list[str]:
    """
    A README bullet of a study's declared verdict (``report: {readme_verdict: {lead, labels}}`` beside an
    ``aggregate`` with ``reading: interval``): per row of ``against`` the reading of P(``ours`` > row) over every task
    with its 95% interval, once that row and ``ours`` have every declared seed (``aggregate.row_verdicts``), and the
    rows still waiting; then the same rows' readings by each of the aggregate's ``checks``.

    :param study: a study that declares ``aggregate`` and ``readme_verdict``
    :param records: its rows' finished runs
    :param finished: its finished jobs
    :param declared: its declared jobs
    :return: the bullet, wrapped at 120 characters (continuation lines indented by two spaces)
    """
    settings, aggregate_settings = study.report["readme_verdict"], study.report["aggregate"]
    if aggregate_settings.get("reading") != "interval":
        raise ValueError(f"study {study.name}: readme_verdict reads an aggregate declared with reading: interval")
    labels = study.labels | settings.get("labels", {})
    envs = [task.env for task in study.tasks]
    verdicts = row_verdicts(aggregate_settings, records, envs, study.seeds)
    lead = f"- {settings['lead']}, {finished} of its {declared} jobs"
    ours = labels.get(aggregate_settings["ours"], aggregate_settings["ours"])
    waiting = [labels.get(row, row) for row, verdict in verdicts.items() if verdict is None]
    if len(waiting) == len(verdicts):
        text = f"{lead}: the declared verdict against each row once it and {ours} have every seed of every task."
    else:
        score, named = SCORE_WORDS[aggregate_settings.get("score", "final")], lambda row: labels.get(row, row)
        text = f"{lead}: by P({ours} > row) [95% CI] of {score}, " + ", ".join(verdict_phrases(verdicts, named))
        text += f"; seeds missing for {', '.join(waiting)}." if waiting else "."
        # A check's rows are complete where the verdict's are: only the score differs.
        checks = []
        for check in aggregate_settings.get("checks", []):
            checked = row_verdicts({**aggregate_settings, "score": check["score"]}, records, envs, study.seeds)
            checks.append(f"by {SCORE_WORDS[check['score']]}, " + ", ".join(verdict_phrases(checked, named)))
        text += f" Checks, {'; '.join(checks)}." if checks else ""
    return textwrap.wrap(text, width=120, subsequent_indent="  ", break_long_words=False, break_on_hyphens=False)


def readme_pair_line(study: Study, records: Records, finished: int, declared: int) -> list[str]:
    """
    A README bullet of a study's ``pair`` rule (``report: {readme_pair: {lead, labels}}``): per task ``pair_reading``'s
    reading with both rows' median final returns and the probability that a seed of ``ours`` ends above one of
    ``theirs``, or that its seeds are missing.

    :param study: a study that declares ``pair`` and ``readme_pair``
    :param records: its rows' finished runs
    :param finished: its finished jobs
    :param declared: its declared jobs
    :return: the bullet, wrapped at 120 characters (continuation lines indented by two spaces)
    """
    if "pair" not in study.report:
        raise ValueError(f"study {study.name}: readme_pair reads the study's pair rule, and it declares none")
    settings, pair = study.report["readme_pair"], study.report["pair"]
    labels = study.labels | settings.get("labels", {})
    ours, theirs = (labels.get(pair[key], pair[key]) for key in ("ours", "theirs"))
    words, missing = [], []
    for task in study.tasks:
        reading = pair_reading(study, records, task.env)
        if reading.reading == "seeds missing":
            missing.append(task.env)
        else:
            medians = f"{reading.finals[pair['ours']]:.0f} vs {reading.finals[pair['theirs']]:.0f}"
            words.append(f"{reading.reading} on {task.env} ({medians}, P({ours} > {theirs}) {reading.improvement:.2f})")
    if missing:
        words.append(f"seeds missing on {', '.join(missing)}")
    text = f"- {settings['lead']}, {finished} of its {declared} jobs: {ours} vs {theirs}: " + "; ".join(words) + "."
    return textwrap.wrap(text, width=120, subsequent_indent="  ", break_long_words=False, break_on_hyphens=False)


# The report keys that give the README a part.
README_KEYS = ("readme_table", "readme_line", "readme_weight", "readme_verdict", "readme_pair", "readme_hidden_state")


def job_count(finished: int, declared: int) -> str:
    """:return: the README's count of a study's jobs, with the word that says whether every one has finished"""
    return (
        f"Complete: {finished} of its {declared} jobs."
        if finished == declared
        else (f"**Incomplete**: {finished} of its {declared} jobs so far.")
    )


def readme_parts(studies: dict[str, Study]) -> dict[str, str]:
    """
    The README's generated parts by marker name, per study that declares
    - ``readme_table``: ``<study> table`` (its ``popgym_readme_table`` if it declares ``popgym_table``, else its
      ``readme_return_table``) and ``<study> job count`` (unless ``readme_table: {job_count: false}``: another part
      counts them);
    - ``readme_line``: ``<study> readings``;
    - ``readme_weight``: ``<study> weight curve`` (its job count and the computed rule's outcome, ``weight_readme_lines``);
    - ``readme_verdict``: ``<study> verdict`` (``readme_verdict_line``);
    - ``readme_pair``: ``<study> pair`` (``readme_pair_line``);
    - ``readme_hidden_state: true``: ``<study> hidden state`` (its job count and ``hidden_state`` readings).

    :param studies: the declared studies
    :return: marker name -> content
    :raises ValueError: if a study with a README table has no finished job yet (the table would be empty)
    """
    parts = {}
    for study in studies.values():
        if not set(README_KEYS) & set(study.report):
            continue
        records, finished, declared = study_records(study)
        if "readme_table" in study.report:
            if not finished:
                raise ValueError(f"study {study.name} has no finished job: the README has no table of it to show")
            table = (
                popgym_readme_table(study, records)
                if study.report.get("popgym_table")
                else readme_return_table(study, records)
            )
            parts[f"{study.name} table"] = "\n".join(table)
            if study.report["readme_table"].get("job_count", True):  # false: another of its bullets counts them
                parts[f"{study.name} job count"] = job_count(finished, declared)
        if "readme_line" in study.report:
            parts[f"{study.name} readings"] = "\n".join(readme_readings_line(study, records, finished, declared))
        if "readme_verdict" in study.report:
            parts[f"{study.name} verdict"] = "\n".join(readme_verdict_line(study, records, finished, declared))
        if "readme_pair" in study.report:
            parts[f"{study.name} pair"] = "\n".join(readme_pair_line(study, records, finished, declared))
        if study.report.get("readme_hidden_state"):
            count = job_count(finished, declared)
            parts[f"{study.name} hidden state"] = "\n".join(readme_hidden_state_lines(study, records, count))
        if study.report.get("readme_weight"):
            parts[f"{study.name} weight curve"] = "\n".join(weight_readme_lines(study, records, job_count(finished, declared)))
    return parts


def write_readme(readme: str, studies: dict[str, Study]) -> str:
    """
    :param readme: the README's text
    :param studies: the declared studies
    :return: the README with every generated part (``readme_parts``) written between its markers, the rest unchanged
    :raises markers.MarkerError: for a part whose markers are missing or doubled, or a marker nothing generates
    """
    return write_between_markers(readme, readme_parts(studies), where="the README")
