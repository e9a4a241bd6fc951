"""
Learning-curve benchmark: (algorithm x env x seed) jobs with one budget for all algorithms, run through rl-zoo.

Each job is ``python -m sb3_ais.zoo train --algo A --env E -n BUDGET --seed S --eval-freq F --eval-episodes K``:
the deterministic policy is evaluated on a separate env every F steps (rl-zoo's EvalCallback, K episodes). The
result of each job is one JSON file ``benchmarks/results/learning/<algo>__<env>__<seed>.json``; a job whose file
exists is skipped, so an interrupted study resumes where it stopped. ``--jobs`` runs jobs in parallel processes
(one torch thread each; by default one per CPU core, so a larger machine is filled without flags).

Hyperparameters: ``ais_ppo``/``gru_ppo`` from ``sb3_ais/hyperparams``; ``ppo`` and ``ppo_lstm`` (RecurrentPPO) from
``benchmarks/hyperparams`` (rl-zoo's tuned values where rl-zoo has them, see the comments there).

    python benchmarks/learning.py --envs Hopper-v5 CartPoleNoVel-v1 --budget 50000 --seeds 0 1 2 --jobs 2

A study declared in ``benchmarks/studies/<NAME>.yml`` (rows, tasks, seeds, budgets, evaluation, folder; see
docs/benchmarks.md) runs by name, on one machine or split over several (``--shard K/N``: every N-th job from the K-th):

    python benchmarks/learning.py --study memory_500k --shard 2/4
"""

import argparse
import itertools
import json
import os
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import variants
from code_identity import check_row_code, code_paths, fingerprint, library_versions, uncommitted_paths
from jobs import RESULTS, is_finished, machine_description, result_path, run_job, training_episode_returns
from studies import load_studies, load_study
from variants import (
    _AIS_MUJOCO_DEFAULT,
    _FORMER_MEMORY_AIS,
    _POPGYM_NET,
    _PPO_ROLLOUT,
    ADOPTED_PROBES,
    CONFIG,
    FACTORS,
    FRAME_STACK_PREFIX,
    SHIPPED_VARIANTS,
    VARIANTS,
    ZOO_NAMES,
    config_entry,
    frame_stack_size,
    overrides_for,
    study_rows,
    variant,
)

# The names above are re-exported: the tests and reporting read them from the runner, as a user reads its CLI.
__all__ = [
    "ADOPTED_PROBES", "CONFIG", "FACTORS", "FRAME_STACK_PREFIX", "SHIPPED_VARIANTS", "VARIANTS", "ZOO_NAMES",
    "_AIS_MUJOCO_DEFAULT", "_FORMER_MEMORY_AIS", "_POPGYM_NET", "_PPO_ROLLOUT", "config_entry", "fingerprint",
    "frame_stack_size", "is_finished", "library_versions", "load_study", "machine_description", "overrides_for",
    "result_path", "run_job", "study_rows", "training_episode_returns", "variant", "variants",
]  # fmt: skip


def _algorithm_argument(algo: str) -> str:
    try:
        variant(algo)
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None
    return algo


def build_parser() -> argparse.ArgumentParser:
    """The command line (also read by the test that checks the Makefile's jobs against the committed results)."""
    # No abbreviations: --study narrows by the flags given as written (--seeds, not --seed).
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter, allow_abbrev=False
    )
    parser.add_argument(
        "--algos",
        nargs="+",
        type=_algorithm_argument,
        default=["ppo", "ppo_lstm", "gru_ppo", "ais_ppo"],
        help=f"names of VARIANTS, or {FRAME_STACK_PREFIX}<k> (PPO with the last k observations stacked)",
    )
    parser.add_argument("--envs", nargs="+", default=["Hopper-v5", "HalfCheetah-v5", "CartPoleNoVel-v1", "PendulumNoVel-v1"])
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    parser.add_argument("--budget", type=int, default=300_000, help="environment steps per job (same for all)")
    parser.add_argument("--eval-freq", type=int, default=10_000)
    parser.add_argument("--eval-episodes", type=int, default=10)
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="parallel processes (default: one per CPU core)")
    parser.add_argument("--results", type=Path, default=RESULTS)
    parser.add_argument(
        "--study",
        help="run a study declared in benchmarks/studies/<STUDY>.yml (its rows, tasks, seeds, budgets, evaluation and "
        "folder; --algos/--envs/--seeds then only narrow it down)",
    )
    parser.add_argument(
        "--allow-code-change",
        nargs="+",
        default=[],
        metavar="ROW",
        help="add jobs to these study rows although their recorded jobs ran other code (once a rerun shows the same numbers)",
    )
    parser.add_argument("--shard", type=_shard, default=(1, 1), help="K/N: run every N-th job of the study from the K-th")
    return parser


