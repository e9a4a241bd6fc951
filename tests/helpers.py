"""Tiny environments for the tests."""

import gymnasium as gym
import numpy as np
from gymnasium import spaces


class CounterEnv(gym.Env):
    """obs = number of steps taken (reset: 0); reward = that number; terminates after ``length`` steps."""

    def __init__(self, length: int = 3):
        self.length = length
        self.observation_space = spaces.Box(-10, 10, (1,), np.float32)
        self.action_space = spaces.Box(-1, 1, (1,), np.float32)
        self.count = 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.count = 0
        return np.array([0.0], dtype=np.float32), {}

    def step(self, action):
        self.count += 1
        return np.array([self.count], dtype=np.float32), float(self.count), self.count >= self.length, False, {}


class SpaceEnv(gym.Env):
    """Random observations and rewards for any observation/action space; episodes of 10 to 20 steps."""

    def __init__(self, observation_space: spaces.Space, action_space: spaces.Space):
        self.observation_space = observation_space
        self.action_space = action_space
        self.steps = 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.observation_space.seed(seed)
        self.steps = 0
        self.horizon = int(self.np_random.integers(10, 20))
        return self.observation_space.sample(), {}

    def step(self, action):
        assert self.action_space.contains(np.asarray(action, dtype=self.action_space.dtype).reshape(self.action_space.shape))
        self.steps += 1
        return self.observation_space.sample(), float(self.np_random.normal()), self.steps >= self.horizon, False, {}


class NaNRewardEnv(CounterEnv):
    def step(self, action):
        obs, _, terminated, truncated, info = super().step(action)
        return obs, float("nan"), terminated, truncated, info


def evaluated_entry(entry: dict, overrides: list[str], drop_none: bool = True) -> dict:
    """
    A hyperparameter yaml entry as rl-zoo would use it: ``-params`` overrides applied (later ones win), policy_kwargs
    evaluated.

    :param entry: the yaml entry
    :param overrides: rl-zoo ``key:value`` overrides
    :param drop_none: drop keys set to None (the constructor's default), for comparing entries that omit them
    :return: the entry with evaluated values
    """
    from torch import nn

    entry = dict(entry)
    for override in overrides:
        key, value = override.split(":", 1)
        entry[key] = eval(value, {"dict": dict, "nn": nn})
    if isinstance(entry.get("policy_kwargs"), str):
        entry["policy_kwargs"] = eval(entry["policy_kwargs"], {"dict": dict, "nn": nn})
    return {key: value for key, value in entry.items() if value is not None or not drop_none}


def fake_result(
    folder, algo: str, seed: int, final: float, env: str = "Fake-v0", best: float = 1.0, training: list | None = None
) -> None:
    """
    Write a benchmark job file (as benchmarks/learning.py writes them) with three evaluations: the first has mean
    ``best`` (the former MMER, for finals below it), the last mean ``final + 0.5``; with ``training``, the training
    episodes' mean return per evaluation interval (None: no episode ended) and evaluations every 10k steps.
    """
    import json
    from pathlib import Path

    record = {
        "algo": algo, "env": env, "seed": seed, "budget": 3000, "eval_freq": 1000, "eval_episodes": 2,
        "timesteps": [1000, 2000, 3000], "returns": [[0.0, 2 * best], [final / 2, final / 2], [final, final + 1.0]],
        "wall_seconds": 1.0 + seed, "command": f"-m sb3_ais.zoo train --algo {algo} --seed {seed}",
    }  # fmt: skip
    if training is not None:
        # POPGym's MMER bins the training episodes by 10k steps: a job recording them evaluated every 10k steps.
        record |= {"training_returns": training, "budget": 30_000, "eval_freq": 10_000, "timesteps": [10_000, 20_000, 30_000]}
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    (folder / f"{algo}__{env}__{seed}.json").write_text(json.dumps(record))


def _benchmarks_on_path():
    """:return: benchmarks/, put first on the import path as running one of its scripts puts it (they import siblings)"""
    import sys
    from pathlib import Path

    benchmarks = Path(__file__).resolve().parents[1] / "benchmarks"
    if str(benchmarks) not in sys.path:
        sys.path.insert(0, str(benchmarks))
    return benchmarks


def reporting_module(name: str):
    """A module of benchmarks/reporting, imported as benchmarks/report.py imports it (benchmarks/ on the path)."""
    import importlib

    _benchmarks_on_path()
    return importlib.import_module(f"reporting.{name}")


def benchmark_script(name: str):
    """A script of benchmarks/ (``learning``, ``throughput``, ...), imported from its file with benchmarks/ on the path."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(name, _benchmarks_on_path() / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def declared_study(tmp_path, text: str, name: str = "probe"):
    """A study declared in ``text`` (YAML, with the budget of the fake job files), loaded as the runner loads it."""
    reporting_module("records")  # puts benchmarks/ on the path
    from studies import load_study

    path = tmp_path / f"{name}.yml"
    path.write_text(text)
    return load_study(path)
