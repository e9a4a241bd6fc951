"""
The two ways an epoch of AISPPO's update trains the GRU, chosen once per update from the policy's ``detach_ais``
(``update_mode``):

* ``DetachedUpdate`` (the paper's Algorithm 1): PPO steps the actor and critic on minibatches of single steps, reading
  z_t from one no-grad GRU pass over the rollout; the AIS loss steps the features extractor, GRU and predictors on its
  own minibatches of whole sequences with its own optimiser.
* ``CoupledUpdate`` (``detach_ais=False``; GRU-PPO without the AIS loss): one GRU pass per minibatch of whole sequences
  feeds both losses, and ``CoupledUpdate.step`` takes one step of PPO's optimiser (actor, critic, features extractor
  and GRU; PPO's rate, its parameters clipped as one group) on the gradient of ``L_PPO + ais_coef * L_AIS``, and one of
  the AIS optimiser (the predictors, which only the AIS loss trains) on ``L_AIS`` at the AIS's rate. ``ais_coef`` 0 is
  GRU-PPO's update exactly. Once target_kl stops PPO the update ends, as GRU-PPO's does.
"""

from typing import Protocol

import numpy as np
import torch as th

from sb3_ais.ais_ppo import sequence_passes
from sb3_ais.ais_ppo.sequence_passes import SequenceStartStates
from sb3_ais.ais_ppo.statistics import TrainStatistics
from sb3_ais.common.buffers import AISDictRolloutBuffer, AISRolloutBuffer, AISRolloutBufferSamples, PPOSamples
from sb3_ais.common.gru_gradients import TapedGRUPass
from sb3_ais.common.optimizer_steps import OptimizerStep, backward_and_step, step_on_own_losses
from sb3_ais.common.policies import AISActorCriticPolicy


class UpdateHost(Protocol):
    """What an update mode reads from the algorithm (``AISPPO`` has all of it)."""

    policy: AISActorCriticPolicy
    rollout_buffer: AISRolloutBuffer | AISDictRolloutBuffer
    device: th.device
    batch_size: int
    target_kl: float | None
    max_grad_norm: float
    ais_max_grad_norm: float | None
    ais_target_tau: float
    taped_gru_gradients: bool
    use_ais_loss: bool
    ais_coef: float | None
    verbose: int

    @property
    def resolved_ais_batch_size(self) -> int:
        """
        :return: steps per AIS minibatch (``ais_batch_size``, or ``batch_size`` where it is None)
        """

    @property
    def training_sequence_length(self) -> int:
        """
        :return: the longest training sequence in steps
        """

    @property
    def sequence_start_mode(self) -> SequenceStartStates:
        """
        :return: where sequences that start mid-episode take their state from
        """

    def encode_rollout(self) -> tuple[th.Tensor, th.Tensor]:
        """
        z_t and features of every rollout step, without gradient; refreshes the start states.

        :return: ``(ais, features)``, one row per rollout step (flat, env-major)
        """

    def ppo_losses(
        self, ais: th.Tensor, features: th.Tensor, samples: PPOSamples, clip_range: float, clip_range_vf: float | None
    ) -> tuple[th.Tensor, ...]:
        """
        :param ais: z_t of the minibatch's steps
        :param features: features of s_t of the same steps
        :param samples: the minibatch's PPO fields
        :param clip_range: policy clipping parameter
        :param clip_range_vf: value clipping parameter (None: no value clipping)
        :return: PPO's ``(loss, policy_loss, value_loss, entropy_loss, ratio, log_ratio)`` of the minibatch
        """

    def ais_losses(self, ais: th.Tensor, batch: AISRolloutBufferSamples) -> tuple[th.Tensor, th.Tensor, th.Tensor]:
        """
        :param ais: z_t of the minibatch's steps
        :param batch: the minibatch
        :return: the AIS loss ``(loss, reward_loss, transition_loss)`` of the minibatch
        """


