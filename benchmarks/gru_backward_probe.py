"""
Can one backward pass give the two gradients of the GRU that the memory default steps (PPO's and the AIS loss's, each
with its own optimiser), faster than autograd's two passes? A micro-benchmark of three ways on nn.GRU's shapes of the
POPGym entry (8 sequences of 32 steps, 128 units), one torch thread, repeats interleaved, median and min ms of one
forward pass and the backward pass(es) for two cotangents:

- ``autograd``: nn.GRU, then ``torch.autograd.grad`` once per cotangent (what AISPPO does);
- ``stacked``: a hand-written BPTT running the two cotangents stacked along the batch, each copy of the weights getting
  its own gradient (checked against autograd in float64 first);
- ``double-width``: one nn.GRU of twice the width and input, what the two copies side by side in block-diagonal
  weights would cost (dense weights here: the values do not change the time of its products).

    python benchmarks/gru_backward_probe.py --repeats 20

The outcome is in docs/performance.md ("The memory entries").
"""

import argparse
import statistics
import time

import torch as th


def gru_backward_stacked(
    inputs: th.Tensor, initial_hidden: th.Tensor, weights: list[th.Tensor], cotangents: list[th.Tensor]
) -> list[list[th.Tensor]]:
    """
    The GRU's forward pass (nn.GRU's equations), then one BPTT recurrence over every cotangent at once.

    :param inputs: ``(batch, length, input_size)``
    :param initial_hidden: ``(batch, hidden_size)``
    :param weights: nn.GRU's ``weight_ih_l0, weight_hh_l0, bias_ih_l0, bias_hh_l0``
    :param cotangents: gradients of the losses with respect to the outputs, each ``(batch, length, hidden_size)``
    :return: per cotangent, the gradients of the four weights
    """
    weight_ih, weight_hh, bias_ih, bias_hh = weights
    batch, length, _ = inputs.shape
    size = initial_hidden.shape[-1]
    with th.no_grad():
        steps = inputs.transpose(0, 1).reshape(length * batch, -1)
        input_gates = th.addmm(bias_ih, steps, weight_ih.t()).reshape(length, batch, -1)
        hidden = inputs.new_empty(length + 1, batch, size)
        saved = inputs.new_empty(length, 4, batch, size)  # reset, update, candidate, W_hn h + b_hn
        hidden[0] = initial_hidden
        for t in range(length):
            input_r, input_u, input_n = input_gates[t].chunk(3, dim=1)
            hidden_r, hidden_u, hidden_n = th.addmm(bias_hh, hidden[t], weight_hh.t()).chunk(3, dim=1)
            reset, update = th.sigmoid(input_r + hidden_r), th.sigmoid(input_u + hidden_u)
            candidate = th.tanh(th.addcmul(input_n, reset, hidden_n))
            th.lerp(candidate, hidden[t], update, out=hidden[t + 1])
            saved[t, 0], saved[t, 1], saved[t, 2], saved[t, 3] = reset, update, candidate, hidden_n
        output_grads = th.stack(cotangents, dim=1).transpose(0, 2).contiguous()  # (length, copies, batch, size)
        input_gate_grads = output_grads.new_empty(length, len(cotangents), batch, 3 * size)
        hidden_gate_grads = th.empty_like(input_gate_grads)
        grad_hidden = th.zeros_like(output_grads[0])
        for t in range(length - 1, -1, -1):
            grad_hidden = grad_hidden + output_grads[t]
            r, u, n, hidden_n = saved[t]
            grad_n = grad_hidden * (1 - u) * (1 - n * n)
            gates, hidden_gates = input_gate_grads[t], hidden_gate_grads[t]
            gates[..., :size] = grad_n * hidden_n * r * (1 - r)
            gates[..., size : 2 * size] = grad_hidden * (hidden[t] - n) * u * (1 - u)
            gates[..., 2 * size :] = grad_n
            hidden_gates[..., : 2 * size] = gates[..., : 2 * size]
            hidden_gates[..., 2 * size :] = grad_n * r
            grad_hidden = grad_hidden * u + hidden_gates @ weight_hh
        hidden_before = hidden[:-1].reshape(length * batch, size)
        result = []
        for copy in range(len(cotangents)):
            input_grads = input_gate_grads[:, copy].reshape(length * batch, -1)
            hidden_grads = hidden_gate_grads[:, copy].reshape(length * batch, -1)
            result.append([input_grads.t() @ steps, hidden_grads.t() @ hidden_before, input_grads.sum(0), hidden_grads.sum(0)])
        return result


def check_stacked() -> float:
    """:return: the largest difference of ``gru_backward_stacked``'s gradients from autograd's (float64, small shapes)"""
    th.manual_seed(0)
    gru = th.nn.GRU(5, 7, batch_first=True).double()
    inputs, initial = th.randn(3, 6, 5, dtype=th.float64), th.randn(3, 7, dtype=th.float64)
    outputs, _ = gru(inputs, initial.unsqueeze(0))
    cotangents = [th.randn_like(outputs), th.randn_like(outputs)]
    weights = list(gru.parameters())
    expected = [th.autograd.grad(outputs, weights, c, retain_graph=True) for c in cotangents]
    got = gru_backward_stacked(inputs, initial, [w.detach() for w in weights], cotangents)
    return max(float((a - b).abs().max()) for e, g in zip(expected, got) for a, b in zip(e, g))


def main() -> None:
    """Check the stacked recurrence, then time the three ways side by side."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=15)
    args = parser.parse_args()
    if args.repeats < 1:
        parser.error(f"--repeats must be >= 1, got {args.repeats}")
    th.set_num_threads(1)
    print(f"stacked BPTT against autograd (float64): largest difference {check_stacked():.1e}")
    input_size, size, length, batch = 30, 128, 32, 8
    gru, wide = th.nn.GRU(input_size, size, batch_first=True), th.nn.GRU(2 * input_size, 2 * size, batch_first=True)
    weights, wide_weights = list(gru.parameters()), list(wide.parameters())
    inputs, initial = th.randn(batch, length, input_size), th.zeros(batch, size)
    cotangents = [th.randn(batch, length, size), th.randn(batch, length, size)]
    wide_inputs, wide_cotangent = inputs.repeat(1, 1, 2), th.cat(cotangents, dim=-1)

    def autograd() -> None:
        outputs, _ = gru(inputs, initial.unsqueeze(0))
        for cotangent in cotangents:
            th.autograd.grad(outputs, weights, cotangent, retain_graph=True)

    def stacked() -> None:
        gru_backward_stacked(inputs, initial, [w.detach() for w in weights], cotangents)

    def double_width() -> None:
        outputs, _ = wide(wide_inputs, th.zeros(1, batch, 2 * size))
        th.autograd.grad(outputs, wide_weights, wide_cotangent)

    ways = {"autograd": autograd, "stacked": stacked, "double-width": double_width}
    times: dict[str, list[float]] = {name: [] for name in ways}
    for _ in range(args.repeats):
        for name, way in ways.items():
            start = time.perf_counter()
            for _ in range(5):
                way()
            times[name].append((time.perf_counter() - start) / 5 * 1e3)
    for name, values in times.items():
        print(f"{name:15s} median {statistics.median(values):5.1f} ms, min {min(values):5.1f} ms")


if __name__ == "__main__":
    main()
