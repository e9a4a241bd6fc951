"""
The approximation bounds of the paper (Theorem "ais-dp" and its corollaries) as plain functions of their inputs.

Each returns an upper bound on Δ = sup_t sup_h |V*(s_t) − V^π_t(h_t)| for the policy π = μ ∘ σ, where μ is greedy for
the AIS dynamic program built from an (ε, δ)-AIS approximator.
"""

import math


def _check(epsilon: float, delta: float, gamma: float) -> None:
    if not epsilon >= 0:
        raise ValueError(f"epsilon must be >= 0, got {epsilon}")
    if not delta >= 0:
        raise ValueError(f"delta must be >= 0, got {delta}")
    if not 0 <= gamma < 1:
        raise ValueError(f"gamma must be in [0, 1), got {gamma}")


def ais_bound(epsilon: float, delta: float, gamma: float, kappa: float) -> float:
    """
    Instance-dependent bound (Theorem): ``Δ ≤ 2 (ε + γ δ κ) / (1 − γ)``,
    with ``κ = sup_{z,a} ρ_F(V̂(f̂(z, ·, a)))`` the Minkowski functional of the IPM at the AIS value function.

    :param epsilon: reward error ε (P1)
    :param delta: transition error δ in the IPM (P2)
    :param gamma: discount factor
    :param kappa: κ_F(V̂, f̂) >= 0 (for TV: half the span of V̂ over next states)
    :return: the bound
    """
    _check(epsilon, delta, gamma)
    if not kappa >= 0:
        raise ValueError(f"kappa must be >= 0, got {kappa}")
    return 2 * (epsilon + gamma * delta * kappa) / (1 - gamma)


def tv_bound(epsilon: float, delta: float, gamma: float, reward_span: float) -> float:
    """
    Total-variation corollary: ``Δ ≤ 2 ε / (1 − γ) + γ δ span(r̂) / (1 − γ)²``.

    :param epsilon: reward error ε
    :param delta: TV distance δ between P̂ and P
    :param gamma: discount factor
    :param reward_span: span(r̂) = max r̂ − min r̂
    :return: the bound
    """
    _check(epsilon, delta, gamma)
    if not reward_span >= 0:
        raise ValueError(f"reward_span must be >= 0, got {reward_span}")
    return 2 * epsilon / (1 - gamma) + gamma * delta * reward_span / (1 - gamma) ** 2


def wasserstein_bound(
    epsilon: float,
    delta: float,
    gamma: float,
    reward_lipschitz: float,
    transition_lipschitz: float,
    update_lipschitz: float,
) -> float:
    """
    Wasserstein corollary: ``Δ ≤ 2 ε / (1 − γ) + 2 γ δ L_r̂ / ((1 − γ)(1 − γ L_f̂ L_P̂))``, valid when γ L_f̂ L_P̂ < 1.

    :param epsilon: reward error ε
    :param delta: Wasserstein distance δ between P̂ and P
    :param gamma: discount factor
    :param reward_lipschitz: L_r̂, Lipschitz constant of r̂
    :param transition_lipschitz: L_P̂, Lipschitz constant of P̂
    :param update_lipschitz: L_f̂, uniform Lipschitz constant of f̂ in the state
    :return: the bound
    """
    _check(epsilon, delta, gamma)
    contraction = gamma * update_lipschitz * transition_lipschitz
    if not contraction < 1:
        raise ValueError(f"the Wasserstein bound needs gamma * L_f * L_P < 1, got {contraction}")
    return 2 * epsilon / (1 - gamma) + 2 * gamma * delta * reward_lipschitz / ((1 - gamma) * (1 - contraction))


def mmd_bound(epsilon: float, delta: float, gamma: float, rkhs_kappa: float) -> float:
    """
    MMD corollary: ``Δ ≤ 2 (ε + γ δ κ_U) / (1 − γ)`` with ``κ_U = sup_{z,a} ‖V̂(f̂(·, z, a))‖_U`` (RKHS norm).

    :param epsilon: reward error ε
    :param delta: MMD δ between P̂ and P
    :param gamma: discount factor
    :param rkhs_kappa: κ_U >= 0
    :return: the bound
    """
    return ais_bound(epsilon, delta, gamma, rkhs_kappa)


def discounted_tail(gamma: float, depth: int, reward_low: float, reward_high: float) -> tuple[float, float]:
    """
    Range of the discounted return after ``depth`` steps: ``γ^depth [r_min, r_max] / (1 − γ)``.

    :param gamma: discount factor
    :param depth: number of steps already counted
    :param reward_low: smallest per-step reward
    :param reward_high: largest per-step reward
    :return: ``(low, high)``
    """
    scale = math.pow(gamma, depth) / (1 - gamma)
    return reward_low * scale, reward_high * scale
