"""Next-state targets are true next observations; AIS reward targets are the environment's rewards."""

import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from gymnasium.wrappers import TimeLimit
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import VecNormalize

from sb3_ais import AISPPO
from sb3_ais.theory.diagnostics import estimate_ais_constants
from tests.conftest import FAST
from tests.helpers import CounterEnv, SpaceEnv


def _buffer_after_one_rollout(env, **kwargs):
    model = AISPPO("AISGRUPolicy", env, seed=0, **{**FAST, **kwargs})
    model.learn(FAST["n_steps"] * model.n_envs)
    return model, model.rollout_buffer


def test_next_state_target_is_terminal_observation_not_reset():
    env = make_vec_env(lambda: CounterEnv(length=3), n_envs=2)
    _, buffer = _buffer_after_one_rollout(env)
    obs = buffer.observations.reshape(-1)
    next_obs = buffer.next_observations_of(np.arange(len(obs))).reshape(-1)
    # Counter: s_{t+1} = s_t + 1 always, including at the terminal step (3, never the reset observation 0).
    np.testing.assert_array_equal(next_obs, obs + 1)
    assert (next_obs == 3).sum() > 0


def test_next_state_target_is_normalised_like_observations():
    env = VecNormalize(make_vec_env(lambda: CounterEnv(length=3), n_envs=1), norm_reward=False)
    model, _ = _buffer_after_one_rollout(env)
    env.training = False  # freeze the statistics so that normalisation can be inverted exactly
    model.learn(FAST["n_steps"], reset_num_timesteps=False)
    buffer = model.rollout_buffer
    raw_obs = env.unnormalize_obs(buffer.observations.reshape(-1, 1)).reshape(-1)
    next_obs = buffer.next_observations_of(np.arange(len(raw_obs)))
    raw_next = env.unnormalize_obs(next_obs.reshape(-1, 1)).reshape(-1)
    np.testing.assert_allclose(raw_next, raw_obs + 1, atol=1e-4)
    assert not np.allclose(next_obs, raw_next.reshape(next_obs.shape))


def test_ais_reward_is_raw_reward_and_truncation_bootstrap_only_in_ppo_rewards():
    env = make_vec_env(lambda: TimeLimit(CounterEnv(length=100), max_episode_steps=2), n_envs=1)
    _, buffer = _buffer_after_one_rollout(env)
    obs = buffer.observations.reshape(-1)
    np.testing.assert_array_equal(buffer.ais_rewards.reshape(-1), obs + 1)
    truncated_step = obs == 1
    rewards = buffer.rewards.reshape(-1)
    assert not np.allclose(rewards[truncated_step], 2.0)  # 2 + γ V(terminal obs)
    np.testing.assert_array_equal(rewards[~truncated_step], obs[~truncated_step] + 1)


def test_no_sequence_crosses_a_reset():
    env = make_vec_env(lambda: CounterEnv(length=3), n_envs=2)
    _, buffer = _buffer_after_one_rollout(env)
    obs = buffer.observations.reshape(-1)  # flattened env-major by sampling
    for start, length in zip(buffer.layout.starts, buffer.layout.lengths):
        steps = obs[start : start + length]
        assert np.all(np.diff(steps) == 1)  # strictly within one episode


@pytest.mark.parametrize("ais_ipm", ["mmd_energy", "kl_gaussian", "kl_mixture"])
def test_next_state_indices_choose_what_the_next_state_head_predicts(ais_ipm, tmp_path):
    box = spaces.Box(-1, 1, (4,), np.float32)
    env = make_vec_env(lambda: SpaceEnv(box, spaces.Box(-1, 1, (1,), np.float32)), n_envs=1)
    policy_kwargs = dict(FAST["policy_kwargs"], next_state_indices=[3, 1])
    model = AISPPO("AISGRUPolicy", env, seed=0, **{**FAST, "ais_ipm": ais_ipm, "policy_kwargs": policy_kwargs})
    model.learn(FAST["n_steps"])
    policy, buffer = model.policy, model.rollout_buffer
    next_obs = buffer.next_observations_of(np.arange(8))
    target = policy.next_state_target(th.as_tensor(next_obs))
    np.testing.assert_array_equal(target.numpy(), next_obs[:, [3, 1]])  # in the order given
    ais, encoded = th.zeros(8, policy.gru_hidden_size), th.zeros(8, policy.action_encoder.dim)
    distribution = policy.next_state_distribution(ais, encoded)
    assert all(value.shape[-1] == 2 for key, value in distribution.items() if key != "logits")
    assert np.isfinite(model.logger.name_to_value["train/ais_transition_loss"])
    diagnostics = estimate_ais_constants(model, env, n_steps=16)  # δ on the chosen entries too
    assert np.isfinite(diagnostics["delta" if ais_ipm == "mmd_energy" else "transition_nll"])
    model.save(tmp_path / "model")
    assert AISPPO.load(tmp_path / "model").policy.next_state_indices == [3, 1]
