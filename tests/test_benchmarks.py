"""The learning runner (benchmarks/learning.py), its job files, and the committed results against the studies and Makefile."""

import argparse
import itertools
import json
import os
import re
import shlex
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import torch

from tests.helpers import benchmark_script, evaluated_entry, fake_result

ROOT = Path(__file__).resolve().parents[1]


def test_learning_runner_skips_finished_jobs(tmp_path):
    fake_result(tmp_path, "ppo", 0, 1.0)
    done = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "learning.py"), "--algos", "ppo", "--envs", "Fake-v0", "--seeds", "0",
         "--budget", "3000", "--eval-freq", "1000", "--results", str(tmp_path)], check=True, capture_output=True, text=True,
    )  # fmt: skip
    assert "0 jobs to run" in done.stdout
    assert np.isclose(json.loads((tmp_path / "ppo__Fake-v0__0.json").read_text())["returns"][-1][0], 1.0)


def test_a_row_named_as_a_runner_configuration_takes_no_other_settings(monkeypatch):
    learning = benchmark_script("learning")
    studies = learning.load_studies()
    study = studies["memory_test"]
    row = study.row("ppo_frame_stack_16")
    # As if the declaration gave the frame-stacked row overrides: the runner would run its name's configuration.
    changed = replace(study, rows=(replace(row, overrides=("n_steps:64",)),))
    monkeypatch.setattr(learning.variants, "load_studies", lambda: {"memory_test": changed})
    with pytest.raises(ValueError, match=r"'ppo_frame_stack_16' .* takes no overrides"):
        learning.study_rows()


def test_a_result_file_of_other_settings_is_not_taken_for_the_declared_job(tmp_path, monkeypatch):
    learning = benchmark_script("learning")
    (tmp_path / "s.yml").write_text(
        f"kind: study\ndescription: d\nresults: {tmp_path / 'results'}\nseeds: [0]\nbudget: 6000\neval_freq: 1000\n"
        "eval_episodes: 2\ntasks:\n  Fake-v0:\nrows:\n  ppo: {config: ppo}\n"
    )
    monkeypatch.setattr(learning, "load_studies", lambda: {"s": learning.load_study(tmp_path / "s.yml")})
    args = learning.build_parser().parse_args(["--study", "s"])
    assert len(learning.study_todo(args, set())) == 1
    fake_result(tmp_path / "results", "ppo", 0, 1.0)  # budget 3000: a job of another study's settings
    with pytest.raises(SystemExit, match=r"budget, eval_freq, eval_episodes \(3000, 1000, 2\); study s declares"):
        learning.study_todo(args, set())


def test_a_truncated_result_file_is_a_job_to_run_again(tmp_path):
    learning = benchmark_script("learning")
    fake_result(tmp_path, "ppo", 0, 1.0)
    whole = tmp_path / "ppo__Fake-v0__0.json"
    assert learning.is_finished(whole)
    whole.write_text(whole.read_text()[:40])  # as a job killed mid-write would have left it before writes were atomic
    assert not learning.is_finished(whole) and not learning.is_finished(tmp_path / "missing.json")


@pytest.mark.parametrize(
    "arguments, message",
    [
        (["--jobs", "0"], "--jobs must be at least 1"),
        (["--budget", "1000", "--eval-freq", "2000"], "--eval-freq <= --budget"),
        (["--algos", "ppo_frame_stack_1"], "unknown algorithm 'ppo_frame_stack_1'"),
        (["--algos", "ppo_mlp"], "unknown algorithm 'ppo_mlp'"),
        (["--shard", "1/2"], "--shard not read without --study"),
        # (The runner here always gives --results.)
        (["--study", "memory_test", "--budget", "1000"], "--budget, --results not read with --study"),
        (["--study", "memory_test", "--eval-freq=10"], "--eval-freq, --results not read with --study"),
    ],
)
def test_learning_runner_rejects_bad_arguments(tmp_path, arguments, message):
    runner = [sys.executable, str(ROOT / "benchmarks" / "learning.py"), "--algos", "ppo", "--envs", "Fake-v0"]
    failed = subprocess.run([*runner, "--results", str(tmp_path), *arguments], capture_output=True, text=True)
    assert failed.returncode != 0 and message in failed.stderr


