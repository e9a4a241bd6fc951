"""The report (benchmarks/report.py, benchmarks/reporting/) on synthetic job files and on the committed ones."""

import dataclasses
import json
import subprocess
import sys
from pathlib import Path

import pytest

from tests.helpers import fake_result, reporting_module

ROOT = Path(__file__).resolve().parents[1]
REPORT = [sys.executable, str(ROOT / "benchmarks" / "report.py")]


_reporting = reporting_module


def _study(tmp_path: Path, text: str, name: str = "probe"):
    """A study declared in ``text`` (YAML, with the budget of the fake job files), loaded as the runner loads it."""
    _reporting("records")  # puts benchmarks/ on the path
    from studies import load_study

    path = tmp_path / f"{name}.yml"
    path.write_text(text)
    return load_study(path)


def test_report_writes_table_and_figures(tmp_path):
    results = tmp_path / "results"
    results.mkdir()
    for seed in range(3):
        fake_result(results, "ppo", seed, 10.0 + seed)
        fake_result(results, "ais_ppo", seed, 20.0 + seed)
    out, figures = tmp_path / "RESULTS.md", tmp_path / "figures"
    subprocess.run(
        [*REPORT, "--results", str(results), "--figures", str(figures), "--output", str(out)], check=True, capture_output=True,
    )  # fmt: skip
    text = out.read_text()
    assert "| Fake-v0 | AISPPO (shipped defaults) | 3 | 21.5 |" in text  # median over seeds of the last evaluation means
    assert "| Fake-v0 | PPO (MLP) | 3 | 11.5 |" in text
    assert "| not recorded | 3000 |" in text  # the fake files carry no episode lengths
    assert (figures / "learning_Fake-v0_3k.png").exists() and (figures / "learning_overview.png").exists()


def test_report_memory_section_scores_mmer_and_calls_wins_ties_losses(tmp_path):
    results, memory = tmp_path / "results", tmp_path / "memory"
    results.mkdir(), memory.mkdir()
    for seed in range(3):
        fake_result(results, "ppo", seed, 10.0)
        # MMER = max over evaluations of the mean over episodes: the first evaluation's mean is `best`.
        fake_result(memory, "ais_ppo", seed, -0.9, env="popgym-A-v0", best=0.8)
        fake_result(memory, "ppo_lstm", seed, -0.9, env="popgym-A-v0", best=0.5)
        fake_result(memory, "ppo_frame_stack_4", seed, -0.9, env="popgym-A-v0", best=0.78)
        fake_result(memory, "ais_ppo", seed, -0.9, env="popgym-B-v0", best=0.1)
        fake_result(memory, "ppo_lstm", seed, -0.9, env="popgym-B-v0", best=0.6)
    out, figures = tmp_path / "RESULTS.md", tmp_path / "figures"
    subprocess.run(
        [*REPORT, "--results", str(results), "--figures", str(figures), "--output", str(out), "--memory", str(memory),
         "--novel", str(results)], check=True, capture_output=True,
    )  # fmt: skip
    text = out.read_text()
    # Final return: mean of the last evaluation (-0.9, 0.1) = -0.4; wall 1, 2, 3 s -> 3000 / 2 steps/s median.
    # The memory study's own label of its AISPPO row (the memory entry of its commits), not the MuJoCo studies'.
    assert "| popgym-A-v0 | AISPPO (former entry, detached) | 3 | -0.40 (-0.40 – -0.40) | 0.80 | 1500 | 2 |" in text
    assert "| popgym-A-v0 | RecurrentPPO (LSTM) | 3 | -0.40 (-0.40 – -0.40) | 0.50 |" in text
    assert "- vs RecurrentPPO (LSTM): wins 1 (A-v0 0.800 vs 0.500), ties 0, losses 1 (B-v0 0.100 vs 0.600)" in text
    assert "- vs PPO, 4 frames: wins 0, ties 1 (A-v0 0.800 vs 0.780), losses 0" in text
    assert "- AISPPO (former entry, detached): 0.450" in text and "- RecurrentPPO (LSTM): 0.550" in text
    assert "not on every POPGym task yet: PPO (MLP); PPO, 4 frames; PPO, 16 frames; GRU-PPO" in text
    assert (figures / "memory_overview.png").exists()


def test_memory_rows_short_of_seeds_are_shown_but_not_compared(tmp_path):
    results, memory = tmp_path / "results", tmp_path / "memory"
    results.mkdir(), memory.mkdir()
    fake_result(results, "ppo", 0, 10.0)
    for seed in range(3):
        fake_result(memory, "ais_ppo", seed, -0.9, env="popgym-A-v0", best=0.8)
        fake_result(memory, "ppo", seed, -0.9, env="popgym-A-v0", best=0.1)
    for seed in range(2):  # RecurrentPPO has two of the three seeds
        fake_result(memory, "ppo_lstm", seed, -0.9, env="popgym-A-v0", best=0.9)
    out = tmp_path / "RESULTS.md"
    subprocess.run(
        [*REPORT, "--results", str(results), "--figures", str(tmp_path), "--output", str(out), "--memory", str(memory),
         "--novel", str(results)], check=True, capture_output=True,
    )  # fmt: skip
    text = out.read_text()
    # Every row keeps its own seeds (the complete rows are not cut down to RecurrentPPO's two).
    assert "| popgym-A-v0 | AISPPO (former entry, detached) | 3 |" in text
    assert "| popgym-A-v0 | RecurrentPPO (LSTM) | 2 |" in text
    assert "left out of the comparisons below until they have them: A-v0 / RecurrentPPO (LSTM) (seeds [0, 1])" in text
    # (The memory section alone: the declared studies' sections that follow read the committed results.)
    memory_section = text.split("## Memory tasks")[1].split("\n## ")[0]
    assert "- vs RecurrentPPO" not in memory_section
    assert "- vs PPO (MLP): wins 1 (A-v0 0.800 vs 0.100)" in memory_section


