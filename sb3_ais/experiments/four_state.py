"""
The section-2 example end to end: exact values, AISPPO trained on the 1-bit feature, and the AIS bound.

    python -m sb3_ais.experiments.four_state                  # writes four_state.json in the current directory

Prints V* and π* (value iteration on the known model), the best memoryless policy on the feature, the paper's
finite-state controller, AISPPO's Monte-Carlo value with a 95% confidence interval, and the exact analysis of the
learned AIS (ε, δ in total variation, κ, the bounds, V^μ(0) of the AIS-DP policy μ). Discount 0.5 by default so
that the history tree of depth 8 leaves a truncation error below 0.1 (γ^8 (r_max − r_min) / (1 − γ)).
"""

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
import torch as th
from stable_baselines3.common.env_util import make_vec_env

import sb3_ais.envs  # noqa: F401  (registers FourState-v0)
from sb3_ais import AISPPO
from sb3_ais.envs.four_state import (
    FEATURE_CODEBOOKS,
    MEMORY_CODEBOOKS,
    OPTIMAL_POLICY,
    START_STATE,
    FourStateEnv,
    rewards,
    transition_matrices,
)
from sb3_ais.theory.exact import best_memoryless_feature_policy, finite_state_controller_value, value_iteration
from sb3_ais.theory.four_state_analysis import analyse_four_state

# In the current directory: an installed package has no benchmarks/ beside it (make four-state names the repo's file).
DEFAULT_OUTPUT = Path("four_state.json")


def monte_carlo_value(model: AISPPO, k: float, gamma: float, episodes: int, horizon: int, seed: int) -> tuple[float, float]:
    """
    Discounted return from the start state of the deterministic policy, averaged over episodes.

    :param model: the trained model (acts with ``predict(..., deterministic=True)``, carrying its recurrent state)
    :param k: penalty K of state 3 of the evaluation env
    :param gamma: discount factor of the return
    :param episodes: number of episodes (>= 2, for the confidence interval)
    :param horizon: steps per episode (the return is truncated there)
    :param seed: reset seed of the first episode (episode i is reset with ``seed + i``)
    :return: ``(mean, half-width of the 95% confidence interval)``
    """
    env = FourStateEnv(k=k, observation_mode="feature", max_episode_steps=horizon)
    returns = []
    for episode in range(episodes):
        obs, _ = env.reset(seed=seed + episode)
        state, start, total = None, np.ones(1, dtype=bool), 0.0
        for t in range(horizon):
            action, state = model.predict(np.array([obs]), state=state, episode_start=start, deterministic=True)
            obs, reward, _, _, _ = env.step(int(action[0]))
            total += gamma**t * reward
            start = np.zeros(1, dtype=bool)
        returns.append(total)
    return float(np.mean(returns)), float(1.96 * np.std(returns, ddof=1) / np.sqrt(episodes))


