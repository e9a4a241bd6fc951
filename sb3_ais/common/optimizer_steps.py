"""
Optimiser steps on losses: SB3's step (backward, clip, step), and several optimisers each stepping the gradient of its
own loss (with ``detach_ais=False`` PPO's steps the GRU on ``L_PPO + ais_coef * L_AIS``, the AIS's the predictors).

Each optimiser's gradient is computed at the same parameters, before any of them steps: the losses share one GRU pass,
and the coupled ``L_PPO + ais_coef * L_AIS`` reaches the GRU through the predictors, which the AIS optimiser steps.
Where the losses' GRU pass was taped (``sb3_ais.common.gru_gradients``), autograd stops at the GRU's outputs and one
backward recurrence gives every loss's gradient of the GRU's weights. Nothing here holds state: the optimisers and
losses are the caller's. Also whether a saved optimiser state fits an optimiser (loading a save).
"""

from typing import NamedTuple

import torch as th
from torch import nn

from sb3_ais.common.gru_gradients import TapedGRUPass, gru_weight_gradients


class OptimizerStep(NamedTuple):
    """
    One optimiser's step on the gradient of one loss.

    :param loss: the loss whose gradient the optimiser steps
    :param optimizer: the optimiser (it steps the parameters of its ``param_groups``)
    :param max_grad_norm: clip the gradient of the optimiser's parameters to this norm (None: no clipping)
    """

    loss: th.Tensor
    optimizer: th.optim.Optimizer
    max_grad_norm: float | None


def clip_and_step(optimizer: th.optim.Optimizer, max_grad_norm: float | None) -> th.Tensor:
    """
    Clip the gradient of the optimiser's parameters (their ``.grad``) and step.

    :param optimizer: the optimiser
    :param max_grad_norm: the bound of the gradient's norm (None: no clipping; the infinite bound scales by exactly 1,
        so only the norm is computed)
    :return: the gradient's norm before clipping
    """
    parameters = [p for group in optimizer.param_groups for p in group["params"]]
    norm = th.nn.utils.clip_grad_norm_(parameters, float("inf") if max_grad_norm is None else max_grad_norm)
    optimizer.step()
    return norm.detach()


def backward_and_step(step: OptimizerStep) -> th.Tensor:
    """
    SB3's step: zero the gradients, backpropagate the loss, clip, step.

    :param step: the loss and its optimiser
    :return: the gradient's norm before clipping
    """
    step.optimizer.zero_grad()
    step.loss.backward()
    return clip_and_step(step.optimizer, step.max_grad_norm)


def own_loss_gradients(
    losses: list[th.Tensor],
    parameter_lists: list[list[nn.Parameter]],
    gru: nn.GRU | None = None,
    taped_pass: TapedGRUPass | None = None,
) -> list[list[th.Tensor | None]]:
    """
    Per loss, its gradient of its own parameters: autograd's (one backward pass per loss), or with a taped GRU pass
    autograd's down to the GRU's outputs and one backward recurrence for all losses' gradients of the GRU's weights.
    A parameter the loss does not reach gets None (as autograd gives it), not zeros: Adam would move it on a zero.

    :param losses: the losses
    :param parameter_lists: per loss, the parameters to differentiate it by
    :param gru: the GRU of the taped pass (needed with ``taped_pass``)
    :param taped_pass: the losses' GRU pass, kept without an autograd graph (None: autograd all the way)
    :return: per loss, one gradient (or None) per parameter
    """
    if taped_pass is None:
        return [
            list(th.autograd.grad(loss, parameters, retain_graph=i + 1 < len(losses), allow_unused=True))
            for i, (loss, parameters) in enumerate(zip(losses, parameter_lists))
        ]
    if gru is None:
        raise ValueError("a taped pass needs the GRU it was taped with")
    gru_weights = list(gru.parameters())
    head_gradients, output_gradients = [], []
    for i, (loss, parameters) in enumerate(zip(losses, parameter_lists)):
        heads = [p for p in parameters if not any(p is w for w in gru_weights)]
        # A loss whose parameters hold no GRU weight (the coupled mode's predictors) needs no backward recurrence.
        reaches_gru = len(heads) < len(parameters)
        wanted = [*heads, taped_pass.outputs] if reaches_gru else heads
        grads = list(th.autograd.grad(loss, wanted, retain_graph=i + 1 < len(losses), allow_unused=True))
        output_grad = grads.pop() if reaches_gru else None
        head_gradients.append(dict(zip(map(id, heads), grads)))
        output_gradients.append(output_grad)
    reached = [grad for grad in output_gradients if grad is not None]
    weight_gradients = iter(gru_weight_gradients(gru, taped_pass.tape, reached) if reached else [])
    gradients = []
    for parameters, heads, output_grad in zip(parameter_lists, head_gradients, output_gradients):
        weights = [None] * len(gru_weights) if output_grad is None else next(weight_gradients)
        by_weight = dict(zip(map(id, gru_weights), weights))
        gradients.append([by_weight[id(p)] if id(p) in by_weight else heads[id(p)] for p in parameters])
    return gradients


