"""
The shipped hyperparameters (``ais_ppo.yml``, ``gru_ppo.yml`` and the paper's ``*_paper.yml`` in this folder) for
Python users, read and preprocessed as ``python -m sb3_ais.zoo train`` reads them:

.. code-block:: python

    from sb3_ais import make_shipped

    model = make_shipped("ais_ppo", "Hopper-v5", seed=0)  # the shipped Hopper-v5 entry, on a VecNormalize env
    model.learn(1_000_000)

The entry is the env id's own, else, for a POPGym id (``popgym-...``), the file's shared memory entry
(``popgym``, or ``popgym_box_actions`` for continuous actions; ``with_memory_entry``), else ``default``.
Its rl-zoo keys are applied as rl-zoo applies them: ``n_envs``, ``env_wrapper``, ``vec_env_wrapper``,
``frame_stack``, ``env_kwargs``, ``monitor_kwargs`` and ``normalize`` (``True`` or a ``"dict(...)"`` string: the
``VecNormalize`` keyword arguments, with the entry's ``gamma``) build the environment; ``policy_kwargs`` strings are
evaluated (with ``nn``, ``th`` and ``np`` in scope); ``lin_<x>`` strings of ``learning_rate``, ``clip_range``,
``clip_range_vf`` and ``ais_learning_rate`` become linear schedules from ``x`` to 0; ``n_timesteps`` is kept as the
entry's suggested budget. rl_zoo3 is not needed (except to register the NoVel ids, as rl-zoo does).
"""

import importlib
import importlib.util
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch as th
import yaml
from gymnasium import spaces
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.utils import LinearSchedule
from stable_baselines3.common.vec_env import VecEnv, VecFrameStack, VecNormalize
from torch import nn

from sb3_ais.hyperparams.base_entries import base_entry_name, with_base_entry
from sb3_ais.hyperparams.normalization import StatisticsSource, copy_statistics

HYPERPARAMS_DIR = Path(__file__).resolve().parent
# algo name (rl-zoo's --algo) -> (module, class) of the algorithm; imported when used (no import cycle with sb3_ais)
SHIPPED_ALGOS = {"ais_ppo": ("sb3_ais.ais_ppo", "AISPPO"), "gru_ppo": ("sb3_ais.gru_ppo", "GRUPPO")}
# Keys of an rl-zoo entry that are not constructor arguments: they build the environment (or set the budget).
ZOO_ONLY_KEYS = (
    "policy",
    "n_timesteps",
    "n_envs",
    "normalize",
    "env_wrapper",
    "vec_env_wrapper",
    "frame_stack",
    "env_kwargs",
    "monitor_kwargs",
    "callback",
)
# Keys whose "lin_<x>" strings are schedules (rl-zoo's, and ais_learning_rate as sb3_ais.zoo adds it).
SCHEDULE_KEYS = ("learning_rate", "clip_range", "clip_range_vf", "ais_learning_rate")
# Names the policy_kwargs and normalize strings may use (rl-zoo evaluates them in a module that imports these).
_EVAL_NAMESPACE = {"nn": nn, "th": th, "torch": th, "np": np}


def _wrapper(spec: Any, what: str) -> Callable | None:
    """An rl-zoo ``env_wrapper`` / ``vec_env_wrapper`` value (a name, ``{name: kwargs}``, or a list of them) as one
    callable that applies them in order, as ``rl_zoo3.utils.get_wrapper_class``."""
    if spec is None:
        return None
    wrappers = []
    for item in spec if isinstance(spec, list) else [spec]:
        if isinstance(item, dict):
            if len(item) != 1:
                raise ValueError(f"{what}: expected {{wrapper name: kwargs}} with one key, got {item}")
            ((name, kwargs),) = item.items()
        else:
            name, kwargs = item, {}
        if isinstance(name, str):
            module, _, attribute = name.rpartition(".")
            if not module:
                raise ValueError(f"{what}: {name!r} is not a full name (module.Wrapper)")
            wrapper = getattr(importlib.import_module(module), attribute)
        elif callable(name):
            wrapper = name
        else:
            raise ValueError(f"{what}: expected a wrapper name or class, got {name!r}")
        wrappers.append((wrapper, dict(kwargs or {})))

    def wrap(env: Any) -> Any:
        for wrapper, kwargs in wrappers:
            env = wrapper(env, **kwargs)
        return env

    return wrap