PROBE = """
kind: probe
title: A probe
description: One change at a time beside the memory study's rows.
results: {probes}
seeds: [0, 1]
budget: 3000
eval_freq: 1000
eval_episodes: 2
tasks:
  popgym-A-v0:
  popgym-B-v0:
rows:
  gru_ppo:
    config: gru_ppo
    label: GRU-PPO (from the memory study)
    results_from: {{default: {memory}}}
  ais_ppo:
    config: ais_ppo
    label: AISPPO (from the memory study)
    results_from: {{default: {memory}}}
  popgym_undetached:
    config: popgym_undetached
    label: AISPPO with PPO's gradients into the GRU too
    tasks: [popgym-A-v0]
    rule: adopted if its median MMER is above AISPPO's.
report:
  mmer: former
rule: No rule but the row's own.
"""


def test_study_section_shows_the_studys_rows_beside_its_references(tmp_path):
    sections = _reporting("study_section")
    memory, probes = tmp_path / "memory", tmp_path / "probes"
    for seed in range(3):  # the memory study's third seed is not this study's
        fake_result(memory, "ais_ppo", seed, -0.9, env="popgym-A-v0", best=0.1)
        fake_result(memory, "gru_ppo", seed, -0.5, env="popgym-A-v0", best=0.5)
        fake_result(memory, "ais_ppo", seed, -0.9, env="popgym-B-v0", best=0.1)  # a task without probes: not shown
    study = _study(tmp_path, PROBE.format(probes=probes, memory=memory))
    assert sections.study_section(study) == []  # none of its own jobs has finished
    fake_result(probes, "popgym_undetached", 0, -0.4, env="popgym-A-v0", best=0.6)
    fake_result(probes, "popgym_undetached", 1, -0.4, env="popgym-A-v0", best=0.6)
    text = "\n".join(sections.study_section(study))
    assert text.startswith("## A probe\n\nOne change at a time beside the memory study's rows.\n\nRule (written before")
    assert "- `popgym_undetached` (popgym-A-v0): adopted if its median MMER is above AISPPO's. Outcome: not yet." in text
    assert "Outcome: not yet." in text and "Jobs finished so far" not in text  # both of its own jobs are there
    # Its jobs recorded no training episodes: the former MMER, named so.
    assert "Former MMER (the best of the deterministic evaluations" in text
    assert "median over seeds: `gru_ppo` A-v0 0.50; `ais_ppo` A-v0 0.10; `popgym_undetached` A-v0 0.60." in text
    assert "| `popgym_undetached`: AISPPO with PPO's gradients into the GRU too |" in text and "B-v0" not in text
    # Final return: the mean of the last evaluation's episodes (final, final + 1): -0.4 + 0.5 for the probe; POPGym
    # tasks only, so two decimals; the references on the study's seeds 0-1 only.
    assert "GRU too | 0.10 (0.10 – 0.10) [0.10, 0.10] |" in text
    assert "| `ais_ppo`: AISPPO (from the memory study) | -0.40 (-0.40 – -0.40) [-0.40, -0.40] |" in text
    assert text.count("--algo popgym_undetached") == 2 and "--algo ais_ppo" not in text  # references: commands elsewhere


MEMORY_TEST = """
kind: study
title: A memory test
description: Two rows on tasks that chose nothing.
results: {results}
seeds: [10, 11, 12]
budget: 30000
eval_freq: 10000
eval_episodes: 2
tasks:
  popgym-A-v0:
  popgym-B-v0:
rows:
  ppo_lstm: {{config: ppo_lstm, label: The LSTM row}}
  ais_ppo: {{config: ais_ppo, label: The memory default}}
report:
  popgym_table: true
"""


def test_a_studys_popgym_tables_read_popgyms_mmer_and_the_last_evaluations_and_call_wins_ties_losses(tmp_path):
    readme, sections = _reporting("readme"), _reporting("study_section")
    results = tmp_path / "results"
    # Evaluation means of a fake run: best, final / 2, final + 0.5 (here -0.9: best, -0.45, -0.4); the training
    # episodes' 10k-step means are other numbers, so that a table reading the evaluations would show.
    for seed in (10, 11, 12):
        fake_result(results, "ais_ppo", seed, -0.9, env="popgym-A-v0", best=0.8, training=[None, 0.7, 0.6])
        fake_result(results, "ppo_lstm", seed, -0.9, env="popgym-A-v0", best=0.5, training=[0.3, None, 0.4])
        fake_result(results, "ais_ppo", seed, -0.9, env="popgym-B-v0", best=0.2, training=[0.2, 0.1, None])
        # On B the LSTM row's seeds 11 and 12 ran before the runner recorded training episodes.
        fake_result(results, "ppo_lstm", seed, -0.9, env="popgym-B-v0", best=0.9, training=[0.23] if seed == 10 else [])
    study = _study(tmp_path, MEMORY_TEST.format(results=results) + "  readme_table: {}\n", name="memory")
    text = "\n".join(sections.study_section(study))
    # The study's labels, not another study's; PPO and frame-stacked PPO are not rows of this study.
    assert "| task | The LSTM row | The memory default |" in text
    # POPGym's MMER over the seeds that recorded it (walls: 1 + seed s, every job's); the mean needs every seed.
    assert "median over the seeds whose jobs recorded it (2 of the 12 ran before the runner recorded" in text
    assert "| A | 0.40 (12s) | 0.70 (12s) |" in text and "| B | 0.23 (12s, 1 seed) | 0.20 (12s) |" in text
    assert "| **normalised mean** | — (seeds missing) | 0.45 (24s) |" in text
    # The deterministic evaluation: the mean of the last five (here all three) evaluations, every seed.
    assert "| A | -0.12 | -0.02 |\n| B | 0.02 | -0.22 |\n| **normalised mean** | -0.05 | -0.12 |" in text
    by_mmer, by_evaluation = text.split("AISPPO against each row by ")[1:]
    assert (
        by_mmer.startswith("MMER (POPGym)") and "- vs The LSTM row: wins 1 (A-v0 0.700 vs 0.400), ties 0, losses 0" in by_mmer
    )
    assert "- vs The LSTM row: wins 1 (A-v0 -0.017 vs -0.117), ties 0, losses 1 (B-v0 -0.217 vs 0.017)" in by_evaluation
    # The README's version: the two tables without seconds, a star where seeds are missing.
    tables = readme.popgym_readme_table(study)
    mmer_rows = ["| A | 0.40 | 0.70 |", "| B | 0.23* | 0.20 |", "| **normalised mean** | — | 0.45 |"]
    evaluation_rows = ["| A | -0.12 | -0.02 |", "| B | 0.02 | -0.22 |", "| **normalised mean** | -0.05 | -0.12 |"]
    assert "\n".join(mmer_rows) in "\n".join(tables) and tables[-3:] == evaluation_rows
    # make report writes those tables, and the study's job count, between the README's markers for them.
    assert readme.readme_parts({"memory": study}) == {
        "memory table": "\n".join(tables),
        "memory job count": "Complete: 12 of its 12 jobs.",
    }


