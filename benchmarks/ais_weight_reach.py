"""
How far the coupled update's AIS weight moves the GRU: from one start, train a shipped entry a few updates with
``ais_coef`` 0 (GRU-PPO's update) and with each weight, and print each GRU's distance from the 0 run's as a share of
that run's own step (docs/findings.md, "the AIS loss's reach on the GRU grows with its weight").

    python benchmarks/ais_weight_reach.py popgym-RepeatPreviousEasy-v0 --updates 3 --weights 0.01 0.1 1 3 10
"""

import argparse

import torch as th

from sb3_ais import make_shipped


def gru_after(env_id: str, ais_coef: float, updates: int, seed: int) -> tuple[list[th.Tensor], list[th.Tensor]]:
    """:return: the GRU's parameters before and after ``updates`` updates of the shipped entry at ``ais_coef``"""
    model = make_shipped("ais_ppo", env_id, seed=seed, ais_coef=ais_coef)
    start = [p.detach().clone() for p in model.policy.gru.parameters()]
    model.learn(model.n_steps * model.n_envs * updates)
    return start, [p.detach().clone() for p in model.policy.gru.parameters()]


def distance(a: list[th.Tensor], b: list[th.Tensor]) -> float:
    """:return: the Euclidean distance between two lists of tensors, taken as one vector"""
    return float(th.sqrt(sum(((x - y) ** 2).sum() for x, y in zip(a, b))))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("env_id", help="a task whose shipped ais_ppo entry is coupled (detach_ais=False)")
    parser.add_argument("--updates", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--weights", type=float, nargs="+", default=[0.01, 0.1, 1.0, 3.0, 10.0])
    args = parser.parse_args()
    th.set_num_threads(1)
    start, base = gru_after(args.env_id, 0.0, args.updates, args.seed)
    step = distance(start, base)
    print(f"GRU-PPO's GRU step over {args.updates} updates: {step:.4g}")
    for weight in args.weights:
        _, trained = gru_after(args.env_id, weight, args.updates, args.seed)
        gap = distance(base, trained)
        print(f"ais_coef {weight}: distance from GRU-PPO's GRU {gap:.4g} ({gap / step:.2%} of its step)")


if __name__ == "__main__":
    main()
