"""
Returns of the uniform random policy on the tasks whose study aggregate declares ``random_scores``: the zero of the
MuJoCo aggregate's normalisation, (score − random) / (PPO − random) (Agarwal et al., NeurIPS 2021, normalise Atari
so; D4RL takes its random scores the same way). Each task is the env as ``gymnasium.make`` builds it, the return
undiscounted and unnormalised, as the studies' evaluations report it.

    python benchmarks/random_scores.py --episodes 100    # writes benchmarks/results/random_scores.json
"""

import argparse
import json
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from studies import load_studies  # noqa: E402

import sb3_ais  # noqa: E402, F401  (registers the partially observed MuJoCo ids)

OUTPUT = HERE / "results" / "random_scores.json"


def normalised_tasks() -> list[str]:
    """:return: the tasks of the declared studies whose aggregate is normalised by random scores, sorted"""
    studies = [study for study in load_studies().values() if "random_scores" in study.report.get("aggregate", {})]
    return sorted({task.env for study in studies for task in study.tasks})


def random_returns(env_id: str, episodes: int, seed: int = 0) -> list[float]:
    """
    :param env_id: a gymnasium env id
    :param episodes: how many episodes to roll out
    :param seed: the actions' seed; episode i resets with ``seed + i``
    :return: each episode's return under actions drawn uniformly from the action space
    """
    if episodes < 1:
        raise ValueError(f"episodes must be at least 1, got {episodes}")
    env = gym.make(env_id)
    env.action_space.seed(seed)
    returns = []
    for episode in range(episodes):
        env.reset(seed=seed + episode)
        total, done = 0.0, False
        while not done:
            _, reward, terminated, truncated, _ = env.step(env.action_space.sample())
            total += float(reward)
            done = terminated or truncated
        returns.append(total)
    env.close()
    return returns


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument(
        "--envs", nargs="+", default=None, help="default: the tasks of the studies whose aggregate names random_scores"
    )
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--output", type=Path, default=OUTPUT)
    args = parser.parse_args()
    envs = args.envs or normalised_tasks()
    scores = {}
    for env_id in envs:
        returns = np.array(random_returns(env_id, args.episodes, args.seed))
        scores[env_id] = {
            "mean": float(returns.mean()),
            "standard_error": float(returns.std(ddof=1) / np.sqrt(len(returns))) if len(returns) > 1 else 0.0,
            "episodes": len(returns),
        }
        print(f"{env_id}: {scores[env_id]['mean']:.1f} ± {scores[env_id]['standard_error']:.1f} ({len(returns)} episodes)")
    command = f"python benchmarks/random_scores.py --episodes {args.episodes} --seed {args.seed}"
    if args.envs:
        command += f" --envs {' '.join(args.envs)}"
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(json.dumps({"command": command, "scores": scores}, indent=2) + "\n")
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
