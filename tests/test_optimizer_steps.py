"""sb3_ais.common.optimizer_steps against autograd: each optimiser steps the gradient of its own loss."""

import pytest
import torch as th

from sb3_ais.common.gru_gradients import TapedGRUPass, taped_gru_forward
from sb3_ais.common.optimizer_steps import (
    OptimizerStep,
    backward_and_step,
    clip_and_step,
    optimizer_state_fits,
    own_loss_gradients,
    step_on_own_losses,
)


def _shared_gru_and_two_heads():
    """A GRU that both losses read, and a head of each loss's own (float64, for exact comparisons)."""
    th.manual_seed(0)
    gru = th.nn.GRU(3, 5, batch_first=True).double()
    heads = th.nn.Linear(5, 1).double(), th.nn.Linear(5, 2).double()
    inputs, initial = th.randn(4, 6, 3, dtype=th.float64), th.randn(4, 5, dtype=th.float64)
    return gru, heads, inputs, initial


def _losses(outputs, heads):
    # Two different readings of the same outputs; the second ignores the last two steps (as padding would).
    return (heads[0](outputs) ** 2).mean(), heads[1](outputs[:, :-2]).tanh().sum()


def _autograd_gradients(gru, heads, inputs, initial, parameter_lists):
    outputs, _ = gru(inputs, initial.unsqueeze(0))
    losses = _losses(outputs, heads)
    return [th.autograd.grad(loss, params, retain_graph=True) for loss, params in zip(losses, parameter_lists)]


@pytest.mark.parametrize("taped", [True, False])
def test_each_losses_gradients_are_autograds_for_that_loss_alone(taped):
    gru, heads, inputs, initial = _shared_gru_and_two_heads()
    parameter_lists = [[*heads[0].parameters(), *gru.parameters()], [*gru.parameters(), *heads[1].parameters()]]
    expected = _autograd_gradients(gru, heads, inputs, initial, parameter_lists)
    if taped:
        outputs, tape = taped_gru_forward(gru, inputs, initial)
        taped_pass = TapedGRUPass(outputs.requires_grad_(True), tape)
        got = own_loss_gradients(list(_losses(taped_pass.outputs, heads)), parameter_lists, gru, taped_pass)
    else:
        outputs, _ = gru(inputs, initial.unsqueeze(0))
        got = own_loss_gradients(list(_losses(outputs, heads)), parameter_lists)
    for expected_grads, got_grads in zip(expected, got):
        assert len(got_grads) == len(expected_grads)
        for e, g in zip(expected_grads, got_grads):
            th.testing.assert_close(g, e, rtol=0, atol=1e-12)


def test_a_taped_pass_needs_its_gru():
    gru, heads, inputs, initial = _shared_gru_and_two_heads()
    outputs, tape = taped_gru_forward(gru, inputs, initial)
    taped_pass = TapedGRUPass(outputs.requires_grad_(True), tape)
    with pytest.raises(ValueError, match="needs the GRU"):
        own_loss_gradients([_losses(taped_pass.outputs, heads)[0]], [list(gru.parameters())], taped_pass=taped_pass)


@pytest.mark.parametrize("taped", [True, False])
def test_each_optimiser_steps_its_own_clipped_gradient_taken_before_either_steps(taped):
    gru, heads, inputs, initial = _shared_gru_and_two_heads()
    first, second = [*heads[0].parameters(), *gru.parameters()], [*gru.parameters(), *heads[1].parameters()]
    expected = _autograd_gradients(gru, heads, inputs, initial, [first, second])
    before = {id(p): p.detach().clone() for p in [*first, *second]}
    rates, max_norms = (0.1, 0.03), (0.05, None)  # the first optimiser's clip acts, the second clips nothing
    optimizers = [th.optim.SGD(params, lr=rate) for params, rate in zip((first, second), rates)]
    if taped:
        outputs, tape = taped_gru_forward(gru, inputs, initial)
        taped_pass = TapedGRUPass(outputs.requires_grad_(True), tape)
    else:
        outputs, taped_pass = gru(inputs, initial.unsqueeze(0))[0], None
    losses = _losses(outputs if taped_pass is None else taped_pass.outputs, heads)
    steps = [OptimizerStep(loss, optimizer, norm) for loss, optimizer, norm in zip(losses, optimizers, max_norms)]
    norms = step_on_own_losses(steps, gru, taped_pass)
    autograd_norms = [th.sqrt(sum((g**2).sum() for g in grads)) for grads in expected]
    th.testing.assert_close(th.stack(norms), th.stack(autograd_norms), rtol=1e-12, atol=0)
    assert norms[0] > max_norms[0]
    scales = [min(1.0, max_norms[0] / (float(autograd_norms[0]) + 1e-6)), 1.0]  # clip_grad_norm_'s scale
    update = {id(p): th.zeros_like(before[id(p)]) for p in [*first, *second]}
    for params, grads, rate, scale in zip((first, second), expected, rates, scales):
        for p, g in zip(params, grads):
            update[id(p)] -= rate * scale * g
    for p in {id(p): p for p in [*first, *second]}.values():
        # The GRU, shared, got both steps; each head only its own loss's.
        th.testing.assert_close(p.detach(), before[id(p)] + update[id(p)], rtol=0, atol=1e-12)


