"""
The GRU's passes over sequences of the rollout, and where a sequence that starts mid-episode takes its state from.

A pass runs the GRU over a batch of sequences (a minibatch, or all of the rollout's) in one call
(``encode_sequence_batch``). The no-grad pass over the whole rollout (``SequenceStartStates.encode_rollout``) gives
z_t of every step with the current GRU and, depending on ``sequence_start_states``, replaces the stored start states:

* ``"chained"`` runs over the training sequences in parallel, each from its current start state, and hands each
  sequence's last state to the next sequence of its episode (states trail the current GRU by at most the epochs since
  the rollout; GRU depth ``sequence_length``);
* ``"exact"`` runs over whole episode segments (the states the current GRU produces, as the paper's training from the
  trajectory start; GRU depth up to ``n_steps``);
* ``"stored"`` runs over the training sequences from the states stored during the rollout and keeps those for all
  epochs (sb3-contrib's RecurrentPPO; they go stale as the GRU trains: by the AIS optimiser with the AIS detached, by
  PPO's with ``detach_ais=False``).
"""

from typing import NamedTuple, Protocol

import numpy as np
import torch as th
from stable_baselines3.common.type_aliases import PyTorchObs

from sb3_ais.common.buffers import AISDictRolloutBuffer, AISRolloutBuffer
from sb3_ais.common.gru_gradients import TapedGRUPass
from sb3_ais.common.policies import AISActorCriticPolicy
from sb3_ais.common.sequences import SequenceLayout, scatter_to_sequences

# Observations per features-extractor call in the no-grad pass over the whole rollout: 2048 x 8 Atari frames are
# ~1.8 GB as float32 features input.
ENCODE_CHUNK_SIZE = 1024


class SequenceBatch(Protocol):
    """What a GRU pass reads from a batch of sequences (``AISRolloutBufferSamples`` and ``SequenceInputs`` have it)."""

    observations: th.Tensor | dict[str, th.Tensor]
    previous_actions: th.Tensor
    initial_hidden: th.Tensor
    sequence_mask: th.Tensor


class EncodedSequences(NamedTuple):
    """
    A GRU pass over a batch of sequences.

    :param ais: z_t of every valid step (sequence-major), shape ``(n_valid, gru_hidden_size)``
    :param features: features of s_t of the same steps, shape ``(n_valid, features_dim)``
    :param taped_pass: the pass kept for one backward recurrence of several losses, or None (autograd's graph)
    """

    ais: th.Tensor
    features: th.Tensor
    taped_pass: TapedGRUPass | None


def encode_sequence_batch(
    policy: AISActorCriticPolicy, batch: SequenceBatch, taped: bool = False, chunk_size: int | None = None
) -> EncodedSequences:
    """
    AIS and features of every valid step of a batch of sequences, from one GRU call for all of them.

    :param policy: the policy (its features extractor and history encoder)
    :param batch: the sequences (a minibatch, or ``SequenceInputs`` for the whole rollout)
    :param taped: run the GRU without an autograd graph and keep its tape where it can
        (``HistoryEncoder.sequences_taped``: a plain GRU on inputs without gradient), so that one backward recurrence
        gives several losses' gradients of its weights; the AIS is then read from the pass's output leaf
    :param chunk_size: run the features extractor on at most this many observations at a time (None: all at once)
    :return: ``(ais, features, taped_pass or None)``
    """
    mask = batch.sequence_mask
    features = _extract_features_in_chunks(policy, batch.observations, chunk_size)
    padded_features = scatter_to_sequences(features, mask)
    previous_actions = scatter_to_sequences(batch.previous_actions, mask)
    if taped:
        taped_pass = policy.history_encoder.sequences_taped(padded_features, previous_actions, batch.initial_hidden)
        if taped_pass is not None:
            return EncodedSequences(taped_pass.outputs[mask], features, taped_pass)
    ais = policy.history_encoder.sequences(padded_features, previous_actions, batch.initial_hidden)[mask]
    return EncodedSequences(ais, features, None)


