"""The examples run as they are (with a short budget)."""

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
