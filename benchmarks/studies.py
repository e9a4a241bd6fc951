"""
Studies as data: one YAML file per study under ``benchmarks/studies/``, read by the runner (``learning.py --study``),
the report and the Makefile.

A study names its rows (a base config file and ``-params`` overrides), its tasks, seeds, budget and evaluation, the
folder its results go to and, for a selection or a probe, the rule it is judged by (written before its jobs ran) and,
once run, its outcome. A row whose jobs belong to another study names that study's folders (``results_from``) and is
not run again. See docs/benchmarks.md.
"""

import ast
import itertools
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
STUDIES = HERE / "studies"
KINDS = ("study", "selection", "probe")
# An override ``policy_kwargs.KEY:VALUE`` sets one key of the task's entry's policy_kwargs (one factor at a time
# without restating the entry's net, which differs between tasks).
POLICY_KWARGS_PREFIX = "policy_kwargs."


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
    """

    name: str
    config: str
    overrides: tuple[str, ...] = ()
    label: str = ""
    colour: str | None = None
    results_from: dict[str, str] = field(default_factory=dict)
    tasks: tuple[str, ...] | None = None

    def results_folder(self, env: str, study_results: Path) -> Path:
        """Where the row's job on ``env`` writes (or, with ``results_from``, already wrote) its result."""
        folder = self.results_from.get(env, self.results_from.get("default"))
        return study_results if folder is None else ROOT / folder


@dataclass(frozen=True)
class Task:
    """
    :param env: the env id
    :param budget: environment steps per job
    :param eval_freq: steps between evaluations
    :param eval_episodes: episodes per evaluation
    """

    env: str
    budget: int
    eval_freq: int
    eval_episodes: int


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
    :param outcome: what the rule gave, once the jobs ran (None: not yet)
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

    def row(self, name: str) -> Row:
        """:return: the row called ``name``"""
        for row in self.rows:
            if row.name == name:
                return row
        raise KeyError(f"study {self.name!r} has no row {name!r} (rows: {', '.join(r.name for r in self.rows)})")

    def jobs(self) -> list[tuple[Row, Task, int]]:
        """
        Every (row, task, seed) job this study runs itself (rows with ``results_from`` are not run), seeds outermost,
        so that a study stopped early has complete rows for its first seeds.
        """
        return [
            (row, task, seed)
            for seed, task, row in itertools.product(self.seeds, self.tasks, self.rows)
            if not row.results_from and (row.tasks is None or task.env in row.tasks)
        ]


def _task(env: str, settings: dict[str, Any] | None, defaults: dict[str, Any], where: str) -> Task:
    merged = {**defaults, **(settings or {})}
    unknown = set(merged) - {"budget", "eval_freq", "eval_episodes"}
    if unknown:
        raise ValueError(f"{where}: task {env} has unknown settings {sorted(unknown)}")
    task = Task(env, int(merged["budget"]), int(merged["eval_freq"]), int(merged["eval_episodes"]))
    if not 0 < task.eval_freq <= task.budget or task.eval_episodes < 1:
        raise ValueError(f"{where}: task {env} needs 0 < eval_freq <= budget and eval_episodes >= 1, got {task}")
    return task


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
    unknown = set(data) - required - {"rule", "outcome"}
    if unknown:
        raise ValueError(f"{where}: unknown fields {sorted(unknown)}")
    if data["kind"] not in KINDS:
        raise ValueError(f"{where}: kind must be one of {KINDS}, got {data['kind']!r}")
    if data["kind"] != "study" and not data.get("rule"):
        raise ValueError(f"{where}: a {data['kind']} needs its rule, written before its jobs run")
    defaults = {key: data[key] for key in ("budget", "eval_freq", "eval_episodes")}
    rows = []
    for name, row in data["rows"].items():
        unknown = set(row) - {"config", "overrides", "label", "colour", "results_from", "tasks"}
        if unknown or "config" not in row:
            raise ValueError(
                f"{where}: row {name} needs a config and takes only overrides, label, colour, results_from, tasks"
            )
        if row.get("tasks") is not None and not set(row["tasks"]) <= set(data["tasks"]):
            raise ValueError(
                f"{where}: row {name} names tasks the study does not have: {set(row['tasks']) - set(data['tasks'])}"
            )
        rows.append(
            Row(
                name=name,
                config=row["config"],
                overrides=tuple(row.get("overrides", ())),
                label=row.get("label", name),
                colour=row.get("colour"),
                results_from=dict(row.get("results_from", {})),
                tasks=None if row.get("tasks") is None else tuple(row["tasks"]),
            )
        )
    return Study(
        name=path.stem,
        kind=data["kind"],
        description=" ".join(str(data["description"]).split()),
        results=ROOT / data["results"],
        seeds=tuple(int(seed) for seed in data["seeds"]),
        tasks=tuple(_task(env, settings, defaults, where) for env, settings in data["tasks"].items()),
        rows=tuple(rows),
        rule=data.get("rule"),
        outcome=data.get("outcome"),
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
