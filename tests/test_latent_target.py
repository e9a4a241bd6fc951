"""ais_next_state_target="latent": P̂ predicts the next AIS as a slowly following target extractor and GRU compute it."""

import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn

from sb3_ais import AISPPO
from sb3_ais.ais_ppo.sequence_passes import encode_sequence_batch
from tests.conftest import FAST
from tests.helpers import SpaceEnv


def _latent(tau: float = 0.05, **kwargs) -> AISPPO:
    return AISPPO("AISGRUPolicy", "Pendulum-v1", seed=0, ais_next_state_target="latent", ais_target_tau=tau, **FAST, **kwargs)


def test_the_target_is_one_target_gru_step_from_the_online_ais():
    model = _latent()
    model.learn(FAST["n_steps"])  # online and target weights now differ
    policy = model.policy
    assert not th.equal(policy.gru.weight_hh_l0, policy.next_state_target.gru.weight_hh_l0)
    batch = next(model.rollout_buffer.sequence_minibatches(32, 8, np.random.default_rng(0)))
    ais, _, _ = encode_sequence_batch(model.policy, batch)
    encoded = policy.action_encoder(batch.actions)
    target = policy.next_state_target(batch.next_observations, ais, encoded)
    # By hand: nn.GRU with the target's weights, one step from z_t on [s_{t+1}, enc(a_t)] (Pendulum: features = obs).
    gru = th.nn.GRU(policy.next_state_target.gru.input_size, policy.next_state_target.gru.hidden_size, batch_first=True)
    gru.load_state_dict(policy.next_state_target.gru.state_dict())
    with th.no_grad():
        expected, _ = gru(th.cat([batch.next_observations, encoded], dim=1).unsqueeze(1), ais.detach().unsqueeze(0))
    th.testing.assert_close(target, expected.squeeze(1), rtol=1e-5, atol=1e-6)
    assert not target.requires_grad and target.shape == (ais.shape[0], 16)
    assert policy.ais_predictors.next_state_head[-1].out_features == 16  # P̂ predicts an AIS, not an observation


@pytest.mark.parametrize("tau", [1.0, 0.1])
def test_the_target_follows_the_online_gru_by_polyak_averaging(tau):
    model = _latent(tau)
    policy = model.policy
    online_before = [p.detach().clone() for p in policy.gru.parameters()]
    target_before = [p.detach().clone() for p in policy.next_state_target.gru.parameters()]
    assert all(th.equal(a, b) for a, b in zip(online_before, target_before))  # a copy at construction
    steps = []
    original = policy.update_ais_target

    def recording(rate):
        steps.append([p.detach().clone() for p in policy.gru.parameters()])
        original(rate)

    policy.update_ais_target = recording
    model.learn(FAST["n_steps"])
    # One Polyak step after every AIS optimiser step (2 epochs x 2 minibatches of 32), each after that step.
    assert len(steps) == int(policy.ais_optimizer.state[policy.gru.weight_hh_l0]["step"]) == 4
    assert not th.equal(steps[0][0], online_before[0])
    expected = target_before
    for online in steps:
        expected = [(1 - tau) * t + tau * o for t, o in zip(expected, online)]
    for got, want in zip(policy.next_state_target.gru.parameters(), expected):
        th.testing.assert_close(got, want, rtol=1e-5, atol=1e-6)
    if tau == 1.0:
        assert all(th.equal(t, o) for t, o in zip(policy.next_state_target.gru.parameters(), policy.gru.parameters()))
    else:
        assert not th.equal(policy.next_state_target.gru.weight_hh_l0, policy.gru.weight_hh_l0)


class LinearExtractor(BaseFeaturesExtractor):
    """A features extractor with weights: the latent target then has an extractor copy of its own to keep apart."""

    def __init__(self, observation_space: spaces.Box, features_dim: int = 6):
        super().__init__(observation_space, features_dim)
        self.linear = nn.Linear(int(np.prod(observation_space.shape)), features_dim)

    def forward(self, observations: th.Tensor) -> th.Tensor:
        return th.tanh(self.linear(observations))


