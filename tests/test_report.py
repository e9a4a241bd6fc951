"""RESULTS.md (benchmarks/report.py, benchmarks/reporting/): the learning and memory sections, their tables and figures."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from tests.helpers import fake_result, reporting_module

ROOT = Path(__file__).resolve().parents[1]
REPORT = [sys.executable, str(ROOT / "benchmarks" / "report.py")]


_reporting = reporting_module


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
