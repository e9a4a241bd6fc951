"""
rl-zoo integration: registers ``ais_ppo`` (AISPPO) and ``gru_ppo`` (the GRU-PPO baseline) in rl_zoo3's algorithm
table, with default hyperparameter files shipped in ``sb3_ais/hyperparams`` and an Optuna sampler, and gives every
POPGym id without an entry of its own the config file's shared memory entry (``popgym``, or ``popgym_box_actions``
for the tasks with continuous actions).
"""

import argparse
import contextlib
import importlib.util
from collections.abc import Iterator
from typing import Any

import yaml

from sb3_ais.common.ipm import IPM_NAMES
from sb3_ais.hyperparams import (  # the shared memory entries are re-exported here, where they were before
    HYPERPARAMS_DIR,
    MEMORY_ENTRY,
    MEMORY_ENTRY_BOX_ACTIONS,
    SHIPPED_ALGOS,
    memory_entry_name,
    with_memory_entry,
)
from sb3_ais.hyperparams.base_entries import with_base_entry

ZOO_ALGOS = {algo: getattr(importlib.import_module(module), name) for algo, (module, name) in SHIPPED_ALGOS.items()}


def convert_ais_ppo_params(params: dict[str, Any]) -> dict[str, Any]:
    """
    Turn sampled Optuna parameters into AISPPO keyword arguments (also used by rl-zoo to reload a study's best trial).

    :param params: the trial's parameters (``trial.params``)
    :return: keyword arguments of ``AISPPO``
    """
    n_steps = 2 ** params["n_steps_pow"]
    hyperparams: dict[str, Any] = {
        "n_steps": n_steps,
        # Minibatches hold whole sequences: at least one sequence, at most one rollout (checked again with n_envs).
        "batch_size": min(2 ** params["batch_size_pow"], n_steps),
        "gamma": 1 - params["one_minus_gamma"],
        "gae_lambda": 1 - params["one_minus_gae_lambda"],
        "learning_rate": params["learning_rate"],
        "n_epochs": params["n_epochs"],
        "clip_range": params["clip_range"],
        "sequence_length": params["sequence_length"],
        "policy_kwargs": {"gru_hidden_size": params["gru_hidden_size"]},
    }
    if "ais_lambda" in params:
        hyperparams.update(
            ais_lambda=params["ais_lambda"], ais_learning_rate=params["ais_learning_rate"], ais_ipm=params["ais_ipm"]
        )
    if hyperparams["sequence_length"] != "episode":
        hyperparams["sequence_length"] = min(hyperparams["sequence_length"], hyperparams["batch_size"])
    return hyperparams


# The entry rl-zoo's objective starts a trial from (its ``_hyperparams``), while the trial's sampler runs: rl-zoo
# replaces every key a sampler returns, so sampled policy_kwargs alone would drop the entry's (detach_ais,
# actor_critic_input, next_state_indices).
_TRIAL_ENTRY: dict[str, Any] = {}


def with_entry_kept(sampled: dict[str, Any], entry: dict[str, Any] | None, use_ais_loss: bool) -> dict[str, Any]:
    """
    Sampled parameters made to keep what the entry sets and the sampler does not sample.

    :param sampled: ``convert_ais_ppo_params``'s result
    :param entry: the entry the trial starts from (None: none)
    :param use_ais_loss: whether the algorithm trains the AIS loss (AISPPO)
    :return: the sampled parameters with the entry's ``policy_kwargs`` beneath the sampled ones and, for AISPPO, the
        AIS minibatches at PPO's sampled size (an entry's ``ais_batch_size`` can exceed a sampled rollout)
    """
    entry_policy_kwargs = dict((entry or {}).get("policy_kwargs") or {})
    kept = {**sampled, "policy_kwargs": {**entry_policy_kwargs, **sampled["policy_kwargs"]}}
    if use_ais_loss:
        kept["ais_batch_size"] = None
    return kept


def _suggest_common_params(trial: Any) -> None:
    # The parameters GRU-PPO and AISPPO share: PPO's main ones, the GRU size and the sequence length.
    trial.suggest_int("n_steps_pow", 8, 11)
    trial.suggest_int("batch_size_pow", 6, 9)
    trial.suggest_float("one_minus_gamma", 0.0001, 0.03, log=True)
    trial.suggest_float("one_minus_gae_lambda", 0.001, 0.1, log=True)
    trial.suggest_float("learning_rate", 1e-5, 2e-3, log=True)
    trial.suggest_categorical("n_epochs", [5, 10, 12, 20])
    trial.suggest_categorical("clip_range", [0.1, 0.2, 0.3])
    trial.suggest_categorical("sequence_length", [16, 32, 64, "episode"])
    trial.suggest_categorical("gru_hidden_size", [64, 128, 256])


