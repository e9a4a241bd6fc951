"""The README's generated parts (reporting/readme.py): MuJoCo and memory tables, job counts, readings and verdict bullets."""

import dataclasses
import json
from pathlib import Path

import pytest

from tests.helpers import declared_study, fake_result, reporting_module

ROOT = Path(__file__).resolve().parents[1]

_reporting = reporting_module


MUJOCO_FRESH = """
kind: study
title: Fresh seeds
description: Two rows, one of them on one task only.
results: {results}
seeds: [3, 4, 5]
budget: 3000
eval_freq: 1000
eval_episodes: 2
tasks:
  A-v0:
  B-v0:
rows:
  ppo: {{config: ppo, label: PPO with a long label}}
  ais_ppo: {{config: ais_ppo, label: AISPPO, tasks: [A-v0]}}
report:
  readme_table: {{labels: {{ppo: PPO}}}}
"""


def test_the_declared_reading_is_ahead_level_or_behind_by_a_band_and_waits_for_every_seed(tmp_path):
    records_module = _reporting("records")
    readings = _reporting("readings")
    readme = _reporting("readme")
    results = tmp_path / "results"
    for seed in (3, 4, 5):
        fake_result(results, "ppo", seed, 100.0, env="A-v0")  # final returns 100.5
        fake_result(results, "ais_ppo", seed, 110.0, env="A-v0")  # 110.5: within 10% of 100.5
        fake_result(results, "ppo", seed, 100.0, env="B-v0")
    for seed in (3, 4):
        fake_result(results, "ais_ppo", seed, 300.0, env="B-v0")
    rule = "  readings: {{ours: ais_ppo, against: [ppo], level_within: 0.1, why: The rule.}}\n"
    declaration = MUJOCO_FRESH.format(results=results).replace("tasks: [A-v0]", "tasks: [A-v0, B-v0]") + rule.format()
    study = declared_study(tmp_path, declaration)
    runs, _, _ = records_module.study_records(study)
    lines = readings.reading_lines(study, runs, ["A-v0", "B-v0"])
    assert lines == [
        "The rule.",
        "",
        "- `ais_ppo` vs `ppo`: level on 1 (A-v0 110 vs 100); not all seeds yet on 1 (B-v0 300 vs 100)",
    ]
    fake_result(results, "ais_ppo", 5, 90.0, env="B-v0")  # median 300.5 with every seed: ahead
    runs, _, _ = records_module.study_records(study)
    assert readings.reading_lines(study, runs, ["A-v0", "B-v0"])[-1] == (
        "- `ais_ppo` vs `ppo`: ahead on 1 (B-v0 300 vs 100); level on 1 (A-v0 110 vs 100)"
    )
    # The README's table carries the same readings in a last column, named after the rule.
    assert readme.readme_return_table(study, runs) == [
        "| task | PPO | AISPPO | AISPPO's reading (level: ±10%) |",
        "|---|---|---|---|",
        "| A-v0 | 100 | 110 | level with PPO |",
        "| B-v0 | 100 | 300 | ahead of PPO |",
    ]


def test_readme_mujoco_table_ends_with_the_declared_aggregate_over_the_complete_tasks(tmp_path):
    records_module = _reporting("records")
    readme = _reporting("readme")
    results = tmp_path / "results"
    for seed in (3, 4, 5):
        fake_result(results, "ppo", seed, 100.0, env="A-v0")  # final returns 100.5
        fake_result(results, "ais_ppo", seed, 100.0 + 10.05 * seed, env="A-v0")  # 130.65, 140.7, 150.75
    # An aggregate compares rows of every task (a row of some would shrink the others' aggregate to those).
    declaration = MUJOCO_FRESH.format(results=results).replace(", tasks: [A-v0]", "")
    study = declared_study(tmp_path, declaration + "  aggregate: {ours: ais_ppo, against: [ppo], normalise_by: ppo}\n")
    runs, _, _ = records_module.study_records(study)
    # A-v0 is complete, B-v0 (no job yet) is not: the IQM of PPO-normalised finals, AISPPO's 1.30, 1.40, 1.50.
    assert readme.readme_return_table(study, runs)[-2:] == [
        "| **IQM** (1 of 2 tasks) | 1.00 [1.00, 1.00] | 1.40 [1.30, 1.50] |",
        "| **P(AISPPO ends above)** | 1.00 [1.00, 1.00] |  |",  # every run above every one of PPO's
    ]
    assert readme.readme_aggregate_rows(study, {}, {"ppo": "PPO", "ais_ppo": "AISPPO"}, 0) == []  # nothing complete


