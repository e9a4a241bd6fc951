"""
Studies as data: one YAML file per study under ``benchmarks/studies/``, read by the runner (``learning.py --study``),
the report and the Makefile.

A study names its rows (a base config file and ``-params`` overrides), its tasks, seeds, budget and evaluation, the
folder its results go to and, for a selection or a probe, the rule it is judged by (written before its jobs ran) and,
once run, its outcome. A row whose jobs belong to another study names that study's folders (``results_from``) or the
row whose jobs they are (``jobs_of``) and is not run again there. See docs/benchmarks.md.
"""

import ast
import itertools
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from study_checks import check_aggregate, check_rule_rows

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
STUDIES = HERE / "studies"
KINDS = ("study", "selection", "probe")
# An override ``policy_kwargs.KEY:VALUE`` sets one key of the task's entry's policy_kwargs (one factor at a time
# without restating the entry's net, which differs between tasks).
POLICY_KWARGS_PREFIX = "policy_kwargs."
# The key of a per-task mapping (results_from, jobs_of, seeds) that stands for every task not named.
DEFAULT = "default"
ROW_FIELDS = ("config", "overrides", "label", "colour", "results_from", "tasks", "seeds", "jobs_of", "rule", "outcome")


@dataclass(frozen=True)
class Row:
    """
    One row of a study.

    :param name: the row's name (its result files are ``<name>__<env>__<seed>.json``)
    :param config: the config file it starts from (a name of ``learning.CONFIG``) or a benchmark variant
    :param overrides: rl-zoo ``-params`` overrides, applied to every task
    :param label: what tables and figures call it
    :param colour: its colour in figures (None: the figure picks one)
    :param results_from: task (or ``default``) -> the folder that already holds its jobs (they are not run again)
    :param tasks: the study's tasks this row runs on (None: all of them)
    :param seeds: task (or ``default``) -> its seeds there, where they are not the study's (e.g. a probe stopped once
        its first seeds decided its rule)
    :param jobs_of: task (or ``default``) -> the row whose job files are this row's there (e.g. the probe that became
        the shipped entry); those jobs are that row's, not run again under this name
    :param rule: for a probe row inside a study, the rule it is judged by, written before its jobs ran
    :param outcome: what that rule gave
    """

    name: str
    config: str
    overrides: tuple[str, ...] = ()
    label: str = ""
    colour: str | None = None
    results_from: dict[str, str] = field(default_factory=dict)
    tasks: tuple[str, ...] | None = None
    seeds: dict[str, tuple[int, ...]] = field(default_factory=dict)
    jobs_of: dict[str, str] = field(default_factory=dict)
    rule: str | None = None
    outcome: str | None = None

    def results_folder(self, env: str, study_results: Path) -> Path:
        """Where the row's job on ``env`` writes (or, with ``results_from``, already wrote) its result."""
        folder = self.results_from.get(env, self.results_from.get(DEFAULT))
        return study_results if folder is None else ROOT / folder

    def source(self, env: str) -> str:
        """The name in the file names of this row's jobs on ``env`` (its own, or the ``jobs_of`` row's)."""
        return self.jobs_of.get(env, self.jobs_of.get(DEFAULT, self.name))

    def seeds_on(self, env: str, study_seeds: tuple[int, ...]) -> tuple[int, ...]:
        """The seeds of this row on ``env``: its own there, else the study's."""
        return self.seeds.get(env, self.seeds.get(DEFAULT, study_seeds))

    def shows(self, env: str) -> bool:
        """Whether the study's table has this row on ``env``."""
        return self.tasks is None or env in self.tasks

    def runs(self, env: str) -> bool:
        """Whether the study runs this row's job on ``env`` itself (not another study's or another row's jobs)."""
        borrowed = any(env in mapping or DEFAULT in mapping for mapping in (self.results_from, self.jobs_of))
        return self.shows(env) and not borrowed


@dataclass(frozen=True)
class Task:
    """
    :param env: the env id
    :param budget: environment steps per job
    :param eval_freq: steps between evaluations
    :param eval_episodes: episodes per evaluation
    :param results: the folder this task's jobs write to, where it is not the study's (None: the study's)
    :param memory_entry: train with the config files' shared memory entry instead of the task's own
        (``python -m sb3_ais.zoo train --memory-entry``)
    """

    env: str
    budget: int
    eval_freq: int
    eval_episodes: int
    results: Path | None = None
    memory_entry: bool = False


