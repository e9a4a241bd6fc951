"""The study declarations' format (benchmarks/studies.py): per-row and per-task seeds, jobs_of, task folders."""

from pathlib import Path

import pytest

from tests.helpers import benchmark_script

ROOT = Path(__file__).resolve().parents[1]


def _studies():
    return benchmark_script("studies")


BASE = """
kind: study
description: A study.
results: {results}
seeds: [0, 1, 2]
budget: 1000
eval_freq: 100
eval_episodes: 2
tasks:
  A-v0:
  B-v0: {{budget: 500, results: {other}}}
"""


def _load(tmp_path: Path, rows: str, extra: str = ""):
    path = tmp_path / "s.yml"
    path.write_text(BASE.format(results=tmp_path / "mine", other=tmp_path / "other") + "rows:\n" + rows + extra)
    return _studies().load_study(path)


def test_rows_run_their_own_seeds_and_tasks_into_the_tasks_folders(tmp_path):
    study = _load(
        tmp_path,
        """
  full: {config: ppo}
  short: {config: ppo, seeds: [0]}
  per_task: {config: ppo, seeds: {B-v0: [1]}, tasks: [B-v0]}
""",
    )
    jobs = [(row.name, task.env, seed) for row, task, seed in study.jobs()]
    assert jobs[:4] == [("full", "A-v0", 0), ("short", "A-v0", 0), ("full", "B-v0", 0), ("short", "B-v0", 0)]  # seeds first
    assert ("short", "A-v0", 1) not in jobs and ("per_task", "B-v0", 1) in jobs and ("per_task", "B-v0", 0) not in jobs
    assert len(jobs) == 3 * 2 + 2 + 1
    task_b = study.task("B-v0")
    assert task_b.budget == 500 and study.folder(study.row("full"), task_b) == tmp_path / "other"
    assert study.folder(study.row("full"), study.task("A-v0")) == tmp_path / "mine"
    cell = next(c for c in study.cells() if c.row.name == "per_task")
    assert cell.paths() == [tmp_path / "other" / "per_task__B-v0__1.json"] and cell.runs


def test_rows_that_show_other_jobs_are_not_run_there(tmp_path):
    study = _load(
        tmp_path,
        f"""
  shipped:
    config: ais_ppo
    results_from: {{B-v0: {tmp_path / "elsewhere"}}}
    jobs_of: {{A-v0: probe}}
  reference: {{config: ppo, results_from: {{default: {tmp_path / "elsewhere"}}}}}
""",
    )
    assert study.jobs() == []  # shipped: A-v0 is the probe's jobs, B-v0 another folder's; reference: all another's
    cells = {(c.row.name, c.task.env): c for c in study.cells()}
    assert cells[("shipped", "A-v0")].source == "probe" and cells[("shipped", "A-v0")].folder == tmp_path / "mine"
    assert cells[("shipped", "B-v0")].source == "shipped" and cells[("shipped", "B-v0")].folder == tmp_path / "elsewhere"
    assert not any(c.runs for c in cells.values())


def test_a_misspelt_report_setting_is_named(tmp_path):
    with pytest.raises(ValueError, match=r"unknown report settings \['popgym_tabel'\]"):
        _load(tmp_path, "  r: {config: ppo}\n", extra="report: {popgym_tabel: true}\n")


def test_a_rule_check_that_names_a_row_the_study_lacks_is_refused(tmp_path):
    check = "rule_check: {function: one_change_choice, entry: r, candidates: [r, r_longer], seeds: [0]}\n"
    with pytest.raises(ValueError, match=r"rule_check names rows the study does not have: \['r_longer'\]"):
        _load(tmp_path, "  r: {config: ppo}\n", extra=check)
    assert _load(tmp_path, "  r: {config: ppo}\n  r_longer: {config: ppo}\n", extra=check).rule_check["entry"] == "r"


