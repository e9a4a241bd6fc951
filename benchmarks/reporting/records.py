"""
Reading job files (``benchmarks/learning.py`` writes one JSON file per (row, task, seed)) and the declared studies'
rows, labels and colours (``benchmarks/studies/*.yml``).
"""

import json
import sys
from collections import defaultdict
from collections.abc import Mapping
from pathlib import Path


HERE = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(HERE))
from learning import frame_stack_size  # noqa: E402
from studies import Study, load_studies  # noqa: E402

STUDIES = load_studies()
# The studies whose folders the main table reads (``report: {section: learning}``), and the folders.
MAIN_STUDIES = [study for study in STUDIES.values() if study.report.get("section") == "learning"]
MAIN_FOLDERS = list(dict.fromkeys(study.results for study in MAIN_STUDIES))


def _named_studies() -> list[Study]:
    """The studies whose rows name the main table's and the memory section's rows: theirs, and those sharing a folder."""
    return [
        study
        for study in STUDIES.values()
        if study.report.get("section") in ("learning", "memory") or study.results in MAIN_FOLDERS
    ]


def _first(attribute: str) -> dict[str, str]:
    values: dict[str, str] = {}
    for study in _named_studies():
        for row in study.rows:
            if getattr(row, attribute):
                values.setdefault(row.name, getattr(row, attribute))
    return values


# Row name -> display name, in table order (the declarations' order, first declaration of a name wins), and colour.
LABELS = _first("label")
COLORS = _first("colour")


def legend_label(algo: str, n_seeds: int, labels: Mapping[str, str] | None = None) -> str:
    """:return: a figure legend's entry: the row's display name (``label``) and its number of seeds"""
    return f"{label(algo, labels)} ({n_seeds} seed{'' if n_seeds == 1 else 's'})"


def label(algo: str, labels: Mapping[str, str] | None = None) -> str:
    """
    The display name of a benchmark algorithm (``ppo_frame_stack_<k>`` for any k).

    :param algo: the row name
    :param labels: a study's own row labels, used first (a row name means another configuration in another study:
        ``ais_ppo`` is the former memory entry in the memory studies, the shipped MuJoCo entries elsewhere)
    :return: the name to show
    """
    if labels and algo in labels:
        return labels[algo]
    if algo in LABELS:
        return LABELS[algo]
    size = frame_stack_size(algo)
    return algo if size is None else f"PPO, {size} frames"


def memory_rows(algos: set[str]) -> list[str]:
    """The memory study's rows in table order: PPO, frame-stacked PPO by stack size, RecurrentPPO, GRU-PPO, AISPPO."""
    stacks = {a for a in algos | {"ppo_frame_stack_4", "ppo_frame_stack_16"} if frame_stack_size(a) is not None}
    return ["ppo", *sorted(stacks, key=frame_stack_size), "ppo_lstm", "gru_ppo", "ais_ppo"]


def has_jobs(folder: Path) -> bool:
    """Whether ``folder`` holds job files."""
    return folder.exists() and any(folder.glob("*.json"))


def read_by_algo_and_env(folder: Path) -> dict[str, dict[str, list[dict]]]:
    """Every job file in ``folder``: algo -> env -> records, in file-name order."""
    records: dict[str, dict[str, list[dict]]] = defaultdict(lambda: defaultdict(list))
    for path in sorted(folder.glob("*.json")):
        record = json.loads(path.read_text())
        records[record["algo"]][record["env"]].append(record)
    return records


def study_records(study: Study) -> tuple[dict[str, dict[str, list[dict]]], int, int]:
    """
    The finished jobs of a declared study, as its rows show them: for each row and task the files of its declared
    seeds (its own, or those its ``results_from`` / ``jobs_of`` name, under the row's own name) of the task's budget;
    for the rows it runs, also every seed in the folders that ``report: {joins: [...]}`` names (seeds of the same
    jobs run by another study).

    :param study: the study
    :return: ``(row -> env -> records sorted by seed, jobs of its own finished, jobs of its own declared)``
    """
    records: dict[str, dict[str, list[dict]]] = defaultdict(dict)
    joins = [HERE.parent / folder for folder in study.report.get("joins", [])]
    finished = declared = 0
    for cell in study.cells():
        paths = cell.paths()
        if cell.runs:
            declared += len(paths)
            paths += [p for folder in joins for p in sorted(folder.glob(f"{cell.source}__{cell.task.env}__*.json"))]
        by_seed: dict[int, dict] = {}
        for path in paths:
            if not path.exists():
                continue
            record = json.loads(path.read_text())
            if record["budget"] != cell.task.budget or record["seed"] in by_seed:
                continue  # another study's job on the same files' names, or a seed already read
            by_seed[record["seed"]] = {**record, "algo": cell.row.name}
            finished += cell.runs and path.parent == cell.folder
        if by_seed:
            records[cell.row.name][cell.task.env] = [by_seed[seed] for seed in sorted(by_seed)]
    return records, finished, declared
