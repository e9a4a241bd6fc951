"""PPO on an approximate-information-state (AIS) history compressor: a GRU trained by the AIS loss (and PPO's, coupled)."""

import inspect
from typing import Any, ClassVar, TypeVar

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.base_class import maybe_make_env
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.running_mean_std import RunningMeanStd
from stable_baselines3.common.type_aliases import GymEnv, MaybeCallback, Schedule
from stable_baselines3.common.utils import FloatSchedule, explained_variance, update_learning_rate
from stable_baselines3.common.vec_env import unwrap_vec_wrapper

from sb3_ais.ais_ppo import losses
from sb3_ais.ais_ppo.checks import (
    AIS_LOSS_PARAMETERS,
    check_constructor_arguments,
    check_minibatches_fit,
    check_model_settings,
    check_observation_space,
    derived_policy_kwargs,
    settings_sequence_length,
)
from sb3_ais.ais_ppo.load_checks import check_load_arguments, check_network_settings
from sb3_ais.ais_ppo.policies import AISGRUPolicy, CnnAISGRUPolicy, MultiInputAISGRUPolicy
from sb3_ais.ais_ppo.recurrent_rollouts import RecurrentRolloutPPO
from sb3_ais.ais_ppo.sequence_passes import START_STATE_MODES, SequenceStartStates
from sb3_ais.ais_ppo.statistics import NonFiniteLossError, TrainStatistics
from sb3_ais.ais_ppo.update import MinibatchLosses, update_mode
from sb3_ais.common.actions import action_encoding_dim, check_action_space
from sb3_ais.common.buffers import AISDictRolloutBuffer, AISRolloutBuffer, AISRolloutBufferSamples, PPOSamples
from sb3_ais.common.policies import AISActorCriticPolicy
from sb3_ais.common.sequences import resolve_sequence_length
from sb3_ais.common.wrappers import VecMultiDiscreteObservation

__all__ = ["AISPPO", "NonFiniteLossError"]

SelfAISPPO = TypeVar("SelfAISPPO", bound="AISPPO")


