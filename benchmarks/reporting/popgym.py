"""
The POPGym tables of the declared studies: MMER per row and task (``report: mmer``), the training episodes' returns
(``training_returns``) and the memory rows' tables (``popgym_table``: the study's MMER and the deterministic
evaluation per task, POPGym's normalised mean, AISPPO's wins, ties and losses, a declared done-when).

Which MMER a study reports, and the other scores of its tables, are in ``metrics``.
"""

from collections import defaultdict

import numpy as np

from .aggregates import LAST, Records, complete_rows, normalised_means
from .metrics import LATE_EVALUATION, Metric, random_reference, study_mmer
from .records import Study, frame_stack_size, label, memory_rows
from .tables import paragraph

# POPGym scales its rewards so that returns lie in about [-1, 1]; a difference of medians within this is a tie.
POPGYM_TIE = 0.05


def popgym_summary_lines(
    records: dict[str, dict[str, list[dict]]],
    labels: dict[str, str],
    metric: Metric,
    tasks: list[str] | None = None,
    n_seeds: int | None = None,
    seconds: bool = True,
    random: tuple[str, dict[str, float]] | None = None,
) -> tuple[list[str], dict[str, dict[str, float]]]:
    """
    One row per POPGym task, one column per memory row: the median of ``metric`` over the seeds that have it and the
    median wall seconds of a job, and a last row with POPGym's normalised mean (``normalised_means``; a column short
    of seeds on a task has none yet) beside the sum of those wall seconds over the tasks.

    :param records: algo -> env -> job records
    :param labels: algo -> the name its column shows
    :param metric: the score of a run (a run without what it needs counts as a missing seed: ``not recorded``)
    :param tasks: the POPGym tasks of the table (None: those with runs); a row's mean needs all of them
    :param n_seeds: the seeds a row needs on a task to be compared there (None: as many as the task's fullest row)
    :param seconds: show the seconds; False: the score alone, a ``*`` where a row has fewer seeds than ``n_seeds``
        (or 3), ``—`` for a mean not yet computable (the narrow version)
    :param random: a last column, where given: its header and env -> what uniform random actions score
        (``random_reference``), what a row that has learnt nothing scores
    :return: Markdown lines (empty if no POPGym job has finished) and env -> algo -> median score of the rows compared
        there (``complete_rows``), for ``memory_win_tie_loss``
    """
    medians: dict[str, dict[str, float]] = defaultdict(dict)
    if not records:
        return [], medians
    # The memory rows in their usual order, then a study's other rows in its order.
    rows = [algo for algo in memory_rows(set(records)) if algo in labels]
    rows += [algo for algo in labels if algo not in rows]
    envs = sorted(
        {env for by_env in records.values() for env in by_env if env.startswith("popgym-")}
        if tasks is None
        else {env for env in tasks if env.startswith("popgym-")}
    )
    random_column = random is not None
    random_header, random_values = random or ("", {})
    lines = [
        "| task | " + " | ".join(labels[algo] for algo in rows) + (f" | {random_header} |" if random_column else " |"),
        "|---|" + "---|" * (len(rows) + random_column),
    ]
    walls: dict[str, float] = defaultdict(float)  # algo -> sum over tasks of the median wall seconds of a job
    for env in envs:
        ran = {algo: records[algo][env] for algo in rows if records.get(algo, {}).get(env)}
        by_algo = {algo: [r for r in runs if metric.recorded(r)] for algo, runs in ran.items()}
        by_algo = {algo: runs for algo, runs in by_algo.items() if runs}
        compared = [a for a in complete_rows(by_algo) if n_seeds is None or len(by_algo[a]) >= n_seeds]
        cells = []
        for algo in rows:
            runs = by_algo.get(algo, [])
            if not runs:
                cells.append("not recorded" if algo in ran else "not run")
                continue
            score = float(np.median([metric.score(r) for r in runs]))
            if algo in compared:
                medians[env][algo] = score
            full = len(runs) == (n_seeds or 3)
            seeds = "" if full else f", {len(runs)} seed{'s' if len(runs) > 1 else ''}"
            wall = float(np.median([r["wall_seconds"] for r in ran[algo]]))  # every job's, recorded or not
            walls[algo] += wall
            cells.append(f"{score:.2f} ({wall:.0f}s{seeds})" if seconds else f"{score:.2f}{'' if full else '*'}")
        if random_column:
            cells.append(f"{random_values[env]:.2f}" if env in random_values else "—")
        lines.append(f"| {env.removeprefix('popgym-').removesuffix('-v0')} | " + " | ".join(cells) + " |")
    overall = normalised_means(medians, envs, rows)
    missing = "— (seeds missing)" if seconds else "—"
    cells = [
        (f"{overall[algo]:.2f} ({walls[algo]:.0f}s)" if seconds else f"{overall[algo]:.2f}") if algo in overall else missing
        for algo in rows
    ]
    if random_column:
        cells.append(f"{np.mean([random_values[e] for e in envs]):.2f}" if all(e in random_values for e in envs) else "—")
    lines.append("| **normalised mean** | " + " | ".join(cells) + " |")
    return lines, medians


