"""The AIS-weight study's rule, computed from results (benchmarks/reporting/weight_curve.py)."""

import importlib
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))

POPGYM = ["popgym-A", "popgym-B"]
NOVEL = "CartPoleNoVel-v1"


def _module():
    return importlib.import_module("reporting.weight_curve")


def _rule(**changes):
    settings = dict(
        reference="zero",
        weights={"c1": 1.0, "c3": 3.0},
        detached="detached",
        margin=0.02,
        novel_tolerance={NOVEL: 50.0},
        mujoco_entries={"Ant-v5": "detached", "Humanoid-v5": None},
        mujoco_above=0.10,
    )
    return _module().WeightRule(**{**settings, **changes})


def _popgym_run(seed: int, training: list[float]) -> dict:
    # The evaluation returns are the opposite of the training ones: a score read from them would order rows otherwise.
    return {
        "seed": seed,
        "eval_freq": 10_000,
        "training_returns": training,
        "returns": [[-(value or 0.0)] for value in training],
    }


def _curve_run(seed: int, curve: list[float]) -> dict:
    return {"seed": seed, "returns": [[value] for value in curve]}


def _records(mmer: dict[str, tuple[float, float, float, float]], novel: dict[str, float]) -> dict:
    """row -> (A seed 0, A seed 1, B seed 0, B seed 1) MMERs and its NoVel last-five score (both seeds)."""
    records = {}
    for row, (a0, a1, b0, b1) in mmer.items():
        records[row] = {
            "popgym-A": [_popgym_run(0, [-1.0, a0, None]), _popgym_run(1, [a1])],
            "popgym-B": [_popgym_run(0, [b0]), _popgym_run(1, [b1, -1.0])],
            NOVEL: [_curve_run(seed, [0.0] * 3 + [novel[row]] * 5) for seed in (0, 1)],
        }
    return records


def _outcome(records: dict, rule=None) -> dict:
    module = _module()
    rule = rule or _rule()
    medians = module.median_scores(rule, records, [*POPGYM, NOVEL], (0, 1))
    return module.memory_outcome(rule, medians, POPGYM)


MMERS = {
    "zero": (0.2, 0.4, 0.0, 0.0),  # A 0.3, B 0.0
    "c1": (0.3, 0.5, 0.1, 0.1),  # A 0.4, B 0.1: +0.1
    "c3": (0.2, 0.4, 0.0, 0.02),  # A 0.3, B 0.01: +0.005
    "detached": (0.0, 0.0, 0.0, 0.0),  # A 0.0: -0.15
}


def test_the_memory_score_is_the_mean_over_popgym_tasks_of_the_median_mmer_less_the_references():
    outcome = _outcome(_records(MMERS, {"zero": 400, "c1": 390, "c3": 400, "detached": 400}))
    assert outcome["scores"] == pytest.approx({"c1": 0.1, "c3": 0.005, "detached": -0.15})
    assert outcome["complete"] and outcome["top"] == "c1" and outcome["adopted"]


def test_the_top_candidate_is_not_adopted_below_the_margin_or_outside_the_novel_guard():
    guard_fails = _outcome(_records(MMERS, {"zero": 400, "c1": 349, "c3": 400, "detached": 400}))
    assert guard_fails["top"] == "c1" and guard_fails["guard"] == {NOVEL: False} and not guard_fails["adopted"]
    # Only the top candidate is judged: c3 passes the guard but is not the one the rule names.
    below_margin = _outcome(_records(MMERS, {"zero": 400, "c1": 400, "c3": 400, "detached": 400}), _rule(margin=0.2))
    assert below_margin["top"] == "c1" and not below_margin["adopted"]
    edge = _outcome(_records(MMERS, {"zero": 400, "c1": 350, "c3": 400, "detached": 400}))
    assert edge["adopted"]  # exactly the tolerance below: not "below by more than" it
    # Exactly the margin above (0.03 against 0.01, which floats make 0.019999999999999993): "at least" the margin.
    at_margin = {"zero": (0.01,) * 4, "c1": (0.03,) * 4, "c3": (0.0,) * 4, "detached": (0.0,) * 4}
    assert _outcome(_records(at_margin, {"zero": 400, "c1": 400, "c3": 400, "detached": 400}))["adopted"]


