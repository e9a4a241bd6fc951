"""
Training throughput (env steps/s) of PPO, RecurrentPPO, GRU-PPO and AISPPO, measured side by side in one process.

Configuration (the paper's): n_steps 2048, batch_size 512, n_epochs 12, recurrent width 256, one torch thread.
Each algorithm trains ``--updates`` rollout+update cycles per repeat; repeats interleave the algorithms so slow
drifts of the machine hit all of them alike. Reports min/median/max steps/s, the ratio to PPO of each repeat,
the time split into rollout collection and update (and, for AISPPO, the update split into AIS and PPO work is
inseparable: one GRU pass feeds both losses), and optionally the peak RSS of one rollout+update.

    python benchmarks/throughput.py --envs HalfCheetah-v5 Hopper-v5 --repeats 3
    python benchmarks/throughput.py --n-envs 1 4 8 --repeats 3     # scaling with SubprocVecEnv for n_envs > 1
"""

import argparse
import json
import multiprocessing
import platform
import statistics
import time
from pathlib import Path
from typing import Any

import torch as th
from sb3_contrib import RecurrentPPO
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

from sb3_ais import AISPPO, GRUPPO

COMMON = dict(n_steps=2048, batch_size=512, n_epochs=12, gamma=0.99, ent_coef=0.0, clip_range=0.2)