def compare_medians(env: str, ours: float, theirs: float) -> str:
    """
    ``"wins"``, ``"ties"`` or ``"losses"`` for one median against another's on ``env``: a tie within ``POPGYM_TIE`` on
    a POPGym task (its returns lie in about [-1, 1]), within 5% of the other row's median elsewhere (NoVel returns).

    :param env: the task
    :param ours: our row's median
    :param theirs: the other row's median
    :return: the outcome, named as the report's lines name it
    """
    tie = POPGYM_TIE if env.startswith("popgym-") else 0.05 * abs(theirs)
    return "ties" if abs(ours - theirs) <= tie else "wins" if ours > theirs else "losses"


def memory_win_tie_loss(
    medians: dict[str, dict[str, float]], envs: list[str], rows: list[str], labels: dict[str, str] | None = None
) -> list[str]:
    """
    AISPPO's wins, ties and losses against each other row, one line per row.

    :param medians: env -> algo -> median MMER (POPGym) or median final return (NoVel), compared rows only
    :param envs: the tasks in table order
    :param rows: the memory study's rows
    :param labels: algo -> the name a line gives it (default: ``label``)
    :return: Markdown list lines (none for a row that shares no task with AISPPO)
    """
    labels = labels or {}
    lines = []
    for baseline in ("ppo_lstm", *(a for a in rows if frame_stack_size(a) is not None), "gru_ppo", "ppo"):
        outcome: dict[str, list[str]] = {"wins": [], "ties": [], "losses": []}
        for env in envs:
            if "ais_ppo" not in medians[env] or baseline not in medians[env]:
                continue
            ours, theirs = medians[env]["ais_ppo"], medians[env][baseline]
            # POPGym to three decimals: the tie is judged unrounded (0.923 vs 0.871 is none; 0.92 vs 0.87 reads as one).
            digits = 3 if env.startswith("popgym-") else 0
            outcome[compare_medians(env, ours, theirs)].append(
                f"{env.removeprefix('popgym-')} {ours:.{digits}f} vs {theirs:.{digits}f}"
            )
        if any(outcome.values()):
            lines.append(
                f"- vs {label(baseline, labels)}: "
                + ", ".join(f"{k} {len(v)}" + (f" ({', '.join(v)})" if v else "") for k, v in outcome.items())
            )
    return lines


