"""
AISPPO's argument checks, run by the constructor and again on ``load`` (``check_model_settings``; ``load_checks`` has
those of ``load`` alone): each raises a ``ValueError`` naming the parameter and the value given, before anything is
built. Also the settings' defaults that follow from others (``sequence_length_or_default``), resolved where they are
read, so that a load that changes ``batch_size`` or ``n_epochs`` moves them.
"""

import math
from typing import Any, NamedTuple

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.type_aliases import Schedule

from sb3_ais.ais_ppo.sequence_passes import START_STATE_MODES
from sb3_ais.common.ipm import IPM_NAMES, TRANSITION_HEAD_FOR_IPM
from sb3_ais.common.next_state_targets import NEXT_STATE_TARGETS
from sb3_ais.common.policies import AISMultiInputActorCriticPolicy
from sb3_ais.common.policy_checks import check_policy_kwargs, is_int, is_real
from sb3_ais.common.sequences import WHOLE_EPISODES, resolve_sequence_length
from sb3_ais.common.wrappers import discrete_sizes

SEQUENCE_START_STATES = tuple(START_STATE_MODES)  # "chained", "exact", "stored"
# Policy keyword arguments that AISPPO derives from its own parameters.
ALGORITHM_OWNED_POLICY_KWARGS = ("use_ais_loss", "transition_head", "n_mixture_components", "next_state_target")

# The AIS parameters that only some IPMs read, and which: a value given for another IPM would have no effect.
IPM_SPECIFIC_PARAMETERS = {
    "ais_kernel_bandwidth": ("mmd_gaussian", "mmd_laplace"),
    "ais_mmd_samples": ("mmd_gaussian", "mmd_laplace"),
    "ais_mixture_components": ("kl_mixture",),
}
# The parameters that only the AIS loss reads (without it, use_ais_loss=False, they have no effect).
AIS_LOSS_PARAMETERS = (
    *("ais_learning_rate", "ais_max_grad_norm", "ais_batch_size", "ais_n_epochs", "ais_lambda", "ais_ipm", "ais_coef"),
    *IPM_SPECIFIC_PARAMETERS,
    *("ais_next_state_target", "ais_target_tau", "ais_standardize_rewards"),
)
# The settings kept as Python floats where they are numbers: SB3's schedules (FloatSchedule) take no numpy number.
FLOAT_SETTINGS = ("learning_rate", "ais_learning_rate", "clip_range", "clip_range_vf", "ais_coef")
# The settings that must be True or False: a string such as "False" would be truthy.
BOOL_SETTINGS = ("ais_standardize_rewards", "use_ais_loss", "taped_gru_gradients")


def check_positive_rate(name: str, value: float | Schedule) -> None:
    """
    :param name: the parameter's name (for the error)
    :param value: a learning rate: a float or a schedule of the remaining progress
    :raises ValueError: if it is neither, or its initial value is not a positive finite number
    """
    if not callable(value) and not is_real(value):
        raise ValueError(f"{name} must be a float or a schedule (callable of the remaining progress), got {value!r}")
    initial = value(1.0) if callable(value) else value
    if not is_real(initial) or not np.isfinite(initial) or initial <= 0:
        raise ValueError(f"{name} must be positive, got {initial!r} (initial value)")