@dataclass(frozen=True)
class Cell:
    """
    What a study shows of one row on one task: the job files ``<source>__<env>__<seed>.json`` in ``folder``.

    :param row: the row
    :param task: the task
    :param seeds: the seeds
    :param folder: where the files are (or go)
    :param source: the name in the file names (the row's, or its ``jobs_of`` row's)
    :param runs: whether this study runs them (False: another study's or row's jobs)
    """

    row: Row
    task: Task
    seeds: tuple[int, ...]
    folder: Path
    source: str
    runs: bool

    def paths(self) -> list[Path]:
        """The job files of this cell, one per seed."""
        return [self.folder / f"{self.source}__{self.task.env}__{seed}.json" for seed in self.seeds]


@dataclass(frozen=True)
class Study:
    """
    A declared study (``benchmarks/studies/<name>.yml``).

    :param name: the file's stem
    :param kind: ``study``, ``selection`` or ``probe``
    :param description: what it asks
    :param results: the folder its jobs write to
    :param seeds: the seeds every (row, task) runs
    :param tasks: its tasks with their budgets and evaluation
    :param rows: its rows
    :param rule: for a selection or probe, the rule it is judged by, written before its jobs ran
    :param outcome: what the rule gave, once the jobs ran (None: not yet); a study with an outcome is finished
    :param title: the heading of its section in RESULTS.md (default: its name)
    :param report: settings for the report only (benchmarks/reporting reads them; e.g. ``rounds`` of a selection)
    :param rule_check: how the rule is computed from the results (a function of ``benchmarks/reporting/rules.py`` and its
        arguments), where the declaration names one; kept as written
    :param code: row name (or ``default``) -> the repository paths whose content decides the row's numbers (its jobs
        record their fingerprint and the runner keeps a row on one code; ``benchmarks/code_identity.py``); empty: the
        study declares none (the studies declared before the rule)
    """

    name: str
    kind: str
    description: str
    results: Path
    seeds: tuple[int, ...]
    tasks: tuple[Task, ...]
    rows: tuple[Row, ...]
    rule: str | None = None
    outcome: str | None = None
    title: str = ""
    report: dict[str, Any] = field(default_factory=dict)
    rule_check: Any = None
    code: dict[str, tuple[str, ...]] = field(default_factory=dict)

    @property
    def labels(self) -> dict[str, str]:
        """Row name -> its label in this study's tables and figures."""
        return {row.name: row.label for row in self.rows}

    def row(self, name: str) -> Row:
        """:return: the row called ``name``"""
        for row in self.rows:
            if row.name == name:
                return row
        raise KeyError(f"study {self.name!r} has no row {name!r} (rows: {', '.join(r.name for r in self.rows)})")

    def task(self, env: str) -> Task:
        """:return: the task on ``env``"""
        for task in self.tasks:
            if task.env == env:
                return task
        raise KeyError(f"study {self.name!r} has no task {env!r}")

    def folder(self, row: Row, task: Task) -> Path:
        """Where ``row``'s jobs on ``task`` are: its ``results_from`` folder, else the task's, else the study's."""
        return row.results_folder(task.env, task.results or self.results)

    def cells(self) -> list[Cell]:
        """Every (row, task) the study shows, rows in declaration order, with where its job files are."""
        return [
            Cell(
                row, task, row.seeds_on(task.env, self.seeds), self.folder(row, task), row.source(task.env), row.runs(task.env)
            )
            for row in self.rows
            for task in self.tasks
            if row.shows(task.env)
        ]

    def jobs(self) -> list[tuple[Row, Task, int]]:
        """
        Every (row, task, seed) job this study runs itself (not those with ``results_from`` or ``jobs_of``), seeds
        outermost, so that a study stopped early has complete rows for its first seeds.
        """
        extra = sorted({seed for cell in self.cells() for seed in cell.seeds} - set(self.seeds))
        seeds = [*self.seeds, *extra]
        return [
            (row, task, seed)
            for seed, task, row in itertools.product(seeds, self.tasks, self.rows)
            if row.runs(task.env) and seed in row.seeds_on(task.env, self.seeds)
        ]


