"""The report's statistics (benchmarks/reporting/aggregates.py) against cases with a closed form."""

import importlib
import json
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
aggregates = importlib.import_module("reporting.aggregates")
aggregate = importlib.import_module("reporting.aggregate")
statistics = importlib.import_module("reporting.field_statistics")


@pytest.fixture(autouse=True)
def few_bootstrap_replications(monkeypatch):
    # rliable's probability of improvement bootstraps scipy's Mann-Whitney U per task: the report's 2000 replications
    # take seconds per pair. The answers tested here hold for any number (each interval of a point is that point).
    monkeypatch.setattr(statistics, "BOOTSTRAP_REPS", 300)


def _run(*curve: float, seed: int = 0) -> dict:
    return {"seed": seed, "returns": [[value - 1.0, value + 1.0] for value in curve]}  # two episodes around each value


def test_iqm_is_the_mean_of_the_middle_half_of_runs_x_tasks():
    assert statistics.iqm(np.arange(1.0, 9.0).reshape(4, 2)) == 4.5  # 3, 4, 5, 6 of 1..8
    assert statistics.iqm(np.array([[1.0, 5.0], [2.0, 6.0], [3.0, 7.0], [4.0, 100.0]])) == 4.5  # the outlier is trimmed
    with pytest.raises(ValueError, match=r"a non-empty \(runs, tasks\) matrix, got shape \(2,\)"):
        statistics.iqm(np.array([1.0, 2.0]))


def test_the_stratified_bootstrap_keeps_every_task_in_every_resample_and_repeats_itself():
    # Tasks (columns) far apart: a resample of runs across tasks could draw 10s only; one within each task cannot.
    assert statistics.iqm_interval(np.array([[10.0, 20.0], [10.0, 20.0]])) == (15.0, 15.0, 15.0)
    scores = np.random.default_rng(1).normal(size=(5, 3))
    value, low, high = statistics.iqm_interval(scores)
    assert low < value < high
    statistics._INTERVALS.clear()  # a fresh bootstrap, not the cached one: the fixed seed gives the same interval
    np.random.seed(123)  # whatever the global generator's state (rliable draws from it)
    assert statistics.iqm_interval(scores) == (value, low, high)
    assert np.random.rand() == np.random.RandomState(123).rand()  # and the caller's state is left as it was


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
    assert statistics.probability_of_improvement(ours, theirs) == pytest.approx(expected)
    # P(X > Y) + P(Y > X) = 1 with ties counted half on each side.
    assert statistics.probability_of_improvement(theirs, ours) == pytest.approx(1 - expected)
    with pytest.raises(ValueError, match="at least one run on each side"):
        statistics.probability_of_improvement([], theirs)


def test_a_row_that_dominates_has_a_probability_of_improvement_of_1_and_rows_alike_one_near_a_half():
    rng = np.random.default_rng(0)
    theirs = rng.normal(size=(5, 4))  # 5 runs on 4 tasks
    # Above every run of theirs on every task: every resample too, so the interval is the point.
    assert statistics.improvement_interval(theirs + 10.0, theirs) == (1.0, 1.0, 1.0)
    assert statistics.improvement_interval(theirs, theirs + 10.0) == (0.0, 0.0, 0.0)
    # Ahead on two tasks, behind on two: a half, averaged over the tasks.
    split = theirs + np.array([10.0, 10.0, -10.0, -10.0])
    assert statistics.improvement_interval(split, theirs)[0] == 0.5
    # Drawn alike: near a half, its interval wide on both sides of it.
    value, low, high = statistics.improvement_interval(rng.normal(size=(5, 4)), theirs)
    assert low < 0.5 < high and 0.3 < value < 0.7 and high - low > 0.2
    with pytest.raises(ValueError, match="different tasks: 4 against 3"):
        statistics.improvement_interval(theirs, theirs[:, :3])


def test_performance_profiles_are_the_fraction_of_runs_above_each_threshold():
    profiles, intervals = statistics.performance_profiles(
        {"a": np.array([[0.1, 0.5], [0.3, 0.9]])}, np.array([0.0, 0.2, 0.6, 1.0])
    )
    assert list(profiles["a"]) == [1.0, 0.75, 0.25, 0.0] and intervals["a"].shape == (2, 4)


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


