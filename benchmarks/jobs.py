"""
One benchmark job: train (algo, env, seed) through ``python -m sb3_ais.zoo train`` and write its result file (the
evaluation curve, the training episodes' returns, the command, the commit, the code's fingerprint and the machine).
"""

import datetime
import json
import os
import platform
import shlex
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from code_identity import fingerprint, library_versions
from variants import CONFIG, ZOO_NAMES, overrides_for

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
RESULTS = HERE / "results" / "learning"


def result_path(algo: str, env: str, seed: int, results: Path = RESULTS) -> Path:
    return results / f"{algo}__{env}__{seed}.json"


def run_job(
    algo: str,
    env: str,
    seed: int,
    budget: int,
    eval_freq: int,
    eval_episodes: int,
    results: Path,
    memory_entry: bool = False,
    code: tuple[tuple[str, ...], bool] | None = None,
) -> str:
    """
    Train one (algo, env, seed) job with rl-zoo and write its evaluation curve as JSON.

    :param algo: a benchmark algorithm (see ``variant``)
    :param env: the env id
    :param seed: the seed
    :param budget: environment steps
    :param eval_freq: steps between evaluations
    :param eval_episodes: episodes per evaluation
    :param results: the folder the result file goes to
    :param memory_entry: train with the config file's shared memory entry (``sb3_ais.zoo train --memory-entry``)
    :param code: for a study that declares its rows' code: (the row's code paths, whether a change of code was
        allowed); the job records the fingerprint of those paths (``code_identity``)
    :return: a line saying how the job ended
    """
    out = result_path(algo, env, seed, results)
    if is_finished(out):  # another worker finished it since the job list was made
        return f"skipped {out.name}: already finished"
    # Read before the job: the checkout may move on during a job of hours.
    commit, uncommitted = _commit(), _has_uncommitted_changes()
    code_record = {}
    if code is not None:
        paths, allowed = code
        code_record = {
            "code_paths": list(paths),
            "code_fingerprint": fingerprint(list(paths), library_versions()),
            "code_change_allowed": allowed,
        }
    zoo_algo, overrides = overrides_for(algo, env, memory_entry)
    with tempfile.TemporaryDirectory(prefix=f"{algo}_{env}_{seed}_") as log_folder:
        command = [
            sys.executable, "-m", "sb3_ais.zoo", "train", "--algo", ZOO_NAMES.get(zoo_algo, zoo_algo), "--env", env,
            "-n", str(budget),
            "--seed", str(seed), "--eval-freq", str(eval_freq), "--eval-episodes", str(eval_episodes),
            "--n-eval-envs", "1", "--num-threads", "1", "--device", "cpu", "-f", log_folder,
            "--conf-file", str(CONFIG[zoo_algo].relative_to(ROOT)), "--verbose", "0",
        ]  # fmt: skip
        if memory_entry:
            command.append("--memory-entry")
        if overrides:
            command += ["-params", *overrides]
        start = time.time()
        # Run from the repository root (the one this script is in), so that its sb3_ais is the code that runs.
        completed = subprocess.run(command, capture_output=True, text=True, cwd=ROOT)
        wall = time.time() - start
        if completed.returncode != 0:
            (results / f"{out.stem}.log").write_text(completed.stdout + completed.stderr)
            return f"FAILED {out.name} (see {out.stem}.log)"
        evaluations = next(Path(log_folder).rglob("evaluations.npz"))
        data = np.load(evaluations)
        training_returns = training_episode_returns(sorted(Path(log_folder).rglob("*.monitor.csv")), data["timesteps"])
    record = {
        "algo": algo,
        "zoo_algo": ZOO_NAMES.get(zoo_algo, zoo_algo),
        "overrides": overrides,
        "memory_entry": memory_entry,
        "env": env,
        "seed": seed,
        "budget": budget,
        "eval_freq": eval_freq,
        "eval_episodes": eval_episodes,
        "timesteps": data["timesteps"].tolist(),
        "returns": data["results"].tolist(),
        "episode_lengths": data["ep_lengths"].tolist(),
        # The training episodes (the stochastic policy that collects the rollouts; the evaluation takes its mode).
        "training_returns": training_returns,
        # Training and evaluation together, as a user waits for them (report.py's steps/s is budget / wall_seconds).
        "wall_seconds": wall,
        "commit": commit,
        # Edits to tracked files at the job's start: the commit alone is then not the code that ran.
        "uncommitted_changes": uncommitted,
        **code_record,
        # The same job's wall time differs between days by up to 3.5x (docs/findings.md); the host is part of the result.
        "machine": machine_description(),
        # As a reader runs it from the repository root (the job ran the same from a snapshot of `commit`).
        "command": "python " + shlex.join(command[1:]).replace(log_folder, "<tmp>"),
    }
    # Written whole, then renamed: a job killed mid-write leaves no truncated file that would count as finished.
    partial = out.with_name(out.name + ".partial")
    partial.write_text(json.dumps(record))
    os.replace(partial, out)
    return f"done {out.name} in {wall:.0f}s, final mean return {np.mean(data['results'][-1]):.1f}"


