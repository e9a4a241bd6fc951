"""
The two terms of the AIS loss after a short training run of the shared POPGym entry, as TensorBoard logs them
(``train/ais_reward_loss``, ``train/ais_transition_loss``): how much of the loss the reward term is on a task.

    python benchmarks/ais_loss_terms.py --env popgym-CountRecallEasy-v0 --steps 20480 [--standardize-rewards]

Runs AISPPO with ``ais_ppo.yml``'s ``popgym`` entry (the one of discrete-action tasks) as it was when this probe
chose what to change (``FORMER_ENTRY``: PPO's gradients stop at z_t, the AIS at 1e-3), on 8 envs with reward
normalisation (VecNormalize, as the zoo does), one thread, seed 0, and prints the last update's loss terms and the
rollout's (normalised) reward spread. ``--memory-default``: the entry as it is now instead (standardised reward
targets unless ``--no-standardize-rewards``).
"""

import argparse
import sys
from pathlib import Path

import numpy as np
import torch as th
from stable_baselines3.common.vec_env import VecNormalize

from sb3_ais import AISPPO

sys.path.insert(0, str(Path(__file__).resolve().parent))
from throughput import make_memory_env, memory_entry


# What the memory entry was before selection round 5 changed it (commit 766e508): the measurements in docs/findings.md.
FORMER_ENTRY = {"detach_ais": True, "ais_learning_rate": 1e-3, "ais_standardize_rewards": False}


def loss_terms(
    env_id: str, steps: int, standardize_rewards: bool | None = None, seed: int = 0, memory_default: bool = False
) -> dict[str, float]:
    """
    :param env_id: a POPGym id
    :param steps: environment steps to train for
    :param standardize_rewards: AISPPO's ``ais_standardize_rewards`` (None: the entry's; False for the former one)
    :param seed: the seed
    :param memory_default: the memory entry as it is now, not ``FORMER_ENTRY``'s
    :return: the last update's ``ais_reward_loss``, ``ais_transition_loss``, ``ais_loss`` and the last rollout's
        reward mean and standard deviation
    """
    env = VecNormalize(make_memory_env(env_id, seed), norm_obs=False, norm_reward=True)
    kwargs = memory_entry("ais_ppo")
    if not memory_default:
        kwargs["ais_learning_rate"] = FORMER_ENTRY["ais_learning_rate"]
        kwargs["policy_kwargs"] = {**kwargs["policy_kwargs"], "detach_ais": FORMER_ENTRY["detach_ais"]}
        kwargs["ais_coef"] = None  # the coupled update's weight: refused with the AIS detached
        kwargs["ais_standardize_rewards"] = FORMER_ENTRY["ais_standardize_rewards"]
    if standardize_rewards is not None:
        kwargs["ais_standardize_rewards"] = standardize_rewards
    model = AISPPO("AISGRUPolicy", env, seed=seed, **kwargs)
    model.learn(steps)
    logged = model.logger.name_to_value
    rewards = model.rollout_buffer.ais_rewards
    return {
        "ais_reward_loss": float(logged["train/ais_reward_loss"]),
        "ais_transition_loss": float(logged["train/ais_transition_loss"]),
        "ais_loss": float(logged["train/ais_loss"]),
        "reward_mean": float(np.mean(rewards)),
        "reward_std": float(np.std(rewards)),
    }


def main() -> None:
    """Print the loss terms of ``--env`` after ``--steps`` steps."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", default="popgym-CountRecallEasy-v0")
    parser.add_argument("--steps", type=int, default=20480)
    parser.add_argument("--standardize-rewards", action=argparse.BooleanOptionalAction, default=None)
    parser.add_argument("--memory-default", action="store_true", help="the memory entry as it is now")
    args = parser.parse_args()
    if args.steps < 1:
        parser.error(f"--steps must be at least 1, got {args.steps}")
    th.set_num_threads(1)
    for key, value in loss_terms(args.env, args.steps, args.standardize_rewards, memory_default=args.memory_default).items():
        print(f"{key}: {value:.4g}")


if __name__ == "__main__":
    main()
