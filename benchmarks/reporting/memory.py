"""
The memory sections of RESULTS.md: the memory study on POPGym and the NoVel tasks (``report: {section: memory}``;
MMER, POPGym's normalised mean, AISPPO's wins, ties and losses, the policies that learn nothing) and the rerun of some
of its jobs on another day (``report: {section: rerun}``).
"""

import functools
import json
from collections import defaultdict
from pathlib import Path

import numpy as np

from .aggregates import complete_rows, final_returns, mmer, normalised_means
from .figures import panels, plot_env, save
from .records import HERE, frame_stack_size, label, memory_rows, read_by_algo_and_env
from .tables import command_lines

# Returns of policies that learn nothing on the POPGym tasks (benchmarks/reference_policies.py).
REFERENCE_POLICIES = HERE / "results" / "reference_policies.json"
# The evaluation those references' MMERs assume (reference_policies.EVALUATIONS, EVALUATION_EPISODES): 50 evaluations
# of 10 episodes. A task evaluated otherwise gets no reference: the best of fewer (more) means lies lower (higher).
REFERENCE_EVALUATIONS, REFERENCE_EPISODES = 50, 10
# The NoVel tasks of the memory study (rl-zoo's), scored by their final return where POPGym's are scored by MMER.
NOVEL_ENVS = ("CartPoleNoVel-v1", "PendulumNoVel-v1")
# POPGym scales its rewards so that returns lie in about [-1, 1]; a difference of medians within this is a tie.
POPGYM_TIE = 0.05


def popgym_summary_table(folder: Path, labels: dict[str, str] | None = None) -> list[str]:
    """
    ``popgym_summary_lines`` of the job files in ``folder``, the rows under their display names (the memory
    study's summary in RESULTS.md).

    :param folder: job files of the POPGym runs
    :param labels: the study's own row labels (``label``)
    :return: Markdown lines (empty if no POPGym job has finished)
    """
    records = read_by_algo_and_env(folder)
    return popgym_summary_lines(records, {algo: label(algo, labels) for algo in memory_rows(set(records))})[0]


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