def _extract_features_in_chunks(policy: AISActorCriticPolicy, observations: PyTorchObs, chunk_size: int | None) -> th.Tensor:
    n = len(next(iter(observations.values())) if isinstance(observations, dict) else observations)
    if chunk_size is None or n <= chunk_size:
        return policy.extract_features(observations)  # type: ignore[arg-type]
    chunks = []
    for start in range(0, n, chunk_size):
        part = slice(start, start + chunk_size)
        chunk = {k: v[part] for k, v in observations.items()} if isinstance(observations, dict) else observations[part]
        chunks.append(policy.extract_features(chunk))  # type: ignore[arg-type]
    return th.cat(chunks)


class SequenceStartStates:
    """
    Where a training sequence that starts mid-episode takes its GRU state from: the no-grad pass over the rollout
    runs over the training sequences and refreshes the stored start states; the modes change which sequences
    (``ExactStartStates``) or keep the stored states (``StoredStartStates``).

    :cvar refreshes: whether the pass over the rollout replaces the stored start states (so that a mode which keeps
        them needs no pass where nothing else reads it)
    """

    refreshes = True

    def rollout_layout(self, buffer: AISRolloutBuffer | AISDictRolloutBuffer) -> SequenceLayout:
        """
        :param buffer: the rollout buffer, after ``prepare_sequences``
        :return: the sequences the pass over the rollout runs over: the training sequences
        """
        assert buffer.layout is not None
        return buffer.layout

    def refresh(self, buffer: AISRolloutBuffer | AISDictRolloutBuffer, ais: th.Tensor) -> None:
        """
        Replace the stored h_{t-1} of every step by z_{t-1} of the same env, except where an episode segment starts
        (an episode start, zero, or the rollout's first step, the state carried from the previous rollout).

        :param buffer: the rollout buffer
        :param ais: z_t of every step from the pass over the rollout (flat, env-major)
        """
        hidden_before = th.empty_like(ais)
        hidden_before[1:] = ais[:-1]
        assert buffer.episode_segments is not None
        kept_index = th.as_tensor(buffer.episode_segments.starts, device=ais.device)
        hidden_before[kept_index] = buffer.hidden_before[kept_index]
        buffer.set_hidden_before(hidden_before)

    def encode_rollout(
        self, policy: AISActorCriticPolicy, buffer: AISRolloutBuffer | AISDictRolloutBuffer, sequence_length: int
    ) -> tuple[th.Tensor, th.Tensor]:
        """
        z_t and features(s_t) of every rollout step with the current GRU, without gradient, and the start states
        refreshed as this mode refreshes them.

        :param policy: the policy
        :param buffer: the full rollout buffer
        :param sequence_length: the longest training sequence
        :return: ``(ais, features)``, flat env-major, shapes ``(n_steps * n_envs, gru_hidden_size)`` and
            ``(.., features_dim)``
        """
        buffer.prepare_sequences(sequence_length)
        layout = self.rollout_layout(buffer)
        with th.no_grad():
            batch = buffer.sequence_inputs(layout, np.arange(layout.n_sequences))
            ais_in_order, features_in_order, _ = encode_sequence_batch(policy, batch, chunk_size=ENCODE_CHUNK_SIZE)
            order = batch.flat_indices
            ais = th.empty_like(ais_in_order).index_copy_(0, order, ais_in_order)
            features = th.empty_like(features_in_order).index_copy_(0, order, features_in_order)
        if self.refreshes:
            self.refresh(buffer, ais)
        return ais, features


class ChainedStartStates(SequenceStartStates):
    """``"chained"``: each training sequence from its current start state, its last state the next one's start."""


class ExactStartStates(SequenceStartStates):
    """``"exact"``: the pass runs over whole episode segments from the state stored at the rollout's start."""

    def rollout_layout(self, buffer: AISRolloutBuffer | AISDictRolloutBuffer) -> SequenceLayout:
        """
        :param buffer: the rollout buffer, after ``prepare_sequences``
        :return: the episode segments (sequences cut only at episode starts and the rollout's ends)
        """
        assert buffer.episode_segments is not None
        return buffer.episode_segments


class StoredStartStates(SequenceStartStates):
    """``"stored"``: the states stored during the rollout, for all epochs."""

    refreshes = False


# sequence_start_states -> its mode.
START_STATE_MODES: dict[str, SequenceStartStates] = {
    "chained": ChainedStartStates(),
    "exact": ExactStartStates(),
    "stored": StoredStartStates(),
}
