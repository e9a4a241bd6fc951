"""Every policy alias, every supported action space, gSDE, several envs, VecNormalize."""

import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import SubprocVecEnv, VecNormalize

from sb3_ais import AISPPO, GRUPPO
from sb3_ais.ais_ppo.sequence_passes import encode_sequence_batch
from tests.conftest import FAST
from tests.helpers import SpaceEnv

BOX_OBS = spaces.Box(-1, 1, (4,), np.float32)
ACTION_SPACES = {
    "box": spaces.Box(-2, 2, (2,), np.float32),
    "box_2d": spaces.Box(-1, 1, (2, 2), np.float32),
    "discrete": spaces.Discrete(3),
    "multidiscrete": spaces.MultiDiscrete([2, 3]),
    "multibinary": spaces.MultiBinary(3),
}


def _learn(model):
    model.learn(2 * FAST["n_steps"] * model.n_envs)
    assert np.isfinite(model.logger.name_to_value["train/ais_loss"])
    return model


@pytest.mark.parametrize("name", list(ACTION_SPACES))
def test_action_spaces(name):
    env = make_vec_env(lambda: SpaceEnv(BOX_OBS, ACTION_SPACES[name]), n_envs=2)
    model = _learn(AISPPO("AISGRUPolicy", env, seed=0, **FAST))
    assert model.logger.name_to_value["train/ais_loss"] > 0
    actions, state = model.predict(env.reset(), deterministic=False)
    space = ACTION_SPACES[name]
    assert all(space.contains(np.asarray(a, dtype=space.dtype)) for a in actions)
    assert state.previous_action.shape == (2, model.policy.action_encoder.dim)


@pytest.mark.parametrize(
    "observation_space, next_state_size",
    [
        (spaces.Box(-1, 1, (2, 3), np.float32), 6),  # flattened
        (spaces.Discrete(5), 5),  # one-hot of the next state
        (spaces.MultiDiscrete([2, 2]), 4),  # one-hot of each component
        (spaces.MultiBinary(4), 4),
    ],
    ids=["box_2d", "discrete", "multidiscrete", "multibinary"],
)
def test_observation_spaces(observation_space, next_state_size):
    # MultiDiscrete observations used to crash at construction (features size a NumPy integer).
    env = make_vec_env(lambda: SpaceEnv(observation_space, spaces.Discrete(2)), n_envs=1)
    model = _learn(AISPPO("AISGRUPolicy", env, seed=0, **FAST))
    assert model.policy.ais_predictors.next_state_head[-1].out_features == model.policy.features_dim == next_state_size
    action, state = model.predict(env.reset(), deterministic=True)
    assert action.shape == (1,) and state.hidden.shape == (1, 16)


def test_cnn_policy_predicts_next_image_features():
    image = spaces.Box(0, 255, (36, 36, 3), np.uint8)
    env = make_vec_env(lambda: SpaceEnv(image, spaces.Discrete(2)), n_envs=1)
    kwargs = {**FAST, "policy_kwargs": dict(gru_hidden_size=16, features_extractor_kwargs=dict(features_dim=32))}
    model = _learn(AISPPO("CnnAISGRUPolicy", env, seed=0, **kwargs))
    assert model.policy.ais_predictors.next_state_head[-1].out_features == 32


def test_image_next_state_target_cannot_collapse_with_the_extractor():
    image = spaces.Box(0, 255, (36, 36, 3), np.uint8)
    env = make_vec_env(lambda: SpaceEnv(image, spaces.Discrete(2)), n_envs=1)
    kwargs = {**FAST, "policy_kwargs": dict(gru_hidden_size=16, features_extractor_kwargs=dict(features_dim=32))}
    model = AISPPO("CnnAISGRUPolicy", env, seed=0, **kwargs)
    policy = model.policy
    frozen = {id(p) for p in policy.next_state_target.features_extractor.parameters()}
    optimised = {id(p) for opt in (policy.optimizer, policy.ais_optimizer) for g in opt.param_groups for p in g["params"]}
    assert frozen and frozen.isdisjoint(optimised)
    # A constant feature map (all extractor weights zero) would predict its own target perfectly; the frozen one not.
    with th.no_grad():
        for parameter in policy.features_extractor.parameters():
            parameter.zero_()
    next_images = th.as_tensor(np.stack([model.observation_space.sample() for _ in range(4)]))  # channel-first (SB3)
    assert th.allclose(policy.extract_features(next_images), policy.extract_features(next_images[:1]).expand(4, -1))
    targets = policy.next_state_target(next_images)
    assert targets.std(dim=0).max() > 0  # the targets still tell the images apart
    model.learn(FAST["n_steps"])
    assert model.logger.name_to_value["train/ais_transition_loss"] > 0


