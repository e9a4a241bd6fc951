"""
The returns of policies that learn nothing on the POPGym tasks (``benchmarks/reference_policies.py``): the reference
a row has to clear to have learnt anything.
"""

import functools
import json
from pathlib import Path

from .records import HERE, Study

# Returns of policies that learn nothing on the POPGym tasks (benchmarks/reference_policies.py).
REFERENCE_POLICIES = HERE / "results" / "reference_policies.json"
# The evaluation those references' former MMERs assume (reference_policies.EVALUATIONS, EVALUATION_EPISODES): 50
# evaluations of 10 episodes. A task evaluated otherwise gets none: the best of fewer (more) means lies lower (higher).
REFERENCE_EVALUATIONS, REFERENCE_EPISODES = 50, 10


def read_reference_policies(path: Path) -> dict | None:
    """
    :param path: the JSON file ``benchmarks/reference_policies.py`` writes
    :return: its contents (None if it does not exist), read once per version of the file as several sections use it;
        one shared object: read it, do not change it
    """
    if not path.exists():
        return None
    return _read_json(path, path.stat().st_mtime_ns)


@functools.cache
def _read_json(path: Path, modified_ns: int) -> dict:
    # ``modified_ns`` is part of the key only: a rewritten file is read again.
    return json.loads(path.read_text())


def reference_mmers(path: Path, policy: str = "uniform random", statistic: str = "mmer") -> dict[str, float]:
    """
    :param path: the JSON file ``benchmarks/reference_policies.py`` writes
    :param policy: a policy it scores on every task
    :param statistic: ``mmer`` (its former MMER under the memory studies' evaluation) or ``mean`` (its mean return)
    :return: env -> that statistic of the policy (tasks without one left out)
    """
    data = read_reference_policies(path)
    if data is None:
        return {}
    returns = data["returns"]
    return {env: row[policy][statistic] for env, row in returns.items() if row.get(policy, {}).get(statistic) is not None}


def reference_policy_lines(path: Path) -> tuple[list[str], dict[str, dict[str, float]]]:
    """
    The returns of policies that learn nothing (``benchmarks/reference_policies.py``), as a Markdown table.

    :param path: the JSON file the script writes
    :return: the table's lines and env -> policy -> mean return (both empty if the file does not exist)
    """
    data = read_reference_policies(path)
    if data is None:
        return [], {}
    means = {env: {name: row["mean"] for name, row in by_policy.items()} for env, by_policy in data["returns"].items()}
    lines = [
        f"What policies that learn nothing score (`{data['command']}`; uniform random is stochastic, the rows above are",
        "evaluated deterministically; Battleship's sweep and one-cell policies need nothing but the previous action,",
        "which every Battleship row is given): a row at the uniform-random return has learnt nothing.",
        "",
        "| task | policy | mean return ± standard error | former MMER under the studies' evaluation | episodes |",
        "|---|---|---|---|---|",
    ]
    for env, by_policy in data["returns"].items():
        for name, row in by_policy.items():
            mmer = "—" if row.get("mmer") is None else f"{row['mmer']:.2f}"
            lines.append(f"| {env} | {name} | {row['mean']:.2f} ± {row['standard_error']:.2f} | {mmer} | {row['episodes']} |")
    return lines, means


def study_reference_mmers(study: Study) -> dict[str, float]:
    """:return: env -> uniform random actions' former MMER, on the study's tasks evaluated as the reference assumes"""
    evaluated = {
        task.env
        for task in study.tasks
        if task.budget // task.eval_freq == REFERENCE_EVALUATIONS and task.eval_episodes == REFERENCE_EPISODES
    }
    return {env: mmer for env, mmer in reference_mmers(REFERENCE_POLICIES).items() if env in evaluated}
