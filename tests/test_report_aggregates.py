"""The report's statistics (benchmarks/reporting/aggregates.py) against cases with a closed form."""

import importlib
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
aggregates = importlib.import_module("reporting.aggregates")


def _run(*curve: float, seed: int = 0) -> dict:
    return {"seed": seed, "returns": [[value - 1.0, value + 1.0] for value in curve]}  # two episodes around each value


def test_iqm_is_the_mean_of_the_middle_half():
    assert aggregates.iqm(np.arange(1.0, 9.0)) == 4.5  # 3, 4, 5, 6 of 1..8
    assert aggregates.iqm(np.array([[1.0, 2.0, 3.0, 4.0], [5.0, 6.0, 7.0, 100.0]])) == 4.5  # the outlier is trimmed
    assert aggregates.iqm(np.full(7, 2.5)) == 2.5


def test_iqm_with_ci_pools_runs_and_episodes_and_brackets_the_iqm():
    scores = np.array([[1.0, 2.0, 3.0, 4.0], [5.0, 6.0, 7.0, 100.0]])
    iqm, low, high = aggregates.iqm_with_ci(scores, reps=200)
    assert iqm == 4.5 and low <= iqm <= high
    # Resampling the first run twice gives IQM 2.5, the second twice 6.5: the interval's ends at 200 resamples.
    assert (low, high) == (2.5, 6.5)
    assert aggregates.iqm_with_ci(np.full((3, 5), 7.0)) == (7.0, 7.0, 7.0)  # no spread, no interval


def test_bootstrap_ci_of_the_mean_of_two_runs():
    # Two runs 0 and 1 resampled in pairs: means 0, 0.5, 1 with probabilities 1/4, 1/2, 1/4, so the 95% interval's
    # ends are 0 and 1 and a 40% interval (30th to 70th percentile) is the middle value.
    scores = np.array([0.0, 1.0])
    assert aggregates.bootstrap_ci(scores, lambda batch: batch.mean(axis=1), reps=4000) == (0.0, 1.0)
    assert aggregates.bootstrap_ci(scores, lambda batch: batch.mean(axis=1), reps=4000, level=0.4) == (0.5, 0.5)
    # The same seed resamples the same runs.
    many = np.random.default_rng(1).normal(size=20)
    assert aggregates.bootstrap_ci(many, np.mean, reps=50, seed=3) == aggregates.bootstrap_ci(many, np.mean, reps=50, seed=3)


@pytest.mark.parametrize(
    "ours, theirs, expected",
    [
        ([3.0, 4.0], [1.0, 2.0], 1.0),  # every run ahead
        ([1.0, 2.0], [3.0, 4.0], 0.0),  # every run behind
        ([1.0, 2.0, 3.0], [2.0], 0.5),  # behind, tied, ahead: (0 + 1/2 + 1) / 3
        ([3.0, 4.0], [1.0, 2.0, 5.0], 4 / 6),  # 4 of the 6 pairs ahead
        ([5.0, 5.0], [5.0], 0.5),  # all ties
    ],
)
def test_probability_of_improvement_counts_pairs_ahead_and_half_the_ties(ours, theirs, expected):
    assert aggregates.probability_of_improvement(ours, theirs) == pytest.approx(expected)
    # P(X > Y) + P(Y > X) = 1 with ties counted half on each side.
    assert aggregates.probability_of_improvement(theirs, ours) == pytest.approx(1 - expected)


def test_probability_of_improvement_needs_runs_on_both_sides():
    with pytest.raises(ValueError, match="at least one run on each side"):
        aggregates.probability_of_improvement([], [1.0])


def test_final_late_and_mmer_of_a_curve():
    run = _run(0.0, 4.0, 1.0, 3.0, 2.0, 6.0)  # episode means 0, 4, 1, 3, 2, 6
    assert aggregates.final_return(run) == 6.0
    assert aggregates.late_return(run) == (4.0 + 1.0 + 3.0 + 2.0 + 6.0) / 5  # the last LAST = 5
    assert aggregates.late_return(run, last=2) == 4.0
    assert aggregates.best_evaluation(run) == 6.0  # the former MMER: the best of the evaluations
    assert aggregates.best_evaluation(_run(0.5, 0.9, 0.1)) == pytest.approx(0.9)
    assert list(aggregates.final_returns([run, _run(2.0)])) == [6.0, 2.0]


def test_popgyms_mmer_is_the_best_10k_step_mean_of_the_training_episodes():
    # Five 10k-step intervals; in the first and fourth no training episode ended. The deterministic evaluations
    # (best 5.0) are not read: POPGym's MMER is the sampled actions' episodes.
    record = {**_run(1.0, 5.0, 2.0, 3.0, 4.0), "eval_freq": 10_000, "training_returns": [None, -0.6, -0.2, None, -0.4]}
    assert aggregates.popgym_mmer(record) == pytest.approx(-0.2)  # max(-0.6, -0.2, -0.4); a None is no 0
    assert aggregates.popgym_mmer({**record, "training_returns": [0.3]}) == pytest.approx(0.3)


