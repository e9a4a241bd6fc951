"""
The AIS-weight study (``report: weight_curve``): each task's score against the coupled update's weight ``ais_coef``
with the detached mode beside it, as a table and a figure, and the study's declared rule computed from the
committed results (the memory default's weight; whether the MuJoCo entries change).

The scores are the rule's: on a POPGym task POPGym's MMER (training episodes), on another memory task the mean of
the last five deterministic evaluations, on a MuJoCo task the last evaluation's mean return; each the median over the
declared seeds.
"""

import statistics
import textwrap
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np

from .aggregates import LAST, Records, final_return, late_return, popgym_mmer
from .figures import panels, save
from .records import Study
from .rules import relative_reading


_ROUNDING = 1e-12  # a score this far below the margin is at it (the medians' differences are floats)


class WeightRule(NamedTuple):
    """
    The declared rule's settings (``report: weight_curve`` of the study).

    :param reference: the row at weight 0 (GRU-PPO)
    :param weights: candidate row -> its ``ais_coef`` (from its ``ais_coef:`` override)
    :param detached: the detached mode's row (a candidate without a weight)
    :param margin: how far above the reference's a memory score must be to be adopted
    :param novel_tolerance: non-POPGym memory task -> how far below the reference's median a candidate may be
    :param mujoco_entries: MuJoCo task -> the row of its shipped entry when the rule was declared (None: a mode no row runs)
    :param mujoco_above: how far above (a fraction of its magnitude) a coupled weight must be to replace the entry
    """

    reference: str
    weights: dict[str, float]
    detached: str
    margin: float
    novel_tolerance: dict[str, float]
    mujoco_entries: dict[str, str | None]
    mujoco_above: float

    @property
    def candidates(self) -> list[str]:
        """The four weights and the detached mode, in the curve's order."""
        return [*self.weights, self.detached]


def weight_rule(study: Study) -> WeightRule:
    """
    :param study: a study declaring ``report: weight_curve``
    :return: its rule's settings; the weights are read from the rows' ``ais_coef:`` overrides
    :raises ValueError: naming the row, for a candidate row without an ``ais_coef`` override or a row not in the study
    """
    settings = study.report["weight_curve"]
    names = {row.name for row in study.rows}
    weights = {}
    for row in study.rows:
        coefs = [item.split(":", 1)[1] for item in row.overrides if item.startswith("ais_coef:")]
        if coefs and coefs[-1] != "None":  # None: no weight (the detached mode)
            weights[row.name] = float(coefs[-1])
    unknown = {settings["reference"], settings["detached"]} - names
    if unknown or not weights:
        raise ValueError(f"study {study.name}: weight_curve names rows it lacks ({sorted(unknown)}) or no row sets ais_coef")
    return WeightRule(
        reference=settings["reference"],
        weights=weights,
        detached=settings["detached"],
        margin=float(settings["margin"]),
        novel_tolerance={env: float(value) for env, value in settings["novel_tolerance"].items()},
        mujoco_entries=dict(settings["mujoco_entries"]),
        mujoco_above=float(settings["mujoco_above"]),
    )


def task_score(rule: WeightRule, env: str, run: dict) -> float:
    """
    The rule's score of one run: POPGym's MMER, the late evaluations on the rule's other memory tasks (its
    ``novel_tolerance``), else the final one.
    """
    if env.startswith("popgym-"):
        return popgym_mmer(run)
    return late_return(run) if env in rule.novel_tolerance else final_return(run)


def score_name(rule: WeightRule, env: str) -> str:
    """What ``task_score`` reads on ``env``, in a table's or an axis's words."""
    if env.startswith("popgym-"):
        return "MMER"
    return f"last {LAST} evaluations" if env in rule.novel_tolerance else "final"


def seed_scores(rule: WeightRule, records: Records, row: str, env: str, seeds: Sequence[int]) -> list[float]:
    """:return: ``task_score`` of each of the row's runs on ``env`` whose seed is one of ``seeds`` (in seed order)"""
    return [task_score(rule, env, run) for run in records.get(row, {}).get(env, []) if run["seed"] in seeds]


def median_scores(rule: WeightRule, records: Records, envs: Sequence[str], seeds: Sequence[int]) -> dict:
    """
    :param rule: the declared rule (its reference and candidates are scored)
    :param records: row -> env -> finished runs
    :param envs: the tasks
    :param seeds: the seeds a (row, task) needs to have a median
    :return: row -> env -> the median over ``seeds`` of ``task_score``, for the (row, task) pairs with every seed
    """
    medians: dict[str, dict[str, float]] = {}
    for row in [rule.reference, *rule.candidates]:
        for env in envs:
            scores = seed_scores(rule, records, row, env, seeds)
            if len(scores) == len(seeds):  # a seed's file is read once (study_records)
                medians.setdefault(row, {})[env] = statistics.median(scores)
    return medians