def training_episode_returns(monitor_files: list[Path], timesteps: np.ndarray) -> list[float | None]:
    """
    Mean return of the training episodes that ended in each evaluation interval (the policy as it samples its
    actions; the studies' evaluations take the mode of its action distribution).

    :param monitor_files: the training envs' Monitor files (``<rank>.monitor.csv``: a JSON line, then ``r,l,t`` rows)
    :param timesteps: the evaluations' steps; interval i holds the episodes that ended after ``timesteps[i-1]`` steps
        (summed over the envs, in the order they ended) and by ``timesteps[i]``
    :return: one mean per evaluation, None for an interval in which no episode ended
    """
    episodes = []
    for path in monitor_files:
        rows = path.read_text().splitlines()[2:]  # the JSON header and the column names
        episodes += [(float(t), float(r), int(length)) for r, length, t in (row.split(",")[:3] for row in rows)]
    episodes.sort()  # by wall time, the order in which the steps were taken across envs
    ends = np.cumsum([length for _, _, length in episodes])
    returns = np.array([r for _, r, _ in episodes])
    means: list[float | None] = []
    start = 0
    for step in timesteps:
        stop = int(np.searchsorted(ends, step, side="right"))
        means.append(float(returns[start:stop].mean()) if stop > start else None)
        start = stop
    return means


def machine_description() -> dict[str, object]:
    """
    Where and with what a job ran, so that wall times from different days can be told apart.

    :return: date (UTC), the CPU as /proc/cpuinfo names it, logical CPUs, Python and the versions of the libraries
        whose code the job's time is spent in
    """
    cpu = platform.processor() or platform.machine()
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.exists():
        fields = dict(line.split(":", 1) for line in cpuinfo.read_text().splitlines() if ":" in line)
        fields = {key.strip(): value.strip() for key, value in fields.items()}
        cpu = f"{fields.get('model name', cpu)} (family {fields.get('cpu family', '?')}, model {fields.get('model', '?')})"
    return {
        "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d"),
        "cpu": cpu,
        "logical_cpus": os.cpu_count(),
        "python": platform.python_version(),
        "versions": library_versions(),
    }


def is_finished(path: Path) -> bool:
    """
    Whether a job's result file is there and whole (a file that does not parse is a job to run again).

    :param path: the result file
    :return: True if it exists and holds a JSON object
    """
    try:
        return isinstance(json.loads(path.read_text()), dict)
    except (FileNotFoundError, json.JSONDecodeError, UnicodeDecodeError):
        return False


def _has_uncommitted_changes() -> bool:
    """Whether tracked files differ from the commit (untracked files, e.g. results, do not count)."""
    result = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=HERE, capture_output=True, text=True)
    return bool(result.stdout.strip())


def _commit() -> str:
    """The git commit of the code that ran (the benchmark may run from a snapshot worktree)."""
    result = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=HERE, capture_output=True, text=True)
    return result.stdout.strip() or "unknown"
