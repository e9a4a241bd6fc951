"""
Recurrent actor-critic policies on an approximate information state (AIS).

Data flow at step t (paper, Section "Reinforcement learning with history-based feature abstraction")::

    x_t = [features(s_t), enc(a_{t-1})]          (a_{-1} = 0 and h_{-1} = 0 at an episode start)
    z_t = h_t = GRU(x_t, h_{t-1})                the AIS (``history_encoder``)
    actor π(a_t | z_t), critic V(z_t)            on z_t, detached by default (Algorithm 1)
    r̂(z_t, a_t), P̂(s_{t+1} | z_t, a_t)          the AIS predictors (``ais_predictors``), trained by the AIS loss
    what P̂ predicts                              ``next_state_target``: s_{t+1}'s features, or the next AIS of a
                                                 slowly following copy (``sb3_ais.common.next_state_targets``)

The policy builds these parts (``sb3_ais.common.history_encoder``, ``sb3_ais.common.ais_predictors``,
``sb3_ais.common.next_state_targets``), holds their two optimisers and runs the actor and critic on the AIS;
``sb3_ais.common.recurrent_interface`` puts sb3-contrib's recurrent interface on it.
"""

from typing import Any

import torch as th
from gymnasium import spaces
from stable_baselines3.common.distributions import Distribution
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.torch_layers import (
    BaseFeaturesExtractor,
    CombinedExtractor,
    FlattenExtractor,
    MlpExtractor,
    NatureCNN,
)
from stable_baselines3.common.type_aliases import PyTorchObs, Schedule
from torch import nn

from sb3_ais.common.actions import ActionEncoder
from sb3_ais.common.ais_predictors import AISPredictors
from sb3_ais.common.history_encoder import GRUState, HistoryEncoder, reset_at_episode_starts
from sb3_ais.common.next_state_targets import (
    LatentTarget,
    ObservationTarget,
    check_next_state_indices,
    next_state_dim,
    next_state_index_list,
)
from sb3_ais.common.policy_checks import check_policy_arguments
from sb3_ais.common.recurrent_interface import RecurrentPolicyInterface

# State-dict keys of the parts before they were modules of their own (models saved before: they load as they are).
_LEGACY_KEY_PREFIXES = {
    "gru.": "history_encoder.gru.",
    "reward_head.": "ais_predictors.reward_head.",
    "next_state_head.": "ais_predictors.next_state_head.",
    "target_features_extractor.": "next_state_target.features_extractor.",
    "target_gru.": "next_state_target.gru.",
}