def done_when_lines(
    medians: dict[str, dict[str, float]],
    tasks: list[str],
    ours: str,
    against: list[str],
    at_least: int,
    labels: dict[str, str] | None = None,
) -> list[str]:
    """
    A declared done-when read from the table: ``ours``'s POPGym normalised mean at or above each row of ``against``,
    and ahead or tied (``compare_medians``) on at least ``at_least`` of ``tasks``. Open until both rows have
    every seed on every task (a row short of seeds on a task has no median there, ``complete_rows``).

    :param medians: env -> algo -> median MMER of the rows compared there
    :param tasks: the study's POPGym tasks
    :param ours: the row the condition is about
    :param against: the rows it must reach
    :param at_least: how many tasks it must be ahead or tied on
    :param labels: algo -> the name a line gives it (default: ``label``)
    :return: Markdown list lines, one per row of ``against``, then the verdict
    """
    labels = labels or {}
    means = normalised_means(medians, tasks, [ours, *against])
    lines, verdicts = [], []
    for row in against:
        compared = [env for env in tasks if ours in medians.get(env, {}) and row in medians.get(env, {})]
        level = [env for env in compared if compare_medians(env, medians[env][ours], medians[env][row]) != "losses"]
        if ours in means and row in means:
            met = means[ours] >= means[row] and len(level) >= at_least
            verdicts.append(met)
            state = "met" if met else "not met"
            mean = f"normalised mean {means[ours]:.3f} vs {means[row]:.3f}"
        else:
            state, mean = "open", "normalised mean not yet computable"
        lines.append(
            f"- vs {label(row, labels)}: {mean}; ahead or tied on {len(level)} of the {len(compared)} tasks compared so "
            f"far (needs {at_least} of {len(tasks)}): **{state}**"
        )
    if len(verdicts) < len(against):
        verdict = "open: not every row has every seed on every task yet"
    else:
        verdict = "met" if all(verdicts) else "not met"
    return [*lines, f"- the table's part of the done-when: **{verdict}**"]


def unlearnt_task_line(
    medians: dict[str, dict[str, float]],
    random_mmers: dict[str, float],
    measure: str = "median former MMER",
    reference: str = "the former MMER of uniform random actions under the same evaluation",
) -> str | None:
    """
    The POPGym tasks on which no compared row's median MMER is above the uniform-random policy's own MMER under the
    same evaluation (the best of many noisy means, ``reference_policies.best_evaluation_mean``) by more than a tie:
    no row has learnt them, and a tie there is no evidence for either row.

    :param medians: env -> algo -> median MMER of the rows compared there (at least two rows for a task to count)
    :param random_mmers: env -> what the uniform-random policy scores (``random_reference``)
    :param measure: what ``medians`` are, as the sentence names them
    :param reference: what ``random_mmers`` are, as the sentence names them
    :return: one sentence, or None where there is no such task
    """
    unlearnt = [
        f"{env.removeprefix('popgym-')} (best row {max(by_algo.values()):.2f}, uniform random {random_mmers[env]:.2f})"
        for env, by_algo in sorted(medians.items())
        if len(by_algo) >= 2 and env in random_mmers and max(by_algo.values()) <= random_mmers[env] + POPGYM_TIE
    ]
    if not unlearnt:
        return None
    return (
        f"No row with every seed has a {measure} more than {POPGYM_TIE} above {reference} on: {', '.join(unlearnt)}; "
        "none of them has learnt these, and ties there are no evidence either way."
    )


def mmer_lines(study: Study, records: Records, envs: list[str]) -> list[str]:
    """The study's MMER (``study_mmer``), median over seeds, of every row on every POPGym task it has runs on."""
    metric, cells = study_mmer(study), []
    for row in study.rows:
        for env in envs:
            runs = [run for run in records.get(row.name, {}).get(env, []) if metric.recorded(run)]
            if env.startswith("popgym-") and runs:
                every = len(runs) == len(records[row.name][env])
                seeds = "" if every else f" ({len(runs)} of {len(records[row.name][env])} seeds recorded it)"
                cells.append(
                    f"`{row.name}` {env.removeprefix('popgym-')} {np.median([metric.score(r) for r in runs]):.2f}{seeds}"
                )
    return [f"{metric.name[0].upper()}{metric.name[1:]}, median over seeds: " + "; ".join(cells) + "."]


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