def _schedule(key: str, value: Any) -> Any:
    """``lin_<x>`` as a linear schedule from x (progress remaining 1) to 0 (rl-zoo's ``SimpleLinearSchedule``)."""
    if not isinstance(value, str):
        return value
    kind, _, initial = value.partition("_")
    try:
        initial_value = float(initial)
    except ValueError:
        initial_value = None
    if kind != "lin" or initial_value is None:
        raise ValueError(f"{key}: {value!r} is not a schedule rl-zoo reads; write lin_<initial value>, e.g. lin_0.001")
    return LinearSchedule(initial_value, 0.0, 1.0)


def _register(env_id: str) -> None:
    """Register ``env_id`` the way rl-zoo would: POPGym's ids by importing POPGym, the NoVel ids by rl_zoo3."""
    if env_id in gym.registry:
        return
    if env_id.startswith("popgym-"):
        if importlib.util.find_spec("popgym") is None:
            raise ValueError(f"{env_id} is a POPGym task, and POPGym is not installed: pip install 'sb3-ais[memory]'")
        importlib.import_module("popgym")
    elif importlib.util.find_spec("rl_zoo3") is not None:
        importlib.import_module("rl_zoo3.import_envs")  # CartPoleNoVel-v1 and rl-zoo's other registrations
    if env_id not in gym.registry:
        hint = " (the NoVel ids need rl_zoo3: pip install 'sb3-ais[zoo]')" if "NoVel" in env_id else ""
        raise ValueError(f"{env_id} is not a registered environment id{hint}")


# The shared memory entries of a config file: one for POPGym tasks with discrete actions, one for continuous actions
# (no entropy bonus: the Pendulum tasks).
MEMORY_ENTRY = "popgym"
MEMORY_ENTRY_BOX_ACTIONS = "popgym_box_actions"


def memory_entry_name(env_id: str) -> str:
    """
    The shared config entry a POPGym task gets when the config file has no entry of its own for it.

    :param env_id: a registered id (a POPGym one, ``popgym-...``, needs POPGym imported)
    :return: ``"popgym_box_actions"`` for a task with a ``Box`` action space, else ``"popgym"``
    """
    env = gym.make(env_id)
    try:
        return MEMORY_ENTRY_BOX_ACTIONS if isinstance(env.action_space, spaces.Box) else MEMORY_ENTRY
    finally:
        env.close()


def with_memory_entry(hyperparams: dict[str, Any], env_id: str, any_env: bool = False) -> dict[str, Any]:
    """
    A config file's entries with ``env_id`` added as its shared memory entry, for a POPGym id that has none of its own
    (an entry of the id's own wins, as in rl-zoo; ids of other suites and files without the shared entry are left to
    rl-zoo's lookup).

    :param hyperparams: the config file's entries (env id or ``default`` -> hyperparameters)
    :param env_id: the id to train on
    :param any_env: give ``env_id`` the shared memory entry whatever it is, in place of an entry of its own too
        (``python -m sb3_ais.zoo train --memory-entry``: the memory default on a task outside POPGym)
    :return: the entries, with ``env_id`` added where it gets the shared entry
    """
    if not any_env and (not env_id.startswith("popgym-") or env_id in hyperparams):
        return hyperparams
    entry = memory_entry_name(env_id)
    if entry not in hyperparams:
        if any_env:
            raise ValueError(f"--memory-entry: the config file has no shared memory entry {entry!r}")
        return hyperparams
    return {**hyperparams, env_id: dict(hyperparams[entry])}


