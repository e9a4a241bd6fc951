"""
One section of RESULTS.md per declared study, from its declaration alone: its title, what it asks, its rule and
outcome (and those of its probe rows), what its ``report:`` keys ask for (one renderer per key, ``RENDERERS``, in
the order they print; docs/benchmarks.md says what each shows), a table of its rows on its tasks and its commands.
"""

from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

from .aggregates import Records
from .figures import study_curves_figure
from .full_task import full_task_lines
from .hidden_state import hidden_state_lines
from .memory import rerun_section
from .baselines import REFERENCE_POLICIES, reference_policy_lines
from .popgym import mmer_lines, popgym_table_lines, training_return_lines
from .aggregate import aggregate_lines
from .readings import reading_lines, stand_still_line
from .records import STUDIES, Study, study_records
from .rules import pair_lines, rule_check_lines, selection_lines
from .tables import configuration_table, paragraph
from .weight_curve import weight_curve_lines
from .time_to_result import job_days_line, time_figure, time_lines


class Section(NamedTuple):
    """
    What a study's renderers read.

    :param study: the study
    :param records: row -> env -> finished runs, on the tasks the section shows
    :param envs: those tasks (the tasks where one of the study's own jobs has finished)
    :param figures: where figures go, relative to RESULTS.md as ``figures/`` (None: draw none)
    """

    study: Study
    records: Records
    envs: list[str]
    figures: Path | None

    @property
    def labels(self) -> dict[str, str]:
        """Row -> its label in this study."""
        return self.study.labels


def _blank_after(lines: list[str]) -> list[str]:
    # Each renderer's paragraph or table is followed by a blank line; a renderer with nothing to say adds none.
    return [*lines, ""] if lines else []


def _twins(section: Section) -> list[str]:
    first = section.study.report["rerun_of"]
    twins = rerun_section(section.study.results, STUDIES[first].results, section.labels)
    intro = f'Each job beside its twin in `{first}` (same row, task and seed; "first run" is the twin, with its commit):'
    return [*paragraph(intro), "", *twins, ""] if twins else []


def _stand_still(section: Section) -> list[str]:
    lines = []
    for env, settings in section.study.report["stand_still"].items():
        if env in section.envs:
            lines += [*paragraph(stand_still_line(env, settings, section.records)), ""]
    return lines


def _time(section: Section) -> list[str]:
    settings, name, records = section.study.report["time"], section.study.name, section.records
    rows = [row.name for row in section.study.rows if row.name in records]
    tasks = [env for env in settings["tasks"] if env in section.envs]
    lines = [*time_lines(records, section.envs, rows, list(settings["at"]), section.labels), ""]
    if section.figures is not None and tasks:
        time_figure(records, tasks, rows, section.figures / f"time_{name}.png", section.labels)
        lines += [f"![return against wall-clock seconds](figures/time_{name}.png)", ""]
        lines += [job_days_line(records, tasks, rows), ""]
    return lines


def _curves(section: Section) -> list[str]:
    if section.figures is None:
        return []
    _, baselines = reference_policy_lines(REFERENCE_POLICIES)
    path = section.figures / f"curves_{section.study.name}.png"
    study_curves_figure(section.records, section.envs, path, section.labels, baselines)
    return [f"![learning curves](figures/{path.name})", ""]


def _aggregate(section: Section) -> list[str]:
    study = section.study
    figure = None if section.figures is None else section.figures / f"profiles_{study.name}.png"
    settings = study.report["aggregate"]
    return [*aggregate_lines(settings, section.records, section.envs, study.seeds, figure, section.labels), ""]


