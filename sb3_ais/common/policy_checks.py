"""
The AIS policy's argument checks, run by its constructor before anything is built: each raises a ``ValueError``
naming the parameter and the value given.
"""

from sb3_ais.common.ais_predictors import TRANSITION_HEADS
from sb3_ais.common.next_state_targets import NEXT_STATE_TARGETS

# What the actor and critic read: the AIS alone (the paper's "replacing" the feature layers) or the AIS next to the
# current observation's features (the paper's "augmenting").
ACTOR_CRITIC_INPUTS = ("ais", "ais_and_features")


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
    Parameters as ``AISActorCriticPolicy``'s.

    :raises ValueError: naming the first argument outside its range, or two that contradict each other
    """
    if actor_critic_input not in ACTOR_CRITIC_INPUTS:
        raise ValueError(f"actor_critic_input must be one of {ACTOR_CRITIC_INPUTS}, got {actor_critic_input!r}")
    if gru_hidden_size < 1:
        raise ValueError(f"gru_hidden_size must be >= 1, got {gru_hidden_size}")
    if transition_head not in TRANSITION_HEADS:
        raise ValueError(f"transition_head must be one of {TRANSITION_HEADS}, got {transition_head!r}")
    if n_mixture_components < 1:
        raise ValueError(f"n_mixture_components must be >= 1, got {n_mixture_components}")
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