def check_ais_parameters(
    ais_lambda: float,
    ais_ipm: str,
    ais_kernel_bandwidth: float | str,
    ais_max_grad_norm: float | None,
    ais_mmd_samples: int,
    ais_mixture_components: int,
    ais_next_state_target: str,
    ais_target_tau: float,
) -> None:
    """
    :param ais_lambda: the reward loss's weight, in [0, 1]
    :param ais_ipm: the IPM, one of ``IPM_NAMES``
    :param ais_kernel_bandwidth: a positive finite float, or ``"median"``
    :param ais_max_grad_norm: the AIS optimiser's clipping norm, positive, or None
    :param ais_mmd_samples: samples of P̂ per step, an int >= 2
    :param ais_mixture_components: Gaussians of a mixture P̂, an int >= 1
    :param ais_next_state_target: what P̂ predicts, one of ``NEXT_STATE_TARGETS``
    :param ais_target_tau: the latent target's Polyak rate, in (0, 1]
    :raises ValueError: naming the first AIS-loss parameter outside its range
    """
    if ais_next_state_target not in NEXT_STATE_TARGETS:
        raise ValueError(f"ais_next_state_target must be one of {NEXT_STATE_TARGETS}, got {ais_next_state_target!r}")
    if not (is_real(ais_target_tau) and 0.0 < ais_target_tau <= 1.0):
        raise ValueError(f"ais_target_tau must be a float in (0, 1], got {ais_target_tau!r}")
    if not (is_real(ais_lambda) and 0.0 <= ais_lambda <= 1.0):
        raise ValueError(f"ais_lambda must be a float in [0, 1], got {ais_lambda!r}")
    if ais_ipm not in IPM_NAMES:
        raise ValueError(f"ais_ipm must be one of {IPM_NAMES}, got {ais_ipm!r}")
    bandwidth_ok = is_real(ais_kernel_bandwidth) and np.isfinite(ais_kernel_bandwidth) and ais_kernel_bandwidth > 0
    if ais_kernel_bandwidth != "median" and not bandwidth_ok:
        raise ValueError(f"ais_kernel_bandwidth must be a positive finite float or 'median', got {ais_kernel_bandwidth!r}")
    if ais_max_grad_norm is not None and not (is_real(ais_max_grad_norm) and ais_max_grad_norm > 0):
        raise ValueError(f"ais_max_grad_norm must be a positive float or None, got {ais_max_grad_norm!r}")
    if not (is_int(ais_mmd_samples) and ais_mmd_samples >= 2):
        raise ValueError(f"ais_mmd_samples must be an int >= 2 (unbiased MMD estimate), got {ais_mmd_samples!r}")
    if not (is_int(ais_mixture_components) and ais_mixture_components >= 1):
        raise ValueError(f"ais_mixture_components must be an int >= 1, got {ais_mixture_components!r}")


def check_counts(batch_size: int, n_epochs: int, ais_batch_size: int | None, ais_n_epochs: int | None) -> None:
    """
    :param batch_size: steps per PPO minibatch
    :param n_epochs: PPO's passes over the rollout per update
    :param ais_batch_size: steps per AIS minibatch (None: ``batch_size``)
    :param ais_n_epochs: the AIS update's passes (None: ``n_epochs``)
    :raises ValueError: if a minibatch size or epoch count is not an int >= 1 (the AIS ones may be None: PPO's)
    """
    for name, value, optional in (
        ("batch_size", batch_size, False),
        ("n_epochs", n_epochs, False),
        ("ais_batch_size", ais_batch_size, True),
        ("ais_n_epochs", ais_n_epochs, True),
    ):
        if (value is not None or not optional) and not (is_int(value) and value >= 1):
            raise ValueError(f"{name} must be an int >= 1{' or None' if optional else ''}, got {value!r}")


def check_parameters_are_read(given: dict[str, Any], use_ais_loss: bool, ais_ipm: str, ais_next_state_target: str) -> None:
    """
    :param given: the AIS-loss parameters given with a value other than their default
    :param use_ais_loss: whether the AIS loss is trained (False: GRU-PPO)
    :param ais_ipm: the IPM
    :param ais_next_state_target: the next-state target
    :raises ValueError: naming a given parameter that nothing reads with these settings
    """
    # A parameter set to something other than its default that nothing reads is a mistake to report, not to ignore.
    unread = [name for name in AIS_LOSS_PARAMETERS if name in given] if not use_ais_loss else []
    if unread:
        raise ValueError(f"{unread} have no effect without the AIS loss (use_ais_loss=False, GRU-PPO): leave them out")
    for name, ipms in IPM_SPECIFIC_PARAMETERS.items():
        if name in given and ais_ipm not in ipms:
            raise ValueError(f"{name} is read only by ais_ipm {' or '.join(ipms)}, not by {ais_ipm!r}: leave it out")
    if "ais_target_tau" in given and ais_next_state_target != "latent":
        raise ValueError("ais_target_tau is read only with ais_next_state_target='latent' (the target it moves): leave it out")


def check_sequence_start_states(sequence_start_states: str) -> None:
    """
    :param sequence_start_states: where a sequence that starts mid-episode takes its GRU state from
    :raises ValueError: if it is not one of ``SEQUENCE_START_STATES``
    """
    if sequence_start_states not in SEQUENCE_START_STATES:
        raise ValueError(f"sequence_start_states must be one of {SEQUENCE_START_STATES}, got {sequence_start_states!r}")