def test_popgyms_mmer_is_the_default_and_the_former_one_a_declared_choice(tmp_path):
    metrics = _reporting("metrics")
    declaration = MEMORY_TEST.format(results=tmp_path)
    assert metrics.study_mmer(_study(tmp_path, declaration)) is metrics.POPGYM_MMER
    former = _study(tmp_path, declaration + "  mmer: former\n")
    assert metrics.study_mmer(former) is metrics.FORMER_MMER and "not POPGym's" in metrics.FORMER_MMER.name
    with pytest.raises(ValueError, match=r"report mmer is true .* or former .*, not 'popgym'"):
        metrics.study_mmer(_study(tmp_path, declaration + "  mmer: popgym\n"))
    # The deterministic evaluation is read as the mean of the last five evaluations, not their maximum.
    run = {"returns": [[0.0], [0.9], [0.1], [0.2], [0.3], [0.4]]}
    assert metrics.LATE_EVALUATION.score(run) == pytest.approx(0.38)


def test_study_section_counts_its_own_jobs_and_skips_another_budget(tmp_path):
    sections = _reporting("study_section")
    probes = tmp_path / "probes"
    fake_result(probes, "popgym_undetached", 0, -0.4, env="popgym-A-v0")
    other = json.loads((probes / "popgym_undetached__popgym-A-v0__0.json").read_text()) | {"budget": 9000, "seed": 1}
    (probes / "popgym_undetached__popgym-A-v0__1.json").write_text(json.dumps(other))  # not the declared job
    study = _study(tmp_path, PROBE.format(probes=probes, memory=tmp_path / "none"))
    text = "\n".join(sections.study_section(study))
    assert "Jobs finished so far: 1 of 2." in text and "[0.10] |" in text and "gru_ppo" not in text.split("|---|")[1]


PAIR = """
kind: probe
title: Two more seeds
description: Seeds 3 and 4 join the study's 0-2.
results: {extra}
seeds: [3, 4]
budget: 3000
eval_freq: 1000
eval_episodes: 2
tasks:
  Walker2d-v5:
report:
  joins: [{study}]
  pair: {{ours: ais_ppo_log_std_0, theirs: gru_ppo, seeds: [0, 1, 2, 3, 4]}}
rows:
  ais_ppo_log_std_0: {{config: ais_ppo_log_std_0, label: AISPPO}}
  gru_ppo: {{config: gru_ppo, label: GRU-PPO}}
rule: Ahead if both medians are above.
"""


def test_pair_reading_joins_the_other_studys_seeds_and_reads_only_the_full_set(tmp_path):
    sections = _reporting("study_section")
    study_folder, extra = tmp_path / "study", tmp_path / "extra"

    def write(folder, seeds, ais=(30.0, 0.0), gru=(20.0, 41.0)):  # (final, best) of each row's fake runs
        for seed in seeds:
            fake_result(folder, "ais_ppo_log_std_0", seed, ais[0], env="Walker2d-v5", best=ais[1])
            fake_result(folder, "gru_ppo", seed, gru[0], env="Walker2d-v5", best=gru[1])

    study = _study(tmp_path, PAIR.format(extra=extra, study=study_folder))
    write(study_folder, range(3))
    fake_result(study_folder, "ppo", 0, 99.0, env="Walker2d-v5")  # not one of the two rows
    fake_result(extra, "ais_ppo_log_std_0", 3, 30.0, env="Walker2d-v5")  # GRU-PPO's seed 3 has not run yet
    text = "\n".join(sections.study_section(study))
    assert "seeds [0, 1, 2] so far" in text and "[30, 30, 30, 30] |" in text and "--algo ppo " not in text
    assert "Jobs finished so far: 1 of 4." in text
    # Final returns 30.5 vs 20.5, but the means of the last evaluations, (0 + 15 + 30.5) / 3 against
    # (41 + 10 + 20.5) / 3, disagree with them.
    write(extra, (3, 4))
    text = "\n".join(sections.study_section(study))
    assert "(median final return 30 vs 20, last 5 evaluations 15 vs 24): not separated" in text
    assert "[30, 30, 30, 30, 30] |" in text and text.count("--algo gru_ppo") == 5
    assert "ends above one of `gru_ppo` (final returns, ties half): 1.00." in text
    for folder, seeds in ((study_folder, range(3)), (extra, (3, 4))):
        write(folder, seeds, ais=(30.0, 41.0), gru=(20.0, 0.0))
    assert "`ais_ppo_log_std_0` is ahead of `gru_ppo`" in "\n".join(sections.study_section(study))
    for folder, seeds in ((study_folder, range(3)), (extra, (3, 4))):
        write(folder, seeds, ais=(20.0, 0.0), gru=(30.0, 41.0))
    text = "\n".join(sections.study_section(study))
    assert "`ais_ppo_log_std_0` is behind `gru_ppo`" in text and "(final returns, ties half): 0.00." in text


