"""detach_ais=False with the AIS loss: one clipped step of PPO's optimiser on L_PPO + ais_coef * L_AIS, the predictors' own."""

import numpy as np
import pytest
import torch as th

from sb3_ais import AISPPO
from sb3_ais.ais_ppo.sequence_passes import encode_sequence_batch

# One minibatch holds the whole rollout (one PPO step per epoch); plain SGD, so that a step is -rate x (clipped)
# gradient and the rates and clipping can be read off it. Both clips are tight enough to act.
SETTINGS = dict(
    n_steps=64,
    batch_size=64,
    n_epochs=1,
    sequence_length=8,
    learning_rate=3e-3,
    max_grad_norm=0.05,
    seed=0,
)
AIS_SETTINGS = dict(ais_learning_rate=2e-2, ais_max_grad_norm=0.02)
POLICY = dict(gru_hidden_size=16, optimizer_class=th.optim.SGD, optimizer_kwargs={})


def _filled(model):
    _, callback = model._setup_learn(model.n_steps, None)
    assert model.collect_rollouts(model.env, callback, model.rollout_buffer, model.n_steps)
    return model


def _parameters(model) -> dict[str, th.Tensor]:
    return {name: p.detach().clone() for name, p in model.policy.named_parameters()}


def _clipped_sgd_step(loss: th.Tensor, names: list[str], model, rate: float, max_norm: float) -> dict[str, th.Tensor]:
    """-rate x the loss's gradient of the named parameters, clipped at max_norm over them as one group."""
    parameters = dict(model.policy.named_parameters())
    grads = th.autograd.grad(loss, [parameters[name] for name in names], retain_graph=True, allow_unused=True)
    grads = [th.zeros_like(parameters[name]) if g is None else g for name, g in zip(names, grads)]
    norm = th.sqrt(sum((g**2).sum() for g in grads))
    scale = min(1.0, max_norm / (float(norm) + 1e-6))
    assert scale < 1.0, "the clip should act in this test"
    return {name: -rate * scale * g for name, g in zip(names, grads)}


def test_the_coupled_step_is_one_clipped_gradient_of_the_weighted_loss_and_the_predictors_step_their_own():
    ais_coef = 0.7
    model = _filled(
        AISPPO(
            "AISGRUPolicy", "Pendulum-v1", **SETTINGS, **AIS_SETTINGS, ais_coef=ais_coef,
            policy_kwargs=dict(POLICY, detach_ais=False),
        )
    )  # fmt: skip
    policy = model.policy
    before = _parameters(model)
    # The expected steps, from the losses of the update's one minibatch (the whole rollout) at the start weights.
    batch = next(model.rollout_buffer.sequence_minibatches(model.batch_size, 8, np.random.default_rng(0)))
    ais, features, _ = encode_sequence_batch(policy, batch)
    ppo_loss = model.ppo_losses(ais, features, batch, model.clip_range(1.0), None)[0]
    ais_loss = model.ais_losses(ais, batch)[0]
    names = {id(p): name for name, p in policy.named_parameters()}
    ppo_names = [names[id(p)] for group in policy.optimizer.param_groups for p in group["params"]]
    predictor_names = [names[id(p)] for p in policy.ais_predictors.parameters()]
    rate, max_norm = SETTINGS["learning_rate"], SETTINGS["max_grad_norm"]
    expected = {
        **_clipped_sgd_step(ppo_loss + ais_coef * ais_loss, ppo_names, model, rate, max_norm),
        **_clipped_sgd_step(
            ais_loss, predictor_names, model, AIS_SETTINGS["ais_learning_rate"], AIS_SETTINGS["ais_max_grad_norm"]
        ),
    }
    ppo_only = _clipped_sgd_step(ppo_loss, ppo_names, model, rate, max_norm)
    model.train()
    for name, p in _parameters(model).items():
        th.testing.assert_close(p - before[name], expected.get(name, th.zeros_like(p)), rtol=1e-4, atol=1e-7, msg=name)
    # The AIS loss's part of the GRU's step is there: the weighted loss's GRU step is not the PPO loss's alone.
    gru = "history_encoder.gru.weight_hh_l0"
    assert not th.allclose(expected[gru], ppo_only[gru])