def check_minibatch_parameters(
    batch_size: int,
    n_epochs: int,
    ais_batch_size: int | None,
    ais_n_epochs: int | None,
    sequence_length: int,
    sequence_start_states: str,
    use_ais_loss: bool,
    detach_ais: bool,
) -> None:
    """
    :param batch_size: steps per PPO minibatch
    :param n_epochs: PPO's passes over the rollout per update
    :param ais_batch_size: steps per AIS minibatch (None: ``batch_size``)
    :param ais_n_epochs: the AIS update's passes (None: ``n_epochs``)
    :param sequence_length: the length the minibatches of sequences must hold (``minibatch_sequence_length``)
    :param sequence_start_states: where a sequence that starts mid-episode takes its GRU state from
    :param use_ais_loss: whether the AIS loss is trained
    :param detach_ais: the policy's update mode
    :raises ValueError: if the sequences do not fit the minibatches that hold them, the start-state mode is unknown,
        or ``detach_ais=False`` (one GRU pass for both losses) is given separate AIS minibatches or epochs
    """
    if sequence_length < 1:
        raise ValueError(f"sequence_length must be >= 1, got {sequence_length}")
    check_sequence_start_states(sequence_start_states)
    ais_batch_size = batch_size if ais_batch_size is None else ais_batch_size
    # PPO's minibatches are sequences (for backpropagation into the GRU) unless the AIS is detached from PPO.
    if not detach_ais and batch_size < sequence_length:
        raise ValueError(
            f"batch_size ({batch_size}) must be >= sequence_length ({sequence_length}): with PPO gradients "
            "into the GRU, PPO's minibatches hold whole sequences"
        )
    if use_ais_loss and ais_batch_size < sequence_length:
        raise ValueError(
            f"the AIS minibatch size ({ais_batch_size}: ais_batch_size, by default batch_size) must be "
            f">= sequence_length ({sequence_length}): AIS minibatches hold whole sequences"
        )
    separate = ais_batch_size != batch_size or ais_n_epochs not in (None, n_epochs)
    if not detach_ais and use_ais_loss and separate:
        raise ValueError(
            "with detach_ais=False both losses share one GRU pass per minibatch: ais_batch_size and ais_n_epochs "
            "must be left at batch_size and n_epochs"
        )


def policy_detach_ais(policy_kwargs: dict[str, Any], use_ais_loss: bool) -> bool:
    """
    :param policy_kwargs: the policy's keyword arguments
    :param use_ais_loss: whether the AIS loss is trained
    :return: the update mode the policy has, or will have: ``derived_policy_kwargs`` gives it detach_ais=False without
        the AIS loss, and the policy's own default is True
    """
    return policy_kwargs.get("detach_ais", use_ais_loss)


def derived_policy_kwargs(settings: dict[str, Any]) -> dict[str, Any]:
    """
    The policy's keyword arguments with those AISPPO derives from its own settings (``ALGORITHM_OWNED_POLICY_KWARGS``):
    the predictors' shapes follow from the AIS loss's parameters.

    :param settings: the algorithm's settings by name (``use_ais_loss``, ``ais_ipm``, ``ais_mixture_components``,
        ``ais_next_state_target``, ``policy_kwargs``)
    :return: the keyword arguments the policy is built with
    """
    s = settings
    derived = {
        **s["policy_kwargs"],
        "use_ais_loss": s["use_ais_loss"],
        "transition_head": TRANSITION_HEAD_FOR_IPM[s["ais_ipm"]],
        "n_mixture_components": s["ais_mixture_components"],
        "next_state_target": s["ais_next_state_target"],
    }
    if not s["use_ais_loss"]:
        # Derived here rather than stored by __init__, so that a loaded model gets it from its saved policy_kwargs too;
        # with the AIS loss the policy's default (True) applies and policy_kwargs stay as saved models have them.
        derived.setdefault("detach_ais", False)
    return derived