@pytest.mark.parametrize(
    "change, error",
    [
        ({"training_returns": None}, "recorded no training returns"),
        ({"training_returns": []}, "recorded no training returns"),
        ({"eval_freq": 5_000}, "per 5000 steps; POPGym's MMER takes the mean over each 10000 steps"),
        ({"training_returns": [None, None]}, "no training episode ended in any interval"),
    ],
)
def test_popgyms_mmer_refuses_a_job_it_cannot_read_and_says_why(change, error):
    record = {"algo": "ppo", "env": "popgym-A-v0", "seed": 3, "eval_freq": 10_000, "training_returns": [0.1]} | change
    with pytest.raises(ValueError, match=error) as raised:
        aggregates.popgym_mmer(record)
    assert str(raised.value).startswith("job ppo on popgym-A-v0, seed 3")
    no_key = {key: value for key, value in record.items() if key != "training_returns"}
    with pytest.raises(ValueError, match="recorded no training returns"):
        aggregates.popgym_mmer(no_key)


def test_complete_rows_are_those_with_every_seed_of_the_fullest():
    by_algo = {"a": [_run(1.0, seed=s) for s in (0, 1, 2)], "b": [_run(1.0, seed=s) for s in (0, 1)], "c": []}
    assert aggregates.fullest_seeds(by_algo) == {0, 1, 2} and aggregates.complete_rows(by_algo) == {"a"}
    assert aggregates.fullest_seeds({}) == set()


def test_normalised_means_only_for_rows_on_every_task():
    medians = {"popgym-A": {"x": 0.2, "y": 0.4}, "popgym-B": {"x": 0.6}}
    assert aggregates.normalised_means(medians, ["popgym-A", "popgym-B"], ["x", "y"]) == {"x": pytest.approx(0.4)}
    assert aggregates.normalised_means(medians, [], ["x"]) == {}


def test_selection_rule_keeps_the_shipped_entry_unless_a_change_beats_it_clearly():
    assert aggregates.choose_configuration({"ais_ppo": 0.50, "a": 0.54, "b": 0.30}, margin=0.05)[0] == "ais_ppo"
    chosen, why = aggregates.choose_configuration({"ais_ppo": 0.50, "a": 0.56, "b": 0.60}, margin=0.05)
    assert chosen == "b" and "0.100" in why
    assert aggregates.choose_configuration({"ais_ppo": 0.50}, margin=0.05)[0] == "ais_ppo"
    with pytest.raises(ValueError, match="'ais_ppo' has no score"):
        aggregates.choose_configuration({"a": 0.5})


def test_aggregate_reading_normalises_by_the_reference_and_compares_on_common_seeds():
    readings = importlib.import_module("reporting.readings")
    records = {
        "ours": {"A": [_run(4.0, seed=0), _run(6.0, seed=1)], "B": [_run(30.0, seed=0), _run(30.0, seed=1)]},
        "base": {"A": [_run(2.0, seed=0), _run(2.0, seed=1)], "B": [_run(10.0, seed=0), _run(10.0, seed=1)]},
        "late": {"A": [_run(1.0, seed=0)]},  # one seed only: task A cannot compare it, B has none
    }
    lines = readings.aggregate_lines({"ours": "ours", "against": ["base"], "normalise_by": "base"}, records, ["A", "B"])
    # Normalised: ours 2, 3 (A) and 3, 3 (B): IQM of [2, 3, 3, 3] = 3; base 1 everywhere; ours ahead on every pair.
    assert "| `ours` | 3.00 (" in "\n".join(lines) and "| `base` | 1.00 (1.00 to 1.00) | 1.00 |" in lines
    assert "Aggregate over 2 task(s) (A, B)" in lines[0]
    lines = readings.aggregate_lines({"ours": "ours", "against": ["late"], "normalise_by": "base"}, records, ["A", "B"])
    assert lines[0].startswith("Aggregate: no task yet")


def test_aggregate_interval_does_not_depend_on_the_order_of_the_tasks():
    # The README passes the declared order, RESULTS.md the sorted one: both must print the same interval.
    aggregates = importlib.import_module("reporting.aggregates")
    rng = np.random.default_rng(1)
    records = {
        row: {env: [_run(float(rng.uniform(1, 9)), seed=seed) for seed in range(3)] for env in ("A", "B", "C")}
        for row in ("ours", "base")
    }
    settings = {"ours": "ours", "against": ["base"], "normalise_by": "base"}
    forward = aggregates.aggregate_scores(settings, records, ["A", "B", "C"])
    assert aggregates.aggregate_scores(settings, records, ["C", "A", "B"]) == forward
    assert forward[0] == ["A", "B", "C"]