def _makefile_learning_runs(targets: list[str]) -> list[argparse.Namespace]:
    """The parsed arguments of every ``benchmarks/learning.py`` command the Makefile's targets run (``make -n``)."""
    printed = subprocess.run(["make", "-n", *targets], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    parser = benchmark_script("learning").build_parser()
    runs: list[argparse.Namespace] = []
    for command in printed.replace("\\\n", " ").splitlines():
        if "benchmarks/learning.py" not in command or command.lstrip().startswith("#"):
            continue
        words = shlex.split(command)
        runs.append(parser.parse_args(words[words.index("benchmarks/learning.py") + 1 :]))
    return runs


def _makefile_jobs() -> set[tuple[str, str, int, int, str]]:
    """(algo, env, seed, budget, results folder) of every job the Makefile's benchmark targets run."""
    # Every benchmark target, so that a new one cannot be left out of the check.
    targets = re.findall(r"^(benchmark-[\w-]+):", (ROOT / "Makefile").read_text(), flags=re.MULTILINE)
    jobs: set[tuple[str, str, int, int, str]] = set()
    studies = benchmark_script("studies").load_studies()
    for args in _makefile_learning_runs(targets):
        if args.study:
            jobs |= {
                (row.name, task.env, seed, task.budget, str(studies[args.study].folder(row, task).relative_to(ROOT)))
                for row, task, seed in studies[args.study].jobs()
            }
            continue
        folder = str((ROOT / args.results).resolve().relative_to(ROOT))
        jobs |= {
            (algo, env, seed, args.budget, folder) for algo, env, seed in itertools.product(args.algos, args.envs, args.seeds)
        }
    return jobs


def test_every_committed_job_is_one_the_makefile_runs():
    # "How to reproduce": each result file is the output of a job a `make benchmark-*` target would run.
    jobs = _makefile_jobs()
    missing = []
    for path in sorted((ROOT / "benchmarks" / "results").glob("*/*.json")):
        record = json.loads(path.read_text())
        if "algo" not in record:  # throughput and four-state files
            continue
        key = (record["algo"], record["env"], record["seed"], record["budget"], str(path.parent.relative_to(ROOT)))
        if key not in jobs:
            missing.append(key)
    assert not missing, f"job files no Makefile target produces: {missing}"


def test_reference_policies_cover_the_memory_studys_popgym_tasks():
    # The grey reference lines of the memory table and figure are looked up by task: a task the study runs but the
    # script skips would lose its reference silently.
    (run,) = _makefile_learning_runs(["benchmark-memory"])
    study = benchmark_script("studies").load_studies()[run.study]
    study_envs = {task.env for task in study.tasks if task.env.startswith("popgym-")}
    assert study_envs and study_envs == set(benchmark_script("reference_policies").POPGYM_ENVS)
    test = benchmark_script("studies").load_studies()["memory_test"]
    assert {task.env for task in test.tasks} == set(benchmark_script("reference_policies").TEST_POPGYM_ENVS)


def _declared_job_files() -> dict[Path, list[tuple[str, int]]]:
    """Every job file a declared study shows (its own or another's): path -> [(study, budget)]."""
    files: dict[Path, list[tuple[str, int]]] = {}
    for study in benchmark_script("studies").load_studies().values():
        for cell in study.cells():
            for path in cell.paths():
                files.setdefault(path, []).append((study.name, cell.task.budget))
    return files


def test_every_committed_result_belongs_to_a_declared_study():
    # A result file no declaration names is one no report section reads and no `make` line reruns.
    declared = _declared_job_files()
    orphans = []
    for path in sorted((ROOT / "benchmarks" / "results").glob("*/*.json")):
        record = json.loads(path.read_text())
        if "algo" not in record:  # throughput and four-state files
            continue
        if not any(budget == record["budget"] for _, budget in declared.get(path, [])):
            orphans.append(str(path.relative_to(ROOT)))
    assert not orphans, f"result files of no declared study (declare them in benchmarks/studies/): {orphans}"


def test_every_job_of_a_finished_study_has_its_file():
    # A study is finished once its declaration has an outcome: every job it shows (its own, and those of other
    # studies it reads) is then committed, with the declared budget and seed; a job stopped once a rule was decided
    # is not declared (the row's seeds say which ran).
    missing = []
    for study in benchmark_script("studies").load_studies().values():
        if not study.outcome:
            continue
        for cell in study.cells():
            for seed, path in zip(cell.seeds, cell.paths()):
                if not path.exists():
                    missing.append(f"{study.name}: {path.relative_to(ROOT)}")
                    continue
                record = json.loads(path.read_text())
                declared = (cell.task.budget, seed, cell.task.env, cell.task.memory_entry)
                if (record["budget"], record["seed"], record["env"], record.get("memory_entry", False)) != declared:
                    missing.append(f"{study.name}: {path.relative_to(ROOT)} is not the declared job ({record['budget']})")
    assert not missing, missing


def _declared_rows_on_tasks():
    """(study, row, task) for each row of each declared study on each task it runs on, once whatever its seeds."""
    for study in benchmark_script("studies").load_studies().values():
        for row, task in {(row.name, task.env): (row, task) for row, task, _ in study.jobs()}.values():
            yield study, row, task


def test_every_declared_job_has_a_configuration():
    # Each job a study runs resolves to an rl-zoo algorithm and overrides (a VARIANTS name, a frame stack or a row
    # declared with its config and overrides), on every task it runs on.
    learning = benchmark_script("learning")
    for study, row, task in _declared_rows_on_tasks():
        zoo_algo, overrides = learning.overrides_for(row.name, task.env, task.memory_entry)
        assert zoo_algo in learning.CONFIG and all(isinstance(o, str) for o in overrides), (study.name, row.name)


def test_every_declared_aisppo_job_gets_a_weight_only_in_the_coupled_mode():
    # AISPPO refuses ais_coef with the AIS detached: a row that detaches the AIS on an entry that sets the weight (the
    # memory entry's 3) unsets it, or its jobs could not run again.
    from sb3_ais.ais_ppo.checks import check_ais_coef

    learning = benchmark_script("learning")
    refused = []
    for study, row, task in _declared_rows_on_tasks():
        zoo_algo, overrides = learning.overrides_for(row.name, task.env, task.memory_entry)
        if zoo_algo not in ("ais_ppo", "ais_ppo_paper"):
            continue
        entry = evaluated_entry(learning.variants.config_entry(zoo_algo, task.env, task.memory_entry), overrides)
        try:
            check_ais_coef(entry.get("ais_coef"), entry.get("policy_kwargs", {}).get("detach_ais", True))
        except ValueError:
            refused.append((study.name, row.name, task.env))
    assert not refused, refused


def test_shipped_rows_are_read_from_the_six_task_declaration():
    # learning.py's SHIPPED_VARIANTS and ADOPTED_PROBES are mujoco_300k.yml's `jobs_of` of AISPPO's row, split by
    # whether the row is a factor-study variant; that study runs no ais_ppo job where another row's jobs stand in.
    learning = benchmark_script("learning")
    study = benchmark_script("studies").load_studies()["mujoco_300k"]
    row = study.row("ais_ppo")
    assert {**learning.SHIPPED_VARIANTS, **learning.ADOPTED_PROBES} == row.jobs_of
    assert set(learning.SHIPPED_VARIANTS.values()) <= set(learning.FACTORS)
    assert {task.env for r, task, _ in study.jobs() if r.name == "ais_ppo"} == {"Ant-v5"}


def test_training_returns_are_binned_by_the_steps_at_which_episodes_ended(tmp_path):
    learning = benchmark_script("learning")
    header = '#{"t_start": 0, "env_id": "X"}\nr,l,t\n'
    # Env 0: episodes of 3 and 5 steps ending at wall times 1 and 4; env 1: one of 4 steps ending at time 2.
    (tmp_path / "0.monitor.csv").write_text(header + "1.0,3,1.0\n2.0,5,4.0\n")
    (tmp_path / "1.monitor.csv").write_text(header + "-3.0,4,2.0\n")
    files = sorted(tmp_path.glob("*.monitor.csv"))
    # In wall-time order the episodes end at 3, 7 and 12 steps in all.
    assert learning.training_episode_returns(files, np.array([4, 8, 12, 16])) == [1.0, -3.0, 2.0, None]
    assert learning.training_episode_returns(files, np.array([12])) == [0.0]


def test_a_job_writes_its_curve_wall_time_and_machine(tmp_path):
    """One tiny rl-zoo job end to end: the record holds the evaluations and says where and with what it ran."""
    learning = benchmark_script("learning")
    message = learning.run_job("ppo", "CartPoleNoVel-v1", 0, budget=512, eval_freq=256, eval_episodes=2, results=tmp_path)
    assert message.startswith("done"), message
    record = json.loads(learning.result_path("ppo", "CartPoleNoVel-v1", 0, tmp_path).read_text())
    assert record["timesteps"] == [256, 512] and len(record["returns"]) == 2 and len(record["returns"][0]) == 2
    # CartPole's untrained episodes last tens of steps: some end in each interval, each returns its length.
    assert len(record["training_returns"]) == 2 and all(1 <= r <= 256 for r in record["training_returns"])
    assert record["wall_seconds"] > 0 and record["command"].startswith("python -m sb3_ais.zoo train --algo ppo")
    assert isinstance(record["uncommitted_changes"], bool) and not list(tmp_path.glob("*.partial"))
    # Its file there, a second call (another worker's copy of the job list) does not run it again.
    assert learning.run_job(
        "ppo", "CartPoleNoVel-v1", 0, budget=512, eval_freq=256, eval_episodes=2, results=tmp_path
    ).startswith("skipped")
    machine = record["machine"]
    assert machine["logical_cpus"] == os.cpu_count() and machine["versions"]["torch"] == torch.__version__
    assert machine["versions"]["stable_baselines3"] and len(machine["date"]) == len("2026-01-01")
