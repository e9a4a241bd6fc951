"""
Recurrent actor-critic policy with an approximate-information-state (AIS) head.

Data flow at step t (paper, Section "Reinforcement learning with history-based feature abstraction")::

    x_t = [features(s_t), enc(a_{t-1})]          (a_{-1} = 0 and h_{-1} = 0 at an episode start)
    z_t = h_t = GRU(x_t, h_{t-1})                the AIS
    actor π(a_t | z_t), critic V(z_t)            on z_t, detached by default (Algorithm 1)
    r̂(z_t, a_t), P̂(s_{t+1} | z_t, a_t)          the AIS predictors, trained by the AIS loss

The next-state head predicts a feature vector of s_{t+1}: for vector observations the features extractor is
``FlattenExtractor`` (no parameters) so this is the observation itself; for images and Dict observations with a
trainable extractor it is the output of a *frozen copy* of the extractor taken at construction. The extractor itself
is trained by the AIS loss, so a target read from it could collapse with it (a constant feature map predicts
itself perfectly); the frozen copy is a fixed projection of the next observation that cannot.
"""

import copy

from typing import Any, NamedTuple

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.distributions import Distribution
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.preprocessing import preprocess_obs
from stable_baselines3.common.torch_layers import (
    BaseFeaturesExtractor,
    CombinedExtractor,
    FlattenExtractor,
    MlpExtractor,
    NatureCNN,
    create_mlp,
)
from stable_baselines3.common.type_aliases import PyTorchObs, Schedule
from stable_baselines3.common.utils import polyak_update
from sb3_contrib.common.recurrent.policies import RecurrentActorCriticPolicy
from torch import nn

from sb3_ais.common.actions import ActionEncoder
from sb3_ais.common.gru_gradients import TapedGRUPass, gru_supports_taped_gradients, taped_gru_forward
from sb3_ais.common.ipm import (
    KERNELS,
    energy_mmd_squared,
    gaussian_mixture_nll,
    gaussian_nll,
    kernel_mmd_squared,
)

TRANSITION_HEADS = ("mean", "gaussian", "mixture")
# What P̂ predicts: the next observation (its features; the paper's AIS) or the next AIS itself as a slowly moving
# target network computes it (a self-predictive AIS: Subramanian et al., JMLR 2022; Ni et al., ICLR 2024).
NEXT_STATE_TARGETS = ("observation", "latent")
# What the actor and critic read: the AIS alone (the paper's "replacing" the feature layers) or the AIS next to the
# current observation's features (the paper's "augmenting").
ACTOR_CRITIC_INPUTS = ("ais", "ais_and_features")
# Keeps predicted standard deviations in a range where the NLL and reparameterised samples stay finite.
LOG_STD_MIN, LOG_STD_MAX = -10.0, 2.0


def reset_at_episode_starts(
    hidden: th.Tensor, previous_action: th.Tensor, episode_starts: th.Tensor
) -> tuple[th.Tensor, th.Tensor]:
    """
    The recurrent state with h_{t-1} and a_{t-1} set to zero where s_t starts an episode.

    :param hidden: h_{t-1}, shape ``(n, gru_hidden_size)``
    :param previous_action: encoded a_{t-1}, shape ``(n, action_dim)``
    :param episode_starts: 1 (or True) where s_t starts an episode, shape ``(n,)``
    :return: ``(hidden, previous_action)`` after the reset
    """
    keep = (1.0 - episode_starts.float()).unsqueeze(-1)
    return hidden * keep, previous_action * keep


class GRUState(NamedTuple):
    """
    Recurrent state of the policy for n environments, as returned by ``predict``.

    :param hidden: GRU hidden state h_{t}, shape ``(n_envs, gru_hidden_size)``
    :param previous_action: encoded last action a_t, fed to the GRU at the next step, shape ``(n_envs, action_dim)``
    """

    hidden: np.ndarray
    previous_action: np.ndarray