def make_model(name: str, env: Any, n_envs: int, seed: int):
    n_steps = max(COMMON["n_steps"] // n_envs, 64)
    kwargs = {**COMMON, "n_steps": n_steps, "seed": seed}
    if name == "PPO":
        return PPO("MlpPolicy", env, **kwargs)
    if name == "RecurrentPPO":
        return RecurrentPPO("MlpLstmPolicy", env, policy_kwargs=dict(lstm_hidden_size=256), **kwargs)
    if name == "GRU-PPO":
        return GRUPPO("AISGRUPolicy", env, **kwargs)
    if name == "AISPPO":
        return AISPPO("AISGRUPolicy", env, **kwargs)
    raise ValueError(f"unknown algorithm {name!r}")


def time_phases(model, updates: int) -> dict[str, float]:
    """Train for ``updates`` cycles and return the seconds spent collecting, updating, and in all."""
    phases = {"collect_s": 0.0, "train_s": 0.0}
    collect, train = model.collect_rollouts, model.train

    def timed_collect(*args, **kwargs):
        start = time.perf_counter()
        result = collect(*args, **kwargs)
        phases["collect_s"] += time.perf_counter() - start
        return result

    def timed_train(*args, **kwargs):
        start = time.perf_counter()
        train(*args, **kwargs)
        phases["train_s"] += time.perf_counter() - start

    model.collect_rollouts, model.train = timed_collect, timed_train
    steps = updates * model.n_steps * model.n_envs
    start = time.perf_counter()
    model.learn(steps)
    phases["total_s"] = time.perf_counter() - start
    phases["steps_per_s"] = steps / phases["total_s"]
    return phases


def _status_mib(field: str) -> float:
    """A memory field (``VmRSS``, ``VmHWM``) of this process from /proc/self/status, in MiB."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1]) / 1024
    raise RuntimeError(f"{field} not in /proc/self/status")


def peak_rss_of_one_update(name: str, env_id: str, threads: int) -> tuple[float, float]:
    """
    Peak resident memory (MiB) of a process that builds the model and runs one rollout+update.

    The high-water mark is reset after the imports (Linux ``clear_refs``), so the peak is that of model building,
    rollout and update, not of importing the libraries.

    :return: ``(peak RSS, peak RSS minus the RSS after the imports)``
    """
    th.set_num_threads(threads)
    Path("/proc/self/clear_refs").write_text("5")  # resets VmHWM to the current RSS
    baseline = _status_mib("VmRSS")
    model = make_model(name, make_vec_env(env_id, n_envs=1), 1, seed=0)
    model.learn(model.n_steps)
    peak = _status_mib("VmHWM")
    return peak, peak - baseline


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--envs", nargs="+", default=["HalfCheetah-v5", "Hopper-v5"])
    parser.add_argument("--algos", nargs="+", default=["PPO", "RecurrentPPO", "GRU-PPO", "AISPPO"])
    parser.add_argument("--n-envs", nargs="+", type=int, default=[1])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--updates", type=int, default=2, help="rollout+update cycles per measurement")
    parser.add_argument("--threads", type=int, default=1, help="torch threads (same for every algorithm)")
    parser.add_argument("--memory", action="store_true", help="also report peak RSS of one rollout+update")
    parser.add_argument("--output", type=Path, default=Path(__file__).parent / "results" / "throughput.json")
    args = parser.parse_args()
    if args.repeats < 1 or args.updates < 1:
        parser.error("--repeats and --updates must be >= 1")
    th.set_num_threads(args.threads)

    results: dict[str, Any] = {
        "config": {**COMMON, "recurrent_width": 256, "threads": args.threads, "updates": args.updates},
        "machine": f"{platform.processor() or platform.machine()}, {th.get_num_threads()} torch thread(s)",
        "command": "python benchmarks/throughput.py "
        + " ".join(
            f"--{k.replace('_', '-')} {' '.join(map(str, v)) if isinstance(v, list) else v}"
            for k, v in vars(args).items()
            if k != "output"
        ),
        "runs": [],
    }
    # One untimed rollout+update per algorithm first: the first model of a process pays one-off start-up costs.
    for name in args.algos:
        model = make_model(name, make_vec_env(args.envs[0], n_envs=1), 1, seed=0)
        model.learn(model.n_steps)
    for env_id in args.envs:
        for n_envs in args.n_envs:
            samples: dict[str, list[dict[str, float]]] = {name: [] for name in args.algos}
            for repeat in range(args.repeats):
                for name in args.algos:
                    vec_cls = SubprocVecEnv if n_envs > 1 else DummyVecEnv
                    env = make_vec_env(env_id, n_envs=n_envs, seed=repeat, vec_env_cls=vec_cls)
                    model = make_model(name, env, n_envs, seed=repeat)
                    phases = time_phases(model, args.updates)
                    env.close()
                    samples[name].append(phases)
                    print(f"{env_id} n_envs={n_envs} repeat {repeat} {name:13s} {phases['steps_per_s']:8.0f} steps/s")
            for name in args.algos:
                speeds = [s["steps_per_s"] for s in samples[name]]
                ratios = [
                    s["steps_per_s"] / p["steps_per_s"] for s, p in zip(samples[name], samples.get("PPO", samples[name]))
                ]
                row = {
                    "env": env_id,
                    "n_envs": n_envs,
                    "algo": name,
                    "steps_per_s": {"min": min(speeds), "median": statistics.median(speeds), "max": max(speeds)},
                    "ratio_to_ppo": {"min": min(ratios), "median": statistics.median(ratios), "max": max(ratios)},
                    "collect_s_per_update": statistics.median(s["collect_s"] / args.updates for s in samples[name]),
                    "train_s_per_update": statistics.median(s["train_s"] / args.updates for s in samples[name]),
                }
                if "RecurrentPPO" in samples:
                    vs_rppo = [s["steps_per_s"] / r["steps_per_s"] for s, r in zip(samples[name], samples["RecurrentPPO"])]
                    row["ratio_to_recurrent_ppo"] = {
                        "min": min(vs_rppo),
                        "median": statistics.median(vs_rppo),
                        "max": max(vs_rppo),
                    }
                results["runs"].append(row)
    if args.memory:
        # A fresh process per algorithm, so that each peak RSS covers that algorithm's rollout+update alone.
        context = multiprocessing.get_context("spawn")
        results["peak_rss_mib"] = {}
        for name in args.algos:
            with context.Pool(1) as pool:
                peak, above_imports = pool.apply(peak_rss_of_one_update, (name, args.envs[0], args.threads))
            results["peak_rss_mib"][name] = {"peak": peak, "above_imports": above_imports}
            print(f"peak RSS of one rollout+update, {name}: {peak:.0f} MiB ({above_imports:.0f} MiB above the imports)")

    print()
    header = ["env", "n_envs", "algorithm", "steps/s (min / median / max)", "× PPO (median, range)", "× RecurrentPPO"]
    print("| " + " | ".join([*header, "rollout s/update", "update s/update"]) + " |")
    print("|---|---|---|---|---|---|---|---|")
    for row in results["runs"]:
        s, r = row["steps_per_s"], row["ratio_to_ppo"]
        rr = row.get("ratio_to_recurrent_ppo", {}).get("median", float("nan"))
        print(
            f"| {row['env']} | {row['n_envs']} | {row['algo']} | {s['min']:.0f} / {s['median']:.0f} / {s['max']:.0f} | "
            f"{r['median']:.2f} ({r['min']:.2f}–{r['max']:.2f}) | {rr:.1f} | {row['collect_s_per_update']:.2f} | "
            f"{row['train_s_per_update']:.2f} |"
        )
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(json.dumps(results, indent=2))
    print(f"\nwrote {args.output}")


if __name__ == "__main__":
    main()
