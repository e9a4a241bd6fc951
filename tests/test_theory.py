"""The section-2 example solved exactly, the bounds, the tree analysis and the diagnostics callback."""

import csv
import json

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.logger import configure

import sb3_ais.envs  # noqa: F401
from sb3_ais import AISPPO
from sb3_ais.envs.four_state import (
    FEATURE_CODEBOOKS,
    MEMORY_CODEBOOKS,
    OPTIMAL_POLICY,
    START_STATE,
    FourStateEnv,
    feature,
    rewards,
    transition_matrices,
)
from sb3_ais.experiments import four_state as experiment
from sb3_ais.theory import AISDiagnosticsCallback, ais_bound, mmd_bound, tv_bound, wasserstein_bound
from sb3_ais.theory.bounds import discounted_tail
from sb3_ais.theory.exact import (
    best_memoryless_feature_policy,
    evaluate_policy,
    feature_chain_values,
    finite_state_controller_value,
    value_iteration,
)
from sb3_ais.theory.four_state_analysis import _project_to_simplex, analyse_four_state

P, R = transition_matrices(), rewards(10.0)


def test_transition_matrices_are_stochastic_and_match_codebooks():
    np.testing.assert_allclose(P.sum(axis=2), 1.0)
    for a in range(3):
        for s in range(4):
            reachable = np.flatnonzero(P[a, s] > 0)
            assert len(reachable) == 2
            # The two reachable states have different features: the feature reveals the transition.
            assert {feature(s, s_next, a) for s_next in reachable} == {0, 1}
    with pytest.raises(ValueError, match="impossible"):
        feature(0, 2, 0)


@pytest.mark.parametrize("gamma", [0.5, 0.9, 0.99])
def test_value_iteration_finds_the_papers_optimal_policy(gamma):
    values, policy = value_iteration(P, R, gamma)
    np.testing.assert_array_equal(policy, OPTIMAL_POLICY)
    np.testing.assert_allclose(evaluate_policy(P, R, gamma, policy), values, atol=1e-8)


@pytest.mark.parametrize("gamma", [0.5, 0.9])
def test_finite_state_controller_reaches_optimal_value(gamma):
    values, _ = value_iteration(P, R, gamma)
    value = finite_state_controller_value(P, R, gamma, FEATURE_CODEBOOKS, MEMORY_CODEBOOKS, OPTIMAL_POLICY, 0, 0)
    assert value == pytest.approx(values[0], abs=1e-9)


def test_best_memoryless_policy_is_worse_than_optimal_and_at_least_every_deterministic_one():
    gamma = 0.9
    values, _ = value_iteration(P, R, gamma)
    best, policy = best_memoryless_feature_policy(P, R, gamma, FEATURE_CODEBOOKS, 0, 0, resolution=10)
    assert best < values[0] - 1.0
    assert policy.shape == (2, 3) and np.allclose(policy.sum(axis=1), 1)
    deterministic = np.array([[np.eye(3)[a0], np.eye(3)[a1]] for a0 in range(3) for a1 in range(3)])
    assert best >= feature_chain_values(P, R, gamma, FEATURE_CODEBOOKS, deterministic)[:, 0, 0].max() - 1e-12


def test_env_follows_the_model():
    env = FourStateEnv(k=10.0, observation_mode="state", max_episode_steps=100000)
    env.reset(seed=0)
    counts = np.zeros((4, 4))
    for _ in range(20000):
        s = env.state
        _, reward, terminated, _, _ = env.step(2)
        assert reward == R[s] and not terminated
        counts[s, env.state] += 1
    np.testing.assert_allclose(counts / counts.sum(axis=1, keepdims=True), P[2], atol=0.03)
    with pytest.raises(ValueError, match="observation_mode"):
        FourStateEnv(observation_mode="pixels")
    with pytest.raises(ValueError, match="k must be positive"):
        FourStateEnv(k=0)
    assert gym.make("FourState-v0").observation_space == gym.spaces.Discrete(2)
    text_env = FourStateEnv(render_mode="ansi")
    text_env.reset(seed=0)
    assert text_env.render() == "[0]  1   2   3 "
    image_env = FourStateEnv(render_mode="rgb_array")
    image_env.reset(seed=0)
    assert image_env.render().shape == (16, 64, 3)
    with pytest.raises(ValueError, match="render_mode"):
        FourStateEnv(render_mode="human")


