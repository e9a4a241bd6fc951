"""Next-state targets are true next observations; AIS reward targets are the environment's rewards."""

import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from gymnasium.wrappers import TimeLimit
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from sb3_ais import AISPPO
from sb3_ais.theory.diagnostics import estimate_ais_constants
from tests.conftest import FAST
from tests.helpers import CounterEnv, SpaceEnv


class _NoOp(BaseCallback):
    def _on_step(self) -> bool:
        return True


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
    # Time limits of 2 and 3 steps: the envs are truncated at different steps (alone or together), so the bootstrap
    # must read the state of the env that was truncated.
    limits = [2, 3]
    env = DummyVecEnv([lambda limit=limit: TimeLimit(CounterEnv(length=100), max_episode_steps=limit) for limit in limits])
    model = AISPPO("AISGRUPolicy", env, seed=0, **FAST)
    model._setup_learn(FAST["n_steps"])
    callback = _NoOp()
    callback.init_callback(model)
    assert model.collect_rollouts(model.env, callback, model.rollout_buffer, FAST["n_steps"])  # no update: V as acted
    buffer, policy = model.rollout_buffer, model.policy
    obs, starts = buffer.observations[..., 0], buffer.episode_starts  # (n_steps, n_envs), as collected
    np.testing.assert_array_equal(buffer.ais_rewards, obs + 1)  # the AIS predicts the reward itself
    truncated = obs + 1 == np.array(limits)  # the step that reaches the time limit; its terminal observation is obs + 1
    assert truncated[:, 0].sum() > truncated[:, 1].sum() > (truncated[:, 0] & truncated[:, 1]).sum() > 0

    # Independently: the GRU (nn.GRU, one step at a time) from zero at every episode start, with the previous
    # action clipped into the bounds as the env executed it; at a truncation one more step on the terminal
    # observation gives V(s_T) for the bootstrap r + γ V(s_T).
    def gru(x, hidden, previous_action):
        return policy.gru(th.cat([x, previous_action], dim=1).unsqueeze(1), hidden.unsqueeze(0))[0][:, 0]

    def value(ais):
        return policy.value_net(policy.mlp_extractor.forward_critic(ais)).flatten()

    expected = obs + 1.0
    alternatives = {"V(z_t)": obs + 1.0, "V(reset observation)": obs + 1.0}
    hidden, previous_action = th.zeros(2, policy.gru_hidden_size), th.zeros(2, 1)
    with th.no_grad():
        for t in range(FAST["n_steps"]):
            keep = th.as_tensor(1.0 - starts[t], dtype=th.float32).unsqueeze(1)
            hidden = gru(th.as_tensor(obs[t : t + 1].T, dtype=th.float32), hidden * keep, previous_action * keep)
            previous_action = th.as_tensor(np.clip(buffer.actions[t], -1, 1), dtype=th.float32)
            ends = np.flatnonzero(truncated[t])
            terminal = th.as_tensor(obs[t, ends] + 1, dtype=th.float32).unsqueeze(1)
            terminal_ais = gru(terminal, hidden[ends], previous_action[ends])
            expected[t, ends] += model.gamma * value(terminal_ais).numpy()
            alternatives["V(z_t)"][t, ends] += model.gamma * value(hidden[ends]).numpy()
            reset = gru(th.zeros_like(terminal), hidden[ends], previous_action[ends])
            alternatives["V(reset observation)"][t, ends] += model.gamma * value(reset).numpy()
    np.testing.assert_allclose(buffer.rewards, expected, rtol=0, atol=1e-5)
    for name, alternative in alternatives.items():  # the check tells the bootstrap from these near misses
        assert np.abs(alternative - expected)[truncated].min() > 1e-3, name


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
