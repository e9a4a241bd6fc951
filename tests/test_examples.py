"""The examples run as they are (with a short budget)."""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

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
    pytest.importorskip("popgym")
    import gymnasium as gym

    from sb3_ais import shipped_hyperparameters
    from sb3_ais.common.wrappers import popgym_observation

    source = (ROOT / "examples" / "memory_task.py").read_text()
    assignments = {
        node.targets[0].id: ast.literal_eval(node.value)
        for node in ast.parse(source).body
        if isinstance(node, ast.Assign) and isinstance(node.targets[0], ast.Name) and node.targets[0].id.isupper()
    }
    # What the zoo (and make_shipped) uses for this id: the shared POPGym entry of ais_ppo.yml.
    shipped = shipped_hyperparameters("ais_ppo", "popgym-RepeatPreviousEasy-v0")
    hyperparameters = assignments["HYPERPARAMETERS"]
    assert shipped.entry == "popgym" and set(shipped.kwargs) == {*hyperparameters, "policy_kwargs"}
    assert {key: shipped.kwargs[key] for key in hyperparameters} == hyperparameters
    assert shipped.kwargs["policy_kwargs"] == assignments["POLICY_KWARGS"] and shipped.n_envs == assignments["N_ENVS"]
    # The example's VecNormalize (rewards only, the entry's discount) and wrapper are the entry's too.
    assert shipped.normalize_kwargs == {"norm_obs": False, "norm_reward": True, "gamma": hyperparameters["gamma"]}
    assert 'norm_obs=False, norm_reward=True, gamma=HYPERPARAMETERS["gamma"]' in source
    assert "wrapper_class=popgym_observation" in source
    task = "popgym-RepeatPreviousEasy-v0"
    assert type(shipped.env_wrapper(gym.make(task))) is type(popgym_observation(gym.make(task)))


def _python_blocks(markdown: str) -> list[str]:
    return [block.split("```", 1)[0] for block in markdown.split("```python\n")[1:]]


def test_readme_and_training_doc_code_runs_against_the_current_api(tmp_path, monkeypatch):
    """The Python blocks of README.md and docs/training.md run as written (with a training budget of one rollout)."""
    pytest.importorskip("mujoco")
    import sb3_ais

    blocks = [
        (name, block) for name in ("README.md", "docs/training.md") for block in _python_blocks((ROOT / name).read_text())
    ]
    assert len(blocks) >= 2
    monkeypatch.chdir(tmp_path)
    for name, block in blocks:
        tree = ast.parse(block)  # valid Python
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.module == "sb3_ais":
                assert all(hasattr(sb3_ais, alias.name) for alias in node.names), name
        exec(compile(block.replace("1_000_000", "512"), name, "exec"), {})
    assert (tmp_path / "aisppo_hopper.zip").exists() and (tmp_path / "aisppo_hopper" / "vecnormalize.pkl").exists()
