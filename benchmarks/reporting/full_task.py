"""
A partially observed study beside the full tasks (``report: full_task``): per task and row, its median final return,
the same row's median on the full task where a declared study of the full tasks has it, and how much of that return
the row keeps, (partial − random) / (full − random), random being the uniform random policy's mean return (the
same on a task and its partially observed id: the wrappers change the observation only).
"""

from collections.abc import Mapping, Sequence

from .aggregate import read_random_scores
from .aggregates import Records, final_return
from .records import STUDIES, Study, study_records
from .rules import median_over_seeds

POMDP_SUFFIXES = ("-P-v5", "-V-v5")


def full_task(env: str) -> str:
    """
    :param env: a partially observed id (``<Task>-P-v5`` or ``<Task>-V-v5``)
    :return: its full task's id (``<Task>-v5``)
    :raises ValueError: for an id that is neither
    """
    for suffix in POMDP_SUFFIXES:
        if env.endswith(suffix):
            return env.removesuffix(suffix) + "-v5"
    raise ValueError(f"{env!r} is not a partially observed id (<Task>-P-v5 or <Task>-V-v5)")


def kept_share(partial: float, full: float, random: float) -> float | None:
    """
    :return: (partial − random) / (full − random), the share of the full task's return above random that the row keeps;
        None where the full task's median is not above random (no scale)
    """
    return None if full <= random else (partial - random) / (full - random)


def full_task_source(source: Sequence[str] | Mapping[str, Sequence[str]], base: str) -> tuple[str, str] | None:
    """
    :param source: a row's declared source of full-task numbers: ``[study, row]``, or per full task
        ``{<Task>-v5: [study, row], default: [study, row]}`` (where the row ran another entry on one task, a study
        that ran the same entry there)
    :param base: the full task
    :return: (study, row), or None where the mapping names neither the task nor a default
    """
    if isinstance(source, Mapping):
        source = source.get(base, source.get("default"))
    return None if source is None else (source[0], source[1])


def _medians(records: Records, row: str, env: str, seeds: Sequence[int] | None) -> tuple[float, int] | None:
    runs = [run for run in records.get(row, {}).get(env, []) if seeds is None or run["seed"] in seeds]
    return (median_over_seeds(runs, final_return), len(runs)) if runs else None


def full_task_lines(
    study: Study, records: Records, envs: Sequence[str], full: Mapping[str, Records] | None = None
) -> list[str]:
    """
    :param study: the partially observed study; its ``report: full_task`` is ``{random_scores, rows: {row: source}}``
        (``full_task_source``; a row without an entry has no full-task number)
    :param records: the study's row -> env -> finished runs
    :param envs: its tasks with a finished job
    :param full: study name -> its records (None: read the declared studies' own)
    :return: Markdown lines: a table of task, row, median final (seeds), the full task's median (its study, seeds and
        commits) and the share kept
    """
    settings = study.report["full_task"]
    random, command = read_random_scores(settings["random_scores"])
    sources = settings["rows"]
    if full is None:
        named = {name for source in sources.values() for name, _ in _every_source(source)}
        full = {name: study_records(STUDIES[name])[0] for name in named}
    labels = study.labels
    lines = [
        "Each row beside the same row on the full task (median final return over its seeds; kept: (partial − random) /"
        f" (full − random), random the uniform random policy's mean return, `{command}`):",
        "",
        "| task | row | median final (seeds) | full task: median (seeds; study, commits) | kept |",
        "|---|---|---|---|---|",
    ]
    for env in envs:
        for row in study.rows:
            partial = _medians(records, row.name, env, study.seeds)
            if partial is None:
                continue
            cells = ["—", "—"]
            base = full_task(env)
            source = full_task_source(sources[row.name], base) if row.name in sources else None
            if source is not None:
                name, full_row = source
                whole = _medians(full[name], full_row, base, None)
                if whole is not None:
                    commits = sorted({run.get("commit", "?") for run in full[name][full_row][base]})
                    share = kept_share(partial[0], whole[0], random[base])
                    cells = [
                        f"{whole[0]:.0f} ({whole[1]}; `{name}`, {', '.join(commits)})",
                        "—" if share is None else f"{share:.0%}",
                    ]
            lines.append(f"| {env} | {labels[row.name]} | {partial[0]:.0f} ({partial[1]}) | {cells[0]} | {cells[1]} |")
    return lines


def _every_source(source: Sequence[str] | Mapping[str, Sequence[str]]) -> list[tuple[str, str]]:
    # Every (study, row) a row's declared source names.
    return [(name, row) for name, row in (source.values() if isinstance(source, Mapping) else [source])]
