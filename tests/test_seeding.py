"""The seed, and nothing else, decides initialisation, rollouts and training."""

import random

import numpy as np
import torch as th
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback

from sb3_ais import AISPPO
from tests.conftest import FAST


class _RecordRollouts(BaseCallback):
    """Copies each rollout's observations and actions (the trajectory) before training reads the buffer."""

    def __init__(self):
        super().__init__()
        self.trajectories: list[tuple[np.ndarray, np.ndarray]] = []

    def _on_rollout_end(self) -> None:
        buffer = self.model.rollout_buffer
        self.trajectories.append((buffer.observations.copy(), buffer.actions.copy()))

    def _on_step(self) -> bool:
        return True


def _run(seed: int, global_seed: int) -> dict:
    """
    Initial and trained parameters and the trajectories of a run with ``seed``, started with every global generator
    (Python, NumPy, PyTorch) in the state ``global_seed`` gives: a run that ignored its seed would follow them.
    """
    random.seed(global_seed)
    np.random.seed(global_seed)
    th.manual_seed(global_seed)
    model = AISPPO("AISGRUPolicy", "Pendulum-v1", seed=seed, ais_ipm="mmd_gaussian", **FAST)
    initial = {key: value.clone() for key, value in model.policy.state_dict().items()}
    recorder = _RecordRollouts()
    model.learn(2 * FAST["n_steps"], callback=recorder)
    return dict(initial=initial, trained=model.policy.state_dict(), trajectories=recorder.trajectories)


def _parameters_equal(a: dict, b: dict) -> bool:
    return a.keys() == b.keys() and all(th.equal(a[key], b[key]) for key in a)


def _trajectories_equal(a: list, b: list) -> bool:
    return len(a) == len(b) and all(np.array_equal(x, y) for pair_a, pair_b in zip(a, b) for x, y in zip(pair_a, pair_b))


def _same_result(a: dict, b: dict) -> bool:
    return (
        _parameters_equal(a["initial"], b["initial"])
        and _parameters_equal(a["trained"], b["trained"])
        and _trajectories_equal(a["trajectories"], b["trajectories"])
    )


def test_same_seed_same_parameters():
    # The global generators start in different states: only the seed can make the two runs agree.
    a, b = _run(3, global_seed=100), _run(3, global_seed=200)
    assert len(a["trajectories"]) == 2
    for key in a["initial"]:
        assert th.equal(a["initial"][key], b["initial"][key]), key
    for key in a["trained"]:
        assert th.equal(a["trained"][key], b["trained"][key]), key
    for (obs_a, actions_a), (obs_b, actions_b) in zip(a["trajectories"], b["trajectories"]):
        np.testing.assert_array_equal(obs_a, obs_b)
        np.testing.assert_array_equal(actions_a, actions_b)


def test_different_seed_different_parameters():
    # The global generators start in the same state: only the seed can make the two runs differ.
    a, b = _run(3, global_seed=100), _run(4, global_seed=100)
    weights = [key for key, value in a["initial"].items() if value.dim() > 1]  # biases start at zero whatever the seed
    assert weights and all(not th.equal(a["initial"][key], b["initial"][key]) for key in weights)
    assert all(not th.equal(a["trained"][key], b["trained"][key]) for key in weights)
    for (obs_a, actions_a), (obs_b, actions_b) in zip(a["trajectories"], b["trajectories"]):
        assert not np.array_equal(obs_a[0], obs_b[0])  # the env's reset is seeded too
        assert not np.array_equal(actions_a, actions_b)


def test_seeding_tests_fail_when_the_seed_is_ignored(monkeypatch):
    # The two tests above would catch an algorithm that ignored its seed: runs then follow the global generators.
    monkeypatch.setattr(BaseAlgorithm, "set_random_seed", lambda self, seed=None: None)
    assert not _same_result(_run(3, global_seed=100), _run(3, global_seed=200))  # "same seed" runs differ
    a, b = _run(3, global_seed=100), _run(4, global_seed=100)
    assert _parameters_equal(a["initial"], b["initial"])  # "different seed" runs start from the same parameters
