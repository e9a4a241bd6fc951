"""
AISPPO's argument checks, run by the constructor and again on ``load`` (``check_model_settings``): each raises a
``ValueError`` naming the parameter and the value given, before anything is built.
"""

import math
import numbers
import warnings
from typing import Any, NamedTuple

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.type_aliases import Schedule

from sb3_ais.ais_ppo.sequence_passes import START_STATE_MODES
from sb3_ais.common.ipm import IPM_NAMES
from sb3_ais.common.next_state_targets import NEXT_STATE_TARGETS
from sb3_ais.common.optimizer_steps import optimizer_state_fits
from sb3_ais.common.policies import AISMultiInputActorCriticPolicy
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


def is_real(value: Any) -> bool:
    """:return: whether ``value`` is a real number (numpy's too), not a bool"""
    # numbers.Real takes numpy's floats and ints too; a bool is an int to Python, never a rate or a size here.
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def is_int(value: Any) -> bool:
    """:return: whether ``value`` is an integer (numpy's too), not a bool"""
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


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
    :raises ValueError: naming the first AIS-loss parameter outside its range (λ in [0, 1], a known IPM and target,
        a positive bandwidth or ``"median"``, a target rate in (0, 1], counts of at least 2 samples and 1 component)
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


class CheckedArguments(NamedTuple):
    """
    The constructor's arguments that ``check_constructor_arguments`` changes.

    :param learning_rate: as given, a Python float where it was a number
    :param ais_learning_rate: as given, a Python float where it was a number
    :param clip_range: as given, a Python float where it was a number
    :param clip_range_vf: as given, a Python float where it was a number
    :param sequence_length: as given, or its default for None
    :param policy_kwargs: a copy (an empty dict for None)
    """

    learning_rate: float | Schedule
    ais_learning_rate: float | Schedule
    clip_range: float | Schedule
    clip_range_vf: float | Schedule | None
    sequence_length: int | str
    policy_kwargs: dict[str, Any]


def check_constructor_arguments(arguments: dict[str, Any], ais_defaults: dict[str, Any]) -> CheckedArguments:
    """
    AISPPO's checks that need no environment, run before any env is built.

    :param arguments: the constructor's arguments by name (its ``locals()``)
    :param ais_defaults: the defaults of the AIS loss's parameters (``AIS_LOSS_PARAMETERS``)
    :return: the arguments it changes (numbers as Python floats, the default sequence length)
    :raises ValueError: naming the first parameter that is wrong or has no effect
    """
    a = arguments
    given = {name: a[name] for name in AIS_LOSS_PARAMETERS if a[name] != ais_defaults[name]}
    check_parameters_are_read(given, a["use_ais_loss"], a["ais_ipm"], a["ais_next_state_target"])
    check_counts(a["batch_size"], a["n_epochs"], a["ais_batch_size"], a["ais_n_epochs"])
    if a["normalize_advantage"] and a["batch_size"] == 1:
        # SB3's PPO asserts it; the advantages of one step have no spread to normalise by.
        raise ValueError("batch_size must be > 1 with normalize_advantage=True (one step's advantage has no spread)")
    check_positive_rate("learning_rate", a["learning_rate"])
    check_positive_rate("ais_learning_rate", a["ais_learning_rate"])
    # SB3's schedules take Python floats only: a numpy number (a sweep's grid value) becomes one.
    learning_rate, ais_learning_rate, clip_range, clip_range_vf = (
        float(a[name]) if is_real(a[name]) else a[name]
        for name in ("learning_rate", "ais_learning_rate", "clip_range", "clip_range_vf")
    )
    check_ais_parameters(
        a["ais_lambda"], a["ais_ipm"], a["ais_kernel_bandwidth"], a["ais_max_grad_norm"], a["ais_mmd_samples"],
        a["ais_mixture_components"], a["ais_next_state_target"], a["ais_target_tau"],
    )  # fmt: skip
    for name in ("ais_standardize_rewards", "taped_gru_gradients"):
        if not isinstance(a[name], bool):
            raise ValueError(f"{name} must be True or False, got {a[name]!r}")
    policy_kwargs = dict(a["policy_kwargs"] or {})
    # The update mode the policy will have: AISPPO._setup_model gives it detach_ais=False without the AIS loss, and
    # the policy's own default is True.
    detach_ais = policy_kwargs.get("detach_ais", a["use_ais_loss"])
    batch_size, ais_batch_size, sequence_length = a["batch_size"], a["ais_batch_size"], a["sequence_length"]
    if sequence_length is None:
        sequence_length = min(32, (batch_size if ais_batch_size is None else ais_batch_size) if detach_ais else batch_size)
    if a["sequence_length"] is not None:
        check_sequence_length(sequence_length, a["n_steps"])  # the default may exceed a short rollout: it is cut there
    check_minibatch_parameters(
        batch_size, a["n_epochs"], ais_batch_size, a["ais_n_epochs"], minibatch_sequence_length(sequence_length, a["n_steps"]),
        a["sequence_start_states"], a["use_ais_loss"], detach_ais,
    )  # fmt: skip
    check_ais_coef(a["ais_coef"], detach_ais)
    owned = [key for key in ALGORITHM_OWNED_POLICY_KWARGS if key in policy_kwargs]
    if owned and a["_init_setup_model"]:
        raise ValueError(f"policy_kwargs {owned} are set by AISPPO itself (use use_ais_loss, ais_ipm, ...)")
    return CheckedArguments(learning_rate, ais_learning_rate, clip_range, clip_range_vf, sequence_length, policy_kwargs)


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


