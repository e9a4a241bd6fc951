"""One backward recurrence for several losses' GRU gradients (sb3_ais.common.gru_gradients) and its use in AISPPO."""

import numpy as np
import pytest
import torch as th
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor

from sb3_ais import AISPPO, GRUPPO
from sb3_ais.ais_ppo.sequence_passes import encode_sequence_batch
from sb3_ais.common import optimizer_steps
from sb3_ais.common.gru_gradients import gru_supports_taped_gradients, gru_weight_gradients, taped_gru_forward


def _gru_and_inputs(batch: int = 3, length: int = 6, input_size: int = 5, size: int = 7):
    th.manual_seed(0)
    gru = th.nn.GRU(input_size, size, batch_first=True).double()
    return gru, th.randn(batch, length, input_size, dtype=th.float64), th.randn(batch, size, dtype=th.float64)


def test_the_taped_forward_pass_is_nn_grus():
    gru, inputs, initial = _gru_and_inputs()
    expected, _ = gru(inputs, initial.unsqueeze(0))
    outputs, tape = taped_gru_forward(gru, inputs, initial)
    th.testing.assert_close(outputs, expected, rtol=0, atol=1e-12)
    assert not outputs.requires_grad and tape.gates.shape == tape.hidden_gates.shape == (6, 3, 3 * 7)


def test_each_losses_weight_gradients_are_autograds_for_that_loss_alone():
    gru, inputs, initial = _gru_and_inputs()
    outputs, _ = gru(inputs, initial.unsqueeze(0))
    cotangents = [th.randn_like(outputs), th.randn_like(outputs), th.zeros_like(outputs)]
    cotangents[1][:, -2:] = 0.0  # padded steps at the end of the sequences carry no gradient
    weights = list(gru.parameters())
    expected = [th.autograd.grad(outputs, weights, c, retain_graph=True) for c in cotangents]
    _, tape = taped_gru_forward(gru, inputs, initial)
    got = gru_weight_gradients(gru, tape, cotangents)
    assert len(got) == 3
    for expected_grads, got_grads in zip(expected, got):
        for e, g in zip(expected_grads, got_grads):
            th.testing.assert_close(g, e, rtol=0, atol=1e-12)


def test_only_a_plain_single_layer_gru_is_taped():
    assert gru_supports_taped_gradients(th.nn.GRU(3, 4, batch_first=True))
    assert not gru_supports_taped_gradients(th.nn.GRU(3, 4, num_layers=2, batch_first=True))
    assert not gru_supports_taped_gradients(th.nn.GRU(3, 4, bias=False, batch_first=True))
    assert not gru_supports_taped_gradients(th.nn.GRU(3, 4, bidirectional=True, batch_first=True))


FAST = dict(n_steps=64, batch_size=32, n_epochs=2, sequence_length=8, ais_learning_rate=1e-3, seed=3)


def _trained_parameters(taped: bool, monkeypatch, algo=AISPPO, detach_ais=False, **kwargs) -> tuple[dict[str, th.Tensor], int]:
    calls = []
    original = optimizer_steps.gru_weight_gradients

    def spy(*args):
        calls.append(1)
        return original(*args)

    monkeypatch.setattr(optimizer_steps, "gru_weight_gradients", spy)
    policy_kwargs = {**kwargs.pop("policy_kwargs", {}), "gru_hidden_size": 16, "detach_ais": detach_ais}
    settings = {**FAST, **kwargs}
    if algo is GRUPPO:
        del settings["ais_learning_rate"]  # GRU-PPO has no AIS loss (and refuses its parameters)
    model = algo("AISGRUPolicy", "CartPole-v1", **settings, taped_gru_gradients=taped, policy_kwargs=policy_kwargs)
    model.learn(2 * FAST["n_steps"])
    return {name: p.detach().clone() for name, p in model.policy.named_parameters()}, len(calls)


@pytest.mark.parametrize(
    "options",
    [
        {},
        {"policy_kwargs": {"actor_critic_input": "ais_and_features", "detach_critic": True}},
        {"sequence_length": "episode", "ais_next_state_target": "latent"},
        {"target_kl": 1e-4},  # PPO stops within the update: the AIS's loss goes on alone through the recurrence
        {"algo": GRUPPO},  # PPO's loss alone trains the GRU
        {"detach_ais": True},  # the AIS loss alone trains the GRU (the paper's Algorithm 1)
        {"detach_ais": True, "sequence_length": "episode", "ais_n_epochs": 3},
    ],
    ids=[
        "memory-default",
        "features-and-critic-detached",
        "episode-latent",
        "target-kl",
        "gru-ppo",
        "detached",
        "detached-episode-own-epochs",
    ],
)
def test_training_is_the_same_with_the_taped_gru_gradients_as_with_autograd(options, monkeypatch):
    autograd, autograd_calls = _trained_parameters(False, monkeypatch, **options)
    taped, taped_calls = _trained_parameters(True, monkeypatch, **options)
    assert autograd_calls == 0 and taped_calls > 0  # the taped path ran, and only where it was switched on
    assert autograd.keys() == taped.keys()
    for name in autograd:
        th.testing.assert_close(taped[name], autograd[name], rtol=1e-4, atol=1e-5, msg=name)
    gru_names = [name for name in autograd if name.startswith("history_encoder.gru.")]
    assert gru_names and any(not th.equal(taped[name], autograd[name]) for name in gru_names)  # trained