@dataclass(frozen=True)
class ShippedHyperparameters:
    """
    One entry of a shipped config file, preprocessed: the constructor's keyword arguments and how to build the
    environment. Made by ``shipped_hyperparameters``.

    :param algo: the algorithm's name as rl-zoo's ``--algo`` (``"ais_ppo"`` or ``"gru_ppo"``)
    :param env_id: the environment id
    :param entry: the entry of the file that was used: ``env_id`` itself, ``"popgym"`` / ``"popgym_box_actions"``
        (the shared POPGym entries), the base task's id (``"Hopper-v5"`` for ``"Hopper-P-v5"``) or ``"default"``
    :param config_file: the config file read
    :param policy: the entry's policy (``"AISGRUPolicy"``, or a class for a dotted name)
    :param kwargs: keyword arguments of the algorithm's constructor, besides ``policy`` and ``env``
    :param n_envs: number of environments
    :param n_timesteps: the entry's budget (rl-zoo's ``n_timesteps``; ``-n`` overrides it there)
    :param normalize_kwargs: ``VecNormalize`` keyword arguments (``gamma`` included), or None: no normalisation
    :param env_wrapper: applied to each environment after SB3's ``Monitor`` (rl-zoo's ``env_wrapper``), or None
    :param vec_env_wrapper: applied to the vectorised environment before ``VecNormalize``, or None
    :param frame_stack: frames stacked after ``VecNormalize`` (``VecFrameStack``), or None
    :param env_kwargs: keyword arguments of ``gym.make``
    :param monitor_kwargs: keyword arguments of SB3's ``Monitor``
    :param callback: the entry's rl-zoo ``callback`` value, not applied here (None in the shipped files)
    """

    algo: str
    env_id: str
    entry: str
    config_file: Path
    policy: Any
    kwargs: dict[str, Any]
    n_envs: int = 1
    n_timesteps: int | None = None
    normalize_kwargs: dict[str, Any] | None = None
    env_wrapper: Callable | None = None
    vec_env_wrapper: Callable | None = None
    frame_stack: int | None = None
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    monitor_kwargs: dict[str, Any] = field(default_factory=dict)
    callback: Any = None

    @property
    def algorithm(self) -> type:
        """The algorithm class (``AISPPO`` or ``GRUPPO``)."""
        module, name = SHIPPED_ALGOS[self.algo]
        return getattr(importlib.import_module(module), name)

    def make_env(
        self,
        n_envs: int | None = None,
        seed: int | None = None,
        eval_env: bool = False,
        statistics: StatisticsSource | None = None,
        **make_vec_env_kwargs: Any,
    ) -> VecEnv:
        """
        The entry's environment, as rl-zoo builds it: ``make_vec_env`` with the entry's ``env_wrapper``, then its
        ``vec_env_wrapper``, ``VecNormalize`` and ``VecFrameStack``.

        :param n_envs: number of environments (None: the entry's ``n_envs``)
        :param seed: seed of the first environment (the others get ``seed + i``)
        :param eval_env: an evaluation environment: ``VecNormalize`` neither updates its statistics nor normalises
            rewards (as rl-zoo's). Without ``statistics`` they are fresh (mean 0, variance 1) and stay so, which is
            what ``EvalCallback`` wants (it copies the training statistics in before each evaluation; so no warning);
            to evaluate a trained model pass its ``statistics``
        :param statistics: the normalisation statistics to start from, copied (not shared: the source keeps updating
            its own): a trained model, its env or ``VecNormalize``, or a file ``VecNormalize.save`` wrote
            (``save_shipped``'s ``path/vecnormalize.pkl``); None: fresh. An entry that normalises needs statistics
            in the source, one that does not refuses them
        :param make_vec_env_kwargs: further arguments of ``make_vec_env`` (``vec_env_cls``, ``monitor_dir``, ...)
        :return: the vectorised environment
        """
        _register(self.env_id)
        spec = gym.spec(self.env_id)
        env_kwargs = {**self.env_kwargs, **make_vec_env_kwargs.pop("env_kwargs", {})}
        monitor_kwargs = {**self.monitor_kwargs, **make_vec_env_kwargs.pop("monitor_kwargs", {})}
        env = make_vec_env(
            spec.make,  # as rl-zoo: also works in subprocesses when the id was registered by an import
            n_envs=self.n_envs if n_envs is None else n_envs,
            seed=seed,
            env_kwargs=env_kwargs,
            wrapper_class=self.env_wrapper,
            monitor_kwargs=monitor_kwargs,
            **make_vec_env_kwargs,
        )
        if self.vec_env_wrapper is not None:
            env = self.vec_env_wrapper(env)
        if self.normalize_kwargs is not None:
            normalize_kwargs = dict(self.normalize_kwargs)
            if eval_env:
                normalize_kwargs.update(norm_reward=False, training=False)
            env = VecNormalize(env, **normalize_kwargs)
        if self.frame_stack is not None:
            env = VecFrameStack(env, self.frame_stack)
        if statistics is not None:
            copy_statistics(statistics, env, f"the {self.entry!r} entry of {self.config_file.name} ({self.env_id})")
        return env

    def make_model(self, env: VecEnv | None = None, seed: int | None = None, **kwargs: Any) -> Any:
        """
        The algorithm with the entry's keyword arguments.

        :param env: the environment (None: ``self.make_env(seed=seed)``)
        :param seed: seed of the model (and of the environment built here)
        :param kwargs: constructor arguments that replace the entry's (``verbose``, ``tensorboard_log``, ``device``;
            a ``policy_kwargs`` given here replaces the entry's whole dict)
        :return: the untrained model (``AISPPO`` or ``GRUPPO``)
        """
        if env is None:
            env = self.make_env(seed=seed)
        return self.algorithm(self.policy, env, seed=seed, **{**self.kwargs, **kwargs})


