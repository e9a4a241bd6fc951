"""
The rules selections are judged by, as functions of the committed results: a study's declaration names its rule
(``rule_check``: ``function`` and its arguments), the report evaluates it, so an outcome is computed, not typed.
"""

import statistics
from collections.abc import Callable, Collection, Mapping, Sequence
from typing import Any, NamedTuple

import numpy as np

from .aggregates import LAST, Records, best_evaluation, choose_configuration, final_return, late_return
from .field_statistics import probability_of_improvement
from .records import Study


MMER_MAX = 1.0  # POPGym's rewards are scaled so that an episode's return is at most 1


def relative_reading(ours: float, theirs: float, level_within: float) -> str:
    """
    One task's reading of two medians: ``"ahead"`` (``"behind"``) if ``ours`` is above (below) ``theirs`` by more than
    ``level_within`` times ``|theirs|``, ``"level"`` otherwise (so 0 counts any gap).

    :param ours: our row's median
    :param theirs: the other row's median
    :param level_within: the band, a fraction of the other row's median
    :return: ``"ahead"``, ``"level"`` or ``"behind"``
    """
    gap = ours - theirs
    return "level" if abs(gap) <= level_within * abs(theirs) else "ahead" if gap > 0 else "behind"


def median_over_seeds(runs: Sequence[dict], metric: Callable[[dict], float]) -> float:
    """:return: the median of ``metric`` over the runs (NaN without runs)"""
    return statistics.median(metric(run) for run in runs) if runs else float("nan")


def has_every_seed(records: Records, row: str, envs: Collection[str], seeds: Sequence[int]) -> bool:
    """:return: whether ``row`` has a finished run of every one of ``seeds`` on every one of ``envs``"""
    by_env = records.get(row, {})
    return all({run["seed"] for run in by_env.get(env, [])} >= set(seeds) for env in envs)


def of_seeds(runs: Sequence[dict], seeds: Sequence[int]) -> list[dict]:
    """:return: the runs of ``seeds`` (a selection reads its declared seeds only)"""
    return [run for run in runs if run["seed"] in seeds]


def median_final(runs: Sequence[dict], seeds: Sequence[int]) -> float:
    """:return: the median over ``seeds`` of the last evaluation's mean return (NaN without runs)"""
    return median_over_seeds(of_seeds(runs, seeds), final_return)


def popgym_score(by_env: Mapping[str, Sequence[dict]]) -> float:
    """
    POPGym's normalised mean of one row: the mean over its POPGym tasks of the median MMER over seeds (returns of
    POPGym tasks lie in [-1, 1] already).

    :param by_env: env -> the row's finished runs
    :return: the score (NaN if a POPGym task has no run)
    """
    medians = [median_over_seeds(runs, best_evaluation) for env, runs in by_env.items() if env.startswith("popgym-")]
    return float(np.mean(medians)) if medians and not any(np.isnan(medians)) else float("nan")


def memory_default_choice(
    records: Records,
    shipped: str,
    factors: Sequence[str],
    margin: float,
    novel_tolerance: Mapping[str, float],
    seeds: Sequence[int],
    tasks: Sequence[str] | None = None,
    guard_reference: str | None = None,
) -> dict:
    """
    The memory selection's rule: a factor is adopted if its POPGym score is at least ``margin`` above the shipped
    entry's and, on each non-POPGym task, its median final return is not below the guard reference's (the shipped
    entry's unless said) by more than that task's tolerance. Only complete rows (every task, every seed) are judged.

    :param records: row -> env -> finished runs
    :param shipped: the row of the shipped entry
    :param factors: the rows with one change each
    :param margin: how far above the shipped entry's score a factor must be
    :param novel_tolerance: non-POPGym task -> how far below the shipped entry's median final return a factor may be
    :param seeds: the seeds every (row, task) must have
    :param tasks: the tasks every judged row must have and is scored on (None: the shipped row's and the guard tasks)
    :param guard_reference: the row whose median finals the guard compares with (None: ``shipped``; a combination's
        round compares its score with the better adopted factor's and its guard with the shipped entry's)
    :return: ``{"scores": row -> score, "adopted": [rows], "complete": [rows], "novel": row -> env -> median final,
        "best_case": row -> score, "out_of_reach": [rows]}``: ``best_case`` is an incomplete factor's score if every
        POPGym job it still lacks reached ``MMER_MAX``; ``out_of_reach`` the incomplete factors that even then would
        not clear the margin, so that the rule's verdict on them is known before their last jobs run
    """
    envs = set(tasks) if tasks is not None else set(records.get(shipped, {})) | set(novel_tolerance)
    reference = shipped if guard_reference is None else guard_reference
    rows = list(dict.fromkeys([shipped, reference, *factors]))
    judged = [row for row in rows if has_every_seed(records, row, envs, seeds)]
    scores = {row: popgym_score({env: of_seeds(records[row][env], seeds) for env in envs}) for row in judged}
    novel = {row: {env: median_final(records[row][env], seeds) for env in novel_tolerance} for row in judged}
    popgym_envs = sorted(env for env in envs if env.startswith("popgym-"))

    def best_case(row: str) -> float:
        medians = []
        for env in popgym_envs:
            values = [best_evaluation(run) for run in of_seeds(records.get(row, {}).get(env, []), seeds)]
            medians.append(statistics.median(values + [MMER_MAX] * (len(seeds) - len(values))))
        return float(np.mean(medians))

    best = {row: best_case(row) for row in factors if row not in judged and popgym_envs}
    out_of_reach = [row for row, score in best.items() if shipped in scores and score < scores[shipped] + margin]
    adopted = []
    if shipped in scores and reference in scores:
        for row in factors:
            if row not in scores:
                continue
            above = scores[row] >= scores[shipped] + margin
            holds = all(novel[row][env] >= novel[reference][env] - tolerance for env, tolerance in novel_tolerance.items())
            if above and holds:
                adopted.append(row)
    return {
        "scores": scores,
        "adopted": adopted,
        "complete": judged,
        "novel": novel,
        "best_case": best,
        "out_of_reach": out_of_reach,
    }


