"""The selection rules computed from results (benchmarks/reporting/rules.py)."""

import importlib
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))


def _rules():
    return importlib.import_module("reporting.rules")


def _run(seed: int, curve: list[float]) -> dict:
    return {"seed": seed, "returns": [[value, value] for value in curve]}


def test_relative_reading_is_level_within_a_fraction_of_the_other_median_and_on_its_edge():
    reading = _rules().relative_reading
    assert reading(110.0, 100.0, 0.1) == "level"  # exactly 10% of 100: level
    assert reading(110.5, 100.0, 0.1) == "ahead"
    assert reading(89.0, 100.0, 0.1) == "behind"
    assert reading(-95.0, -100.0, 0.1) == "level"  # the band is a fraction of |theirs|
    assert reading(-80.0, -100.0, 0.1) == "ahead"
    assert reading(100.5, 100.0, 0.0) == "ahead"  # no band: any gap counts
    assert reading(100.0, 100.0, 0.0) == "level"


def test_popgym_score_is_the_mean_over_tasks_of_the_median_mmer():
    rules = _rules()
    by_env = {
        "popgym-A": [_run(0, [0.1, 0.5, 0.2]), _run(1, [0.3, 0.3]), _run(2, [0.9])],  # MMER 0.5, 0.3, 0.9 -> 0.5
        "popgym-B": [_run(0, [-1.0, -0.2]), _run(1, [-0.6])],  # MMER -0.2, -0.6 -> -0.4
        "CartPoleNoVel-v1": [_run(0, [500.0])],  # not a POPGym task
    }
    assert rules.popgym_score(by_env) == pytest.approx((0.5 - 0.4) / 2)


def test_memory_default_choice_adopts_only_what_clears_the_margin_and_holds_on_novel_tasks():
    rules = _rules()

    def row(popgym_mmer: float, cartpole_final: float, seeds=(0, 1)) -> dict:
        return {
            "popgym-A": [_run(s, [popgym_mmer]) for s in seeds],
            "CartPoleNoVel-v1": [_run(s, [0.0, cartpole_final]) for s in seeds],
        }

    records = {
        "shipped": row(0.10, 400.0),
        "better": row(0.14, 380.0),  # +0.04, CartPole within 50: adopted
        "too_little": row(0.12, 400.0),  # +0.02 < 0.03
        "breaks_novel": row(0.30, 300.0),  # far above on POPGym, 100 below on CartPole
        "incomplete": row(0.90, 500.0, seeds=(0,)),  # one seed: not judged
    }
    outcome = rules.memory_default_choice(
        records, "shipped", ["better", "too_little", "breaks_novel", "incomplete"], 0.03, {"CartPoleNoVel-v1": 50.0}, [0, 1]
    )
    assert outcome["adopted"] == ["better"]
    assert "incomplete" not in outcome["complete"]
    assert outcome["scores"]["better"] == pytest.approx(0.14)
    assert outcome["novel"]["breaks_novel"]["CartPoleNoVel-v1"] == 300.0


def test_a_combination_is_scored_against_the_better_factor_and_guarded_against_the_shipped_entry():
    rules = _rules()

    def row(popgym_mmer: float, cartpole_final: float) -> dict:
        return {
            "popgym-A": [_run(s, [popgym_mmer]) for s in (0, 1)],
            "CartPoleNoVel-v1": [_run(s, [cartpole_final]) for s in (0, 1)],
        }

    records = {"shipped": row(0.10, 400.0), "factor": row(0.30, 500.0), "combination": row(0.34, 360.0)}
    arguments = dict(margin=0.03, novel_tolerance={"CartPoleNoVel-v1": 50.0}, seeds=[0, 1])
    # 360 is 140 below the factor's 500 but within 50 of the shipped entry's 400.
    outcome = rules.memory_default_choice(records, "factor", ["combination"], guard_reference="shipped", **arguments)
    assert outcome["adopted"] == ["combination"] and outcome["novel"]["shipped"]["CartPoleNoVel-v1"] == 400.0
    assert rules.memory_default_choice(records, "factor", ["combination"], **arguments)["adopted"] == []


def test_rule_check_lines_show_scores_and_what_is_adopted():
    rules = _rules()
    records = {
        "shipped": {"popgym-A": [_run(0, [0.1]), _run(1, [0.1])], "CartPoleNoVel-v1": [_run(0, [400.0]), _run(1, [400.0])]},
        "better": {"popgym-A": [_run(0, [0.2]), _run(1, [0.2])], "CartPoleNoVel-v1": [_run(0, [400.0]), _run(1, [400.0])]},
    }
    check = dict(
        function="memory_default_choice", shipped="shipped", factors=["better", "later"], margin=0.03,
        novel_tolerance={"CartPoleNoVel-v1": 50.0}, seeds=[0, 1],
    )  # fmt: skip
    lines = rules.rule_check_lines(check, records, ["popgym-A", "CartPoleNoVel-v1"])
    assert "| `better` | 0.200 | 400.0 |" in lines
    assert "Not complete yet: `later`." in lines and "Adopted so far: `better`." in lines
    with pytest.raises(ValueError, match="not one of"):
        rules.rule_check_lines({**check, "function": "typed_outcome"}, records, ["popgym-A"])