def memory_outcome(rule: WeightRule, medians: Mapping[str, Mapping[str, float]], popgym: Sequence[str]) -> dict:
    """
    The rule's memory part: each candidate's memory score (the mean over the POPGym tasks of its median MMER less the
    reference's), the top candidate, and whether it clears the margin and the guard on the other memory tasks.

    :param rule: the declared rule
    :param medians: row -> env -> median score (``median_scores``)
    :param popgym: the POPGym tasks (every one is needed for a score)
    :return: ``{"scores": candidate -> memory score, "complete": bool, "top": row or None, "guard": env -> bool,
        "adopted": bool}``; ``complete`` once every candidate and the reference have every task
    """

    def has(row: str, envs: Sequence[str]) -> bool:
        return all(env in medians.get(row, {}) for env in envs)

    scores = {
        row: float(np.mean([medians[row][env] - medians[rule.reference][env] for env in popgym]))
        for row in rule.candidates
        if has(row, popgym) and has(rule.reference, popgym)
    }
    every = [*popgym, *rule.novel_tolerance]
    complete = all(has(row, every) for row in [rule.reference, *rule.candidates])
    top = max(scores, key=scores.__getitem__) if complete else None
    guard = {}
    if top is not None:
        guard = {
            env: medians[top][env] >= medians[rule.reference][env] - tolerance
            for env, tolerance in rule.novel_tolerance.items()
        }
    # "At least the margin" up to a float's rounding: 0.03 less 0.01 is 0.019999999999999993.
    adopted = top is not None and scores[top] >= rule.margin - _ROUNDING and all(guard.values())
    return {"scores": scores, "complete": complete, "top": top, "guard": guard, "adopted": adopted}


def mujoco_outcome(rule: WeightRule, medians: Mapping[str, Mapping[str, float]], env: str) -> dict | None:
    """
    The rule's MuJoCo part on one task: the candidate its entry takes (its shipped mode, replaced by the coupled weight
    with the highest score only if that is ``mujoco_above`` above it; a task whose shipped mode no row runs takes the
    best candidate) and whether that candidate is above the reference by more than ``mujoco_above``.

    :param rule: the declared rule
    :param medians: row -> env -> median score (``median_scores``)
    :param env: the MuJoCo task (a key of ``rule.mujoco_entries``)
    :return: ``{"best_weight": row, "takes": row, "above_reference": bool}``, None until every candidate and the
        reference have every seed on the task
    """
    rows = [rule.reference, *rule.candidates]
    if not all(env in medians.get(row, {}) for row in rows):
        return None
    score = {row: medians[row][env] for row in rows}
    best_weight = max(rule.weights, key=score.__getitem__)
    shipped = rule.mujoco_entries[env]
    if shipped is None:
        takes = max(rule.candidates, key=score.__getitem__)
    else:
        ahead = relative_reading(score[best_weight], score[shipped], rule.mujoco_above) == "ahead"
        takes = best_weight if ahead else shipped
    return {
        "best_weight": best_weight,
        "takes": takes,
        "above_reference": relative_reading(score[takes], score[rule.reference], rule.mujoco_above) == "ahead",
    }


def _cell(rule: WeightRule, records: Records, row: str, env: str, seeds: Sequence[int]) -> str:
    scores = seed_scores(rule, records, row, env, seeds)
    if not scores:
        return "…"
    value = statistics.median(scores)
    text = f"{value:.2f}" if env.startswith("popgym-") else f"{value:.0f}"
    return text if len(scores) == len(seeds) else f"{text}*"


def weight_table(rule: WeightRule, records: Records, envs: Sequence[str], seeds: Sequence[int], labels: dict) -> list[str]:
    """
    One row per task, one column per weight (0 first) and the detached mode: the median scores over the seeds so far
    (``*``: not every seed yet, a median the rule does not read; ``…``: none).
    """
    columns = [rule.reference, *rule.candidates]
    lines = [
        "| task (score) | " + " | ".join(labels.get(row, row) for row in columns) + " |",
        "|---|" + "---|" * len(columns),
    ]
    for env in envs:
        cells = " | ".join(_cell(rule, records, row, env, seeds) for row in columns)
        lines.append(f"| {env.removeprefix('popgym-')} ({score_name(rule, env)}) | {cells} |")
    return lines


