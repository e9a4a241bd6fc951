"""The declared readings by kind of hidden state (reporting/hidden_state.py) and the README's verdict in a table's last row."""

import pytest

from tests.helpers import declared_study, fake_result, reporting_module

# Two groups of one task each; "PPO" is a different study row on each task (as PPO's entry on Ant is).
DECLARATION = """
kind: study
title: Hidden state
description: Three rows on two tasks.
results: {results}
seeds: [3, 4, 5]
budget: 3000
eval_freq: 1000
eval_episodes: 2
tasks:
  A-P-v0:
  B-V-v0:
rows:
  ppo: {{config: ppo, tasks: [A-P-v0]}}
  ppo_other: {{config: ppo, tasks: [B-V-v0]}}
  gru_ppo: {{config: gru_ppo}}
report:
  hidden_state:
    why: The rule.
    groups:
      Velocities hidden: [A-P-v0]
      Positions hidden: [B-V-v0]
    rows:
      PPO: {{A-P-v0: ppo, B-V-v0: ppo_other}}
      GRU-PPO: gru_ppo
    comparisons:
      memory pays: [GRU-PPO, PPO]
"""


@pytest.fixture
def fast_bootstrap(monkeypatch):
    monkeypatch.setattr(reporting_module("field_statistics"), "BOOTSTRAP_REPS", 200)  # the report's 2000 are slow here


def test_each_group_is_read_once_both_rows_have_every_seed_there_with_the_row_each_task_maps_to(tmp_path, fast_bootstrap):
    records = reporting_module("records")
    hidden_state = reporting_module("hidden_state")
    results = tmp_path / "results"
    study = declared_study(tmp_path, DECLARATION.format(results=results))
    for seed in (3, 4, 5):
        fake_result(results, "ppo", seed, 100.0, env="A-P-v0")
        fake_result(results, "gru_ppo", seed, 200.0 + seed, env="A-P-v0")  # every GRU-PPO run above every PPO run
        fake_result(results, "ppo_other", seed, 100.0 + seed, env="B-V-v0")  # PPO's other row, the one read on B
    for seed in (3, 4):
        fake_result(results, "gru_ppo", seed, 50.0, env="B-V-v0")
    runs = records.study_records(study)[0]
    velocities, positions = hidden_state.hidden_state_readings(study, runs)
    assert (velocities.group, velocities.reading, velocities.improvement) == ("Velocities hidden", "ahead of", (1.0, 1.0, 1.0))
    assert (positions.reading, positions.missing, positions.improvement) == ("seeds missing", ["B-V-v0"], None)
    assert hidden_state.readme_hidden_state_lines(study, runs, "Complete.") == [
        "Complete. By kind of hidden state, P(first ends above second) [95% CI]:",
        "- Velocities hidden: GRU-PPO vs PPO: ahead (1.00 [1.00, 1.00]).",
        "- Positions hidden: the declared readings once every row has every seed of B-V-v0.",
    ]
    fake_result(results, "gru_ppo", 5, 50.0, env="B-V-v0")  # every GRU-PPO run below every one of ppo_other
    runs = records.study_records(study)[0]
    positions = hidden_state.hidden_state_readings(study, runs)[1]
    assert (positions.reading, positions.improvement) == ("behind", (0.0, 0.0, 0.0))
    assert hidden_state.hidden_state_lines(study, runs)[-1] == (
        "- Positions hidden (B-V-v0), by P(first > second) [95% CI]: memory pays? GRU-PPO behind PPO (0.00 [0.00, 0.00])."
    )


@pytest.mark.parametrize(
    "old, new, message",
    [
        ("Positions hidden: [B-V-v0]", "Positions hidden: [C-V-v0]", "names tasks it does not run"),
        ("memory pays: [GRU-PPO, PPO]", "memory pays: [GRU-PPO, LSTM]", "must name two different rows of"),
        ("memory pays: [GRU-PPO, PPO]", "memory pays: [PPO, PPO]", "must name two different rows of"),
        ("PPO: {{A-P-v0: ppo, B-V-v0: ppo_other}}", "PPO: {{A-P-v0: ppo}}", "'PPO' is no row of the study on B-V-v0"),
        ("PPO: {{A-P-v0: ppo, B-V-v0: ppo_other}}", "PPO: ppo", "'PPO' is no row of the study on B-V-v0"),
    ],
)
def test_a_declaration_that_names_what_the_study_lacks_is_refused_with_what_is_wrong(tmp_path, old, new, message):
    hidden_state = reporting_module("hidden_state")
    declaration = DECLARATION.replace(old, new).format(results=tmp_path / "results")
    with pytest.raises(ValueError, match=message):
        hidden_state.hidden_state_readings(declared_study(tmp_path, declaration), {})


def test_the_readme_tables_last_row_reads_the_declared_interval_once_every_task_has_every_seed(tmp_path, fast_bootstrap):
    records = reporting_module("records")
    readme = reporting_module("readme")
    results = tmp_path / "results"
    declaration = DECLARATION.format(results=results).replace(", tasks: [A-P-v0]", "").replace(", tasks: [B-V-v0]", "")
    declaration += "  aggregate: {ours: gru_ppo, against: [ppo], reading: interval}\n  readme_table: {}\n"
    study = declared_study(tmp_path, declaration)
    for seed in (3, 4, 5):
        fake_result(results, "ppo", seed, 100.0, env="A-P-v0")
        fake_result(results, "gru_ppo", seed, 200.0 + seed, env="A-P-v0")
    runs = records.study_records(study)[0]
    names = {"ppo": "PPO", "ppo_other": "other", "gru_ppo": "GRU-PPO"}
    # One task of two complete: the probability, without the verdict that is declared over both.
    last_row = readme.readme_aggregate_rows(study, runs, names, 0)[-1]
    assert last_row == "| **P(GRU-PPO ends above)** | 1.00 [1.00, 1.00] | — |  |"
    for seed in (3, 4, 5):
        fake_result(results, "ppo", seed, 100.0, env="B-V-v0")
        fake_result(results, "gru_ppo", seed, 200.0 + seed, env="B-V-v0")
    runs = records.study_records(study)[0]
    assert readme.readme_aggregate_rows(study, runs, names, 0)[-1] == (
        "| **P(GRU-PPO ends above)** | 1.00 [1.00, 1.00]: ahead | — |  |"
    )
