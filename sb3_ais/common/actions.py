"""How an action enters the GRU (as a_{t-1}) and the AIS predictors (as a_t)."""

import numpy as np
import torch as th
from gymnasium import spaces
from torch.nn import functional as F

SUPPORTED_ACTION_SPACES = (spaces.Box, spaces.Discrete, spaces.MultiDiscrete, spaces.MultiBinary)


def check_action_space(action_space: spaces.Space) -> None:
    """
    Raise a ``ValueError`` naming the space when it cannot be encoded.

    :param action_space: the environment's action space
    """
    if not isinstance(action_space, SUPPORTED_ACTION_SPACES):
        names = ", ".join(space.__name__ for space in SUPPORTED_ACTION_SPACES)
        raise ValueError(f"action_space {action_space} is not supported by the AIS policies; supported: {names}")


def action_encoding_dim(action_space: spaces.Space) -> int:
    """
    Size of the encoded action: one-hot for Discrete/MultiDiscrete, the flattened vector for Box/MultiBinary.

    :param action_space: the environment's action space
    :return: number of features of the encoding
    """
    check_action_space(action_space)
    if isinstance(action_space, spaces.Discrete):
        return int(action_space.n)
    if isinstance(action_space, spaces.MultiDiscrete):
        return int(np.sum(action_space.nvec))
    return int(np.prod(action_space.shape))


class ActionEncoder(th.nn.Module):
    """
    Encodes a batch of actions, as stored in the rollout buffer, into float features.

    Box actions are clamped to the space's bounds because that is the action the environment executes
    (SB3 clips Gaussian samples before ``env.step``); pass ``clamp_box=False`` when actions are already squashed.

    :param action_space: the environment's action space
    :param clamp_box: clamp Box actions to the bounds of the space
    """

    def __init__(self, action_space: spaces.Space, clamp_box: bool = True):
        super().__init__()
        check_action_space(action_space)
        self.action_space = action_space
        self.dim = action_encoding_dim(action_space)
        self.clamp_box = clamp_box and isinstance(action_space, spaces.Box)
        if self.clamp_box:
            assert isinstance(action_space, spaces.Box)
            self.register_buffer("low", th.as_tensor(action_space.low.reshape(-1), dtype=th.float32), persistent=False)
            self.register_buffer("high", th.as_tensor(action_space.high.reshape(-1), dtype=th.float32), persistent=False)

    def forward(self, actions: th.Tensor) -> th.Tensor:
        """
        Encode a batch of actions: one-hot for ``Discrete`` and ``MultiDiscrete`` (one block per component), the
        flattened float vector for ``Box`` (clamped to the bounds with ``clamp_box``) and ``MultiBinary``.

        :param actions: actions, shape ``(batch, *action_shape)`` (Discrete: ``(batch,)`` or ``(batch, 1)``)
        :return: encoded actions, shape ``(batch, dim)``
        """
        batch = actions.shape[0]
        if isinstance(self.action_space, spaces.Discrete):
            return F.one_hot(actions.reshape(batch).long(), int(self.action_space.n)).float()
        if isinstance(self.action_space, spaces.MultiDiscrete):
            columns = actions.reshape(batch, -1).long().unbind(dim=1)
            return th.cat([F.one_hot(col, int(n)).float() for col, n in zip(columns, self.action_space.nvec)], dim=1)
        flat = actions.reshape(batch, -1).float()
        if self.clamp_box:
            flat = th.clamp(flat, self.low, self.high)
        return flat