def test_bounds_match_their_formulas_and_reject_bad_input():
    assert ais_bound(0.1, 0.2, 0.9, 3.0) == pytest.approx(2 * (0.1 + 0.9 * 0.2 * 3.0) / 0.1)
    assert tv_bound(0.1, 0.2, 0.9, 5.0) == pytest.approx(2 * 0.1 / 0.1 + 0.9 * 0.2 * 5.0 / 0.01)
    assert wasserstein_bound(0.1, 0.2, 0.5, 2.0, 1.0, 1.0) == pytest.approx(0.4 + 2 * 0.5 * 0.2 * 2.0 / (0.5 * 0.5))
    assert mmd_bound(0.1, 0.2, 0.9, 3.0) == ais_bound(0.1, 0.2, 0.9, 3.0)
    assert discounted_tail(0.5, 2, -10, 1) == (-5.0, 0.5)
    with pytest.raises(ValueError, match="gamma"):
        ais_bound(0.1, 0.1, 1.0, 1.0)
    with pytest.raises(ValueError, match="epsilon"):
        tv_bound(-0.1, 0.1, 0.5, 1.0)
    with pytest.raises(ValueError, match="L_f"):
        wasserstein_bound(0.1, 0.1, 0.9, 1.0, 2.0, 1.0)


def test_project_to_simplex():
    projected = _project_to_simplex(np.array([[0.7, 0.5], [1.4, -0.2], [0.3, 0.3]]))
    np.testing.assert_allclose(projected, [[0.6, 0.4], [1.0, 0.0], [0.5, 0.5]])


def _four_state_model(timesteps: int = 2048, device: str = "auto") -> AISPPO:
    env = make_vec_env("FourState-v0", n_envs=2, seed=0, env_kwargs=dict(k=10.0, max_episode_steps=20))
    model = AISPPO("AISGRUPolicy", env, seed=0, gamma=0.5, n_steps=128, batch_size=64, n_epochs=2, device=device,
                   policy_kwargs=dict(gru_hidden_size=16))  # fmt: skip
    return model.learn(timesteps)


def test_bound_covers_the_gap_of_the_ais_dp_policy(device):
    model = _four_state_model(device=device)
    gamma = 0.5
    analysis = analyse_four_state(model, gamma, 10.0, depth=5)
    optimal = value_iteration(P, R, gamma)[0][0]
    low, high = analysis.ais_dp_value
    assert low <= high and high - low == pytest.approx(analysis.tail_width)
    assert high <= optimal + 1e-9  # no policy beats V*
    assert analysis.bound_theorem >= optimal - low
    assert analysis.bound_tv >= optimal - low
    assert 0 <= analysis.delta_tv <= 1 and analysis.epsilon >= 0


@pytest.mark.parametrize(
    "settings, message",
    [
        (dict(use_ais_loss=False, policy_kwargs=dict(detach_ais=False)), "use_ais_loss=False"),
        (dict(ais_ipm="kl_gaussian"), "mmd_energy"),
        (dict(ais_next_state_target="latent"), "ais_next_state_target must be 'observation'"),
    ],
)
def test_exact_analysis_refuses_a_model_it_cannot_read_before_building_the_tree(settings, message):
    env = make_vec_env("FourState-v0", n_envs=1, seed=0, env_kwargs=dict(k=10.0, max_episode_steps=20))
    model = AISPPO("AISGRUPolicy", env, seed=0, n_steps=64, batch_size=32, **settings)
    with pytest.raises(ValueError, match=message):
        analyse_four_state(model, 0.5, 10.0, depth=2)


def test_experiment_writes_the_documented_keys(tmp_path):
    out = tmp_path / "four_state.json"
    experiment.main(["--timesteps", "1024", "--depth", "3", "--episodes", "20", "--output", str(out)])
    result = json.loads(out.read_text())
    for key in ("gamma", "K", "optimal_value", "best_memoryless_value", "aisppo_value", "ais_dp_value", "bound"):
        assert key in result
    assert result["optimal_value"] > result["best_memoryless_value"]


def test_diagnostics_callback_logs_epsilon_delta_and_bound(tmp_path, device):
    model = AISPPO("AISGRUPolicy", "Pendulum-v1", seed=0, n_steps=64, batch_size=32, n_epochs=1, device=device,
                   policy_kwargs=dict(gru_hidden_size=16))  # fmt: skip
    model.set_logger(configure(str(tmp_path), ["csv"]))
    callback = AISDiagnosticsCallback(gym.make("Pendulum-v1"), n_steps=30, kappa=1.0)
    model.learn(128, callback=callback)
    diagnostics = callback.last_diagnostics
    assert diagnostics["epsilon"] >= diagnostics["epsilon_q90"] >= diagnostics["epsilon_q50"] >= 0
    # The theorem's bound 2 (ε + γ δ κ) / (1 - γ), written out.
    assert diagnostics["bound"] == pytest.approx(2 * (diagnostics["epsilon"] + 0.99 * diagnostics["delta"]) / 0.01)
    with open(tmp_path / "progress.csv") as f:
        row = list(csv.DictReader(f))[-1]
    assert float(row["ais/epsilon"]) >= 0 and float(row["ais/delta"]) >= 0 and float(row["ais/bound"]) > 0
    with pytest.raises(ValueError, match="eval_freq"):
        AISDiagnosticsCallback(gym.make("Pendulum-v1"), eval_freq=0)