def test_target_kl_ends_the_coupled_update_predictors_included():
    model = AISPPO(
        "AISGRUPolicy",
        "Pendulum-v1",
        n_steps=64,
        batch_size=16,
        n_epochs=3,
        sequence_length=8,
        target_kl=1e-12,
        seed=0,
        policy_kwargs=dict(gru_hidden_size=16, detach_ais=False),
    )
    model.learn(64)
    policy = model.policy
    actor_step = policy.optimizer.state[policy.action_net.weight]["step"]
    predictor_step = policy.ais_optimizer.state[next(policy.ais_predictors.reward_head.parameters())]["step"]
    n_minibatches = len(list(model.rollout_buffer.sequence_minibatches(16, 8, np.random.default_rng(0))))
    # PPO stopped within its first epoch (the first minibatch's KL is 0, the second's is not), and the update with it:
    # the GRU's step is PPO's step, so nothing of the weighted update goes on alone.
    assert 1 <= int(actor_step) < n_minibatches
    assert int(predictor_step) == int(actor_step)


@pytest.mark.parametrize("detach_ais", [True, False])
def test_one_optimiser_holds_the_gru_in_each_mode(detach_ais):
    model = AISPPO("AISGRUPolicy", "Pendulum-v1", n_steps=64, batch_size=32, policy_kwargs=dict(detach_ais=detach_ais))
    gru = {id(p) for p in model.policy.gru.parameters()}
    ppo = {id(p) for group in model.policy.optimizer.param_groups for p in group["params"]}
    ais = {id(p) for group in model.policy.ais_optimizer.param_groups for p in group["params"]}
    # Detached: the AIS optimiser alone trains the GRU. Coupled: PPO's, on L_PPO + ais_coef * L_AIS.
    assert gru <= (ais if detach_ais else ppo) and gru.isdisjoint(ppo if detach_ais else ais)


@pytest.mark.parametrize("detach_ais", [True, False])
def test_target_kl_stops_ppo_for_the_rest_of_the_update(detach_ais, monkeypatch):
    model = AISPPO(
        "AISGRUPolicy", "Pendulum-v1", n_steps=64, batch_size=16, n_epochs=6, sequence_length=8, target_kl=1e-12, seed=0,
        policy_kwargs=dict(gru_hidden_size=16, detach_ais=detach_ais),
    )  # fmt: skip
    epochs_with_ppo = []
    epoch = {"now": -1}
    encode = model.encode_rollout

    def counting_encode():
        epoch["now"] += 1
        return encode()

    ppo_losses = model.ppo_losses

    def recording(*args, **kwargs):
        epochs_with_ppo.append(epoch["now"])
        return ppo_losses(*args, **kwargs)

    monkeypatch.setattr(model, "ppo_losses", recording)
    monkeypatch.setattr(model, "encode_rollout", counting_encode)
    model.learn(64)
    # The first minibatch's KL is 0, the second's is not: PPO stops there and does not come back in later epochs.
    assert len(epochs_with_ppo) == 2 and len(set(epochs_with_ppo)) == 1
    predictor_steps = model.policy.ais_optimizer.state[next(model.policy.ais_predictors.reward_head.parameters())]["step"]
    # Detached, the AIS runs all its epochs; coupled, the update ends with PPO's (one step, before the second's KL).
    assert int(predictor_steps) >= 6 if detach_ais else int(predictor_steps) == 1


@pytest.mark.parametrize("detach_critic", [True, False])
def test_detach_critic_keeps_the_value_loss_out_of_the_gru_and_the_policy_loss_in(detach_critic):
    model = _filled(
        AISPPO(
            "AISGRUPolicy", "Pendulum-v1", **SETTINGS,
            policy_kwargs=dict(gru_hidden_size=16, detach_ais=False, detach_critic=detach_critic),
        )
    )  # fmt: skip
    batch = next(model.rollout_buffer.sequence_minibatches(model.batch_size, 8, np.random.default_rng(0)))
    ais, _, _ = encode_sequence_batch(model.policy, batch)
    values, log_prob, _ = model.policy.evaluate_actions_on_ais(ais.reshape(-1, ais.shape[-1]), batch.actions)
    gru = list(model.policy.gru.parameters())
    value_grads = th.autograd.grad(values.sum(), gru, retain_graph=True, allow_unused=True)
    policy_grads = th.autograd.grad(log_prob.sum(), gru, allow_unused=True)
    reaches = [g is not None and bool(g.abs().sum() > 0) for g in value_grads]
    assert not any(reaches) if detach_critic else all(reaches)
    assert all(g is not None and g.abs().sum() > 0 for g in policy_grads)
    # Kept by save/load (a constructor parameter of the policy).
    assert model.policy._get_constructor_parameters()["detach_critic"] is detach_critic