class AISPPO(RecurrentRolloutPPO):
    """
    PPO on an approximate information state (Patil, Mahajan, Precup: "On learning history based policies for
    controlling Markov decision processes").

    A GRU compresses the history (s_t, a_{t-1}) into the AIS z_t. Reward and next-state predictors on (z_t, a_t)
    train the GRU with the AIS loss ``λ (r̂ - r)² + (1 - λ) d(P̂, s_{t+1})²``: with the AIS detached (the default), by
    the AIS's own Adam at its own (faster) rate; with ``detach_ais=False``, within PPO's step (below). Actor and
    critic on z_t are trained by PPO. Defaults are the paper's table "Hyperparameters" where it has a value and SB3's
    PPO's otherwise (``gae_lambda``, ``vf_coef``, ``max_grad_norm``); its "Episode Length 2048", which its text calls
    the longest episode, is read as the rollout length ``n_steps`` (the paper names no other).

    The paper's GRU-PPO baseline (same GRU, no AIS loss, PPO gradients through the GRU) is
    ``AISPPO(..., use_ais_loss=False)`` or ``sb3_ais.GRUPPO``.

    Two update modes follow from ``policy_kwargs["detach_ais"]`` (default: True with the AIS loss, False without it;
    ``sb3_ais.ais_ppo.update``). Detached (the paper's Algorithm 1): PPO trains the actor and critic on z_t from a
    no-grad GRU pass over the rollout, on minibatches of single steps; the AIS loss trains the GRU on its own
    minibatches of whole sequences. ``detach_ais=False`` (GRU-PPO; with the AIS loss, both losses reach the GRU): one
    GRU pass per minibatch of whole sequences feeds both losses, and the PPO optimiser steps the features extractor and
    GRU on one gradient, of ``L_PPO + ais_coef * L_AIS`` (the AIS optimiser then steps the predictors only). The
    rollout's sequences, their passes and start states are ``sb3_ais.ais_ppo.sequence_passes``'s; the losses
    ``sb3_ais.ais_ppo.losses``'s.

    :param policy: The policy model (``"AISGRUPolicy"``, ``"CnnAISGRUPolicy"``, ``"MultiInputAISGRUPolicy"``)
    :param env: The environment to learn from (if registered in Gym, can be str)
    :param learning_rate: Learning rate of the PPO optimiser, a float or a schedule of the remaining progress: for the
        actor and critic, and with ``detach_ais=False`` (always without the AIS loss, with it only through
        ``policy_kwargs``) also for the features extractor and GRU
    :param n_steps: Steps per environment per update
    :param batch_size: Steps per PPO minibatch. With the AIS detached (the default with the AIS loss) PPO's
        minibatches are single steps, exactly ``batch_size`` of them as in SB3's PPO (the last one smaller where
        ``batch_size`` does not divide ``n_steps * n_envs``). With ``detach_ais=False`` they hold whole sequences, so
        sizes vary by up to ``sequence_length - 1`` (more with ``sequence_length="episode"``). Also the AIS
        minibatches' size unless ``ais_batch_size`` is given
    :param n_epochs: Passes over the rollout per update
    :param gamma: Discount factor
    :param gae_lambda: GAE λ
    :param clip_range: PPO clipping parameter (float or schedule)
    :param clip_range_vf: Value clipping parameter (None: no value clipping)
    :param normalize_advantage: Normalise the advantages per minibatch
    :param ent_coef: Entropy coefficient
    :param vf_coef: Value loss coefficient
    :param max_grad_norm: Gradient clipping norm of the PPO optimiser's parameters: the actor and critic, and with
        ``detach_ais=False`` (always without the AIS loss, with it only through ``policy_kwargs``) also the features
        extractor and GRU
    :param use_sde: Use generalised State Dependent Exploration
    :param sde_sample_freq: gSDE noise resampling frequency (-1: only at rollout start)
    :param target_kl: Stop the update epochs early when the approximate KL exceeds 1.5 x target_kl
    :param ais_learning_rate: Learning rate of the AIS optimiser, float or schedule: of the features extractor, GRU
        and predictors with the AIS detached; of the predictors alone with ``detach_ais=False``
    :param ais_coef: With ``detach_ais=False``, the AIS loss's weight in the one gradient the PPO optimiser steps for
        the features extractor and GRU, ``L_PPO + ais_coef * L_AIS`` (clipped with PPO's parameters at
        ``max_grad_norm``; None: 1.0; 0: GRU-PPO's update exactly). Refused with the AIS detached, where the AIS
        optimiser alone trains the GRU
    :param ais_max_grad_norm: Gradient clipping norm of the AIS optimiser's parameters (None: no clipping, as the
        paper)
    :param ais_batch_size: Steps per AIS minibatch (whole sequences; None: ``batch_size``, resolved where it is read,
        ``resolved_ais_batch_size``, so that a ``load`` that changes ``batch_size`` moves it). With the AIS detached
        from PPO (the default), the AIS and PPO updates run on their own minibatches: PPO's are single steps drawn
        like SB3's PPO, reading z_t recomputed by the current GRU without gradient at the start of every epoch. With
        ``detach_ais=False`` one minibatch feeds both losses: leave it at ``batch_size``
    :param ais_n_epochs: Passes of the AIS update over the rollout (None: ``n_epochs``, resolved where it is read,
        ``resolved_ais_n_epochs``; with ``detach_ais=False`` leave it at ``n_epochs``)
    :param sequence_start_states: Hidden state at the start of a training sequence that begins mid-episode (the AIS
        minibatches' sequences with the AIS detached, every minibatch's with ``detach_ais=False``). With the AIS
        detached, one no-grad GRU pass over the rollout at the start of every epoch recomputes z_t for PPO and, except
        for ``"stored"``, replaces the start states; with ``detach_ais=False`` PPO reads z_t from each minibatch's own
        pass, and the no-grad pass runs at the start of every epoch but the first, only to replace the start states
        (not at all for ``"stored"``). ``"chained"`` runs over the training sequences in parallel, each from
        its current start state, and hands each sequence's last state to the next sequence of its episode (states
        trail the current GRU by at most the epochs since the rollout; GRU depth ``sequence_length``); ``"exact"``
        runs over whole episode segments (the states the current GRU produces, as the paper's training from the
        trajectory start; GRU depth up to ``n_steps``, much slower on a CPU); ``"stored"`` keeps the states of the
        rollout for all epochs (sb3-contrib's RecurrentPPO; they go stale as the GRU trains: by the AIS optimiser
        with the AIS detached, by PPO's with ``detach_ais=False``)
    :param ais_lambda: λ in [0, 1], the weight of the reward loss in the AIS loss
    :param ais_ipm: Distance d between P̂ and the next state: ``"mmd_energy"`` (paper's default), ``"mmd_gaussian"``,
        ``"mmd_laplace"``, ``"kl_gaussian"`` or ``"kl_mixture"`` (KL surrogate of the Wasserstein distance)
    :param ais_kernel_bandwidth: Bandwidth of the Gaussian and Laplace kernels: a float, or ``"median"`` (the
        median distance between the minibatch's next-state targets, recomputed for every minibatch)
    :param ais_mmd_samples: Samples of P̂ per step for the Gaussian and Laplace MMD estimates (>= 2)
    :param ais_mixture_components: Number of Gaussians of P̂ for ``"kl_mixture"``
    :param ais_next_state_target: What P̂ predicts: ``"observation"`` (the next observation, the paper's AIS) or
        ``"latent"`` (the next AIS, one step of a copy of the extractor and GRU that follows them slowly from the online
        z_t, so only that step lags: ``LatentTarget``; a self-predictive AIS, Subramanian et al. 2022, Ni et al. 2024;
        for images it replaces the frozen random extractor copy)
    :param ais_target_tau: Polyak rate of the latent target after every AIS step (1: the online GRU itself,
        without gradient)
    :param ais_standardize_rewards: The reward head predicts (r - μ) / σ, μ and σ running over every rollout's
        rewards, so that λ weighs the two terms of the AIS loss on one scale whatever the rewards' units (POPGym's
        per-step rewards are ±1 / episode length: as they are, the reward term is about 0.3% of the AIS loss at λ 0.7 and the
        GRU learns only what predicts the next observation). False: the paper's loss on r as the env gives it
    :param use_ais_loss: Train the GRU with the AIS loss. False gives the GRU-PPO baseline: PPO's gradients reach
        the GRU (``detach_ais`` defaults to False then, and ``policy_kwargs["detach_ais"]=True`` is refused: it would
        leave the GRU untrained)
    :param sequence_length: Longest training sequence (truncated backpropagation through time); sequences also
        end at episode starts. ``"episode"``: no cut but at episode starts and rollout ends (up to ``n_steps`` steps; a
        minibatch then holds at least one whole sequence, so more than ``batch_size`` steps where one is longer).
        None: 32, or the size of the minibatches of sequences if that is smaller (resolved where it is read,
        ``resolved_sequence_length``)
    :param taped_gru_gradients: How the GRU's weight gradients are computed. True: by one hand-written backward
        recurrence over a pass kept without an autograd graph (``sb3_ais.common.gru_gradients``; the same gradients as
        autograd's, in less time on small shapes), wherever
        it applies (autograd otherwise: a features extractor with weights). False: by autograd (one backward pass per
        loss), kept for comparison and the tests
    :param stats_window_size: Window size for the rollout logging
    :param tensorboard_log: The log location for tensorboard (if None, no logging)
    :param policy_kwargs: Additional arguments for the policy (e.g. ``gru_hidden_size``, ``detach_ais``)
    :param verbose: Verbosity level: 0 none, 1 info, 2 debug
    :param seed: Seed for the pseudo random generators
    :param device: Device (cpu, cuda, ...)
    :param _init_setup_model: Whether or not to build the network at the creation of the instance
    """

    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {
        "AISGRUPolicy": AISGRUPolicy,
        "CnnAISGRUPolicy": CnnAISGRUPolicy,
        "MultiInputAISGRUPolicy": MultiInputAISGRUPolicy,
    }
    policy: AISActorCriticPolicy
    rollout_buffer: AISRolloutBuffer | AISDictRolloutBuffer  # type: ignore[assignment]

    def __init__(
        self,
        policy: str | type[AISActorCriticPolicy],
        env: GymEnv | str,
        learning_rate: float | Schedule = 3.5e-4,
        n_steps: int = 2048,
        batch_size: int = 512,
        n_epochs: int = 12,
        gamma: float = 0.99,
        gae_lambda: float = 0.95,
        clip_range: float | Schedule = 0.2,
        clip_range_vf: float | Schedule | None = None,
        normalize_advantage: bool = True,
        ent_coef: float = 0.0,
        vf_coef: float = 0.5,
        max_grad_norm: float = 0.5,
        use_sde: bool = False,
        sde_sample_freq: int = -1,
        target_kl: float | None = None,
        ais_learning_rate: float | Schedule = 1.5e-3,
        ais_coef: float | None = None,
        ais_max_grad_norm: float | None = None,
        ais_batch_size: int | None = None,
        ais_n_epochs: int | None = None,
        sequence_start_states: str = "chained",
        ais_lambda: float = 0.3,
        ais_ipm: str = "mmd_energy",
        ais_kernel_bandwidth: float | str = "median",
        ais_mmd_samples: int = 8,
        ais_mixture_components: int = 5,
        ais_next_state_target: str = "observation",
        ais_target_tau: float = 0.005,
        ais_standardize_rewards: bool = False,
        use_ais_loss: bool = True,
        sequence_length: int | str | None = None,
        taped_gru_gradients: bool = True,
        stats_window_size: int = 100,
        tensorboard_log: str | None = None,
        policy_kwargs: dict[str, Any] | None = None,
        verbose: int = 0,
        seed: int | None = None,
        device: th.device | str = "auto",
        _init_setup_model: bool = True,
    ):
        # Checks that need no environment come first, so a wrong value fails before any env is built.
        policy_class = self._get_policy_from_name(policy) if isinstance(policy, str) else policy
        checked = check_constructor_arguments(locals(), _AIS_DEFAULTS, policy_class)
        learning_rate, ais_learning_rate, clip_range, clip_range_vf, ais_coef, policy_kwargs = checked

        # Made here (as BaseAlgorithm would) so that an unsupported action space is a ValueError, not an assert.
        env = maybe_make_env(env, verbose)
        if env is not None:
            check_action_space(env.action_space)

        self.ais_learning_rate = ais_learning_rate
        self.ais_coef = ais_coef
        self.ais_max_grad_norm = ais_max_grad_norm
        # None kept (and saved) as given: the defaults follow batch_size and n_epochs where they are read (resolved_*).
        self.ais_batch_size = ais_batch_size
        self.ais_n_epochs = ais_n_epochs
        self.sequence_start_states = sequence_start_states
        self.ais_lambda = ais_lambda
        self.ais_ipm = ais_ipm
        self.ais_kernel_bandwidth = ais_kernel_bandwidth
        self.ais_mmd_samples = ais_mmd_samples
        self.ais_mixture_components = ais_mixture_components
        self.ais_next_state_target = ais_next_state_target
        self.ais_target_tau = ais_target_tau
        self.ais_standardize_rewards = ais_standardize_rewards
        # Rewards of every rollout so far (only read with ais_standardize_rewards; saved with the model).
        self.ais_reward_statistics = RunningMeanStd(shape=())
        self.use_ais_loss = use_ais_loss
        self.sequence_length = sequence_length
        self.taped_gru_gradients = taped_gru_gradients
        self._last_gru_state: tuple[th.Tensor, th.Tensor] | None = None

        super().__init__(
            policy,
            env,
            learning_rate=learning_rate,
            n_steps=n_steps,
            batch_size=batch_size,
            n_epochs=n_epochs,
            gamma=gamma,
            gae_lambda=gae_lambda,
            clip_range=clip_range,
            clip_range_vf=clip_range_vf,
            normalize_advantage=normalize_advantage,
            ent_coef=ent_coef,
            vf_coef=vf_coef,
            max_grad_norm=max_grad_norm,
            use_sde=use_sde,
            sde_sample_freq=sde_sample_freq,
            target_kl=target_kl,
            stats_window_size=stats_window_size,
            tensorboard_log=tensorboard_log,
            policy_kwargs=policy_kwargs,
            verbose=verbose,
            seed=seed,
            device=device,
            _init_setup_model=False,
        )
        # The Tuple space a Tuple-observation env had before _wrap_env made it MultiDiscrete (predict takes both).
        tuple_wrapper = None if self.env is None else unwrap_vec_wrapper(self.env, VecMultiDiscreteObservation)
        self.tuple_observation_space = None if tuple_wrapper is None else tuple_wrapper.tuple_space
        if self.env is not None:
            given = self.tuple_observation_space or self.observation_space  # the env's own space, as the user knows it
            check_observation_space(self.observation_space, self.policy_class, given, type(self).__name__)
            check_minibatches_fit(batch_size, self.resolved_ais_batch_size, self.n_steps, self.n_envs)
        if _init_setup_model:
            self._setup_model()

    @property
    def resolved_ais_batch_size(self) -> int:
        """Steps per AIS minibatch: ``ais_batch_size``, or ``batch_size`` where it is None."""
        return self.batch_size if self.ais_batch_size is None else self.ais_batch_size

    @property
    def resolved_ais_n_epochs(self) -> int:
        """Passes of the AIS update over the rollout: ``ais_n_epochs``, or ``n_epochs`` where it is None."""
        return self.n_epochs if self.ais_n_epochs is None else self.ais_n_epochs

    @property
    def resolved_sequence_length(self) -> int | str:
        """``sequence_length``, or where it is None its default (``checks.settings_sequence_length``)."""
        return settings_sequence_length(vars(self))

    @property
    def training_sequence_length(self) -> int:
        """The longest training sequence in steps (``n_steps`` for ``sequence_length="episode"``)."""
        return resolve_sequence_length(self.resolved_sequence_length, self.n_steps)

    def _get_policy_from_name(self, policy_name: str) -> type[BasePolicy]:
        # SB3's error names no alternative, and an SB3 user tries "MlpPolicy" first.
        if policy_name not in self.policy_aliases:
            raise ValueError(
                f"Policy {policy_name!r} unknown to {type(self).__name__}: use one of {list(self.policy_aliases)} (the "
                "recurrent AIS policies, for vector, image and Dict observations)"
            )
        return self.policy_aliases[policy_name]

    def _setup_model(self) -> None:
        # Checked again here: SB3's load() sets its keyword arguments (and custom_objects) on the model without the
        # constructor, and a value that is wrong there must fail as it does in the constructor (and convert as there).
        vars(self).update(check_model_settings(vars(self)))
        check_network_settings(vars(self))  # a loaded model's settings against the network its weights fit
        # The policy's predictor shapes and the buffer's extra fields follow from the algorithm's parameters.
        self.policy_kwargs = derived_policy_kwargs(vars(self))
        is_dict = isinstance(self.observation_space, spaces.Dict)
        self.rollout_buffer_class = AISDictRolloutBuffer if is_dict else AISRolloutBuffer
        self.rollout_buffer_kwargs = dict(
            hidden_size=self.policy_kwargs.get("gru_hidden_size", 256),
            encoded_action_dim=action_encoding_dim(self.action_space),
        )
        super()._setup_model()
        # SB3 builds the buffer before the policy: z_t's size is the built policy's (its class may default to another).
        if self.rollout_buffer.hidden_size != self.policy.gru_hidden_size:
            self.rollout_buffer_kwargs["hidden_size"] = self.policy.gru_hidden_size
            self.rollout_buffer.resize_hidden(self.policy.gru_hidden_size)
        self.ais_lr_schedule = FloatSchedule(self.ais_learning_rate)
        if self.policy.ais_optimizer is not None:
            update_learning_rate(self.policy.ais_optimizer, self.ais_lr_schedule(1.0))
        self._last_gru_state = None

    def _check_load_arguments(self, arguments: dict[str, Any]) -> None:
        # An AIS-loss parameter given to load that nothing reads fails as in the constructor.
        check_load_arguments(arguments, vars(self), _AIS_DEFAULTS)

    @property
    def sequence_start_mode(self) -> SequenceStartStates:
        """Where sequences that start mid-episode take their state from (``sequence_start_states``'s mode)."""
        return START_STATE_MODES[self.sequence_start_states]

    @property
    def reward_standardization(self) -> losses.RewardStandardization | None:
        """The reward standardisation of the AIS loss (None without ``ais_standardize_rewards``)."""
        return losses.RewardStandardization(self.ais_reward_statistics) if self.ais_standardize_rewards else None

    def encode_rollout(self) -> tuple[th.Tensor, th.Tensor]:
        """
        z_t and features(s_t) of every rollout step with the current GRU, without gradient (flat, env-major order),
        and the sequence-start states refreshed as ``sequence_start_states`` asks (``SequenceStartStates``).

        :return: ``(ais, features)``, shapes ``(n_steps * n_envs, gru_hidden_size)`` and ``(.., features_dim)``
        """
        return self.sequence_start_mode.encode_rollout(self.policy, self.rollout_buffer, self.training_sequence_length)

    def ppo_losses(
        self, ais: th.Tensor, features: th.Tensor, batch: PPOSamples, clip_range: float, clip_range_vf: float | None
    ) -> losses.PPOLosses:
        """
        PPO's losses of a minibatch on the AIS, with this model's coefficients (``losses.ppo_losses``).

        :param ais: AIS z_t of the minibatch's steps
        :param features: features of s_t of the same steps
        :param batch: the minibatch's PPO fields
        :param clip_range: policy clipping parameter
        :param clip_range_vf: value clipping parameter (None: no value clipping)
        :return: ``(loss, policy_loss, value_loss, entropy_loss, ratio, log_ratio)``
        """
        coefficients = (self.ent_coef, self.vf_coef, self.normalize_advantage)
        return losses.ppo_losses(self.policy, ais, features, batch, clip_range, clip_range_vf, *coefficients)  # type: ignore[arg-type]

    def ais_losses(self, ais: th.Tensor, batch: AISRolloutBufferSamples) -> losses.AISLosses:
        """
        The AIS loss of a minibatch, ``λ mean (r̂ - r)² + (1 - λ) mean d(P̂, s_{t+1})²``, with this model's settings
        (``losses.ais_losses``).

        :param ais: AIS z_t of the minibatch's steps
        :param batch: the minibatch
        :return: ``(ais_loss, reward_loss, transition_loss)``
        """
        settings = (self.ais_lambda, self.ais_ipm, self.ais_kernel_bandwidth, self.ais_mmd_samples)
        return losses.ais_losses(self.policy, ais, batch, *settings, self.reward_standardization)

    def predicted_rewards(self, ais: th.Tensor, encoded_actions: th.Tensor) -> th.Tensor:
        """
        r̂(z_t, a_t) in the units of the rewards the model trained on (the reward head's output, turned back from
        standardised units with ``ais_standardize_rewards``).

        :param ais: AIS z_t, shape ``(batch, gru_hidden_size)``
        :param encoded_actions: a_t as the policy encodes actions (``policy.action_encoder``)
        :return: predicted rewards, shape ``(batch,)``
        """
        predicted = self.policy.predict_reward(ais, encoded_actions)
        standardization = self.reward_standardization
        return predicted if standardization is None else standardization.to_reward_units(predicted)

    def train(self) -> None:
        """Update the AIS generator and the actor-critic with the current rollout buffer."""
        self.policy.set_training_mode(True)
        self._update_learning_rate(self.policy.optimizer)
        if self.policy.ais_optimizer is not None:
            ais_learning_rate = self.ais_lr_schedule(self._current_progress_remaining)
            update_learning_rate(self.policy.ais_optimizer, ais_learning_rate)
            self.logger.record("train/ais_learning_rate", ais_learning_rate)
        clip_range = self.clip_range(self._current_progress_remaining)  # type: ignore[operator]
        clip_range_vf = None if self.clip_range_vf is None else self.clip_range_vf(self._current_progress_remaining)  # type: ignore[operator]
        # Drawn from NumPy's global generator, so set_random_seed() makes the minibatch order reproducible.
        rng = np.random.default_rng(np.random.randint(2**31))
        standardization = self.reward_standardization
        if self.use_ais_loss and standardization is not None:
            standardization.update(self.rollout_buffer.ais_rewards.reshape(-1))
        self.rollout_buffer.prepare_sequences(self.training_sequence_length)
        statistics = TrainStatistics(self.device, self._n_updates)
        minibatch_losses = MinibatchLosses(self, statistics, clip_range, clip_range_vf)
        mode = update_mode(self.policy.detach_ais)

        ppo_running = True
        # Only a detached AIS has epochs of its own (the coupled one trains in PPO's minibatches, and stops with them).
        ais_epochs = self.resolved_ais_n_epochs if self.use_ais_loss and self.policy.detach_ais else 0
        for epoch in range(max(self.n_epochs, ais_epochs)):
            # target_kl stops PPO's epochs; a detached AIS goes on with its own.
            train_ppo = ppo_running and epoch < self.n_epochs
            ppo_running = mode.run_epoch(self, minibatch_losses, rng, epoch, train_ppo, epoch < ais_epochs)
            statistics.end_epoch()
            self._n_updates += 1
            if not ppo_running and epoch + 1 >= ais_epochs:
                break
        explained_var = explained_variance(self.rollout_buffer.values.flatten(), self.rollout_buffer.returns.flatten())
        std = th.exp(self.policy.log_std).mean().item() if hasattr(self.policy, "log_std") else None
        statistics.record(
            self.logger, self._n_updates, explained_var, clip_range, clip_range_vf, self.use_ais_loss,
            self.policy.ais_optimizer is not None, std,
        )  # fmt: skip

    def learn(  # type: ignore[override]
        self: SelfAISPPO,
        total_timesteps: int,
        callback: MaybeCallback = None,
        log_interval: int = 1,
        tb_log_name: str = "AISPPO",
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ) -> SelfAISPPO:
        """
        Train the model (as ``PPO.learn``; only the default TensorBoard run name differs).

        :param total_timesteps: Total number of environment steps to train on
        :param callback: Callback(s) called at every step
        :param log_interval: Log every ``log_interval`` updates
        :param tb_log_name: Name of the TensorBoard run
        :param reset_num_timesteps: Whether or not to reset the current timestep number (used in logging)
        :param progress_bar: Display a progress bar using tqdm and rich
        :return: the trained model
        :raises ValueError: if a minibatch is larger than a rollout (a model loaded with fewer envs than it trained on)
        """
        # Here, not in load(): a model loaded with one env to be evaluated needs no minibatches of its rollout.
        own_ais_minibatches = self.use_ais_loss and self.policy.detach_ais  # the coupled update reads batch_size alone
        ais_batch_size = self.resolved_ais_batch_size if own_ais_minibatches else self.batch_size
        check_minibatches_fit(self.batch_size, ais_batch_size, self.n_steps, self.n_envs)
        return super().learn(
            total_timesteps=total_timesteps,
            callback=callback,
            log_interval=log_interval,
            tb_log_name=tb_log_name,
            reset_num_timesteps=reset_num_timesteps,
            progress_bar=progress_bar,
        )


# The defaults of the AIS loss's parameters: a value other than these was given (check_parameters_are_read).
_AIS_DEFAULTS = {name: inspect.signature(AISPPO.__init__).parameters[name].default for name in AIS_LOSS_PARAMETERS}
