"""
Exact AIS diagnostics on the section-2 example, where the model is known and (from the known start state) the
state is a function of the history.

The agent observes the 1-bit feature y_t and keeps the AIS z_t = GRU(y_t, a_{t-1}, z_{t-1}). All histories up to
``depth`` form a tree with 3 actions x 2 observations per step; along each branch the true state is tracked (each
action leads to two states with different features, so the observation tells which). On that tree:

- ε = max |r(s_t) − r̂(z_t, a)| over nodes and actions (P1);
- δ = max TV(P(y_{t+1} | s_t, a), P̂(· | z_t, a)) (P2), where P̂ is the next-state head's mean of the one-hot next
  observation, projected on the probability simplex;
- the AIS dynamic program ``Q̂(z, a) = r̂(z, a) + γ Σ_y P̂(y | z, a) V̂(f̂(z, y, a))`` solved backwards from V̂ = 0 at
  ``depth`` (so μ, the greedy policy, plans over the remaining depth); κ_TV = max ½ span_y V̂(f̂(z, y, a));
- V^μ(0) and the trained actor's V(0) evaluated exactly in the true model over the tree; the discounted return after
  ``depth`` steps is only known to lie in γ^depth [r_min, r_max] / (1 − γ), so values come as intervals.

Every maximum is over histories of length < ``depth`` (the theorem's ε and δ are suprema over all histories).
"""

from dataclasses import asdict, dataclass

import numpy as np
import torch as th

from sb3_ais.ais_ppo.ais_ppo import AISPPO
from sb3_ais.envs.four_state import FEATURE_CODEBOOKS, N_ACTIONS, START_STATE, rewards, transition_matrices
from sb3_ais.theory.bounds import ais_bound, discounted_tail, tv_bound

N_OBS = 2


@dataclass
class FourStateAnalysis:
    """
    Results of ``analyse_four_state``; values are from start state 0, intervals as (low, high), maxima over the
    histories of length < ``depth``.

    :param gamma: discount factor of the values and bounds
    :param k: the penalty K of state 3
    :param depth: history length of the tree
    :param epsilon: ε, the largest reward error |r(s_t) − r̂(z_t, a)| (P1)
    :param delta_tv: δ, the largest TV distance between P(y_{t+1} | s_t, a) and P̂(· | z_t, a) (P2)
    :param kappa_tv: κ_TV, the largest half span of V̂ over the next observations
    :param reward_span: span(r̂) = max r̂ − min r̂ over the tree
    :param bound_theorem: the theorem's bound ``ais_bound(ε, δ, γ, κ_TV)``
    :param bound_tv: the total-variation corollary's bound ``tv_bound(ε, δ, γ, span(r̂))``
    :param ais_dp_value: the true value of μ, the greedy policy of the AIS dynamic program (interval)
    :param policy_value: the true value of the trained actor's deterministic policy (interval)
    :param planned_value: V̂ at the root, the value μ plans with in the AIS model
    :param tail_width: width of the intervals: the range of the discounted return after ``depth`` steps
    :param epsilon_on_policy: ε over the histories and actions μ reaches with positive probability only
    :param delta_tv_on_policy: δ over the histories and actions μ reaches with positive probability only
    """

    gamma: float
    k: float
    depth: int
    epsilon: float
    delta_tv: float
    kappa_tv: float
    reward_span: float
    bound_theorem: float
    bound_tv: float
    ais_dp_value: tuple[float, float]
    policy_value: tuple[float, float]
    planned_value: float
    tail_width: float
    epsilon_on_policy: float
    delta_tv_on_policy: float

    def as_dict(self) -> dict:
        """
        The analysis as a plain dictionary.

        :return: the fields as a dictionary (``dataclasses.asdict``; the intervals stay tuples)
        """
        return asdict(self)


