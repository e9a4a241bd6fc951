"""
The history encoder: the action encoder and the GRU that compress the history (s_0, a_0, ..., s_t) into the AIS z_t.

At step t (paper, Section "Reinforcement learning with history-based feature abstraction")::

    x_t = [features(s_t), enc(a_{t-1})]          (a_{-1} = 0 and h_{-1} = 0 at an episode start)
    z_t = h_t = GRU(x_t, h_{t-1})

Acting runs it one step at a time (``HistoryEncoder.step``, or ``step_by_step`` over sequences with resets);
training runs it over whole sequences in one call (``sequences``, or ``sequences_taped``, the same pass kept for one
backward recurrence of several losses). The features of s_t come from the policy's features extractor.
"""

from typing import NamedTuple

import numpy as np
import torch as th
from gymnasium import spaces
from torch import nn

from sb3_ais.common.actions import ActionEncoder
from sb3_ais.common.gru_gradients import TapedGRUPass, gru_supports_taped_gradients, taped_gru_forward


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
    Recurrent state of the policy for n environments: numpy arrays as ``predict`` returns and takes it, torch tensors
    inside the policy (``forward`` and the rollouts).

    :param hidden: GRU hidden state h_{t}, shape ``(n_envs, gru_hidden_size)``
    :param previous_action: encoded last action a_t, fed to the GRU at the next step, shape ``(n_envs, action_dim)``
    """

    hidden: np.ndarray | th.Tensor
    previous_action: np.ndarray | th.Tensor


def gru_cell(gru: nn.GRU, features: th.Tensor, hidden: th.Tensor, previous_action: th.Tensor) -> th.Tensor:
    """
    One step ``GRU([features, previous_action], hidden)`` with an ``nn.GRU``'s own weights, by the fused cell: half
    the per-call overhead of ``nn.GRU`` on a length-1 sequence.

    :param gru: a single-layer GRU (the online one, or the latent target's copy)
    :param features: features of s_t, shape ``(n, features_dim)``
    :param hidden: h_{t-1}, shape ``(n, hidden_size)``
    :param previous_action: encoded a_{t-1}, shape ``(n, action_dim)``
    :return: h_t, shape ``(n, hidden_size)``
    """
    gru_input = th.cat([features, previous_action], dim=1)
    return th.gru_cell(gru_input, hidden, gru.weight_ih_l0, gru.weight_hh_l0, gru.bias_ih_l0, gru.bias_hh_l0)


class HistoryEncoder(nn.Module):
    """
    The action encoder and the GRU over ``[features(s_t), enc(a_{t-1})]``, with its step and sequence passes.

    :param features_dim: size of the features of an observation
    :param action_space: the environment's action space
    :param hidden_size: size of the GRU's hidden state, i.e. of the AIS z_t
    :param clamp_box_actions: clamp Box actions to the space's bounds before encoding them (False for squashed
        actions, already inside them)
    """

    def __init__(self, features_dim: int, action_space: spaces.Space, hidden_size: int, clamp_box_actions: bool = True):
        super().__init__()
        self.action_encoder = ActionEncoder(action_space, clamp_box=clamp_box_actions)
        self.gru = nn.GRU(features_dim + self.action_encoder.dim, hidden_size, batch_first=True)

    def initial_state(self, n: int, device: th.device | str) -> tuple[th.Tensor, th.Tensor]:
        """
        Zero hidden state and zero previous action (the state at an episode start).

        :param n: number of environments
        :param device: device of the tensors
        :return: ``(hidden, previous_action)``
        """
        return th.zeros(n, self.gru.hidden_size, device=device), th.zeros(n, self.action_encoder.dim, device=device)

    def step(self, features: th.Tensor, hidden: th.Tensor, previous_action: th.Tensor) -> th.Tensor:
        """
        One GRU step for a batch of environments (no reset: apply ``reset_at_episode_starts`` first).

        :param features: features of s_t, shape ``(n, features_dim)``
        :param hidden: h_{t-1}, shape ``(n, hidden_size)``
        :param previous_action: encoded a_{t-1}, shape ``(n, action_dim)``
        :return: z_t = h_t, shape ``(n, hidden_size)``
        """
        return gru_cell(self.gru, features, hidden, previous_action)

    def step_by_step(
        self,
        features: th.Tensor,
        state: tuple[th.Tensor, th.Tensor],
        episode_starts: th.Tensor | None,
        actions: th.Tensor | None = None,
    ) -> tuple[th.Tensor, GRUState]:
        """
        The GRU one step at a time over n sequences of L steps (sb3-contrib's layout: the n * L steps flattened
        sequence-major), resetting the state at episode starts.

        :param features: features of the n * L observations
        :param state: ``(hidden, previous_action)`` before each sequence, shapes ``(n, hidden_size)`` and
            ``(n, action_dim)``
        :param episode_starts: 1 where an observation starts an episode, shape ``(n * L,)`` (None: none does)
        :param actions: the actions taken at the n * L steps; needed for L > 1 (a_{t-1} inside a sequence) and to
            return the next state's previous action
        :return: ``(ais, state after the last step)``, ais of shape ``(n * L, hidden_size)``; without ``actions`` the
            returned state keeps the previous action it was given
        """
        hidden, previous_action = state
        n_sequences = hidden.shape[0]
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
            hidden = self.step(step_features[:, t], hidden, previous_action)
            outputs.append(hidden)
            if encoded is not None:
                previous_action = encoded[:, t]
        return th.stack(outputs, dim=1).reshape(features.shape[0], -1), GRUState(hidden, previous_action)  # type: ignore[arg-type]

    def sequences(self, features: th.Tensor, previous_actions: th.Tensor, initial_hidden: th.Tensor) -> th.Tensor:
        """
        The GRU over a batch of sequences in a single ``nn.GRU`` call, with autograd's graph (unless called under
        ``no_grad``). Sequences contain no episode start after their first step (``sb3_ais.common.sequences``), so
        no reset is needed inside; padding sits at the end and does not affect the valid outputs.

        :param features: extracted observation features, shape ``(n_sequences, length, features_dim)``
        :param previous_actions: encoded a_{t-1} (zero at episode starts), shape ``(n_sequences, length, action_dim)``
        :param initial_hidden: h before each sequence's first step, shape ``(n_sequences, hidden_size)``
        :return: AIS z_t for every step, shape ``(n_sequences, length, hidden_size)``
        """
        output, _ = self.gru(th.cat([features, previous_actions], dim=-1), initial_hidden.unsqueeze(0).contiguous())
        return output

    def sequences_taped(
        self, features: th.Tensor, previous_actions: th.Tensor, initial_hidden: th.Tensor
    ) -> TapedGRUPass | None:
        """
        ``sequences``'s pass without an autograd graph through the GRU, keeping its tape, so that several losses'
        gradients of the GRU come from one backward recurrence (``sb3_ais.common.gru_gradients``). None where it does
        not apply: a GRU other than one plain layer, or inputs that carry a gradient (a features extractor with
        weights), which autograd must then take back through the extractor.

        :param features: extracted observation features, shape ``(n_sequences, length, features_dim)``
        :param previous_actions: encoded a_{t-1} (zero at episode starts), shape ``(n_sequences, length, action_dim)``
        :param initial_hidden: h before each sequence's first step, shape ``(n_sequences, hidden_size)``
        :return: the pass (``outputs``, ``tape``) or None; outputs (as ``sequences``'s) are a leaf that requires
            grad, so a loss's gradient with respect to them is the cotangent the recurrence takes
        """
        inputs = th.cat([features, previous_actions], dim=-1)
        if inputs.requires_grad or not gru_supports_taped_gradients(self.gru):
            return None
        outputs, tape = taped_gru_forward(self.gru, inputs, initial_hidden)
        return TapedGRUPass(outputs.detach().requires_grad_(True), tape)


def state_from_numpy(
    state: GRUState | tuple[np.ndarray, np.ndarray], n_envs: int, hidden_size: int, action_dim: int, device: th.device
) -> tuple[th.Tensor, th.Tensor]:
    """
    The recurrent state a caller of ``predict`` passed back, checked and as tensors.

    :param state: the ``GRUState(hidden, previous_action)`` a previous ``predict`` returned, shapes
        ``(n_envs, hidden_size)`` and ``(n_envs, action_dim)`` (also for a single observation)
    :param n_envs: number of observations given with it
    :param hidden_size: the GRU's hidden size
    :param action_dim: size of the encoded action
    :param device: device of the tensors
    :return: ``(hidden, previous_action)``, shapes ``(n_envs, hidden_size)`` and ``(n_envs, action_dim)``
    :raises ValueError: if ``state`` is not such a pair, or either array has another shape
    """
    if not isinstance(state, (tuple, list)) or len(state) != 2:
        raise ValueError(
            "state must be the GRUState(hidden, previous_action) pair returned by predict(), got "
            f"{type(state).__name__}" + (f" of {len(state)} items" if isinstance(state, (tuple, list)) else "")
        )
    given_hidden, given_previous_action = np.asarray(state[0]), np.asarray(state[1])
    # The shapes predict returns, exactly: a state of the right size in another shape (transposed, (hidden_size, n_envs))
    # would be reshaped into another env's entries without a word.
    if given_hidden.shape != (n_envs, hidden_size) or given_previous_action.shape != (n_envs, action_dim):
        raise ValueError(
            f"state has shapes {given_hidden.shape} and {given_previous_action.shape}, expected "
            f"({n_envs}, {hidden_size}) and ({n_envs}, {action_dim}) for {n_envs} observation(s)"
        )
    hidden = th.as_tensor(given_hidden, dtype=th.float32, device=device)
    previous_action = th.as_tensor(given_previous_action, dtype=th.float32, device=device)
    return hidden, previous_action
