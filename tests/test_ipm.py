import math

import pytest
import torch as th

from sb3_ais.common.ipm import (
    energy_mmd_squared,
    energy_mmd_surrogate,
    median_heuristic_bandwidth,
    gaussian_kernel,
    gaussian_mixture_nll,
    gaussian_nll,
    kernel_mmd_squared,
    laplace_kernel,
)


def test_energy_surrogate_gradient_equals_squared_distance_gradient():
    th.manual_seed(0)
    mean = th.randn(7, 5, requires_grad=True)
    target = th.randn(7, 5)
    energy_mmd_surrogate(mean, target).sum().backward()
    grad_surrogate = mean.grad.clone()
    mean.grad = None
    ((mean - target) ** 2).sum().backward()
    assert th.allclose(grad_surrogate, mean.grad)


def test_energy_surrogate_value():
    mean = th.tensor([[1.0, 2.0]])
    target = th.tensor([[0.5, -1.0]])
    # (m - 2x)ᵀ m = (1 - 1) * 1 + (2 + 2) * 2 = 8
    assert energy_mmd_surrogate(mean, target).item() == pytest.approx(8.0)


def test_energy_squared_distance_is_the_surrogate_plus_a_constant_and_never_negative():
    th.manual_seed(0)
    mean, target = th.randn(6, 4), th.randn(6, 4) * 3
    squared = energy_mmd_squared(mean, target)
    assert th.allclose(squared, energy_mmd_surrogate(mean, target) + (target**2).sum(dim=1), atol=1e-5)
    assert (squared >= 0).all() and (energy_mmd_surrogate(mean, target) < 0).any()
    assert energy_mmd_squared(target, target).abs().max() == 0


def test_median_heuristic_is_the_median_pairwise_distance_and_scales_with_the_data():
    points = th.tensor([[0.0, 0.0], [3.0, 0.0], [0.0, 4.0]])  # distances 3, 4, 5
    assert median_heuristic_bandwidth(points) == pytest.approx(4.0)
    th.manual_seed(0)
    cloud = th.randn(50, 3)
    assert median_heuristic_bandwidth(10 * cloud) == pytest.approx(10 * median_heuristic_bandwidth(cloud), rel=1e-5)
    # With the median bandwidth the kernel MMD no longer depends on the data's units.
    samples, target = th.randn(5, 4, 3), th.randn(5, 3)
    mmd = [
        kernel_mmd_squared(k * samples, k * target, gaussian_kernel, median_heuristic_bandwidth(k * target))
        for k in (1.0, 100.0)
    ]
    assert th.allclose(mmd[0], mmd[1], atol=1e-5)
    with pytest.raises(ValueError, match="at least 2 points"):
        median_heuristic_bandwidth(th.zeros(1, 3))


def _brute_force_mmd(samples, target, kernel):
    n = len(samples)
    pair_sum = sum(kernel(samples[i], samples[j]) for i in range(n) for j in range(n) if i != j)
    cross = sum(kernel(samples[i], target) for i in range(n))
    return pair_sum / (n * (n - 1)) - 2 * cross / n + kernel(target, target)


@pytest.mark.parametrize("name", ["gaussian", "laplace"])
def test_kernel_mmd_equals_brute_force_double_sum(name):
    th.manual_seed(1)
    bandwidth = 0.7
    samples = th.randn(3, 6, 4, dtype=th.float64)
    target = th.randn(3, 4, dtype=th.float64)
    if name == "gaussian":
        kernel_fn = gaussian_kernel

        def k(x, y):
            return math.exp(-float(((x - y) ** 2).sum()) / (2 * bandwidth**2))

    else:
        kernel_fn = laplace_kernel

        def k(x, y):
            return math.exp(-math.sqrt(float(((x - y) ** 2).sum())) / bandwidth)

    estimate = kernel_mmd_squared(samples, target, kernel_fn, bandwidth)
    for b in range(3):
        assert estimate[b].item() == pytest.approx(_brute_force_mmd(samples[b], target[b], k), rel=1e-6, abs=1e-9)


def test_kernel_mmd_estimate_averages_to_the_true_mmd_plus_a_model_free_constant():
    # Averaged over x ~ P, the estimate of MMD²(P̂, δ_x) is MMD²(P̂, P) + (1 - E k(X, X')), X, X' ~ P: the constant
    # does not depend on P̂, so the gradient is unbiased. In 1-D with P = N(0, 1), σ = 1, Gaussian kernel:
    # E k(X, X') = 1/sqrt(3); for P̂ = N(μ, 1), E k(W, X) = exp(-μ²/6)/sqrt(3) and MMD² = 2 (E k(X, X') - E k(W, X)).
    th.manual_seed(2)
    x = th.randn(40000, 1)
    constant = 1 - 1 / math.sqrt(3)
    for shift in (0.0, 1.5):
        samples = th.randn(40000, 16, 1) + shift
        true_mmd = 2 * (1 - math.exp(-(shift**2) / 6)) / math.sqrt(3)
        estimate = kernel_mmd_squared(samples, x, gaussian_kernel, 1.0).mean().item()
        assert estimate == pytest.approx(true_mmd + constant, abs=0.01), shift


def test_kernel_mmd_needs_two_samples():
    with pytest.raises(ValueError, match="at least 2 samples"):
        kernel_mmd_squared(th.zeros(2, 1, 3), th.zeros(2, 3), gaussian_kernel, 1.0)


def test_gaussian_nll_matches_formula():
    mean = th.tensor([[0.0, 1.0]])
    log_std = th.tensor([[0.0, math.log(2.0)]])
    x = th.tensor([[1.0, 0.0]])
    expected = 0.5 * 1.0 + 0.5 * math.log(2 * math.pi) + (1.0 / (2 * 4.0) + math.log(2.0) + 0.5 * math.log(2 * math.pi))
    assert gaussian_nll(mean, log_std, x).item() == pytest.approx(expected, rel=1e-6)


def test_mixture_nll_with_one_component_equals_gaussian_nll():
    th.manual_seed(3)
    mean, log_std, x = th.randn(5, 3), 0.3 * th.randn(5, 3), th.randn(5, 3)
    single = gaussian_mixture_nll(th.zeros(5, 1), mean.unsqueeze(1), log_std.unsqueeze(1), x)
    assert th.allclose(single, gaussian_nll(mean, log_std, x), atol=1e-6)


def test_mixture_nll_matches_brute_force():
    th.manual_seed(4)
    logits, means, log_stds, x = th.randn(4, 3), th.randn(4, 3, 2), 0.2 * th.randn(4, 3, 2), th.randn(4, 2)
    weights = th.softmax(logits, dim=-1)
    for b in range(4):
        density = sum(
            weights[b, k] * th.exp(-gaussian_nll(means[b, k : k + 1], log_stds[b, k : k + 1], x[b : b + 1]))[0]
            for k in range(3)
        )
        assert gaussian_mixture_nll(logits, means, log_stds, x)[b].item() == pytest.approx(-math.log(density.item()), rel=1e-5)