@pytest.mark.parametrize("detach_ais", [True, False])
def test_latent_target_parameters_belong_to_no_optimiser_and_round_trip(tmp_path, detach_ais):
    policy_kwargs = dict(gru_hidden_size=16, features_extractor_class=LinearExtractor, detach_ais=detach_ais)
    settings = {**FAST, "policy_kwargs": policy_kwargs}
    model = AISPPO("AISGRUPolicy", "Pendulum-v1", seed=0, ais_next_state_target="latent", ais_target_tau=0.05, **settings)
    model.learn(FAST["n_steps"])
    policy = model.policy
    extractor_copy = list(policy.next_state_target.features_extractor.parameters())
    assert len(extractor_copy) == 2  # the linear layer's weight and bias: the copy has weights to keep apart
    target = {id(p) for p in policy.next_state_target.parameters()}  # its GRU's and its extractor's
    optimised = {id(p) for opt in (policy.optimizer, policy.ais_optimizer) for g in opt.param_groups for p in g["params"]}
    assert len(target) == len(extractor_copy) + 4 and target.isdisjoint(optimised)
    assert not any(p.requires_grad for p in policy.next_state_target.parameters())
    model.save(tmp_path / "latent.zip")
    loaded = AISPPO.load(tmp_path / "latent.zip")
    assert loaded.ais_next_state_target == "latent" and loaded.ais_target_tau == 0.05
    for a, b in zip(policy.next_state_target.parameters(), loaded.policy.next_state_target.parameters(), strict=True):
        assert th.equal(a, b)


def test_the_image_target_learns_with_the_latent_target_and_stays_frozen_without(monkeypatch):
    from sb3_ais.common.next_state_targets import LatentTarget

    image = spaces.Box(0, 255, (36, 36, 3), np.uint8)
    kwargs = {**FAST, "policy_kwargs": dict(gru_hidden_size=16, features_extractor_kwargs=dict(features_dim=32))}
    polyak = LatentTarget.update
    n_updates = []

    def checked_update(self, features_extractor, gru, tau):
        # The copy moves only here, and exactly by Polyak averaging: nothing else (an optimiser) trains it.
        previous = getattr(self, "_after_last_update", None)
        current = [p.detach().clone() for p in self.features_extractor.parameters()]
        if previous is not None:
            assert all(th.equal(p, c) for p, c in zip(previous, current)), "the target moved between its updates"
        expected = [(1 - tau) * c + tau * o.detach() for c, o in zip(current, features_extractor.parameters())]
        polyak(self, features_extractor, gru, tau)
        after = [p.detach().clone() for p in self.features_extractor.parameters()]
        for got, want in zip(after, expected):
            th.testing.assert_close(got, want, rtol=1e-6, atol=1e-7)
        self._after_last_update = after
        n_updates.append(1)

    monkeypatch.setattr(LatentTarget, "update", checked_update)
    for kind, moves in (("observation", False), ("latent", True)):
        env = make_vec_env(lambda: SpaceEnv(image, spaces.Discrete(2)), n_envs=1)
        tau = {"ais_target_tau": 0.5} if kind == "latent" else {}  # the observation target refuses a rate it ignores
        model = AISPPO("CnnAISGRUPolicy", env, seed=0, ais_next_state_target=kind, **tau, **kwargs)
        before = [p.detach().clone() for p in model.policy.next_state_target.features_extractor.parameters()]
        model.learn(FAST["n_steps"])
        after = list(model.policy.next_state_target.features_extractor.parameters())
        assert any(not th.equal(b, a) for b, a in zip(before, after)) is moves, kind
    assert len(n_updates) > 1  # the latent target's updates were checked


def test_the_theory_diagnostics_measure_the_latent_targets_error():
    from sb3_ais.theory.diagnostics import estimate_ais_constants

    model = _latent()
    model.learn(FAST["n_steps"])
    # δ of P̂ against the next AIS it was trained to predict (which needs z_t and enc(a_t) at every step).
    estimate = estimate_ais_constants(model, make_vec_env("Pendulum-v1", n_envs=1, seed=1), n_steps=16)
    assert np.isfinite(estimate["delta"]) and estimate["delta"] > 0 and np.isfinite(estimate["epsilon"])