SELECTION = """
kind: selection
description: One change at a time.
results: {folder}
seeds: [0, 1]
budget: 3000
eval_freq: 1000
eval_episodes: 2
tasks:
  popgym-A-v0:
report:
  last: 5
  margin: 0.05
  rounds:
    - {{against: ais_ppo, changes: [popgym_ais_and_features, popgym_lambda_07, popgym_sequence_64]}}
    - {{against: popgym_lambda_07, changes: [popgym_undetached]}}
rows:
  ais_ppo: {{config: ais_ppo}}
  popgym_ais_and_features: {{config: popgym_ais_and_features}}
  popgym_lambda_07: {{config: popgym_lambda_07}}
  popgym_sequence_64: {{config: popgym_sequence_64}}
  popgym_undetached: {{config: popgym_undetached}}
rule: The best change if it beats the entry by more than 0.05.
outcome: λ 0.7.
"""


def test_selection_scores_the_last_evaluations_and_chooses_by_its_rounds(tmp_path):
    aggregates = _reporting("aggregates")
    sections = _reporting("study_section")
    # Evaluation means of a fake run: best, final / 2, final + 0.5; with last=2 the score is the mean of the last two.
    for seed in range(2):
        fake_result(tmp_path, "ais_ppo", seed, 0.2, env="popgym-A-v0")
        fake_result(tmp_path, "popgym_lambda_07", seed, 0.6, env="popgym-A-v0")
        fake_result(tmp_path, "popgym_sequence_64", seed, 0.6, env="popgym-A-v0")
    record = json.loads((tmp_path / "ais_ppo__popgym-A-v0__0.json").read_text())
    assert aggregates.late_return(record, last=2) == pytest.approx((0.1 + 0.7) / 2)
    study = _study(tmp_path, SELECTION.format(folder=tmp_path), name="select")
    text = "\n".join(sections.study_section(study))
    assert text.startswith("## select\n") and "Outcome: λ 0.7." in text and "Jobs finished so far: 6 of 10." in text
    # Score with last 5 (all three evaluations): ais_ppo (1 + 0.1 + 0.7) / 3 = 0.6, λ 0.7 (1 + 0.3 + 1.1) / 3.
    assert "| `ais_ppo` | 0.600 | 0.600 |" in text and "| `popgym_lambda_07` | 0.800 | 0.800 |" in text
    assert "Round 1, against `ais_ppo`" in text and "**`popgym_lambda_07`**" in text  # ties with sequences of 64 at 0.8:
    # max() takes the first in declaration order
    assert "Not on every task yet: `popgym_ais_and_features`, `popgym_undetached`." in text
    assert "Round 2" not in text  # its change has not run
    for seed in range(2):
        fake_result(tmp_path, "popgym_undetached", seed, 0.62, env="popgym-A-v0")  # score 0.82: within the margin
    text = "\n".join(sections.study_section(study))
    assert "Round 2, against `popgym_lambda_07` (1 tasks, seeds [0, 1]): **`popgym_lambda_07`**" in text


def test_every_declared_study_with_results_has_a_section_in_results_md_order():
    assemble, records = _reporting("assemble"), _reporting("records")
    ordered = [study.name for study in assemble.ordered_studies()]
    assert ordered[: len(assemble.ORDER)] == list(assemble.ORDER)  # every study ORDER names is declared
    learning = {name for name, study in records.STUDIES.items() if study.report.get("section") == "learning"}
    assert set(ordered) | learning == set(records.STUDIES) and not set(ordered) & learning


def test_memory_rows_take_any_frame_stack_size_in_order():
    records = _reporting("records")
    rows = records.memory_rows({"ppo_frame_stack_8", "ais_ppo", "ppo_frame_stack_32"})
    stacks = ["ppo_frame_stack_4", "ppo_frame_stack_8", "ppo_frame_stack_16", "ppo_frame_stack_32"]
    assert rows == ["ppo", *stacks, "ppo_lstm", "gru_ppo", "ais_ppo"]
    assert records.label("ppo_frame_stack_8") == "PPO, 8 frames"
    assert records.legend_label("ppo_frame_stack_8", 1) == "PPO, 8 frames (1 seed)"
    assert records.legend_label("ais_ppo", 3, {"ais_ppo": "AISPPO (memory default)"}) == "AISPPO (memory default) (3 seeds)"


def test_labels_and_colours_come_from_the_declarations_in_their_order():
    records = _reporting("records")
    assert list(records.LABELS)[:4] == ["ppo", "ppo_lstm", "gru_ppo", "ais_ppo"]  # learning_100k's first rows
    assert records.LABELS["ais_ppo"] == "AISPPO (shipped defaults)" and records.COLORS["ais_ppo"] == "tab:red"
    assert records.LABELS["ais_ppo_matched_lr"].startswith("AISPPO with the AIS optimiser")  # a probe's row
    assert records.MAIN_FOLDERS == [ROOT / "benchmarks/results/learning", ROOT / "benchmarks/results/learning_300k"]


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
    study = _study(tmp_path, declaration)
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
    study = _study(tmp_path, declaration + "  aggregate: {ours: ais_ppo, against: [ppo], normalise_by: ppo}\n")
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
    study = _study(tmp_path, MUJOCO_FRESH.format(results=results), name="fresh")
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


def test_popgym_summary_table_ends_with_the_normalised_mean_of_complete_columns(tmp_path):
    memory, metrics = _reporting("memory"), _reporting("metrics")
    popgym = _reporting("popgym")
    records = _reporting("records")
    for seed in range(3):
        fake_result(tmp_path, "ais_ppo", seed, -0.9, env="popgym-A-v0", best=0.8)
        fake_result(tmp_path, "ais_ppo", seed, -0.9, env="popgym-B-v0", best=0.2)
        fake_result(tmp_path, "ppo_lstm", seed, -0.9, env="popgym-A-v0", best=0.5)
    fake_result(tmp_path, "ppo_lstm", 0, -0.9, env="popgym-B-v0", best=0.9)  # one seed of three on B
    lines = memory.popgym_summary_table(tmp_path)
    header, overall = ([c.strip() for c in line.strip("|").split("|")] for line in (lines[0], lines[-1]))
    cell = dict(zip(header, overall))
    # AISPPO: mean of the median MMERs (0.8 + 0.2) / 2; wall: median 2 s per task (1, 2, 3 s), summed over two tasks.
    assert cell["AISPPO (shipped defaults)"] == "0.50 (4s)" and overall[0] == "**normalised mean**"
    assert cell["RecurrentPPO (LSTM)"] == "— (seeds missing)"  # short of seeds on B: no mean over unequal seeds
    assert "| B |" in lines[3] and "0.90 (1s, 1 seed)" in lines[3]  # the task row still shows the partial column
    assert cell["PPO (MLP)"] == "— (seeds missing)"  # a column not run at all has no mean either
    # With the MMER of random actions: a last column, and its mean over the tasks where every task has one.
    records = records.read_by_algo_and_env(tmp_path)
    labels = {"ais_ppo": "AISPPO"}
    random = ("random actions", {"popgym-A-v0": -0.4, "popgym-B-v0": 0.2})
    lines, _ = popgym.popgym_summary_lines(records, labels, metrics.FORMER_MMER, random=random)
    assert lines[0].endswith("| AISPPO | random actions |") and lines[2].endswith("| 0.80 (2s) | -0.40 |")
    assert lines[-1] == "| **normalised mean** | 0.50 (4s) | -0.10 |"
    random = ("random actions", {"popgym-A-v0": -0.4})
    lines, _ = popgym.popgym_summary_lines(records, labels, metrics.FORMER_MMER, random=random)
    assert lines[3].endswith("| — |") and lines[-1].endswith("| — |")  # B has none: no mean


