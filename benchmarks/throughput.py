"""
Training throughput (env steps/s) of PPO, RecurrentPPO, GRU-PPO and AISPPO, measured side by side in one process.

Configuration (the paper's): n_steps 2048, batch_size 512, n_epochs 12, recurrent width 256, one torch thread.
``RecurrentPPO`` is matched to the GRU methods: one LSTM of 256 shared by actor and critic (``shared_lstm=True,
enable_critic_lstm=False``), as the learning benchmark runs it; ``RecurrentPPO-two-LSTMs`` is sb3-contrib's default
(an actor LSTM and a critic LSTM, 256 each).
``AISPPO-stored`` and ``AISPPO-exact`` are AISPPO with ``sequence_start_states="stored"`` / ``"exact"`` (the default is
``"chained"``): the cost of refreshing the sequence-start states. ``AISPPO-undetached`` is AISPPO with
``policy_kwargs=dict(detach_ais=False)`` (PPO's gradients into the GRU as well); ``AISPPO-state-target`` is that with
the next-state head on the MuJoCo state entries of the observation only (Humanoid-v5's entry). ``GRU-PPO-autograd``
and ``AISPPO-autograd`` take the GRU's gradients from autograd instead of the hand-written recurrence over a taped
pass (``taped_gru_gradients=False``).
``--setting memory`` measures the memory benchmark's configuration instead: the shared POPGym entry of each config
file (8 envs x 128 steps, minibatches of 256, 10 epochs; GRU 128 for the GRU methods, RecurrentPPO with its entry's
LSTM of 128 and critic LSTM), on a POPGym task (``--envs popgym-...``, wrapped as the entry wraps it), with four more
AISPPO rows: ``AISPPO-two-passes`` (the memory default with autograd's two backward passes through the GRU per
minibatch instead of one recurrence for both losses, ``AISPPO(..., taped_gru_gradients=False)``), ``AISPPO-episode``
(whole-episode sequences), ``AISPPO-detached`` (the memory entry before selection round 5: PPO's gradients stop at
z_t, the AIS at 1e-3, raw reward targets) and ``AISPPO-latent`` (the latent next-state target).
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
import sys
from pathlib import Path
from typing import Any

import torch as th
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

sys.path.insert(0, str(Path(__file__).resolve().parent))  # its two modules beside it, however it is loaded
from throughput_models import (
    ALGORITHMS,
    COMMON,
    MEMORY_ALGORITHMS,
    MEMORY_ONLY,
    make_memory_env,
    make_memory_model,
    make_model,
    memory_entry,
    mujoco_state_size,
)
from throughput_timing import CLOCKS, UPDATE_PARTS, peak_rss_of_one_update, time_phases

# What the tests and docs/performance.md name as throughput.py's (the models and timers live in the two modules).
__all__ = [
    "ALGORITHMS", "CLOCKS", "COMMON", "MEMORY_ALGORITHMS", "MEMORY_ONLY", "UPDATE_PARTS", "main", "make_memory_env",
    "make_memory_model", "make_model", "mujoco_state_size", "time_phases",
]  # fmt: skip


def build_parser() -> argparse.ArgumentParser:
    """The command line."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--envs", nargs="+", default=["HalfCheetah-v5", "Hopper-v5"])
    parser.add_argument(
        "--algos",
        nargs="+",
        default=None,
        choices=list(ALGORITHMS),
        help="default: PPO, both RecurrentPPOs, GRU-PPO and AISPPO (MuJoCo); every memory row (--setting memory)",
    )
    parser.add_argument("--n-envs", nargs="+", type=int, default=[1])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--updates", type=int, default=2, help="rollout+update cycles per measurement")
    parser.add_argument("--threads", type=int, default=1, help="torch threads (same for every algorithm)")
    parser.add_argument("--memory", action="store_true", help="also report peak RSS of one rollout+update")
    parser.add_argument("--output", type=Path, default=Path(__file__).parent / "results" / "throughput.json")
    parser.add_argument(
        "--setting", choices=("mujoco", "memory"), default="mujoco", help="the paper's MuJoCo one or the POPGym entries'"
    )
    parser.add_argument(
        "--clock",
        choices=tuple(CLOCKS),
        default="wall",
        help="wall seconds, or this process's CPU seconds (benchmark jobs beside it do not enter; in-process envs only)",
    )
    return parser