class MinibatchLosses:
    """
    One update's minibatch losses (the model's ``ppo_losses`` and ``ais_losses``), with their statistics recorded and
    their values checked, and PPO's early stop at ``target_kl``.

    :param model: the algorithm
    :param statistics: the update's statistics
    :param clip_range: the update's policy clipping parameter
    :param clip_range_vf: its value clipping parameter (None: no value clipping)
    """

    def __init__(self, model: UpdateHost, statistics: TrainStatistics, clip_range: float, clip_range_vf: float | None):
        self.model, self.statistics = model, statistics
        self.clip_range, self.clip_range_vf = clip_range, clip_range_vf

    def ppo(self, ais: th.Tensor, features: th.Tensor, samples: PPOSamples) -> tuple[th.Tensor, bool]:
        """
        :param ais: z_t of the minibatch's steps
        :param features: features of s_t of the same steps
        :param samples: the minibatch's PPO fields
        :return: PPO's loss, and whether target_kl stops PPO's epochs here (before this minibatch's step)
        """
        loss, policy_loss, value_loss, entropy_loss, ratio, log_ratio = self.model.ppo_losses(
            ais, features, samples, self.clip_range, self.clip_range_vf
        )
        self.statistics.add_loss("PPO", loss.detach(), {"policy": policy_loss.detach(), "value": value_loss.detach()})
        with th.no_grad():
            approx_kl_div = th.mean((th.exp(log_ratio) - 1) - log_ratio)
            self.statistics.add("pg", policy_loss.detach())
            self.statistics.add("value", value_loss.detach())
            self.statistics.add("entropy", entropy_loss.detach())
            self.statistics.add("clip", th.mean((th.abs(ratio - 1) > self.clip_range).float()))
            self.statistics.add("kl", approx_kl_div)
        target_kl = self.model.target_kl
        if target_kl is None:
            return loss, False
        stop = float(approx_kl_div) > 1.5 * target_kl  # the one sync target_kl needs
        if stop and self.model.verbose >= 1:
            print(f"Early stopping due to reaching max kl: {float(approx_kl_div):.2f}")
        return loss, stop

    def ais(self, ais: th.Tensor, batch: AISRolloutBufferSamples) -> th.Tensor:
        """
        :param ais: z_t of the minibatch's steps
        :param batch: the minibatch
        :return: the AIS loss
        """
        ais_loss, reward_loss, transition_loss = self.model.ais_losses(ais, batch)
        parts = {"reward": reward_loss.detach(), "transition": transition_loss.detach()}
        self.statistics.add_loss("AIS", ais_loss.detach(), parts)
        self.statistics.add("ais", ais_loss.detach())
        self.statistics.add("ais_reward", parts["reward"])
        self.statistics.add("ais_transition", parts["transition"])
        return ais_loss


class UpdateMode:
    """How one epoch of an update trains the actor-critic, the GRU and the AIS predictors."""

    def run_epoch(
        self,
        model: UpdateHost,
        losses: MinibatchLosses,
        rng: np.random.Generator,
        epoch: int,
        train_ppo: bool,
        train_ais: bool,
    ) -> bool:
        """
        :param model: the algorithm
        :param losses: the update's minibatch losses
        :param rng: random generator of the minibatch order
        :param epoch: the epoch's number in the update (the sequence-start states are fresh at epoch 0)
        :param train_ppo: False once target_kl has stopped PPO, or after PPO's ``n_epochs``
        :param train_ais: False after the AIS's ``ais_n_epochs``
        :return: False if target_kl stopped PPO (now or in an earlier epoch)
        """
        raise NotImplementedError


class DetachedUpdate(UpdateMode):
    """The AIS detached from PPO (the paper's Algorithm 1): PPO and the AIS on their own minibatches and optimisers."""

    def run_epoch(
        self,
        model: UpdateHost,
        losses: MinibatchLosses,
        rng: np.random.Generator,
        epoch: int,
        train_ppo: bool,
        train_ais: bool,
    ) -> bool:
        """
        PPO's step minibatches read z_t from one no-grad pass over the rollout (which also refreshes the
        sequence-start states); the AIS trains on its own sequence minibatches.

        :param model: the algorithm
        :param losses: the update's minibatch losses
        :param rng: random generator of the minibatch order
        :param epoch: the epoch's number in the update (unused here: the no-grad pass refreshes the states every epoch)
        :param train_ppo: False once target_kl has stopped PPO, or after PPO's ``n_epochs``
        :param train_ais: False after the AIS's ``ais_n_epochs``
        :return: False if target_kl stopped PPO (now or in an earlier epoch)
        """
        # Starts from train_ppo: once target_kl has stopped PPO it stays stopped for the rest of the update.
        buffer, policy, ppo_running = model.rollout_buffer, model.policy, train_ppo
        if train_ppo or (train_ais and model.sequence_start_mode.refreshes):
            rollout_ais, rollout_features = model.encode_rollout()
        if train_ppo:
            for indices in buffer.step_minibatches(model.batch_size, rng):
                index_tensor = th.as_tensor(indices, device=model.device)
                samples = buffer.step_samples(indices)
                loss, stop = losses.ppo(rollout_ais[index_tensor], rollout_features[index_tensor], samples)
                if stop:
                    ppo_running = False
                    break
                norm = backward_and_step(OptimizerStep(loss, policy.optimizer, model.max_grad_norm))
                losses.statistics.add("grad_norm", norm)
                losses.statistics.last_loss = loss.detach()
        if train_ais:
            assert policy.ais_optimizer is not None
            for batch in buffer.sequence_minibatches(model.resolved_ais_batch_size, model.training_sequence_length, rng):
                ais, _, taped_pass = sequence_passes.encode_sequence_batch(policy, batch, taped=model.taped_gru_gradients)
                step = OptimizerStep(losses.ais(ais, batch), policy.ais_optimizer, model.ais_max_grad_norm)
                (norm,) = step_on_own_losses([step], policy.gru, taped_pass)
                losses.statistics.add("ais_grad_norm", norm)
                policy.update_ais_target(model.ais_target_tau)
        return ppo_running