class _LinearExtractor(BaseFeaturesExtractor):
    """A features extractor with weights: the GRU's inputs then carry a gradient."""

    def __init__(self, observation_space, features_dim: int = 6):
        super().__init__(observation_space, features_dim)
        self.linear = th.nn.Linear(observation_space.shape[0], features_dim)

    def forward(self, observations: th.Tensor) -> th.Tensor:
        return self.linear(observations)


def test_a_features_extractor_with_weights_falls_back_to_autograd(monkeypatch):
    kwargs = dict(policy_kwargs=dict(features_extractor_class=_LinearExtractor))
    parameters, calls = _trained_parameters(True, monkeypatch, **kwargs)
    assert calls == 0  # the extractor's weights need autograd's pass through it
    assert any(name.startswith("features_extractor.linear") for name in parameters)


class _PartlyFrozenExtractor(BaseFeaturesExtractor):
    """A features extractor whose one layer is frozen (as a pretrained layer would be)."""

    def __init__(self, observation_space, features_dim: int = 6):
        super().__init__(observation_space, features_dim)
        self.linear = th.nn.Linear(observation_space.shape[0], features_dim).requires_grad_(False)

    def forward(self, observations: th.Tensor) -> th.Tensor:
        return self.linear(observations)


@pytest.mark.parametrize("detach_ais", [True, False])
def test_a_frozen_extractor_layer_trains_without_error_and_stays_as_it_was(detach_ais):
    policy_kwargs = dict(features_extractor_class=_PartlyFrozenExtractor, gru_hidden_size=16, detach_ais=detach_ais)
    model = AISPPO("AISGRUPolicy", "CartPole-v1", **FAST, policy_kwargs=policy_kwargs)
    frozen = model.policy.features_extractor.linear.weight.detach().clone()
    gru = model.policy.gru.weight_hh_l0.detach().clone()
    model.learn(2 * FAST["n_steps"])
    assert th.equal(model.policy.features_extractor.linear.weight, frozen)
    assert not th.equal(model.policy.gru.weight_hh_l0, gru)


def test_a_loss_that_does_not_reach_the_gru_gives_its_weights_no_gradient():
    model = AISPPO("AISGRUPolicy", "CartPole-v1", **FAST, policy_kwargs=dict(gru_hidden_size=16, detach_ais=False))
    model.learn(FAST["n_steps"])
    model.rollout_buffer.prepare_sequences(FAST["sequence_length"])
    batch = next(model.rollout_buffer.sequence_minibatches(32, FAST["sequence_length"], np.random.default_rng(0)))
    ais, _, taped_pass = encode_sequence_batch(model.policy, batch, taped=True)
    assert taped_pass is not None
    gru_weights = list(model.policy.gru.parameters())
    actor_only = model.policy.action_net(th.randn(3, model.policy.action_net.in_features)).sum()  # reads no GRU output
    through_gru = (ais**2).sum()
    action_weights = list(model.policy.action_net.parameters())
    parameter_lists = [[*action_weights, *gru_weights], gru_weights]
    gradients = optimizer_steps.own_loss_gradients([actor_only, through_gru], parameter_lists, model.policy.gru, taped_pass)
    assert all(g is not None for g in gradients[0][: len(action_weights)])
    assert all(g is None for g in gradients[0][len(action_weights) :])  # None, as autograd gives: Adam skips it
    expected = th.autograd.grad((encode_sequence_batch(model.policy, batch).ais ** 2).sum(), gru_weights)
    for got, want in zip(gradients[1], expected):
        th.testing.assert_close(got, want, rtol=1e-4, atol=1e-5)


def test_taped_gru_gradients_is_a_constructor_parameter_saved_with_the_model(tmp_path):
    model = GRUPPO("AISGRUPolicy", "CartPole-v1", taped_gru_gradients=False, n_steps=64, batch_size=32)
    assert model.taped_gru_gradients is False and AISPPO("AISGRUPolicy", "CartPole-v1").taped_gru_gradients is True
    model.save(tmp_path / "model.zip")
    assert GRUPPO.load(tmp_path / "model.zip").taped_gru_gradients is False
    with pytest.raises(ValueError, match="taped_gru_gradients must be True or False"):
        AISPPO("AISGRUPolicy", "CartPole-v1", taped_gru_gradients="no")
