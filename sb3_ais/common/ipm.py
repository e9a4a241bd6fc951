"""
Transition losses d(P̂, s_{t+1})² for the AIS loss, one small pure function per IPM choice.

Every loss function (``energy_mmd_surrogate``, ``energy_mmd_squared``, ``kernel_mmd_squared``, ``gaussian_nll``,
``gaussian_mixture_nll``) takes the parameters of the predicted next-state distribution P̂(· | z_t, a_t) (or samples
of it) and the observed next state x = s_{t+1} (one sample of the true P(· | s_t, a_t)) and returns one loss value
per step (shape ``(batch,)``); the caller averages. ``transition_loss`` picks the one of an IPM's name. The kernels
(``gaussian_kernel``, ``laplace_kernel``), ``median_heuristic_bandwidth`` and ``kernel_bandwidth`` are helpers of the
kernel MMD that take points instead. Notation follows the paper's "Algorithmic Details" section.
"""

from collections.abc import Callable

import torch as th

IPM_NAMES = ("mmd_energy", "mmd_gaussian", "mmd_laplace", "kl_gaussian", "kl_mixture")

# What each IPM needs from the next-state head: only a mean, a diagonal Gaussian, or a Gaussian mixture.
TRANSITION_HEAD_FOR_IPM = {
    "mmd_energy": "mean",
    "mmd_gaussian": "gaussian",
    "mmd_laplace": "gaussian",
    "kl_gaussian": "gaussian",
    "kl_mixture": "mixture",
}


def energy_mmd_surrogate(mean: th.Tensor, next_state: th.Tensor) -> th.Tensor:
    """
    MMD² surrogate for the energy-distance kernel (p = 2), the paper's default:

    ``loss = (m - 2 x)ᵀ m``,

    where m is the mean of P̂. Since ``(m - 2x)ᵀ m = ‖m - x‖² - ‖x‖²`` its gradient with respect to m equals that of
    ``‖m - x‖²``, and it is an unbiased estimate of ∇ MMD²(P, P̂) (Proposition "prop-imp2" of the paper).

    Training does not call it (AISPPO minimises ``energy_mmd_squared``): it is the paper's form, kept as the
    reference that ``tests/test_ipm.py`` checks ``energy_mmd_squared`` against (this plus ``‖x‖²``, so the same
    gradient).

    :param mean: predicted next-state mean m, shape ``(batch, dim)``
    :param next_state: observed next state x, shape ``(batch, dim)``
    :return: per-step surrogate, shape ``(batch,)``
    """
    return ((mean - 2.0 * next_state) * mean).sum(dim=-1)


def energy_mmd_squared(mean: th.Tensor, next_state: th.Tensor) -> th.Tensor:
    """
    The energy-distance MMD loss as AISPPO minimises and logs it: ``‖m - x‖²``.

    It equals the paper's surrogate ``(m - 2 x)ᵀ m`` (``energy_mmd_surrogate``) plus ``‖x‖²``, which does not depend
    on the parameters: the gradient is the same, and the value is a squared distance (zero for a perfect predictor)
    instead of a number that goes negative.

    :param mean: predicted next-state mean m, shape ``(batch, dim)``
    :param next_state: observed next state x, shape ``(batch, dim)``
    :return: per-step squared distance, shape ``(batch,)``
    """
    return ((mean - next_state) ** 2).sum(dim=-1)


def median_heuristic_bandwidth(points: th.Tensor, max_points: int = 256) -> float:
    """
    Kernel bandwidth by the median heuristic (Gretton et al., "A kernel two-sample test", 2012):
    ``σ = median_{i<j} ‖x_i - x_j‖`` over (up to ``max_points`` of) the given points.

    A fixed σ = 1 on raw MuJoCo observations (‖x - y‖² of order 10) makes Gaussian kernel values of order 1e-3,
    a nearly flat kernel; the median puts the typical distance at the kernel's scale whatever the units.

    :param points: points, shape ``(n, dim)``, n >= 2 (e.g. a minibatch's next-state targets)
    :param max_points: use the first ``max_points`` points only (the cost is quadratic)
    :return: σ > 0 (1.0 if all points coincide)
    """
    if points.shape[0] < 2:
        raise ValueError(f"the median heuristic needs at least 2 points, got {points.shape[0]}")
    with th.no_grad():
        subset = points[:max_points].reshape(min(points.shape[0], max_points), -1).float()
        distances = th.pdist(subset)
        median = float(distances.median()) if distances.numel() else 0.0
    return median if median > 0 else 1.0