class CoupledUpdate(UpdateMode):
    """PPO's gradients into the GRU (``detach_ais=False``, GRU-PPO): one GRU pass per minibatch feeds both losses."""

    def run_epoch(
        self,
        model: UpdateHost,
        losses: MinibatchLosses,
        rng: np.random.Generator,
        epoch: int,
        train_ppo: bool,
        train_ais: bool,
    ) -> bool:
        """
        Each minibatch of whole sequences: one GRU pass, PPO's loss and the AIS loss on it, and ``step``; the epochs
        are PPO's, and target_kl's stop ends them (the GRU's step is PPO's step).

        :param model: the algorithm
        :param losses: the update's minibatch losses
        :param rng: random generator of the minibatch order
        :param epoch: the epoch's number in the update (the sequence-start states are fresh at epoch 0, refreshed after)
        :param train_ppo: False once target_kl has stopped PPO, or after PPO's ``n_epochs``
        :param train_ais: unused: the AIS trains in PPO's minibatches, for PPO's epochs
        :return: False if target_kl stopped PPO (now or in an earlier epoch)
        """
        if not train_ppo:
            return False
        if epoch > 0 and model.sequence_start_mode.refreshes:
            model.encode_rollout()  # only to refresh the start states: PPO reads z_t from each minibatch's own pass
        buffer, length = model.rollout_buffer, model.training_sequence_length
        for batch in buffer.sequence_minibatches(model.batch_size, length, rng):
            # Through the module, so that benchmarks/throughput.py can time the passes.
            ais, features, taped_pass = sequence_passes.encode_sequence_batch(
                model.policy, batch, taped=model.taped_gru_gradients
            )
            ppo_loss, stop = losses.ppo(ais, features, batch)
            if stop:
                return False
            ais_loss = losses.ais(ais, batch) if model.use_ais_loss else None
            self.step(model, losses.statistics, ppo_loss, ais_loss, taped_pass)
        return True

    @staticmethod
    def step(
        model: UpdateHost,
        statistics: TrainStatistics,
        ppo_loss: th.Tensor,
        ais_loss: th.Tensor | None,
        taped_pass: TapedGRUPass | None,
    ) -> None:
        """
        Where the coupled mode's gradients reach the GRU: PPO's optimiser steps its parameters (actor, critic, features
        extractor, GRU) on one gradient, of ``L_PPO + ais_coef * L_AIS``, clipped as one group at ``max_grad_norm``;
        the AIS optimiser steps the predictors on ``L_AIS``. Both gradients are taken before either step; with a taped
        pass one backward recurrence gives the GRU's.

        :param model: the algorithm
        :param statistics: the update's statistics (the gradient norms, PPO's last loss)
        :param ppo_loss: the minibatch's PPO loss
        :param ais_loss: the minibatch's AIS loss (None: GRU-PPO, no AIS loss)
        :param taped_pass: the minibatch's GRU pass if it was taped
        """
        policy = model.policy
        if ais_loss is None or policy.ais_optimizer is None:
            steps, names = [OptimizerStep(ppo_loss, policy.optimizer, model.max_grad_norm)], ["grad_norm"]
        else:
            ais_coef = 1.0 if model.ais_coef is None else model.ais_coef
            steps = [
                OptimizerStep(ppo_loss + ais_coef * ais_loss, policy.optimizer, model.max_grad_norm),
                OptimizerStep(ais_loss, policy.ais_optimizer, model.ais_max_grad_norm),
            ]
            names = ["grad_norm", "ais_grad_norm"]
        for name, norm in zip(names, step_on_own_losses(steps, policy.gru, taped_pass)):
            statistics.add(name, norm)
        if ais_loss is not None:
            policy.update_ais_target(model.ais_target_tau)
        statistics.last_loss = ppo_loss.detach()


def update_mode(detach_ais: bool) -> UpdateMode:
    """
    :param detach_ais: the policy's ``detach_ais``
    :return: the update mode it asks for
    """
    return DetachedUpdate() if detach_ais else CoupledUpdate()