def outcome_lines(rule: WeightRule, medians: Mapping, envs: Sequence[str], labels: dict, scores: bool = True) -> list[str]:
    """
    The rule computed from the results: the memory scores (unless ``scores`` is False) and default, and each MuJoCo
    entry's verdict.
    """
    popgym = [env for env in envs if env.startswith("popgym-")]
    memory = memory_outcome(rule, medians, popgym)
    listed = "; ".join(f"{labels.get(row, row)} {score:+.3f}" for row, score in memory["scores"].items())
    reference = labels.get(rule.reference, rule.reference)
    lines = []
    if listed and scores:
        lines.append(f"- Memory score (mean over the POPGym tasks of the median MMER gain on {reference}): {listed}.")
    top = memory["top"]
    if top is None:
        lines.append("- Memory default: not yet.")
    elif memory["adopted"]:
        lines.append(
            f"- Memory default: **{labels.get(top, top)}** (score {memory['scores'][top]:+.3f}, the NoVel guard holds)."
        )
    else:
        failed = [env for env, holds in memory["guard"].items() if not holds]
        below = memory["scores"][top] < rule.margin - _ROUNDING
        reasons = [f"{memory['scores'][top]:+.3f}, below +{rule.margin}"] if below else []
        reasons += [f"fails the NoVel guard on {', '.join(failed)}"] if failed else []
        lines.append(
            f"- Memory default: the rule picks 0, **the AIS loss does not pay on these tasks** (top candidate"
            f" {labels.get(top, top)}: {'; '.join(reasons)}); the AISPPO rows run {labels.get(top, top)}."
        )
    for env in rule.mujoco_entries:
        outcome = mujoco_outcome(rule, medians, env) if env in envs else None
        if outcome is None:
            lines.append(f"- {env}: not yet.")
            continue
        versus = "above" if outcome["above_reference"] else "not above"
        lines.append(
            f"- {env}: the entry takes **{labels.get(outcome['takes'], outcome['takes'])}**"
            f" (best weight {labels.get(outcome['best_weight'])}); {versus} GRU-PPO's score by more than"
            f" {rule.mujoco_above:.0%}."
        )
    return lines


def weight_figure(
    rule: WeightRule, records: Records, envs: Sequence[str], seeds: Sequence[int], path: Path, labels: dict
) -> None:
    """
    One panel per task: each seed's score (dots) and the median (line) against the weight (0 = GRU-PPO, evenly spaced
    positions); the detached mode's seeds as crosses right of the weights and its median as a dashed line.
    """
    weights = {rule.reference: 0.0, **rule.weights}
    figure, axes = panels(len(envs), min(5, len(envs)))
    for ax, env in zip(axes.flat, envs):
        positions, medians = [], []
        for position, row in enumerate(weights):
            values = seed_scores(rule, records, row, env, seeds)
            ax.scatter([position] * len(values), values, color="tab:blue", s=14, alpha=0.6)
            if len(values) == len(seeds):
                positions.append(position)
                medians.append(statistics.median(values))
        ax.plot(positions, medians, color="tab:blue", marker="o", label="coupled, median")
        detached = seed_scores(rule, records, rule.detached, env, seeds)
        ax.scatter([len(weights)] * len(detached), detached, color="tab:red", marker="x", s=20)
        if len(detached) == len(seeds):
            ax.axhline(statistics.median(detached), color="tab:red", linestyle="--", label=labels.get(rule.detached))
        ax.set_xticks(range(len(weights) + 1), [*(f"{w:g}" for w in weights.values()), "detached"])
        ax.set_xlabel("ais_coef (0: GRU-PPO)")
        ax.set_ylabel(f"return ({score_name(rule, env)})")
        ax.set_title(env.removeprefix("popgym-"))
        ax.legend(fontsize=7)
    save(figure, path)


def weight_curve_lines(study: Study, records: Records, envs: Sequence[str], figures: Path | None, labels: dict) -> list[str]:
    """
    The study's section part: the table of median scores, the rule computed, and the figure.

    :param study: the study (declaring ``report: weight_curve``)
    :param records: row -> env -> finished runs
    :param envs: the tasks with a finished job
    :param figures: where the figure goes (None: none)
    :param labels: row -> label
    :return: Markdown lines
    """
    rule = weight_rule(study)
    tasks = [task.env for task in study.tasks if task.env in envs]
    medians = median_scores(rule, records, tasks, study.seeds)
    lines = [
        f"Median over seeds {list(study.seeds)} of each task's score (POPGym: MMER; NoVel: the mean of the last {LAST}"
        " evaluations; MuJoCo: the final evaluation; `*`: not every seed yet):",
        "",
        *weight_table(rule, records, tasks, study.seeds, labels),
        "",
        *outcome_lines(rule, medians, [task.env for task in study.tasks], labels),
    ]
    if figures is not None:
        weight_figure(rule, records, tasks, study.seeds, figures / f"weight_curve_{study.name}.png", labels)
        lines += ["", f"![score against ais_coef](figures/weight_curve_{study.name}.png)"]
    return lines


def weight_readme_lines(study: Study, records: Records, count: str) -> list[str]:
    """
    The README's part of the study (``readme_weight``): its job count and the rule's outcome, as one paragraph (the
    figure shows the table).

    :param study: the study
    :param records: row -> env -> finished runs
    :param count: the job count's sentence
    :return: the paragraph's lines, at most 120 characters each
    """
    rule = weight_rule(study)
    tasks = [task.env for task in study.tasks]
    medians = median_scores(rule, records, tasks, study.seeds)
    labels = study.labels
    # Every candidate's memory score stays in RESULTS.md (the figure shows the curve): the README has no lines to spare.
    sentences = [line.removeprefix("- ") for line in outcome_lines(rule, medians, tasks, labels, scores=False)]
    return textwrap.wrap(" ".join([count, *sentences]), width=120, break_long_words=False, break_on_hyphens=False)
