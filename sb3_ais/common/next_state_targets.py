"""
What the next-state head P̂ predicts: the next observation's features (the paper's AIS) or the next AIS of a slowly
following copy of the extractor and GRU (a self-predictive AIS: Subramanian et al., JMLR 2022; Ni et al., ICLR 2024).

For vector observations the features extractor is ``FlattenExtractor`` (no parameters), so the observation target is
the observation itself; for images and Dict observations with a trainable extractor it is the output of a *frozen copy*
of the extractor taken at construction. The extractor itself is trained by the AIS loss, so a target read from it
could collapse with it (a constant feature map predicts itself perfectly); the frozen copy is a fixed projection of
the next observation that cannot. Both targets stay in eval mode whatever the policy's ``train()`` says (a BatchNorm
keeps its statistics, dropout is off).
"""

import copy
import numbers
from collections.abc import Sequence

import torch as th
from gymnasium import spaces
from stable_baselines3.common.preprocessing import preprocess_obs
from stable_baselines3.common.type_aliases import PyTorchObs
from stable_baselines3.common.utils import polyak_update
from torch import nn

from sb3_ais.common.history_encoder import gru_cell

NEXT_STATE_TARGETS = ("observation", "latent")


def next_state_dim(target: str, features_dim: int, gru_hidden_size: int, indices: list[int] | None) -> int:
    """
    :param target: one of ``NEXT_STATE_TARGETS``
    :param features_dim: size of an observation's features
    :param gru_hidden_size: size of the AIS
    :param indices: the entries of the observation target P̂ predicts (None: all)
    :return: size of the next-state target: the AIS's for the latent target, else ``len(indices)`` or the features'
    """
    if target == "latent":
        return gru_hidden_size
    return features_dim if indices is None else len(indices)


def next_state_index_list(indices: Sequence[int] | None) -> list[int] | None:
    """
    :param indices: ``next_state_indices`` as given to the policy (a sequence of ints, numpy's too, or None: all)
    :return: them as a list of Python ints
    :raises ValueError: naming the entries that are not integers (a float would be truncated, a bool read as 0 or 1)
    """
    if indices is None:
        return None
    wrong = [index for index in indices if isinstance(index, bool) or not isinstance(index, numbers.Integral)]
    if wrong:
        raise ValueError(f"next_state_indices must be integers (entries of the next-state target), got {wrong}")
    return [int(index) for index in indices]


def check_next_state_indices(indices: list[int] | None, features_dim: int) -> None:
    """
    :param indices: ``next_state_indices`` as given to the policy
    :param features_dim: size of the observation target they index
    :raises ValueError: if they are empty, repeat an entry, or lie outside the target
    """
    if indices is None:
        return
    if len(indices) == 0:
        raise ValueError("next_state_indices must name at least one entry of the next-state target (None: all)")
    if len(set(indices)) != len(indices):
        raise ValueError(f"next_state_indices has repeated entries: {indices}")
    out_of_range = [index for index in indices if not 0 <= index < features_dim]
    if out_of_range:
        raise ValueError(
            f"next_state_indices {out_of_range} are outside the next-state target of size {features_dim} "
            f"(valid: 0 to {features_dim - 1})"
        )


class _FrozenModule(nn.Module):
    """A target network: in eval mode whatever ``train()`` is asked (its BatchNorm statistics fixed, dropout off)."""

    def train(self, mode: bool = True) -> "_FrozenModule":
        """
        Stay in eval mode: the policy's ``train()`` / ``set_training_mode(True)`` reaches its submodules, not a target.

        :param mode: ignored
        :return: self
        """
        return super().train(False)


