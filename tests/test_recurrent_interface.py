"""AISActorCriticPolicy as sb3-contrib's RecurrentActorCriticPolicy: its methods agree with the rollout path."""

from inspect import getattr_static
from pathlib import Path

import numpy as np
import torch as th
from sb3_contrib.common.recurrent.policies import RecurrentActorCriticPolicy
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env

from sb3_ais import AISPPO
from tests.conftest import FAST

DATA = Path(__file__).parent / "data"


class _Nothing(BaseCallback):
    def _on_step(self) -> bool:
        return True


def _one_rollout(env_id: str = "CartPole-v1") -> AISPPO:
    model = AISPPO("AISGRUPolicy", env_id, seed=0, **FAST)
    model._setup_learn(FAST["n_steps"])
    callback = _Nothing()
    callback.init_callback(model)
    assert model.collect_rollouts(model.env, callback, model.rollout_buffer, FAST["n_steps"])
    return model


def test_policy_is_a_recurrent_actor_critic_policy_without_lstms():
    policy = AISPPO("AISGRUPolicy", "CartPole-v1", **FAST).policy
    assert isinstance(policy, RecurrentActorCriticPolicy)
    assert not any("lstm" in name for name in policy.state_dict())
    ppo, ais = ({id(p) for g in opt.param_groups for p in g["params"]} for opt in (policy.optimizer, policy.ais_optimizer))
    # Every parameter in exactly one optimiser (the GRU is PPO's too only with detach_ais=False), none stray.
    assert ppo.isdisjoint(ais)
    assert ppo | ais == {id(p) for p in policy.parameters()}


def test_evaluate_actions_over_the_rollout_reproduces_its_values_and_log_probs():
    model = _one_rollout()
    buffer, policy = model.rollout_buffer, model.policy
    # The whole rollout of the one env as one sequence, from the state stored before its first step.
    obs = th.as_tensor(buffer.observations[:, 0])
    actions = th.as_tensor(buffer.actions[:, 0]).long().flatten()
    state = (th.as_tensor(buffer.hidden_before[:1, 0]), th.as_tensor(buffer.previous_actions[:1, 0]))
    starts = th.as_tensor(buffer.episode_starts[:, 0])
    starts[0] = 0  # the stored state already is the one after any reset at the first step
    with th.no_grad():
        values, log_prob, entropy = policy.evaluate_actions(obs, actions, state, starts)
    assert np.allclose(log_prob.numpy(), buffer.log_probs[:, 0], atol=1e-5)
    assert np.allclose(values.flatten().numpy(), buffer.values[:, 0], atol=1e-5)
    assert entropy.shape == log_prob.shape


def test_step_methods_agree_with_the_rollout_and_with_each_other():
    model = _one_rollout()
    buffer, policy = model.rollout_buffer, model.policy
    for t in (0, 5, 17):
        obs = th.as_tensor(buffer.observations[t])
        state = (th.as_tensor(buffer.hidden_before[t]), th.as_tensor(buffer.previous_actions[t]))
        with th.no_grad():
            distribution, ais = policy.get_distribution(obs, state)
            values = policy.predict_values(obs, state)
            actions, forward_values, log_prob, next_state = policy(obs, state, deterministic=True)
        taken = th.as_tensor(buffer.actions[t]).long().flatten()
        assert np.allclose(distribution.log_prob(taken).numpy(), buffer.log_probs[t], atol=1e-5)
        assert np.allclose(values.flatten().numpy(), buffer.values[t], atol=1e-5)
        assert th.allclose(values, forward_values) and th.equal(actions, distribution.mode())
        assert th.allclose(next_state.hidden, ais) and next_state.previous_action.shape == (1, 2)
        assert th.allclose(log_prob, distribution.log_prob(actions))


def test_predict_matches_forward_and_resets_at_episode_starts():
    model = _one_rollout()
    obs = np.ones((1, 4), dtype=np.float32)
    action, state = model.predict(obs, episode_start=np.ones(1), deterministic=True)
    zero = model.policy.initial_state(1)
    with th.no_grad():
        forward_action, _, _, next_state = model.policy(th.as_tensor(obs), zero, th.ones(1), deterministic=True)
    assert action[0] == forward_action.item()
    assert np.allclose(state.hidden, next_state.hidden.numpy()) and np.allclose(state.previous_action, np.eye(2)[action])


def test_model_saved_before_the_recurrent_interface_loads_and_acts_the_same():
    # Saved with commit d89f46d (policy subclassing ActorCriticPolicy); its deterministic action and state for an
    # all-ones observation are stored next to it.
    model = AISPPO.load(DATA / "aisppo_pendulum_d89f46d.zip", env=make_vec_env("Pendulum-v1", n_envs=1))
    assert isinstance(model.policy, RecurrentActorCriticPolicy)
    action, state = model.predict(np.ones((1, 3), dtype=np.float32), deterministic=True)
    expected = np.load(DATA / "aisppo_pendulum_d89f46d_expected.npy")
    assert np.allclose(np.concatenate([action.ravel(), state.hidden.ravel()]), expected, atol=1e-6)
    # And trains on. Saved before ais_batch_size and ais_n_epochs existed, it has them at None: its own batch_size and
    # n_epochs (32 and 1), not the constructor's defaults (512 and 12, more than its rollout).
    assert (model.ais_batch_size, model.ais_n_epochs) == (None, None)
    assert (model.resolved_ais_batch_size, model.resolved_ais_n_epochs) == (32, 1)
    model.learn(FAST["n_steps"], reset_num_timesteps=False)


def test_policy_has_the_attributes_of_sb3_contribs_policy_and_overrides_its_methods():
    from gymnasium import spaces
    from stable_baselines3.common.policies import ActorCriticPolicy

    from sb3_ais.common.policies import AISActorCriticPolicy

    observation_space, action_space = spaces.Box(-1, 1, (3,)), spaces.Discrete(2)
    contrib = RecurrentActorCriticPolicy(observation_space, action_space, lambda _: 1e-3)
    plain = ActorCriticPolicy(observation_space, action_space, lambda _: 1e-3)
    policy = AISActorCriticPolicy(observation_space, action_space, lambda _: 1e-3, gru_hidden_size=16)
    # Everything RecurrentActorCriticPolicy.__init__ sets beyond ActorCriticPolicy's, with this policy's meaning.
    recurrent_attributes = (set(vars(contrib)) | set(contrib._modules)) - set(vars(plain)) - set(plain._modules)
    assert {"lstm_actor", "lstm_hidden_state_shape", "shared_lstm"} <= recurrent_attributes
    assert not [name for name in recurrent_attributes if not hasattr(policy, name)]
    assert policy.lstm_output_dim == 16 and policy.lstm_hidden_state_shape == (1, 1, 16)
    assert policy.shared_lstm and not policy.enable_critic_lstm and policy.lstm_kwargs == {}
    assert policy.lstm_actor is None and policy.lstm_critic is None and policy.critic is None  # no LSTM
    # No method of sb3-contrib's class runs on this policy's state but its LSTM pass, which nothing here calls.
    methods = {name: value for name, value in vars(RecurrentActorCriticPolicy).items() if callable(value)}
    inherited = {name for name, method in methods.items() if getattr_static(AISActorCriticPolicy, name) is method}
    assert inherited == {"_process_sequence"}
