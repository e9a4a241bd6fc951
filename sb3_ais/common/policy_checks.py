"""
The AIS policy's argument checks, run by its constructor before anything is built (and by AISPPO's constructor before
it builds an env, ``check_policy_kwargs``): each raises a ``ValueError`` naming the parameter and the value given.
"""

import inspect
import numbers
from typing import Any

import numpy as np

from sb3_ais.common.ais_predictors import TRANSITION_HEADS
from sb3_ais.common.next_state_targets import NEXT_STATE_TARGETS

# What the actor and critic read: the AIS alone (the paper's "replacing" the feature layers) or the AIS next to the
# current observation's features (the paper's "augmenting").
ACTOR_CRITIC_INPUTS = ("ais", "ais_and_features")


def is_real(value: Any) -> bool:
    """
    :param value: any value
    :return: whether ``value`` is a real number (numpy's too), not a bool
    """
    # numbers.Real takes numpy's floats and ints too; a bool is an int to Python, never a rate or a size here.
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def is_int(value: Any) -> bool:
    """
    :param value: any value
    :return: whether ``value`` is an integer (numpy's too), not a bool
    """
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def is_bool(value: Any) -> bool:
    """
    :param value: any value
    :return: whether ``value`` is True or False (numpy's bools too), not a string or a number
    """
    return isinstance(value, (bool, np.bool_))


def check_policy_arguments(
    gru_hidden_size: int,
    detach_ais: bool,
    detach_critic: bool,
    use_ais_loss: bool,
    transition_head: str,
    n_mixture_components: int,
    actor_critic_input: str,
    next_state_indices: list[int] | None,
    next_state_target: str,
    share_features_extractor: bool,
) -> None:
    """
    The arguments of ``AISActorCriticPolicy`` that need no observation space (``next_state_indices`` against the
    features is ``check_next_state_indices``'s).

    :param gru_hidden_size: size of the GRU's hidden state, an int >= 1 (numpy's too)
    :param detach_ais: whether PPO's loss stops at the GRU, True or False (numpy's too: a string such as "False" would
        be truthy)
    :param detach_critic: whether the value loss stops at the GRU (with ``detach_ais=False`` only)
    :param use_ais_loss: whether the AIS predictors are built
    :param transition_head: the form of P̂, one of ``TRANSITION_HEADS``
    :param n_mixture_components: Gaussians of a mixture P̂, an int >= 1
    :param actor_critic_input: what the actor and critic read, one of ``ACTOR_CRITIC_INPUTS``
    :param next_state_indices: the observation's entries P̂ predicts (None: all)
    :param next_state_target: what P̂ predicts, one of ``NEXT_STATE_TARGETS``
    :param share_features_extractor: must be True (actor and critic share the GRU)
    :raises ValueError: naming the first argument of the wrong type or outside its range, or two that contradict each
        other
    """
    flags = dict(
        detach_ais=detach_ais, detach_critic=detach_critic, use_ais_loss=use_ais_loss,
        share_features_extractor=share_features_extractor,
    )  # fmt: skip
    for name, value in flags.items():
        if not is_bool(value):
            raise ValueError(f"{name} must be True or False, got {value!r}")
    if actor_critic_input not in ACTOR_CRITIC_INPUTS:
        raise ValueError(f"actor_critic_input must be one of {ACTOR_CRITIC_INPUTS}, got {actor_critic_input!r}")
    for name, value in (("gru_hidden_size", gru_hidden_size), ("n_mixture_components", n_mixture_components)):
        if not (is_int(value) and value >= 1):
            raise ValueError(f"{name} must be an int >= 1, got {value!r}")
    if transition_head not in TRANSITION_HEADS:
        raise ValueError(f"transition_head must be one of {TRANSITION_HEADS}, got {transition_head!r}")
    if next_state_target not in NEXT_STATE_TARGETS:
        raise ValueError(f"next_state_target must be one of {NEXT_STATE_TARGETS}, got {next_state_target!r}")
    if detach_critic and detach_ais:
        raise ValueError(
            "detach_critic=True stops the value loss at the GRU, which detach_ais=True already does: set detach_ais=False"
        )
    if next_state_target == "latent" and next_state_indices is not None:
        raise ValueError(
            "next_state_indices selects entries of the observation: it has no meaning for next_state_target='latent'"
        )
    if not share_features_extractor:
        raise ValueError("share_features_extractor=False is not supported: actor and critic share the GRU (the AIS)")
    if not use_ais_loss and detach_ais:
        raise ValueError(
            "detach_ais=True with use_ais_loss=False would leave the GRU untrained: "
            "for the GRU-PPO baseline pass detach_ais=False"
        )


def check_policy_kwargs(policy_class: type, policy_kwargs: dict[str, Any]) -> None:
    """
    ``check_policy_arguments`` of the arguments a policy of ``policy_class`` would be built with (``policy_kwargs`` over
    the defaults of the class and its bases), so that an algorithm can check them before it builds an env.

    :param policy_class: the policy class
    :param policy_kwargs: the keyword arguments the policy will be given
    :raises ValueError: as ``check_policy_arguments``
    """
    defaults: dict[str, Any] = {}
    for cls in reversed(policy_class.__mro__):  # a subclass's default overrides its base's
        init = cls.__dict__.get("__init__")
        if init is not None:
            parameters = inspect.signature(init).parameters.values()
            defaults.update({p.name: p.default for p in parameters if p.default is not inspect.Parameter.empty})
    names = inspect.signature(check_policy_arguments).parameters
    arguments = {name: policy_kwargs.get(name, defaults.get(name, inspect.Parameter.empty)) for name in names}
    # A policy without these arguments (not an AISActorCriticPolicy) is left to check its own when it is built.
    if all(value is not inspect.Parameter.empty for value in arguments.values()):
        check_policy_arguments(**arguments)
