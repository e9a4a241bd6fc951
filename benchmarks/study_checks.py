"""
The checks of a study declaration's parts that name its rows (``rule_check``, ``report: aggregate``), which
``studies.load_study`` runs: a misspelt or partial row there would leave a rule or a verdict waiting for nothing.
"""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from studies import Row


def check_rule_rows(rule_check: dict | None, rows: set[str], where: str) -> None:
    """A ``rule_check`` names rows of its study (a misspelt one would leave the rule waiting for a row that never runs)."""
    check = rule_check or {}
    named = [check[key] for key in ("entry", "shipped", "guard_reference") if check.get(key) is not None]
    named += [row for key in ("candidates", "factors", "beside") for row in check.get(key) or ()]
    if set(named) - rows:
        raise ValueError(f"{where}: rule_check names rows the study does not have: {sorted(set(named) - rows)}")


def check_aggregate(aggregate: dict | None, rows: tuple["Row", ...], tasks: set[str], where: str) -> None:
    """
    The rows a ``report: aggregate`` compares run on every task of the study: the aggregate compares rows on the
    tasks every one of them has, so a row of some tasks would shrink every row's aggregate to those.

    :param aggregate: the declaration's ``report: aggregate`` (None: none)
    :param rows: the study's rows
    :param tasks: the study's tasks
    :param where: the declaration, for the error
    :raises ValueError: for an against or normalise_by row the study does not have, or one of some tasks only (``ours``
        may be a row still to be declared: its verdict is declared before its jobs), or checks that are not
        ``{score, why}`` or have no declared verdict to re-read
    """
    if not aggregate:
        return
    by_name = {row.name: row for row in rows}
    named = [*aggregate.get("against", []), *([aggregate["normalise_by"]] if aggregate.get("normalise_by") else [])]
    unknown = sorted({name for name in named if name not in by_name})
    if unknown:
        raise ValueError(f"{where}: report: aggregate names rows the study does not have: {unknown}")
    checks = aggregate.get("checks", [])
    if checks and aggregate.get("reading") != "interval":
        raise ValueError(f"{where}: report: aggregate: checks re-read the declared verdict, which needs reading: interval")
    for check in checks:
        if not isinstance(check, dict) or set(check) != {"score", "why"}:
            raise ValueError(f"{where}: report: aggregate: each of checks is {{score, why}}, got {check!r}")
    partial = sorted(
        {name for name in [aggregate.get("ours"), *named] if name in by_name and set(by_name[name].tasks or tasks) != tasks}
    )
    if partial:
        raise ValueError(
            f"{where}: report: aggregate compares rows on every task, but {partial} run on some tasks only "
            "(aggregate them in a study of their tasks)"
        )