def _config_entries(config_file: Path) -> dict[str, Any]:
    entries = yaml.safe_load(config_file.read_text())  # as rl-zoo (anchors and merge keys resolved)
    if not isinstance(entries, dict):
        raise ValueError(f"{config_file}: not an rl-zoo hyperparameter file (a mapping of env ids to entries)")
    return entries


def shipped_hyperparameters(algo: str, env_id: str, config_file: str | Path | None = None) -> ShippedHyperparameters:
    """
    The shipped hyperparameters of ``algo`` on ``env_id``: the entry ``python -m sb3_ais.zoo train --algo ALGO
    --env ENV_ID`` uses, preprocessed as rl-zoo preprocesses it.

    :param algo: ``"ais_ppo"`` (AISPPO) or ``"gru_ppo"`` (the GRU-PPO baseline)
    :param env_id: a registered environment id (POPGym ids register themselves when POPGym is installed)
    :param config_file: an rl-zoo hyperparameter file (None: ``sb3_ais/hyperparams/<algo>.yml``; the paper's table is
        ``sb3_ais/hyperparams/<algo>_paper.yml``)
    :return: the constructor's keyword arguments and the environment's settings
    """
    if algo not in SHIPPED_ALGOS:
        raise ValueError(
            f"No shipped hyperparameters for algo {algo!r}: choose one of {sorted(SHIPPED_ALGOS)} "
            "(AISPPO and the GRU-PPO baseline; rl-zoo's own algorithms have their settings in rl_zoo3)"
        )
    config_file = Path(config_file) if config_file is not None else HYPERPARAMS_DIR / f"{algo}.yml"
    entries = _config_entries(config_file)
    base_entry = base_entry_name(entries, env_id)  # a partially observed MuJoCo id takes its base task's entry
    entries = with_base_entry(entries, env_id)
    own_entry = env_id in entries
    if not own_entry and env_id.startswith("popgym-"):
        _register(env_id)  # the shared entry depends on the action space
        entries = with_memory_entry(entries, env_id)
    if env_id in entries:
        name = (base_entry or env_id) if own_entry else memory_entry_name(env_id)
        hyperparams = dict(entries[env_id])
    elif "default" in entries:
        # A misspelt id would quietly get the default entry: it must at least be an environment.
        _register(env_id)
        name, hyperparams = "default", dict(entries["default"])
    else:
        raise ValueError(f"{config_file} has no entry for {env_id} and no 'default' entry")

    # rl-zoo: schedules, then normalize (gamma from the entry), policy_kwargs evaluated, the zoo-only keys removed.
    for key in SCHEDULE_KEYS:
        if key in hyperparams:
            hyperparams[key] = _schedule(key, hyperparams[key])
    normalize = hyperparams.get("normalize", False)
    normalize_kwargs = None
    if normalize:
        if isinstance(normalize, str):
            normalize = eval(normalize, dict(_EVAL_NAMESPACE))
        normalize_kwargs = dict(normalize) if isinstance(normalize, dict) else {}
        if "gamma" in hyperparams:
            normalize_kwargs["gamma"] = hyperparams["gamma"]
    if isinstance(hyperparams.get("policy_kwargs"), str):
        hyperparams["policy_kwargs"] = eval(hyperparams["policy_kwargs"], dict(_EVAL_NAMESPACE))
    policy = hyperparams.get("policy", "AISGRUPolicy")
    if isinstance(policy, str) and "." in policy:
        module, _, attribute = policy.rpartition(".")
        policy = getattr(importlib.import_module(module), attribute)
    env_kwargs = hyperparams.get("env_kwargs") or {}
    monitor_kwargs = hyperparams.get("monitor_kwargs") or {}
    if isinstance(monitor_kwargs, str):
        monitor_kwargs = eval(monitor_kwargs, dict(_EVAL_NAMESPACE))
    n_timesteps = hyperparams.get("n_timesteps")
    return ShippedHyperparameters(
        algo=algo,
        env_id=env_id,
        entry=name,
        config_file=config_file,
        policy=policy,
        kwargs={key: value for key, value in hyperparams.items() if key not in ZOO_ONLY_KEYS},
        n_envs=int(hyperparams.get("n_envs", 1)),
        n_timesteps=None if n_timesteps is None else int(n_timesteps),
        normalize_kwargs=normalize_kwargs,
        env_wrapper=_wrapper(hyperparams.get("env_wrapper"), "env_wrapper"),
        vec_env_wrapper=_wrapper(hyperparams.get("vec_env_wrapper"), "vec_env_wrapper"),
        frame_stack=hyperparams.get("frame_stack"),
        env_kwargs=dict(env_kwargs),
        monitor_kwargs=dict(monitor_kwargs),
        callback=hyperparams.get("callback"),
    )


