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
"""

import argparse
import itertools
import json
import os
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results" / "learning"
CONFIG = {
    "ppo": HERE / "hyperparams" / "ppo.yml",
    "ppo_lstm": HERE / "hyperparams" / "ppo_lstm.yml",
    "gru_ppo": HERE.parent / "sb3_ais" / "hyperparams" / "gru_ppo.yml",
    "ais_ppo": HERE.parent / "sb3_ais" / "hyperparams" / "ais_ppo.yml",
}
# Ablations of the paper (MMD kernels; MMD vs KL): AISPPO with one parameter changed, overriding the yaml.
VARIANTS = {
    "ais_ppo_mmd_gaussian": ("ais_ppo", ["ais_ipm:'mmd_gaussian'"]),
    "ais_ppo_mmd_laplace": ("ais_ppo", ["ais_ipm:'mmd_laplace'"]),
    "ais_ppo_kl_gaussian": ("ais_ppo", ["ais_ipm:'kl_gaussian'"]),
    # PPO gradients reach the GRU too (AIS loss kept). The policy_kwargs are those of the memory-task yaml entries.
    "ais_ppo_undetached": (
        "ais_ppo",
        ["policy_kwargs:dict(gru_hidden_size=64, net_arch=dict(pi=[64], vf=[64]), detach_ais=False)"],
    ),
    # Constant learning rate and clip range instead of the memory-task yaml's lin_ schedules (same for both GRU methods).
    "ais_ppo_constant_lr": ("ais_ppo", ["learning_rate:0.001", "clip_range:0.2"]),
    "gru_ppo_constant_lr": ("gru_ppo", ["learning_rate:0.001", "clip_range:0.2"]),
    # Without VecNormalize (the memory-task yaml entries normalise observations and rewards, but ais_ppo's CartPoleNoVel).
    "ais_ppo_no_normalize": ("ais_ppo", ["normalize:False"]),
    "gru_ppo_no_normalize": ("gru_ppo", ["normalize:False"]),
    # With VecNormalize: on MuJoCo (as rl-zoo's tuned PPO has; the paper's table does not) and ais_ppo's CartPoleNoVel.
    "ais_ppo_normalize": ("ais_ppo", ["normalize:True"]),
    "gru_ppo_normalize": ("gru_ppo", ["normalize:True"]),
    **{name: (name, []) for name in CONFIG},
}


def result_path(algo: str, env: str, seed: int, results: Path = RESULTS) -> Path:
    return results / f"{algo}__{env}__{seed}.json"


def run_job(algo: str, env: str, seed: int, budget: int, eval_freq: int, eval_episodes: int, results: Path) -> str:
    """Train one (algo, env, seed) job with rl-zoo and write its evaluation curve as JSON."""
    out = result_path(algo, env, seed, results)
    zoo_algo, overrides = VARIANTS[algo]
    with tempfile.TemporaryDirectory(prefix=f"{algo}_{env}_{seed}_") as log_folder:
        command = [
            sys.executable, "-m", "sb3_ais.zoo", "train", "--algo", zoo_algo, "--env", env, "-n", str(budget),
            "--seed", str(seed), "--eval-freq", str(eval_freq), "--eval-episodes", str(eval_episodes),
            "--n-eval-envs", "1", "--num-threads", "1", "--device", "cpu", "-f", log_folder,
            "--conf-file", str(CONFIG[zoo_algo]), "--verbose", "0",
        ]  # fmt: skip
        if overrides:
            command += ["-params", *overrides]
        start = time.time()
        completed = subprocess.run(command, capture_output=True, text=True)
        wall = time.time() - start
        if completed.returncode != 0:
            (results / f"{out.stem}.log").write_text(completed.stdout + completed.stderr)
            return f"FAILED {out.name} (see {out.stem}.log)"
        evaluations = next(Path(log_folder).rglob("evaluations.npz"))
        data = np.load(evaluations)
    record = {
        "algo": algo,
        "zoo_algo": zoo_algo,
        "overrides": overrides,
        "env": env,
        "seed": seed,
        "budget": budget,
        "eval_freq": eval_freq,
        "eval_episodes": eval_episodes,
        "timesteps": data["timesteps"].tolist(),
        "returns": data["results"].tolist(),
        "episode_lengths": data["ep_lengths"].tolist(),
        "wall_seconds": wall,
        "commit": _commit(),
        "command": " ".join(command[1:]).replace(log_folder, "<tmp>"),
    }
    out.write_text(json.dumps(record))
    return f"done {out.name} in {wall:.0f}s, final mean return {np.mean(data['results'][-1]):.1f}"


def _commit() -> str:
    """The git commit of the code that ran (the benchmark may run from a snapshot worktree)."""
    result = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=HERE, capture_output=True, text=True)
    return result.stdout.strip() or "unknown"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--algos", nargs="+", default=["ppo", "ppo_lstm", "gru_ppo", "ais_ppo"], choices=list(VARIANTS))
    parser.add_argument("--envs", nargs="+", default=["Hopper-v5", "HalfCheetah-v5", "CartPoleNoVel-v1", "PendulumNoVel-v1"])
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    parser.add_argument("--budget", type=int, default=300_000, help="environment steps per job (same for all)")
    parser.add_argument("--eval-freq", type=int, default=10_000)
    parser.add_argument("--eval-episodes", type=int, default=10)
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="parallel processes (default: one per CPU core)")
    parser.add_argument("--results", type=Path, default=RESULTS)
    args = parser.parse_args()
    if args.budget <= 0 or args.eval_freq <= 0 or args.eval_freq > args.budget:
        parser.error("need 0 < --eval-freq <= --budget")
    if args.jobs < 1:
        parser.error(f"--jobs must be at least 1, got {args.jobs}")
    args.results.mkdir(parents=True, exist_ok=True)

    # Seeds outermost: a study stopped early still has complete (algo x env) sets for the first seeds.
    todo = [
        (algo, env, seed)
        for seed, env, algo in itertools.product(args.seeds, args.envs, args.algos)
        if not result_path(algo, env, seed, args.results).exists()
    ]
    print(f"{len(todo)} jobs to run ({args.jobs} in parallel); finished jobs are skipped", flush=True)
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        futures = [
            pool.submit(run_job, algo, env, seed, args.budget, args.eval_freq, args.eval_episodes, args.results)
            for algo, env, seed in todo
        ]
        for future in as_completed(futures):
            print(future.result(), flush=True)


if __name__ == "__main__":
    main()