class AISActorCriticPolicy(RecurrentActorCriticPolicy):
    """
    Actor-critic policy on a GRU history compressor trained as an approximate information state.

    A subclass of sb3-contrib's ``RecurrentActorCriticPolicy`` for ``isinstance`` checks and the shape of its
    recurrent interface only: ``__init__`` calls ``ActorCriticPolicy.__init__``, not
    ``RecurrentActorCriticPolicy.__init__``, so no LSTM is built and that class's attributes (``lstm_actor``,
    ``lstm_critic``, ``lstm_hidden_state_shape``, ``shared_lstm``, ...) do not exist (sb3-contrib's ``RecurrentPPO``
    reads them, so it cannot train this policy).

    The recurrent methods keep sb3-contrib's names and argument order, with the policy's own state
    ``GRUState(hidden, previous_action)`` (tensors here, arrays in ``predict``) where sb3-contrib passes LSTM states:
    ``forward(obs, state, episode_starts)`` and ``predict`` return the next ``GRUState``; ``predict_values`` and
    ``evaluate_actions(obs, actions, state, episode_starts)`` take the state before s_t (before each sequence);
    ``get_distribution`` returns ``(distribution, z_t)``, not sb3-contrib's ``(distribution, new_states)``, because
    the next state also holds the encoded action, which is not drawn yet. These run the GRU one step at a time, with
    resets at episode starts, as acting does (``AISPPO.collect_rollouts`` calls ``forward``).

    ``AISPPO.train`` calls none of them: it runs the GRU over whole sequences in one pass (the rollout's or a
    minibatch's) and reads the actor and critic with ``evaluate_actions_on_ais``. By default
    (``AISPPO.taped_gru_gradients``) the losses' pass is ``encode_sequences_taped``; ``encode_sequences`` runs the
    no-grad pass over the whole rollout (``AISPPO.encode_rollout``) and the autograd fallback (a features extractor
    with weights, a GRU the taped pass does not cover, or ``taped_gru_gradients=False``).

    :param observation_space: Observation space
    :param action_space: Action space
    :param lr_schedule: Learning rate schedule of the PPO optimiser (actor and critic; also the features extractor
        and GRU with ``detach_ais=False``)
    :param net_arch: Actor and critic layers on top of the AIS (default: one hidden layer of 32, the paper's actor)
    :param activation_fn: Activation function of the actor, critic and predictors
    :param ortho_init: Whether to use orthogonal initialisation
    :param use_sde: Whether to use generalised State Dependent Exploration
    :param log_std_init: Initial value of the log standard deviation (paper: 0.0)
    :param full_std: gSDE: use (n_features x n_actions) parameters for the std instead of (n_features,)
    :param use_expln: gSDE: use ``expln()`` instead of ``exp()`` to keep the std positive
    :param squash_output: gSDE: squash the output with tanh
    :param features_extractor_class: Features extractor applied to each observation before the GRU
    :param features_extractor_kwargs: Keyword arguments of the features extractor
    :param share_features_extractor: Must be True: actor and critic share the GRU and its extractor
    :param normalize_images: Whether to divide images by 255
    :param optimizer_class: Optimiser class of both optimisers (PPO and AIS)
    :param optimizer_kwargs: Keyword arguments of both optimisers, excluding the learning rate (default for Adam:
        ``eps=1e-5`` as SB3, ``foreach=True``)
    :param gru_hidden_size: Size of the GRU hidden state, i.e. of the AIS z_t (paper: 256)
    :param predictor_net_arch: Hidden layers of the reward and next-state predictors
    :param detach_ais: Stop the PPO loss from reaching the GRU (paper's Algorithm 1). False: PPO gradients flow
        into the GRU too (the GRU-PPO baseline); with the AIS loss on, the GRU (and its features extractor) is then a
        parameter of both optimisers: PPO's gradient is stepped by the PPO optimiser (PPO's learning rate and
        clipping, as GRU-PPO), the AIS loss's by the AIS optimiser (its own rate and clipping)
    :param detach_critic: With ``detach_ais=False``, stop the value loss from reaching the GRU: PPO's gradient into
        the AIS is then the policy loss's and the entropy bonus's, and the critic reads the AIS as it is (sb3-contrib's
        RecurrentPPO does the same: its critic has an LSTM of its own, or with ``shared_lstm`` reads the actor's
        detached). No effect with ``detach_ais=True``, where no PPO gradient reaches the GRU
    :param use_ais_loss: Build the AIS predictors and train the GRU with the AIS loss (set by the algorithm)
    :param transition_head: Form of P̂: ``"mean"`` (energy MMD), ``"gaussian"`` (diagonal Gaussian) or
        ``"mixture"`` (mixture of diagonal Gaussians); set by the algorithm from its ``ais_ipm``
    :param n_mixture_components: Number of mixture components when ``transition_head="mixture"``
    :param actor_critic_input: What the actor and critic read: ``"ais"`` (z_t, the paper's architecture) or
        ``"ais_and_features"`` ([z_t, features(s_t)], the paper's "augmenting"; features are detached like z_t)
    :param next_state_indices: Which entries of the next-state target (for vector observations: of the flattened
        observation) the next-state head predicts; None: all of them. For observations that list the Markov state
        next to quantities computed from it (MuJoCo's Humanoid: qpos and qvel, then body inertias, velocities and
        contact forces), the state's indices alone are enough for the AIS
    :param next_state_target: What P̂ predicts: ``"observation"`` (s_{t+1}, the paper's AIS) or ``"latent"`` (the
        next AIS from a target extractor and GRU that follow the online ones by Polyak averaging; set by the
        algorithm from its ``ais_next_state_target``)
    """

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        lr_schedule: Schedule,
        net_arch: list[int] | dict[str, list[int]] | None = None,
        activation_fn: type[nn.Module] = nn.Tanh,
        ortho_init: bool = True,
        use_sde: bool = False,
        log_std_init: float = 0.0,
        full_std: bool = True,
        use_expln: bool = False,
        squash_output: bool = False,
        features_extractor_class: type[BaseFeaturesExtractor] = FlattenExtractor,
        features_extractor_kwargs: dict[str, Any] | None = None,
        share_features_extractor: bool = True,
        normalize_images: bool = True,
        optimizer_class: type[th.optim.Optimizer] = th.optim.Adam,
        optimizer_kwargs: dict[str, Any] | None = None,
        gru_hidden_size: int = 256,
        predictor_net_arch: list[int] | None = None,
        detach_ais: bool = True,
        detach_critic: bool = False,
        use_ais_loss: bool = True,
        transition_head: str = "mean",
        n_mixture_components: int = 5,
        actor_critic_input: str = "ais",
        next_state_indices: list[int] | None = None,
        next_state_target: str = "observation",
    ):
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
        if optimizer_kwargs is None and optimizer_class is th.optim.Adam:
            # SB3's default eps, plus the multi-tensor Adam (on CPU PyTorch otherwise steps one tensor at a time).
            optimizer_kwargs = {"eps": 1e-5, "foreach": True}
        # Plain attributes read by _build(), which ActorCriticPolicy.__init__ calls.
        self.gru_hidden_size = gru_hidden_size
        self.predictor_net_arch = [64] if predictor_net_arch is None else list(predictor_net_arch)
        self.detach_ais = detach_ais
        self.detach_critic = detach_critic
        self.use_ais_loss = use_ais_loss
        self.transition_head = transition_head
        self.n_mixture_components = n_mixture_components
        self.actor_critic_input = actor_critic_input
        self.next_state_indices = None if next_state_indices is None else [int(index) for index in next_state_indices]
        self.next_state_target_kind = next_state_target
        # ActorCriticPolicy's constructor, not RecurrentActorCriticPolicy's: that one builds LSTMs this policy does not use.
        ActorCriticPolicy.__init__(
            self,
            observation_space,
            action_space,
            lr_schedule,
            net_arch=dict(pi=[32], vf=[32]) if net_arch is None else net_arch,
            activation_fn=activation_fn,
            ortho_init=ortho_init,
            use_sde=use_sde,
            log_std_init=log_std_init,
            full_std=full_std,
            use_expln=use_expln,
            squash_output=squash_output,
            features_extractor_class=features_extractor_class,
            features_extractor_kwargs=features_extractor_kwargs,
            share_features_extractor=True,
            normalize_images=normalize_images,
            optimizer_class=optimizer_class,
            optimizer_kwargs=optimizer_kwargs,
        )

    # ----------------------------------------------------------------------------------------------------------------
    # Construction
    # ----------------------------------------------------------------------------------------------------------------
    def _build_mlp_extractor(self) -> None:
        # Actor and critic read the AIS z_t (and, if asked, the current features), not the raw features alone.
        input_dim = self.gru_hidden_size + (self.features_dim if self.actor_critic_input == "ais_and_features" else 0)
        self.mlp_extractor = MlpExtractor(
            input_dim, net_arch=self.net_arch, activation_fn=self.activation_fn, device=self.device
        )

    def _build(self, lr_schedule: Schedule) -> None:
        # SB3's extractors give a NumPy integer for MultiDiscrete observations; nn.GRU wants a Python int.
        self.features_dim = int(self.features_dim)
        self._check_next_state_indices()
        self.action_encoder = ActionEncoder(self.action_space, clamp_box=not self.squash_output)
        self.gru = nn.GRU(self.features_dim + self.action_encoder.dim, self.gru_hidden_size, batch_first=True)
        predictor_input = self.gru_hidden_size + self.action_encoder.dim
        self.reward_head: nn.Module | None = None
        self.next_state_head: nn.Module | None = None
        if self.use_ais_loss:
            self.reward_head = nn.Sequential(*create_mlp(predictor_input, 1, self.predictor_net_arch, self.activation_fn))
            self.next_state_head = nn.Sequential(
                *create_mlp(predictor_input, self._next_state_head_size(), self.predictor_net_arch, self.activation_fn)
            )
        super()._build(lr_schedule)
        # The next-state target for trainable extractors (images, Dict): a frozen copy (after SB3's initialisation),
        # so that it cannot collapse with the extractor the AIS loss trains. For the latent target, a copy of the
        # extractor and the GRU that follows the online ones slowly (update_ais_target).
        self.target_features_extractor: nn.Module | None = None
        self.target_gru: nn.GRU | None = None
        latent = self.use_ais_loss and self.next_state_target_kind == "latent"
        if latent or (self.use_ais_loss and any(True for _ in self.features_extractor.parameters())):
            self.target_features_extractor = copy.deepcopy(self.features_extractor).requires_grad_(False)
        if latent:
            self.target_gru = copy.deepcopy(self.gru).requires_grad_(False)
        # Two optimisers (paper: the AIS generator runs on a faster time scale); with detach_ais=False they share the
        # extractor and GRU, each stepping its own loss's gradient of them.
        self.optimizer = self.optimizer_class(self.ppo_parameters(), lr=lr_schedule(1), **self.optimizer_kwargs)
        self.ais_optimizer: th.optim.Optimizer | None = None
        if self.use_ais_loss:
            # Built at the PPO rate; the algorithm sets it from its ais_learning_rate schedule right after construction.
            self.ais_optimizer = self.optimizer_class(self.ais_parameters(), lr=lr_schedule(1), **self.optimizer_kwargs)

    def _check_next_state_indices(self) -> None:
        indices = self.next_state_indices
        if indices is None:
            return
        if len(indices) == 0:
            raise ValueError("next_state_indices must name at least one entry of the next-state target (None: all)")
        if len(set(indices)) != len(indices):
            raise ValueError(f"next_state_indices has repeated entries: {indices}")
        out_of_range = [index for index in indices if not 0 <= index < self.features_dim]
        if out_of_range:
            raise ValueError(
                f"next_state_indices {out_of_range} are outside the next-state target of size {self.features_dim} "
                f"(valid: 0 to {self.features_dim - 1})"
            )

    @property
    def next_state_dim(self) -> int:
        """
        Size of the next-state target: the AIS's for the latent target, else ``len(next_state_indices)``, or the
        features' size when all are predicted.
        """
        if self.next_state_target_kind == "latent":
            return self.gru_hidden_size
        return self.features_dim if self.next_state_indices is None else len(self.next_state_indices)

    def _next_state_head_size(self) -> int:
        dim = self.next_state_dim
        if self.transition_head == "mean":
            return dim
        if self.transition_head == "gaussian":
            return 2 * dim
        return self.n_mixture_components * (1 + 2 * dim)

    def _history_compressor_modules(self) -> list[nn.Module]:
        return [self.features_extractor, self.gru]

    def ais_parameters(self) -> list[nn.Parameter]:
        """
        Parameters stepped by the AIS optimiser: features extractor, GRU and predictors (empty without the AIS loss),
        without those frozen by the user (``requires_grad=False``, e.g. a pretrained extractor's layers), as PPO's.

        :return: list of parameters
        """
        if not self.use_ais_loss:
            return []
        modules = [*self._history_compressor_modules(), self.reward_head, self.next_state_head]
        return [p for module in modules for p in module.parameters() if p.requires_grad]  # type: ignore[union-attr]

    def ppo_parameters(self) -> list[nn.Parameter]:
        """
        Parameters stepped by the PPO optimiser: actor and critic, plus the features extractor and GRU whenever PPO's
        gradients reach them (``detach_ais=False``, with or without the AIS loss).

        :return: list of parameters
        """
        ais_ids = {id(p) for p in self.ais_parameters()}
        if not self.detach_ais:
            # Shared with the AIS optimiser: each steps its own loss's gradient of the GRU (AISPPO._coupled_epoch).
            ais_ids -= {id(p) for module in self._history_compressor_modules() for p in module.parameters()}
        return [p for p in self.parameters() if id(p) not in ais_ids and p.requires_grad]  # not the frozen target

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(
            dict(
                gru_hidden_size=self.gru_hidden_size,
                predictor_net_arch=self.predictor_net_arch,
                detach_ais=self.detach_ais,
                detach_critic=self.detach_critic,
                use_ais_loss=self.use_ais_loss,
                transition_head=self.transition_head,
                n_mixture_components=self.n_mixture_components,
                actor_critic_input=self.actor_critic_input,
                next_state_indices=self.next_state_indices,
                next_state_target=self.next_state_target_kind,
            )
        )
        return data

    # ----------------------------------------------------------------------------------------------------------------
    # History compression
    # ----------------------------------------------------------------------------------------------------------------
    def initial_state(self, n_envs: int) -> tuple[th.Tensor, th.Tensor]:
        """
        Zero hidden state and zero previous action (the state at an episode start).

        :param n_envs: number of environments
        :return: ``(hidden, previous_action)`` tensors
        """
        return (
            th.zeros(n_envs, self.gru_hidden_size, device=self.device),
            th.zeros(n_envs, self.action_encoder.dim, device=self.device),
        )

    def gru_step(
        self,
        obs: PyTorchObs,
        hidden: th.Tensor,
        previous_action: th.Tensor,
        episode_starts: th.Tensor | None = None,
    ) -> th.Tensor:
        """
        One step of the history compressor for a batch of environments (used while acting).

        :param obs: observations s_t
        :param hidden: h_{t-1}, shape ``(n_envs, gru_hidden_size)``
        :param previous_action: encoded a_{t-1}, shape ``(n_envs, action_dim)``
        :param episode_starts: 1 where s_t starts an episode: state and previous action are reset to zero there
            (None: no env starts an episode)
        :return: the AIS z_t = h_t, shape ``(n_envs, gru_hidden_size)``
        """
        return self.gru_step_with_features(obs, hidden, previous_action, episode_starts)[0]

    def gru_step_with_features(
        self,
        obs: PyTorchObs,
        hidden: th.Tensor,
        previous_action: th.Tensor,
        episode_starts: th.Tensor | None = None,
    ) -> tuple[th.Tensor, th.Tensor]:
        """
        ``gru_step`` that also returns the features of s_t (what ``actor_critic_input="ais_and_features"`` reads).

        :param obs: observations s_t
        :param hidden: h_{t-1}, shape ``(n_envs, gru_hidden_size)``
        :param previous_action: encoded a_{t-1}, shape ``(n_envs, action_dim)``
        :param episode_starts: 1 where s_t starts an episode: state and previous action are reset to zero there
            (None: no env starts an episode)
        :return: ``(ais, features)``: z_t = h_t, shape ``(n_envs, gru_hidden_size)``, and the extracted features of
            s_t, shape ``(n_envs, features_dim)``
        """
        if episode_starts is not None:
            hidden, previous_action = reset_at_episode_starts(hidden, previous_action, episode_starts)
        features = self.extract_features(obs)
        return self._gru_cell(features, hidden, previous_action), features

    def _gru_cell(
        self, features: th.Tensor, hidden: th.Tensor, previous_action: th.Tensor, gru: nn.GRU | None = None
    ) -> th.Tensor:
        # The fused cell with nn.GRU's own weights (the online GRU's, or the latent target's): half the per-call
        # overhead of nn.GRU on a length-1 sequence.
        gru = self.gru if gru is None else gru
        gru_input = th.cat([features, previous_action], dim=1)
        return th.gru_cell(gru_input, hidden, gru.weight_ih_l0, gru.weight_hh_l0, gru.bias_ih_l0, gru.bias_hh_l0)

    def encode_history(
        self,
        obs: PyTorchObs,
        state: tuple[th.Tensor, th.Tensor],
        episode_starts: th.Tensor | None,
        actions: th.Tensor | None = None,
    ) -> tuple[th.Tensor, th.Tensor, "GRUState"]:
        """
        Run the GRU step by step over n sequences of L steps (sb3-contrib's layout: the n * L observations flattened
        sequence-major), resetting the state at episode starts.

        :param obs: observations, n * L of them (L = 1: one step of n environments)
        :param state: ``(hidden, previous_action)`` before each sequence, shapes ``(n, gru_hidden_size)`` and
            ``(n, action_dim)``
        :param episode_starts: 1 where an observation starts an episode, shape ``(n * L,)`` (None: none does)
        :param actions: the actions taken at the n * L steps; needed for L > 1 (a_{t-1} inside a sequence) and to
            return the next state's previous action
        :return: ``(ais, features, state after the last step)``; without ``actions`` the returned state keeps the
            previous action it was given (the next one is the action taken at the last step)
        """
        hidden, previous_action = state
        n_sequences = hidden.shape[0]
        features = self.extract_features(obs)
        length, remainder = divmod(features.shape[0], n_sequences)
        if remainder or length == 0:
            raise ValueError(f"{features.shape[0]} observations are not a whole number of steps of {n_sequences} sequences")
        if length > 1 and actions is None:
            raise ValueError("more than one step per sequence needs the actions (they are the GRU's previous actions)")
        starts = th.zeros(features.shape[0], device=features.device) if episode_starts is None else episode_starts
        starts = starts.float().reshape(n_sequences, length)
        step_features = features.reshape(n_sequences, length, -1)
        encoded = None if actions is None else self.action_encoder(actions).reshape(n_sequences, length, -1)
        outputs = []
        for t in range(length):
            hidden, previous_action = reset_at_episode_starts(hidden, previous_action, starts[:, t])
            hidden = self._gru_cell(step_features[:, t], hidden, previous_action)
            outputs.append(hidden)
            if encoded is not None:
                previous_action = encoded[:, t]
        return th.stack(outputs, dim=1).reshape(features.shape[0], -1), features, GRUState(hidden, previous_action)  # type: ignore[arg-type]

    def encode_sequences(self, features: th.Tensor, previous_actions: th.Tensor, initial_hidden: th.Tensor) -> th.Tensor:
        """
        The GRU over a batch of sequences in a single ``nn.GRU`` call, with autograd's graph (unless called under
        ``no_grad``).

        AISPPO calls it for the no-grad pass over the whole rollout (``AISPPO.encode_rollout``) and, for the losses,
        only where the taped pass (``encode_sequences_taped``, the default) does not apply: a features extractor with
        weights, a GRU other than one plain layer, or ``AISPPO.taped_gru_gradients=False``.

        Sequences contain no episode start after their first step (see ``sb3_ais.common.sequences``), so no reset
        is needed inside; padding sits at the end and does not affect the valid outputs.

        :param features: extracted observation features, shape ``(n_sequences, length, features_dim)``
        :param previous_actions: encoded a_{t-1} (zero at episode starts), shape ``(n_sequences, length, action_dim)``
        :param initial_hidden: h before each sequence's first step, shape ``(n_sequences, gru_hidden_size)``
        :return: AIS z_t for every step, shape ``(n_sequences, length, gru_hidden_size)``
        """
        output, _ = self.gru(th.cat([features, previous_actions], dim=-1), initial_hidden.unsqueeze(0).contiguous())
        return output

    def encode_sequences_taped(
        self, features: th.Tensor, previous_actions: th.Tensor, initial_hidden: th.Tensor
    ) -> TapedGRUPass | None:
        """
        ``encode_sequences``'s pass without an autograd graph through the GRU, keeping its tape, so that several losses'
        gradients of the GRU come from one backward recurrence (``sb3_ais.common.gru_gradients``). None where it does
        not apply: a GRU other than one plain layer, or inputs that carry a gradient (a features extractor with
        weights), which autograd must then take back through the extractor.

        :param features: extracted observation features, shape ``(n_sequences, length, features_dim)``
        :param previous_actions: encoded a_{t-1} (zero at episode starts), shape ``(n_sequences, length, action_dim)``
        :param initial_hidden: h before each sequence's first step, shape ``(n_sequences, gru_hidden_size)``
        :return: the pass (``outputs``, ``tape``) or None; outputs (as ``encode_sequences``'s) are a leaf that requires
            grad, so a loss's gradient with respect to them is the cotangent the recurrence takes
        """
        inputs = th.cat([features, previous_actions], dim=-1)
        if inputs.requires_grad or not gru_supports_taped_gradients(self.gru):
            return None
        outputs, tape = taped_gru_forward(self.gru, inputs, initial_hidden)
        return TapedGRUPass(outputs.detach().requires_grad_(True), tape)

    # ----------------------------------------------------------------------------------------------------------------
    # Actor and critic on the AIS
    # ----------------------------------------------------------------------------------------------------------------
    def _actor_critic_input(self, ais: th.Tensor, features: th.Tensor | None, detach: bool) -> th.Tensor:
        ais = ais.detach() if detach else ais
        if self.actor_critic_input == "ais":
            return ais
        if features is None:
            raise ValueError("actor_critic_input='ais_and_features': pass the features of s_t (gru_step_with_features)")
        # Features are detached like z_t: the features extractor is the AIS's (trained by the AIS loss).
        return th.cat([ais, features.detach() if detach else features], dim=1)

    def action_distribution(self, ais: th.Tensor, features: th.Tensor | None = None) -> Distribution:
        """
        The actor's distribution on already computed AIS.

        :param ais: AIS z_t, shape ``(batch, gru_hidden_size)``
        :param features: features of s_t, shape ``(batch, features_dim)`` (needed when
            ``actor_critic_input="ais_and_features"``)
        :return: the action distribution π(· | z_t)
        """
        actor_input = self._actor_critic_input(ais, features, self.detach_ais)
        return self._get_action_dist_from_latent(self.mlp_extractor.forward_actor(actor_input))

    def value(self, ais: th.Tensor, features: th.Tensor | None = None) -> th.Tensor:
        """
        The critic on already computed AIS.

        :param ais: AIS z_t, shape ``(batch, gru_hidden_size)``
        :param features: features of s_t (needed when ``actor_critic_input="ais_and_features"``)
        :return: V(z_t), shape ``(batch, 1)``
        """
        critic_input = self._actor_critic_input(ais, features, self.detach_ais or self.detach_critic)
        return self.value_net(self.mlp_extractor.forward_critic(critic_input))

    def forward(  # type: ignore[override]
        self,
        obs: PyTorchObs,
        state: tuple[th.Tensor, th.Tensor],
        episode_starts: th.Tensor | None = None,
        deterministic: bool = False,
    ) -> tuple[th.Tensor, th.Tensor, th.Tensor, "GRUState"]:
        """
        Act for one step in n environments (sb3-contrib's ``forward``).

        :param obs: observations s_t
        :param state: ``(hidden, previous_action)``: h_{t-1} and encoded a_{t-1}
        :param episode_starts: 1 where s_t starts an episode (None: none does)
        :param deterministic: take the mode of the action distribution
        :return: ``(actions, values, log_probs, next state)``; the next state is ``GRUState(z_t, encoded a_t)``
        """
        shaped, actions, distribution, features, next_state = self._act(obs, state, episode_starts, deterministic)
        return shaped, self.value(next_state.hidden, features), distribution.log_prob(actions), next_state  # type: ignore[arg-type]

    def _act(
        self, obs: PyTorchObs, state: tuple[th.Tensor, th.Tensor], episode_starts: th.Tensor | None, deterministic: bool
    ) -> tuple[th.Tensor, th.Tensor, Distribution, th.Tensor, "GRUState"]:
        """One step of ``forward`` and ``_predict``: ``(actions shaped, actions flat, distribution, features, next state)``."""
        ais, features = self.gru_step_with_features(obs, state[0], state[1], episode_starts)
        distribution = self.action_distribution(ais, features)
        actions = distribution.get_actions(deterministic=deterministic)
        # As SB3's ActorCriticPolicy: actions in the shape of the action space (distributions work on flat ones).
        shaped = actions.reshape((-1, *self.action_space.shape))  # type: ignore[misc]
        return shaped, actions, distribution, features, GRUState(ais, self.action_encoder(actions))  # type: ignore[arg-type]

    def get_distribution(  # type: ignore[override]
        self, obs: PyTorchObs, state: tuple[th.Tensor, th.Tensor], episode_starts: th.Tensor | None = None
    ) -> tuple[Distribution, th.Tensor]:
        """
        The action distribution π(· | z_t) for one step of n environments (sb3-contrib's ``get_distribution``, with a
        different second return value: see ``:return:``).

        :param obs: observations s_t
        :param state: ``(hidden, previous_action)`` before s_t
        :param episode_starts: 1 where s_t starts an episode
        :return: ``(distribution, z_t)``: unlike sb3-contrib's ``get_distribution``, which returns
            ``(distribution, new_states)``, the second element is the AIS tensor z_t, not a state tuple; the state for
            the next step is ``GRUState(z_t, policy.action_encoder(action taken))``, since it holds the encoded action
            drawn from the distribution
        """
        ais, features = self.gru_step_with_features(obs, state[0], state[1], episode_starts)
        return self.action_distribution(ais, features), ais

    def predict_values(  # type: ignore[override]
        self, obs: PyTorchObs, state: tuple[th.Tensor, th.Tensor], episode_starts: th.Tensor | None = None
    ) -> th.Tensor:
        """
        V(z_t) for one step of n environments.

        :param obs: observations s_t
        :param state: ``(hidden, previous_action)`` before s_t
        :param episode_starts: 1 where s_t starts an episode
        :return: values, shape ``(n, 1)``
        """
        ais, features = self.gru_step_with_features(obs, state[0], state[1], episode_starts)
        return self.value(ais, features)

    def evaluate_actions(  # type: ignore[override]
        self, obs: PyTorchObs, actions: th.Tensor, state: tuple[th.Tensor, th.Tensor], episode_starts: th.Tensor
    ) -> tuple[th.Tensor, th.Tensor, th.Tensor | None]:
        """
        Values, log-likelihoods and entropy of the actions taken along n sequences of L steps (sb3-contrib's
        ``evaluate_actions``: inputs flattened sequence-major, ``state`` the state before each sequence).

        :param obs: observations, n * L
        :param actions: actions taken, n * L (also the GRU's previous actions inside a sequence)
        :param state: ``(hidden, previous_action)`` before each sequence
        :param episode_starts: 1 where an observation starts an episode, shape ``(n * L,)``
        :return: ``(values, log_prob, entropy)``
        """
        ais, features, _ = self.encode_history(obs, state, episode_starts, actions)
        return self.evaluate_actions_on_ais(ais, actions, features)

    def _predict(  # type: ignore[override]
        self,
        observation: PyTorchObs,
        state: tuple[th.Tensor, th.Tensor],
        episode_starts: th.Tensor | None = None,
        deterministic: bool = False,
    ) -> tuple[th.Tensor, "GRUState"]:
        # forward() without the critic: acting needs no value.
        shaped, _, _, _, next_state = self._act(observation, state, episode_starts, deterministic)
        return shaped, next_state

    def evaluate_actions_on_ais(
        self, ais: th.Tensor, actions: th.Tensor, features: th.Tensor | None = None
    ) -> tuple[th.Tensor, th.Tensor, th.Tensor | None]:
        """
        Values, log-likelihoods and entropy of given actions, from already computed AIS.

        :param ais: AIS z_t, shape ``(batch, gru_hidden_size)``
        :param actions: actions a_t
        :param features: features of s_t (needed when ``actor_critic_input="ais_and_features"``)
        :return: ``(values, log_prob, entropy)``
        """
        distribution = self.action_distribution(ais, features)
        return self.value(ais, features), distribution.log_prob(actions), distribution.entropy()

    # ----------------------------------------------------------------------------------------------------------------
    # AIS predictors and losses
    # ----------------------------------------------------------------------------------------------------------------
    def next_state_target(
        self, next_obs: PyTorchObs, ais: th.Tensor | None = None, encoded_actions: th.Tensor | None = None
    ) -> th.Tensor:
        """
        What the next-state head predicts. ``next_state_target="observation"``: for vector observations the
        flattened s_{t+1} itself; with a trainable features extractor (images, Dict) the output of its frozen copy on
        s_{t+1}; in both cases only the entries ``next_state_indices`` names, if given. ``"latent"``: the next AIS
        as the target extractor and GRU compute it, ``z̄_{t+1} = GRU_target([features_target(s_{t+1}), enc(a_t)], z_t)``
        (one step from the online z_t, without gradient).

        :param next_obs: next observations s_{t+1}
        :param ais: z_t (needed for the latent target)
        :param encoded_actions: enc(a_t) (needed for the latent target)
        :return: targets, shape ``(batch, next_state_dim)``
        """
        with th.no_grad():
            if self.target_gru is not None:
                if ais is None or encoded_actions is None:
                    raise ValueError("the latent next-state target needs z_t and enc(a_t)")
                assert self.target_features_extractor is not None
                preprocessed = preprocess_obs(next_obs, self.observation_space, normalize_images=self.normalize_images)
                features = self.target_features_extractor(preprocessed)
                return self._gru_cell(features, ais.detach(), encoded_actions, self.target_gru)
            if self.target_features_extractor is None:
                target = self.extract_features(next_obs)
            else:
                preprocessed = preprocess_obs(next_obs, self.observation_space, normalize_images=self.normalize_images)
                target = self.target_features_extractor(preprocessed)
            return target if self.next_state_indices is None else target[:, self.next_state_indices]

    def update_ais_target(self, tau: float) -> None:
        """
        Move the latent target's extractor and GRU towards the online ones (Polyak averaging), after an AIS step;
        nothing for the observation target (its image copy stays frozen).

        :param tau: the fraction of the way to move (1: copy)
        """
        if self.target_gru is None:
            return
        assert self.target_features_extractor is not None
        online = [*self.features_extractor.parameters(), *self.gru.parameters()]
        target = [*self.target_features_extractor.parameters(), *self.target_gru.parameters()]
        polyak_update(online, target, tau)

    def predict_reward(self, ais: th.Tensor, encoded_actions: th.Tensor) -> th.Tensor:
        """
        The reward head's output (in standardised units when AISPPO's ``ais_standardize_rewards`` is on).

        :param ais: AIS z_t, shape ``(batch, gru_hidden_size)``
        :param encoded_actions: encoded a_t, shape ``(batch, action_dim)``
        :return: r̂(z_t, a_t), shape ``(batch,)``
        """
        assert self.reward_head is not None, "built without AIS predictors (use_ais_loss=False)"
        return self.reward_head(th.cat([ais, encoded_actions], dim=1)).squeeze(-1)

    def next_state_distribution(self, ais: th.Tensor, encoded_actions: th.Tensor) -> dict[str, th.Tensor]:
        """
        Parameters of P̂(s_{t+1} | z_t, a_t).

        :param ais: AIS z_t, shape ``(batch, gru_hidden_size)``
        :param encoded_actions: encoded a_t, shape ``(batch, action_dim)``
        :return: ``{"mean"}``; ``{"mean", "log_std"}`` for a Gaussian; ``{"logits", "means", "log_stds"}`` for a
            mixture (shapes ``(batch, K)`` and ``(batch, K, dim)``)
        """
        assert self.next_state_head is not None, "built without AIS predictors (use_ais_loss=False)"
        out = self.next_state_head(th.cat([ais, encoded_actions], dim=1))
        dim = self.next_state_dim
        if self.transition_head == "mean":
            return {"mean": out}
        if self.transition_head == "gaussian":
            mean, log_std = out.split(dim, dim=1)
            return {"mean": mean, "log_std": log_std.clamp(LOG_STD_MIN, LOG_STD_MAX)}
        k = self.n_mixture_components
        logits, rest = out.split([k, 2 * k * dim], dim=1)
        means, log_stds = rest.reshape(-1, k, 2 * dim).split(dim, dim=2)
        return {"logits": logits, "means": means, "log_stds": log_stds.clamp(LOG_STD_MIN, LOG_STD_MAX)}

    def transition_loss(
        self,
        distribution: dict[str, th.Tensor],
        next_state: th.Tensor,
        ipm: str,
        kernel_bandwidth: float = 1.0,
        n_mmd_samples: int = 8,
    ) -> th.Tensor:
        """
        Per-step d(P̂, s_{t+1})² (or its surrogate) for the chosen IPM (see ``sb3_ais.common.ipm``); for
        ``mmd_energy`` the squared distance ``‖m - s_{t+1}‖²`` (the paper's surrogate plus a constant).

        :param distribution: output of ``next_state_distribution``
        :param next_state: targets from ``next_state_target``
        :param ipm: one of ``sb3_ais.common.ipm.IPM_NAMES``
        :param kernel_bandwidth: bandwidth of the Gaussian/Laplace kernels
        :param n_mmd_samples: samples of P̂ for the kernel MMD estimate
        :return: per-step loss, shape ``(batch,)``
        """
        if ipm == "mmd_energy":
            return energy_mmd_squared(distribution["mean"], next_state)
        if ipm in KERNELS:
            mean, std = distribution["mean"], distribution["log_std"].exp()
            noise = th.randn(mean.shape[0], n_mmd_samples, mean.shape[1], device=mean.device)
            samples = mean.unsqueeze(1) + std.unsqueeze(1) * noise
            return kernel_mmd_squared(samples, next_state, KERNELS[ipm], kernel_bandwidth)
        if ipm == "kl_gaussian":
            return gaussian_nll(distribution["mean"], distribution["log_std"], next_state)
        if ipm == "kl_mixture":
            return gaussian_mixture_nll(distribution["logits"], distribution["means"], distribution["log_stds"], next_state)
        raise ValueError(f"Unknown ipm {ipm!r}")

    # ----------------------------------------------------------------------------------------------------------------
    # Acting from numpy (predict / evaluate_policy)
    # ----------------------------------------------------------------------------------------------------------------
    def env_actions(self, actions: np.ndarray) -> np.ndarray:
        """
        The actions the environment executes, as SB3 does: squashed gSDE actions are rescaled to the bounds, other
        Box actions (Gaussian samples) are clipped to them; other spaces are unchanged.

        :param actions: policy actions in the shape of the action space, with a batch dimension
        :return: environment actions
        """
        if not isinstance(self.action_space, spaces.Box):
            return actions
        if self.squash_output:
            return self.unscale_action(actions)
        return np.clip(actions, self.action_space.low, self.action_space.high)

    def predict(  # type: ignore[override]
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: GRUState | tuple[np.ndarray, np.ndarray] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, GRUState]:
        """
        Action and next recurrent state from an observation, like sb3-contrib's recurrent policies.

        :param observation: the input observation (one env, or a batch from a VecEnv)
        :param state: the state returned by the previous call, ``None`` at the start
        :param episode_start: 1 where the observation starts a new episode (state reset)
        :param deterministic: take the mode of the action distribution
        :return: the actions and the next state
        """
        self.set_training_mode(False)
        if isinstance(observation, tuple) and len(observation) == 2 and isinstance(observation[1], dict):
            raise ValueError("predict() got an (obs, info) tuple: pass only the observation (SB3 VecEnv API)")
        obs_tensor, vectorized_env = self.obs_to_tensor(observation)
        n_envs = (next(iter(obs_tensor.values())) if isinstance(obs_tensor, dict) else obs_tensor).shape[0]
        if state is None:
            hidden, previous_action = self.initial_state(n_envs)
        else:
            if not isinstance(state, (tuple, list)) or len(state) != 2:
                raise ValueError(
                    "state must be the GRUState(hidden, previous_action) pair returned by predict(), got "
                    f"{type(state).__name__}" + (f" of {len(state)} items" if isinstance(state, (tuple, list)) else "")
                )
            given_hidden, given_previous_action = np.asarray(state[0]), np.asarray(state[1])
            # Checked as given (before any reshape), so the error shows the shapes the caller passed.
            if (
                given_hidden.size != n_envs * self.gru_hidden_size
                or given_previous_action.size != n_envs * self.action_encoder.dim
            ):
                raise ValueError(
                    f"state has shapes {given_hidden.shape} and {given_previous_action.shape}, expected "
                    f"({n_envs}, {self.gru_hidden_size}) and ({n_envs}, {self.action_encoder.dim}) for {n_envs} observation(s)"
                )
            hidden = th.as_tensor(given_hidden, dtype=th.float32, device=self.device).reshape(n_envs, -1)
            previous_action = th.as_tensor(given_previous_action, dtype=th.float32, device=self.device).reshape(n_envs, -1)
        starts = np.zeros(n_envs) if episode_start is None else np.asarray(episode_start, dtype=np.float32)
        if starts.size != n_envs:
            raise ValueError(f"episode_start has {starts.size} entries for {n_envs} observation(s): one per observation")
        starts = starts.reshape(n_envs)
        with th.no_grad():
            actions, next_state = self._predict(
                obs_tensor, (hidden, previous_action), th.as_tensor(starts, device=self.device), deterministic
            )
            new_state = GRUState(next_state.hidden.cpu().numpy(), next_state.previous_action.cpu().numpy())
        actions_np = self.env_actions(actions.cpu().numpy())  # _predict gives them in the action space's shape
        if not vectorized_env:
            actions_np = actions_np.squeeze(axis=0)
        return actions_np, new_state