def check_model_settings(settings: dict[str, Any]) -> None:
    """
    The settings of a built or loaded model (its attributes) checked as the constructor checks its arguments: SB3's
    ``load`` sets its keyword arguments on the model without the constructor.

    :param settings: the model's attributes (``vars(model)``; whether its minibatches fit its rollout, which depends on
        the env it is given, is checked by ``learn``; whether load's own arguments are read, by
        ``check_load_arguments``)
    :raises ValueError: naming the first setting that is wrong
    """
    s = settings
    check_positive_rate("ais_learning_rate", s["ais_learning_rate"])
    check_ais_parameters(
        s["ais_lambda"], s["ais_ipm"], s["ais_kernel_bandwidth"], s["ais_max_grad_norm"], s["ais_mmd_samples"],
        s["ais_mixture_components"], s["ais_next_state_target"], s["ais_target_tau"],
    )  # fmt: skip
    check_counts(s["batch_size"], s["n_epochs"], s["ais_batch_size"], s["ais_n_epochs"])
    check_sequence_start_states(s["sequence_start_states"])
    detach_ais = s["policy_kwargs"].get("detach_ais", s["use_ais_loss"])
    # A model saved before ais_coef existed has none (its coupled mode then runs at the weight 1).
    check_ais_coef(s.get("ais_coef"), detach_ais)
    for name in ("ais_standardize_rewards", "use_ais_loss", "taped_gru_gradients"):
        if not isinstance(s[name], bool):
            raise ValueError(f"{name} must be True or False, got {s[name]!r}")
    # Not check_sequence_length: the default (32) is stored as such and may exceed a short rollout, where it is cut.
    length = minibatch_sequence_length(s["sequence_length"], s["n_steps"])
    # The coupled update reads batch_size alone (one GRU pass per minibatch for both losses).
    ais_batch_size, ais_n_epochs = (s["ais_batch_size"], s["ais_n_epochs"]) if detach_ais else (None, None)
    check_minibatch_parameters(
        s["batch_size"], s["n_epochs"], ais_batch_size, ais_n_epochs, length, s["sequence_start_states"],
        s["use_ais_loss"], detach_ais,
    )  # fmt: skip


def check_load_arguments(arguments: dict[str, Any], settings: dict[str, Any], ais_defaults: dict[str, Any]) -> None:
    """
    The AIS-loss parameters given to ``load`` checked as the constructor checks them: one that nothing reads is an
    error. (Not the model's stored settings: a file saved before a default changed holds the former default.)

    :param arguments: ``load``'s keyword arguments
    :param settings: the loaded model's attributes (``vars(model)``)
    :param ais_defaults: the defaults of the AIS loss's parameters (``AIS_LOSS_PARAMETERS``)
    :raises ValueError: naming a given parameter that nothing reads with the model's settings
    """
    given = {
        name: arguments[name] for name in AIS_LOSS_PARAMETERS if name in arguments and arguments[name] != ais_defaults[name]
    }
    check_parameters_are_read(given, settings["use_ais_loss"], settings["ais_ipm"], settings["ais_next_state_target"])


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
    :raises ValueError: if a minibatch size exceeds the rollout (``n_steps * n_envs`` steps)
    """
    for name, size in (("batch_size", batch_size), ("ais_batch_size", ais_batch_size)):
        if size > n_steps * n_envs:
            raise ValueError(f"{name} ({size}) must be <= n_steps * n_envs ({n_steps} * {n_envs})")


# What a saved optimiser state of an earlier coupled mode (detach_ais=False) no longer fits, and why.
OPTIMIZER_CHANGES = {
    "policy.optimizer": "as a detach_ais=False model saved before the PPO optimiser held the GRU",
    "policy.ais_optimizer": (
        "as a detach_ais=False model saved by the two-optimiser coupled update, whose AIS optimiser stepped the "
        "GRU as well; the GRU now takes one step of PPO's optimiser on L_PPO + ais_coef * L_AIS (ais_coef "
        "None: 1.0) and the AIS optimiser holds the predictors only"
    ),
}


def fitting_optimizer_states(
    params: dict[str, Any], optimizers: dict[str, th.optim.Optimizer | None], algorithm: str
) -> dict[str, Any]:
    """
    The saved parameters with each optimiser state that does not fit this model's optimiser (``optimizer_state_fits``:
    an earlier coupled mode's) replaced by the fresh one, with a warning that says what changed.

    :param params: a saved model's state dicts by name (``load_from_zip_file``'s)
    :param optimizers: name -> this model's optimiser (None: the model has none of that name)
    :param algorithm: the model's class name, for the error
    :return: the parameters to load
    :raises ValueError: if the file holds the state of an optimiser this model does not have (the AIS optimiser of a
        model trained with the AIS loss, loaded into one without it)
    """
    params = params or {}
    for name, optimizer in optimizers.items():
        if optimizer is None and name in params:
            raise ValueError(
                f"the parameters hold {name} (a model trained with the AIS loss) and this {algorithm} has no AIS "
                "loss: load them into AISPPO, or leave that entry out"
            )
    for name, optimizer in optimizers.items():
        saved = params.get(name)
        if saved is not None and optimizer is not None and not optimizer_state_fits(saved, optimizer):
            warnings.warn(
                f"the saved {name} state does not fit this model's (its parameter groups or shapes differ, "
                f"{OPTIMIZER_CHANGES[name]}): it starts afresh; the networks are loaded",
                stacklevel=3,
            )
            params = {**params, name: optimizer.state_dict()}
    return params