def main(argv: list[str] | None = None) -> dict:
    """
    Run the example (see the module docstring), print the table and write the results as JSON to ``--output``.

    :param argv: command-line arguments (None: ``sys.argv[1:]``)
    :return: the results written to ``--output``
    """
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--gamma", type=float, default=0.5)
    parser.add_argument("--k", type=float, default=10.0)
    parser.add_argument("--timesteps", type=int, default=60_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--depth", type=int, default=8, help="history length of the exact analysis (6^depth histories)")
    parser.add_argument("--episodes", type=int, default=2000, help="Monte-Carlo episodes")
    parser.add_argument("--output", type=Path, default=DEFAULT_OUTPUT)
    args = parser.parse_args(argv)
    if not 0 < args.gamma < 1 or args.k <= 0 or args.timesteps <= 0 or args.depth < 1 or args.episodes < 2:
        parser.error("need 0 < gamma < 1, k > 0, timesteps > 0, depth >= 1, episodes >= 2")
    th.set_num_threads(1)

    transitions, reward_table = transition_matrices(), rewards(args.k)
    optimal_values, optimal_policy = value_iteration(transitions, reward_table, args.gamma)
    memoryless_value, memoryless_policy = best_memoryless_feature_policy(
        transitions, reward_table, args.gamma, FEATURE_CODEBOOKS, START_STATE, start_feature=0, resolution=20
    )
    controller_value = finite_state_controller_value(
        transitions, reward_table, args.gamma, FEATURE_CODEBOOKS, MEMORY_CODEBOOKS, OPTIMAL_POLICY, START_STATE, START_STATE
    )

    # Episodes long enough that the discounted tail (γ^30 · K / (1 − γ)) is negligible next to the CI.
    horizon = 30
    env = make_vec_env("FourState-v0", n_envs=4, seed=args.seed, env_kwargs=dict(k=args.k, max_episode_steps=horizon))
    model = AISPPO(
        "AISGRUPolicy", env, seed=args.seed, gamma=args.gamma, n_steps=256, batch_size=256, n_epochs=10,
        learning_rate=1e-3, ais_learning_rate=3e-3, ent_coef=0.01,
        policy_kwargs=dict(gru_hidden_size=32, net_arch=dict(pi=[32], vf=[32])),
    )  # fmt: skip
    start = time.time()
    model.learn(args.timesteps, progress_bar=sys.stdout.isatty())
    train_seconds = time.time() - start
    aisppo_value, aisppo_ci = monte_carlo_value(model, args.k, args.gamma, args.episodes, horizon, seed=10_000)
    analysis = analyse_four_state(model, args.gamma, args.k, args.depth)
    mu_low, mu_high = analysis.ais_dp_value
    actor_low, actor_high = analysis.policy_value

    result = {
        "gamma": args.gamma,
        "K": args.k,
        "optimal_value": float(optimal_values[START_STATE]),
        "optimal_policy": optimal_policy.tolist(),
        "best_memoryless_value": memoryless_value,
        "best_memoryless_policy": memoryless_policy.tolist(),
        "finite_state_controller_value": controller_value,
        "aisppo_value": aisppo_value,
        "aisppo_value_ci95": aisppo_ci,
        "aisppo_exact_value_interval": [actor_low, actor_high],
        "ais_dp_value": (mu_low + mu_high) / 2,
        "ais_dp_value_interval": [mu_low, mu_high],
        "bound": analysis.bound_theorem,
        "bound_tv_corollary": analysis.bound_tv,
        "ais_dp_gap_upper": float(optimal_values[START_STATE]) - mu_low,
        "aisppo_gap_upper": float(optimal_values[START_STATE]) - actor_low,
        "epsilon": analysis.epsilon,
        "delta_tv": analysis.delta_tv,
        "kappa_tv": analysis.kappa_tv,
        "epsilon_on_policy": analysis.epsilon_on_policy,
        "delta_tv_on_policy": analysis.delta_tv_on_policy,
        "reward_span": analysis.reward_span,
        "depth": args.depth,
        "truncation_width": analysis.tail_width,
        "timesteps": args.timesteps,
        "seed": args.seed,
        "train_seconds": train_seconds,
        "command": "python -m sb3_ais.experiments.four_state " + " ".join(argv if argv is not None else sys.argv[1:]),
    }
    rows = [
        ("V*(0), optimal (value iteration)", f"{result['optimal_value']:.4f}"),
        ("finite-state controller of the paper", f"{controller_value:.4f}"),
        ("best memoryless policy on the 1-bit feature", f"{memoryless_value:.4f}"),
        ("AISPPO (Monte Carlo, 95% CI)", f"{aisppo_value:.4f} ± {aisppo_ci:.4f}"),
        ("AISPPO actor (exact on the tree)", f"[{actor_low:.4f}, {actor_high:.4f}]"),
        ("V^μ(0), μ greedy for the AIS DP (exact on the tree)", f"[{mu_low:.4f}, {mu_high:.4f}]"),
        ("ε (reward error, max over histories)", f"{analysis.epsilon:.4f}"),
        ("δ (TV, next observation)", f"{analysis.delta_tv:.4f}"),
        (
            "ε, δ on the histories μ visits (for comparison)",
            f"{analysis.epsilon_on_policy:.4f}, {analysis.delta_tv_on_policy:.4f}",
        ),
        ("κ_TV = max ½ span V̂(f̂(z, ·, a))", f"{analysis.kappa_tv:.4f}"),
        ("bound 2(ε + γδκ)/(1 − γ)  (theorem)", f"{analysis.bound_theorem:.4f}"),
        ("bound, TV corollary", f"{analysis.bound_tv:.4f}"),
        ("gap V*(0) − V^μ(0) (upper end)", f"{result['ais_dp_gap_upper']:.4f}"),
    ]
    width = max(len(name) for name, _ in rows)
    print(f"Four-state example, γ = {args.gamma}, K = {args.k}, history depth {args.depth} "
          f"(truncation width {analysis.tail_width:.4f})")  # fmt: skip
    for name, value in rows:
        print(f"  {name:<{width}}  {value}")
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(json.dumps(result, indent=2))
    print(f"wrote {args.output}")
    return result


if __name__ == "__main__":
    main()