def sequence_length_or_default(
    sequence_length: int | str | None, batch_size: int, ais_batch_size: int | None, detach_ais: bool
) -> int | str:
    """
    :param sequence_length: the setting: an int, ``"episode"``, or None for its default
    :param batch_size: steps per PPO minibatch
    :param ais_batch_size: steps per AIS minibatch (None: ``batch_size``)
    :param detach_ais: the policy's update mode
    :return: ``sequence_length``, or for None 32, or the size of the minibatches of sequences if that is smaller (the
        AIS's with the AIS detached, PPO's otherwise)
    """
    if sequence_length is not None:
        return sequence_length
    return min(32, (batch_size if ais_batch_size is None else ais_batch_size) if detach_ais else batch_size)


def settings_sequence_length(settings: dict[str, Any]) -> int | str:
    """
    :param settings: the algorithm's settings by name (``sequence_length``, ``batch_size``, ``ais_batch_size``,
        ``policy_kwargs``, ``use_ais_loss``): the constructor's arguments or a model's attributes
    :return: ``sequence_length``, or where it is None its default (``sequence_length_or_default``) for the update mode
        the policy has
    """
    s = settings
    detach_ais = policy_detach_ais(s["policy_kwargs"], s["use_ais_loss"])
    return sequence_length_or_default(s["sequence_length"], s["batch_size"], s["ais_batch_size"], detach_ais)


class CheckedArguments(NamedTuple):
    """
    The constructor's arguments that ``check_constructor_arguments`` changes.

    :param learning_rate: as given, a Python float where it was a number
    :param ais_learning_rate: as given, a Python float where it was a number
    :param clip_range: as given, a Python float where it was a number
    :param clip_range_vf: as given, a Python float where it was a number
    :param ais_coef: as given, a Python float where it was a number
    :param policy_kwargs: a copy (an empty dict for None)
    """

    learning_rate: float | Schedule
    ais_learning_rate: float | Schedule
    clip_range: float | Schedule
    clip_range_vf: float | Schedule | None
    ais_coef: float | None
    policy_kwargs: dict[str, Any]


def check_settings(settings: dict[str, Any]) -> dict[str, Any]:
    """
    The checks the constructor's arguments and a built or loaded model's settings share, by name.

    :param settings: the constructor's arguments, or the model's attributes
    :return: the ``FLOAT_SETTINGS`` that ``settings`` has (a model saved before ``ais_coef`` has none), numbers as
        Python floats (a sweep's numpy grid value: SB3's schedules take Python floats only)
    :raises ValueError: naming the first setting that is wrong
    """
    s = settings
    check_positive_rate("ais_learning_rate", s["ais_learning_rate"])
    check_ais_parameters(
        s["ais_lambda"], s["ais_ipm"], s["ais_kernel_bandwidth"], s["ais_max_grad_norm"], s["ais_mmd_samples"],
        s["ais_mixture_components"], s["ais_next_state_target"], s["ais_target_tau"],
    )  # fmt: skip
    check_counts(s["batch_size"], s["n_epochs"], s["ais_batch_size"], s["ais_n_epochs"])
    if s["normalize_advantage"] and s["batch_size"] == 1:
        # SB3's PPO asserts it; the advantages of one step have no spread to normalise by.
        raise ValueError("batch_size must be > 1 with normalize_advantage=True (one step's advantage has no spread)")
    check_sequence_start_states(s["sequence_start_states"])
    for name in BOOL_SETTINGS:
        if not isinstance(s[name], bool):
            raise ValueError(f"{name} must be True or False, got {s[name]!r}")
    return {name: float(s[name]) if is_real(s[name]) else s[name] for name in FLOAT_SETTINGS if name in s}


