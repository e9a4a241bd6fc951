"""
The GRU's weight gradients for several losses from one backward recurrence.

Several losses' gradients of the GRU (``sb3_ais.common.optimizer_steps``; until issue 49 ``detach_ais=False`` stepped
PPO's and the AIS loss's separately, now one gradient of ``L_PPO + ais_coef * L_AIS``) would take autograd one
backward pass through the GRU per loss. On the memory entries' shapes (8 sequences of 32 steps, 128 units) the GRU's
work is dominated by the per-step overhead of small operations, so one recurrence over several losses' output
gradients stacked along the batch costs little more than one over a single loss (``benchmarks/gru_backward_probe.py``).
Where one loss trains the GRU (GRU-PPO, the coupled AIS, the detached AIS) the same recurrence, with fewer operations
per step than autograd's, gives that loss's gradient in less time too.
This module runs nn.GRU's equations forward without an autograd graph, keeping what the backward recurrence needs (a
"tape"), and then that recurrence:

    r_t = σ(W_ir x_t + b_ir + W_hr h_{t-1} + b_hr),   u_t = σ(W_iz x_t + b_iz + W_hz h_{t-1} + b_hz)
    n_t = tanh(W_in x_t + b_in + r_t ⊙ (W_hn h_{t-1} + b_hn)),   h_t = (1 - u_t) ⊙ n_t + u_t ⊙ h_{t-1}
"""

from typing import NamedTuple

import torch as th
from torch import nn


class GRUTape(NamedTuple):
    """
    What one forward pass of a single-layer GRU keeps for its backward recurrence (time-major).

    :param inputs: x_t of every step, shape ``(length * batch, input_size)``
    :param hidden: h_0 .. h_L, shape ``(length + 1, batch, hidden_size)``
    :param gates: r_t, u_t and n_t of every step side by side, shape ``(length, batch, 3 * hidden_size)``
    :param hidden_gates: W_hh h_{t-1} + b_hh of every step (its last third, W_hn h_{t-1} + b_hn, is what the backward
        recurrence needs), shape ``(length, batch, 3 * hidden_size)``
    """

    inputs: th.Tensor
    hidden: th.Tensor
    gates: th.Tensor
    hidden_gates: th.Tensor


class TapedGRUPass(NamedTuple):
    """
    A minibatch's GRU pass without an autograd graph.

    :param outputs: the GRU's outputs z_t, a leaf that requires grad (the losses' gradients with respect to it feed
        ``gru_weight_gradients``), shape ``(n_sequences, length, hidden_size)``
    :param tape: what the backward recurrence needs (``taped_gru_forward``'s tape)
    """

    outputs: th.Tensor
    tape: GRUTape


def gru_supports_taped_gradients(gru: nn.GRU) -> bool:
    """
    Whether the taped pass and its backward recurrence apply to a GRU.

    :param gru: the GRU to check
    :return: whether ``taped_gru_forward`` computes this GRU's equations (one layer, one direction, biases,
        ``batch_first``, no projection)
    """
    return gru.num_layers == 1 and not gru.bidirectional and gru.bias and gru.batch_first and gru.proj_size == 0


def taped_gru_forward(gru: nn.GRU, inputs: th.Tensor, initial_hidden: th.Tensor) -> tuple[th.Tensor, GRUTape]:
    """
    The GRU's outputs over a batch of sequences, without an autograd graph, and the tape of the pass.

    :param gru: a GRU that ``gru_supports_taped_gradients``
    :param inputs: ``(batch, length, input_size)``; no gradient flows back into them
    :param initial_hidden: h_0, ``(batch, hidden_size)``
    :return: ``(outputs, tape)``, outputs h_1 .. h_L of shape ``(batch, length, hidden_size)``
    """
    batch, length, _ = inputs.shape
    size = gru.hidden_size
    with th.no_grad():
        steps = inputs.transpose(0, 1).reshape(length * batch, -1)
        input_gates = th.addmm(gru.bias_ih_l0, steps, gru.weight_ih_l0.t()).reshape(length, batch, 3 * size)
        weight_hh = gru.weight_hh_l0.t()
        hidden = inputs.new_empty(length + 1, batch, size)
        gates = inputs.new_empty(length, batch, 3 * size)
        hidden_gates = inputs.new_empty(length, batch, 3 * size)
        hidden[0] = initial_hidden
        # Per-step views of the gates' blocks made once (on these small shapes a view costs about what a product does).
        hidden_steps = hidden.unbind(0)
        input_gates_ru, input_gates_n = input_gates[..., : 2 * size].unbind(0), input_gates[..., 2 * size :].unbind(0)
        hidden_all, hidden_ru = hidden_gates.unbind(0), hidden_gates[..., : 2 * size].unbind(0)
        hidden_n = hidden_gates[..., 2 * size :].unbind(0)
        gates_ru, gates_r = gates[..., : 2 * size].unbind(0), gates[..., :size].unbind(0)
        gates_u, gates_n = gates[..., size : 2 * size].unbind(0), gates[..., 2 * size :].unbind(0)
        for t in range(length):
            th.addmm(gru.bias_hh_l0, hidden_steps[t], weight_hh, out=hidden_all[t])
            th.sigmoid(input_gates_ru[t] + hidden_ru[t], out=gates_ru[t])
            th.tanh(th.addcmul(input_gates_n[t], gates_r[t], hidden_n[t]), out=gates_n[t])
            th.lerp(gates_n[t], hidden_steps[t], gates_u[t], out=hidden_steps[t + 1])
    return hidden[1:].transpose(0, 1), GRUTape(steps, hidden, gates, hidden_gates)