def one_change_choice(
    records: Records,
    entry: str,
    candidates: Sequence[str],
    seeds: Sequence[int],
    tasks: Sequence[str],
    at_least: float = 1.0,
    above: float = 1.1,
    beside: Sequence[str] = (),
) -> dict:
    """
    A one-change selection's rule on MuJoCo-scale returns: a candidate's score on a task is its median over
    ``seeds`` of the last evaluation's mean return as a fraction of the entry's median there. A candidate is adopted if
    its score is at least ``at_least`` on every task and above ``above`` on at least one; of several, the one with the
    higher mean score (candidates are not combined). A fraction of a median that is not positive means nothing, so a
    task where the entry's median is at most 0 leaves the rule undecided. Only complete rows (every task, every seed)
    are judged.

    :param records: row -> env -> finished runs
    :param entry: the row of the entry every candidate changes one thing of
    :param candidates: the one-change rows
    :param seeds: the seeds every (row, task) must have
    :param tasks: the tasks every judged row must have and is scored on
    :param at_least: the score a candidate must reach on every task
    :param above: the score a candidate must pass on at least one task
    :param beside: rows scored the same way that choose nothing (e.g. the same GRU without the AIS loss)
    :return: ``{"medians": row -> env -> median final, "scores": row -> env -> fraction, "complete": [rows],
        "adopted": [rows passing, best first], "chosen": the adopted row or None, "undefined": [tasks where the
        entry's median is not positive]}``
    """
    rows = [row for row in dict.fromkeys([entry, *candidates, *beside]) if has_every_seed(records, row, tasks, seeds)]
    medians = {row: {env: median_final(records[row][env], seeds) for env in tasks} for row in rows}
    undefined = [env for env in tasks if entry in medians and medians[entry][env] <= 0]
    scores = {}
    if entry in medians and not undefined:
        scores = {row: {env: medians[row][env] / medians[entry][env] for env in tasks} for row in rows}
    passing = [
        row
        for row in candidates
        if row in scores
        and all(score >= at_least for score in scores[row].values())
        and any(score > above for score in scores[row].values())
    ]
    adopted = sorted(passing, key=lambda row: -float(np.mean(list(scores[row].values()))))
    return {
        "medians": medians,
        "scores": scores,
        "complete": rows,
        "adopted": adopted,
        "chosen": adopted[0] if adopted else None,
        "undefined": undefined,
    }


def _memory_default_lines(arguments: Mapping[str, Any], records: Records, tasks: Sequence[str]) -> list[str]:
    """The lines of ``memory_default_choice``: scores, guard values, what is adopted and what is out of reach."""
    outcome = memory_default_choice(records, **arguments, tasks=tasks)
    shipped, guard = arguments["shipped"], list(arguments["novel_tolerance"])
    lines = [
        f"Computed from the results (only rows with every task and seeds {list(arguments['seeds'])} are judged):",
        "",
        "| row | POPGym score (former MMER: best evaluation) | " + " | ".join(f"{env}, median final" for env in guard) + " |",
        "|---|---|" + "---|" * len(guard),
    ]
    for row in outcome["complete"]:
        novel = " | ".join(f"{outcome['novel'][row][env]:.1f}" for env in guard)
        lines.append(f"| `{row}` | {outcome['scores'][row]:.3f} | {novel} |")
    waiting = [row for row in [shipped, *arguments["factors"]] if row not in outcome["complete"]]
    if waiting:
        lines += ["", f"Not complete yet: {', '.join(f'`{row}`' for row in waiting)}."]
    for row in outcome["out_of_reach"]:
        lines += [
            "",
            f"`{row}` cannot be adopted: with every POPGym job it still lacks at MMER {MMER_MAX:.1f} its score would be"
            f" at most {outcome['best_case'][row]:.3f}, below `{shipped}`'s {outcome['scores'][shipped]:.3f}"
            f" + {arguments['margin']}.",
        ]
    if shipped in outcome["complete"] and len(outcome["complete"]) > 1:
        adopted = ", ".join(f"`{row}`" for row in outcome["adopted"]) or "none"
        lines += ["", f"Adopted so far: {adopted}."]
    return lines