def check_constructor_arguments(
    arguments: dict[str, Any], ais_defaults: dict[str, Any], policy_class: type
) -> CheckedArguments:
    """
    AISPPO's checks that need no environment, run before any env is built.

    :param arguments: the constructor's arguments by name (its ``locals()``)
    :param ais_defaults: the defaults of the AIS loss's parameters (``AIS_LOSS_PARAMETERS``)
    :param policy_class: the policy class (its defaults complete ``policy_kwargs`` for ``check_policy_kwargs``)
    :return: the arguments it changes (numbers as Python floats, a copy of ``policy_kwargs``)
    :raises ValueError: naming the first parameter that is wrong or has no effect
    """
    a = arguments
    given = {name: a[name] for name in AIS_LOSS_PARAMETERS if a[name] != ais_defaults[name]}
    check_parameters_are_read(given, a["use_ais_loss"], a["ais_ipm"], a["ais_next_state_target"])
    # Not in check_settings: a model is loaded at learning_rate 0 to be evaluated (rl-zoo's enjoy, by custom_objects).
    check_positive_rate("learning_rate", a["learning_rate"])
    floats = check_settings(a)
    policy_kwargs = dict(a["policy_kwargs"] or {})
    owned = [key for key in ALGORITHM_OWNED_POLICY_KWARGS if key in policy_kwargs]
    if owned and a["_init_setup_model"]:
        raise ValueError(f"policy_kwargs {owned} are set by AISPPO itself (use use_ais_loss, ais_ipm, ...)")
    # The policy's arguments before the env: detach_ais="False" (truthy) must not choose the update mode below.
    check_policy_kwargs(policy_class, derived_policy_kwargs({**a, "policy_kwargs": policy_kwargs}))
    detach_ais = policy_detach_ais(policy_kwargs, a["use_ais_loss"])
    batch_size, ais_batch_size = a["batch_size"], a["ais_batch_size"]
    sequence_length = settings_sequence_length({**a, "policy_kwargs": policy_kwargs})
    if a["sequence_length"] is not None:
        check_sequence_length(sequence_length, a["n_steps"])  # the default may exceed a short rollout: it is cut there
    check_minibatch_parameters(
        batch_size, a["n_epochs"], ais_batch_size, a["ais_n_epochs"], minibatch_sequence_length(sequence_length, a["n_steps"]),
        a["sequence_start_states"], a["use_ais_loss"], detach_ais,
    )  # fmt: skip
    check_ais_coef(a["ais_coef"], detach_ais)
    return CheckedArguments(**floats, policy_kwargs=policy_kwargs)


def check_ais_coef(ais_coef: Any, detach_ais: bool) -> None:
    """
    The AIS loss's weight in the coupled update, where the GRU takes one step on ``L_PPO + ais_coef * L_AIS``.

    :param ais_coef: the weight (None: 1.0 in the coupled mode, unset in the detached one)
    :param detach_ais: the policy's update mode
    :raises ValueError: if it is given with the AIS detached (the AIS optimiser alone trains the GRU there, so no
        weight would be read), or is not a finite number >= 0
    """
    if ais_coef is None:
        return
    if detach_ais:
        raise ValueError(
            f"ais_coef={ais_coef!r} weighs the AIS loss in the coupled update (policy_kwargs detach_ais=False: the GRU "
            "takes one step of PPO's optimiser on L_PPO + ais_coef * L_AIS); with the AIS detached its own optimiser "
            "alone trains the GRU at ais_learning_rate: leave ais_coef unset, or set detach_ais=False"
        )
    if not is_real(ais_coef) or not math.isfinite(ais_coef) or ais_coef < 0:
        raise ValueError(f"ais_coef must be a finite number >= 0 (0: GRU-PPO's update), got {ais_coef!r}")


def minibatch_sequence_length(sequence_length: int | str, n_steps: int) -> int:
    """
    :param sequence_length: an int >= 1, or ``"episode"``
    :param n_steps: steps per environment per rollout
    :return: the length a minibatch must hold whole sequences of: the longest training sequence, or 1 with whole
        episodes (a minibatch then holds at least one whole sequence, more steps than its size if a segment is longer,
        so there is no length for the minibatch sizes to hold)
    """
    return 1 if sequence_length == WHOLE_EPISODES else resolve_sequence_length(sequence_length, n_steps)


def check_sequence_length(sequence_length: int | str, n_steps: int) -> int:
    """
    :param sequence_length: an int >= 1, or ``"episode"``
    :param n_steps: steps per environment per rollout
    :return: the longest training sequence (``resolve_sequence_length``)
    :raises ValueError: if it is neither, or an int longer than a rollout (sequences end at the rollout's ends, so
        it would be cut to ``n_steps`` without a word)
    """
    length = resolve_sequence_length(sequence_length, n_steps)
    if sequence_length != WHOLE_EPISODES and length > n_steps:
        raise ValueError(
            f"sequence_length ({length}) is longer than a rollout (n_steps={n_steps}): every sequence ends at the "
            f"rollout's end, so none would be longer than {n_steps}; use sequence_length <= {n_steps}, or "
            f"{WHOLE_EPISODES!r} for whole episode segments"
        )
    return length