def test_aggregate_waits_for_every_declared_seed_and_leaves_out_a_reference_median_at_or_below_zero():
    readings = importlib.import_module("reporting.readings")
    records = {
        "ours": {
            "A": [_run(4.0, seed=3), _run(6.0, seed=4)],
            "B": [_run(3.0, seed=3)],
            "C": [_run(1.0, seed=3), _run(1.0, seed=4)],
        },
        "base": {
            "A": [_run(2.0, seed=3), _run(2.0, seed=4)],
            "B": [_run(1.0, seed=3)],
            "C": [_run(-5.0, seed=3), _run(0.0, seed=4)],
        },
    }
    settings = {"ours": "ours", "against": ["base"], "normalise_by": "base"}
    # B has seed 3 only (declared: 3 and 4): an interval over one run per row would be no interval at all.
    lines = readings.aggregate_lines(settings, records, ["A", "B", "C"], seeds=(3, 4))
    assert lines[0].startswith("Aggregate over 1 task(s) (A) (left out: C, where `base`'s median is not above 0)")
    assert "| `ours` | 2.50 (" in "\n".join(lines)  # 4 / 2 and 6 / 2
    assert readings.aggregate_lines(settings, records, ["B"], seeds=(3, 4))[0].startswith("Aggregate: no task yet")


def test_stratified_bootstrap_keeps_every_task_in_every_resample():
    aggregates = importlib.import_module("reporting.aggregates")
    # Task scores far apart: a resample without one of the tasks would move the IQM outside [10, 20].
    value, low, high = aggregates.stratified_iqm_ci([np.array([10.0, 10.0]), np.array([20.0, 20.0])], reps=200)
    assert value == 15.0 and low == 15.0 and high == 15.0


def test_time_to_result_reads_each_evaluation_time_off_the_job_wall_time(tmp_path):
    time_to_result = importlib.import_module("reporting.time_to_result")
    # 4 evaluations at 25k-step intervals of a 100k-step job that took 400 s: at 100, 200, 300, 400 s.
    fast = {"timesteps": [25_000, 50_000, 75_000, 100_000], "budget": 100_000, "wall_seconds": 400.0, "seed": 0,
            "returns": [[0.1], [0.5], [0.4], [0.9]]}  # fmt: skip
    slow = {**fast, "wall_seconds": 4000.0, "returns": [[0.2], [0.3], [0.95], [0.6]]}
    assert list(time_to_result.elapsed_seconds(fast)) == [100.0, 200.0, 300.0, 400.0]
    assert time_to_result.best_by(fast, 250.0) == 0.5 and np.isnan(time_to_result.best_by(slow, 999.0))
    records = {"fast": {"T": [fast]}, "slow": {"T": [slow]}}
    lines = time_to_result.time_lines(records, ["T"], ["fast", "slow"], ["fast", "slow"])
    assert "| T | fast | 400 | 0.90 (400 s) | 0.90 (4000 s) | 0.90 |" in lines
    assert "| T | slow | 4000 | no evaluation yet (400 s) | 0.95 (4000 s) | 0.95 |" in lines
    time_to_result.time_figure(records, ["T"], ["fast", "slow"], tmp_path / "time.png")
    assert (tmp_path / "time.png").stat().st_size > 0
    line = time_to_result.job_days_line(records, ["T"], ["fast", "slow"])
    assert line == "The figure's jobs ran on unrecorded (2 jobs): not every job recorded its day."
    slow["machine"] = {"date": "2026-12-17"}
    fast["machine"] = {"date": "2026-12-16"}
    assert time_to_result.job_days_line(records, ["T"], ["fast", "slow"]) == (
        "The figure's jobs ran on 2026-12-16 (1 job), 2026-12-17 (1 job): not side by side on one day: "
        "compare seconds with care."
    )


def test_a_studys_curves_figure_has_a_panel_per_task_with_its_rows(tmp_path, monkeypatch):
    figures = importlib.import_module("reporting.figures")
    run = {"timesteps": [10, 20], "budget": 20, "seed": 0, "returns": [[0.1, 0.3], [0.5, 0.7]]}
    records = {"ppo": {"popgym-A-v0": [run]}, "ais_ppo": {"popgym-A-v0": [run], "popgym-B-v0": [run, {**run, "seed": 1}]}}
    drawn = []
    plot_env = figures.plot_env
    monkeypatch.setattr(
        figures,
        "plot_env",
        lambda ax, block, by_row, *rest: drawn.append((block, sorted(by_row))) or plot_env(ax, block, by_row, *rest),
    )
    figures.study_curves_figure(
        records, ["popgym-A-v0", "popgym-B-v0"], tmp_path / "curves.png", baselines={"popgym-A-v0": {"random": 0.0}}
    )
    assert drawn == [(("A-v0", 20), ["ais_ppo", "ppo"]), (("B-v0", 20), ["ais_ppo"])]
    assert (tmp_path / "curves.png").stat().st_size > 0