def _one_change_lines(arguments: Mapping[str, Any], records: Records, tasks: Sequence[str]) -> list[str]:
    """The lines of ``one_change_choice``: each complete row's median final and fraction of the entry's, and the choice."""
    outcome = one_change_choice(records, **arguments, tasks=tasks)
    entry = arguments["entry"]
    lines = [
        f"Computed from the results (median final return over seeds {list(arguments['seeds'])}, and as a fraction of"
        f" `{entry}`'s; only rows with every task and seed are judged):",
        "",
        "| row | " + " | ".join(tasks) + " |",
        "|---|" + "---|" * len(tasks),
    ]
    for row in outcome["complete"]:
        cells = [
            f"{outcome['medians'][row][env]:.0f}" + (f" ({outcome['scores'][row][env]:.2f})" if outcome["scores"] else "")
            for env in tasks
        ]
        lines.append(f"| `{row}` | " + " | ".join(cells) + " |")
    named = [entry, *arguments["candidates"], *arguments.get("beside", ())]
    waiting = [row for row in named if row not in outcome["complete"]]
    if waiting:
        lines += ["", f"Not complete yet: {', '.join(f'`{row}`' for row in waiting)}."]
    if outcome["undefined"]:
        lines += ["", f"Undecided: `{entry}`'s median is not positive on {', '.join(outcome['undefined'])}."]
    elif entry in outcome["complete"] and set(arguments["candidates"]) & set(outcome["complete"]):
        chosen = f"`{outcome['chosen']}`" if outcome["chosen"] else "none (the entry stays)"
        lines += ["", f"Adopted so far: {chosen}."]
    return lines


_RULE_LINES = {"memory_default_choice": _memory_default_lines, "one_change_choice": _one_change_lines}


def rule_check_lines(rule_check: Mapping[str, Any], records: Records, tasks: Sequence[str]) -> list[str]:
    """
    The Markdown lines of a declared ``rule_check`` evaluated on the results so far.

    :param rule_check: ``{"function": name, **arguments}`` (a rule of this module: ``memory_default_choice`` or
        ``one_change_choice``)
    :param records: row -> env -> finished runs
    :param tasks: the study's declared tasks (every judged row must have them all)
    :return: the scores, the guard values and what the rule adopts (only complete rows are judged)
    """
    arguments = dict(rule_check)
    function = arguments.pop("function")
    if function not in _RULE_LINES:
        known = ", ".join(sorted(_RULE_LINES))
        raise ValueError(f"rule_check function {function!r} is not one of benchmarks/reporting/rules.py's ({known})")
    return _RULE_LINES[function](arguments, records, tasks)


def selection_lines(study: Study, records: Records, envs: list[str]) -> list[str]:
    """
    A selection's score table (per row and task the mean over seeds of the mean return of the last ``last``
    evaluations; the score is the mean over tasks) and, for each of ``rounds``, the row the rule chooses.
    """
    last, margin = int(study.report.get("last", LAST)), float(study.report.get("margin", 0.05))
    complete = [row.name for row in study.rows if row.name in records and all(records[row.name].get(env) for env in envs)]
    lines = [
        f"Score: mean over tasks and seeds of the mean return of the last {last} evaluations.",
        "",
        "| configuration | " + " | ".join(envs) + " | score |",
        "|---|" + "---|" * (len(envs) + 1),
    ]
    scores = {}
    for name in complete:
        per_env = [np.mean([late_return(r, last) for r in records[name][env]]) for env in envs]
        scores[name] = float(np.mean(per_env))
        lines.append(f"| `{name}` | " + " | ".join(f"{v:.3f}" for v in per_env) + f" | {scores[name]:.3f} |")
    seeds = sorted({r["seed"] for by_env in records.values() for runs in by_env.values() for r in runs})
    for number, round_ in enumerate(study.report["rounds"], start=1):
        shipped = round_["against"]
        entrants = {name: scores[name] for name in (shipped, *round_["changes"]) if name in scores}
        if shipped in entrants and len(entrants) > 1:
            chosen, why = choose_configuration(entrants, shipped=shipped, margin=margin)
            lines += ["", f"Round {number}, against `{shipped}` ({len(envs)} tasks, seeds {seeds}): **`{chosen}`**: {why}."]
    missing = [row.name for row in study.rows if row.name not in complete]
    if missing:
        lines += ["", f"Not on every task yet: {', '.join(f'`{name}`' for name in missing)}."]
    return lines


