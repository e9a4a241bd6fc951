"""
The memory study's section of RESULTS.md (``report: {section: memory}``: per task and row the final return, former MMER,
speed and time, POPGym's normalised mean, AISPPO's wins, ties and losses, the policies that learn nothing) and the
rerun of some of its jobs on another day (``report: rerun_of``, and with ``section: rerun`` a section of its own).
"""

import json
from collections import defaultdict
from pathlib import Path

import numpy as np

from .aggregates import best_evaluation, complete_rows, final_returns, normalised_means
from .figures import panels, plot_env, save
from .baselines import REFERENCE_POLICIES, reference_mmers, reference_policy_lines
from .metrics import FORMER_MMER
from .popgym import POPGYM_TIE, memory_win_tie_loss, popgym_summary_lines, unlearnt_task_line
from .records import MAIN_FOLDERS, STUDIES, Study, has_jobs, label, memory_rows, read_by_algo_and_env
from .tables import command_lines, paragraph

# The NoVel tasks of the memory study (rl-zoo's), scored by their final return where POPGym's are scored by MMER.
NOVEL_ENVS = ("CartPoleNoVel-v1", "PendulumNoVel-v1")


def popgym_summary_table(folder: Path, labels: dict[str, str] | None = None) -> list[str]:
    """
    ``popgym_summary_lines`` of the job files in ``folder``, the rows under their display names (the memory
    study's summary in RESULTS.md).

    :param folder: job files of the POPGym runs
    :param labels: the study's own row labels (``label``)
    :return: Markdown lines (empty if no POPGym job has finished)
    """
    records = read_by_algo_and_env(folder)
    names = {algo: label(algo, labels) for algo in memory_rows(set(records))}
    return popgym_summary_lines(records, names, FORMER_MMER)[0]


def memory_section(
    folder: Path,
    novel_folder: Path,
    figure: Path,
    reference_file: Path = REFERENCE_POLICIES,
    labels: dict[str, str] | None = None,
) -> list[str]:
    """
    The memory study: per task and row the final return, the former MMER (``aggregates.best_evaluation``: its jobs
    recorded no training episodes), steps/s and the time to the final return; AISPPO's wins, ties and losses against
    each row; POPGym's normalised mean per row. Each row is shown over the seeds it has; only rows with all of a
    task's seeds are compared (``complete_rows``).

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
        "| task | row | seeds | final return, median (IQR) | former MMER, median | steps/s, median "
        "| time to result (s), median |",
        "|---|---|---|---|---|---|---|",
    ]
    medians: dict[str, dict[str, float]] = defaultdict(dict)  # env -> algo -> median former MMER / final (NoVel)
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
            score = float(np.median([best_evaluation(r) for r in runs]))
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
    lines += ["", "POPGym's normalised mean (mean over the POPGym tasks of each row's median former MMER):", ""]
    lines += [f"- {label(algo, labels)}: {mean:.3f}" for algo, mean in overall.items()]
    missing = [label(algo, labels) for algo in rows if algo not in overall]
    if missing:
        lines.append(f"- not on every POPGym task yet: {'; '.join(missing)}")
    lines += ["", f"AISPPO against each row, per task (POPGym: median former MMER, a tie within {POPGYM_TIE}; NoVel: median "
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


def memory_block(study: Study, folder: Path, novel_folder: Path, figures: Path) -> list[str]:
    """The memory study's section: the README's POPGym summary table, then ``memory_section``."""
    if not has_jobs(folder):
        return []
    labels = study.labels
    return [
        f"## {study.title}",
        "",
        *paragraph(study.description),
        "",
        *paragraph(
            f"POPGym summary: median {FORMER_MMER.name} over the seeds run (3 unless said; these jobs ran before the "
            "runner recorded training episodes, so POPGym's MMER cannot be read from them), median seconds per job; "
            "last row: POPGym's normalised mean (the mean over the tasks, for columns with every seed) and the seconds "
            "summed:"
        ),
        "",
        *popgym_summary_table(folder, labels),
        "",
        *memory_section(folder, novel_folder, figures / "memory_overview.png", labels=labels),
    ]


def rerun_block(study: Study) -> list[str]:
    """A rerun's section: each job beside the same job of the study named by ``report: {rerun_of: ...}``."""
    if not has_jobs(study.results):
        return []
    first = STUDIES[study.report["rerun_of"]].results
    labels = study.labels
    rerun = rerun_section(study.results, first, labels)
    return [f"## {study.title}", "", *paragraph(study.description), "", *rerun, ""]


def memory_study() -> Study | None:
    # RESULTS.md has one memory section: two studies asking for it would leave one unreported without a word.
    memory_studies = [study for study in STUDIES.values() if study.report.get("section") == "memory"]
    if len(memory_studies) > 1:
        raise ValueError(f"studies {[s.name for s in memory_studies]} all declare section: memory; one may")
    return memory_studies[0] if memory_studies else None


def novel_folder() -> Path:
    """Where the memory study's NoVel jobs are (its CartPoleNoVel-v1 task's folder; else the first main folder)."""
    study = memory_study()
    tasks = [task for task in study.tasks if task.env in NOVEL_ENVS] if study else []
    return study.folder(study.rows[0], tasks[0]) if tasks else MAIN_FOLDERS[0]