def test_the_rule_scores_every_row_on_the_declared_tasks_only():
    rules = _rules()
    records = {
        "shipped": {"popgym-A": [_run(0, [0.5]), _run(1, [0.5])]},  # B not finished yet
        "factor": {"popgym-A": [_run(0, [0.4]), _run(1, [0.4])], "popgym-B": [_run(0, [0.9]), _run(1, [0.9])]},
    }
    outcome = rules.memory_default_choice(records, "shipped", ["factor"], 0.03, {}, [0, 1], tasks=["popgym-A", "popgym-B"])
    assert outcome["complete"] == ["factor"] and outcome["adopted"] == []  # the shipped row is not complete: no verdict
    outcome = rules.memory_default_choice(records, "shipped", ["factor"], 0.03, {}, [0, 1], tasks=["popgym-A"])
    assert outcome["scores"] == {"shipped": 0.5, "factor": 0.4} and outcome["adopted"] == []


def test_an_incomplete_factor_is_out_of_reach_only_if_its_best_case_misses_the_margin():
    rules = _rules()
    records = {
        "shipped": {"popgym-A": [_run(0, [0.5]), _run(1, [0.5])], "popgym-B": [_run(0, [0.9]), _run(1, [0.9])]},
        # A done and 0.4 below; B missing: at best 1.0, so at most (0.1 + 1.0) / 2 = 0.55 < 0.70 + 0.03
        "hopeless": {"popgym-A": [_run(0, [0.1]), _run(1, [0.1])]},
        # one seed of B missing: at best median(0.9, 1.0) = 0.95, with A 0.6 -> 0.775 >= 0.73: still open
        "open": {"popgym-A": [_run(0, [0.6]), _run(1, [0.6])], "popgym-B": [_run(0, [0.9])]},
    }
    outcome = rules.memory_default_choice(records, "shipped", ["hopeless", "open"], 0.03, {}, [0, 1])
    assert outcome["best_case"] == pytest.approx({"hopeless": 0.55, "open": 0.775})
    assert outcome["out_of_reach"] == ["hopeless"] and outcome["adopted"] == []
    check = dict(function="memory_default_choice", shipped="shipped", factors=["hopeless", "open"], margin=0.03,
                 novel_tolerance={}, seeds=[0, 1])  # fmt: skip
    lines = rules.rule_check_lines(check, records, ["popgym-A", "popgym-B"])
    assert any(line.startswith("`hopeless` cannot be adopted") and "at most 0.550" in line for line in lines)
    assert not any(line.startswith("`open` cannot") for line in lines)


def test_one_change_choice_adopts_a_candidate_at_least_level_everywhere_and_ahead_somewhere():
    rules = _rules()

    def row(a_final: float, b_final: float, seeds=(0, 1)) -> dict:
        # seed 0 ends at the value, seed 1 at twice it, seed 2 (not declared) far off: the median of two is their mean
        return {
            "A": [_run(s, [0.0, a_final * (1 + s)]) for s in seeds],
            "B": [_run(s, [0.0, b_final * (1 + s)]) for s in seeds],
        }

    records = {
        "entry": row(1000.0, 2000.0),
        "ahead_on_a": row(1200.0, 2000.0),  # 1.2 and 1.0: adopted
        "ahead_on_both": row(1150.0, 2300.0),  # 1.15 and 1.15: adopted, higher mean (1.15 > 1.1)
        "behind_on_b": row(1500.0, 1980.0),  # 1.5 but 0.99 on B: not adopted
        "level": row(1100.0, 2200.0),  # exactly 1.1 is not above 1.1
        "incomplete": row(5000.0, 5000.0, seeds=(0,)),
        "gru": row(500.0, 1000.0),  # beside: scored, never adopted
    }
    records["entry"]["A"].append(_run(2, [0.0, -1e6]))  # an undeclared seed is ignored
    candidates = ["ahead_on_a", "ahead_on_both", "behind_on_b", "level", "incomplete"]
    outcome = rules.one_change_choice(records, "entry", candidates, [0, 1], ["A", "B"], beside=["gru"])
    assert outcome["medians"]["entry"] == {"A": 1500.0, "B": 3000.0}
    assert outcome["scores"]["ahead_on_a"] == pytest.approx({"A": 1.2, "B": 1.0})
    assert outcome["scores"]["gru"] == pytest.approx({"A": 0.5, "B": 0.5})
    assert outcome["adopted"] == ["ahead_on_both", "ahead_on_a"] and outcome["chosen"] == "ahead_on_both"
    assert "incomplete" not in outcome["complete"] and outcome["undefined"] == []
    records["entry"]["B"] = [_run(s, [0.0, -10.0]) for s in (0, 1)]  # a fraction of a negative median means nothing
    outcome = rules.one_change_choice(records, "entry", candidates, [0, 1], ["A", "B"])
    assert outcome["undefined"] == ["B"] and outcome["scores"] == {} and outcome["chosen"] is None


def test_one_change_lines_show_fractions_what_is_missing_and_the_choice():
    rules = _rules()
    records = {
        "entry": {"A": [_run(s, [100.0]) for s in (0, 1)]},
        "longer": {"A": [_run(s, [120.0]) for s in (0, 1)]},
        "gru": {"A": [_run(0, [90.0])]},
    }
    check = dict(function="one_change_choice", entry="entry", candidates=["longer", "later"], seeds=[0, 1], beside=["gru"])
    lines = rules.rule_check_lines(check, records, ["A"])
    assert "| `longer` | 120 (1.20) |" in lines and "| `entry` | 100 (1.00) |" in lines
    assert "Not complete yet: `later`, `gru`." in lines and "Adopted so far: `longer`." in lines
    records["longer"]["A"] = [_run(s, [105.0]) for s in (0, 1)]  # 1.05: level, not above 1.1
    assert "Adopted so far: none (the entry stays)." in rules.rule_check_lines(check, records, ["A"])
