"""
AISPPO next to stock PPO on a task where memory matters, with the shipped hyperparameters of both.

``CartPoleNoVel-v1`` (rl-zoo's CartPole with the velocities hidden) is not Markov in its observation: a memoryless
policy cannot tell which way the pole moves. AISPPO's GRU history compressor recovers it. Both algorithms get the same
budget and the same evaluation (deterministic policy, 5 episodes every 10k steps, on a separate env); the figure and
the printed final returns show the difference. About 3 minutes on 2 CPU cores.

    make demo                                   # = python examples/demo.py
    python examples/demo.py --env Hopper-v5 --timesteps 300000   # a MuJoCo task (much longer)

Hyperparameters: AISPPO from ``sb3_ais/hyperparams/ais_ppo.yml``, PPO from ``benchmarks/hyperparams/ppo.yml``
(rl-zoo's tuned values), the files the benchmarks use. Outputs go to ``demo_output/``: the trained AISPPO model,
``learning_curves.png`` and TensorBoard logs.
"""

import argparse
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import rl_zoo3.import_envs  # noqa: F401  (registers CartPoleNoVel-v1 and the other NoVel tasks)
import torch as th
import yaml
from rl_zoo3.utils import linear_schedule
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import EvalCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import VecNormalize
from torch import nn

from sb3_ais import AISPPO

ROOT = Path(__file__).resolve().parent.parent
HYPERPARAMETERS = {
    "AISPPO": (AISPPO, ROOT / "sb3_ais" / "hyperparams" / "ais_ppo.yml"),
    "PPO": (PPO, ROOT / "benchmarks" / "hyperparams" / "ppo.yml"),
}


def load_hyperparameters(path: Path, env_id: str) -> tuple[dict[str, Any], int, dict[str, Any] | None]:
    """
    An rl-zoo yaml entry as constructor keyword arguments (the subset of rl-zoo's preprocessing these files use).

    :return: ``(kwargs, n_envs, VecNormalize kwargs or None)``
    """
    entries = yaml.safe_load(path.read_text())
    if env_id not in entries:
        raise SystemExit(f"{path.relative_to(ROOT)} has no entry for {env_id}; choose one of {sorted(entries)}")
    kwargs = dict(entries[env_id])
    for key in ("n_timesteps", "policy"):
        kwargs.pop(key, None)
    n_envs = kwargs.pop("n_envs", 1)
    normalize = kwargs.pop("normalize", False)
    for key, value in kwargs.items():
        if isinstance(value, str) and value.startswith("lin_"):
            kwargs[key] = linear_schedule(float(value.removeprefix("lin_")))
    if isinstance(kwargs.get("policy_kwargs"), str):
        kwargs["policy_kwargs"] = eval(kwargs["policy_kwargs"], {"dict": dict, "nn": nn})
    normalize_kwargs = None
    if normalize:
        normalize_kwargs = {"gamma": kwargs.get("gamma", 0.99), **(normalize if isinstance(normalize, dict) else {})}
    return kwargs, n_envs, normalize_kwargs


def train(name: str, env_id: str, timesteps: int, seed: int, output: Path) -> tuple[Any, np.lib.npyio.NpzFile]:
    algorithm, path = HYPERPARAMETERS[name]
    kwargs, n_envs, normalize_kwargs = load_hyperparameters(path, env_id)
    env = make_vec_env(env_id, n_envs=n_envs, seed=seed)
    eval_env = make_vec_env(env_id, n_envs=1, seed=seed + 1000)
    if normalize_kwargs is not None:
        env = VecNormalize(env, **normalize_kwargs)
        # Evaluation reads the training statistics (EvalCallback syncs them) and reports unnormalised rewards.
        eval_env = VecNormalize(eval_env, training=False, norm_reward=False, **normalize_kwargs)
    log_path = output / name
    evaluation = EvalCallback(
        eval_env, n_eval_episodes=5, eval_freq=max(10_000 // n_envs, 1), log_path=str(log_path), verbose=0
    )
    policy = "AISGRUPolicy" if algorithm is AISPPO else "MlpPolicy"
    model = algorithm(policy, env, seed=seed, tensorboard_log=str(output / "tensorboard"), **kwargs)
    print(f"training {name} on {env_id} for {timesteps} steps")
    model.learn(timesteps, callback=evaluation, progress_bar=True)
    return model, np.load(log_path / "evaluations.npz")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", default="CartPoleNoVel-v1")
    parser.add_argument("--timesteps", type=int, default=100_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--output", type=Path, default=Path("demo_output"))
    args = parser.parse_args()
    if args.timesteps < 10_000:
        parser.error(f"--timesteps must be at least 10000 (one evaluation), got {args.timesteps}")
    th.set_num_threads(1)
    args.output.mkdir(parents=True, exist_ok=True)

    plt.figure(figsize=(6, 4))
    finals = {}
    for name, color in (("PPO", "tab:gray"), ("AISPPO", "tab:red")):
        model, evaluations = train(name, args.env, args.timesteps, args.seed, args.output)
        steps, returns = evaluations["timesteps"], evaluations["results"]
        finals[name] = returns[-1]
        plt.plot(steps, np.median(returns, axis=1), marker="o", color=color, label=f"{name} (median of 5 episodes)")
        plt.fill_between(steps, *np.percentile(returns, [25, 75], axis=1), color=color, alpha=0.2)
        if name == "AISPPO":
            model.save(args.output / f"aisppo_{args.env}")
    plt.xlabel("environment steps")
    plt.ylabel("evaluation return")
    plt.title(f"{args.env}, seed {args.seed}")
    plt.legend()
    plt.tight_layout()
    plt.savefig(args.output / "learning_curves.png", dpi=120)
    for name, returns in finals.items():
        print(
            f"{args.env}, {name} after {args.timesteps} steps: return {returns.mean():.1f} ± {returns.std():.1f} (5 episodes)"
        )
    print(f"saved {args.output / f'aisppo_{args.env}.zip'} and {args.output / 'learning_curves.png'}")


if __name__ == "__main__":
    main()