def test_report_shows_an_aliased_row_as_aisppos_row(tmp_path):
    main_table = _reporting("main_table")
    aliases = [main_table.Alias("Fake-v0", "ais_ppo", "ais_ppo_tuned_ppo_settings", tmp_path)]
    for seed in range(2):
        fake_result(tmp_path, "ppo", seed, 10.0)
        fake_result(tmp_path, "ais_ppo_tuned_ppo_settings", seed, 30.0)
        fake_result(tmp_path, "ais_ppo_tuned_ppo_settings", seed, 30.0, env="Other-v0")
    runs, _ = main_table.load([tmp_path], aliases)
    block = runs[("Fake-v0", 3000)]
    assert [r["seed"] for r in block["ais_ppo"]] == [0, 1] and len(block["ais_ppo_tuned_ppo_settings"]) == 2
    assert "ais_ppo" not in runs[("Other-v0", 3000)]  # aliased on its env only
    # From a folder not read (the factor study's): joins the blocks read, and no other.
    factors = tmp_path / "factors"
    fake_result(factors, "combo_norm_net", 0, 50.0, env="Other-v0")
    fake_result(factors, "combo_norm_net", 0, 50.0, env="Unread-v0")
    more = [*aliases, *(main_table.Alias(env, "ais_ppo", "combo_norm_net", factors) for env in ("Other-v0", "Unread-v0"))]
    runs, _ = main_table.load([tmp_path], more)
    assert [r["algo"] for r in runs[("Other-v0", 3000)]["ais_ppo"]] == ["ais_ppo"] and ("Unread-v0", 3000) not in runs
    fake_result(tmp_path, "ais_ppo", 0, 30.0)  # the same seed twice in AISPPO's row: an error, not a double count
    with pytest.raises(ValueError, match="both ais_ppo and ais_ppo_tuned_ppo_settings job files"):
        main_table.load([tmp_path], aliases)


def test_declared_aliases_are_aisppos_shipped_rows():
    main_table = _reporting("main_table")
    aliases = {(a.env, a.name): (a.source, a.folder.name) for a in main_table.declared_aliases()}
    assert aliases[("HalfCheetah-v5", "ais_ppo")] == ("combo_norm_net", "factors_300k")
    assert aliases[("Swimmer-v5", "ais_ppo")] == ("ais_ppo_tuned_ppo_settings", "learning_300k")
    assert ("Ant-v5", "ais_ppo") not in aliases  # its own jobs


def test_mujoco_win_loss_counts_tasks_with_every_seed_and_names_the_rest():
    report, aggregates = _reporting("main_table"), _reporting("aggregates")

    def rows(final: float, seeds: int) -> list[dict]:
        return [{"seed": seed, "returns": [[final, final]]} for seed in range(seeds)]

    budget = report.MUJOCO_BUDGET
    runs = {
        ("HalfCheetah-v5", budget): {"ais_ppo": rows(30.0, 3), "ppo": rows(20.0, 3)},
        ("Hopper-v5", budget): {"ais_ppo": rows(10.0, 3), "ppo": rows(20.0, 3), "gru_ppo": rows(5.0, 3)},
        ("Humanoid-v5", budget): {"ais_ppo": rows(50.0, 1), "ppo": rows(40.0, 1)},
    }
    ppo, gru_ppo, lstm = report.mujoco_win_loss(runs)
    assert ppo == (
        "- AISPPO vs PPO (MLP): ahead on 1 of 2 tasks run (HalfCheetah-v5 30 vs 20), behind on 1 (Hopper-v5 10 vs 20); "
        "not all seeds yet: Humanoid-v5 50 vs 40 on 1 seed; 3 of the six without both rows complete yet (Left out, above)."
    )
    assert gru_ppo.startswith("- AISPPO vs GRU-PPO: ahead on 1 of 1 tasks run (Hopper-v5 10 vs 5)")
    assert lstm == (
        "- AISPPO vs RecurrentPPO (LSTM): not run on any of the 3 tasks it runs on (HalfCheetah-v5, Hopper-v5, "
        "Walker2d-v5) for both yet."
    )
    runs[("Humanoid-v5", budget)]["ppo_lstm"] = rows(40.0, 3)  # not one of RecurrentPPO's tasks: not counted
    runs[("Hopper-v5", budget)]["ppo_lstm"] = rows(5.0, 3)
    assert report.mujoco_win_loss(runs)[2] == (
        "- AISPPO vs RecurrentPPO (LSTM): ahead on 1 of 1 tasks run (Hopper-v5 10 vs 5); 2 of the 3 tasks it runs on "
        "(HalfCheetah-v5, Hopper-v5, Walker2d-v5) without both rows complete yet (Left out, above)."
    )
    # With a band of 10% of the baseline's median a gap of 1 in 20 is level, one of 10 in 20 is not.
    runs[("HalfCheetah-v5", budget)]["ppo"] = rows(29.0, 3)
    assert report.mujoco_win_loss(runs, level_within=0.1)[0].startswith(
        "- AISPPO vs PPO (MLP): ahead on 0 of 2 tasks run, level on 1 (HalfCheetah-v5 30 vs 29), "
        "behind on 1 (Hopper-v5 10 vs 20)"
    )
    no_band = report.mujoco_win_loss(runs)[0]
    assert no_band.startswith("- AISPPO vs PPO (MLP): ahead on 1 of 2 tasks run (HalfCheetah-v5 30 vs 29)")
    runs[("HalfCheetah-v5", budget)]["ppo"] = rows(20.0, 3)
    del runs[("Humanoid-v5", budget)]["ppo_lstm"], runs[("Hopper-v5", budget)]["ppo_lstm"]
    # Scored by the last evaluations instead: a late lead that the final evaluation hides counts.
    runs[("HalfCheetah-v5", budget)]["ppo"] = [{"seed": r["seed"], "returns": [[90.0], [90.0], [1.0]]} for r in rows(0, 3)]
    final = report.mujoco_win_loss(runs)[0]
    assert final.startswith("- AISPPO vs PPO (MLP): ahead on 1 of 2 tasks run (HalfCheetah-v5 30 vs 1)")
    late = report.mujoco_win_loss(runs, score=aggregates.late_return)[0]
    assert late.startswith("- AISPPO vs PPO (MLP): ahead on 0 of 2 tasks run, behind on 2 (HalfCheetah-v5 30 vs 60; ")