def make_shipped(
    algo: str,
    env_id: str,
    n_envs: int | None = None,
    seed: int | None = None,
    config_file: str | Path | None = None,
    **kwargs: Any,
) -> Any:
    """
    ``AISPPO`` (or ``GRUPPO``) with the shipped hyperparameters of ``env_id``, on the environment they specify
    (vectorised, wrapped, ``VecNormalize`` where the entry normalises): what ``python -m sb3_ais.zoo train`` builds.
    The environment is ``model.get_env()``; an evaluation environment of the trained model is
    ``shipped_hyperparameters(algo, env_id).make_env(eval_env=True, statistics=model)``; ``save_shipped`` and
    ``load_shipped`` (``sb3_ais.hyperparams.saving``) save and load it with its ``VecNormalize`` statistics.

    :param algo: ``"ais_ppo"`` (AISPPO) or ``"gru_ppo"`` (the GRU-PPO baseline)
    :param env_id: a registered environment id
    :param n_envs: number of environments (None: the entry's)
    :param seed: seed of the model and of the environments
    :param config_file: an rl-zoo hyperparameter file (None: the shipped ``sb3_ais/hyperparams/<algo>.yml``)
    :param kwargs: constructor arguments that replace the entry's (``verbose``, ``tensorboard_log``, ``device``; a
        ``policy_kwargs`` given here replaces the entry's whole dict)
    :return: the untrained model
    """
    if n_envs is not None and not (isinstance(n_envs, int) and n_envs >= 1):
        raise ValueError(f"n_envs must be an int >= 1 or None (the entry's), got {n_envs!r}")
    settings = shipped_hyperparameters(algo, env_id, config_file)
    if settings.callback is not None:
        # rl-zoo passes an entry's callback to learn(); a model has nowhere to keep it.
        warnings.warn(
            f"the {settings.entry!r} entry of {settings.config_file} has a callback ({settings.callback!r}), which "
            "make_shipped does not apply: pass it to model.learn(callback=...)",
            stacklevel=2,
        )
    return settings.make_model(settings.make_env(n_envs=n_envs, seed=seed), seed=seed, **kwargs)


__all__ = [
    "HYPERPARAMS_DIR",
    "MEMORY_ENTRY",
    "MEMORY_ENTRY_BOX_ACTIONS",
    "ShippedHyperparameters",
    "make_shipped",
    "memory_entry_name",
    "shipped_hyperparameters",
    "with_memory_entry",
]