class ObservationTarget(_FrozenModule):
    """
    The features of s_{t+1} from a frozen copy of the features extractor (for an extractor without weights, the
    flattened observation itself), only the entries ``indices`` names if given.

    :param features_extractor: the online features extractor (copied, then frozen)
    :param observation_space: the observation space (for SB3's preprocessing)
    :param normalize_images: whether images are divided by 255, as the online extractor's are
    :param indices: the entries of the features that P̂ predicts (None: all)
    """

    def __init__(
        self,
        features_extractor: nn.Module,
        observation_space: spaces.Space,
        normalize_images: bool = True,
        indices: list[int] | None = None,
    ):
        super().__init__()
        self.features_extractor = copy.deepcopy(features_extractor).requires_grad_(False)
        self.observation_space = observation_space
        self.normalize_images = normalize_images
        self.indices = indices
        self.train()  # the copy was taken in the online extractor's mode

    def forward(
        self, next_obs: PyTorchObs, ais: th.Tensor | None = None, encoded_actions: th.Tensor | None = None
    ) -> th.Tensor:
        """
        :param next_obs: next observations s_{t+1}
        :param ais: unused (the latent target's input)
        :param encoded_actions: unused (the latent target's input)
        :return: the targets, shape ``(batch, next_state_dim)``, without gradient
        """
        with th.no_grad():
            preprocessed = preprocess_obs(next_obs, self.observation_space, normalize_images=self.normalize_images)
            target = self.features_extractor(preprocessed)
            return target if self.indices is None else target[:, self.indices]

    def update(self, features_extractor: nn.Module, gru: nn.GRU, tau: float) -> None:
        """
        Nothing: the copy stays as it was taken.

        :param features_extractor: the online features extractor
        :param gru: the online GRU
        :param tau: unused
        """


class LatentTarget(_FrozenModule):
    """
    The next AIS from copies of the extractor and GRU that follow the online ones by Polyak averaging, taking one
    target-GRU step from the *online* AIS, without gradient:
    ``z̄_{t+1} = GRU_cell_target([features_target(s_{t+1}), enc(a_t)], sg(z_t))``.

    What lags and what does not: z_t is the online GRU's output over the history up to t, from the minibatch's own pass
    at the current weights (its start state as ``sequence_start_states`` gives it), detached. So only the last step
    lags: the target extractor's features of s_{t+1} and the target GRU's weights in the one step from z_t to z̄_{t+1}.
    The history part of the target moves with the online GRU at every AIS step, not slowly (unlike a target that runs
    the copies over the whole history). With tau 1 the target is the online z_{t+1} without gradient (at an episode
    end, one online step onto the terminal observation). Why one step: a target pass of its own would need the target
    GRU's hidden state at the start of every training sequence (a second set of chained, exact or stored start states)
    and a second GRU pass per minibatch; one step is one GRU cell.

    :param features_extractor: the online features extractor (copied)
    :param gru: the online GRU (copied)
    :param observation_space: the observation space (for SB3's preprocessing)
    :param normalize_images: whether images are divided by 255, as the online extractor's are
    """

    def __init__(
        self, features_extractor: nn.Module, gru: nn.GRU, observation_space: spaces.Space, normalize_images: bool = True
    ):
        super().__init__()
        # The extractor first: state-dict keys and parameter order as the policy registered them before.
        self.features_extractor = copy.deepcopy(features_extractor).requires_grad_(False)
        self.gru = copy.deepcopy(gru).requires_grad_(False)
        self.observation_space = observation_space
        self.normalize_images = normalize_images
        self.train()  # the copies were taken in the online modules' mode

    def forward(
        self, next_obs: PyTorchObs, ais: th.Tensor | None = None, encoded_actions: th.Tensor | None = None
    ) -> th.Tensor:
        """
        :param next_obs: next observations s_{t+1}
        :param ais: the online z_t
        :param encoded_actions: enc(a_t)
        :return: z̄_{t+1}, shape ``(batch, gru_hidden_size)``, without gradient
        """
        if ais is None or encoded_actions is None:
            raise ValueError("the latent next-state target needs z_t and enc(a_t)")
        with th.no_grad():
            preprocessed = preprocess_obs(next_obs, self.observation_space, normalize_images=self.normalize_images)
            return gru_cell(self.gru, self.features_extractor(preprocessed), ais.detach(), encoded_actions)

    def update(self, features_extractor: nn.Module, gru: nn.GRU, tau: float) -> None:
        """
        Move the copies' parameters towards the online extractor's and GRU's (after every AIS step), and copy their
        buffers (a BatchNorm's running statistics), as SB3's DQN and SAC copy ``batch_norm_stats`` with tau 1: an
        average of running statistics is no statistic of anything, and the target, in eval mode, keeps none of its own.

        :param features_extractor: the online features extractor
        :param gru: the online GRU
        :param tau: the fraction of the way to move (1: copy)
        """
        online = [*features_extractor.parameters(), *gru.parameters()]
        target = [*self.features_extractor.parameters(), *self.gru.parameters()]
        polyak_update(online, target, tau)
        with th.no_grad():
            online_buffers = [*features_extractor.buffers(), *gru.buffers()]
            for target_buffer, online_buffer in zip([*self.features_extractor.buffers(), *self.gru.buffers()], online_buffers):
                target_buffer.copy_(online_buffer)