def test_report_leaves_out_an_incomplete_row_instead_of_cutting_the_complete_ones(tmp_path):
    report = _reporting("main_table")
    for seed in range(3):
        fake_result(tmp_path, "ppo", seed, 10.0)
        fake_result(tmp_path, "ais_ppo", seed, 20.0)
    fake_result(tmp_path, "gru_ppo", 0, 15.0)
    runs, notes = report.load([tmp_path])
    block = runs[("Fake-v0", 3000)]
    assert sorted(block) == ["ais_ppo", "ppo"] and len(block["ppo"]) == 3
    assert any(
        "GRU-PPO: only seeds [0] finished (final returns 16), left out until the row has seeds [0, 1, 2]" in n for n in notes
    )
    # Seeds that are not the fullest row's are not complete either, however many there are.
    fake_result(tmp_path, "gru_ppo", 1, 15.0)
    fake_result(tmp_path, "gru_ppo", 3, 15.0)
    runs, notes = report.load([tmp_path])
    assert sorted(runs[("Fake-v0", 3000)]) == ["ais_ppo", "ppo"]
    assert any("only seeds [0, 1, 3] finished" in n for n in notes)


def test_learning_table_has_the_mean_of_the_last_evaluations_beside_the_final_return(tmp_path):
    report = _reporting("tables")
    for seed in range(3):
        fake_result(tmp_path, "ais_ppo", seed, 20.0 + seed)
    records = [json.loads(path.read_text()) for path in sorted(tmp_path.glob("*.json"))]
    # Seed s: evaluation means 1, (20 + s) / 2, 20.5 + s; all three are within the last LAST (5).
    (row,) = report.final_table("Fake-v0", {"ais_ppo": records})
    cells = [cell.strip() for cell in row.strip("|").split("|")]
    assert cells[3] == "21.5" and cells[6] == "11.0", cells


def test_command_list_names_a_job_shown_under_two_names_once(tmp_path):
    # An adopted probe's job files are also AISPPO's row (report.load): RESULTS.md lists each job's command once.
    report = _reporting("tables")
    fake_result(tmp_path, "ais_ppo_log_std_0", 0, 10.0)
    fake_result(tmp_path, "ais_ppo_log_std_0", 1, 12.0)
    records = [json.loads(path.read_text()) for path in sorted(tmp_path.glob("*.json"))]
    aliases = [{**record, "algo": "ais_ppo"} for record in records]
    lines = report.command_lines([*records, *aliases])
    assert lines == report.command_lines(records) and len(lines) == 2
    assert "--seed 0" in lines[0] and "--seed 1" in lines[1] and "(commit ?, 1 s)" in lines[0]


def test_memory_section_shows_the_reference_policies_in_its_table_and_figure(tmp_path):
    memory = _reporting("memory")
    folder = tmp_path / "memory"
    folder.mkdir()
    for seed in range(3):
        fake_result(folder, "ais_ppo", seed, -0.9, env="popgym-A-v0", best=0.8)
    reference_file = tmp_path / "reference.json"
    reference_file.write_text(json.dumps({
        "command": "python benchmarks/reference_policies.py --episodes 4",
        "returns": {"popgym-A-v0": {"uniform random": {"mean": -0.456, "standard_error": 0.012, "episodes": 4}}},
    }))  # fmt: skip
    figure = tmp_path / "memory.png"
    text = "\n".join(memory.memory_section(folder, tmp_path / "none", figure, reference_file))
    assert "| popgym-A-v0 | uniform random | -0.46 ± 0.01 | — | 4 |" in text  # no MMER with 4 episodes
    assert "`python benchmarks/reference_policies.py --episodes 4`" in text and figure.exists()
    assert "uniform random" not in "\n".join(memory.memory_section(folder, tmp_path / "none", figure, tmp_path / "no.json"))