def sample_ais_ppo_params(trial: Any, n_actions: int, n_envs: int, additional_args: dict) -> dict[str, Any]:
    """
    Optuna sampler for AISPPO: PPO's main parameters plus the AIS ones (λ, ais_learning_rate, IPM, hidden size); the
    entry's other ``policy_kwargs`` (its update mode among them) are kept (``with_entry_kept``).

    :param trial: Optuna trial
    :param n_actions: number of actions (unused, rl-zoo's sampler signature)
    :param n_envs: number of environments (unused)
    :param additional_args: rl-zoo's extra arguments (unused)
    :return: keyword arguments of ``AISPPO``
    """
    _suggest_common_params(trial)
    trial.suggest_float("ais_lambda", 0.0, 1.0)
    trial.suggest_float("ais_learning_rate", 1e-4, 5e-3, log=True)
    trial.suggest_categorical("ais_ipm", list(IPM_NAMES))
    return with_entry_kept(convert_ais_ppo_params(trial.params), _TRIAL_ENTRY.get("entry"), use_ais_loss=True)


def sample_gru_ppo_params(trial: Any, n_actions: int, n_envs: int, additional_args: dict) -> dict[str, Any]:
    """
    Optuna sampler for the GRU-PPO baseline: ``sample_ais_ppo_params`` without the AIS parameters.

    :param trial: Optuna trial
    :param n_actions: number of actions (unused)
    :param n_envs: number of environments (unused)
    :param additional_args: rl-zoo's extra arguments (unused)
    :return: keyword arguments of ``GRUPPO``
    """
    _suggest_common_params(trial)
    return with_entry_kept(convert_ais_ppo_params(trial.params), _TRIAL_ENTRY.get("entry"), use_ais_loss=False)


# Set by ``python -m sb3_ais.zoo train --memory-entry`` (``use_memory_entry_for_any_env``).
_MEMORY_ENTRY_FOR_ANY_ENV = {"on": False}


def use_memory_entry_for_any_env(on: bool = True) -> None:
    """
    Make rl-zoo give the trained env the config file's shared memory entry whatever its id (``with_memory_entry``'s
    ``any_env``), in this process.

    :param on: True: every env gets the shared memory entry; False: only POPGym ids without an entry of their own
    """
    _MEMORY_ENTRY_FOR_ANY_ENV["on"] = on


@contextlib.contextmanager
def _yaml_with_memory_entry(exp_manager: Any, env_id: str) -> Iterator[None]:
    # rl-zoo's read_hyperparameters does the lookup right after loading the file (yaml.safe_load): the loaded entries
    # get the id first. Scoped to one call, so nothing else that reads yaml is affected.
    class _Yaml:
        def __getattr__(self, name: str) -> Any:
            return getattr(yaml, name)

        @staticmethod
        def safe_load(stream: Any) -> Any:
            loaded = yaml.safe_load(stream)
            if not isinstance(loaded, dict):
                return loaded
            loaded = with_base_entry(loaded, env_id)  # Hopper-P-v5 takes Hopper-v5's entry
            return with_memory_entry(loaded, env_id, any_env=_MEMORY_ENTRY_FOR_ANY_ENV["on"])

    exp_manager.yaml = _Yaml()
    try:
        yield
    finally:
        exp_manager.yaml = yaml