def check_model_settings(settings: dict[str, Any]) -> dict[str, Any]:
    """
    The settings of a built or loaded model (its attributes) checked as the constructor checks its arguments: SB3's
    ``load`` sets its keyword arguments on the model without the constructor.

    :param settings: the model's attributes (``vars(model)``; whether its minibatches fit its rollout, which depends on
        the env it is given, is checked by ``learn``; whether load's own arguments are read, by
        ``load_checks.check_load_arguments``; whether they change the network, by ``load_checks.check_network_settings``)
    :return: the settings to set on the model: ``check_settings``'s, numbers as Python floats
    :raises ValueError: naming the first setting that is wrong
    """
    s = settings
    floats = check_settings(s)
    detach_ais = policy_detach_ais(s["policy_kwargs"], s["use_ais_loss"])
    # A model saved before ais_coef existed has none (its coupled mode then runs at the weight 1).
    check_ais_coef(s.get("ais_coef"), detach_ais)
    # Not check_sequence_length: the default may exceed a short rollout, where it is cut (a model saved before the
    # default was resolved where it is read stores it as a number).
    sequence_length = settings_sequence_length(s)
    length = minibatch_sequence_length(sequence_length, s["n_steps"])
    # The coupled update reads batch_size alone (one GRU pass per minibatch for both losses).
    ais_batch_size, ais_n_epochs = (s["ais_batch_size"], s["ais_n_epochs"]) if detach_ais else (None, None)
    check_minibatch_parameters(
        s["batch_size"], s["n_epochs"], ais_batch_size, ais_n_epochs, length, s["sequence_start_states"],
        s["use_ais_loss"], detach_ais,
    )  # fmt: skip
    return floats


def check_observation_space(
    observation_space: spaces.Space, policy_class: type, given_space: spaces.Space, algorithm: str = "AISPPO"
) -> None:
    """
    :param observation_space: the (wrapped) env's observation space
    :param policy_class: the policy class
    :param given_space: the env's own space (a Tuple before it became MultiDiscrete), as the user knows it
    :param algorithm: the algorithm's name, for the error
    :raises ValueError: if the policy does not take the space, or the space is not one the AIS policies take
    """
    is_dict = isinstance(observation_space, spaces.Dict)
    wants_dict = issubclass(policy_class, AISMultiInputActorCriticPolicy)
    if is_dict and not wants_dict:
        raise ValueError("Dict observation spaces need policy 'MultiInputAISGRUPolicy'")
    if wants_dict and not is_dict:
        raise ValueError(f"'MultiInputAISGRUPolicy' needs a Dict observation space, got {given_space}")
    if isinstance(observation_space, (spaces.Discrete, spaces.MultiDiscrete)):
        discrete_sizes(observation_space, "observation_space")  # SB3's one-hot needs values from 0, one axis
    supported = (spaces.Box, spaces.Discrete, spaces.MultiDiscrete, spaces.MultiBinary, spaces.Dict)
    if not isinstance(observation_space, supported):
        raise ValueError(
            f"observation_space {observation_space} is not supported by {algorithm}: it takes Box, "
            "Discrete, MultiDiscrete, MultiBinary, Dict (policy 'MultiInputAISGRUPolicy') and Tuples of discrete "
            "spaces; wrap the env in gymnasium.wrappers.FlattenObservation to give it one Box"
        )


def check_minibatches_fit(batch_size: int, ais_batch_size: int, n_steps: int, n_envs: int) -> None:
    """
    :param batch_size: steps per PPO minibatch
    :param ais_batch_size: steps per AIS minibatch (resolved: ``batch_size`` where it was None)
    :param n_steps: steps per environment per rollout
    :param n_envs: number of environments
    :raises ValueError: if a minibatch size exceeds the rollout (``n_steps * n_envs`` steps)
    """
    for name, size in (("batch_size", batch_size), ("ais_batch_size", ais_batch_size)):
        if size > n_steps * n_envs:
            raise ValueError(f"{name} ({size}) must be <= n_steps * n_envs ({n_steps} * {n_envs})")