class PairReading(NamedTuple):
    """
    The rule of ``pair`` on one task.

    :param reading: "ahead", "behind", "not separated", or "seeds missing"
    :param finals: the two rows' median final returns by row name (empty where they share no seed)
    :param lates: their median means of the last ``LAST`` evaluations, the same way
    :param seeds: the seeds both rows have
    :param runs: each row's runs on those seeds, by row name (empty where they share no seed)
    :param improvement: the probability that a seed of ``ours`` ends above one of ``theirs`` (final returns, ties
        half; None where they share no seed)
    """

    reading: str
    finals: dict[str, float]
    lates: dict[str, float]
    seeds: set[int]
    runs: dict[str, list[dict]]
    improvement: float | None


def pair_reading(study: Study, records: Records, env: str) -> PairReading:
    """
    The rule of ``pair`` on one task: ``ours`` is ahead of (behind) ``theirs`` if both its median final return and its
    median mean of the last ``LAST`` evaluations are above (below) theirs, over the seeds both have and only once they
    have every one of ``seeds``; otherwise they are not separated.

    :param study: a study that declares ``report: {pair: {ours, theirs, seeds}}``
    :param records: its rows' finished runs
    :param env: the task
    :return: the reading, the medians it compares and the probability of improvement
    """
    pair = study.report["pair"]
    names = (pair["ours"], pair["theirs"])
    by_row = {name: records.get(name, {}).get(env, []) for name in names}
    common = set.intersection(*({r["seed"] for r in runs} for runs in by_row.values()))
    if not common:
        return PairReading("seeds missing", {}, {}, common, {}, None)
    runs = {name: [r for r in by_row[name] if r["seed"] in common] for name in names}
    finals = {name: float(np.median([final_return(r) for r in runs[name]])) for name in names}
    lates = {name: float(np.median([late_return(r) for r in runs[name]])) for name in names}
    ours, theirs = names
    if common != set(pair["seeds"]):
        reading = "seeds missing"
    elif finals[ours] > finals[theirs] and lates[ours] > lates[theirs]:
        reading = "ahead"
    elif finals[ours] < finals[theirs] and lates[ours] < lates[theirs]:
        reading = "behind"
    else:
        reading = "not separated"
    improvement = probability_of_improvement(*([final_return(r) for r in runs[name]] for name in names))
    return PairReading(reading, finals, lates, common, runs, improvement)


def pair_lines(study: Study, records: Records, envs: list[str]) -> list[str]:
    """
    Two rows on one task, by the rule of ``pair`` (``pair_reading``), per task that both rows have run: each seed's
    mean of the last ``LAST`` evaluations, the reading and the probability of improvement.
    """
    pair = study.report["pair"]
    ours, theirs = pair["ours"], pair["theirs"]
    lines = []
    for env in envs:
        if not (records.get(ours, {}).get(env) and records.get(theirs, {}).get(env)):
            continue
        state, finals, lates, common, runs, improvement = pair_reading(study, records, env)
        if not common:
            lines += [f"{env}: `{ours}` and `{theirs}` share no seed yet.", ""]
            continue
        lines += [
            f"Mean of the last {LAST} evaluations per seed (seed {min(common)} first): "
            + "; ".join(
                f"`{name}` " + ", ".join(f"{late_return(r):.0f}" for r in runs[name]) + f" (median {lates[name]:.0f})"
                for name in runs
            )
            + ".",
            "",
        ]
        reading = {
            "seeds missing": f"seeds {sorted(common)} so far; the rule reads the rows once both have seeds "
            f"{list(pair['seeds'])}.",
            "ahead": f"`{ours}` is ahead of `{theirs}` (median final return and median of the last evaluations both higher).",
            "behind": f"`{ours}` is behind `{theirs}` (median final return and median of the last evaluations both lower).",
            "not separated": "not separated: the median final return and the median of the last evaluations disagree.",
        }[state]
        lines += [
            f"Reading on {env} (median final return {finals[ours]:.0f} vs {finals[theirs]:.0f}, last {LAST} evaluations "
            f"{lates[ours]:.0f} vs {lates[theirs]:.0f}): {reading} Probability that a seed of `{ours}` ends above one of "
            f"`{theirs}` (final returns, ties half): {improvement:.2f}.",
        ]
    return lines
