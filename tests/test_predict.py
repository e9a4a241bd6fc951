import numpy as np
import pytest
from stable_baselines3.common.callbacks import EvalCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy

from sb3_ais import AISPPO
from tests.conftest import FAST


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


def test_predict_single_unvectorised_observation():
    model = AISPPO("AISGRUPolicy", "Pendulum-v1", seed=0, **FAST)
    action, _ = model.predict(np.zeros(3, dtype=np.float32))
    assert action.shape == (1,)
    assert -2 <= action[0] <= 2


def test_predict_rejects_bad_state():
    model = AISPPO("AISGRUPolicy", "CartPole-v1", seed=0, **FAST)
    with pytest.raises(ValueError, match="state has shapes"):
        model.predict(np.zeros((1, 4), dtype=np.float32), state=(np.zeros((1, 5)), np.zeros((1, 2))))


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
