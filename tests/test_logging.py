import csv

from stable_baselines3.common.logger import configure

from sb3_ais import AISPPO
from tests.conftest import FAST


def test_ais_losses_logged_to_csv_and_tensorboard(tmp_path):
    model = AISPPO("AISGRUPolicy", "Pendulum-v1", seed=0, tensorboard_log=str(tmp_path / "tb"), **FAST)
    model.set_logger(configure(str(tmp_path / "csv"), ["csv", "tensorboard"]))
    model.learn(2 * FAST["n_steps"])
    with open(tmp_path / "csv" / "progress.csv") as f:
        rows = list(csv.DictReader(f))
    for key in (
        "train/ais_loss",
        "train/ais_reward_loss",
        "train/ais_transition_loss",
        "train/ais_learning_rate",
        "train/policy_gradient_loss",
        "train/value_loss",
        "train/grad_norm",
        "train/ais_grad_norm",
    ):
        assert rows[-1][key] != "", key
    assert any(p.name.startswith("events.out.tfevents") for p in (tmp_path / "csv").iterdir())
    # mmd_energy logs the squared distance ‖m - s'‖², not the paper's surrogate (which goes negative).
    logged = [float(row["train/ais_transition_loss"]) for row in rows if row["train/ais_transition_loss"] != ""]
    assert logged and all(value >= 0 for value in logged)


def test_gradient_norms_logged_before_clipping(tmp_path):
    # Both bounds far below the gradients' norms: a norm logged after clipping would be at most 1e-6.
    model = AISPPO("AISGRUPolicy", "Pendulum-v1", seed=0, max_grad_norm=1e-6, ais_max_grad_norm=1e-6, **FAST)
    model.set_logger(configure(str(tmp_path), ["csv"]))
    model.learn(2 * FAST["n_steps"])  # the logger writes an update's statistics at the next rollout's end
    with open(tmp_path / "progress.csv") as f:
        row = list(csv.DictReader(f))[-1]
    assert float(row["train/grad_norm"]) > 1e-3 and float(row["train/ais_grad_norm"]) > 1e-3