def memory_section(
    folder: Path,
    novel_folder: Path,
    figure: Path,
    reference_file: Path = REFERENCE_POLICIES,
    labels: dict[str, str] | None = None,
) -> list[str]:
    """
    The memory study: per task and row the final return, POPGym's MMER, steps/s and the time to the final return;
    AISPPO's wins, ties and losses against RecurrentPPO and frame-stacked PPO; POPGym's normalised mean per row. Each row
    is shown over the seeds it has; only rows with all of a task's seeds are compared (``complete_rows``).

    :param folder: job files of the POPGym runs
    :param novel_folder: job files of the memory study's NoVel tasks (the suite's two rl-zoo tasks; the folder its
        declaration gives them, report.py's ``--novel``)
    :param figure: where to write the learning curves (one panel per task)
    :param reference_file: returns of policies that learn nothing (``benchmarks/reference_policies.py``), shown as a
        table and as grey lines in the figure where it exists
    :param labels: the study's own row labels (``label``)
    :return: Markdown lines (empty if no POPGym job has finished)
    """
    records = read_by_algo_and_env(folder)
    if not records:
        return []
    reference_lines, reference_means = reference_policy_lines(reference_file)
    rows = memory_rows(set(records))
    by_env: dict[str, dict[str, list[dict]]] = defaultdict(dict)
    for algo, envs in records.items():
        for env, runs in envs.items():
            by_env[env][algo] = runs
    novel = read_by_algo_and_env(novel_folder)
    for env in NOVEL_ENVS:
        for algo in rows:
            if novel.get(algo, {}).get(env):
                by_env[env][algo] = novel[algo][env]
    envs = sorted(e for e in by_env if e.startswith("popgym-")) + [e for e in NOVEL_ENVS if e in by_env]
    lines = [
        "| task | row | seeds | final return, median (IQR) | MMER, median | steps/s, median | time to result (s), median |",
        "|---|---|---|---|---|---|---|",
    ]
    medians: dict[str, dict[str, float]] = defaultdict(dict)  # env -> algo -> median MMER (POPGym) / final (NoVel)
    fig, axes = panels(len(envs), columns=4)
    partial: list[str] = []  # rows shown with fewer seeds than the task's fullest row, not yet compared
    for index, env in enumerate(envs):
        by_algo = {algo: sorted(by_env[env][algo], key=lambda r: r["seed"]) for algo in rows if algo in by_env[env]}
        compared = complete_rows(by_algo)
        plot_env(axes.flat[index], (env, next(iter(by_algo.values()))[0]["budget"]), by_algo, reference_means.get(env), labels)
        for algo, runs in by_algo.items():
            finals = final_returns(runs)
            q1, q3 = np.percentile(finals, [25, 75])
            popgym = env.startswith("popgym-")
            score = float(np.median([mmer(r) for r in runs]))
            if algo in compared:
                medians[env][algo] = score if popgym else float(np.median(finals))
            else:
                partial.append(f"{env.removeprefix('popgym-')} / {label(algo, labels)} (seeds {[r['seed'] for r in runs]})")
            walls = [r["wall_seconds"] for r in runs]
            speed = np.median([r["budget"] / r["wall_seconds"] for r in runs])
            lines.append(
                f"| {env} | {label(algo, labels)} | {len(runs)} | {np.median(finals):.2f} ({q1:.2f} – {q3:.2f}) | "
                f"{f'{score:.2f}' if popgym else '—'} | {speed:.0f} | {np.median(walls):.0f} |"
            )
    save(fig, figure)

    popgym_envs = [e for e in envs if e.startswith("popgym-")]
    overall = normalised_means(medians, popgym_envs, rows)
    if partial:
        lines += ["", "Shown with fewer seeds than the task's other rows, and left out of the comparisons below until "
                  f"they have them: {'; '.join(partial)}."]  # fmt: skip
    if reference_lines:
        lines += ["", *reference_lines]
    lines += ["", "POPGym's normalised mean (mean over the POPGym tasks of each row's median MMER):", ""]
    lines += [f"- {label(algo, labels)}: {mean:.3f}" for algo, mean in overall.items()]
    missing = [label(algo, labels) for algo in rows if algo not in overall]
    if missing:
        lines.append(f"- not on every POPGym task yet: {'; '.join(missing)}")
    lines += ["", f"AISPPO against each row, per task (POPGym: median MMER, a tie within {POPGYM_TIE}; NoVel: median "
              "final return, a tie within 5% of the other row's):", ""]  # fmt: skip
    lines += memory_win_tie_loss(medians, envs, rows, labels)
    unlearnt = unlearnt_task_line({env: medians[env] for env in popgym_envs}, reference_mmers(reference_file))
    if unlearnt:
        lines += ["", unlearnt]
    commands = command_lines(
        r for env in popgym_envs for algo in rows for r in sorted(by_env[env].get(algo, []), key=lambda r: r["seed"])
    )
    return [*lines, "", f"![memory tasks](figures/{figure.name})", "", "Commands (POPGym jobs):", "", *commands, ""]


def rerun_section(folder: Path, study_folder: Path, labels: dict[str, str] | None = None) -> list[str]:
    """
    Jobs of a study run again on a later day: whether each gives the same evaluation returns as the committed job (and,
    where the two ran on different CPUs, which), how its wall time changed, then every rerun's time against the
    slowest rerun's (one day's jobs side by side).

    :param folder: job files of the reruns
    :param study_folder: the study's job files (the same algo, env and seed)
    :param labels: the rerun study's own row labels (``label``)
    :return: Markdown lines (a table; empty if no rerun has a job to compare with)
    """
    pairs = []
    for path in sorted(folder.glob("*.json")):
        first = study_folder / path.name
        if first.exists():
            pairs.append((json.loads(first.read_text()), json.loads(path.read_text())))
    if not pairs:
        return []
    pairs.sort(key=lambda pair: -pair[1]["wall_seconds"])
    slowest = pairs[0][1]["wall_seconds"]
    lines = [
        "| task | row | seed | same returns | first run: s (commit) | rerun: s (commit, date) | first / rerun "
        "| rerun's time / slowest rerun's |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for first, again in pairs:
        same = "yes" if first["returns"] == again["returns"] else "**no**"
        cpus = [job.get("machine", {}).get("cpu") for job in (first, again)]
        if None not in cpus and cpus[0] != cpus[1]:
            same += f" (CPUs differ: {cpus[0]} / {cpus[1]})"  # float kernels, hence rounding, follow the CPU
        date = again.get("machine", {}).get("date", "?")
        lines.append(
            f"| {again['env']} | {label(again['algo'], labels)} | {again['seed']} | {same} | {first['wall_seconds']:.0f} "
            f"({first['commit']}) | {again['wall_seconds']:.0f} ({again['commit']}, {date}) | "
            f"{first['wall_seconds'] / again['wall_seconds']:.2f} | {again['wall_seconds'] / slowest:.2f} |"
        )
    return lines
