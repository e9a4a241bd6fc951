"""Exact dynamic programming on a known finite model (used on the section-2 example)."""

import itertools

import numpy as np


def value_iteration(
    transitions: np.ndarray, rewards: np.ndarray, gamma: float, tol: float = 1e-12
) -> tuple[np.ndarray, np.ndarray]:
    """
    Optimal values and a greedy optimal policy of a finite MDP with state rewards.

    ``V(s) = r(s) + γ max_a Σ_s' P[a, s, s'] V(s')``

    :param transitions: ``P[a, s, s']``, shape ``(A, S, S)``
    :param rewards: r(s), shape ``(S,)``
    :param gamma: discount factor in [0, 1)
    :param tol: stop when the sup-norm change is below this
    :return: ``(V*, π*)`` with π* the lowest-index greedy action per state
    """
    if not 0 <= gamma < 1:
        raise ValueError(f"gamma must be in [0, 1), got {gamma}")
    values = np.zeros(transitions.shape[1])
    while True:
        q = rewards[None, :] + gamma * transitions @ values  # (A, S)
        new_values = q.max(axis=0)
        if np.max(np.abs(new_values - values)) < tol:
            return new_values, q.argmax(axis=0)
        values = new_values


def evaluate_policy(transitions: np.ndarray, rewards: np.ndarray, gamma: float, policy: np.ndarray) -> np.ndarray:
    """
    Exact values of a Markov policy: solves ``(I - γ P_π) V = r``.

    :param transitions: ``P[a, s, s']``, shape ``(A, S, S)``
    :param rewards: r(s), shape ``(S,)``
    :param gamma: discount factor in [0, 1)
    :param policy: action per state, shape ``(S,)`` (deterministic) or probabilities, shape ``(S, A)``
    :return: V^π, shape ``(S,)``
    """
    n_actions, n_states, _ = transitions.shape
    probabilities = np.eye(n_actions)[policy] if policy.ndim == 1 else policy
    chain = np.einsum("sa,ast->st", probabilities, transitions)
    return np.linalg.solve(np.eye(n_states) - gamma * chain, rewards)


def feature_chain_values(
    transitions: np.ndarray, rewards: np.ndarray, gamma: float, codebooks: np.ndarray, policies: np.ndarray
) -> np.ndarray:
    """
    Exact values of memoryless policies on a history feature ``Z_{t+1} = F[A_t, S_t, S_{t+1}]``, for many policies.

    The pair (S_t, Z_t) is a Markov chain under a policy μ(a | z); its values solve a linear system of size 2S.

    :param transitions: ``P[a, s, s']``, shape ``(A, S, S)``
    :param rewards: r(s), shape ``(S,)``
    :param gamma: discount factor
    :param codebooks: ``F[a, s, s']`` in {0, .., Z-1} (any value where P is 0), shape ``(A, S, S)``
    :param policies: μ(a | z), shape ``(n_policies, Z, A)``
    :return: values of the pairs (s, z), shape ``(n_policies, S, Z)``
    """
    n_states = transitions.shape[1]
    n_features = policies.shape[1]
    # K[a, (s, z_ignored), (s', z')] = P[a, s, s'] 1{F[a, s, s'] = z'}
    next_feature = np.eye(n_features)[np.clip(codebooks, 0, n_features - 1)]  # (A, S, S, Z)
    kernel = transitions[..., None] * next_feature  # (A, S, S', Z')
    # chain[p, (s, z), (s', z')] = Σ_a μ_p(a | z) K[a, s, s', z']
    chain = np.einsum("pza,astw->pzstw", policies, kernel).transpose(0, 2, 1, 3, 4)  # (p, s, z, s', z')
    size = n_states * n_features
    chain = chain.reshape(len(policies), size, size)
    reward_vector = np.repeat(rewards, n_features)
    system = np.eye(size)[None] - gamma * chain
    return np.linalg.solve(system, np.broadcast_to(reward_vector, (len(policies), size))[..., None])[..., 0].reshape(
        len(policies), n_states, n_features
    )


def simplex_grid(n_actions: int, resolution: int) -> np.ndarray:
    """
    A regular grid on the probability simplex (the stochastic policies a grid search tries).

    :param n_actions: dimension of the simplex
    :param resolution: grid step 1/resolution
    :return: all probability vectors with entries in {0, 1/resolution, ..., 1}, shape ``(n, n_actions)``
    """
    points = [c for c in itertools.product(range(resolution + 1), repeat=n_actions) if sum(c) == resolution]
    return np.array(points, dtype=float) / resolution


def best_memoryless_feature_policy(
    transitions: np.ndarray,
    rewards: np.ndarray,
    gamma: float,
    codebooks: np.ndarray,
    start_state: int,
    start_feature: int = 0,
    resolution: int = 20,
) -> tuple[float, np.ndarray]:
    """
    Best policy μ(a | z) on the feature alone (no memory), over all deterministic policies and a grid of stochastic
    ones (step ``1/resolution`` per action probability), by exact evaluation from the start.

    :param transitions: ``P[a, s, s']``
    :param rewards: r(s)
    :param gamma: discount factor
    :param codebooks: ``F[a, s, s']``
    :param start_state: S_0
    :param start_feature: Z_0
    :param resolution: grid resolution of the stochastic policies
    :return: ``(best value from the start, best policy μ, shape (Z, A))``
    """
    n_features = int(codebooks.max()) + 1
    per_feature = simplex_grid(transitions.shape[0], resolution)  # includes the deterministic policies
    best_value, best_policy = -np.inf, None
    # All combinations of one grid point per feature value, evaluated in chunks.
    combos = np.array(list(itertools.product(range(len(per_feature)), repeat=n_features)))
    for chunk in np.array_split(combos, max(1, len(combos) // 5000)):
        policies = per_feature[chunk]  # (n, Z, A)
        values = feature_chain_values(transitions, rewards, gamma, codebooks, policies)[:, start_state, start_feature]
        i = int(np.argmax(values))
        if values[i] > best_value:
            best_value, best_policy = float(values[i]), policies[i]
    assert best_policy is not None
    return best_value, best_policy


def finite_state_controller_value(
    transitions: np.ndarray,
    rewards: np.ndarray,
    gamma: float,
    feature_codebooks: np.ndarray,
    memory_codebooks: np.ndarray,
    reference_policy: np.ndarray,
    start_state: int,
    start_memory: int,
) -> float:
    """
    Exact value of the paper's finite-state controller ``M_t = D[A_{t-1}, M_{t-1}, Z_t]``, ``A_t = π(M_t)``.

    :param transitions: ``P[a, s, s']``
    :param rewards: r(s)
    :param gamma: discount factor
    :param feature_codebooks: ``F[a, s, s']``
    :param memory_codebooks: ``D[a, m, z]``
    :param reference_policy: π(m), the action taken in memory state m
    :param start_state: S_0
    :param start_memory: M_0
    :return: the controller's value from (S_0, M_0)
    """
    n_states, n_memory = transitions.shape[1], memory_codebooks.shape[1]
    size = n_states * n_memory
    chain = np.zeros((size, size))
    for s, m in itertools.product(range(n_states), range(n_memory)):
        a = int(reference_policy[m])
        for s_next in range(n_states):
            p = transitions[a, s, s_next]
            if p > 0:
                m_next = int(memory_codebooks[a, m, feature_codebooks[a, s, s_next]])
                chain[s * n_memory + m, s_next * n_memory + m_next] += p
    values = np.linalg.solve(np.eye(size) - gamma * chain, np.repeat(rewards, n_memory))
    return float(values[start_state * n_memory + start_memory])
