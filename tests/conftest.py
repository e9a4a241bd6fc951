import pytest
import torch as th

# Small, fast settings shared by the tests; every value is still a legal AISPPO configuration.
FAST = dict(n_steps=64, batch_size=32, n_epochs=2, sequence_length=8, policy_kwargs=dict(gru_hidden_size=16))


@pytest.fixture(autouse=True)
def _one_thread():
    th.set_num_threads(1)


@pytest.fixture(params=["cpu", "cuda"])
def device(request):
    """Every available device: the CUDA runs are skipped where there is no GPU (CI is CPU-only)."""
    if request.param == "cuda" and not th.cuda.is_available():
        pytest.skip("no CUDA device")
    return request.param
