"""
AISPPO's two losses on a minibatch, and the reward standardisation of the AIS loss's reward term.

* PPO's clipped surrogate, value and entropy losses (as SB3's ``PPO.train``), read on the AIS z_t;
* the AIS loss ``λ mean (r̂ - r)² + (1 - λ) mean d(P̂, s_{t+1})²`` (paper, "Algorithmic Details"), d the chosen IPM
  (``sb3_ais.common.ipm.transition_loss``).
"""

from typing import NamedTuple

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.running_mean_std import RunningMeanStd
from torch.nn import functional as F

from sb3_ais.common.buffers import AISRolloutBufferSamples, PPOSamples
from sb3_ais.common.ipm import KERNELS, kernel_bandwidth, transition_loss
from sb3_ais.common.policies import AISActorCriticPolicy


class PPOLosses(NamedTuple):
    """
    PPO's loss of a minibatch and its parts.

    :param loss: ``policy_loss + ent_coef * entropy_loss + vf_coef * value_loss``
    :param policy_loss: the clipped surrogate loss
    :param value_loss: the value loss
    :param entropy_loss: minus the mean entropy
    :param ratio: π(a | z) / π_old(a | z) per step
    :param log_ratio: its log, without gradient
    """

    loss: th.Tensor
    policy_loss: th.Tensor
    value_loss: th.Tensor
    entropy_loss: th.Tensor
    ratio: th.Tensor
    log_ratio: th.Tensor


class AISLosses(NamedTuple):
    """
    The AIS loss of a minibatch and its two terms.

    :param loss: ``λ reward_loss + (1 - λ) transition_loss``
    :param reward_loss: ``mean (r̂ - r)²``
    :param transition_loss: ``mean d(P̂, s_{t+1})²`` (or its surrogate)
    """

    loss: th.Tensor
    reward_loss: th.Tensor
    transition_loss: th.Tensor


class RewardStandardization:
    """
    The reward head's targets in standardised units, ``(r - μ) / σ``, with μ and σ running over every rollout's rewards,
    so that λ weighs the AIS loss's two terms on one scale whatever the rewards' units (``ais_standardize_rewards``).

    :param statistics: the running mean and variance of the rewards (``AISPPO.ais_reward_statistics``, saved with the
        model)
    """

    def __init__(self, statistics: RunningMeanStd):
        self.statistics = statistics

    def update(self, rewards: np.ndarray) -> None:
        """
        :param rewards: a rollout's rewards as the environment gave them, flat
        """
        self.statistics.update(rewards)

    def mean_and_std(self) -> tuple[float, float]:
        """:return: μ and σ (the epsilon keeps a constant reward, CartPole's 1 per step, a target of 0, not 0 / 0)"""
        return float(self.statistics.mean), float(np.sqrt(self.statistics.var + 1e-8))

    def standardize(self, rewards: th.Tensor) -> th.Tensor:
        """
        :param rewards: rewards r
        :return: ``(r - μ) / σ``
        """
        mean, std = self.mean_and_std()
        return (rewards - mean) / std

    def to_reward_units(self, standardized: th.Tensor) -> th.Tensor:
        """
        :param standardized: values in standardised units (the reward head's output)
        :return: ``standardized * σ + μ``
        """
        mean, std = self.mean_and_std()
        return standardized * std + mean


