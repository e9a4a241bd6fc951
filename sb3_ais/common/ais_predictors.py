"""
The AIS predictors: the reward head r̂(z_t, a_t) and the next-state head P̂(s_{t+1} | z_t, a_t), both MLPs on
``[z_t, enc(a_t)]``, trained by the AIS loss (``sb3_ais.ais_ppo.losses.ais_losses``).
"""

import torch as th
from stable_baselines3.common.torch_layers import create_mlp
from torch import nn

# Forms of P̂: a mean only (energy MMD), a diagonal Gaussian, or a mixture of diagonal Gaussians.
TRANSITION_HEADS = ("mean", "gaussian", "mixture")
# Keeps predicted standard deviations in a range where the NLL and reparameterised samples stay finite.
LOG_STD_MIN, LOG_STD_MAX = -10.0, 2.0


def transition_head_size(transition_head: str, next_state_dim: int, n_mixture_components: int) -> int:
    """
    :param transition_head: one of ``TRANSITION_HEADS``
    :param next_state_dim: size of the next-state target
    :param n_mixture_components: K of the mixture
    :return: outputs of the next-state head: the mean; mean and log std; K logits, K means and K log stds
    """
    if transition_head == "mean":
        return next_state_dim
    if transition_head == "gaussian":
        return 2 * next_state_dim
    return n_mixture_components * (1 + 2 * next_state_dim)


class AISPredictors(nn.Module):
    """
    Reward and next-state predictors on the AIS and the action taken.

    :param input_dim: size of ``[z_t, enc(a_t)]``
    :param next_state_dim: size of the next-state target
    :param net_arch: hidden layers of both MLPs
    :param activation_fn: activation of the hidden layers
    :param transition_head: form of P̂ (one of ``TRANSITION_HEADS``)
    :param n_mixture_components: K for ``transition_head="mixture"``
    """

    def __init__(
        self,
        input_dim: int,
        next_state_dim: int,
        net_arch: list[int],
        activation_fn: type[nn.Module],
        transition_head: str = "mean",
        n_mixture_components: int = 5,
    ):
        super().__init__()
        self.transition_head = transition_head
        self.next_state_dim = next_state_dim
        self.n_mixture_components = n_mixture_components
        # The reward head first: the order of construction is the order of the random initialisation.
        self.reward_head = nn.Sequential(*create_mlp(input_dim, 1, net_arch, activation_fn))
        head_size = transition_head_size(transition_head, next_state_dim, n_mixture_components)
        self.next_state_head = nn.Sequential(*create_mlp(input_dim, head_size, net_arch, activation_fn))

    def reward(self, ais: th.Tensor, encoded_actions: th.Tensor) -> th.Tensor:
        """
        :param ais: AIS z_t, shape ``(batch, gru_hidden_size)``
        :param encoded_actions: encoded a_t, shape ``(batch, action_dim)``
        :return: r̂(z_t, a_t), shape ``(batch,)``
        """
        return self.reward_head(th.cat([ais, encoded_actions], dim=1)).squeeze(-1)

    def next_state_distribution(self, ais: th.Tensor, encoded_actions: th.Tensor) -> dict[str, th.Tensor]:
        """
        Parameters of P̂(s_{t+1} | z_t, a_t).

        :param ais: AIS z_t, shape ``(batch, gru_hidden_size)``
        :param encoded_actions: encoded a_t, shape ``(batch, action_dim)``
        :return: ``{"mean"}``; ``{"mean", "log_std"}`` for a Gaussian; ``{"logits", "means", "log_stds"}`` for a
            mixture (shapes ``(batch, K)`` and ``(batch, K, dim)``)
        """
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