def test_latent_target_settings_are_checked():
    with pytest.raises(ValueError, match="ais_next_state_target must be one of"):
        AISPPO("AISGRUPolicy", "Pendulum-v1", ais_next_state_target="state")
    with pytest.raises(ValueError, match=r"ais_target_tau must be a float in \(0, 1\]"):
        AISPPO("AISGRUPolicy", "Pendulum-v1", ais_next_state_target="latent", ais_target_tau=0.0)
    with pytest.raises(ValueError, match=r"next_state_indices .* no meaning"):
        AISPPO("AISGRUPolicy", "Pendulum-v1", ais_next_state_target="latent", policy_kwargs=dict(next_state_indices=[0]))


class BatchNormExtractor(BaseFeaturesExtractor):
    """A features extractor with weights and running statistics (BatchNorm): what a frozen target must not update."""

    def __init__(self, observation_space: spaces.Box, features_dim: int = 6):
        super().__init__(observation_space, features_dim)
        self.linear = nn.Linear(int(np.prod(observation_space.shape)), features_dim)
        self.norm = nn.BatchNorm1d(features_dim)

    def forward(self, observations: th.Tensor) -> th.Tensor:
        return th.tanh(self.norm(self.linear(observations)))


def _batch_norm_model(kind: str) -> AISPPO:
    policy_kwargs = dict(gru_hidden_size=16, features_extractor_class=BatchNormExtractor)
    tau = {"ais_target_tau": 0.05} if kind == "latent" else {}
    settings = {**FAST, "policy_kwargs": policy_kwargs}
    return AISPPO("AISGRUPolicy", "Pendulum-v1", seed=0, ais_next_state_target=kind, **tau, **settings)


def _statistics(module: nn.Module) -> list[th.Tensor]:
    return [buffer.detach().clone() for buffer in module.buffers()]


def test_the_observation_target_keeps_its_running_statistics_and_stays_in_eval_mode():
    model = _batch_norm_model("observation")
    target = model.policy.next_state_target.features_extractor
    before, online_before = _statistics(target), _statistics(model.policy.features_extractor)
    model.learn(2 * FAST["n_steps"])
    assert all(th.equal(b, a) for b, a in zip(before, _statistics(target)))
    # The online extractor's statistics did move: the BatchNorm ran in training mode.
    assert not all(th.equal(b, a) for b, a in zip(online_before, _statistics(model.policy.features_extractor)))
    model.policy.set_training_mode(True)
    assert model.policy.features_extractor.training
    assert not any(module.training for module in model.policy.next_state_target.modules())


def test_the_latent_target_copies_the_online_running_statistics():
    model = _batch_norm_model("latent")
    model.learn(2 * FAST["n_steps"])
    policy = model.policy
    online, target = _statistics(policy.features_extractor), _statistics(policy.next_state_target.features_extractor)
    assert len(online) == 3 and all(th.equal(o, t) for o, t in zip(online, target))  # mean, variance, count
    # The parameters follow slowly (tau 0.05), the statistics are copied.
    assert not th.equal(policy.features_extractor.linear.weight, policy.next_state_target.features_extractor.linear.weight)
    policy.set_training_mode(True)
    assert not any(module.training for module in policy.next_state_target.modules())


def test_only_the_last_step_lags_with_tau_one_the_target_is_the_online_next_ais():
    # The documented lag (LatentTarget): z_t is the online AIS, so with tau 1 (copies equal to the online modules) the
    # target of step t is the online z_{t+1} wherever step t + 1 lies in the same sequence.
    model = _latent(tau=1.0)
    model.learn(FAST["n_steps"])
    policy = model.policy
    batch = next(model.rollout_buffer.sequence_minibatches(32, 8, np.random.default_rng(0)))
    with th.no_grad():
        ais, _, _ = encode_sequence_batch(policy, batch)
        target = policy.next_state_target(batch.next_observations, ais, policy.action_encoder(batch.actions))
    # Valid steps are sequence-major: step k + 1 follows step k within a sequence unless k ends its sequence.
    lengths = batch.sequence_mask.sum(dim=1)
    last = th.cumsum(lengths, 0) - 1
    follows = th.ones(len(ais), dtype=th.bool)
    follows[last] = False
    assert follows.sum() > 0
    th.testing.assert_close(target[follows], ais[1:][follows[:-1]], rtol=1e-5, atol=1e-6)