def main() -> None:
    parser = build_parser()
    args = parser.parse_args()
    if args.clock == "cpu" and max(args.n_envs) > 1:
        parser.error("--clock cpu counts this process only: SubprocVecEnv's workers (--n-envs > 1) would not enter it")
    if args.setting == "memory":
        run_memory(args)
        return
    args.algos = args.algos or ["PPO", "RecurrentPPO", "RecurrentPPO-two-LSTMs", "GRU-PPO", "AISPPO"]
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
                    phases = time_phases(model, args.updates, CLOCKS[args.clock])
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
                if "gru_forward_s" in samples[name][0]:
                    row["update_parts_s_per_update"] = {
                        part: statistics.median(s.get(part, 0.0) / args.updates for s in samples[name])
                        for part in UPDATE_PARTS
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

    print_tables(results)
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(json.dumps(results, indent=2))
    print(f"\nwrote {args.output}")


def print_tables(results: dict[str, Any]) -> None:
    """Markdown tables of the MuJoCo setting's speeds and (for the GRU methods) the parts of their update."""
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
    parts = [row for row in results["runs"] if "update_parts_s_per_update" in row]
    if parts:
        print("\nUpdate, seconds per 2048-step update (median):")
        print("| env | n_envs | algorithm | update | " + " | ".join(p.removesuffix("_s") for p in UPDATE_PARTS) + " | other |")
        print("|---|---|---|---|" + "---|" * (len(UPDATE_PARTS) + 1))
        for row in parts:
            values = row["update_parts_s_per_update"]
            other = row["train_s_per_update"] - sum(values.values())
            print(
                f"| {row['env']} | {row['n_envs']} | {row['algo']} | {row['train_s_per_update']:.3f} | "
                + " | ".join(f"{values[p]:.3f}" for p in UPDATE_PARTS)
                + f" | {other:.3f} |"
            )


def run_memory(args: argparse.Namespace) -> None:
    """``--setting memory``: the shared POPGym entries side by side, repeats interleaved, ratios per repeat."""
    algos = args.algos or list(MEMORY_ALGORITHMS)
    th.set_num_threads(args.threads)
    results: dict[str, Any] = {
        "config": {
            name: memory_entry(config) for name, config in (("ppo", "ppo"), ("ppo_lstm", "ppo_lstm"), ("ais_ppo", "ais_ppo"))
        },
        "machine": f"{platform.processor() or platform.machine()}, {th.get_num_threads()} torch thread(s)",
        "command": f"python benchmarks/throughput.py --setting memory --envs {' '.join(args.envs)} --algos {' '.join(algos)} "
        f"--repeats {args.repeats} --updates {args.updates} --threads {args.threads} --clock {args.clock}",
        "clock": "this process's CPU seconds" if args.clock == "cpu" else "wall seconds",
        "runs": [],
    }
    results["config"] = json.loads(json.dumps(results["config"], default=str))
    for name in algos:  # one untimed update each: the first model of a process pays one-off start-up costs
        make_memory_model(name, make_memory_env(args.envs[0], 0), 0).learn(1024)
    for env_id in args.envs:
        samples: dict[str, list[dict[str, float]]] = {name: [] for name in algos}
        for repeat in range(args.repeats):
            for name in algos:
                env = make_memory_env(env_id, repeat)
                samples[name].append(time_phases(make_memory_model(name, env, repeat), args.updates, CLOCKS[args.clock]))
                env.close()
                print(f"{env_id} repeat {repeat} {name:18s} {samples[name][-1]['steps_per_s']:8.0f} steps/s", flush=True)
        for name in algos:
            row: dict[str, Any] = {"env": env_id, "algo": name}
            for label, reference in (
                ("steps_per_s", None),
                ("ratio_to_recurrent_ppo", "RecurrentPPO"),
                ("ratio_to_aisppo", "AISPPO"),
            ):
                if reference is not None and reference not in samples:
                    continue
                values = [
                    s["steps_per_s"] / (1.0 if reference is None else r["steps_per_s"])
                    for s, r in zip(samples[name], samples[reference or name])
                ]
                row[label] = {"min": min(values), "median": statistics.median(values), "max": max(values)}
            row["collect_s_per_update"] = statistics.median(s["collect_s"] / args.updates for s in samples[name])
            row["train_s_per_update"] = statistics.median(s["train_s"] / args.updates for s in samples[name])
            results["runs"].append(row)
    print("\n| env | algorithm | steps/s (min / median / max) | × RecurrentPPO (median, range) | × AISPPO (median) |")
    print("|---|---|---|---|---|")
    for row in results["runs"]:
        s, r = (
            row["steps_per_s"],
            row.get("ratio_to_recurrent_ppo", {"median": float("nan"), "min": float("nan"), "max": float("nan")}),
        )
        a = row.get("ratio_to_aisppo", {"median": float("nan")})
        print(
            f"| {row['env']} | {row['algo']} | {s['min']:.0f} / {s['median']:.0f} / {s['max']:.0f} | "
            f"{r['median']:.2f} ({r['min']:.2f}–{r['max']:.2f}) | {a['median']:.2f} |"
        )
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(json.dumps(results, indent=2))
    print(f"\nwrote {args.output}")


if __name__ == "__main__":
    main()
