import torch as th

from sb3_ais import AISPPO
from tests.conftest import FAST


def _train(seed):
    model = AISPPO("AISGRUPolicy", "Pendulum-v1", seed=seed, ais_ipm="mmd_gaussian", **FAST)
    model.learn(2 * FAST["n_steps"])
    return model.policy.state_dict()


def test_same_seed_same_parameters():
    a, b = _train(3), _train(3)
    for key in a:
        assert th.equal(a[key], b[key]), key


def test_different_seed_different_parameters():
    a, b = _train(3), _train(4)
    assert any(not th.equal(a[key], b[key]) for key in a)