def test_rerun_section_says_whether_returns_repeat_and_compares_one_days_times(tmp_path):
    memory = _reporting("memory")
    study, rerun = tmp_path / "study", tmp_path / "rerun"
    study.mkdir()
    rerun.mkdir()
    for algo, final in (("ppo_lstm", 0.5), ("ais_ppo", 0.7)):
        fake_result(study, algo, 0, final, env="popgym-A-v0")
        fake_result(rerun, algo, 0, final if algo == "ppo_lstm" else 0.6, env="popgym-A-v0")
    fake_result(rerun, "gru_ppo", 0, 0.1, env="popgym-A-v0")  # nothing to compare with: left out
    for folder, walls in ((study, {"ppo_lstm": 40.0, "ais_ppo": 12.0}), (rerun, {"ppo_lstm": 20.0, "ais_ppo": 5.0})):
        for algo, wall in walls.items():
            path = folder / f"{algo}__popgym-A-v0__0.json"
            record = json.loads(path.read_text()) | {"wall_seconds": wall, "commit": folder.name}
            if folder is rerun:
                record["machine"] = {"date": "2026-12-17", "cpu": "CPU A"}
            elif algo == "ais_ppo":
                record["machine"] = {"cpu": "CPU B"}  # the other job ran on another CPU kind: the table says so
            path.write_text(json.dumps(record))
    lines = memory.rerun_section(rerun, study)
    assert len(lines) == 4, lines  # header, separator, the two rows with a first run, slowest rerun first
    assert lines[2] == "| popgym-A-v0 | RecurrentPPO (LSTM) | 0 | yes | 40 (study) | 20 (rerun, 2026-12-17) | 2.00 | 1.00 |"
    assert lines[3].startswith(
        "| popgym-A-v0 | AISPPO (shipped defaults) | 0 | **no** (CPUs differ: CPU B / CPU A) | 12 (study) | 5 (rerun, "
        "2026-12-17)"
    )
    assert lines[3].endswith("| 2.40 | 0.25 |")
    assert memory.rerun_section(tmp_path / "nothing", study) == []


def test_training_returns_sit_beside_the_evaluations_and_older_jobs_are_left_out():
    popgym = _reporting("popgym")
    evaluation = [[-1.0, -1.0], [-0.8, -0.6], [-0.7, -0.5]]  # interval means -1.0, -0.7, -0.6
    records = {
        "ais_ppo": {"popgym-A-v0": [
            {"returns": evaluation, "training_returns": [None, -0.3, 0.1]},
            {"returns": evaluation, "training_returns": [-0.5, -0.1, 0.3]},
        ]},
        "ppo": {"popgym-A-v0": [{"returns": evaluation}]},  # run before learning.py recorded training episodes
    }  # fmt: skip
    lines = popgym.training_return_lines(records, ["popgym-A-v0"], last=2)
    # Late: seed 0 mean(-0.3, 0.1) = -0.1, seed 1 mean(-0.1, 0.3) = 0.1, median 0.0; best 0.1 and 0.3, median 0.2.
    assert "| `ais_ppo` | popgym-A-v0 | 2 | 0.00 | 0.20 | -0.65 | -0.60 |" in lines
    assert not any("`ppo`" in line for line in lines)
    assert popgym.training_return_lines({"ppo": records["ppo"]}, ["popgym-A-v0"]) == []


def test_a_task_no_row_has_learnt_is_named_beside_the_ties():
    popgym = _reporting("popgym")
    random_mmers = {"popgym-A-v0": -0.44, "popgym-B-v0": -0.44}  # uniform random's best of 50 noisy means
    medians = {
        "popgym-A-v0": {"ais_ppo": -0.44, "ppo": -0.40},  # both within 0.05 of random's MMER: not learnt by either
        "popgym-B-v0": {"ais_ppo": -0.44, "ppo": -0.35},  # one row 0.09 above it: learnt
        "popgym-C-v0": {"ais_ppo": -0.9, "ppo": -0.9},  # no reference: not judged
    }
    line = popgym.unlearnt_task_line(medians, random_mmers)
    assert line.startswith("No row with every seed has a median former MMER more than 0.05 above the former MMER of uniform")
    assert "A-v0 (best row -0.40, uniform random -0.44)" in line and "B-v0" not in line and "C-v0" not in line
    assert popgym.unlearnt_task_line({"popgym-A-v0": {"ais_ppo": -0.44}}, random_mmers) is None  # one row: nothing to tie


def test_stand_still_reading_says_when_a_task_cannot_separate_its_rows():
    aggregates = _reporting("aggregates")
    readings = _reporting("readings")

    def run(first_returns: float, late_returns: float, late_lengths: int) -> dict:
        # Four evaluations of two episodes; the last two are the half that is read.
        returns = [[first_returns] * 2] * 2 + [[late_returns] * 2] * 2
        return {"returns": returns, "episode_lengths": [[80, 80]] * 2 + [[late_lengths] * 2] * 2}

    still, fell, moved = run(200.0, 1000.0, 1000), run(200.0, 1000.0, 600), run(1000.0, 2400.0, 1000)
    assert aggregates.stands_still(still, 1000, 950, 1050)
    assert not aggregates.stands_still(fell, 1000, 950, 1050)  # return in the band but episodes cut short
    assert not aggregates.stands_still(moved, 1000, 950, 1050)  # full episodes, return above the band
    settings = {"episode_length": 1000, "returns": [950, 1050], "why": "standing"}
    tie = readings.stand_still_line("Hop-v0", settings, {"a": {"Hop-v0": [still, still]}, "b": {"Hop-v0": [still]}})
    assert "`a` 2 of 2, `b` 1 of 1" in tie and "cannot separate the rows" in tie
    apart = readings.stand_still_line("Hop-v0", settings, {"a": {"Hop-v0": [still, moved]}, "b": {"Hop-v0": [still]}})
    assert "`a` 1 of 2" in apart and "cannot separate" not in apart
    # Two rows still on every run, a third moved: those two cannot be separated, the third is compared as usual.
    pair = readings.stand_still_line(
        "Hop-v0", settings, {"a": {"Hop-v0": [still]}, "b": {"Hop-v0": [still]}, "c": {"Hop-v0": [moved]}}
    )
    assert (
        "Every run of `a`, `b` stood still: this task cannot separate those rows" in pair and "the others are compared" in pair
    )
    alone = readings.stand_still_line("Hop-v0", settings, {"a": {"Hop-v0": [still]}, "b": {}})
    assert "nothing to separate yet" in alone


