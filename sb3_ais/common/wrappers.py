"""
POPGym (Morad et al., ICLR 2023) observations in a form Stable-Baselines3 accepts.

POPGym's diagnostic tasks return ``Tuple`` observations (e.g. Autoencode: ``Tuple(Discrete(2), Discrete(4))``),
which SB3 policies do not take, and some tasks are only solvable when the agent sees its previous action
(``obs_requires_prev_action``, e.g. Battleship, whose observation is only "hit or miss"). POPGym's own wrappers
need the bare POPGym env (not the one ``gym.make`` returns) and still produce ``Tuple`` spaces, so this module
provides a wrapper that gives SB3 a ``MultiDiscrete`` observation, and one that gives the same as one-hot ``Box``
(what SB3's policies make of a ``MultiDiscrete`` anyway; frame-stacking and sb3-contrib's RecurrentPPO, which fails
on ``MultiDiscrete`` observations, need a ``Box``). ``popgym_observation`` picks the encoding a POPGym task needs
from its spaces; it is the wrapper of the shared POPGym entries, and any of them can be used through rl-zoo's
``env_wrapper``:

.. code-block:: yaml

    env_wrapper:
      - sb3_ais.common.wrappers.popgym_observation
"""

from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper
from stable_baselines3.common.vec_env.base_vec_env import VecEnvStepReturn


def discrete_sizes(space: spaces.Space, what: str) -> list[int]:
    """
    The number of values of each discrete component of ``space``, which must be discrete throughout, with values
    from 0 (as SB3's one-hot encoding reads them) and one-dimensional ``MultiDiscrete`` parts.

    :param space: a ``Discrete``, ``MultiDiscrete``, ``MultiBinary`` or a (nested) ``Tuple`` of them
    :param what: what the space is, for the error
    :return: the sizes, one per component, in the order the wrappers of this module lay the components out
    :raises ValueError: naming ``what`` and the part that cannot be encoded
    """
    if isinstance(space, spaces.Discrete):
        if space.start != 0:
            raise ValueError(f"{what}: Discrete spaces must start at 0, got start={space.start} in {space}")
        return [int(space.n)]
    if isinstance(space, spaces.MultiDiscrete):
        if space.nvec.ndim != 1:
            raise ValueError(f"{what}: MultiDiscrete spaces must be one-dimensional, got nvec of shape {space.nvec.shape}")
        if np.any(space.start != 0):
            raise ValueError(f"{what}: MultiDiscrete spaces must start at 0, got start={space.start.tolist()} in {space}")
        return [int(n) for n in space.nvec]
    if isinstance(space, spaces.MultiBinary):
        return [2] * int(np.prod(space.shape))
    if isinstance(space, spaces.Tuple):
        return [size for part in space.spaces for size in discrete_sizes(part, what)]
    raise ValueError(f"{what} must be Discrete, MultiDiscrete, MultiBinary or a Tuple of them, got {space}")


def _discrete_values(space: spaces.Space, value: Any) -> list[int]:
    """The components of a value of a discrete space, in the order of ``discrete_sizes``."""
    if isinstance(space, spaces.Tuple):
        return [v for part, item in zip(space.spaces, value) for v in _discrete_values(part, item)]
    return [int(v) for v in np.asarray(value).reshape(-1)]


class MultiDiscreteObservation(gym.Wrapper):
    """
    Turn a discrete observation (``Discrete``, ``MultiDiscrete``, ``MultiBinary`` or a ``Tuple`` of them) into one
    ``MultiDiscrete``, optionally followed by the previous action.

    The previous action is shifted by one so that 0 means "no action yet" (the first step of an episode), which no
    real action can be mistaken for.

    :param env: the environment (its observation space must be discrete throughout)
    :param previous_action: append the previous action (the action space must be discrete too)
    """

    def __init__(self, env: gym.Env, previous_action: bool = False) -> None:
        super().__init__(env)
        self.previous_action = previous_action
        sizes = discrete_sizes(env.observation_space, "MultiDiscreteObservation: the observation space")
        self._n_action_values = 0
        if previous_action:
            action_sizes = discrete_sizes(env.action_space, "MultiDiscreteObservation: the action space")
            sizes += [size + 1 for size in action_sizes]
            self._n_action_values = len(action_sizes)
        self.observation_space = spaces.MultiDiscrete(sizes)

    def _observation(self, observation: Any, action: Any | None) -> np.ndarray:
        values = _discrete_values(self.env.observation_space, observation)
        if self.previous_action:
            if action is None:
                values += [0] * self._n_action_values
            else:
                values += [v + 1 for v in _discrete_values(self.env.action_space, action)]
        return np.asarray(values, dtype=np.int64)

    def reset(self, **kwargs: Any) -> tuple[np.ndarray, dict[str, Any]]:
        """
        Reset the wrapped env and encode its first observation (previous action, if appended: "no action yet").

        :param kwargs: keyword arguments of the wrapped env's ``reset`` (``seed``, ``options``)
        :return: the encoded first observation and the wrapped env's info
        """
        observation, info = self.env.reset(**kwargs)
        return self._observation(observation, None), info

    def step(self, action: Any) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        """
        Step the wrapped env and encode its observation (with ``action`` appended if asked).

        :param action: an action of the wrapped env's action space
        :return: ``(observation, reward, terminated, truncated, info)``, the observation encoded, the rest unchanged
        """
        observation, reward, terminated, truncated, info = self.env.step(action)
        return self._observation(observation, action), reward, terminated, truncated, info