def _history_tree(model: AISPPO, depth: int) -> list[dict[str, np.ndarray]]:
    """Level t holds the 6^t histories of length t: true state, AIS, r̂(z, ·), P̂(· | z, ·)."""
    policy = model.policy
    next_state = _NEXT_STATE
    device = policy.device  # every tensor made here lives where the model does (CPU or CUDA)
    eye_actions = th.eye(N_ACTIONS, device=device)
    levels = []
    states = np.array([START_STATE])
    with th.no_grad():
        ais = policy.gru_step(
            th.zeros(1, dtype=th.long, device=device), *policy.initial_state(1)
        )  # y_0 = 0, no previous action
        for t in range(depth + 1):
            n = len(states)
            repeated = ais.repeat_interleave(N_ACTIONS, dim=0)
            actions = eye_actions.repeat(n, 1)
            predicted_reward = model.predicted_rewards(repeated, actions).reshape(n, N_ACTIONS)
            mean = policy.next_state_distribution(repeated, actions)["mean"].reshape(n, N_ACTIONS, N_OBS)
            level = {
                "states": states,
                "ais": ais,
                "predicted_reward": predicted_reward.cpu().numpy(),
                "predicted_next": _project_to_simplex(mean.cpu().numpy()),
                "greedy_actor": policy.action_distribution(ais).get_actions(deterministic=True).cpu().numpy(),
            }
            levels.append(level)
            if t == depth:
                break
            # Children ordered (node, action, observation).
            child_states = next_state[:, states, :].transpose(1, 0, 2).reshape(-1)
            child_obs = th.arange(N_OBS, device=device).repeat(n * N_ACTIONS)
            parent_ais = ais.repeat_interleave(N_ACTIONS * N_OBS, dim=0)
            parent_actions = eye_actions.repeat_interleave(N_OBS, dim=0).repeat(n, 1)
            ais = policy.gru_step(child_obs, parent_ais, parent_actions)
            states = child_states
    return levels


def _project_to_simplex(values: np.ndarray) -> np.ndarray:
    """Euclidean projection of the last axis onto the probability simplex."""
    sorted_desc = -np.sort(-values, axis=-1)
    cumulative = np.cumsum(sorted_desc, axis=-1) - 1
    ranks = np.arange(1, values.shape[-1] + 1)
    support = sorted_desc - cumulative / ranks > 0
    rho = support.shape[-1] - 1 - np.argmax(support[..., ::-1], axis=-1)
    theta = np.take_along_axis(cumulative, rho[..., None], axis=-1) / (rho[..., None] + 1)
    return np.maximum(values - theta, 0)


def _observation_tables() -> tuple[np.ndarray, np.ndarray]:
    """
    From the model and the feature codebooks: ``next_state[a, s, y]``, the state reached from s under a when the next
    observation is y (each action leads to two states with different features), and ``p_obs[a, s, y]`` = P(y | s, a).
    """
    transitions = transition_matrices()
    next_state = np.full((N_ACTIONS, 4, N_OBS), -1)
    p_obs = np.zeros((N_ACTIONS, 4, N_OBS))
    for a in range(N_ACTIONS):
        for s in range(4):
            for s_next in np.flatnonzero(transitions[a, s] > 0):
                y = FEATURE_CODEBOOKS[a, s, s_next]
                next_state[a, s, y] = s_next
                p_obs[a, s, y] += transitions[a, s, s_next]
    return next_state, p_obs


_NEXT_STATE, _P_OBSERVATION = _observation_tables()


def _true_next_observation(states: np.ndarray) -> np.ndarray:
    """P(y_{t+1} | s_t, a) for every node and action, shape (n, A, 2)."""
    return _P_OBSERVATION[:, states, :].transpose(1, 0, 2)


def _evaluate_in_true_model(
    levels: list[dict], actions_per_level: list[np.ndarray], reward_table: np.ndarray, gamma: float, tail: float
) -> float:
    """Exact discounted value from the root of a policy given as one action per node; ``tail`` is the value assumed
    for every history of the last level."""
    value = np.full(len(levels[-1]["states"]), tail)
    for t in range(len(levels) - 2, -1, -1):
        states, actions = levels[t]["states"], actions_per_level[t]
        p_next = _true_next_observation(states)[np.arange(len(states)), actions]  # (n, 2)
        child_values = value.reshape(len(states), N_ACTIONS, N_OBS)[np.arange(len(states)), actions]
        value = reward_table[states] + gamma * (p_next * child_values).sum(axis=1)
    return float(value[0])