def test_diagnostics_take_any_env_of_the_models_task_and_refuse_another():
    from sb3_ais.theory import estimate_ais_constants

    model = AISPPO("AISGRUPolicy", "Pendulum-v1", seed=0, n_steps=64, batch_size=32, n_epochs=1,
                   policy_kwargs=dict(gru_hidden_size=16))  # fmt: skip
    assert estimate_ais_constants(model, gym.make("Pendulum-v1"), n_steps=8)["epsilon"] >= 0  # a plain gymnasium env
    with pytest.raises(ValueError, match=r"the env's observation_space Box.* is not the model's"):
        estimate_ais_constants(model, gym.make("CartPole-v1"), n_steps=8)
    callback = AISDiagnosticsCallback(gym.make("CartPole-v1"), n_steps=8)
    with pytest.raises(ValueError, match="is not the model's"):  # at the start of training, not after a rollout
        model.learn(64, callback=callback)
    assert model.num_timesteps == 0


def test_diagnostics_encode_a_tuple_observation_env_as_training_did():
    pytest.importorskip("popgym")
    from sb3_ais.theory import estimate_ais_constants

    model = AISPPO("AISGRUPolicy", "popgym-AutoencodeEasy-v0", seed=0, n_steps=64, batch_size=32, n_epochs=1,
                   policy_kwargs=dict(gru_hidden_size=16))  # fmt: skip
    estimate = estimate_ais_constants(model, gym.make("popgym-AutoencodeEasy-v0"), n_steps=8)
    assert np.isfinite(estimate["epsilon"]) and np.isfinite(estimate["delta"])


@pytest.mark.parametrize("gamma", [0.5, 0.9, 0.99])
def test_a_markovian_one_bit_abstraction_is_optimal_from_state_0(gamma):
    # The paper says no memoryless policy on a 1-bit abstraction avoids state 3; for Markovian abstractions S -> {0, 1}
    # that is false from the start state 0: phi(s) = 1[s = 2] with mu(0) = a0, mu(1) = a1 never leaves {0, 1, 2}.
    phi = np.array([0, 0, 1, 0])
    mu = np.array([0, 1])
    policy = mu[phi]
    values, _ = value_iteration(P, R, gamma)
    assert evaluate_policy(P, R, gamma, policy)[START_STATE] == pytest.approx(values[START_STATE], abs=1e-9)
    reachable, frontier = {START_STATE}, [START_STATE]
    while frontier:
        state = frontier.pop()
        for successor in np.flatnonzero(P[policy[state], state]):
            if successor not in reachable:
                reachable.add(int(successor))
                frontier.append(int(successor))
    assert reachable == {0, 1, 2}


@pytest.mark.parametrize("standardize_rewards", [False, True])
def test_estimated_epsilon_and_delta_are_the_prediction_errors_along_the_policys_own_rollout(standardize_rewards):
    # An independent recomputation through predict(): the same seeded env, the same deterministic actions. With
    # standardised reward targets, ε is in the env's reward units (the head's output turned back).
    from sb3_ais.theory.diagnostics import estimate_ais_constants

    model = AISPPO("AISGRUPolicy", "Pendulum-v1", seed=0, n_steps=64, batch_size=32, n_epochs=1,
                   ais_standardize_rewards=standardize_rewards, policy_kwargs=dict(gru_hidden_size=16)).learn(64)  # fmt: skip
    statistics = model.ais_reward_statistics
    mean, std = (float(statistics.mean), float(np.sqrt(statistics.var + 1e-8))) if standardize_rewards else (0.0, 1.0)
    estimate = estimate_ais_constants(model, make_vec_env("Pendulum-v1", n_envs=1, seed=5), n_steps=40, deterministic=True)
    env = make_vec_env("Pendulum-v1", n_envs=1, seed=5)
    obs, state, starts, reward_errors, transition_errors = env.reset(), None, np.ones(1, dtype=bool), [], []
    for _ in range(40):
        action, state = model.predict(obs, state=state, episode_start=starts, deterministic=True)
        with th.no_grad():
            ais, encoded = th.as_tensor(state.hidden), th.as_tensor(state.previous_action)
            predicted_reward = model.policy.predict_reward(ais, encoded).item() * std + mean
            predicted_next = model.policy.next_state_distribution(ais, encoded)["mean"].numpy()
        obs, reward, starts, _ = env.step(action)
        reward_errors.append(abs(reward[0] - predicted_reward))
        transition_errors.append(np.linalg.norm(predicted_next - obs))  # Pendulum does not end within 40 steps
    assert estimate["epsilon"] == pytest.approx(max(reward_errors), rel=1e-4)
    assert estimate["delta"] == pytest.approx(max(transition_errors), rel=1e-4)
