"""
The one place that turns a rollout into GRU sequences.

A rollout of shape ``(n_steps, n_envs)`` is flattened env-major (as SB3's ``swap_and_flatten`` does), so step t of
env e sits at flat index ``e * n_steps + t`` and each env's trajectory is contiguous. It is cut into sequences at
every episode start and every ``sequence_length`` steps. Inside a sequence there is no reset, so the GRU runs over
all sequences of a minibatch in a single call, starting from the hidden state stored at each sequence start
(zero at an episode start).
"""

from dataclasses import dataclass

import numpy as np
import torch as th

# sequence_length="episode": sequences are cut only at episode starts and at the rollout's ends (whole episode
# segments, as sb3-contrib's RecurrentPPO trains its LSTM), so the gradient reaches a cue anywhere before a step.
WHOLE_EPISODES = "episode"


def resolve_sequence_length(sequence_length: int | str, n_steps: int) -> int:
    """
    The longest training sequence in steps.

    :param sequence_length: an int >= 1, or ``"episode"`` (whole episode segments of the rollout)
    :param n_steps: steps per environment per rollout
    :return: ``sequence_length``, or ``n_steps`` for ``"episode"``
    """
    if sequence_length == WHOLE_EPISODES:
        return n_steps
    if isinstance(sequence_length, bool) or not isinstance(sequence_length, (int, np.integer)):
        raise ValueError(f"sequence_length must be an int >= 1 or {WHOLE_EPISODES!r}, got {sequence_length!r}")
    return int(sequence_length)


@dataclass(frozen=True)
class SequenceLayout:
    """
    Where each sequence lies in the env-major flattened rollout.

    :param starts: flat index of each sequence's first step, shape ``(n_sequences,)``
    :param lengths: number of steps of each sequence (1 to the sequence length it was cut with), shape ``(n_sequences,)``
    """

    starts: np.ndarray
    lengths: np.ndarray

    @property
    def n_sequences(self) -> int:
        """Number of sequences in the layout."""
        return len(self.starts)


def build_sequences(episode_starts: np.ndarray, sequence_length: int) -> SequenceLayout:
    """
    Cut each env's trajectory into sequences at episode starts and every ``sequence_length`` steps.

    :param episode_starts: 1 where a step is the first of an episode, shape ``(n_steps, n_envs)``
    :param sequence_length: the longest a sequence may be
    :return: the layout of the sequences, ordered by env then time
    """
    if sequence_length < 1:
        raise ValueError(f"sequence_length must be >= 1, got {sequence_length}")
    n_steps, n_envs = episode_starts.shape
    # A cut at t when t = 0 (rollout start), the step starts an episode, or the running segment reached full length.
    starts = []
    for env in range(n_envs):
        episode_begin = np.flatnonzero(episode_starts[:, env].astype(bool) | (np.arange(n_steps) == 0))
        episode_end = np.append(episode_begin[1:], n_steps)
        for begin, end in zip(episode_begin, episode_end):
            starts.append(env * n_steps + np.arange(begin, end, sequence_length))
    start_array = np.concatenate(starts)
    # A sequence ends at the next start within the same env, or at the env's last step.
    env_end = (start_array // n_steps + 1) * n_steps
    next_start = np.append(start_array[1:], n_steps * n_envs)
    lengths = np.minimum(next_start, env_end) - start_array
    return SequenceLayout(starts=start_array, lengths=lengths)


def padded_indices(layout: SequenceLayout, sequence_ids: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """
    Flat indices of the steps of the chosen sequences, padded to the longest of them.

    :param layout: the rollout's sequence layout
    :param sequence_ids: which sequences, shape ``(n,)``
    :return: ``(indices, mask)``, both shape ``(n, longest)``; padded entries have mask False and repeat the
        sequence's first index so that gathering with them stays in bounds
    """
    lengths = layout.lengths[sequence_ids]
    offsets = np.arange(int(lengths.max()))
    mask = offsets[None, :] < lengths[:, None]
    indices = layout.starts[sequence_ids, None] + np.where(mask, offsets[None, :], 0)
    return indices, mask


def minibatch_sequence_ids(layout: SequenceLayout, batch_size: int, rng: np.random.Generator) -> list[np.ndarray]:
    """
    Shuffle the sequences and group them into minibatches of about ``batch_size`` steps each.

    A sequence is never split, and an epoch has ``min(ceil(total steps / batch_size), n_sequences)`` minibatches
    whatever the shuffle (as SB3's PPO has ``ceil(total / batch_size)``), each at least one sequence. They are filled
    greedily in the shuffled order, by the running step count: minibatch k starts at the first sequence that starts
    at or after ``k * batch_size`` steps, so with sequences no longer than ``batch_size`` every minibatch but the last
    holds at least ``batch_size - sequence_length + 1`` steps. A sequence longer than ``batch_size``
    (``sequence_length="episode"``) would cover several of these starts (until issue 51, its minibatch then took the
    following sequences too, and the number of gradient steps depended on the shuffle): the starts it covers move to
    the next sequences, one each (to the ones before it where too few follow), so its minibatch ends with it and the
    ones beside it are smaller. The order is a
    plain shuffle on purpose: grouping sequences of similar length (less padding) puts the short ones, which are mostly
    episode ends, into the same minibatches, and that biased minibatches enough to stop AISPPO learning
    CartPoleNoVel-v1 (benchmarks/RESULTS.md).

    :param layout: the rollout's sequence layout
    :param batch_size: target number of (valid) steps per minibatch
    :param rng: random generator (seeded by the algorithm)
    :return: list of arrays of sequence ids
    """
    order = rng.permutation(layout.n_sequences)
    n_total = int(layout.lengths.sum())
    n_minibatches = min(-(-n_total // batch_size), layout.n_sequences)
    steps_before = np.cumsum(layout.lengths[order]) - layout.lengths[order]
    # Where minibatch k (k >= 1) starts in the shuffled order: the first sequence starting at or after k * batch_size.
    ks = np.arange(1, n_minibatches)
    cuts = np.searchsorted(steps_before, ks * batch_size, side="left")
    # Each minibatch at least one sequence: no cut before k sequences or after the last n_minibatches - k, and strictly
    # increasing (a long sequence's repeated cut moves on to the next sequences). A no-op where no sequence is longer
    # than batch_size.
    cuts = np.clip(cuts, ks, layout.n_sequences - n_minibatches + ks)
    cuts = np.maximum.accumulate(cuts - ks) + ks
    return np.split(order, cuts)


def scatter_to_sequences(values: th.Tensor, mask: th.Tensor) -> th.Tensor:
    """
    Place per-step rows (sequence-major order of the valid steps) into a zero-padded sequence tensor.

    The inverse is ``padded[mask]``. Gradients flow through to ``values``.

    :param values: per-step values, shape ``(n_valid, *feature_shape)``
    :param mask: True at valid steps, shape ``(n_sequences, length)``; ``mask.sum() == n_valid``
    :return: padded values, shape ``(n_sequences, length, *feature_shape)``
    """
    if int(mask.sum()) != values.shape[0]:
        raise ValueError(f"mask has {int(mask.sum())} valid steps but {values.shape[0]} values were given")
    padded = values.new_zeros((*mask.shape, *values.shape[1:]))
    return padded.masked_scatter(mask.reshape(*mask.shape, *([1] * (values.dim() - 1))), values)