Renderer = Callable[[Section], list[str]]
# report key -> what it adds to the study's section, in the order the section prints them (above the rows' table).
RENDERERS: dict[str, Renderer] = {
    "rounds": lambda s: _blank_after(selection_lines(s.study, s.records, s.envs)),
    "weight_curve": lambda s: _blank_after(weight_curve_lines(s.study, s.records, s.envs, s.figures, s.labels)),
    "pair": lambda s: _blank_after(pair_lines(s.study, s.records, s.envs)),
    "mmer": lambda s: _blank_after(mmer_lines(s.study, s.records, s.envs)),
    "training_returns": lambda s: _blank_after(training_return_lines(s.records, s.envs)),
    "popgym_table": lambda s: _blank_after(popgym_table_lines(s.study, s.records)),
    "aggregate": _aggregate,
    "full_task": lambda s: _blank_after(full_task_lines(s.study, s.records, s.envs)),
    "hidden_state": lambda s: _blank_after(hidden_state_lines(s.study, s.records)),
    "rerun_of": _twins,
    "stand_still": _stand_still,
    "readings": lambda s: _blank_after(reading_lines(s.study, s.records, s.envs)),
    "time": _time,
    "curves": _curves,
}
# report keys that are settings of a renderer or of another part of the report, not renderers: key -> its reader.
SETTINGS = {
    "last": "rounds",
    "margin": "rounds",
    "done_when": "popgym_table",
    "digits": "the rows' table (configuration_table)",
    "joins": "records.study_records",
    "readme_table": "readme.readme_parts",
    "readme_line": "readme.readme_parts",
    "readme_weight": "readme.readme_parts",
    "readme_verdict": "readme.readme_parts",
    "readme_pair": "readme.readme_parts",
    "readme_hidden_state": "readme.readme_parts",
    "section": "assemble (learning: the main table; memory, rerun: a section of their own)",
    "level_within": "assemble (the main table's win/loss lines)",
}


def check_report_keys(study: Study) -> None:
    """
    :param study: a declared study
    :raises ValueError: naming the study, the key and the known keys, for a ``report:`` key that nothing reads
    """
    unknown = sorted(set(study.report) - set(RENDERERS) - set(SETTINGS))
    if unknown:
        known = ", ".join([*RENDERERS, *SETTINGS])
        raise ValueError(f"study {study.name}: unknown report key(s) {', '.join(map(repr, unknown))} (known: {known})")


def study_section(study: Study, figures: Path | None = None) -> list[str]:
    """
    The study's section: heading, description, rules and outcomes, its renderers' lines, its table and commands.

    :param study: a declared study
    :param figures: where its figures go, relative to RESULTS.md as ``figures/`` (None: none)
    :return: Markdown lines (empty until one of its own jobs has finished)
    :raises ValueError: for an unknown ``report:`` key (``check_report_keys``)
    """
    check_report_keys(study)
    every_task, finished, declared = study_records(study)  # the rule check judges rows on every declared task
    own = {cell.row.name for cell in study.cells() if cell.runs}
    envs = sorted({env for name in own for env in every_task.get(name, {})})
    if not envs:
        return []
    records = {name: {env: runs for env, runs in by_env.items() if env in envs} for name, by_env in every_task.items()}
    lines = [f"## {study.title}", "", *paragraph(study.description), ""]
    if study.rule:
        lines += [*paragraph(f"Rule (written before its jobs ran): {study.rule}"), ""]
    probes = [row for row in study.rows if row.rule]
    if probes:
        lines += ["Rows with a rule of their own (written before their jobs ran):", ""]
        for row in probes:
            tasks = f" ({', '.join(row.tasks)})" if row.tasks else ""
            lines.append(f"- `{row.name}`{tasks}: {row.rule} Outcome: {row.outcome or 'not yet.'}")
        lines.append("")
    lines += [*paragraph(f"Outcome: {study.outcome or 'not yet.'}"), ""]
    if finished < declared:
        lines += [f"Jobs finished so far: {finished} of {declared}.", ""]
    if study.rule_check:
        lines += [*rule_check_lines(study.rule_check, every_task, [task.env for task in study.tasks]), ""]
    section = Section(study, records, envs, figures)
    for key, render in RENDERERS.items():
        if study.report.get(key):
            lines += render(section)
    references = tuple(row.name for row in study.rows if row.name not in own)
    digits = study.report.get("digits")
    digits = None if digits is None else int(digits)
    return [*lines, *configuration_table(records, section.labels, references=references, digits=digits)]