def step_on_own_losses(
    steps: list[OptimizerStep], gru: nn.GRU | None = None, taped_pass: TapedGRUPass | None = None
) -> list[th.Tensor]:
    """
    Step each optimiser on the gradient of its own loss, all gradients taken before the first step (a step changes in
    place parameters that another loss's graph reads: the coupled ``L_PPO + ais_coef * L_AIS`` reaches the GRU through
    the predictors). A parameter several optimisers held would get each one's step, all computed at the same
    parameters; AISPPO's two hold disjoint parameters (``AISActorCriticPolicy.ppo_parameters`` and
    ``ais_parameters``), so each of its parameters gets one step. Parameters frozen after the optimisers were built
    (``requires_grad=False``) get no gradient, as in SB3's PPO.

    :param steps: the losses and their optimisers
    :param gru: the GRU of the taped pass (needed with ``taped_pass``)
    :param taped_pass: the losses' GRU pass if it was taped (None: autograd's graph)
    :return: per step, its gradient's norm before clipping
    """
    parameter_lists = [[p for group in s.optimizer.param_groups for p in group["params"] if p.requires_grad] for s in steps]
    gradients = own_loss_gradients([s.loss for s in steps], parameter_lists, gru, taped_pass)
    norms = []
    for step, parameters, grads in zip(steps, parameter_lists, gradients):
        step.optimizer.zero_grad()  # as SB3: a parameter frozen since (requires_grad=False) keeps no stale gradient
        for parameter, grad in zip(parameters, grads):
            parameter.grad = grad
        norms.append(clip_and_step(step.optimizer, step.max_grad_norm))
    return norms


def optimizer_state_fits(saved: dict, optimizer: th.optim.Optimizer) -> bool:
    """
    Whether a saved optimiser state can be loaded into ``optimizer``: torch checks only that the parameter groups have
    as many parameters, so a state whose per-parameter tensors (Adam's moments) have other shapes would load and fail
    at the first step. A saved state is taken to fit if its groups have the current sizes and each of its
    per-parameter tensors that is not a scalar has its parameter's shape.

    :param saved: a state dict of an optimiser (``optimizer.state_dict()`` as saved)
    :param optimizer: the optimiser it would be loaded into
    :return: whether it fits
    """
    current = [p for group in optimizer.param_groups for p in group["params"]]
    sizes = [len(group["params"]) for group in saved["param_groups"]]
    if sizes != [len(group["params"]) for group in optimizer.param_groups]:
        return False
    saved_ids = [index for group in saved["param_groups"] for index in group["params"]]
    for index, parameter in zip(saved_ids, current):
        for value in saved["state"].get(index, {}).values():
            if isinstance(value, th.Tensor) and value.dim() > 0 and value.shape != parameter.shape:
                return False
    return True
