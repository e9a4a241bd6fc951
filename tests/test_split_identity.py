"""
The split of ``ais_ppo.py`` and ``policies.py`` into modules (issue 51) changes no number: every case of
``tests/data/make_identity_fixture.py`` (detached and coupled updates, the latent target, whole-episode sequences,
GRU-PPO, each sequence-start mode, the IPMs, target_kl, autograd's GRU gradients, an extractor with weights, Dict
observations) trains to the parameters recorded by the code before the split. The coupled cases with the AIS loss
were rewritten when that mode became one weighted gradient (issue 49; the fixture's ``regenerated`` says so per
case): from then on they pin that update's numbers, and the other 13 cases still pin the code before the split.

Here they are compared to within 1e-6 (relative above 1), since a CPU of another kind (CI's) may round differently
from the one the fixture was made on. On the machine that made the fixture, every case was also bit-identical
(SHA-256 of every parameter tensor, ``python tests/data/make_identity_fixture.py --check``, and this test with
``SB3_AIS_BIT_IDENTICAL=1``).
"""

import importlib.util
import json
import os
from pathlib import Path

import numpy as np
import pytest

DATA = Path(__file__).resolve().parent / "data"


def _fixture_script():
    spec = importlib.util.spec_from_file_location("make_identity_fixture", DATA / "make_identity_fixture.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


FIXTURE_SCRIPT = _fixture_script()
EXPECTED = json.loads((DATA / "split_identity.json").read_text())["cases"]


def _close(got: float, want: float, tolerance: float = 1e-6) -> bool:
    return abs(got - want) <= tolerance * max(1.0, abs(want))


@pytest.mark.parametrize("case", list(FIXTURE_SCRIPT.CASES))
def test_the_split_trains_to_the_parameters_of_the_code_before_it(case):
    trained = FIXTURE_SCRIPT.trained_parameters(case)
    expected = list(EXPECTED[case].items())
    # Parameters are compared in registration order (the order both optimisers and gradient clipping see them in);
    # their names moved with the modules that hold them.
    assert len(trained) == len(expected), (list(trained), [name for name, _ in expected])
    for (name, values), (old_name, want) in zip(trained.items(), expected):
        got = FIXTURE_SCRIPT.digest(values)
        where = f"{case}: {name} (was {old_name})"
        assert got["shape"] == want["shape"], where
        assert _close(got["sum"], want["sum"]) and _close(got["abs_sum"], want["abs_sum"]), (where, got, want)
        first = [float.fromhex(v) for v in want["first"]]
        assert all(_close(g, w) for g, w in zip(values.reshape(-1)[: len(first)].tolist(), first)), (where, got, want)
        if os.environ.get("SB3_AIS_BIT_IDENTICAL") == "1":
            assert got["sha256"] == want["sha256"], where
    assert np.isfinite([v.sum() for v in trained.values()]).all()