def test_the_outcome_sentence_names_every_reason_the_top_candidate_is_not_adopted():
    module = _module()

    def sentence(novel: dict[str, float], rule) -> str:
        medians = module.median_scores(rule, _records(MMERS, novel), [*POPGYM, NOVEL], (0, 1))
        lines = module.outcome_lines(rule, medians, [*POPGYM, NOVEL], {})
        return next(line for line in lines if line.startswith("- Memory default"))

    both = sentence({"zero": 400, "c1": 349, "c3": 400, "detached": 400}, _rule(margin=0.2))
    assert "the rule picks 0" in both and "below +0.2" in both and f"NoVel guard on {NOVEL}" in both
    guard_only = sentence({"zero": 400, "c1": 349, "c3": 400, "detached": 400}, _rule())
    assert "NoVel guard" in guard_only and "below" not in guard_only
    margin_only = sentence({"zero": 400, "c1": 400, "c3": 400, "detached": 400}, _rule(margin=0.2))
    assert "below +0.2" in margin_only and "NoVel guard" not in margin_only
    assert "**c1**" in sentence({"zero": 400, "c1": 400, "c3": 400, "detached": 400}, _rule())


def test_no_memory_default_until_every_candidate_has_every_task_and_seed():
    records = _records(MMERS, {"zero": 400, "c1": 390, "c3": 400, "detached": 400})
    records["c3"]["popgym-B"] = records["c3"]["popgym-B"][:1]  # seed 1 missing
    outcome = _outcome(records)
    assert "c3" not in outcome["scores"] and not outcome["complete"] and outcome["top"] is None and not outcome["adopted"]


def _mujoco(scores: dict[str, float], env: str = "Ant-v5") -> dict | None:
    module = _module()
    rule = _rule()
    records = {row: {env: [_curve_run(0, [0.0, value]), _curve_run(1, [0.0, value])]} for row, value in scores.items()}
    medians = module.median_scores(rule, records, [env], (0, 1))
    return module.mujoco_outcome(rule, medians, env)


def test_a_mujoco_entry_changes_to_the_best_weight_only_if_it_is_more_than_ten_percent_above_its_mode():
    assert _mujoco({"zero": 1000, "c1": 2100, "c3": 1500, "detached": 2000})["takes"] == "detached"  # 5% above
    outcome = _mujoco({"zero": 1000, "c1": 2300, "c3": 1500, "detached": 2000})
    assert outcome == {"best_weight": "c1", "takes": "c1", "above_reference": True}
    assert not _mujoco({"zero": 2200, "c1": 2300, "c3": 1500, "detached": 2000})["above_reference"]
    # A task whose shipped mode no row runs takes the best candidate, the detached mode included.
    assert _mujoco({"zero": 600, "c1": 500, "c3": 550, "detached": 700}, env="Humanoid-v5")["takes"] == "detached"
    assert _mujoco({"zero": 600, "c1": 500, "detached": 700}) is None  # c3 missing


def test_the_declared_study_reads_its_weights_from_its_rows_overrides():
    records = importlib.import_module("reporting.records")
    rule = _module().weight_rule(records.STUDIES["ais_weight"])
    assert rule.weights == {"ais_coef_0.1": 0.1, "ais_coef_0.3": 0.3, "ais_coef_1": 1.0, "ais_coef_3": 3.0}
    assert rule.reference == "gru_ppo" and rule.detached == "ais_detached"
    assert rule.novel_tolerance == {"CartPoleNoVel-v1": 50.0, "PendulumNoVel-v1": 150.0}


def test_the_table_marks_medians_short_of_seeds_and_reads_mmer_on_popgym():
    records = _records(MMERS, {"zero": 400, "c1": 390, "c3": 400, "detached": 400})
    records["c3"]["popgym-B"] = records["c3"]["popgym-B"][:1]  # seed 1 missing
    del records["detached"]["popgym-B"]
    lines = _module().weight_table(_rule(), records, POPGYM, (0, 1), {})
    assert lines[0] == "| task (score) | zero | c1 | c3 | detached |"
    assert lines[2] == "| A (MMER) | 0.30 | 0.40 | 0.30 | 0.00 |"
    assert lines[3] == "| B (MMER) | 0.00 | 0.10 | 0.00* | … |"