def kernel_bandwidth(bandwidth: float | str, points: th.Tensor) -> float:
    """
    The bandwidth of the Gaussian and Laplace kernels for a set of next-state targets.

    :param bandwidth: σ > 0, or ``"median"`` (AISPPO's ``ais_kernel_bandwidth``)
    :param points: the targets, shape ``(n, dim)``
    :return: ``bandwidth``; for ``"median"`` the median heuristic of ``points``, or 1.0 for a single point (no
        distance to take the median of)
    """
    if bandwidth != "median":
        return float(bandwidth)
    return median_heuristic_bandwidth(points) if points.shape[0] > 1 else 1.0


def gaussian_kernel(x: th.Tensor, y: th.Tensor, bandwidth: float) -> th.Tensor:
    """
    Gaussian (RBF) kernel ``k(x, y) = exp(-‖x - y‖² / (2 σ²))`` on the last dimension, broadcasting the rest.

    :param x: first points, shape ``(..., dim)``
    :param y: second points, shape ``(..., dim)``
    :param bandwidth: σ > 0
    :return: kernel values, shape ``(...)``
    """
    return th.exp(-((x - y) ** 2).sum(dim=-1) / (2.0 * bandwidth**2))


def laplace_kernel(x: th.Tensor, y: th.Tensor, bandwidth: float) -> th.Tensor:
    """
    Laplace kernel ``k(x, y) = exp(-‖x - y‖₂ / σ)`` on the last dimension, broadcasting the rest.

    A small constant inside the square root keeps the gradient finite where x = y.

    :param x: first points, shape ``(..., dim)``
    :param y: second points, shape ``(..., dim)``
    :param bandwidth: σ > 0
    :return: kernel values, shape ``(...)``
    """
    distance = th.sqrt(((x - y) ** 2).sum(dim=-1) + 1e-20)
    return th.exp(-distance / bandwidth)


KERNELS: dict[str, Callable[[th.Tensor, th.Tensor, float], th.Tensor]] = {
    "mmd_gaussian": gaussian_kernel,
    "mmd_laplace": laplace_kernel,
}


def kernel_mmd_squared(
    samples: th.Tensor,
    next_state: th.Tensor,
    kernel: Callable[[th.Tensor, th.Tensor, float], th.Tensor],
    bandwidth: float,
) -> th.Tensor:
    """
    Unbiased estimate of MMD²(P̂, δ_x) from n ≥ 2 samples w_1..w_n of P̂ (drawn with reparameterisation):

    ``MMD² ≈ 1/(n(n-1)) Σ_{i≠j} k(w_i, w_j) - 2/n Σ_i k(w_i, x) + k(x, x)``.

    Averaged over the data, δ_x is a sample of P(· | s, a), so the expectation differs from MMD²(P̂, P) only by
    a term that does not depend on P̂: the gradient is an unbiased estimate of ∇ MMD²(P̂, P).

    :param samples: samples of P̂, shape ``(batch, n_samples, dim)``
    :param next_state: observed next state x, shape ``(batch, dim)``
    :param kernel: kernel function ``k(x, y, bandwidth)``
    :param bandwidth: kernel bandwidth σ > 0
    :return: per-step estimate, shape ``(batch,)``
    """
    n_samples = samples.shape[1]
    if n_samples < 2:
        raise ValueError(f"kernel_mmd_squared needs at least 2 samples of the predicted distribution, got {n_samples}")
    gram = kernel(samples.unsqueeze(2), samples.unsqueeze(1), bandwidth)  # (batch, n, n)
    off_diagonal_sum = gram.sum(dim=(1, 2)) - th.diagonal(gram, dim1=1, dim2=2).sum(dim=1)
    sample_sample = off_diagonal_sum / (n_samples * (n_samples - 1))
    sample_target = kernel(samples, next_state.unsqueeze(1), bandwidth).mean(dim=1)
    target_target = kernel(next_state, next_state, bandwidth)
    return sample_sample - 2.0 * sample_target + target_target