class AISActorCriticCnnPolicy(AISActorCriticPolicy):
    """
    AIS policy for image observations: NatureCNN features go into the GRU, and the next-state head predicts a frozen
    copy of the NatureCNN (taken at construction) applied to the next image. Parameters as ``AISActorCriticPolicy``.

    :param args: positional arguments of ``AISActorCriticPolicy`` (``observation_space``, ``action_space``,
        ``lr_schedule``, ...)
    :param features_extractor_class: Features extractor applied to each observation before the GRU (default:
        ``NatureCNN``)
    :param kwargs: other keyword arguments of ``AISActorCriticPolicy``
    """

    def __init__(self, *args: Any, features_extractor_class: type[BaseFeaturesExtractor] = NatureCNN, **kwargs: Any):
        super().__init__(*args, features_extractor_class=features_extractor_class, **kwargs)


class AISMultiInputActorCriticPolicy(AISActorCriticPolicy):
    """
    AIS policy for Dict observations: CombinedExtractor features go into the GRU, and the next-state head predicts
    the combined features of the next observation (from a frozen copy of the extractor if it has parameters).
    Parameters as ``AISActorCriticPolicy``.

    :param args: positional arguments of ``AISActorCriticPolicy`` (``observation_space``, ``action_space``,
        ``lr_schedule``, ...)
    :param features_extractor_class: Features extractor applied to each observation before the GRU (default:
        ``CombinedExtractor``)
    :param kwargs: other keyword arguments of ``AISActorCriticPolicy``
    """

    def __init__(self, *args: Any, features_extractor_class: type[BaseFeaturesExtractor] = CombinedExtractor, **kwargs: Any):
        super().__init__(*args, features_extractor_class=features_extractor_class, **kwargs)
