"""A partially observed study beside the full tasks (benchmarks/reporting/full_task.py)."""

import importlib
import json
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))


def _module():
    return importlib.import_module("reporting.full_task")


def _run(seed: int, final: float, commit: str = "abc1234") -> dict:
    return {"seed": seed, "returns": [[0.0], [final]], "commit": commit}


def test_a_partially_observed_id_maps_to_its_full_task_and_nothing_else_does():
    module = _module()
    assert module.full_task("Hopper-P-v5") == "Hopper-v5" and module.full_task("HalfCheetah-V-v5") == "HalfCheetah-v5"
    with pytest.raises(ValueError, match="'Hopper-v5' is not a partially observed id"):
        module.full_task("Hopper-v5")


def test_the_share_kept_is_measured_from_the_random_policy_and_needs_a_full_task_above_it():
    module = _module()
    assert module.kept_share(partial=510.0, full=1010.0, random=10.0) == pytest.approx(0.5)
    assert module.kept_share(partial=-100.0, full=300.0, random=-300.0) == pytest.approx(1 / 3)  # negative returns
    assert module.kept_share(partial=5.0, full=10.0, random=10.0) is None


def test_the_table_reads_the_declared_row_of_the_full_study_with_its_commits(tmp_path):
    studies = importlib.import_module("studies")
    scores = tmp_path / "random.json"
    scores.write_text(json.dumps({"command": "random cmd", "scores": {"Hopper-v5": {"mean": 10.0}}}))
    study = studies.Study(
        name="partial",
        kind="study",
        description="",
        results=tmp_path,
        seeds=(3, 4, 5),
        tasks=(studies.Task("Hopper-P-v5", 1000, 10, 5),),
        rows=(studies.Row("gru", "gru_ppo", label="GRU"), studies.Row("frames", "ppo", label="frames")),
        report={"full_task": {"random_scores": str(scores), "rows": {"gru": ["fresh", "gru_ppo"]}}},
    )
    records = {
        "gru": {"Hopper-P-v5": [_run(3, 200.0), _run(4, 510.0), _run(5, 900.0), _run(9, -1.0)]},  # seed 9 not declared
        "frames": {"Hopper-P-v5": [_run(3, 100.0)]},
    }
    full = {"fresh": {"gru_ppo": {"Hopper-v5": [_run(3, 1010.0, "766e508"), _run(4, 1010.0, "04d0a12")]}}}
    lines = _module().full_task_lines(study, records, ["Hopper-P-v5"], full)
    assert "`random cmd`" in lines[0]
    assert lines[4] == "| Hopper-P-v5 | GRU | 510 (3) | 1010 (2; `fresh`, 04d0a12, 766e508) | 50% |"
    assert lines[5] == "| Hopper-P-v5 | frames | 100 (1) | — | — |"


def test_a_row_that_ran_another_entry_on_one_task_reads_that_task_from_a_study_that_ran_the_same_entry():
    module = _module()
    source = {"Ant-v5": ["entries", "ais_ppo"], "default": ["fresh", "ais_ppo"]}
    assert module.full_task_source(source, "Ant-v5") == ("entries", "ais_ppo")
    assert module.full_task_source(source, "Hopper-v5") == ("fresh", "ais_ppo")
    assert module.full_task_source({"Ant-v5": ["entries", "ais_ppo"]}, "Hopper-v5") is None
    assert module.full_task_source(["fresh", "gru_ppo"], "Ant-v5") == ("fresh", "gru_ppo")