def test_the_readme_reading_cell_groups_rows_by_reading_and_waits_for_complete_ones():
    readme = _reporting("readme")
    names = {"ppo": "PPO", "gru_ppo": "GRU-PPO", "other": "Other"}
    readings = {
        "ppo": {"A-v0": ("ahead", 2.0, 1.0), "B-v0": ("not all seeds yet", 2.0, 1.0)},
        "gru_ppo": {"A-v0": ("level", 2.0, 1.9), "B-v0": ("cannot separate", 1.0, 1.0)},
        "other": {"A-v0": ("ahead", 2.0, 1.0)},
    }
    assert readme.readme_reading_cell(readings, "A-v0", names) == "ahead of PPO, Other; level with GRU-PPO"
    assert readme.readme_reading_cell(readings, "B-v0", names) == "not separable from GRU-PPO"
    assert readme.readme_reading_cell({"ppo": {"B-v0": ("not all seeds yet", 2.0, 1.0)}}, "B-v0", names) == ("seeds missing")
    assert readme.readme_reading_cell(readings, "C-v0", names) == "seeds missing"  # no row started there


def test_readme_mujoco_table_marks_missing_seeds_jobs_and_tasks(tmp_path):
    readme = _reporting("readme")
    results = tmp_path / "results"
    for seed in (3, 4, 5):
        fake_result(results, "ppo", seed, 100.0 * seed, env="A-v0")  # final returns 300.5, 400.5, 500.5
    fake_result(results, "ais_ppo", 3, 1000.0, env="A-v0")
    study = declared_study(tmp_path, MUJOCO_FRESH.format(results=results), name="fresh")
    # The declared short name where there is one, else the row's label; "*": seeds missing; "—": not the row's task.
    assert readme.readme_return_table(study) == [
        "| task | PPO | AISPPO |",
        "|---|---|---|",
        "| A-v0 | 400 | 1000* |",
        "| B-v0 | not run | — |",
    ]
    # The README's table and count of the study, between their markers; the text around them stays.
    text = (
        "# T\n\nDone: <!-- begin: fresh job count -->0 of 9.<!-- end: fresh job count --> Then.\n\n"
        "<!-- begin: fresh table -->\n| task | old |\n|---|---|\n<!-- end: fresh table -->\n\n- After.\n"
    )
    table = "\n".join(readme.readme_return_table(study))
    assert readme.write_readme(text, {study.name: study}) == (
        "# T\n\nDone: <!-- begin: fresh job count -->**Incomplete**: 4 of its 9 jobs so far.<!-- end: fresh job count -->"
        f" Then.\n\n<!-- begin: fresh table -->\n{table}\n<!-- end: fresh table -->\n\n- After.\n"
    )
    with pytest.raises(ValueError, match="'<!-- begin: fresh table -->' is missing"):
        readme.write_readme("# T\n\n| task | old |\n", {study.name: study})


def test_job_count_says_complete_only_when_every_job_has_finished():
    readme = _reporting("readme")
    assert readme.job_count(9, 9) == "Complete: 9 of its 9 jobs."
    assert readme.job_count(3, 9) == "**Incomplete**: 3 of its 9 jobs so far."


def test_the_readmes_generated_parts_are_those_of_the_committed_results():
    """The README's tables, counts and bullets between markers are what make report writes from the job files."""
    records, readme = _reporting("records"), _reporting("readme")
    text = (ROOT / "README.md").read_text()
    parts = readme.readme_parts(records.STUDIES)
    assert set(parts) == {
        "mujoco_fresh table", "mujoco_fresh job count", "memory_test table", "memory_test job count",
        "mujoco_recurrent_fresh readings", "ais_weight weight curve", "memory_equal_500k verdict",
        "mujoco_entries_fresh pair", "pomdp_test_300k table", "pomdp_test_300k hidden state",
    }  # fmt: skip
    # memory_test declares readme_table: {mmer: false} (29 of its jobs lack training episodes): the deterministic
    # evaluation alone, a caption, a header, a rule, six test tasks and the mean.
    memory = parts["memory_test table"]
    assert memory.startswith("Deterministic evaluation") and memory.count("| **normalised mean** |") == 1
    assert sum(line.startswith("| ") and "normalised" not in line and "task" not in line for line in memory.split("\n")) == 6
    assert len(parts["mujoco_fresh table"].split("\n")) == 2 + 6 + 2  # header, rule, six tasks, the aggregate's rows
    assert readme.write_readme(text, records.STUDIES) == text
    # Without the setting, POPGym's MMER comes first, then the evaluation.
    study = records.STUDIES["memory_test"]
    both = readme.popgym_readme_table(dataclasses.replace(study, report={**study.report, "readme_table": {}}))
    assert both[0].startswith("MMER (POPGym's") and sum("| **normalised mean** |" in line for line in both) == 2