class OneHotObservation(MultiDiscreteObservation):
    """
    ``MultiDiscreteObservation`` as one ``Box`` of concatenated one-hot vectors (one per component), the encoding
    SB3's policies apply to ``MultiDiscrete`` observations themselves.

    :param env: the environment (its observation space must be discrete throughout)
    :param previous_action: append the previous action, one-hot with an extra "no action yet" value
    """

    def __init__(self, env: gym.Env, previous_action: bool = False) -> None:
        super().__init__(env, previous_action=previous_action)
        self._sizes = self.observation_space.nvec.astype(np.int64)
        self._offsets = np.concatenate([[0], np.cumsum(self._sizes)[:-1]])
        self.observation_space = spaces.Box(0.0, 1.0, shape=(int(self._sizes.sum()),), dtype=np.float32)

    def _observation(self, observation: Any, action: Any | None) -> np.ndarray:
        one_hot = np.zeros(self.observation_space.shape, dtype=np.float32)
        one_hot[self._offsets + super()._observation(observation, action)] = 1.0
        return one_hot


def is_discrete_space(space: spaces.Space) -> bool:
    """
    Whether ``space`` is discrete throughout (``Discrete``, ``MultiDiscrete``, ``MultiBinary`` or a ``Tuple`` of them),
    the spaces ``MultiDiscreteObservation`` and ``OneHotObservation`` encode (``discrete_sizes`` then names a part
    they cannot: values not from 0, a ``MultiDiscrete`` of more than one dimension).

    :param space: a gymnasium space
    :return: True if it is made of discrete spaces only
    """
    if isinstance(space, spaces.Tuple):
        return all(is_discrete_space(part) for part in space.spaces)
    return isinstance(space, (spaces.Discrete, spaces.MultiDiscrete, spaces.MultiBinary))


def popgym_observation(env: gym.Env) -> gym.Env:
    """
    The observation a POPGym task needs, whatever its id: discrete observations (``Discrete``, ``MultiDiscrete``,
    ``Tuple`` of them) one-hot, followed by the previous action (one-hot) where the task says the observation means
    nothing without it (POPGym's ``obs_requires_prev_action``: MultiarmedBandit, Battleship, Concentration,
    MineSweeper, the Labyrinth tasks); ``Box`` observations as they are. The wrapper of the shared ``popgym`` entries
    of the config files.

    :param env: a POPGym environment (as ``gym.make("popgym-...")`` returns it)
    :return: the wrapped environment (``env`` itself for a ``Box`` observation)
    """
    previous_action = bool(getattr(env.unwrapped, "obs_requires_prev_action", False))
    if isinstance(env.observation_space, spaces.Box):
        if previous_action:
            raise ValueError(
                f"{env.spec.id if env.spec else env}: a Box observation that needs the previous action is not encoded "
                "here; concatenate it yourself (no POPGym task of version 1.0 has one)"
            )
        return env
    return OneHotObservation(env, previous_action=previous_action)