def test_the_late_training_mean_is_popgyms_intervals_without_the_maximum():
    # Seven intervals, two with no episode: the last 5 with one are -0.6, -0.2, 0.4, -0.4, 0.1 (a None is no 0).
    record = {"eval_freq": 10_000, "training_returns": [0.9, None, -0.6, -0.2, 0.4, None, -0.4, 0.1]}
    assert aggregates.late_training_return(record) == pytest.approx((-0.6 - 0.2 + 0.4 - 0.4 + 0.1) / 5)
    assert aggregates.late_training_return(record, last=2) == pytest.approx(-0.15)
    assert aggregates.popgym_mmer(record) == pytest.approx(0.9)  # the maximum, early in the run
    with pytest.raises(ValueError, match="recorded no training returns"):
        aggregates.late_training_return({"eval_freq": 10_000, "training_returns": []})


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


def _random_scores(tmp_path, scores: dict[str, float]) -> str:
    path = tmp_path / "random_scores.json"
    path.write_text(json.dumps({"command": "python random.py", "scores": {env: {"mean": v} for env, v in scores.items()}}))
    return str(path)


def test_the_aggregate_normalises_between_the_random_policy_and_the_reference_and_draws_profiles(tmp_path):
    records = {
        "ours": {"A": [_run(6.0, seed=0), _run(8.0, seed=1)], "B": [_run(30.0, seed=0), _run(50.0, seed=1)]},
        "base": {"A": [_run(4.0, seed=0), _run(4.0, seed=1)], "B": [_run(10.0, seed=0), _run(10.0, seed=1)]},
    }
    records["ours"]["C"], records["base"]["C"] = [_run(9.0, seed=0)], [_run(1.0, seed=0)]
    random = _random_scores(tmp_path, {"A": 2.0, "B": -10.0, "C": 5.0})
    settings = {"ours": "ours", "against": ["base"], "normalise_by": "base", "random_scores": random}
    result = aggregate.aggregate_scores(settings, records, ["A", "B", "C"], seeds=(0, 1))
    # (s - random) / (base's median - random): A (6 - 2) / (4 - 2) = 2, (8 - 2) / 2 = 3; B (30 + 10) / 20 = 2, 60 / 20 = 3.
    assert result.tasks == ["A", "B"] and np.array_equal(result.scores["ours"], [[2.0, 2.0], [3.0, 3.0]])
    assert result.iqm["ours"][0] == 2.5 and result.iqm["base"] == (1.0, 1.0, 1.0)
    assert result.improvement == {"base": (1.0, 1.0, 1.0)}  # ours above base on every run of every task
    # C has one seed of the two declared: not complete. With every seed, base's median at or below random: left out.
    records["ours"]["C"].append(_run(9.0, seed=1)), records["base"]["C"].append(_run(1.0, seed=1))
    lines = aggregate.aggregate_lines(settings, records, ["A", "B", "C"], (0, 1), tmp_path / "profiles.png")
    assert lines[0].startswith("Aggregate over 2 task(s) (A, B) (left out: C, where `base`'s median is not above the random")
    assert "(score − random) / (`base`'s median − random)" in lines[0] and "`python random.py`" in lines[0]
    assert "| `base` | 1.00 (1.00 to 1.00) | 1.00 (1.00 to 1.00) |" in lines and "| `ours` | 2.50 (" in "\n".join(lines)
    assert lines[-1] == "![performance profiles](figures/profiles.png)" and (tmp_path / "profiles.png").stat().st_size
    with pytest.raises(ValueError, match="has no random score of B"):
        aggregate.aggregate_scores({**settings, "random_scores": _random_scores(tmp_path, {"A": 2.0})}, records, ["A", "B"])


