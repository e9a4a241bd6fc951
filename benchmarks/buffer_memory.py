"""
Peak resident memory of AISPPO's rollout buffer on an image environment (84x84x3 observations).

Builds ``CnnAISGRUPolicy`` on random images and runs one rollout of ``--n-steps`` steps (with ``--update``, also
one one-epoch update); reports the peak RSS above the imports (Linux ``clear_refs``, as ``throughput.py --memory``).
The buffer keeps the observations in their own dtype (uint8 here: 21 KiB per image).

    python benchmarks/buffer_memory.py --n-steps 2048 [--update]
"""

import argparse
import sys
from pathlib import Path

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.env_util import make_vec_env

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from sb3_ais import AISPPO
from tests.helpers import SpaceEnv


def _status_mib(field: str) -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1]) / 1024
    raise RuntimeError(f"{field} not in /proc/self/status")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--n-steps", type=int, default=2048)
    parser.add_argument("--update", action="store_true", help="also run the update (otherwise the rollout only)")
    args = parser.parse_args()
    th.set_num_threads(1)
    image = spaces.Box(0, 255, (84, 84, 3), np.uint8)
    env = make_vec_env(lambda: SpaceEnv(image, spaces.Discrete(2)), n_envs=1, seed=0)
    Path("/proc/self/clear_refs").write_text("5")  # reset the high-water mark to the current RSS
    baseline = _status_mib("VmRSS")
    model = AISPPO("CnnAISGRUPolicy", env, n_steps=args.n_steps, batch_size=256, n_epochs=1, seed=0)
    if not args.update:
        model.train = lambda: None  # the rollout (and its buffer) only
    model.learn(args.n_steps)
    peak = _status_mib("VmHWM")
    copy_mib = model.rollout_buffer.observations.nbytes / 2**20
    what = "with the update" if args.update else "rollout only"
    print(f"n_steps {args.n_steps}, {what}: peak RSS {peak:.0f} MiB, {peak - baseline:.0f} MiB above the imports")
    print(f"one copy of the rollout's observations ({model.rollout_buffer.observations.dtype}): {copy_mib:.0f} MiB")


if __name__ == "__main__":
    main()