def gaussian_nll(mean: th.Tensor, log_std: th.Tensor, next_state: th.Tensor) -> th.Tensor:
    """
    KL surrogate for the Wasserstein distance with a diagonal-Gaussian P̂: the negative log-likelihood

    ``-log P̂(x) = Σ_d [ (x_d - m_d)² / (2 σ_d²) + log σ_d + ½ log 2π ]``.

    The paper writes the surrogate as "+log P̂"; the quantity to minimise is -log P̂ (cross-entropy of P̂ under P).

    :param mean: predicted mean, shape ``(batch, dim)``
    :param log_std: predicted log standard deviation, shape ``(batch, dim)``
    :param next_state: observed next state x, shape ``(batch, dim)``
    :return: per-step negative log-likelihood, shape ``(batch,)``
    """
    return th.distributions.Normal(mean, log_std.exp()).log_prob(next_state).sum(dim=-1).neg()


def gaussian_mixture_nll(logits: th.Tensor, means: th.Tensor, log_stds: th.Tensor, next_state: th.Tensor) -> th.Tensor:
    """
    KL surrogate for the Wasserstein distance with a mixture of K diagonal Gaussians:

    ``-log P̂(x) = -log Σ_k π_k N(x; m_k, diag σ_k²)``, with ``π = softmax(logits)``.

    :param logits: mixture logits, shape ``(batch, K)``
    :param means: component means, shape ``(batch, K, dim)``
    :param log_stds: component log standard deviations, shape ``(batch, K, dim)``
    :param next_state: observed next state x, shape ``(batch, dim)``
    :return: per-step negative log-likelihood, shape ``(batch,)``
    """
    component_log_prob = th.distributions.Normal(means, log_stds.exp()).log_prob(next_state.unsqueeze(1)).sum(dim=-1)
    return -th.logsumexp(th.log_softmax(logits, dim=-1) + component_log_prob, dim=-1)


def transition_loss(
    distribution: dict[str, th.Tensor],
    next_state: th.Tensor,
    ipm: str,
    bandwidth: float = 1.0,
    n_mmd_samples: int = 8,
) -> th.Tensor:
    """
    Per-step d(P̂, s_{t+1})² (or its surrogate) of the named IPM, the transition term of the AIS loss:
    ``‖m - x‖²`` (``mmd_energy``: the paper's surrogate ``(m - 2x)ᵀ m`` plus ``‖x‖²``), the kernel MMD² estimate
    from ``n_mmd_samples`` reparameterised samples ``w = m + σ ε`` of P̂ (``mmd_gaussian``, ``mmd_laplace``), or
    ``-log P̂(x)`` (``kl_gaussian``, ``kl_mixture``).

    :param distribution: P̂'s parameters: ``{"mean"}`` (energy MMD), ``{"mean", "log_std"}`` (kernel MMD and
        ``kl_gaussian``) or ``{"logits", "means", "log_stds"}`` (``kl_mixture``)
    :param next_state: the observed next-state targets x, shape ``(batch, dim)``
    :param ipm: one of ``IPM_NAMES``
    :param bandwidth: σ of the Gaussian and Laplace kernels
    :param n_mmd_samples: samples of P̂ per step for the kernel MMD estimate
    :return: per-step loss, shape ``(batch,)``
    """
    if ipm == "mmd_energy":
        return energy_mmd_squared(distribution["mean"], next_state)
    if ipm in KERNELS:
        mean, std = distribution["mean"], distribution["log_std"].exp()
        noise = th.randn(mean.shape[0], n_mmd_samples, mean.shape[1], device=mean.device)
        samples = mean.unsqueeze(1) + std.unsqueeze(1) * noise
        return kernel_mmd_squared(samples, next_state, KERNELS[ipm], bandwidth)
    if ipm == "kl_gaussian":
        return gaussian_nll(distribution["mean"], distribution["log_std"], next_state)
    if ipm == "kl_mixture":
        return gaussian_mixture_nll(distribution["logits"], distribution["means"], distribution["log_stds"], next_state)
    raise ValueError(f"Unknown ipm {ipm!r}")
