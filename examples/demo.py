"""
Train AISPPO on Hopper-v5 with a progress bar, evaluate it, save the model and a learning curve.

Run with ``make demo`` (or ``python examples/demo.py --timesteps 50000``). The default budget finishes in under
ten minutes on 2 CPU cores. Outputs go to ``demo_output/``.
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import torch as th
from stable_baselines3.common.callbacks import EvalCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy

from sb3_ais import AISPPO


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", default="Hopper-v5")
    parser.add_argument("--timesteps", type=int, default=100_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--output", type=Path, default=Path("demo_output"))
    args = parser.parse_args()
    if args.timesteps <= 0:
        parser.error(f"--timesteps must be positive, got {args.timesteps}")
    th.set_num_threads(1)
    args.output.mkdir(parents=True, exist_ok=True)

    env = make_vec_env(args.env, n_envs=1, seed=args.seed)
    eval_env = make_vec_env(args.env, n_envs=1, seed=args.seed + 1000)
    eval_callback = EvalCallback(eval_env, n_eval_episodes=5, eval_freq=10_240, log_path=str(args.output), verbose=0)
    model = AISPPO("AISGRUPolicy", env, seed=args.seed, verbose=0, tensorboard_log=str(args.output / "tensorboard"))
    model.learn(args.timesteps, callback=eval_callback, progress_bar=True)

    mean_return, std_return = evaluate_policy(model, eval_env, n_eval_episodes=10, deterministic=True)
    model.save(args.output / f"aisppo_{args.env}")
    print(f"{args.env}: AISPPO after {args.timesteps} steps: return {mean_return:.1f} ± {std_return:.1f} (10 episodes)")

    evaluations = np.load(args.output / "evaluations.npz")
    returns = evaluations["results"]
    plt.figure(figsize=(6, 4))
    plt.plot(evaluations["timesteps"], np.median(returns, axis=1), marker="o", label="AISPPO (median of 5 episodes)")
    plt.fill_between(
        evaluations["timesteps"], np.percentile(returns, 25, axis=1), np.percentile(returns, 75, axis=1), alpha=0.3
    )
    plt.xlabel("environment steps")
    plt.ylabel("evaluation return")
    plt.title(f"AISPPO on {args.env}")
    plt.legend()
    plt.tight_layout()
    plt.savefig(args.output / "learning_curve.png", dpi=120)
    print(f"saved {args.output / f'aisppo_{args.env}.zip'} and {args.output / 'learning_curve.png'}")


if __name__ == "__main__":
    main()
