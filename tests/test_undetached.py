"""detach_ais=False with the AIS loss: PPO's gradient into the GRU is stepped as GRU-PPO steps it, the AIS loss's adds."""

import numpy as np
import pytest
import torch as th

from sb3_ais import AISPPO, GRUPPO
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


def _ais_only_step(model, before: dict[str, th.Tensor]) -> dict[str, th.Tensor]:
    """-ais_learning_rate x the AIS loss's gradient (clipped at ais_max_grad_norm over the AIS parameters)."""
    policy = model.policy
    policy.load_state_dict({**policy.state_dict(), **before})
    batch = next(model.rollout_buffer.sequence_minibatches(model.batch_size, 8, np.random.default_rng(0)))
    ais, _, _ = encode_sequence_batch(model.policy, batch)
    loss = model.ais_losses(ais, batch)[0]
    names = [name for name, p in policy.named_parameters() if any(p is q for q in policy.ais_parameters())]
    grads = th.autograd.grad(loss, [dict(policy.named_parameters())[name] for name in names], allow_unused=True)
    grads = [th.zeros_like(before[name]) if g is None else g for name, g in zip(names, grads)]
    norm = th.sqrt(sum((g**2).sum() for g in grads))
    scale = min(1.0, AIS_SETTINGS["ais_max_grad_norm"] / (float(norm) + 1e-6))
    assert scale < 1.0, "the AIS clip should act in this test"
    return {name: -AIS_SETTINGS["ais_learning_rate"] * scale * g for name, g in zip(names, grads)}


def test_ppo_steps_the_gru_as_gru_ppo_does_and_the_ais_loss_adds_its_own_step():
    env_id = "Pendulum-v1"
    undetached = _filled(
        AISPPO("AISGRUPolicy", env_id, **SETTINGS, **AIS_SETTINGS, policy_kwargs=dict(POLICY, detach_ais=False))
    )
    gru_ppo = _filled(GRUPPO("AISGRUPolicy", env_id, **SETTINGS, policy_kwargs=POLICY))
    gru_ppo.policy.load_state_dict(undetached.policy.state_dict(), strict=False)  # GRU-PPO has no AIS predictors
    gru_ppo.rollout_buffer = undetached.rollout_buffer  # the same minibatch
    before = _parameters(undetached)

    gru_ppo.train()
    undetached.train()
    ppo_step = {name: p - before[name] for name, p in _parameters(gru_ppo).items()}
    both_steps = {name: p - before[name] for name, p in _parameters(undetached).items()}
    ais_step = _ais_only_step(undetached, before)

    gru_names = {name for name in before if name.startswith("history_encoder.gru.")}
    assert gru_names and {name for name in ais_step if name in gru_names} == gru_names
    for name, step in both_steps.items():
        expected = ppo_step.get(name, th.zeros_like(step)) + ais_step.get(name, th.zeros_like(step))
        th.testing.assert_close(step, expected, rtol=1e-4, atol=1e-7, msg=name)
    # Both parts are there and differ: PPO's GRU step is not the AIS's, nor zero.
    gru = "history_encoder.gru.weight_hh_l0"
    assert ppo_step[gru].abs().sum() > 0 and ais_step[gru].abs().sum() > 0
    assert not th.allclose(both_steps[gru], ais_step[gru]) and not th.allclose(both_steps[gru], ppo_step[gru])


def test_the_ais_goes_on_after_target_kl_stops_ppo():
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
    # PPO stopped within its first epoch (the first minibatch's KL is 0, the second's is not); the AIS ran all three.
    assert 1 <= int(actor_step) < n_minibatches
    assert int(predictor_step) == 3 * n_minibatches


@pytest.mark.parametrize("detach_ais", [True, False])
def test_ppo_and_ais_optimisers_hold_the_gru_as_their_losses_reach_it(detach_ais):
    model = AISPPO("AISGRUPolicy", "Pendulum-v1", n_steps=64, batch_size=32, policy_kwargs=dict(detach_ais=detach_ais))
    gru = {id(p) for p in model.policy.gru.parameters()}
    ppo = {id(p) for group in model.policy.optimizer.param_groups for p in group["params"]}
    ais = {id(p) for group in model.policy.ais_optimizer.param_groups for p in group["params"]}
    assert gru <= ais
    assert (gru <= ppo) is (not detach_ais) and gru.isdisjoint(ppo) is detach_ais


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
    assert int(predictor_steps) >= 6  # the AIS ran all its epochs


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
