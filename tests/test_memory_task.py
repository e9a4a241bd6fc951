"""Slow learning test: on a task that needs memory, AISPPO beats PPO's memoryless MLP policy (same settings)."""

import numpy as np
import pytest
import rl_zoo3.import_envs  # noqa: F401  (registers CartPoleNoVel-v1: CartPole without the velocities)
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy

from sb3_ais import AISPPO

SETTINGS = dict(n_steps=128, batch_size=256, n_epochs=10, gamma=0.98, gae_lambda=0.8, learning_rate=1e-3, ent_coef=0.0)


@pytest.mark.slow
def test_aisppo_beats_ppo_mlp_on_cartpole_without_velocities():
    results = {}
    for name in ("ppo", "ais_ppo"):
        env = make_vec_env("CartPoleNoVel-v1", n_envs=8, seed=0)
        if name == "ppo":
            model = PPO("MlpPolicy", env, seed=0, policy_kwargs=dict(net_arch=dict(pi=[64], vf=[64])), **SETTINGS)
        else:
            model = AISPPO(
                "AISGRUPolicy", env, seed=0, ais_learning_rate=3e-3, sequence_length=32,
                policy_kwargs=dict(gru_hidden_size=64, net_arch=dict(pi=[64], vf=[64])), **SETTINGS,
            )  # fmt: skip
        model.learn(60_000)
        eval_env = make_vec_env("CartPoleNoVel-v1", n_envs=1, seed=100)
        results[name], _ = evaluate_policy(model, eval_env, n_eval_episodes=20, deterministic=True)
    print(results)
    assert results["ais_ppo"] > results["ppo"] + 50, results
    assert np.isfinite(list(results.values())).all()
