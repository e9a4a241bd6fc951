"""The examples run as they are (with a short budget)."""

import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_demo_trains_both_algorithms_and_writes_the_figure(tmp_path):
    result = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "demo.py"), "--timesteps", "10000", "--output", str(tmp_path)],
        capture_output=True, text=True, check=False, timeout=600,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr[-2000:]
    assert "CartPoleNoVel-v1, PPO after 10000 steps" in result.stdout
    assert "CartPoleNoVel-v1, AISPPO after 10000 steps" in result.stdout
    assert (tmp_path / "learning_curves.png").stat().st_size > 0
    assert (tmp_path / "aisppo_CartPoleNoVel-v1.zip").exists()


def test_memory_task_example_trains_logs_the_diagnostics_and_round_trips(tmp_path):
    result = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "memory_task.py"), "--timesteps", "2048", "--diagnostics-every", "1",
         "--output", str(tmp_path)],
        capture_output=True, text=True, check=False, timeout=600,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr[-2000:]
    assert result.stdout.count("AIS diagnostics: epsilon=") == 2  # one per rollout
    assert "popgym-RepeatPreviousEasy-v0 after 2048 steps: return" in result.stdout
    assert "the loaded model acts the same over 200 steps: True" in result.stdout
    assert (tmp_path / "aisppo_popgym-RepeatPreviousEasy-v0.zip").exists() and any((tmp_path / "tensorboard").iterdir())


def test_memory_task_example_uses_the_shipped_popgym_entry():
    import yaml

    source = (ROOT / "examples" / "memory_task.py").read_text()
    assignments = {
        node.targets[0].id: ast.literal_eval(node.value)
        for node in ast.parse(source).body
        if isinstance(node, ast.Assign) and isinstance(node.targets[0], ast.Name) and node.targets[0].id.isupper()
    }
    hyperparameters = assignments["HYPERPARAMETERS"]
    entry = yaml.safe_load((ROOT / "sb3_ais" / "hyperparams" / "ais_ppo.yml").read_text())["popgym-RepeatPreviousEasy-v0"]
    assert {key: entry[key] for key in hyperparameters} == hyperparameters
    assert (
        eval(entry["policy_kwargs"], {"dict": dict}) == assignments["POLICY_KWARGS"]
        and entry["n_envs"] == assignments["N_ENVS"]
    )