def popgym_tables(
    study: Study, records: Records, seconds: bool, with_mmer: bool = True
) -> tuple[list[str], dict[Metric, dict]]:
    """
    The memory rows' two tables over the declared tasks and seeds: the study's MMER (``study_mmer``) and the
    deterministic evaluation (``LATE_EVALUATION``), each with its caption and POPGym's normalised mean.

    :param study: a study with ``report: {popgym_table: true}``
    :param records: its rows' finished runs
    :param seconds: the seconds per job in the MMER table and ``(n seeds)`` in cells short of seeds (RESULTS.md);
        False: ``*`` there and no seconds (the README)
    :param with_mmer: the MMER's table too (False: the deterministic evaluation's alone)
    :return: Markdown lines (empty until a POPGym job has finished) and metric -> env -> algo -> median of the rows
        compared there
    """
    labels = study.labels
    tasks = [task.env for task in study.tasks]
    lines: list[str] = []
    medians: dict[Metric, dict] = {}
    for metric in (study_mmer(study), LATE_EVALUATION) if with_mmer else (LATE_EVALUATION,):
        header, values = random_reference(study, metric)
        random = (header, values) if values else None
        timed = seconds and metric is not LATE_EVALUATION  # the same jobs' seconds, once
        table, medians[metric] = popgym_summary_lines(records, labels, metric, tasks, len(study.seeds), timed, random)
        if not table:
            return [], {}
        runs = [run for by_env in records.values() for env, env_runs in by_env.items() if env in tasks for run in env_runs]
        missing = sum(not metric.recorded(run) for run in runs)
        seeds = "seeds"
        if missing:
            seeds += f" whose jobs recorded it ({missing} of the {len(runs)} ran before the runner recorded training episodes)"
        shown = "median seconds per job; " if timed else f"`*`: fewer than {len(study.seeds)} seeds; "
        lines += [
            *paragraph(
                f"{metric.name[0].upper()}{metric.name[1:]}: median over the {seeds}; {shown}last row: POPGym's "
                "normalised mean (the mean over the tasks, for columns with every seed):"
            ),
            "",
            *table,
            "",
        ]
    return lines[:-1], medians


def popgym_table_lines(study: Study, records: Records) -> list[str]:
    """
    The memory rows' tables (``popgym_tables``), AISPPO's wins, ties and losses by each of their scores, the declared
    done-when read on the study's MMER, and the tasks no row has learnt (by the deterministic evaluation against
    uniform random actions' mean return: both are mean returns).

    :param study: a study with ``report: {popgym_table: true}``
    :param records: its rows' finished runs (row -> env -> runs)
    :return: Markdown lines (empty until a POPGym job has finished)
    """
    labels = study.labels
    lines, medians = popgym_tables(study, records, seconds=True)
    if not lines:
        return []
    rows = [name for name in labels if name in records]
    for metric, by_env in medians.items():
        outcomes = memory_win_tie_loss(by_env, sorted(by_env), rows, labels) or ["- none yet: no task has both"]
        lines += ["", f"AISPPO against each row by {metric.short}, on the tasks where both have every seed (a tie within "
                  f"{POPGYM_TIE}):", "", *outcomes]  # fmt: skip
    mmer = study_mmer(study)
    done_when = study.report.get("done_when")
    if done_when:
        lines += ["", *paragraph(f"{done_when['why'].strip()} Read on the {mmer.short}:"), ""]
        lines += done_when_lines(
            medians[mmer], [task.env for task in study.tasks if task.env.startswith("popgym-")], done_when["ours"],
            list(done_when["against"]), int(done_when["at_least"]), labels,
        )  # fmt: skip
    _, random_means = random_reference(study, LATE_EVALUATION)
    measure, reference = f"median {LATE_EVALUATION.short}", "uniform random actions' mean return"
    unlearnt = unlearnt_task_line(medians[LATE_EVALUATION], random_means, measure, reference)
    if unlearnt:
        lines += ["", *paragraph(unlearnt)]
    return lines
