"""
The POPGym tables of the declared studies: MMER per row and task (``report: mmer``), the training episodes' returns
(``training_returns``), the memory rows' summary table with AISPPO's wins, ties and losses and a declared done-when
(``popgym_table``), and the returns of policies that learn nothing (``benchmarks/reference_policies.py``).
"""

import functools
import json
from collections import defaultdict
from pathlib import Path

import numpy as np

from .aggregates import LAST, Records, complete_rows, mmer, normalised_means
from .records import HERE, Study, frame_stack_size, label, memory_rows
from .tables import paragraph

# Returns of policies that learn nothing on the POPGym tasks (benchmarks/reference_policies.py).
REFERENCE_POLICIES = HERE / "results" / "reference_policies.json"
# The evaluation those references' MMERs assume (reference_policies.EVALUATIONS, EVALUATION_EPISODES): 50 evaluations
# of 10 episodes. A task evaluated otherwise gets no reference: the best of fewer (more) means lies lower (higher).
REFERENCE_EVALUATIONS, REFERENCE_EPISODES = 50, 10

# POPGym scales its rewards so that returns lie in about [-1, 1]; a difference of medians within this is a tie.
POPGYM_TIE = 0.05


def popgym_summary_lines(
    records: dict[str, dict[str, list[dict]]],
    labels: dict[str, str],
    tasks: list[str] | None = None,
    n_seeds: int | None = None,
    seconds: bool = True,
    random_mmers: dict[str, float] | None = None,
) -> tuple[list[str], dict[str, dict[str, float]]]:
    """
    One row per POPGym task, one column per memory row: the median MMER over the seeds run and the median wall seconds
    of a job, and a last row with POPGym's normalised mean (``normalised_means``; a column short of seeds on a task has
    none yet) beside the sum of those wall seconds over the tasks.

    :param records: algo -> env -> job records
    :param labels: algo -> the name its column shows
    :param tasks: the POPGym tasks of the table (None: those with runs); a row's mean needs all of them
    :param n_seeds: the seeds a row needs on a task to be compared there (None: as many as the task's fullest row)
    :param seconds: show the seconds; False: the MMER alone, a ``*`` where a row has fewer seeds than ``n_seeds`` (or
        3), ``—`` for a mean not yet computable (the README's narrow version)
    :param random_mmers: env -> the MMER of uniform random actions under the same evaluation (``reference_mmers``):
        a last column, where given, of what a row that has learnt nothing scores
    :return: Markdown lines (empty if no POPGym job has finished) and env -> algo -> median MMER of the rows compared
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
    random_column = random_mmers is not None
    lines = [
        "| task | " + " | ".join(labels[algo] for algo in rows) + (" | random actions |" if random_column else " |"),
        "|---|" + "---|" * (len(rows) + random_column),
    ]
    walls: dict[str, float] = defaultdict(float)  # algo -> sum over tasks of the median wall seconds of a job
    for env in envs:
        by_algo = {algo: records[algo][env] for algo in rows if records.get(algo, {}).get(env)}
        compared = [a for a in complete_rows(by_algo) if n_seeds is None or len(by_algo[a]) >= n_seeds]
        cells = []
        for algo in rows:
            runs = by_algo.get(algo, [])
            if not runs:
                cells.append("not run")
                continue
            score = float(np.median([mmer(r) for r in runs]))
            if algo in compared:
                medians[env][algo] = score
            full = len(runs) == (n_seeds or 3)
            seeds = "" if full else f", {len(runs)} seed{'s' if len(runs) > 1 else ''}"
            wall = float(np.median([r["wall_seconds"] for r in runs]))
            walls[algo] += wall
            cells.append(f"{score:.2f} ({wall:.0f}s{seeds})" if seconds else f"{score:.2f}{'' if full else '*'}")
        if random_column:
            cells.append(f"{random_mmers[env]:.2f}" if env in random_mmers else "—")
        lines.append(f"| {env.removeprefix('popgym-').removesuffix('-v0')} | " + " | ".join(cells) + " |")
    overall = normalised_means(medians, envs, rows)
    missing = "— (seeds missing)" if seconds else "—"
    cells = [
        (f"{overall[algo]:.2f} ({walls[algo]:.0f}s)" if seconds else f"{overall[algo]:.2f}") if algo in overall else missing
        for algo in rows
    ]
    if random_column:
        cells.append(f"{np.mean([random_mmers[env] for env in envs]):.2f}" if all(e in random_mmers for e in envs) else "—")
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


def unlearnt_task_line(medians: dict[str, dict[str, float]], random_mmers: dict[str, float]) -> str | None:
    """
    The POPGym tasks on which no compared row's median MMER is above the uniform-random policy's own MMER under the
    same evaluation (the best of many noisy means, ``reference_policies.best_evaluation_mean``) by more than a tie:
    no row has learnt them, and a tie there is no evidence for either row.

    :param medians: env -> algo -> median MMER of the rows compared there (at least two rows for a task to count)
    :param random_mmers: env -> the uniform-random policy's MMER (``reference_mmers``)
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
        f"No row with every seed has a median MMER more than {POPGYM_TIE} above the MMER of uniform random actions "
        f"under the same evaluation on: {', '.join(unlearnt)}; none of them has learnt these, and ties there are no "
        "evidence either way."
    )