def _shard(value: str) -> tuple[int, int]:
    try:
        k, n = (int(part) for part in value.split("/"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"--shard takes K/N (e.g. 2/4), got {value!r}") from None
    if not 1 <= k <= n:
        raise argparse.ArgumentTypeError(f"--shard K/N needs 1 <= K <= N, got {value!r}")
    return k, n


def study_todo(args: argparse.Namespace, given: set[str]) -> list[tuple]:
    """
    The unfinished jobs of ``--study``, as ``(algo, env, seed, budget, eval_freq, eval_episodes, results,
    memory_entry, code)``, narrowed by whichever of --algos/--envs/--seeds were given, then sharded. Where the study
    declares its rows' code, a row whose recorded jobs ran other code is refused (``code_identity``).
    """
    studies = load_studies()
    if args.study not in studies:
        raise SystemExit(f"--study {args.study!r}: no benchmarks/studies/{args.study}.yml (declared: {', '.join(studies)})")
    study = studies[args.study]
    jobs = [
        (
            row.name,
            task.env,
            seed,
            task.budget,
            task.eval_freq,
            task.eval_episodes,
            study.folder(row, task),
            task.memory_entry,
            _row_code(study, row.name, row.name in args.allow_code_change),
        )
        for row, task, seed in study.jobs()
        if ("algos" not in given or row.name in args.algos)
        and ("envs" not in given or task.env in args.envs)
        and ("seeds" not in given or seed in args.seeds)
    ]
    for algo, env, seed, budget, eval_freq, eval_episodes, results, *_ in jobs:
        path = result_path(algo, env, seed, results)
        if is_finished(path):
            # The file name is the job's identity: a file of other settings is another job, not this one done.
            record = json.loads(path.read_text())
            recorded = tuple(record.get(key) for key in ("budget", "eval_freq", "eval_episodes"))
            if recorded != (budget, eval_freq, eval_episodes):
                raise SystemExit(
                    f"{path} holds a job of budget, eval_freq, eval_episodes {recorded}; study {study.name} declares "
                    f"{(budget, eval_freq, eval_episodes)} for it: move the file or give the study another folder"
                )
    unknown = set(args.allow_code_change) - {row.name for row in study.rows}
    if unknown:
        raise SystemExit(f"--allow-code-change names rows study {study.name} does not have: {sorted(unknown)}")
    _check_code(study, {job[0] for job in jobs}, set(args.allow_code_change))
    k, n = args.shard
    return [
        job for i, job in enumerate(jobs) if i % n == k - 1 and not is_finished(result_path(job[0], job[1], job[2], job[6]))
    ]


def _row_code(study, row: str, allowed: bool) -> tuple[tuple[str, ...], bool] | None:
    paths = code_paths(dict(study.code), row)
    return None if paths is None else (tuple(paths), allowed)


def _check_code(study, rows: set[str], allowed: set[str]) -> None:
    """Keep each row of a study that declares its code on one code: its recorded jobs' fingerprint, and committed."""
    for row in sorted(rows):
        paths = code_paths(dict(study.code), row)
        if paths is None:
            continue
        if changed := uncommitted_paths(list(paths)):
            raise SystemExit(f"row {row}: its code has uncommitted changes ({', '.join(changed)}): commit before its jobs")
        recorded = {
            path.name: json.loads(path.read_text()).get("code_fingerprint")
            for cell in study.cells()
            if cell.row.name == row and cell.runs
            for path in cell.paths()
            if is_finished(path)
        }
        check_row_code(row, list(paths), fingerprint(list(paths), library_versions()), recorded, row in allowed)


def main() -> None:
    parser = build_parser()
    args = parser.parse_args()
    given = {a.split("=")[0].removeprefix("--") for a in sys.argv[1:] if a.startswith("--")}
    # A flag the chosen mode does not read is refused, not ignored: a study declares its own budget and folders.
    unread = given & ({"results", "budget", "eval-freq", "eval-episodes"} if args.study else {"shard", "allow-code-change"})
    if unread:
        mode = "with --study (the study declares them)" if args.study else "without --study"
        parser.error(f"{', '.join('--' + name for name in sorted(unread))} not read {mode}")
    if args.budget <= 0 or args.eval_freq <= 0 or args.eval_freq > args.budget:
        parser.error("need 0 < --eval-freq <= --budget")
    if args.jobs < 1:
        parser.error(f"--jobs must be at least 1, got {args.jobs}")

    if args.study:
        todo = study_todo(args, given & {"algos", "envs", "seeds"})
    else:
        # Seeds outermost: a study stopped early still has complete (algo x env) sets for the first seeds.
        todo = [
            (algo, env, seed, args.budget, args.eval_freq, args.eval_episodes, args.results, False, None)
            for seed, env, algo in itertools.product(args.seeds, args.envs, args.algos)
            if not is_finished(result_path(algo, env, seed, args.results))
        ]
    for *_, results, _memory_entry, _code in todo:
        results.mkdir(parents=True, exist_ok=True)
    print(f"{len(todo)} jobs to run ({args.jobs} in parallel); finished jobs are skipped", flush=True)
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        futures = [pool.submit(run_job, *job) for job in todo]
        for future in as_completed(futures):
            print(future.result(), flush=True)


if __name__ == "__main__":
    main()