def test_multi_input_policy():
    obs = spaces.Dict({"vec": BOX_OBS, "id": spaces.Discrete(3)})
    env = make_vec_env(lambda: SpaceEnv(obs, spaces.Box(-1, 1, (1,), np.float32)), n_envs=2)
    _learn(AISPPO("MultiInputAISGRUPolicy", env, seed=0, **FAST))


def test_gsde():
    env = make_vec_env(lambda: SpaceEnv(BOX_OBS, ACTION_SPACES["box"]), n_envs=1)
    _learn(AISPPO("AISGRUPolicy", env, seed=0, use_sde=True, sde_sample_freq=4, **FAST))


def test_subproc_vec_env_and_vecnormalize():
    env = VecNormalize(make_vec_env("Pendulum-v1", n_envs=2, vec_env_cls=SubprocVecEnv))
    try:
        _learn(AISPPO("AISGRUPolicy", env, seed=0, **FAST))
    finally:
        env.close()


@pytest.mark.parametrize("ipm", ["mmd_energy", "mmd_gaussian", "mmd_laplace", "kl_gaussian", "kl_mixture"])
def test_every_ipm_trains(ipm):
    mixture = dict(ais_mixture_components=3) if ipm == "kl_mixture" else {}  # read by that IPM only
    _learn(AISPPO("AISGRUPolicy", "Pendulum-v1", seed=0, ais_ipm=ipm, **mixture, **FAST))


def test_mujoco_env():
    _learn(AISPPO("AISGRUPolicy", "Hopper-v5", seed=0, **FAST))


def test_gru_ppo_baseline_has_no_ais_head_and_trains_gru_with_ppo():
    model = GRUPPO("AISGRUPolicy", "Pendulum-v1", seed=0, **FAST)
    assert model.policy.ais_predictors is None and model.policy.ais_optimizer is None
    assert not model.policy.detach_ais
    before = [p.detach().clone() for p in model.policy.gru.parameters()]
    model.learn(2 * FAST["n_steps"])
    assert "train/ais_loss" not in model.logger.name_to_value
    assert any(not np.allclose(b, p.detach()) for b, p in zip(before, model.policy.gru.parameters()))


def test_ppo_gradient_does_not_reach_gru_by_default():
    # Which optimiser holds the GRU, in both modes: tests/test_undetached.py.
    model = AISPPO("AISGRUPolicy", "Pendulum-v1", seed=0, **FAST)
    model.learn(FAST["n_steps"])
    assert model.policy.ais_optimizer.param_groups[0]["lr"] == pytest.approx(1.5e-3)
    assert model.policy.optimizer.param_groups[0]["lr"] == pytest.approx(3.5e-4)
    # The PPO loss alone, on both training paths' inputs, leaves no gradient in the GRU or the features extractor.
    batch = next(
        model.rollout_buffer.sequence_minibatches(model.batch_size, model.training_sequence_length, np.random.default_rng(0))
    )
    model.policy.zero_grad(set_to_none=True)
    ais, features, _ = encode_sequence_batch(model.policy, batch)
    loss = model.ppo_losses(ais, features, batch, 0.2, None)[0]
    loss.backward()
    assert all(p.grad is None for p in model.policy.gru.parameters())
    assert any(p.grad is not None and p.grad.abs().sum() > 0 for p in model.policy.mlp_extractor.parameters())
    # ...whereas with detach_ais=False the same loss reaches the GRU.
    undetached = AISPPO(
        "AISGRUPolicy", "Pendulum-v1", seed=0, **{**FAST, "policy_kwargs": dict(gru_hidden_size=16, detach_ais=False)}
    )
    undetached.learn(FAST["n_steps"])
    undetached.policy.zero_grad(set_to_none=True)
    ais, features, _ = encode_sequence_batch(undetached.policy, batch)
    undetached.ppo_losses(ais, features, batch, 0.2, None)[0].backward()
    assert any(p.grad is not None and p.grad.abs().sum() > 0 for p in undetached.policy.gru.parameters())