class VecMultiDiscreteObservation(VecEnvWrapper):
    """
    A vectorised env's ``Tuple`` observation (discrete throughout) as one ``MultiDiscrete``, terminal observations
    included: how AISPPO and GRUPPO take ``Tuple`` observations, as SB3 takes ``Discrete`` and ``MultiDiscrete`` ones
    (their policies then one-hot encode each component).

    :param venv: the vectorised environment
    """

    def __init__(self, venv: VecEnv) -> None:
        self.tuple_space = venv.observation_space
        sizes = discrete_sizes(self.tuple_space, "VecMultiDiscreteObservation: the observation space")
        super().__init__(venv, observation_space=spaces.MultiDiscrete(sizes))

    def encode(self, observation: Any) -> np.ndarray:
        """
        One observation of the ``Tuple`` space as a ``MultiDiscrete`` vector (a terminal observation), checked as the
        batches are (``tuple_observations_to_multidiscrete``).

        :param observation: one observation of the ``Tuple`` space
        :return: its components as one integer vector
        :raises ValueError: if it is not one observation of the space, or a component lies outside its range
        """
        encoded = tuple_observations_to_multidiscrete(self.tuple_space, observation)
        if encoded.ndim != 1:
            raise ValueError(f"observation {observation!r} is a batch, not one observation of {self.tuple_space}")
        return encoded

    def _encode_batch(self, observations: tuple) -> np.ndarray:
        return tuple_observations_to_multidiscrete(self.tuple_space, observations)

    def reset(self) -> np.ndarray:
        """
        Reset the wrapped VecEnv.

        :return: its ``Tuple`` observations as a batch of ``MultiDiscrete`` vectors, shape ``(n_envs, n_components)``
        """
        return self._encode_batch(self.venv.reset())

    def step_wait(self) -> VecEnvStepReturn:
        """
        Wait for the wrapped VecEnv's step and encode its observations, and the infos' terminal observations, as
        ``MultiDiscrete`` vectors.

        :return: ``(observations, rewards, dones, infos)``, observations of shape ``(n_envs, n_components)``
        """
        observations, rewards, dones, infos = self.venv.step_wait()
        for info in infos:
            if "terminal_observation" in info:
                info["terminal_observation"] = self.encode(info["terminal_observation"])
        return self._encode_batch(observations), rewards, dones, infos


def tuple_observations_to_multidiscrete(space: spaces.Tuple, observations: tuple) -> np.ndarray:
    """
    Observations of a ``Tuple`` space (discrete throughout) as integer vectors, one observation or a batch.

    :param space: the ``Tuple`` space
    :param observations: one observation (a tuple of integers or integer arrays), or a batch as vectorised envs give
        it (a tuple of per-component arrays whose first axis is the batch)
    :return: shape ``(n_components,)`` for one observation, ``(batch, n_components)`` for a batch
    """
    sizes = np.asarray(discrete_sizes(space, "the Tuple observation space"))
    if _as_space_values(space, observations) is not None:  # the shapes of one observation
        encoded = np.asarray(_discrete_values(space, observations), dtype=np.int64)
    else:
        parts = [np.asarray(part) for part in _flat_parts(observations)]
        if any(part.ndim == 0 for part in parts):
            raise ValueError(f"observations {observations!r} are neither one observation of {space} nor a batch of them")
        n = len(parts[0])
        encoded = np.concatenate([part.reshape(n, -1) for part in parts], axis=1).astype(np.int64)
    if encoded.shape[-1] != len(sizes):
        raise ValueError(f"observations {observations!r} have {encoded.shape[-1]} components, {space} has {len(sizes)}")
    outside = np.argwhere((encoded < 0) | (encoded >= sizes))
    if len(outside):
        component = int(outside[0][-1])
        value = encoded[tuple(outside[0])]
        raise ValueError(
            f"observations {observations!r} lie outside {space}: component {component} is {value}, "
            f"must be in [0, {sizes[component]})"
        )
    return encoded


def _as_space_values(space: spaces.Space, value: Any) -> Any:
    # Python ints and NumPy arrays as the space's own types; None where the shapes are not one observation's.
    if isinstance(space, spaces.Tuple):
        if not isinstance(value, tuple) or len(value) != len(space.spaces):
            return None
        parts = tuple(_as_space_values(part, item) for part, item in zip(space.spaces, value))
        return None if any(part is None for part in parts) else parts
    array = np.asarray(value)
    if isinstance(space, spaces.Discrete):
        return np.int64(array) if array.ndim == 0 else None
    return array.astype(space.dtype) if array.shape == space.shape else None


def _flat_parts(observations: Any) -> list[Any]:
    """The per-component arrays of a batch of nested-``Tuple`` observations, in the order of ``discrete_sizes``."""
    if isinstance(observations, tuple):
        return [part for item in observations for part in _flat_parts(item)]
    return [observations]