def test_a_loss_that_does_not_reach_a_parameter_leaves_it_unmoved_by_adam():
    gru, heads, inputs, initial = _shared_gru_and_two_heads()
    outputs, tape = taped_gru_forward(gru, inputs, initial)
    taped_pass = TapedGRUPass(outputs.requires_grad_(True), tape)
    head_only = heads[0](th.randn(2, 5, dtype=th.float64)).sum()  # reads no GRU output
    optimizer = th.optim.Adam([*heads[0].parameters(), *gru.parameters()], lr=0.1)
    weights = [p.detach().clone() for p in gru.parameters()]
    step_on_own_losses([OptimizerStep(head_only, optimizer, None)], gru, taped_pass)
    assert all(p.grad is None for p in gru.parameters())  # None, as autograd gives, not zeros
    assert all(th.equal(p, w) for p, w in zip(gru.parameters(), weights))
    assert all(p.grad is not None for p in heads[0].parameters())


def test_a_frozen_parameter_gets_no_gradient_and_no_step():
    gru, heads, inputs, initial = _shared_gru_and_two_heads()
    optimizer = th.optim.SGD([*heads[0].parameters(), *gru.parameters()], lr=0.1)
    gru.weight_hh_l0.requires_grad_(False)  # frozen after the optimiser was built
    frozen = gru.weight_hh_l0.detach().clone()
    outputs, _ = gru(inputs, initial.unsqueeze(0))
    step_on_own_losses([OptimizerStep(_losses(outputs, heads)[0], optimizer, None)])
    assert gru.weight_hh_l0.grad is None and th.equal(gru.weight_hh_l0, frozen)


def test_backward_and_step_is_sb3s_step():
    th.manual_seed(0)
    layer, x = th.nn.Linear(3, 2).double(), th.randn(8, 3, dtype=th.float64)
    twin = th.nn.Linear(3, 2).double()
    twin.load_state_dict(layer.state_dict())
    optimizer, twin_optimizer = th.optim.Adam(layer.parameters(), lr=0.1), th.optim.Adam(twin.parameters(), lr=0.1)
    for p in layer.parameters():
        p.grad = th.ones_like(p)  # a stale gradient: zeroed first
    norm = backward_and_step(OptimizerStep((layer(x) ** 2).sum(), optimizer, 0.5))
    # SB3's PPO: zero_grad, backward, clip_grad_norm_, step.
    twin_optimizer.zero_grad()
    (twin(x) ** 2).sum().backward()
    twin_norm = th.nn.utils.clip_grad_norm_(twin.parameters(), 0.5)
    twin_optimizer.step()
    assert norm == twin_norm
    assert all(th.equal(a, b) for a, b in zip(layer.parameters(), twin.parameters()))


def test_clip_and_step_without_a_bound_only_measures_the_norm():
    layer = th.nn.Linear(3, 2).double()
    for p in layer.parameters():
        p.grad = th.full_like(p, 3.0)
    grads = [p.grad.clone() for p in layer.parameters()]
    optimizer = th.optim.SGD(layer.parameters(), lr=0.0)
    norm = clip_and_step(optimizer, None)
    assert float(norm) == pytest.approx(3.0 * 8**0.5)
    assert all(th.equal(p.grad, g) for p, g in zip(layer.parameters(), grads))  # scaled by exactly 1


def test_a_saved_optimizer_state_fits_only_with_its_groups_sizes_and_its_parameters_shapes():
    def adam_state(*shapes):
        parameters = [th.nn.Parameter(th.zeros(shape)) for shape in shapes]
        optimizer = th.optim.Adam(parameters)
        sum(p.sum() for p in parameters).backward()
        optimizer.step()  # Adam's moments now exist, one per parameter, of its shape
        return optimizer

    saved = adam_state((3, 2), (4,)).state_dict()
    assert optimizer_state_fits(saved, adam_state((3, 2), (4,)))
    assert optimizer_state_fits(saved, th.optim.Adam([th.nn.Parameter(th.zeros(3, 2)), th.nn.Parameter(th.zeros(4))]))
    # As many parameters, other shapes: torch's load_state_dict takes it and the first step fails.
    other_shapes = adam_state((2, 3), (4,))
    assert not optimizer_state_fits(saved, other_shapes)
    other_shapes.load_state_dict(saved)
    with pytest.raises(RuntimeError):
        sum(p.sum() for group in other_shapes.param_groups for p in group["params"]).backward()
        other_shapes.step()
    assert not optimizer_state_fits(saved, adam_state((3, 2)))  # a group of another size
