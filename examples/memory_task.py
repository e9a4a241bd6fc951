"""
AISPPO on a POPGym memory task with the plain SB3 API (no rl-zoo): the observation wrapper, VecNormalize, the AIS
diagnostics of the paper's theorem (ε, δ) logged during training, acting with a recurrent state, and save/load.

``popgym-RepeatPreviousEasy-v0``: each step shows a card's suit; the reward is for naming the suit shown 4 steps ago,
so a memoryless policy is at chance. The values below are the shipped POPGym entry of
``sb3_ais/hyperparams/ais_ppo.yml`` (a test checks that they are; ``sb3_ais.make_shipped("ais_ppo", env_id)`` builds
the same model and environment in one call): PPO's gradients reach the GRU too, one step on L_PPO + 3 L_AIS (the
AIS-weight study's top weight, although by its rule the loss did not pay), the predictors at PPO's rate, the reward head
on standardised targets (the memory default of the selection in benchmarks/RESULTS.md). With them AISPPO reaches
POPGym's MMER 0.97 and 0.96 here at 500k steps on seeds 0-1 (the AIS-weight study's seeds; GRU-PPO 0.96 and 0.95).

    python examples/memory_task.py                                   # 200k steps, a few minutes on one core
    python examples/memory_task.py --env popgym-CountRecallEasy-v0 --detached   # PPO's gradients stop at z_t
    tensorboard --logdir memory_task_output/tensorboard               # train/ais_* losses, ais/epsilon, ais/delta

``--detached`` changes ``detach_ais`` (and drops the weight, which only the coupled update reads): the GRU is trained
by the AIS loss only, as in the paper's Algorithm 1,
but the AIS optimiser stays at PPO's rate (3e-4), not on the paper's faster AIS time scale (1.5e-3 against 3.5e-4).

Needs the memory extra: ``pip install 'sb3-ais[memory]'``.
"""

import argparse
from pathlib import Path

import gymnasium as gym
import numpy as np
import popgym  # noqa: F401  (registers the popgym-* ids)
import torch as th
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.vec_env import VecEnv, VecNormalize

from sb3_ais import AISPPO
from sb3_ais.common.wrappers import popgym_observation
from sb3_ais.theory import AISDiagnosticsCallback

# The shipped POPGym entry (ais_ppo.yml): 8 envs x 128 steps, PPO on minibatches of 256 for 10 epochs, the AIS
# optimiser at PPO's rate with λ 0.7 and standardised reward targets (POPGym's rewards are ±1/episode length: raw,
# the reward term would be a fraction of a percent of the AIS loss, and the reward is what a recall task must keep).
HYPERPARAMETERS = {
    "n_steps": 128,
    "batch_size": 256,
    "n_epochs": 10,
    "gamma": 0.99,
    "gae_lambda": 0.95,
    "clip_range": 0.2,
    "ent_coef": 0.01,
    "learning_rate": 3e-4,
    "ais_learning_rate": 3e-4,
    "ais_lambda": 0.7,
    "ais_standardize_rewards": True,
    "sequence_length": 32,
    "ais_coef": 3.0,
}
POLICY_KWARGS = {"gru_hidden_size": 128, "net_arch": {"pi": [64], "vf": [64]}, "detach_ais": False}
N_ENVS = 8


def make_env(env_id: str, n_envs: int, seed: int) -> VecEnv:
    """
    The task vectorised with the shipped entry's wrapper: discrete observations (POPGym's Discrete, MultiDiscrete and
    Tuple spaces) as one-hot vectors, with the previous action where the task says its observation needs it
    (POPGym's ``obs_requires_prev_action``: MultiarmedBandit, Battleship, Concentration, MineSweeper and the Labyrinth
    tasks); Box observations as they are.
    """
    return make_vec_env(env_id, n_envs=n_envs, seed=seed, wrapper_class=popgym_observation)


def acts_the_same(model: AISPPO, other: AISPPO, env: VecEnv, n_steps: int) -> bool:
    """Whether two models choose the same deterministic actions along one trajectory, each with its own state."""
    obs, starts = env.reset(), np.ones(env.num_envs, dtype=bool)
    state = other_state = None
    for _ in range(n_steps):
        action, state = model.predict(obs, state=state, episode_start=starts, deterministic=True)
        other_action, other_state = other.predict(obs, state=other_state, episode_start=starts, deterministic=True)
        if not np.array_equal(action, other_action):
            return False
        obs, _, starts, _ = env.step(action)
    return True


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", default="popgym-RepeatPreviousEasy-v0")
    parser.add_argument("--timesteps", type=int, default=200_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--detached", action="store_true", help="policy_kwargs detach_ais=True (PPO's gradients stop at z_t)")
    parser.add_argument("--diagnostics-every", type=int, default=20, help="estimate ε and δ every this many rollouts")
    parser.add_argument("--output", type=Path, default=Path("memory_task_output"))
    args = parser.parse_args()
    if not args.env.startswith("popgym-") or args.env not in gym.registry:
        parser.error(f"--env must be a registered popgym-* id, got {args.env!r}")
    if args.timesteps < N_ENVS * HYPERPARAMETERS["n_steps"]:
        parser.error(f"--timesteps must be at least one rollout ({N_ENVS * HYPERPARAMETERS['n_steps']}), got {args.timesteps}")
    th.set_num_threads(1)
    args.output.mkdir(parents=True, exist_ok=True)

    # Rewards normalised for training only; the diagnostics env shares the training env's running statistics, so that
    # ε is measured on the scale the reward head was trained on.
    env = VecNormalize(make_env(args.env, N_ENVS, args.seed), norm_obs=False, norm_reward=True, gamma=HYPERPARAMETERS["gamma"])
    diagnostics_env = VecNormalize(make_env(args.env, 1, args.seed + 1000), norm_obs=False, training=False)
    diagnostics_env.ret_rms = env.ret_rms
    diagnostics = AISDiagnosticsCallback(diagnostics_env, n_steps=500, eval_freq=args.diagnostics_every, verbose=1)

    policy_kwargs = {**POLICY_KWARGS, "detach_ais": args.detached}
    # The weight belongs to the coupled update: AISPPO refuses it with the AIS detached.
    hyperparameters = {**HYPERPARAMETERS, "ais_coef": None} if args.detached else HYPERPARAMETERS
    model = AISPPO(
        "AISGRUPolicy",
        env,
        seed=args.seed,
        policy_kwargs=policy_kwargs,
        tensorboard_log=str(args.output / "tensorboard"),
        **hyperparameters,
    )
    model.learn(args.timesteps, callback=diagnostics, progress_bar=True)

    eval_env = make_env(args.env, 1, args.seed + 2000)
    # SB3's evaluate_policy carries the recurrent state (and resets it at episode starts) for AISPPO as for RecurrentPPO.
    returns, _ = evaluate_policy(model, eval_env, n_eval_episodes=10, deterministic=True, return_episode_rewards=True)
    print(f"{args.env} after {args.timesteps} steps: return {np.mean(returns):.3f} ± {np.std(returns):.3f} (10 episodes)")
    if diagnostics.last_diagnostics:
        epsilon, delta = diagnostics.last_diagnostics["epsilon"], diagnostics.last_diagnostics["delta"]
        print(f"last AIS diagnostics (normalised reward scale): ε = {epsilon:.3g}, δ = {delta:.3g}")

    path = args.output / f"aisppo_{args.env}"
    model.save(path)
    loaded = AISPPO.load(path, env=eval_env)
    print(f"saved {path}.zip; the loaded model acts the same over 200 steps: {acts_the_same(model, loaded, eval_env, 200)}")


if __name__ == "__main__":
    main()
