"""
AISPPO's checks of what ``load`` and ``set_parameters`` are given: keyword arguments that nothing reads, settings that
would build another network than the saved weights fit, and saved optimiser states that no longer fit. Each raises a
``ValueError`` naming the setting (or warns, where an optimiser state starts afresh), before torch's "size mismatch".
"""

import warnings
from typing import Any

import torch as th

from sb3_ais.ais_ppo.checks import AIS_LOSS_PARAMETERS, check_parameters_are_read, derived_policy_kwargs
from sb3_ais.common.optimizer_steps import optimizer_state_fits

# The settings that shape the policy's network: the policy keyword argument each sets (``derived_policy_kwargs``),
# and what it shapes.
NETWORK_SETTINGS = {
    "use_ais_loss": ("use_ais_loss", "whether the AIS predictors exist"),
    "ais_ipm": ("transition_head", "the form of the next-state head"),
    "ais_mixture_components": ("n_mixture_components", "the next-state head's mixture components"),
    "ais_next_state_target": ("next_state_target", "the next-state head's size and the latent target"),
}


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


def check_network_settings(settings: dict[str, Any]) -> None:
    """
    The settings that shape the network (``NETWORK_SETTINGS``) against the policy keyword arguments it was built with:
    a model's saved ``policy_kwargs`` hold them, and SB3's ``load`` sets its keyword arguments (and
    ``custom_objects``) on the model before it builds the network the saved weights are loaded into. A setting that
    builds another one is refused here, by name, rather than by torch's "size mismatch". (``policy_kwargs`` themselves,
    ``gru_hidden_size`` and the rest, SB3's ``load`` refuses to change.) Keys a model saved before they were stored
    lacks are not compared.

    :param settings: the model's attributes (``vars(model)``), before ``_setup_model`` derives the policy's from them
    :raises ValueError: naming the first setting that would build another network
    """
    built, derived = settings["policy_kwargs"], derived_policy_kwargs(settings)
    names = ["use_ais_loss"]
    if settings["use_ais_loss"] and built.get("use_ais_loss", True):  # without the AIS loss, no predictors to shape
        names += ["ais_ipm", "ais_next_state_target"]
        names += ["ais_mixture_components"] if derived["transition_head"] == "mixture" else []
    for name in names:
        key, shapes = NETWORK_SETTINGS[name]
        if key in built and built[key] != derived[key]:
            raise ValueError(
                f"{name}={settings[name]!r} changes the network ({shapes}): the saved one was built with "
                f"{key}={built[key]!r}, this setting builds {key}={derived[key]!r}, whose parameters the saved weights do "
                f"not fit; a model keeps the network it was saved with: leave {name} out of load (or train a new model "
                "with it)"
            )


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
                f"the parameters hold {name} (a model trained with the AIS loss) and this {algorithm} has no AIS loss "
                "(use_ais_loss=False): load them into a model with use_ais_loss=True (AISPPO's default), or leave that "
                "entry out"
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
