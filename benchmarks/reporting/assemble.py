"""
``benchmarks/RESULTS.md`` and its figures from the job files: the main table of the learning studies, then one
section per declared study (``benchmarks/studies/*.yml``) in ``ORDER`` (studies not named there follow, by name), the
variants table and every job's command.
"""

import argparse
from collections import Counter
from pathlib import Path

from .aggregates import LAST, late_return
from .figures import block_name, panels, plot_env, save, save_single
from .main_table import MAIN_ALGOS, MUJOCO_BUDGET, declared_aliases, load, mujoco_win_loss
from .memory import memory_block, memory_study, novel_folder, rerun_block
from .readme import write_readme
from .records import HERE, MAIN_FOLDERS, STUDIES, Study
from .study_section import check_report_keys, study_section
from .tables import command_lines, final_table, final_table_header, paragraph

# The order of the studies' sections in RESULTS.md (after the main table); a study not named here follows these.
ORDER = (
    "walker2d_seeds_300k",
    "memory_500k",
    "memory_rerun_500k",
    "memory_probes_500k",
    "popgym_selection_200k",
    "pilot_memory_100k",
    "factors_300k",
    "ablations_100k",
)


def _machines(runs: dict) -> str:
    # The CPUs the jobs recorded (learning.machine_description), not the report host's: jobs ran on several kinds.
    records = [r for by_algo in runs.values() for algo_runs in by_algo.values() for r in algo_runs]
    counts = Counter(r.get("machine", {}).get("cpu", "not recorded (jobs before the runner recorded it)") for r in records)
    return ", ".join(f"{cpu}: {n} job{'s' if n != 1 else ''}" for cpu, n in counts.most_common())


def ordered_studies() -> list[Study]:
    """The declared studies with a section of their own (not the main table's), in RESULTS.md order."""
    studies = [study for study in STUDIES.values() if study.report.get("section") != "learning"]
    return sorted(studies, key=lambda study: (ORDER.index(study.name) if study.name in ORDER else len(ORDER), study.name))


def _shown(folder: Path) -> str:
    """A folder as RESULTS.md names it: relative to the repository root where it is inside it."""
    folder = Path(folder).resolve()
    return str(folder.relative_to(HERE.parent)) if folder.is_relative_to(HERE.parent) else str(folder)


def build_parser() -> argparse.ArgumentParser:
    memory = memory_study()
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--results", type=Path, nargs="+", default=MAIN_FOLDERS, help="folders of the main table")
    parser.add_argument("--figures", type=Path, default=HERE / "figures")
    parser.add_argument("--output", type=Path, default=HERE / "RESULTS.md")
    parser.add_argument("--memory", type=Path, default=memory.results if memory else None, help="job files of the POPGym runs")
    parser.add_argument("--novel", type=Path, default=novel_folder(), help="job files of the memory study's NoVel tasks")
    parser.add_argument(
        "--readme", type=Path, default=None, help="also update this README's memory and MuJoCo tables (make report)"
    )
    return parser


