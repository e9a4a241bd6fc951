"""
Saving and loading a shipped model with its ``VecNormalize`` statistics, as rl-zoo does (``model.save`` alone keeps
none, and the loaded model would act on unnormalised observations):

.. code-block:: python

    from sb3_ais import load_shipped, make_shipped, save_shipped

    model = make_shipped("ais_ppo", "Hopper-v5", seed=0).learn(1_000_000)
    save_shipped(model, "aisppo_hopper")  # aisppo_hopper.zip, aisppo_hopper/vecnormalize.pkl
    model = load_shipped("ais_ppo", "Hopper-v5", "aisppo_hopper", eval_env=True)  # the saved statistics, frozen
"""

import os
from pathlib import Path
from typing import Any

from stable_baselines3.common.base_class import BaseAlgorithm

from sb3_ais.hyperparams import shipped_hyperparameters
from sb3_ais.hyperparams.normalization import saved_files


def save_shipped(model: BaseAlgorithm, path: str | os.PathLike) -> Path:
    """
    Save ``model`` as ``path.zip`` and, where its environment normalises (``VecNormalize``, as the shipped entries
    with ``normalize``), its statistics beside it as ``path/vecnormalize.pkl`` (rl-zoo's layout). Without
    ``VecNormalize`` nothing else is written, and a statistics file an earlier model left at ``path`` is removed
    (``load_shipped`` would take it for this model's).

    :param model: the model (``make_shipped``'s, or any SB3 model)
    :param path: where to save, with or without ``.zip``
    :return: the model's file
    """
    model_file, statistics_file = saved_files(path)
    model.save(model_file)
    vec_normalize = model.get_vec_normalize_env()
    if vec_normalize is not None:
        statistics_file.parent.mkdir(parents=True, exist_ok=True)
        vec_normalize.save(str(statistics_file))
    elif statistics_file.is_file():
        statistics_file.unlink()
    return model_file


def load_shipped(
    algo: str,
    env_id: str,
    path: str | os.PathLike,
    n_envs: int | None = None,
    seed: int | None = None,
    eval_env: bool = False,
    config_file: str | Path | None = None,
    **load_kwargs: Any,
) -> BaseAlgorithm:
    """
    A model ``save_shipped`` saved, loaded onto the shipped entry's environment with the saved statistics (where the
    entry normalises): ``model.get_env()``.

    :param algo: ``"ais_ppo"`` (AISPPO) or ``"gru_ppo"`` (GRUPPO), as the model was made
    :param env_id: the environment id the model was trained on
    :param path: the path given to ``save_shipped``, with or without ``.zip``
    :param n_envs: number of environments (None: the entry's)
    :param seed: seed of the environments and of the model's random generators (stochastic actions)
    :param eval_env: for evaluation: the statistics frozen and rewards not normalised (as rl-zoo's ``enjoy`` and
        ``EvalCallback``); False: for training on, the statistics go on updating from the saved ones
    :param config_file: the hyperparameter file the model was made with (None: the shipped one)
    :param load_kwargs: further arguments of the algorithm's ``load`` (``device``, ``custom_objects``, ...)
    :return: the loaded model, on its environment
    """
    settings = shipped_hyperparameters(algo, env_id, config_file)
    model_file, statistics_file = saved_files(path)
    if not model_file.is_file():
        raise FileNotFoundError(f"no model at {model_file}: save_shipped(model, {str(path)!r}) writes it")
    entry = f"the {settings.entry!r} entry of {settings.config_file.name} ({env_id})"
    statistics = None
    if settings.normalize_kwargs is not None:
        if not statistics_file.is_file():
            raise FileNotFoundError(
                f"{entry} normalises, and there are no VecNormalize statistics at {statistics_file}: "
                f"save_shipped(model, {str(path)!r}) writes them there (model.save alone does not); a model trained "
                "on an entry that does not normalise needs the config_file it was trained with"
            )
        statistics = statistics_file
    elif statistics_file.is_file():
        raise ValueError(
            f"{entry} does not normalise, and {statistics_file} holds VecNormalize statistics: the model was trained "
            "on another entry (pass the config_file it was trained with)"
        )
    env = settings.make_env(n_envs=n_envs, seed=seed, eval_env=eval_env, statistics=statistics)
    model = settings.algorithm.load(model_file, env=env, **load_kwargs)
    if seed is not None:
        model.set_random_seed(seed)
    return model


__all__ = ["load_shipped", "save_shipped"]