def test_a_rerun_study_shows_each_job_beside_its_twin_with_its_own_labels():
    records = _reporting("records")
    sections = _reporting("study_section")
    lines = sections.study_section(records.STUDIES["memory_time_500k"])
    # RecurrentPPO's code path did not change between the two commits: on the same CPU kind the committed twin has the
    # same returns; its CountRecallMedium twin ran on another CPU kind, and the table says so.
    assert any(line.startswith("| popgym-RepeatPreviousMedium-v0 | RecurrentPPO | 10 | yes |") for line in lines)
    assert any(line.startswith("| popgym-CountRecallMedium-v0 | RecurrentPPO | 10 | **no** (CPUs differ:") for line in lines)
    assert any(line.startswith("| popgym-CountRecallMedium-v0 | AISPPO (memory default) | 10 |") for line in lines)


def test_medians_compare_with_popgyms_tie_and_a_relative_one_elsewhere():
    popgym = _reporting("popgym")
    # POPGym: a tie within 0.05 either way; NoVel returns: within 5% of the other row's median.
    assert [popgym.compare_medians("popgym-A-v0", ours, 0.5) for ours in (0.56, 0.54, 0.46, 0.44)] == [
        "wins",
        "ties",
        "ties",
        "losses",
    ]
    assert [popgym.compare_medians("CartPoleNoVel-v1", ours, -400.0) for ours in (-370.0, -390.0, -430.0)] == [
        "wins",
        "ties",
        "losses",
    ]


def test_done_when_reads_the_mean_and_the_ahead_or_tied_count():
    popgym = _reporting("popgym")
    tasks = ["popgym-A-v0", "popgym-B-v0", "popgym-C-v0"]
    # Ours against two rows: ahead of one on the mean and level or ahead on 2 of 3 (B within the 0.05 tie), behind the
    # other's mean; a third row short of seeds on C has no median there.
    medians = {
        "popgym-A-v0": {"ours": 0.5, "level": 0.2, "strong": 0.9, "short": 0.1},
        "popgym-B-v0": {"ours": 0.1, "level": 0.14, "strong": 0.5, "short": 0.1},
        "popgym-C-v0": {"ours": -0.5, "level": -0.2, "strong": -0.4},
    }
    lines = popgym.done_when_lines(medians, tasks, "ours", ["level"], at_least=2, labels={"level": "L"})
    assert lines[0] == (
        "- vs L: normalised mean 0.033 vs 0.047; ahead or tied on 2 of the 3 tasks compared so far (needs 2 of 3): **not met**"
    )
    assert lines[-1] == "- the table's part of the done-when: **not met**"
    medians["popgym-C-v0"]["ours"] = -0.1  # now ahead on C as well, and on the mean
    assert popgym.done_when_lines(medians, tasks, "ours", ["level"], 3)[-1].endswith("**met**")
    assert "**not met**" in popgym.done_when_lines(medians, tasks, "ours", ["level"], 4)[0]  # 3 of 3 < 4
    lines = popgym.done_when_lines(medians, tasks, "ours", ["level", "short"], 2)
    assert "normalised mean not yet computable" in lines[1] and "**open**" in lines[1] and "open:" in lines[-1]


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
    study = _study(tmp_path, declaration)
    runs, finished, declared = records_module.study_records(study)
    words = "ahead on A-v0 (130 vs 100), seeds missing on B-v0."
    bullet = [f"- PPO, seeds 3-5, 7 of its 12 jobs: Ours vs PPO with a long label: {words}"]  # Ours vs each row
    assert readme.readme_readings_line(study, runs, finished, declared) == bullet
    # Between its markers, indented so that the list stays one list: the bullet, the bullets around it unchanged.
    without_table = _study(tmp_path, declaration.replace("  readme_table: {labels: {ppo: PPO}}\n", ""), name="line")
    text = "- First.\n  <!-- begin: line readings -->\n- PPO, old text\n  more.\n  <!-- end: line readings -->\n- Last.\n"
    assert readme.write_readme(text, {"line": without_table}) == text.replace("- PPO, old text\n  more.", "\n".join(bullet))
    # B-v0 declared a stand-still band, every run of both rows in it for the full episode: not separable there.
    for seed in (3, 4, 5):
        for algo in ("ppo", "ais_ppo"):
            fake_result(results, algo, seed, 900.0, env="B-v0")  # last half's evaluations: 450, 900.5
            path = results / f"{algo}__B-v0__{seed}.json"
            path.write_text(json.dumps({**json.loads(path.read_text()), "episode_lengths": [[1000, 1000]] * 3}))
    bad = _study(tmp_path, declaration.replace("labels: {ais_ppo: Ours}", "against: [gru_ppo], labels: {ais_ppo: Ours}"))
    with pytest.raises(ValueError, match="names rows its readings do not read against"):
        readme.readme_readings_line(bad, runs, finished, declared)
    still = "  stand_still: {B-v0: {episode_length: 1000, returns: [400, 1100], why: standing}}\n"
    study = _study(tmp_path, declaration + still)
    runs, finished, declared = records_module.study_records(study)
    assert readme.readme_readings_line(study, runs, finished, declared) == [
        "- PPO, seeds 3-5, 12 of its 12 jobs: Ours vs PPO with a long label: ahead on A-v0 (130 vs 100), "
        "not separable on B-v0",
        "  (900 vs 900).",
    ]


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
    study = _study(tmp_path, declaration)
    runs, finished, declared = records_module.study_records(study)
    # A-v0 alone is complete: however clear it is, the verdict is declared over both tasks.
    assert readme.readme_verdict_line(study, runs, finished, declared) == [
        "- The probe, 6 of its 12 jobs: the declared verdict once every task has every seed (1 of 2 so far)."
    ]
    for seed in (3, 4, 5):
        fake_result(results, "ppo", seed, 100.0 + seed, env="B-v0")
        fake_result(results, "ais_ppo", seed, 90.0 + seed, env="B-v0")
    runs, finished, declared = records_module.study_records(study)
    # Every AISPPO run above every PPO run on A, below on B: P = 1/2 in every resample, and the interval holds 0.5.
    assert readme.readme_verdict_line(study, runs, finished, declared) == [
        "- The probe, 12 of its 12 jobs: by P(AISPPO > row) [95% CI], level with PPO (0.50 [0.50, 0.50])."
    ]
    with pytest.raises(ValueError, match="reading: interval"):
        readme.readme_verdict_line(_study(tmp_path, declaration.replace(", reading: interval", "")), runs, 12, 12)