def test_the_aggregate_without_random_scores_divides_by_the_reference_and_without_a_reference_takes_scores_as_they_are():
    records = {
        "ours": {"A": [_run(4.0, seed=0), _run(6.0, seed=1)], "B": [_run(-0.3, seed=0), _run(-0.3, seed=1)]},
        "base": {"A": [_run(2.0, seed=0), _run(2.0, seed=1)], "B": [_run(-0.6, seed=0), _run(-0.6, seed=1)]},
        "late": {"A": [_run(1.0, seed=0)]},  # one seed only: task A cannot compare it, B has none
    }
    divided = aggregate.aggregate_scores({"ours": "ours", "against": ["base"], "normalise_by": "base"}, records, ["A"])
    assert np.array_equal(divided.scores["ours"], [[2.0], [3.0]])
    # No reference (POPGym's returns, already in [-1, 1]): a negative score is a score, not a scale.
    as_they_are = aggregate.aggregate_scores({"ours": "ours", "against": ["base"]}, records, ["A", "B"])
    assert as_they_are.tasks == ["A", "B"] and np.allclose(as_they_are.scores["base"], [[2.0, -0.6], [2.0, -0.6]])
    lines = aggregate.aggregate_lines({"ours": "ours", "against": ["late"], "normalise_by": "base"}, records, ["A", "B"])
    assert lines == ["Aggregate: no task yet where `ours`, `late` have the same seeds."]


def test_aggregate_does_not_depend_on_the_order_of_the_tasks():
    # The README passes the declared order, RESULTS.md the sorted one: both must print the same interval.
    rng = np.random.default_rng(1)
    records = {
        row: {env: [_run(float(rng.uniform(1, 9)), seed=seed) for seed in range(3)] for env in ("A", "B", "C")}
        for row in ("ours", "base")
    }
    settings = {"ours": "ours", "against": ["base"], "normalise_by": "base"}
    forward = aggregate.aggregate_scores(settings, records, ["A", "B", "C"])
    backward = aggregate.aggregate_scores(settings, records, ["C", "A", "B"])
    assert forward.tasks == backward.tasks == ["A", "B", "C"]
    assert (forward.iqm, forward.improvement) == (backward.iqm, backward.improvement)


def test_aggregate_waits_for_every_declared_seed_and_leaves_out_a_reference_median_at_or_below_zero():
    records = {
        "ours": {
            "A": [_run(4.0, seed=3), _run(6.0, seed=4)],
            "B": [_run(3.0, seed=3)],
            "C": [_run(-6.0, seed=3), _run(-7.0, seed=4)],
        },
        "base": {
            "A": [_run(2.0, seed=3), _run(2.0, seed=4)],
            "B": [_run(1.0, seed=3)],
            "C": [_run(-5.0, seed=3), _run(0.0, seed=4)],
        },
    }
    settings = {"ours": "ours", "against": ["base"], "normalise_by": "base"}
    # B has seed 3 only (declared: 3 and 4): an interval over one run per row would be no interval at all.
    lines = aggregate.aggregate_lines(settings, records, ["A", "B", "C"], seeds=(3, 4))
    assert lines[0].startswith("Aggregate over 1 task(s) (A) (left out: C, where `base`'s median is not above 0)")
    assert "| `ours` | 2.50 (" in "\n".join(lines)  # 4 / 2 and 6 / 2
    # C has no scale, but the probability needs none: ours above every base run on A, below on C, so 1/2 over A and C.
    result = aggregate.aggregate_scores(settings, records, ["A", "B", "C"], seeds=(3, 4))
    assert result.compared == ["A", "C"] and result.improvement["base"] == (0.5, 0.5, 0.5)
    assert "the probability over 2 task(s), those left out included" in lines[0]
    assert aggregate.aggregate_lines(settings, records, ["B"], seeds=(3, 4))[0].startswith("Aggregate: no task yet")


def test_the_declared_reading_of_the_improvement_interval_is_ahead_level_or_behind():
    assert aggregate.improvement_reading(0.51, 0.9) == "ahead of"
    assert aggregate.improvement_reading(0.3, 0.5) == "level with"  # the interval holds 0.5
    assert aggregate.improvement_reading(0.1, 0.49) == "behind"
    # rliable's mean over tasks of U / (n m) lands a rounding off 0.5 (18, 14, 8, 16, 4, 15 of 25: 0.5000000000000001).
    assert aggregate.improvement_reading(0.5000000000000001, 0.7) == "level with"
    assert aggregate.improvement_reading(0.2, 0.49999999999999994) == "level with"
    # Every run of ours above every run of "low", below every run of "high", and runs of "same" equal to ours.
    records = {
        row: {env: [_run(value + task, seed=seed) for seed, value in enumerate(values)] for task, env in enumerate("AB")}
        for row, values in {"ours": [5.0, 6.0], "low": [1.0, 2.0], "high": [8.0, 9.0], "same": [5.0, 6.0]}.items()
    }
    lines = aggregate.aggregate_lines(
        {"ours": "ours", "against": ["low", "high", "same"], "reading": "interval"}, records, ["A", "B"], seeds=(0, 1)
    )
    assert lines[-1].endswith("have every seed): `ours` is ahead of `low`, behind `high`, level with `same`.")
    # The verdict is declared over every task: with one of three still running there is none, whatever two say.
    lines = aggregate.aggregate_lines(
        {"ours": "ours", "against": ["low", "high", "same"], "reading": "interval"}, records, ["A", "B", "C"], seeds=(0, 1)
    )
    assert lines[-1].endswith("seeds missing for `low`, `high`, `same`.") and "ahead of" not in lines[-1]


