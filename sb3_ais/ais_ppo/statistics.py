"""What one update of AISPPO collects for the logger (``train/...``), and the check that its losses stay finite."""

import numpy as np
import torch as th
from stable_baselines3.common.logger import Logger

# Per-minibatch values an update collects: losses, PPO's statistics, the optimisers' gradient norms.
STATISTICS = (
    *("entropy", "pg", "value", "kl", "clip", "grad_norm"),
    *("ais", "ais_reward", "ais_transition", "ais_grad_norm"),
)


class NonFiniteLossError(RuntimeError):
    """Raised when the PPO or the AIS loss becomes NaN or infinite during training."""


class TrainStatistics:
    """
    One update's per-minibatch statistics, kept as tensors until the update ends (no host sync per minibatch), and its
    losses' finiteness check.

    On an accelerator the losses are checked once per epoch (``end_epoch``): one host sync instead of one per
    minibatch; a non-finite loss has then been stepped and the error may come from the next operation that reads the
    corrupted parameters. On the CPU the check is free and runs at every minibatch, before the step.

    :param device: the model's device
    :param first_update: the model's update count when this update starts (for the error message)
    """

    def __init__(self, device: th.device, first_update: int):
        self.values: dict[str, list[th.Tensor]] = {key: [] for key in STATISTICS}
        self.last_loss = th.zeros(())  # SB3's train/loss: the last PPO minibatch's loss
        self.device = device
        self.update = first_update
        self._unchecked: list[tuple[str, th.Tensor, dict[str, th.Tensor]]] = []

    def add(self, key: str, value: th.Tensor) -> None:
        """
        :param key: one of ``STATISTICS``
        :param value: the minibatch's value (detached)
        """
        self.values[key].append(value)

    def add_loss(self, name: str, loss: th.Tensor, parts: dict[str, th.Tensor]) -> None:
        """
        A minibatch's loss to check (now on the CPU, at the epoch's end elsewhere).

        :param name: ``"PPO"`` or ``"AIS"``
        :param loss: the loss (detached)
        :param parts: its terms by name (detached), for the error message
        :raises NonFiniteLossError: on the CPU, if the loss is not finite
        """
        self._unchecked.append((name, loss, parts))
        if self.device.type == "cpu":
            self._check()

    def end_epoch(self) -> None:
        """
        Check the epoch's losses and count the epoch as one of the model's updates.

        :raises NonFiniteLossError: if a loss was not finite
        """
        self._check()
        self.update += 1

    def _check(self) -> None:
        losses, self._unchecked = self._unchecked, []
        if not losses or bool(th.isfinite(th.stack([loss for _, loss, _ in losses])).all()):
            return
        name, loss, parts = next(item for item in losses if not th.isfinite(item[1]))
        detail = ", ".join(f"{key} {value.item()}" for key, value in parts.items())
        raise NonFiniteLossError(f"{name} loss is {loss.item()} ({detail}) at update {self.update}")

    def record(
        self,
        logger: Logger,
        n_updates: int,
        explained_variance: float,
        clip_range: float,
        clip_range_vf: float | None,
        ais_loss: bool,
        ais_optimizer: bool,
        std: float | None = None,
    ) -> None:
        """
        Record the means over the update's minibatches (one host copy for all of them) as SB3's PPO names them, and
        the AIS's.

        :param logger: the model's logger
        :param n_updates: the model's update count after this update
        :param explained_variance: of the rollout's values for its returns
        :param clip_range: the update's policy clipping parameter
        :param clip_range_vf: its value clipping parameter (None: none)
        :param ais_loss: whether the AIS loss was trained (its losses are recorded)
        :param ais_optimizer: whether there is an AIS optimiser (its gradient norm is recorded)
        :param std: the policy's mean standard deviation, for a Gaussian policy with ``log_std``
        """
        stats = {key: th.stack(values).cpu().numpy() if values else np.array([np.nan]) for key, values in self.values.items()}
        logger.record("train/entropy_loss", np.mean(stats["entropy"]))
        logger.record("train/policy_gradient_loss", np.mean(stats["pg"]))
        logger.record("train/value_loss", np.mean(stats["value"]))
        logger.record("train/approx_kl", np.mean(stats["kl"]))
        logger.record("train/clip_fraction", np.mean(stats["clip"]))
        logger.record("train/loss", self.last_loss.item())
        logger.record("train/explained_variance", explained_variance)
        # Gradient norms before clipping, mean over the update's optimiser steps.
        logger.record("train/grad_norm", np.mean(stats["grad_norm"]))
        if ais_loss:
            logger.record("train/ais_loss", np.mean(stats["ais"]))
            logger.record("train/ais_reward_loss", np.mean(stats["ais_reward"]))
            logger.record("train/ais_transition_loss", np.mean(stats["ais_transition"]))
        if ais_optimizer:
            logger.record("train/ais_grad_norm", np.mean(stats["ais_grad_norm"]))
        if std is not None:
            logger.record("train/std", std)
        logger.record("train/n_updates", n_updates, exclude="tensorboard")
        logger.record("train/clip_range", clip_range)
        if clip_range_vf is not None:
            logger.record("train/clip_range_vf", clip_range_vf)