def read_reference_policies(path: Path) -> dict | None:
    """
    :param path: the JSON file ``benchmarks/reference_policies.py`` writes
    :return: its contents (None if it does not exist), read once per version of the file as several sections use it;
        one shared object: read it, do not change it
    """
    if not path.exists():
        return None
    return _read_json(path, path.stat().st_mtime_ns)


@functools.cache
def _read_json(path: Path, modified_ns: int) -> dict:
    # ``modified_ns`` is part of the key only: a rewritten file is read again.
    return json.loads(path.read_text())


def reference_mmers(path: Path, policy: str = "uniform random") -> dict[str, float]:
    """
    :param path: the JSON file ``benchmarks/reference_policies.py`` writes
    :param policy: a policy it scores on every task
    :return: env -> that policy's MMER under the memory studies' evaluation (tasks without one left out)
    """
    data = read_reference_policies(path)
    if data is None:
        return {}
    returns = data["returns"]
    return {env: row[policy]["mmer"] for env, row in returns.items() if row.get(policy, {}).get("mmer") is not None}


def reference_policy_lines(path: Path) -> tuple[list[str], dict[str, dict[str, float]]]:
    """
    The returns of policies that learn nothing (``benchmarks/reference_policies.py``), as a Markdown table.

    :param path: the JSON file the script writes
    :return: the table's lines and env -> policy -> mean return (both empty if the file does not exist)
    """
    data = read_reference_policies(path)
    if data is None:
        return [], {}
    means = {env: {name: row["mean"] for name, row in by_policy.items()} for env, by_policy in data["returns"].items()}
    lines = [
        f"What policies that learn nothing score (`{data['command']}`; uniform random is stochastic, the rows above are",
        "evaluated deterministically; Battleship's sweep and one-cell policies need nothing but the previous action,",
        "which every Battleship row is given): a row at the uniform-random return has learnt nothing.",
        "",
        "| task | policy | mean return ± standard error | MMER under the studies' evaluation | episodes |",
        "|---|---|---|---|---|",
    ]
    for env, by_policy in data["returns"].items():
        for name, row in by_policy.items():
            mmer = "—" if row.get("mmer") is None else f"{row['mmer']:.2f}"
            lines.append(f"| {env} | {name} | {row['mean']:.2f} ± {row['standard_error']:.2f} | {mmer} | {row['episodes']} |")
    return lines, means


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


def popgym_table_lines(study: Study, records: Records) -> list[str]:
    """
    The memory rows' summary table (``memory.popgym_summary_lines``) and AISPPO's wins, ties and losses.

    :param study: a study with ``report: {popgym_table: true}``
    :param records: its rows' finished runs (row -> env -> runs)
    :return: Markdown lines (empty until a POPGym job has finished)
    """
    labels = {row.name: row.label for row in study.rows}
    table, medians = study_popgym_summary(study, records, seconds=True)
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
    unlearnt = unlearnt_task_line(medians, study_reference_mmers(study))
    if unlearnt:
        lines += ["", *paragraph(unlearnt)]
    return lines


def study_reference_mmers(study: Study) -> dict[str, float]:
    # Uniform random actions' MMER on the study's tasks that are evaluated as the reference file assumes.
    evaluated = {
        task.env
        for task in study.tasks
        if task.budget // task.eval_freq == REFERENCE_EVALUATIONS and task.eval_episodes == REFERENCE_EPISODES
    }
    return {env: mmer for env, mmer in reference_mmers(REFERENCE_POLICIES).items() if env in evaluated}


def study_popgym_summary(study: Study, records: Records, seconds: bool) -> tuple[list[str], dict[str, dict[str, float]]]:
    # The declared tasks and seeds: a row is compared on a task once it has every seed, and has a mean once on all.
    labels = {row.name: row.label for row in study.rows}
    tasks = [task.env for task in study.tasks]
    # The column of random actions' MMER where the reference file scores the study's tasks as the study evaluates.
    random_mmers = study_reference_mmers(study)
    return popgym_summary_lines(records, labels, tasks, len(study.seeds), seconds=seconds, random_mmers=random_mmers or None)