class AISActorCriticPolicy(RecurrentPolicyInterface):
    """
    Actor-critic policy on a GRU history compressor trained as an approximate information state.

    The parts are ``history_encoder`` (action encoder and GRU), ``ais_predictors`` (reward and next-state heads) and
    ``next_state_target`` (what P̂ predicts); ``AISPPO.train`` runs the GRU over whole sequences in one pass
    (``sb3_ais.ais_ppo.sequence_passes``) and reads the actor and critic with ``evaluate_actions_on_ais``.
    sb3-contrib's recurrent interface (``forward``, ``predict``, ...) is ``RecurrentPolicyInterface``'s.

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
        into the GRU too (the GRU-PPO baseline); with the AIS loss on, the GRU (and its features extractor) is then the
        PPO optimiser's alone, stepped on ``L_PPO + ais_coef * L_AIS`` (PPO's learning rate and clipping), and the AIS
        optimiser holds the predictors only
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
        check_policy_arguments(
            gru_hidden_size, detach_ais, detach_critic, use_ais_loss, transition_head, n_mixture_components,
            actor_critic_input, next_state_indices, next_state_target, share_features_extractor,
        )  # fmt: skip
        if optimizer_kwargs is None and optimizer_class is th.optim.Adam:
            # SB3's default eps, plus the multi-tensor Adam (on CPU PyTorch otherwise steps one tensor at a time).
            optimizer_kwargs = {"eps": 1e-5, "foreach": True}
        # Plain attributes read by _build(), which ActorCriticPolicy.__init__ calls; numpy's ints and bools (checked
        # above) as Python's, which nn.GRU and the saved policy_kwargs take.
        self.gru_hidden_size = int(gru_hidden_size)
        self.predictor_net_arch = [64] if predictor_net_arch is None else list(predictor_net_arch)
        self.detach_ais = bool(detach_ais)
        self.detach_critic = bool(detach_critic)
        self.use_ais_loss = bool(use_ais_loss)
        self.transition_head = transition_head
        self.n_mixture_components = int(n_mixture_components)
        self.actor_critic_input = actor_critic_input
        self.next_state_indices = next_state_index_list(next_state_indices)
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
        self.set_recurrent_attributes(self.gru_hidden_size)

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
        # The parts before SB3's actor and critic, the targets after its initialisation: the order of construction is
        # the order of the random initialisation, and the target copies the initialised extractor.
        self.features_dim = int(self.features_dim)  # SB3 gives a NumPy integer for MultiDiscrete; nn.GRU wants an int
        check_next_state_indices(self.next_state_indices, self.features_dim)
        self.history_encoder = HistoryEncoder(
            self.features_dim, self.action_space, self.gru_hidden_size, clamp_box_actions=not self.squash_output
        )
        self.ais_predictors: AISPredictors | None = None
        if self.use_ais_loss:
            self.ais_predictors = AISPredictors(
                self.gru_hidden_size + self.action_encoder.dim,
                self.next_state_dim,
                self.predictor_net_arch,
                self.activation_fn,
                self.transition_head,
                self.n_mixture_components,
            )
        super()._build(lr_schedule)
        self.next_state_target: ObservationTarget | LatentTarget | None = None
        extractor, space, normalize = self.features_extractor, self.observation_space, self.normalize_images
        if self.use_ais_loss and self.next_state_target_kind == "latent":
            self.next_state_target = LatentTarget(extractor, self.gru, space, normalize)
        elif self.use_ais_loss:
            self.next_state_target = ObservationTarget(extractor, space, normalize, self.next_state_indices)
        # Two optimisers on disjoint parameters. With the AIS detached the AIS optimiser trains the extractor and GRU
        # (paper: the AIS generator on a faster time scale, ais_learning_rate); with detach_ais=False they are PPO's
        # optimiser's alone, stepped on L_PPO + ais_coef * L_AIS, and the AIS optimiser holds the predictors only.
        self.optimizer = self.optimizer_class(self.ppo_parameters(), lr=lr_schedule(1), **self.optimizer_kwargs)
        self.ais_optimizer: th.optim.Optimizer | None = None
        if self.use_ais_loss:
            # Built at the PPO rate; the algorithm sets it from its ais_learning_rate schedule right after construction.
            self.ais_optimizer = self.optimizer_class(self.ais_parameters(), lr=lr_schedule(1), **self.optimizer_kwargs)

    @property
    def next_state_dim(self) -> int:
        """Size of the next-state target (``sb3_ais.common.next_state_targets.next_state_dim``)."""
        return next_state_dim(self.next_state_target_kind, self.features_dim, self.gru_hidden_size, self.next_state_indices)

    def ais_parameters(self) -> list[nn.Parameter]:
        """
        Parameters stepped by the AIS optimiser: the predictors, and with the AIS detached the features extractor and
        GRU too (empty without the AIS loss), without those frozen by the user (``requires_grad=False``, e.g. a
        pretrained extractor's layers), as PPO's.

        :return: list of parameters
        """
        if self.ais_predictors is None:
            return []
        modules = [self.features_extractor, self.history_encoder] if self.detach_ais else []
        return [p for module in [*modules, self.ais_predictors] for p in module.parameters() if p.requires_grad]

    def ppo_parameters(self) -> list[nn.Parameter]:
        """
        Parameters stepped by the PPO optimiser: actor and critic, plus the features extractor and GRU whenever PPO's
        gradients reach them (``detach_ais=False``, with or without the AIS loss).

        :return: list of parameters
        """
        # With detach_ais=False the extractor and GRU are not the AIS optimiser's: PPO's steps them on one gradient.
        ais_ids = {id(p) for p in self.ais_parameters()}
        return [p for p in self.parameters() if id(p) not in ais_ids and p.requires_grad]  # not the frozen target

    def _get_constructor_parameters(self) -> dict[str, Any]:
        # SB3's, and this policy's own, so that a saved model rebuilds the same policy.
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

    def _load_from_state_dict(self, state_dict: dict[str, Any], prefix: str, *args: Any, **kwargs: Any) -> None:
        # Models saved before the parts were modules of their own name them flat: renamed first, as PyTorch's own
        # modules rename the keys of their older versions.
        _rename_legacy_keys(state_dict, prefix)
        super()._load_from_state_dict(state_dict, prefix, *args, **kwargs)

    # The history encoder's parts by the names the policy had for them before it was a module of its own.
    @property
    def gru(self) -> nn.GRU:
        """The GRU of the history encoder."""
        return self.history_encoder.gru

    @property
    def action_encoder(self) -> ActionEncoder:
        """How actions enter the GRU and the predictors (``sb3_ais.common.actions.ActionEncoder``)."""
        return self.history_encoder.action_encoder

    # ----------------------------------------------------------------------------------------------------------------
    # History compression
    # ----------------------------------------------------------------------------------------------------------------
    def initial_state(self, n_envs: int) -> tuple[th.Tensor, th.Tensor]:
        """
        Zero hidden state and zero previous action (the state at an episode start).

        :param n_envs: number of environments
        :return: ``(hidden, previous_action)`` tensors
        """
        return self.history_encoder.initial_state(n_envs, self.device)

    def gru_step_with_features(
        self, obs: PyTorchObs, hidden: th.Tensor, previous_action: th.Tensor, episode_starts: th.Tensor | None = None
    ) -> tuple[th.Tensor, th.Tensor]:
        """
        ``gru_step`` that also returns the features of s_t (what ``actor_critic_input="ais_and_features"`` reads).

        :param obs: observations s_t
        :param hidden: h_{t-1}, shape ``(n_envs, gru_hidden_size)``
        :param previous_action: encoded a_{t-1}, shape ``(n_envs, action_dim)``
        :param episode_starts: 1 where s_t starts an episode (None: none does)
        :return: ``(ais, features)``, shapes ``(n_envs, gru_hidden_size)`` and ``(n_envs, features_dim)``
        """
        if episode_starts is not None:
            hidden, previous_action = reset_at_episode_starts(hidden, previous_action, episode_starts)
        features = self.extract_features(obs)
        return self.history_encoder.step(features, hidden, previous_action), features

    def encode_history(
        self,
        obs: PyTorchObs,
        state: tuple[th.Tensor, th.Tensor],
        episode_starts: th.Tensor | None,
        actions: th.Tensor | None = None,
    ) -> tuple[th.Tensor, th.Tensor, GRUState]:
        """
        Run the GRU step by step over n sequences of L steps (sb3-contrib's layout: the n * L observations flattened
        sequence-major), resetting the state at episode starts (``HistoryEncoder.step_by_step``).

        :param obs: observations, n * L of them (L = 1: one step of n environments)
        :param state: ``(hidden, previous_action)`` before each sequence
        :param episode_starts: 1 where an observation starts an episode, shape ``(n * L,)`` (None: none does)
        :param actions: the actions taken at the n * L steps (needed for L > 1)
        :return: ``(ais, features, state after the last step)``
        """
        features = self.extract_features(obs)
        ais, next_state = self.history_encoder.step_by_step(features, state, episode_starts, actions)
        return ais, features, next_state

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
        :param features: features of s_t (needed when ``actor_critic_input="ais_and_features"``)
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
    # AIS predictors and target
    # ----------------------------------------------------------------------------------------------------------------
    def predict_reward(self, ais: th.Tensor, encoded_actions: th.Tensor) -> th.Tensor:
        """
        The reward head's output (in standardised units when AISPPO's ``ais_standardize_rewards`` is on).

        :param ais: AIS z_t, shape ``(batch, gru_hidden_size)``
        :param encoded_actions: encoded a_t, shape ``(batch, action_dim)``
        :return: r̂(z_t, a_t), shape ``(batch,)``
        """
        assert self.ais_predictors is not None, "built without AIS predictors (use_ais_loss=False)"
        return self.ais_predictors.reward(ais, encoded_actions)

    def next_state_distribution(self, ais: th.Tensor, encoded_actions: th.Tensor) -> dict[str, th.Tensor]:
        """
        Parameters of P̂(s_{t+1} | z_t, a_t) (``AISPredictors.next_state_distribution``).

        :param ais: AIS z_t, shape ``(batch, gru_hidden_size)``
        :param encoded_actions: encoded a_t, shape ``(batch, action_dim)``
        :return: ``{"mean"}``, ``{"mean", "log_std"}`` or ``{"logits", "means", "log_stds"}``
        """
        assert self.ais_predictors is not None, "built without AIS predictors (use_ais_loss=False)"
        return self.ais_predictors.next_state_distribution(ais, encoded_actions)

    def update_ais_target(self, tau: float) -> None:
        """
        Move the latent target's extractor and GRU towards the online ones (Polyak averaging), after an AIS step;
        nothing for the observation target (its copy stays frozen).

        :param tau: the fraction of the way to move (1: copy)
        """
        if self.next_state_target is not None:
            self.next_state_target.update(self.features_extractor, self.gru, tau)


def _rename_legacy_keys(state_dict: dict[str, Any], prefix: str) -> None:
    """
    Rename, in place, the keys of a policy state dict saved before the policy's parts were modules of their own.

    :param state_dict: the state dict being loaded
    :param prefix: the policy's prefix in it
    """
    for key in list(state_dict):
        if not key.startswith(prefix):
            continue
        local = key[len(prefix) :]
        old = next((old for old in _LEGACY_KEY_PREFIXES if local.startswith(old)), None)
        if old is not None:
            state_dict[prefix + _LEGACY_KEY_PREFIXES[old] + local[len(old) :]] = state_dict.pop(key)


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