def _task(env: str, settings: dict[str, Any] | None, defaults: dict[str, Any], where: str) -> Task:
    merged = {**defaults, **(settings or {})}
    unknown = set(merged) - {"budget", "eval_freq", "eval_episodes", "results", "memory_entry"}
    if unknown:
        raise ValueError(f"{where}: task {env} has unknown settings {sorted(unknown)}")
    results = ROOT / merged["results"] if merged.get("results") else None
    memory_entry = merged.get("memory_entry", False)
    if not isinstance(memory_entry, bool):
        raise ValueError(f"{where}: task {env}'s memory_entry must be true or false, got {memory_entry!r}")
    budget, eval_freq, eval_episodes = (int(merged[key]) for key in ("budget", "eval_freq", "eval_episodes"))
    task = Task(env, budget, eval_freq, eval_episodes, results, memory_entry)
    if not 0 < task.eval_freq <= task.budget or task.eval_episodes < 1:
        raise ValueError(f"{where}: task {env} needs 0 < eval_freq <= budget and eval_episodes >= 1, got {task}")
    return task


def _per_task(value: Any, tasks: set[str], what: str, where: str) -> dict[str, Any]:
    """A per-task mapping (``{task or default: value}``); a value that is not a mapping stands for every task."""
    mapping = dict(value) if isinstance(value, dict) else {DEFAULT: value}
    unknown = set(mapping) - tasks - {DEFAULT}
    if unknown:
        raise ValueError(f"{where}: {what} names tasks the study does not have: {sorted(unknown)}")
    return mapping


def _row(name: str, row: dict[str, Any], tasks: set[str], where: str) -> Row:
    unknown = set(row) - set(ROW_FIELDS)
    if unknown or "config" not in row:
        raise ValueError(f"{where}: row {name} needs a config and takes only {', '.join(ROW_FIELDS[1:])}")
    if row.get("tasks") is not None and not set(row["tasks"]) <= tasks:
        raise ValueError(f"{where}: row {name} names tasks the study does not have: {set(row['tasks']) - tasks}")
    seeds = {} if row.get("seeds") is None else _per_task(row["seeds"], tasks, f"row {name}'s seeds", where)
    return Row(
        name=name,
        config=row["config"],
        overrides=tuple(row.get("overrides", ())),
        label=row.get("label", name),
        colour=row.get("colour"),
        results_from=_per_task(row.get("results_from", {}), tasks, f"row {name}'s results_from", where),
        tasks=None if row.get("tasks") is None else tuple(row["tasks"]),
        seeds={task: tuple(int(seed) for seed in values) for task, values in seeds.items()},
        jobs_of=_per_task(row.get("jobs_of", {}), tasks, f"row {name}'s jobs_of", where),
        rule=_text(row.get("rule")),
        outcome=_text(row.get("outcome")),
    )


def _text(value: Any) -> str | None:
    """Prose from YAML on one line (folded or literal blocks alike), None for an empty field."""
    return " ".join(str(value).split()) if value else None


# What a declaration's ``report:`` may ask for (docs/benchmarks.md): a misspelt setting is an error, not a silent no-op.
REPORT_KEYS = (
    *("rounds", "last", "margin", "pair", "joins", "mmer", "digits", "training_returns", "popgym_table", "done_when"),
    *("readme_table", "curves", "aggregate", "stand_still", "readings", "time", "rerun_of", "section", "level_within"),
    *("readme_line", "weight_curve", "readme_weight", "full_task", "readme_verdict", "readme_pair", "hidden_state"),
    "readme_hidden_state",
)