def analyse_four_state(model: AISPPO, gamma: float, k: float, depth: int) -> FourStateAnalysis:
    """
    ε, δ (TV), κ, the bounds, the AIS-DP policy μ and the true values of μ and of the actor, on the history tree.

    :param model: AISPPO trained on ``FourState-v0`` with the feature observation and ``ais_ipm="mmd_energy"``
    :param gamma: discount factor of the values and bounds
    :param k: the penalty K of state 3
    :param depth: history length of the tree (6^depth histories at the last level)
    :return: the analysis
    """
    if not model.use_ais_loss:
        raise ValueError("the exact analysis reads the AIS predictors r̂ and P̂: the model has none (use_ais_loss=False)")
    if model.ais_ipm != "mmd_energy":
        raise ValueError("the exact analysis reads P̂ as the predicted mean of the one-hot next observation (mmd_energy)")
    if model.ais_next_state_target != "observation":
        raise ValueError(
            f"the exact analysis reads P̂ as a law of the next observation: ais_next_state_target must be 'observation', "
            f"got {model.ais_next_state_target!r}"
        )
    if depth < 1:
        raise ValueError(f"depth must be >= 1, got {depth}")
    reward_table = rewards(k)
    levels = _history_tree(model, depth)
    inner = levels[:-1]
    epsilon = max(float(np.abs(reward_table[lv["states"], None] - lv["predicted_reward"]).max()) for lv in inner)
    delta = max(
        float(0.5 * np.abs(_true_next_observation(lv["states"]) - lv["predicted_next"]).sum(axis=-1).max()) for lv in inner
    )
    reward_span = max(float(lv["predicted_reward"].max()) for lv in inner) - min(
        float(lv["predicted_reward"].min()) for lv in inner
    )

    # AIS dynamic program, backwards from V̂ = 0 at the last level.
    v_hat = np.zeros(len(levels[-1]["states"]))
    mu_actions: list[np.ndarray] = [np.zeros(0, dtype=int)] * len(inner)
    kappa = 0.0
    for t in range(len(inner) - 1, -1, -1):
        lv = inner[t]
        child_values = v_hat.reshape(len(lv["states"]), N_ACTIONS, N_OBS)
        kappa = max(kappa, float(0.5 * (child_values.max(axis=-1) - child_values.min(axis=-1)).max()))
        q_hat = lv["predicted_reward"] + gamma * (lv["predicted_next"] * child_values).sum(axis=-1)
        mu_actions[t] = q_hat.argmax(axis=1)
        v_hat = q_hat.max(axis=1)
    planned_value = float(v_hat[0])
    epsilon_on_policy, delta_on_policy = _on_policy_errors(levels, mu_actions, reward_table)

    # Whatever happens after the last level, its value lies in [r_min, r_max] / (1 − γ).
    tails = (float(reward_table.min()) / (1 - gamma), float(reward_table.max()) / (1 - gamma))
    ais_dp_value = tuple(_evaluate_in_true_model(levels, mu_actions, reward_table, gamma, tail) for tail in tails)
    actor_actions = [lv["greedy_actor"] for lv in inner]
    policy_value = tuple(_evaluate_in_true_model(levels, actor_actions, reward_table, gamma, tail) for tail in tails)
    low, high = discounted_tail(gamma, depth, float(reward_table.min()), float(reward_table.max()))
    return FourStateAnalysis(
        gamma=gamma,
        k=k,
        depth=depth,
        epsilon=epsilon,
        delta_tv=delta,
        kappa_tv=kappa,
        reward_span=reward_span,
        bound_theorem=ais_bound(epsilon, delta, gamma, kappa),
        bound_tv=tv_bound(epsilon, delta, gamma, reward_span),
        ais_dp_value=ais_dp_value,  # type: ignore[arg-type]
        policy_value=policy_value,  # type: ignore[arg-type]
        planned_value=planned_value,
        tail_width=high - low,
        epsilon_on_policy=epsilon_on_policy,
        delta_tv_on_policy=delta_on_policy,
    )


def _on_policy_errors(
    levels: list[dict], actions_per_level: list[np.ndarray], reward_table: np.ndarray
) -> tuple[float, float]:
    """ε and δ restricted to the histories and actions of μ that have positive probability (for comparison only:
    the theorem needs the suprema over all histories)."""
    reach = np.ones(1)
    epsilon, delta = 0.0, 0.0
    for t, actions in enumerate(actions_per_level):
        lv, n = levels[t], len(levels[t]["states"])
        rows = np.arange(n)
        visited = reach > 0
        true_next = _true_next_observation(lv["states"])[rows, actions]
        errors = np.abs(reward_table[lv["states"]] - lv["predicted_reward"][rows, actions])
        distances = 0.5 * np.abs(true_next - lv["predicted_next"][rows, actions]).sum(axis=-1)
        epsilon = max(epsilon, float(errors[visited].max()))
        delta = max(delta, float(distances[visited].max()))
        child_reach = np.zeros((n, N_ACTIONS, N_OBS))
        child_reach[rows, actions] = reach[:, None] * true_next
        reach = child_reach.reshape(-1)
    return epsilon, delta
