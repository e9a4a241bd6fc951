"""
A variant id takes its base task's entry: where a config file has no entry for a partially observed MuJoCo id
(``Hopper-P-v5``), the id gets the file's entry of its base task (``Hopper-v5``), so that the yml files stay the one
source of every setting. Applied wherever entries are resolved: rl-zoo's read of the config file
(``python -m sb3_ais.zoo train``), ``shipped_hyperparameters`` and the benchmark runner.
"""

from typing import Any

from sb3_ais.envs.mujoco_pomdp import base_env_id


def base_entry_name(entries: dict[str, Any], env_id: str) -> str | None:
    """
    The entry of a config file that ``env_id`` takes from its base task.

    :param entries: the config file's entries (env id or shared name -> hyperparameters)
    :param env_id: the id to train on
    :return: the base task's id where ``env_id`` is a variant without an entry of its own and the file has the base
        task's entry; else None (an entry of the id's own wins, as in rl-zoo)
    """
    base = base_env_id(env_id)
    if base is None or env_id in entries or base not in entries:
        return None
    return base


def with_base_entry(entries: dict[str, Any], env_id: str) -> dict[str, Any]:
    """
    A config file's entries with ``env_id`` added as a copy of its base task's entry (``base_entry_name``).

    :param entries: the config file's entries
    :param env_id: the id to train on
    :return: the entries, with ``env_id`` added where it takes its base task's entry (a new dict; the input is kept)
    """
    base = base_entry_name(entries, env_id)
    if base is None:
        return entries
    return {**entries, env_id: dict(entries[base])}
