"""
A study's declared readings by kind of hidden state (``report: hidden_state``): on each group of tasks (e.g. the
velocities-hidden ``-P`` tasks), per declared comparison of two rows (e.g. GRU-PPO against PPO: does memory pay
there?), the probability that a run of the first ends above a run of the second on the same task, with rliable's
95% stratified-bootstrap interval over the group's tasks x seeds, read as the aggregate's verdicts are (``aggregate.verdict``).

A compared "row" may be a different study row on different tasks (PPO's entry on Ant is not its entry elsewhere): the
declaration's ``rows`` maps a name to a study row, or to a study row per task.
"""

import textwrap
from typing import NamedTuple

from .aggregate import score_matrix, verdict
from .aggregates import Records, final_return
from .records import Study
from .rules import has_every_seed
from .tables import paragraph


class HiddenStateReading(NamedTuple):
    """
    :param group: the group of tasks, as declared (e.g. ``velocities hidden (-P)``)
    :param question: the comparison's name, as declared (e.g. ``memory pays``)
    :param ours: the first compared row's declared name
    :param theirs: the second's
    :param tasks: the group's tasks
    :param missing: the group's tasks where either row lacks a declared seed (the reading waits for them)
    :param improvement: P(a run of ``ours`` > one of ``theirs``) with its 95% interval; None while ``missing``
    :param reading: ``ahead of``, ``level with`` or ``behind``; ``seeds missing`` while ``missing``
    """

    group: str
    question: str
    ours: str
    theirs: str
    tasks: list[str]
    missing: list[str]
    improvement: tuple[float, float, float] | None
    reading: str


def study_row(settings: dict, name: str, env: str) -> str:
    """
    :param settings: the declaration's ``hidden_state``
    :param name: a compared row's declared name (a key of its ``rows``)
    :param env: a task
    :return: the study row that ``name`` is on ``env``
    """
    row = settings["rows"][name]
    return row if isinstance(row, str) else row[env]


def check_hidden_state(study: Study) -> None:
    """
    :param study: a study that declares ``report: hidden_state``
    :raises ValueError: naming the study and what is wrong, for a group task that is not one of the study's tasks, a
        comparison of a name that ``rows`` does not declare, or a name that maps to no row (or to a row that does
        not run there) on a task of a group
    """
    settings = study.report["hidden_state"]
    tasks = {task.env for task in study.tasks}
    rows = {row.name: row for row in study.rows}
    for group, envs in settings["groups"].items():
        unknown = sorted(set(envs) - tasks)
        if unknown:
            raise ValueError(f"study {study.name}: hidden_state group {group!r} names tasks it does not run: {unknown}")
    for question, pair in settings["comparisons"].items():
        if len(pair) != 2 or len(set(pair)) != 2 or not set(pair) <= set(settings["rows"]):
            raise ValueError(
                f"study {study.name}: hidden_state comparison {question!r} must name two different rows of "
                f"{sorted(settings['rows'])}, not {pair}"
            )
    for name, mapping in settings["rows"].items():
        for envs in settings["groups"].values():
            for env in envs:
                row = mapping if isinstance(mapping, str) else mapping.get(env)
                if row not in rows or not rows[row].shows(env):
                    raise ValueError(f"study {study.name}: hidden_state row {name!r} is no row of the study on {env}: {row!r}")


def hidden_state_readings(study: Study, records: Records) -> list[HiddenStateReading]:
    """
    The declared readings, per group then per comparison. A group is read once both rows have every declared seed
    on every task of it (only those seeds count): an interval over fewer runs would claim what they cannot say.

    :param study: a study that declares ``report: hidden_state: {groups, rows, comparisons, why}``
    :param records: its rows' finished runs
    :return: one reading per (group, comparison), in the declaration's order
    """
    check_hidden_state(study)
    settings, seeds = study.report["hidden_state"], study.seeds
    readings = []
    for group, envs in settings["groups"].items():
        for question, (ours, theirs) in settings["comparisons"].items():
            pair = {name: {env: study_row(settings, name, env) for env in envs} for name in (ours, theirs)}
            missing = [env for env in envs if not all(has_every_seed(records, on[env], [env], seeds) for on in pair.values())]
            improvement, reading = None, "seeds missing"
            if not missing:
                read = verdict(*(score_matrix(records, pair[name], envs, seeds, final_return) for name in (ours, theirs)))
                improvement, reading = read.improvement, read.reading
            readings.append(HiddenStateReading(group, question, ours, theirs, list(envs), missing, improvement, reading))
    return readings


def _words(reading: HiddenStateReading) -> str:
    # RESULTS.md's: the question, then the rows' reading with P and its interval.
    if reading.improvement is None:
        return f"{reading.question}? {reading.ours} vs {reading.theirs}: seeds missing on {', '.join(reading.missing)}"
    value, low, high = reading.improvement
    return f"{reading.question}? {reading.ours} {reading.reading} {reading.theirs} ({value:.2f} [{low:.2f}, {high:.2f}])"


def _short_words(reading: HiddenStateReading) -> str:
    # The README's (its lines are few): the rows and the reading's word, with P and its interval.
    if reading.improvement is None:
        return f"{reading.ours} vs {reading.theirs}: seeds missing"
    value, low, high = reading.improvement
    word = reading.reading.split()[0]  # "ahead", "level" or "behind"
    return f"{reading.ours} vs {reading.theirs}: {word} ({value:.2f} [{low:.2f}, {high:.2f}])"


def hidden_state_lines(study: Study, records: Records) -> list[str]:
    """
    RESULTS.md's lines of the declared readings (``hidden_state_readings``): the rule's reason, then a line per group.

    :param study: a study that declares ``report: hidden_state``
    :param records: its rows' finished runs
    :return: Markdown lines
    """
    settings = study.report["hidden_state"]
    readings = hidden_state_readings(study, records)
    lines = [*paragraph(settings["why"]), ""]
    for group, envs in settings["groups"].items():
        ours = [reading for reading in readings if reading.group == group]
        lines.append(f"- {group} ({', '.join(envs)}), by P(first > second) [95% CI]: " + "; ".join(map(_words, ours)) + ".")
    return lines


def readme_hidden_state_lines(study: Study, records: Records, count: str) -> list[str]:
    """
    The README's lines of the declared readings: the study's job count, then a bullet per group with each
    comparison's question and reading (one phrase while no comparison of the group is complete).

    :param study: a study that declares ``report: hidden_state``
    :param records: its rows' finished runs
    :param count: the study's job count, as the README words it
    :return: the lines, wrapped at 120 characters (continuation lines indented by two spaces)
    """
    readings = hidden_state_readings(study, records)
    lines = [f"{count} By kind of hidden state, P(first ends above second) [95% CI]:"]
    for group, envs in study.report["hidden_state"]["groups"].items():
        ours = [reading for reading in readings if reading.group == group]
        if all(reading.improvement is None for reading in ours):
            words = f"the declared readings once every row has every seed of {', '.join(envs)}"
        else:
            words = "; ".join(map(_short_words, ours))
        text = f"- {group}: {words}."
        lines += textwrap.wrap(text, width=120, subsequent_indent="  ", break_long_words=False, break_on_hyphens=False)
    return lines
