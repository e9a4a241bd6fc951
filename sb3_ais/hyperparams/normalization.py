"""
The ``VecNormalize`` statistics of a trained model: where ``save_shipped`` keeps them beside the model (rl-zoo's
``vecnormalize.pkl``), and copying them into a freshly built environment, as rl-zoo's ``enjoy`` and SB3's
``EvalCallback`` (``sync_envs_normalization``) do. A model acts on normalised observations: without its statistics
the same observation reaches its policy as a different input.
"""

import os
import pickle
from copy import deepcopy
from pathlib import Path
from typing import Any

from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.running_mean_std import RunningMeanStd
from stable_baselines3.common.vec_env import VecEnv, VecNormalize, unwrap_vec_normalize

# rl-zoo's name and place: logs/<algo>/<env>_1/<env>.zip beside logs/<algo>/<env>_1/<env>/vecnormalize.pkl
STATISTICS_FILE = "vecnormalize.pkl"
# Where statistics can come from: a VecNormalize, a VecEnv wrapping one, a model (its env's), a VecNormalize.save file.
StatisticsSource = VecNormalize | VecEnv | BaseAlgorithm | str | os.PathLike


def saved_files(path: str | os.PathLike) -> tuple[Path, Path]:
    """
    The two files of a model saved at ``path``, as ``save_shipped`` writes them and ``load_shipped`` reads them.

    :param path: the model's path, with or without ``.zip``
    :return: the model (``path.zip``) and its statistics (``path/vecnormalize.pkl``, rl-zoo's layout)
    """
    path = Path(path)
    stem = path.with_suffix("") if path.suffix == ".zip" else path
    return stem.with_name(f"{stem.name}.zip"), stem / STATISTICS_FILE


def vec_normalize_of(source: StatisticsSource) -> VecNormalize | None:
    """
    The ``VecNormalize`` whose statistics ``source`` holds.

    :param source: a ``VecNormalize``, a ``VecEnv`` wrapping one (``model.get_env()``), a model (its env's), or the path
        of a file ``VecNormalize.save`` wrote (``save_shipped``'s ``path/vecnormalize.pkl``)
    :return: the ``VecNormalize`` (from a file: without its ``venv``), or None where the env or model has none
    """
    if isinstance(source, (str, os.PathLike)):
        file = Path(source)
        if not file.is_file():
            raise FileNotFoundError(
                f"no VecNormalize statistics at {file}: save_shipped(model, path) writes them as path/{STATISTICS_FILE} "
                "(VecNormalize.save(file) writes such a file)"
            )
        with file.open("rb") as handle:
            loaded = pickle.load(handle)  # what VecNormalize.load reads, before it wraps an env
        if not isinstance(loaded, VecNormalize):
            raise ValueError(f"{file} holds a {type(loaded).__name__}, not the VecNormalize that VecNormalize.save writes")
        return loaded
    if isinstance(source, VecEnv):
        return unwrap_vec_normalize(source)
    if isinstance(source, BaseAlgorithm):
        return source.get_vec_normalize_env()
    raise TypeError(
        "statistics: expected a VecNormalize, a VecEnv wrapping one, a model or the path of a VecNormalize.save file, "
        f"got {type(source).__name__}"
    )


def _shapes(obs_rms: RunningMeanStd | dict[str, RunningMeanStd]) -> Any:
    if isinstance(obs_rms, dict):
        return {key: statistics.mean.shape for key, statistics in obs_rms.items()}
    return obs_rms.mean.shape


def copy_statistics(source: StatisticsSource, env: VecEnv, what: str) -> None:
    """
    Copy the running statistics of ``source`` (observations' mean and variance, the discounted return's) into the
    ``VecNormalize`` of ``env``, as ``sync_envs_normalization``: deep copies, so that each env updates only its own.
    ``env`` keeps its own settings (``training``, ``norm_reward``, clipping).

    :param source: where the statistics are (see ``vec_normalize_of``)
    :param env: a freshly built environment
    :param what: the environment's description for the errors (its entry)
    """
    target = unwrap_vec_normalize(env)
    statistics = vec_normalize_of(source)
    if target is None:
        if statistics is not None:
            raise ValueError(
                f"{what} does not normalise, and statistics were given: a model trained with them was trained on "
                "another entry (pass the config_file it was trained with)"
            )
        return
    if statistics is None:
        raise ValueError(
            f"{what} normalises, and the {type(source).__name__} given as statistics has no VecNormalize: pass the "
            "trained model, its env or its saved statistics"
        )
    if target.norm_obs:
        if not statistics.norm_obs:
            raise ValueError(f"{what} normalises observations, and the statistics given hold none (norm_obs=False)")
        if _shapes(statistics.obs_rms) != _shapes(target.obs_rms):
            raise ValueError(
                f"{what}: the statistics given are of observations shaped {_shapes(statistics.obs_rms)}, "
                f"its observations are shaped {_shapes(target.obs_rms)} (statistics of another task?)"
            )
        target.obs_rms = deepcopy(statistics.obs_rms)
    target.ret_rms = deepcopy(statistics.ret_rms)


__all__ = ["STATISTICS_FILE", "StatisticsSource", "copy_statistics", "saved_files", "vec_normalize_of"]
