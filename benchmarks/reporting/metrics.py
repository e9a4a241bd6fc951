"""
The scores of the memory tables, per run: POPGym's MMER (the training episodes), the former MMER (the best of the
deterministic evaluations) and the deterministic evaluation's mean of its last five, and which MMER a study reports.

Which MMER a study reports is its ``mmer`` setting (``study_mmer``): ``true`` (the default) POPGym's, from the
training episodes (``aggregates.popgym_mmer``); ``former`` the best of the deterministic evaluations, for the studies
whose jobs ran before the runner recorded training episodes or whose rules were read on it, labelled so.
"""

from collections.abc import Callable
from typing import NamedTuple

from .aggregates import LAST, best_evaluation, late_return, popgym_mmer
from .baselines import REFERENCE_POLICIES, reference_mmers, study_reference_mmers
from .records import Study


class Metric(NamedTuple):
    """
    A run's score in the memory tables.

    :param name: how a table's caption names it
    :param short: how a sentence or a header names it
    :param score: the score of a run
    :param recorded: whether a run has what ``score`` needs (jobs before the runner recorded training episodes have no
        POPGym MMER; they are left out of its cells, which say so)
    :param reference: the statistic of uniform random actions it is set beside (``baselines.reference_mmers``): its
        ``mean`` return, its former ``mmer`` under the same evaluation, or None (nothing measured alike)
    """

    name: str
    short: str
    score: Callable[[dict], float]
    recorded: Callable[[dict], bool]
    reference: str | None


POPGYM_MMER = Metric(
    "MMER (POPGym's: the best over the run of the mean return of the training episodes that ended in a 10k-step interval)",
    "MMER (POPGym)",
    popgym_mmer,
    lambda run: bool(run.get("training_returns")),
    None,  # reference_policies.py measures random actions' mean return and former MMER, not their training episodes'
)


FORMER_MMER = Metric(
    "former MMER (the best of the deterministic evaluations, what these studies called MMER before; not POPGym's)",
    "former MMER",
    best_evaluation,
    lambda run: True,
    "mmer",
)


LATE_EVALUATION = Metric(
    f"deterministic evaluation (the mean of the last {LAST} evaluations, not their maximum)",
    f"deterministic evaluation (last {LAST})",
    late_return,
    lambda run: True,
    "mean",
)


def study_mmer(study: Study) -> Metric:
    """
    :param study: a study of POPGym tasks
    :return: the MMER it reports: ``report: {mmer: true}`` (the default) POPGym's, ``mmer: former`` the former one
    :raises ValueError: for any other value
    """
    choice = study.report.get("mmer", True)
    if choice is True:
        return POPGYM_MMER
    if choice == "former":
        return FORMER_MMER
    raise ValueError(f"study {study.name}: report mmer is true (POPGym's MMER) or former (the former one), not {choice!r}")


def random_reference(study: Study, metric: Metric) -> tuple[str, dict[str, float]]:
    """:return: the header and env -> value of uniform random actions' column beside ``metric``'s table of ``study``"""
    if metric.reference is None:
        return "", {}
    if metric.reference == "mmer":
        return "random actions", study_reference_mmers(study)
    tasks = {task.env for task in study.tasks}
    means = reference_mmers(REFERENCE_POLICIES, statistic="mean")
    return "random actions", {env: mean for env, mean in means.items() if env in tasks}