def main() -> None:
    parser = build_parser()
    args = parser.parse_args()
    for study in STUDIES.values():
        check_report_keys(study)  # before any work: a misspelt key fails the report, not a section of it
    runs, notes = load(args.results, declared_aliases())
    runs = {block: by_algo for block, by_algo in runs.items() if by_algo}
    if not runs:
        parser.error(f"no results in {args.results}: run benchmarks/learning.py first")
    args.figures.mkdir(parents=True, exist_ok=True)

    blocks = sorted(runs)
    # The overview shows each env once, at its largest budget.
    largest = {env: max(b for e, b in blocks if e == env) for env, _ in blocks}
    overview = [(env, budget) for env, budget in blocks if budget == largest[env]]
    table, variant_table, commands = final_table_header(), final_table_header(), []
    fig, axes = panels(len(overview), columns=min(3, len(overview)))
    variant_figures = []
    for block in blocks:
        main_runs = {algo: records for algo, records in runs[block].items() if algo in MAIN_ALGOS}
        # Variants are shown beside AISPPO's shipped and paper's configurations (a variant changes one of the two).
        references = ("ais_ppo", "ais_ppo_paper")
        variant_runs = {algo: records for algo, records in runs[block].items() if algo not in MAIN_ALGOS or algo in references}
        if block in overview:
            plot_env(axes.flat[overview.index(block)], block, main_runs)
        save_single(args.figures / f"learning_{block_name(block)}.png", block, main_runs)
        table += final_table(block[0], main_runs)
        if any(algo not in MAIN_ALGOS for algo in variant_runs):
            save_single(args.figures / f"variants_{block_name(block)}.png", block, variant_runs)
            variant_table += final_table(block[0], variant_runs)
            variant_figures.append(f"![{block[0]}, {block[1]} steps](figures/variants_{block_name(block)}.png)")
        commands += [r for algo in runs[block] for r in runs[block][algo]]
    save(fig, args.figures / "learning_overview.png")
    band = float(STUDIES["mujoco_300k"].report.get("level_within", 0.0))  # the win/loss lines' level band

    sections: list[str] = []
    for study in ordered_studies():
        section = study.report.get("section")
        if section == "memory":
            sections += memory_block(study, args.memory, args.novel, args.figures) if args.memory else []
        elif section == "rerun":
            sections += rerun_block(study)
        elif section is None:
            sections += study_section(study, args.figures)
        else:
            raise ValueError(f"study {study.name}: report section {section!r} is not one of learning, memory, rerun")
    folders = ", ".join(f"`{_shown(folder)}/`" for folder in args.results)
    text = [
        "# Benchmark results",
        "",
        *paragraph(
            f"Generated by `python benchmarks/report.py` from the per-job files that `benchmarks/learning.py` writes: the "
            f"main table from {folders}, then one section per study declared in `benchmarks/studies/` (docs/benchmarks.md). "
            "Every algorithm in a block of rows (env, budget) has the same budget, the same seeds and the same evaluation "
            '(deterministic policy on a separate env, rl-zoo\'s EvalCallback). "Final return" is the mean over the '
            "evaluation episodes at the last evaluation; median, IQR and IQM (rliable's) are over seeds. "
            f"Machines, as the main table's jobs recorded them: {_machines(runs)}; one torch thread per job, one job "
            "per core. Wall times (in the command list) are those of the job's process and include any time it was "
            "paused or shared its core (the three RecurrentPPO jobs on HalfCheetah-v5 at 300k ran three at a time on the "
            "two cores). Code: commit(s) "
            + ", ".join(sorted({r.get("commit", "unrecorded") for e in runs.values() for a in e.values() for r in a}))
            + " of this repository (the runner records the commit it ran from)."
        ),
        "",
        "![learning curves](figures/learning_overview.png)",
        "",
        *table,
        "",
        *(["Left out:", "", *[f"- {note}" for note in notes], ""] if notes else []),
        f"MuJoCo at {MUJOCO_BUDGET // 1000}k steps, median final return of AISPPO (shipped defaults) against each row "
        f"(level: the medians differ by at most {band:.0%} of the row's; these seeds chose the shipped entries):",
        "",
        *mujoco_win_loss(runs, level_within=band),
        "",
        f"The same on the mean of each run's last {LAST} evaluations (less noisy than one evaluation):",
        "",
        *mujoco_win_loss(runs, score=late_return, level_within=band),
        "",
        *sections,
        "## Ablations and variants (AISPPO's shipped and paper's configurations repeated for reference)",
        "",
        *variant_table,
        "",
        *variant_figures,
        "",
        "## Commands (one per job)",
        "",
        *command_lines(commands),
        "",
    ]
    args.output.write_text("\n".join(text))
    if args.readme is not None:
        args.readme.write_text(write_readme(args.readme.read_text(), STUDIES))
    print("\n".join(table))
    print(f"wrote {args.output} and {args.figures}/")
