"""
Whether two checkouts train the same numbers: a short run through the zoo (as a benchmark job runs, one thread) and
a hash of the trained policy's parameters. The code rule's fingerprint (code_identity.py) says whether the code is the
same; this says whether other code still trains the same, bit for bit, for the first few updates. Equal hashes are
necessary, not sufficient, for equal runs; a different hash means the runs' numbers differ from the start.

    git worktree add ../sb3-ais-766e508 766e508  # the other commit, checked out beside this one
    python benchmarks/training_fingerprint.py --algo gru_ppo --env Humanoid-v5 --steps 4096 --seed 3 \
        --checkouts . ../sb3-ais-766e508

With ``--expect HASH`` it exits 1 unless every checkout gives that hash: as a ``git bisect run`` test it finds the
first commit that changed a row's numbers (docs/findings.md, "a rounding-level change moves a seed").
"""

import argparse
import hashlib
import io
import os
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

import torch as th


def parameter_hash(model_zip: Path) -> str:
    """
    :param model_zip: a model saved by SB3 (``policy.pth`` inside)
    :return: the sha256 of its policy's parameters as a set of tensors (each tensor's shape and float64 bytes, in
        sorted order), not of their names: a commit that renames a module (e2a83be's split) trains the same numbers
    """
    with zipfile.ZipFile(model_zip) as archive:
        state = th.load(io.BytesIO(archive.read("policy.pth")), map_location="cpu")
    tensors = []
    for tensor in state.values():
        tensor = tensor.detach().to(th.float64).contiguous()
        tensors.append(hashlib.sha256(f"{tuple(tensor.shape)}".encode() + tensor.numpy().tobytes()).hexdigest())
    return hashlib.sha256("".join(sorted(tensors)).encode()).hexdigest()


def trained_hash(checkout: Path, algo: str, env: str, steps: int, seed: int) -> str:
    """
    :param checkout: a checkout of this repository (its ``sb3_ais`` and shipped yml are the code that trains)
    :param algo: ``ais_ppo`` or ``gru_ppo``
    :param env: the task (its shipped entry)
    :param steps: environment steps to train
    :param seed: the seed
    :return: ``parameter_hash`` of the model the zoo saved
    :raises RuntimeError: with the zoo's output, if it saved no model
    """
    with tempfile.TemporaryDirectory() as folder:
        command = [
            sys.executable, "-m", "sb3_ais.zoo", "train", "--algo", algo, "--env", env, "-n", str(steps), "--seed",
            str(seed), "--num-threads", "1", "--device", "cpu", "-f", folder, "--verbose", "0",
            "--conf-file", f"sb3_ais/hyperparams/{algo}.yml",
        ]  # fmt: skip
        # The checkout's own package first on the path, whatever is installed.
        env_vars = {**os.environ, "PYTHONPATH": str(checkout.resolve())}
        result = subprocess.run(command, cwd=checkout, capture_output=True, text=True, env=env_vars)
        saved = sorted(Path(folder).rglob(f"{env}.zip"))
        if not saved:
            raise RuntimeError(f"{checkout}: the zoo saved no model:\n{result.stdout[-2000:]}{result.stderr[-2000:]}")
        return parameter_hash(saved[0])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--algo", default="gru_ppo", choices=["ais_ppo", "gru_ppo"])
    parser.add_argument("--env", default="Humanoid-v5")
    parser.add_argument("--steps", type=int, default=4096)
    parser.add_argument("--seed", type=int, default=3)
    parser.add_argument("--checkouts", type=Path, nargs="+", default=[Path(".")])
    parser.add_argument("--expect", help="exit 1 unless every checkout's hash is this one (for git bisect run)")
    args = parser.parse_args()
    hashes = {checkout: trained_hash(checkout, args.algo, args.env, args.steps, args.seed) for checkout in args.checkouts}
    for checkout, value in hashes.items():
        print(f"{value}  {checkout}")
    if len(hashes) > 1:
        print("the same numbers" if len(set(hashes.values())) == 1 else "different numbers")
    if args.expect is not None and set(hashes.values()) != {args.expect}:
        sys.exit(1)


if __name__ == "__main__":
    main()
