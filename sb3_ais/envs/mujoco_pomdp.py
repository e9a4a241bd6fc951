"""
Partially observed MuJoCo tasks: gymnasium's HalfCheetah, Hopper, Walker2d and Ant (v5) with only the positions or
only the velocities of their observation, the "-P" and "-V" tasks of the POMDP literature (Han et al. 2020, "Variational
Recurrent Models for Solving Partially Observable Control Tasks"; Meng et al. 2021, "Memory-based Deep Reinforcement
Learning for POMDPs"; Ni et al. 2022, "Recurrent Model-Free RL Can Be a Strong Baseline for Many POMDPs", whose lists
are for the PyBullet tasks). ``import sb3_ais`` registers them as ``<Task>-P-v5`` and ``<Task>-V-v5``:

.. code-block:: python

    import gymnasium as gym
    import sb3_ais  # noqa: F401  (registers the ids)

    env = gym.make("Hopper-P-v5")  # Hopper-v5 observing qpos[1:] only

Which entries each variant keeps, and how they correspond to Ni et al.'s PyBullet lists: docs/pomdp.md.
"""

from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.envs.registration import load_env_creator, register, registry


@dataclass(frozen=True)
class ObservationLayout:
    """
    Where a MuJoCo v5 task's observation, made with the task's default keyword arguments
    (``exclude_current_positions_from_observation=True``; Ant's ``include_cfrc_ext_in_observation=True``), holds its
    positions and its velocities.

    :param positions: indices of the joint and body positions and angles, ``qpos[skipped_qpos:]``
    :param velocities: indices of the velocities, ``qvel`` (clipped to ``±velocity_clip`` where the task clips them)
    :param skipped_qpos: leading entries of ``qpos`` the observation leaves out: the torso's x (and, for Ant, y) position
    :param size: length of the full observation (Ant's entries after ``velocities`` are its contact forces, which
        neither variant keeps)
    :param velocity_clip: the bound the task clips its observed velocities to, None where it does not clip them
    """

    positions: range
    velocities: range
    skipped_qpos: int
    size: int
    velocity_clip: float | None = None


# The one table of the code (docs/pomdp.md has the same; tests check both against gymnasium's observation_structure and
# the MuJoCo model, so that a gymnasium change cannot shift them silently).
# fmt: off
OBSERVATION_LAYOUTS: dict[str, ObservationLayout] = {
    "HalfCheetah-v5": ObservationLayout(positions=range(0, 8),  velocities=range(8, 17),  skipped_qpos=1, size=17),
    "Hopper-v5":      ObservationLayout(positions=range(0, 5),  velocities=range(5, 11),  skipped_qpos=1, size=11,
                                        velocity_clip=10.0),
    "Walker2d-v5":    ObservationLayout(positions=range(0, 8),  velocities=range(8, 17),  skipped_qpos=1, size=17,
                                        velocity_clip=10.0),
    # 27-104: cfrc_ext, the external forces on 13 bodies (6 each), dropped by both variants.
    "Ant-v5":         ObservationLayout(positions=range(0, 13), velocities=range(13, 27), skipped_qpos=2, size=105),
}
# fmt: on
# The entries a variant keeps, by the letter of its id.
OBSERVED_PARTS = {"P": "positions", "V": "velocities"}


def partially_observed_id(task: str, observed: str) -> str:
    """
    The registered id of a task with only its positions or its velocities observed.

    :param task: a task of ``OBSERVATION_LAYOUTS`` (``"Hopper-v5"``)
    :param observed: ``"positions"`` or ``"velocities"``
    :return: ``"Hopper-P-v5"`` or ``"Hopper-V-v5"``
    """
    name, _, version = task.rpartition("-")
    letter = {part: letter for letter, part in OBSERVED_PARTS.items()}[observed]
    return f"{name}-{letter}-{version}"


# Registered id -> (its base task, the part observed): "Hopper-P-v5" -> ("Hopper-v5", "positions").
PARTIALLY_OBSERVED_IDS: dict[str, tuple[str, str]] = {
    partially_observed_id(task, observed): (task, observed)
    for task in OBSERVATION_LAYOUTS
    for observed in OBSERVED_PARTS.values()
}


def base_env_id(env_id: str) -> str | None:
    """
    The base task of a partially observed id, whose settings it takes where a config file has no entry of its own.

    :param env_id: an environment id
    :return: ``"Hopper-v5"`` for ``"Hopper-P-v5"`` and ``"Hopper-V-v5"``; None for an id that is not a variant
    """
    return PARTIALLY_OBSERVED_IDS[env_id][0] if env_id in PARTIALLY_OBSERVED_IDS else None


