import numpy as np
import pytest
import torch as th
from stable_baselines3.common.callbacks import BaseCallback, EvalCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.vec_env import VecEnvWrapper

from sb3_ais import AISPPO
from tests.conftest import FAST


class _NoOp(BaseCallback):
    def _on_step(self) -> bool:
        return True


def test_predict_returns_recurrent_state_and_resets_at_episode_start():
    model = AISPPO("AISGRUPolicy", "CartPole-v1", seed=0, **FAST)
    obs = np.ones((1, 4), dtype=np.float32)
    action, state = model.predict(obs, deterministic=True)
    assert action.shape == (1,)
    hidden, previous_action = state
    assert hidden.shape == (1, 16) and previous_action.shape == (1, 2)
    np.testing.assert_array_equal(previous_action[0], np.eye(2)[action[0]])
    # Same observation after a reset gives the same output as the very first call.
    _, state_after_reset = model.predict(obs, state=state, episode_start=np.array([True]), deterministic=True)
    np.testing.assert_allclose(state_after_reset.hidden, hidden, atol=1e-6)
    _, state_continued = model.predict(obs, state=state, episode_start=np.array([False]), deterministic=True)
    assert not np.allclose(state_continued.hidden, hidden)


def _pendulum_model_acting_beyond_its_bounds(**kwargs) -> AISPPO:
    """
    AISPPO on Pendulum (torque bounds ±2) whose action means spread far beyond the bounds on both sides: the action
    net (initialised with gain 0.01) scaled up, and its bias set so that half of Pendulum's states get a mean above 0.
    """
    kwargs = {"env": "Pendulum-v1", **kwargs}
    model = AISPPO("AISGRUPolicy", seed=0, **FAST, **kwargs)
    with th.no_grad():
        model.policy.action_net.weight.mul_(5000.0)
        angle, velocity = np.meshgrid(np.linspace(-np.pi, np.pi, 16), np.linspace(-8, 8, 16))
        grid = np.stack([np.cos(angle), np.sin(angle), velocity], axis=-1).reshape(-1, 3)
        model.policy.action_net.bias.sub_(float(np.median(_first_step_mean(model, grid))))
    return model


def _first_step_mean(model: AISPPO, obs: np.ndarray) -> np.ndarray:
    """The Gaussian's mean at an episode's first step, computed here: nn.GRU from zero state and action, then the actor."""
    policy = model.policy
    x = th.as_tensor(obs, dtype=th.float32).reshape(-1, 3)
    with th.no_grad():
        _, hidden = policy.gru(th.cat([x, th.zeros(len(x), 1)], dim=1).unsqueeze(1))
        return policy.action_net(policy.mlp_extractor.forward_actor(hidden[0])).numpy()


def test_predict_single_unvectorised_observation():
    model = _pendulum_model_acting_beyond_its_bounds()
    obs = np.array([0.6, -0.8, 3.0], dtype=np.float32)
    mean = _first_step_mean(model, obs)[0]
    assert np.abs(mean).min() > 2  # outside the bounds: the action returned must be the clipped one
    action, state = model.predict(obs, deterministic=True)
    assert action.shape == (1,)
    assert state.hidden.shape == (1, 16) and state.previous_action.shape == (1, 1)
    # The same as the observation given as a batch of one, and as the policy's mode computed here.
    batch_action, batch_state = model.predict(obs[None], deterministic=True)
    np.testing.assert_array_equal(action, batch_action[0])
    np.testing.assert_array_equal(state.hidden, batch_state.hidden)
    np.testing.assert_allclose(action, np.clip(mean, -2, 2), atol=1e-6)


def test_predict_returns_the_mode_or_a_sample_clipped_into_the_bounds():
    model = _pendulum_model_acting_beyond_its_bounds()
    rng = np.random.default_rng(0)
    angle = rng.uniform(-np.pi, np.pi, 64)
    obs = np.stack([np.cos(angle), np.sin(angle), rng.uniform(-8, 8, 64)], axis=1).astype(np.float32)
    mean = _first_step_mean(model, obs)
    assert (mean > 2).any() and (mean < -2).any() and (np.abs(mean) < 2).any()  # both bounds matter, and the inside
    actions, state = model.predict(obs, deterministic=True)
    np.testing.assert_allclose(actions, np.clip(mean, -2, 2), atol=1e-5)
    # The GRU's next input is the action the env executes (clipped), as in the rollout.
    np.testing.assert_allclose(state.previous_action, np.clip(mean, -2, 2), atol=1e-5)
    # A sample: the Gaussian's (mean + std * noise), clipped; same noise from the same torch seed.
    th.manual_seed(1)
    sampled, _ = model.predict(obs, deterministic=False)
    th.manual_seed(1)
    noise = th.randn(mean.shape).numpy()
    std = model.policy.log_std.exp().item()
    np.testing.assert_allclose(sampled, np.clip(mean + std * noise, -2, 2), atol=1e-5)
    assert not np.allclose(sampled, actions)


