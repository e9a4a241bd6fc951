"""The report's sections of declared studies (reporting/study_section.py): probes, pairs, selections, POPGym tables, reruns."""

import json

import pytest

from tests.helpers import declared_study, fake_result, reporting_module

_reporting = reporting_module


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
    study = declared_study(tmp_path, PROBE.format(probes=probes, memory=memory))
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
    study = declared_study(tmp_path, MEMORY_TEST.format(results=results) + "  readme_table: {}\n", name="memory")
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
    assert metrics.study_mmer(declared_study(tmp_path, declaration)) is metrics.POPGYM_MMER
    former = declared_study(tmp_path, declaration + "  mmer: former\n")
    assert metrics.study_mmer(former) is metrics.FORMER_MMER and "not POPGym's" in metrics.FORMER_MMER.name
    with pytest.raises(ValueError, match=r"report mmer is true .* or former .*, not 'popgym'"):
        metrics.study_mmer(declared_study(tmp_path, declaration + "  mmer: popgym\n"))
    # The deterministic evaluation is read as the mean of the last five evaluations, not their maximum.
    run = {"returns": [[0.0], [0.9], [0.1], [0.2], [0.3], [0.4]]}
    assert metrics.LATE_EVALUATION.score(run) == pytest.approx(0.38)


def test_study_section_counts_its_own_jobs_and_skips_another_budget(tmp_path):
    sections = _reporting("study_section")
    probes = tmp_path / "probes"
    fake_result(probes, "popgym_undetached", 0, -0.4, env="popgym-A-v0")
    other = json.loads((probes / "popgym_undetached__popgym-A-v0__0.json").read_text()) | {"budget": 9000, "seed": 1}
    (probes / "popgym_undetached__popgym-A-v0__1.json").write_text(json.dumps(other))  # not the declared job
    study = declared_study(tmp_path, PROBE.format(probes=probes, memory=tmp_path / "none"))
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

    study = declared_study(tmp_path, PAIR.format(extra=extra, study=study_folder))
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
    study = declared_study(tmp_path, SELECTION.format(folder=tmp_path), name="select")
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