def observation_layout(task: str) -> ObservationLayout:
    """
    The layout of a task's observation.

    :param task: a MuJoCo v5 id (``"Hopper-v5"``)
    :return: its ``OBSERVATION_LAYOUTS`` entry
    :raises ValueError: for a task without one, listing the known tasks
    """
    if task not in OBSERVATION_LAYOUTS:
        raise ValueError(f"no positions/velocities split for {task!r}: the known tasks are {', '.join(OBSERVATION_LAYOUTS)}")
    return OBSERVATION_LAYOUTS[task]


class PartialMuJoCoObservation(gym.ObservationWrapper):
    """
    Keep only the positions or only the velocities of a MuJoCo v5 task's observation (``OBSERVATION_LAYOUTS``); Ant's
    contact forces are dropped by both. Rewards, termination and the time limit are the task's own: only the
    observation changes.

    :param env: the task (``gym.make("Hopper-v5")``, or the unwrapped MuJoCo env)
    :param observed: ``"positions"`` (``qpos`` without the skipped torso position) or ``"velocities"`` (``qvel``)
    :param task: the task's id (None: ``env.spec.id``)
    """

    def __init__(self, env: gym.Env, observed: str, task: str | None = None) -> None:
        super().__init__(env)
        if task is None:
            if env.spec is None:
                known = ", ".join(OBSERVATION_LAYOUTS)
                raise ValueError(f"the env has no spec to read its task from: pass task= (one of {known})")
            task = env.spec.id
        layout = observation_layout(task)
        if observed not in OBSERVED_PARTS.values():
            raise ValueError(f"observed must be one of {', '.join(OBSERVED_PARTS.values())}, got {observed!r}")
        _check_layout(env.unwrapped, task, layout)
        self.task = task
        self.observed = observed
        self.indices = np.asarray(getattr(layout, observed))
        space = env.observation_space
        if not isinstance(space, spaces.Box):
            raise TypeError(f"{task}'s observation space is {space}, not a Box")
        self.observation_space = spaces.Box(low=space.low[self.indices], high=space.high[self.indices], dtype=space.dtype)

    def observation(self, observation: np.ndarray) -> np.ndarray:
        """
        :param observation: the task's full observation
        :return: its kept entries
        """
        return observation[self.indices]


def _check_layout(env: Any, task: str, layout: ObservationLayout) -> None:
    # An env made with other keyword arguments (exclude_current_positions_from_observation=False) lays its
    # observation out otherwise: the table's indices would pick the wrong entries without an error.
    structure = getattr(env, "observation_structure", None)
    if structure is None:
        return
    expected = {"skipped_qpos": layout.skipped_qpos, "qpos": len(layout.positions), "qvel": len(layout.velocities)}
    found = {key: structure.get(key) for key in expected}
    if found != expected or list(structure)[:3] != list(expected):
        raise ValueError(
            f"{task}'s observation is laid out as {structure}, not as the positions/velocities table expects "
            f"({expected}, in this order): make the task with its default observation keyword arguments"
        )


def make_partially_observed_mujoco(task: str, observed: str, **kwargs: Any) -> PartialMuJoCoObservation:
    """
    The entry point of the registered ids: the base task's MuJoCo env, unwrapped (``gym.make`` of the variant adds
    the base task's time limit, as registered), with ``PartialMuJoCoObservation``.

    :param task: the base task (``"Hopper-v5"``)
    :param observed: ``"positions"`` or ``"velocities"``
    :param kwargs: keyword arguments of the base task (``render_mode``, ``ctrl_cost_weight``, ...)
    :return: the wrapped env
    """
    spec = gym.spec(task)
    env = load_env_creator(spec.entry_point)(**{**spec.kwargs, **kwargs})
    return PartialMuJoCoObservation(env, observed, task=task)


def register_partially_observed_mujoco() -> None:
    """Register every id of ``PARTIALLY_OBSERVED_IDS`` (once), with its base task's time limit."""
    for env_id, (task, observed) in PARTIALLY_OBSERVED_IDS.items():
        if env_id in registry:
            continue
        register(
            id=env_id,
            entry_point="sb3_ais.envs.mujoco_pomdp:make_partially_observed_mujoco",
            kwargs={"task": task, "observed": observed},
            max_episode_steps=gym.spec(task).max_episode_steps,  # 1000 for all four
        )