def register_with_zoo() -> None:
    """
    Add ``ais_ppo`` and ``gru_ppo`` to rl_zoo3's algorithm table, Optuna samplers and parameter converters, let
    rl-zoo's schedule strings (``lin_0.001``) apply to ``ais_learning_rate`` as they do to ``learning_rate``, and give
    POPGym ids without an entry the config file's shared memory entry (``with_memory_entry``; for every algorithm).
    """
    from rl_zoo3 import exp_manager, hyperparams_opt, utils

    utils.ALGOS.update(ZOO_ALGOS)
    hyperparams_opt.HYPERPARAMS_SAMPLER.update(ais_ppo=sample_ais_ppo_params, gru_ppo=sample_gru_ppo_params)
    hyperparams_opt.HYPERPARAMS_CONVERTER.update(ais_ppo=convert_ais_ppo_params, gru_ppo=convert_ais_ppo_params)

    manager = exp_manager.ExperimentManager
    if not getattr(manager.objective, "_exposes_entry", False):
        objective = manager.objective

        def objective_with_entry(self: Any, trial: Any) -> float:
            _TRIAL_ENTRY["entry"] = self._hyperparams  # for the samplers (with_entry_kept)
            try:
                return objective(self, trial)
            finally:
                _TRIAL_ENTRY.pop("entry", None)

        objective_with_entry._exposes_entry = True  # type: ignore[attr-defined]
        manager.objective = objective_with_entry  # type: ignore[method-assign]
    if not getattr(manager.read_hyperparameters, "_adds_memory_entry", False):
        read_hyperparameters = manager.read_hyperparameters

        def read_with_memory_entry(self: Any) -> Any:
            with _yaml_with_memory_entry(exp_manager, self.env_name.gym_id):
                return read_hyperparameters(self)

        read_with_memory_entry._adds_memory_entry = True  # type: ignore[attr-defined]
        manager.read_hyperparameters = read_with_memory_entry  # type: ignore[method-assign]
    if getattr(manager._preprocess_schedules, "_handles_ais_learning_rate", False):
        return
    preprocess = manager._preprocess_schedules

    def preprocess_with_ais(hyperparams: dict[str, Any]) -> dict[str, Any]:
        ais_learning_rate = hyperparams.pop("ais_learning_rate", None)
        hyperparams = preprocess(hyperparams)
        if ais_learning_rate is not None:
            hyperparams["ais_learning_rate"] = preprocess({"learning_rate": ais_learning_rate})["learning_rate"]
        return hyperparams

    preprocess_with_ais._handles_ais_learning_rate = True  # type: ignore[attr-defined]
    manager._preprocess_schedules = staticmethod(preprocess_with_ais)  # type: ignore[method-assign]


def zoo_flags(argv: list[str]) -> argparse.Namespace:
    """
    The rl_zoo3 flags sb3-ais reads (``algo``, ``env``, ``conf_file``, ``gym_packages``), parsed as rl_zoo3's own
    parser parses them: ``--flag VALUE``, ``--flag=VALUE``, ``-conf=VALUE``, an unambiguous prefix such as ``--conf``,
    the last one winning. Every other argument is left to rl_zoo3.

    :param argv: rl_zoo3 train or enjoy arguments
    :return: the four values, None where not given
    """
    parser = argparse.ArgumentParser(add_help=False)
    parser.add_argument("--algo")
    parser.add_argument("--env")
    parser.add_argument("-conf", "--conf-file", dest="conf_file")
    parser.add_argument("--gym-packages", nargs="+")
    flags, _ = parser.parse_known_args(argv)
    return flags


def with_default_config(argv: list[str]) -> list[str]:
    """
    Add ``--conf-file sb3_ais/hyperparams/<algo>.yml`` to rl-zoo train arguments for our algorithms when the user
    gave no config file.

    :param argv: rl_zoo3 train arguments
    :return: the arguments, possibly with the config file added
    """
    flags = zoo_flags(argv)
    if flags.algo in ZOO_ALGOS and flags.conf_file is None:
        return [*argv, "--conf-file", str(HYPERPARAMS_DIR / f"{flags.algo}.yml")]
    return list(argv)


def with_gym_packages(argv: list[str]) -> list[str]:
    """
    Add ``--gym-packages popgym`` to rl-zoo arguments whose ``--env`` is a POPGym id (``popgym-...``) when the user
    named no gym package, so that the POPGym ids are registered; a clear error if POPGym is not installed.

    :param argv: rl_zoo3 train or enjoy arguments
    :return: the arguments, possibly with the package added
    """
    flags = zoo_flags(argv)
    env = flags.env
    if env is None or not env.startswith("popgym-"):
        return list(argv)
    if importlib.util.find_spec("popgym") is None:
        raise SystemExit(f"--env {env} is a POPGym task, and POPGym is not installed: pip install 'sb3-ais[memory]'")
    if flags.gym_packages is not None:
        return list(argv)
    return [*argv, "--gym-packages", "popgym"]


__all__ = [
    "HYPERPARAMS_DIR",
    "MEMORY_ENTRY",
    "MEMORY_ENTRY_BOX_ACTIONS",
    "ZOO_ALGOS",
    "convert_ais_ppo_params",
    "memory_entry_name",
    "register_with_zoo",
    "sample_ais_ppo_params",
    "sample_gru_ppo_params",
    "use_memory_entry_for_any_env",
    "with_default_config",
    "with_gym_packages",
    "with_memory_entry",
    "zoo_flags",
]