def test_a_rows_verdict_is_read_once_it_and_ours_are_complete_and_is_the_aggregates_once_every_row_is():
    # Every run of ours above every run of "low" on both tasks; "slow" (a longer row) has one task of two so far.
    records = {
        "ours": {env: [_run(5.0 + task, seed=seed) for seed in (0, 1)] for task, env in enumerate("AB")},
        "low": {env: [_run(1.0 + task + seed, seed=seed) for seed in (0, 1)] for task, env in enumerate("AB")},
        "slow": {"A": [_run(9.0, seed=seed) for seed in (0, 1)]},
    }
    settings = {"ours": "ours", "against": ["low", "slow"], "reading": "interval"}
    verdicts = aggregate.row_verdicts(settings, records, ["A", "B"], seeds=(0, 1))
    assert verdicts == {"low": aggregate.Verdict("ahead of", (1.0, 1.0, 1.0)), "slow": None}
    records["slow"]["B"] = [_run(5.0 + seed, seed=seed) for seed in (0, 1)]  # above ours on A; on B below, then tied
    verdicts = aggregate.row_verdicts(settings, records, ["B", "A"], seeds=(0, 1))
    every_row = aggregate.aggregate_scores(settings, records, ["A", "B"], seeds=(0, 1))
    assert {row: verdict.improvement for row, verdict in verdicts.items()} == every_row.improvement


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


def test_a_check_rereads_the_declared_verdict_on_another_score_and_waits_as_it_does():
    # Ours ends above "other" (final returns) but is below it over the last evaluations: the check says so beside
    # the verdict, with its interval and why it is there.
    records = {
        "ours": {env: [_run(0.0, 0.0, 0.0, 0.0, 9.0, seed=seed) for seed in (0, 1)] for env in "AB"},
        "other": {env: [_run(5.0, 5.0, 5.0, 5.0, 5.0, seed=seed) for seed in (0, 1)] for env in "AB"},
    }
    checks = [{"score": "late", "why": "less noisy"}]
    settings = {"ours": "ours", "against": ["other"], "reading": "interval", "checks": checks}
    lines = aggregate.aggregate_lines(settings, records, ["A", "B"], seeds=(0, 1))
    assert lines[-3].endswith("have every seed): `ours` is ahead of `other`.")
    assert lines[-1] == "Check, by means of the last evaluations (less noisy): `ours` is behind `other` (0.00 [0.00, 0.00])."
    # A row with no run yet leaves the aggregate without a task, but not the readings of the complete rows.
    lines = aggregate.aggregate_lines({**settings, "against": ["other", "slow"]}, records, ["A", "B"], seeds=(0, 1))
    assert lines[0].startswith("Aggregate: no task yet where `ours`, `other`, `slow` have every declared seed")
    assert lines[2].endswith("have every seed): `ours` is ahead of `other`; seeds missing for `slow`.")
    assert lines[4].endswith("`ours` is behind `other` (0.00 [0.00, 0.00]); seeds missing for `slow`.")
    lines = aggregate.check_lines(settings, records, ["A", "B"], seeds=(0, 1, 2))  # seed 2 still running
    assert lines == ["", "Check, by means of the last evaluations (less noisy): seeds missing for `other`."]
    assert aggregate.check_lines({**settings, "checks": []}, records, ["A", "B"], (0, 1)) == []
    with pytest.raises(ValueError, match="score 'best' is not one of final, late, popgym_mmer, late_training"):
        aggregate.check_lines({**settings, "checks": [{"score": "best", "why": "x"}]}, records, ["A", "B"], (0, 1))