def test_the_readme_readings_line_words_each_rows_reading_and_replaces_its_own_bullet(tmp_path):
    records_module = _reporting("records")
    readme = _reporting("readme")
    results = tmp_path / "results"
    for seed in (3, 4, 5):
        fake_result(results, "ppo", seed, 100.0, env="A-v0")  # final returns 100.5
        fake_result(results, "ais_ppo", seed, 130.0, env="A-v0")  # 130.5: ahead by more than 10%
    fake_result(results, "ais_ppo", 3, 130.0, env="B-v0")  # B-v0: one seed of one row
    readings = "  readings: {ours: ais_ppo, against: [ppo], level_within: 0.1, why: The rule.}\n"
    line = "  readme_line: {lead: 'PPO, seeds 3-5', labels: {ais_ppo: Ours}}\n"
    declaration = MUJOCO_FRESH.format(results=results).replace("tasks: [A-v0]", "tasks: [A-v0, B-v0]") + readings + line
    study = declared_study(tmp_path, declaration)
    runs, finished, declared = records_module.study_records(study)
    words = "ahead on A-v0 (130 vs 100), seeds missing on B-v0."
    bullet = [f"- PPO, seeds 3-5, 7 of its 12 jobs: Ours vs PPO with a long label: {words}"]  # Ours vs each row
    assert readme.readme_readings_line(study, runs, finished, declared) == bullet
    # Between its markers, indented so that the list stays one list: the bullet, the bullets around it unchanged.
    without_table = declared_study(tmp_path, declaration.replace("  readme_table: {labels: {ppo: PPO}}\n", ""), name="line")
    text = "- First.\n  <!-- begin: line readings -->\n- PPO, old text\n  more.\n  <!-- end: line readings -->\n- Last.\n"
    assert readme.write_readme(text, {"line": without_table}) == text.replace("- PPO, old text\n  more.", "\n".join(bullet))
    # B-v0 declared a stand-still band, every run of both rows in it for the full episode: not separable there.
    for seed in (3, 4, 5):
        for algo in ("ppo", "ais_ppo"):
            fake_result(results, algo, seed, 900.0, env="B-v0")  # last half's evaluations: 450, 900.5
            path = results / f"{algo}__B-v0__{seed}.json"
            path.write_text(json.dumps({**json.loads(path.read_text()), "episode_lengths": [[1000, 1000]] * 3}))
    bad = declared_study(
        tmp_path, declaration.replace("labels: {ais_ppo: Ours}", "against: [gru_ppo], labels: {ais_ppo: Ours}")
    )
    with pytest.raises(ValueError, match="names rows its readings do not read against"):
        readme.readme_readings_line(bad, runs, finished, declared)
    still = "  stand_still: {B-v0: {episode_length: 1000, returns: [400, 1100], why: standing}}\n"
    study = declared_study(tmp_path, declaration + still)
    runs, finished, declared = records_module.study_records(study)
    assert readme.readme_readings_line(study, runs, finished, declared) == [
        "- PPO, seeds 3-5, 12 of its 12 jobs: Ours vs PPO with a long label: ahead on A-v0 (130 vs 100), "
        "not separable on B-v0",
        "  (900 vs 900).",
    ]


def test_the_readme_pair_bullet_reads_the_pair_rule_per_task_and_waits_for_every_seed(tmp_path):
    records_module = _reporting("records")
    readme = _reporting("readme")
    results = tmp_path / "results"
    rows = "rows:\n  ppo: {{config: ppo, label: PPO}}\n  ais_ppo: {{config: ais_ppo, label: AISPPO}}\n"
    pair = "  pair: {ours: ais_ppo, theirs: ppo, seeds: [3, 4, 5]}\n  readme_pair: {lead: Pair, labels: {ais_ppo: Ours}}\n"
    head = MUJOCO_FRESH[: MUJOCO_FRESH.index("rows:")] + rows + "report:\n"
    declaration = head.format(results=results) + pair
    for seed in (3, 4, 5):
        fake_result(results, "ppo", seed, 100.0, env="A-v0")
        fake_result(results, "ais_ppo", seed, 130.0, env="A-v0")  # final and late returns both higher: ahead
        # B-v0: a higher final return but a lower mean of the evaluations (the first one's 300): not separated.
        fake_result(results, "ppo", seed, 100.0, env="B-v0", best=300.0)
        if seed != 5:
            fake_result(results, "ais_ppo", seed, 110.0, env="B-v0")
    study = declared_study(tmp_path, declaration)
    runs, finished, declared = records_module.study_records(study)
    # Seed 5 of B-v0 is missing: the rule does not read B-v0 yet.
    bullet = "- Pair, 11 of its 12 jobs: Ours vs PPO: ahead on A-v0 (130 vs 100, P(Ours > PPO) 1.00); seeds missing on B-v0."
    assert readme.readme_pair_line(study, runs, finished, declared) == [bullet]
    fake_result(results, "ais_ppo", 5, 110.0, env="B-v0")
    runs, finished, declared = records_module.study_records(study)
    assert readme.readme_pair_line(study, runs, finished, declared) == [
        "- Pair, 12 of its 12 jobs: Ours vs PPO: ahead on A-v0 (130 vs 100, P(Ours > PPO) 1.00); not separated on B-v0 "
        "(110 vs",
        "  100, P(Ours > PPO) 1.00).",
    ]
    # Behind when both medians are lower.
    for seed in (3, 4, 5):
        fake_result(results, "ais_ppo", seed, 70.0, env="A-v0")
    runs, finished, declared = records_module.study_records(study)
    assert readme.readme_pair_line(study, runs, finished, declared)[0].startswith(
        "- Pair, 12 of its 12 jobs: Ours vs PPO: behind on A-v0 (70 vs 100, P(Ours > PPO) 0.00);"
    )
    without_pair = declared_study(tmp_path, declaration.replace(pair.split("\n")[0] + "\n", ""))
    with pytest.raises(ValueError, match="readme_pair reads the study's pair rule"):
        readme.readme_pair_line(without_pair, runs, finished, declared)