def ppo_losses(
    policy: AISActorCriticPolicy,
    ais: th.Tensor,
    features: th.Tensor,
    samples: PPOSamples,
    clip_range: float,
    clip_range_vf: float | None,
    ent_coef: float,
    vf_coef: float,
    normalize_advantage: bool,
) -> PPOLosses:
    """
    PPO's losses of a minibatch (as ``PPO.train``), with ratio ``ρ = π(a | z) / π_old(a | z)`` and advantages Â:
    ``L = -mean min(ρ Â, clip(ρ, 1 ± ε) Â) + ent_coef * (-mean H) + vf_coef * mean (R - V(z))²``.

    :param policy: the policy (actor and critic on the AIS)
    :param ais: AIS z_t of the minibatch's steps
    :param features: features of s_t of the same steps
    :param samples: the minibatch's PPO fields
    :param clip_range: ε, the policy clipping parameter
    :param clip_range_vf: value clipping parameter (None: no value clipping)
    :param ent_coef: entropy coefficient
    :param vf_coef: value loss coefficient
    :param normalize_advantage: normalise the advantages over the minibatch
    :return: the loss, its parts, the ratio and log ratio
    """
    actions = samples.actions
    if isinstance(policy.action_space, spaces.Discrete):
        actions = actions.long().flatten()
    elif not actions.is_floating_point():
        actions = actions.float()  # MultiBinary actions are stored as integers; Bernoulli wants floats
    values, log_prob, entropy = policy.evaluate_actions_on_ais(ais, actions, features)
    values = values.flatten()
    advantages = samples.advantages
    if normalize_advantage and len(advantages) > 1:
        advantages = (advantages - advantages.mean()) / (advantages.std() + 1e-8)
    log_ratio = log_prob - samples.old_log_prob
    ratio = th.exp(log_ratio)
    policy_loss = -th.min(advantages * ratio, advantages * th.clamp(ratio, 1 - clip_range, 1 + clip_range)).mean()
    if clip_range_vf is not None:
        values = samples.old_values + th.clamp(values - samples.old_values, -clip_range_vf, clip_range_vf)
    value_loss = F.mse_loss(samples.returns, values)
    entropy_loss = -th.mean(-log_prob) if entropy is None else -th.mean(entropy)
    loss = policy_loss + ent_coef * entropy_loss + vf_coef * value_loss
    return PPOLosses(loss, policy_loss, value_loss, entropy_loss, ratio, log_ratio.detach())


def ais_losses(
    policy: AISActorCriticPolicy,
    ais: th.Tensor,
    batch: AISRolloutBufferSamples,
    ais_lambda: float,
    ipm: str,
    bandwidth: float | str,
    n_mmd_samples: int,
    reward_standardization: RewardStandardization | None = None,
) -> AISLosses:
    """
    The AIS loss of a minibatch: ``λ mean (r̂(z_t, a_t) - r_t)² + (1 - λ) mean d(P̂(· | z_t, a_t), s_{t+1})²``, the
    next-state target s_{t+1} as the policy's ``next_state_target`` gives it.

    :param policy: the policy (its predictors and next-state target)
    :param ais: AIS z_t of the minibatch's steps
    :param batch: the minibatch
    :param ais_lambda: λ, the weight of the reward term
    :param ipm: the distance d (``sb3_ais.common.ipm.IPM_NAMES``)
    :param bandwidth: the kernels' bandwidth, or ``"median"`` (of the minibatch's next-state targets)
    :param n_mmd_samples: samples of P̂ per step for the kernel MMD estimates
    :param reward_standardization: predict standardised rewards (None: r as the environment gave it)
    :return: the loss and its two terms
    """
    encoded_actions = policy.action_encoder(batch.actions)
    rewards = batch.ais_rewards if reward_standardization is None else reward_standardization.standardize(batch.ais_rewards)
    reward_loss = F.mse_loss(policy.predict_reward(ais, encoded_actions), rewards)
    next_state = policy.next_state_target(batch.next_observations, ais, encoded_actions)
    # Only the kernel IPMs read a bandwidth: the others skip the median's pairwise distances.
    sigma = kernel_bandwidth(bandwidth, next_state) if ipm in KERNELS else 1.0
    distribution = policy.next_state_distribution(ais, encoded_actions)
    transition = transition_loss(distribution, next_state, ipm, sigma, n_mmd_samples).mean()
    return AISLosses(ais_lambda * reward_loss + (1.0 - ais_lambda) * transition, reward_loss, transition)