def gru_weight_gradients(gru: nn.GRU, tape: GRUTape, output_gradients: list[th.Tensor]) -> list[list[th.Tensor]]:
    """
    The gradients of ``weight_ih_l0, weight_hh_l0, bias_ih_l0, bias_hh_l0`` for each loss, from one backward
    recurrence over all losses' output gradients at once (each loss's gradient is what autograd would give it alone).

    With g_t = ∂L/∂h_t (the output's gradient plus what flows back from step t + 1), the pre-activations' gradients are
    ∂n̄_t = g_t ⊙ (1 - u_t) ⊙ (1 - n_t²), ∂r̄_t = ∂n̄_t ⊙ (W_hn h_{t-1} + b_hn) ⊙ r_t ⊙ (1 - r_t),
    ∂ū_t = g_t ⊙ (h_{t-1} - n_t) ⊙ u_t ⊙ (1 - u_t), and ∂(W_hn h_{t-1} + b_hn) = ∂n̄_t ⊙ r_t; then
    g_{t-1} += g_t ⊙ u_t + ∂r̄_t W_hr + ∂ū_t W_hz + (∂n̄_t ⊙ r_t) W_hn. The factors that do not depend on g are
    computed for every step at once, so the recurrence itself is three operations per step: a sum, one product with
    the five stacked factors, and one matrix product for the three hidden-side blocks.

    :param gru: the GRU the tape was recorded with (its weights unchanged since)
    :param tape: ``taped_gru_forward``'s tape
    :param output_gradients: per loss, ∂loss/∂h_1 .. h_L, each ``(batch, length, hidden_size)``
    :return: per loss, the four gradients in ``gru.parameters()`` order
    """
    length, batch, size = tape.gates.shape[0], tape.gates.shape[1], gru.hidden_size
    n_losses = len(output_gradients)
    rows = n_losses * batch
    with th.no_grad():
        reset, update, candidate = tape.gates.split(size, dim=-1)
        hidden_candidate = tape.hidden_gates[..., 2 * size :]
        candidate_factor = (1 - update) * (1 - candidate * candidate)
        # Per step, what g_t is multiplied by, in five blocks: ∂r̄, ∂ū, ∂n̄ ⊙ r (the hidden side's three gradients, in
        # W_hh's row order), ∂n̄ (the input side's third) and g_t ⊙ u_t (the part of g_{t-1} that skips the gates).
        factors = th.stack(
            [
                candidate_factor * hidden_candidate * reset * (1 - reset),
                (tape.hidden[:-1] - candidate) * update * (1 - update),
                candidate_factor * reset,
                candidate_factor,
                update,
            ],
            dim=2,
        )  # (length, batch, 5, size)
        # (length, losses * batch, size): the recurrence carries every loss's gradient side by side.
        outputs = th.stack(output_gradients).permute(2, 0, 1, 3).reshape(length, rows, size)
        gate_grads = outputs.new_empty(length, n_losses, batch, 5, size)
        # Per-step views made once (on these small shapes making a view costs about as much as a product).
        step_outputs, step_factors, step_grads = outputs.unbind(0), factors.unbind(0), gate_grads.unbind(0)
        skipping = gate_grads[:, :, :, 4].reshape(length, rows, size).unbind(0)
        through_gates = gate_grads[:, :, :, :3].reshape(length, rows, 3 * size).unbind(0)
        weight_hh = gru.weight_hh_l0.detach()
        grad_hidden = th.zeros_like(step_outputs[0])
        for t in range(length - 1, -1, -1):
            grad_hidden = grad_hidden + step_outputs[t]
            th.mul(grad_hidden.view(n_losses, batch, 1, size), step_factors[t], out=step_grads[t])
            # g_{t-1} = g_t ⊙ u_t + [∂r̄, ∂ū, ∂n̄ ⊙ r] W_hh: one product for the three blocks (views, no copies).
            grad_hidden = th.addmm(skipping[t], through_gates[t], weight_hh)
        hidden_rows = tape.hidden[:-1].reshape(length * batch, size)
        gradients = []
        for loss in range(n_losses):
            per_step = gate_grads[:, loss]  # (length, batch, 5, size)
            input_grads = per_step[:, :, [0, 1, 3]].reshape(length * batch, 3 * size)
            hidden_grads = per_step[:, :, :3].reshape(length * batch, 3 * size)
            gradients.append(
                [input_grads.t() @ tape.inputs, hidden_grads.t() @ hidden_rows, input_grads.sum(0), hidden_grads.sum(0)]
            )
    return gradients