def load_study(path: Path) -> Study:
    """
    Read one study declaration, with an error naming the file and the field for anything malformed.

    :param path: ``benchmarks/studies/<name>.yml``
    :return: the study
    """
    data = yaml.safe_load(path.read_text())
    where = str(path.relative_to(ROOT)) if path.is_relative_to(ROOT) else str(path)
    required = {"kind", "description", "results", "seeds", "tasks", "rows", "budget", "eval_freq", "eval_episodes"}
    missing = required - set(data)
    if missing:
        raise ValueError(f"{where}: missing {sorted(missing)}")
    unknown = set(data) - required - {"rule", "outcome", "title", "report", "rule_check", "code"}
    if unknown:
        raise ValueError(f"{where}: unknown fields {sorted(unknown)}")
    if data["kind"] not in KINDS:
        raise ValueError(f"{where}: kind must be one of {KINDS}, got {data['kind']!r}")
    rows_data = data["rows"]
    if data["kind"] != "study" and not (data.get("rule") or any(row.get("rule") for row in rows_data.values())):
        raise ValueError(f"{where}: a {data['kind']} needs its rule, written before its jobs run")
    if not isinstance(data.get("report", {}), dict):
        raise ValueError(f"{where}: report must be a mapping of report settings")
    unknown_report = set(data.get("report") or {}) - set(REPORT_KEYS)
    if unknown_report:
        raise ValueError(f"{where}: unknown report settings {sorted(unknown_report)} (known: {', '.join(REPORT_KEYS)})")
    defaults = {key: data[key] for key in ("budget", "eval_freq", "eval_episodes")}
    tasks = set(data["tasks"])
    code = data.get("code") or {}
    if not isinstance(code, dict) or not all(isinstance(paths, list) and paths for paths in code.values()):
        raise ValueError(f"{where}: code must map a row (or default) to a non-empty list of repository paths")
    unknown_rows = set(code) - set(rows_data) - {DEFAULT}
    if unknown_rows:
        raise ValueError(f"{where}: code names rows the study does not have: {sorted(unknown_rows)}")
    uncovered = sorted(set(rows_data) - set(code)) if code and DEFAULT not in code else []
    if uncovered:
        raise ValueError(f"{where}: code declares no paths for rows {uncovered} (give them their own, or a default)")
    rows = tuple(_row(name, row, tasks, where) for name, row in rows_data.items())
    check_aggregate((data.get("report") or {}).get("aggregate"), rows, tasks, where)
    check_rule_rows(data.get("rule_check"), set(rows_data), where)
    return Study(
        name=path.stem,
        kind=data["kind"],
        description=_text(data["description"]) or "",
        results=ROOT / data["results"],
        seeds=tuple(int(seed) for seed in data["seeds"]),
        tasks=tuple(_task(env, settings, defaults, where) for env, settings in data["tasks"].items()),
        rows=rows,
        rule=_text(data.get("rule")),
        outcome=_text(data.get("outcome")),
        title=_text(data.get("title")) or path.stem,
        report=dict(data.get("report") or {}),
        rule_check=data.get("rule_check"),
        code={row: tuple(str(path) for path in paths) for row, paths in code.items()},
    )


def load_studies(folder: Path = STUDIES) -> dict[str, Study]:
    """:return: every declared study, by name"""
    return {path.stem: load_study(path) for path in sorted(folder.glob("*.yml"))}


def expand_policy_kwargs_overrides(overrides: list[str], policy_kwargs: str | None) -> list[str]:
    """
    Turn ``policy_kwargs.KEY:VALUE`` overrides into one ``policy_kwargs:dict(...)`` override: the entry's own
    ``policy_kwargs`` with those keys set (later ones win), so that a row changes one key on every task.

    :param overrides: rl-zoo ``-params`` overrides, some of the form ``policy_kwargs.KEY:VALUE``
    :param policy_kwargs: the task's config entry's ``policy_kwargs`` string (``"dict(...)"``), or None
    :return: the overrides with the ``policy_kwargs.`` ones replaced by a single ``policy_kwargs:`` one
    """
    keyed = [o for o in overrides if o.startswith(POLICY_KWARGS_PREFIX)]
    if not keyed:
        return list(overrides)
    if any(o.startswith("policy_kwargs:") for o in overrides):
        raise ValueError(f"overrides set policy_kwargs both whole and by key: {overrides}")
    entry = ast.parse(policy_kwargs or "dict()", mode="eval").body
    if not (isinstance(entry, ast.Call) and isinstance(entry.func, ast.Name) and entry.func.id == "dict" and not entry.args):
        raise ValueError(f"policy_kwargs {policy_kwargs!r} is not a dict(...) expression; set it whole instead")
    values = {keyword.arg: ast.unparse(keyword.value) for keyword in entry.keywords}
    for override in keyed:
        key, value = override.removeprefix(POLICY_KWARGS_PREFIX).split(":", 1)
        values[key] = value
    merged = "dict(" + ", ".join(f"{key}={value}" for key, value in values.items()) + ")"
    return [o for o in overrides if not o.startswith(POLICY_KWARGS_PREFIX)] + [f"policy_kwargs:{merged}"]