class _RecordEnvActions(VecEnvWrapper):
    """The actions the vectorised env was stepped with."""

    def __init__(self, venv):
        super().__init__(venv)
        self.actions: list[np.ndarray] = []

    def reset(self):
        return self.venv.reset()

    def step_async(self, actions):
        self.actions.append(np.array(actions))
        self.venv.step_async(actions)

    def step_wait(self):
        return self.venv.step_wait()


def test_rollout_stores_unclipped_actions_and_steps_the_env_with_clipped_ones():
    env = _RecordEnvActions(make_vec_env("Pendulum-v1", n_envs=2))
    model = _pendulum_model_acting_beyond_its_bounds(env=env)
    model._setup_learn(FAST["n_steps"])
    callback = _NoOp()
    callback.init_callback(model)
    assert model.collect_rollouts(model.env, callback, model.rollout_buffer, FAST["n_steps"])
    buffer = model.rollout_buffer
    stored = buffer.actions.copy()  # (n_steps, n_envs, 1): as sampled from the Gaussian (SB3 keeps them unclipped)
    assert (np.abs(stored) > 2).mean() > 0.2
    np.testing.assert_array_equal(np.stack(env.actions), np.clip(stored, -2, 2))
    # The GRU read the executed (clipped) action as a_{t-1}.
    previous = buffer.previous_actions.cpu().numpy()
    np.testing.assert_allclose(previous[1:], np.clip(stored[:-1], -2, 2), atol=1e-6)
    # The stored log-probabilities are those of the unclipped actions (PPO's ratio starts at 1 with them).
    ais, features = model.encode_rollout()
    with th.no_grad():
        _, log_prob, _ = model.policy.evaluate_actions_on_ais(ais, th.as_tensor(buffer.actions), features)
        _, clipped_log_prob, _ = model.policy.evaluate_actions_on_ais(
            ais, th.as_tensor(np.clip(buffer.actions, -2, 2)), features
        )
    np.testing.assert_allclose(log_prob.numpy(), buffer.log_probs.flatten(), atol=1e-4)
    assert not np.allclose(clipped_log_prob.numpy(), buffer.log_probs.flatten(), atol=1e-2)


def test_predict_rejects_bad_state():
    model = AISPPO("AISGRUPolicy", "CartPole-v1", seed=0, **FAST)
    with pytest.raises(ValueError, match="state has shapes"):
        model.predict(np.zeros((1, 4), dtype=np.float32), state=(np.zeros((1, 5)), np.zeros((1, 2))))
    # A state of 3 envs with 2 observations: the error shows the shapes as passed, not as reshaped.
    _, state = model.predict(np.zeros((3, 4), dtype=np.float32))
    with pytest.raises(ValueError, match=r"state has shapes \(3, 16\) and \(3, 2\), expected \(2, 16\)"):
        model.predict(np.zeros((2, 4), dtype=np.float32), state=state)
    # The right number of entries in another shape (transposed) is not reshaped into other envs' states.
    _, state = model.predict(np.zeros((2, 4), dtype=np.float32))
    with pytest.raises(ValueError, match=r"state has shapes \(16, 2\) and \(2, 2\), expected \(2, 16\) and \(2, 2\)"):
        model.predict(np.zeros((2, 4), dtype=np.float32), state=(state.hidden.T, state.previous_action))
    with pytest.raises(ValueError, match=r"state has shapes \(16,\) and \(2,\), expected \(1, 16\) and \(1, 2\)"):
        model.predict(np.zeros(4, dtype=np.float32), state=(state.hidden[0], state.previous_action[0]))
    with pytest.raises(ValueError, match=r"state must be the GRUState.* got ndarray"):  # the hidden state alone
        model.predict(np.zeros((2, 4), dtype=np.float32), state=np.zeros((2, 16)))
    with pytest.raises(ValueError, match="episode_start has 3 entries for 2 observation"):
        model.predict(np.zeros((2, 4), dtype=np.float32), episode_start=np.ones(3))


def test_evaluate_policy_and_eval_callback(tmp_path):
    model = AISPPO("AISGRUPolicy", "CartPole-v1", seed=0, **FAST)
    # evaluate_policy passes the recurrent state along: its returns equal a hand-written loop with predict().
    returns, _ = evaluate_policy(
        model,
        make_vec_env("CartPole-v1", n_envs=1, seed=3),
        n_eval_episodes=3,
        deterministic=True,
        return_episode_rewards=True,
    )
    env = make_vec_env("CartPole-v1", n_envs=1, seed=3)
    obs, state, starts, manual, total = env.reset(), None, np.ones(1, dtype=bool), [], 0.0
    while len(manual) < 3:
        action, state = model.predict(obs, state=state, episode_start=starts, deterministic=True)
        obs, reward, starts, _ = env.step(action)
        total += float(reward[0])
        if starts[0]:
            manual.append(total)
            total = 0.0
    assert returns == manual
    eval_env = make_vec_env("CartPole-v1", n_envs=2)
    callback = EvalCallback(eval_env, n_eval_episodes=2, eval_freq=FAST["n_steps"], log_path=str(tmp_path))
    model.learn(2 * FAST["n_steps"], callback=callback)
    assert (tmp_path / "evaluations.npz").exists()