def test_the_readmes_recurrentppo_bullet_is_the_fresh_seeds_reading_from_the_committed_results():
    records = _reporting("records")
    readme = _reporting("readme")
    study = records.STUDIES["mujoco_recurrent_fresh"]
    runs, finished, declared = records.study_records(study)
    bullet = "\n".join(readme.readme_readings_line(study, runs, finished, declared))
    text = (ROOT / "README.md").read_text()
    assert bullet in text
    # Seeds 0-2 chose AISPPO's entries: their RecurrentPPO reading stays out of the README.
    assert "readme_line" not in records.STUDIES["mujoco_recurrent_300k"].report
    assert "mujoco_recurrent_300k.yml" not in text


def test_the_readme_verdict_waits_for_every_task_then_reads_each_rows_interval(tmp_path, monkeypatch):
    records_module = _reporting("records")
    readme = _reporting("readme")
    monkeypatch.setattr(_reporting("field_statistics"), "BOOTSTRAP_REPS", 200)  # the report's 2000 take a minute here
    results = tmp_path / "results"
    declaration = MUJOCO_FRESH.format(results=results).replace(", tasks: [A-v0]", "") + (
        "  aggregate: {ours: ais_ppo, against: [ppo], reading: interval}\n"
        "  readme_verdict: {lead: 'The probe', labels: {ppo: PPO}}\n"
    )
    for seed in (3, 4, 5):
        fake_result(results, "ppo", seed, 100.0, env="A-v0")
        fake_result(results, "ais_ppo", seed, 200.0 + seed, env="A-v0")
    study = declared_study(tmp_path, declaration)
    runs, finished, declared = records_module.study_records(study)
    # A-v0 alone is complete: however clear it is, the verdict is declared over both tasks.
    waiting = "- The probe, 6 of its 12 jobs: the declared verdict against each row once it and AISPPO have every seed of"
    assert readme.readme_verdict_line(study, runs, finished, declared) == [f"{waiting} every task."]
    for seed in (3, 4, 5):
        fake_result(results, "ppo", seed, 100.0 + seed, env="B-v0")
        fake_result(results, "ais_ppo", seed, 90.0 + seed, env="B-v0")
    runs, finished, declared = records_module.study_records(study)
    # Every AISPPO run above every PPO run on A, below on B: P = 1/2 in every resample, and the interval holds 0.5.
    assert readme.readme_verdict_line(study, runs, finished, declared) == [
        "- The probe, 12 of its 12 jobs: by P(AISPPO > row) [95% CI] of final returns, level with PPO (0.50 [0.50, 0.50])."
    ]
    # A declared check follows, read on its own score: the means of the last evaluations order the runs as their final
    # returns do (every AISPPO run above on A, below on B), so it reads level too.
    checked = declared_study(
        tmp_path, declaration.replace("reading: interval}", "reading: interval, checks: [{score: late, why: x}]}")
    )
    assert readme.readme_verdict_line(checked, runs, finished, declared) == [
        "- The probe, 12 of its 12 jobs: by P(AISPPO > row) [95% CI] of final returns, level with PPO (0.50 [0.50, 0.50]).",
        "  Checks, by means of the last evaluations, level with PPO (0.50 [0.50, 0.50]).",
    ]
    with pytest.raises(ValueError, match="reading: interval"):
        readme.readme_verdict_line(declared_study(tmp_path, declaration.replace(", reading: interval", "")), runs, 12, 12)