def test_a_probe_row_carries_its_rule_and_a_probe_needs_one(tmp_path):
    probe_row = "  p: {config: ppo, rule: 'adopted if ahead.', outcome: 'adopted.'}\n"
    study = _load(tmp_path, probe_row, extra="report: {mmer: true}\ntitle: A probe\n")
    assert study.row("p").rule == "adopted if ahead." and study.row("p").outcome == "adopted."
    assert study.title == "A probe" and study.report == {"mmer": True} and study.outcome is None
    text = (tmp_path / "s.yml").read_text().replace("kind: study", "kind: probe")
    (tmp_path / "s.yml").write_text(text)
    assert _studies().load_study(tmp_path / "s.yml").kind == "probe"  # the row's rule is the probe's
    (tmp_path / "s.yml").write_text(text.replace(", rule: 'adopted if ahead.'", ""))
    with pytest.raises(ValueError, match="a probe needs its rule"):
        _studies().load_study(tmp_path / "s.yml")


@pytest.mark.parametrize(
    "rows, message",
    [
        ("  r: {config: ppo, seeds: {C-v0: [0]}}\n", "row r's seeds names tasks the study does not have"),
        ("  r: {config: ppo, jobs_of: {C-v0: x}}\n", "row r's jobs_of names tasks the study does not have"),
        ("  r: {config: ppo, colour: red, size: 3}\n", "row r needs a config and takes only"),
        ("  r: {config: ppo, tasks: [C-v0]}\n", "row r names tasks the study does not have"),
    ],
)
def test_malformed_rows_are_named(tmp_path, rows, message):
    with pytest.raises(ValueError, match=message):
        _load(tmp_path, rows)


def test_every_declaration_loads_and_names_its_rows_once():
    studies = _studies().load_studies()
    assert {"learning_100k", "mujoco_300k", "memory_500k", "popgym_selection_200k", "memory_probes_500k"} <= set(studies)
    for study in studies.values():
        names = [row.name for row in study.rows]
        assert len(names) == len(set(names)) and study.tasks and study.seeds, study.name
        if study.kind != "study":
            assert study.rule or any(row.rule for row in study.rows), study.name


def test_a_task_may_train_with_the_shared_memory_entry(tmp_path):
    path = tmp_path / "s.yml"
    text = BASE.format(results=tmp_path / "mine", other=tmp_path / "other").replace("A-v0:", "A-v0: {memory_entry: true}")
    path.write_text(text + "rows:\n  full: {config: ppo}\n")
    study = _studies().load_study(path)
    assert study.task("A-v0").memory_entry is True and study.task("B-v0").memory_entry is False
    path.write_text(text.replace("memory_entry: true", "memory_entry: 'yes'") + "rows:\n  full: {config: ppo}\n")
    with pytest.raises(ValueError, match="task A-v0's memory_entry must be true or false, got 'yes'"):
        _studies().load_study(path)


def test_an_aggregate_compares_only_declared_rows_of_every_task(tmp_path):
    rows = "  a: {config: ppo}\n  b: {config: ppo}\n  some: {config: ppo, tasks: [A-v0]}\n"
    aggregate = "report:\n  aggregate: {{ours: {ours}, against: [{against}]}}\n"
    # The verdict may be declared before ours's row is.
    assert _load(tmp_path, rows, aggregate.format(ours="pending", against="a, b")).report["aggregate"]["ours"] == "pending"
    with pytest.raises(ValueError, match=r"aggregate names rows the study does not have: \['c'\]"):
        _load(tmp_path, rows, aggregate.format(ours="a", against="b, c"))
    with pytest.raises(ValueError, match=r"\['some'\] run on some tasks only"):
        _load(tmp_path, rows, aggregate.format(ours="a", against="some"))


def test_an_aggregates_checks_reread_a_declared_verdict_and_say_why(tmp_path):
    rows = "  a: {config: ppo}\n  b: {config: ppo}\n"
    aggregate = "report:\n  aggregate: {{ours: a, against: [b], {reading}checks: [{check}]}}\n"
    check = "{score: late, why: less noisy}"
    loaded = _load(tmp_path, rows, aggregate.format(reading="reading: interval, ", check=check))
    assert loaded.report["aggregate"]["checks"] == [{"score": "late", "why": "less noisy"}]
    with pytest.raises(ValueError, match="checks re-read the declared verdict, which needs reading: interval"):
        _load(tmp_path, rows, aggregate.format(reading="", check=check))
    with pytest.raises(ValueError, match=r"each of checks is \{score, why\}, got \{'score': 'late'\}"):
        _load(tmp_path, rows, aggregate.format(reading="reading: interval, ", check="{score: late}"))
