"""
Rollout buffers that also keep what the GRU and the AIS loss need, and hand out minibatches of whole sequences.

Beside SB3's fields each step stores: the hidden state h_{t-1} before the step (used where a sequence starts
mid-episode), the encoded previous action a_{t-1}, and the reward as the environment gave it (SB3 adds the
bootstrapped value of truncated episodes to ``rewards``; the AIS must predict the reward itself). The true next
observation s_{t+1} is the next step's observation except at an episode end (the terminal observation, never the
reset one) and after the rollout's last step, so only those are stored: a second copy of every observation would
double the buffer for images.
"""

from collections.abc import Generator
from typing import NamedTuple

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.buffers import DictRolloutBuffer, RolloutBuffer
from stable_baselines3.common.type_aliases import TensorDict

from sb3_ais.common.sequences import SequenceLayout, build_sequences, minibatch_sequence_ids, padded_indices


class PPOSamples(NamedTuple):
    """
    The fields PPO's loss reads, for a minibatch of single steps (``AISRolloutBufferSamples`` has them too).

    :param actions: actions a_t taken in the rollout
    :param old_values: V(z_t) at rollout time, shape ``(batch,)``
    :param old_log_prob: log π(a_t | z_t) at rollout time, shape ``(batch,)``
    :param advantages: GAE advantages, shape ``(batch,)``
    :param returns: value targets (advantages plus rollout values), shape ``(batch,)``
    """

    actions: th.Tensor
    old_values: th.Tensor
    old_log_prob: th.Tensor
    advantages: th.Tensor
    returns: th.Tensor


class AISRolloutBufferSamples(NamedTuple):
    """
    One minibatch of whole sequences: per-step fields for the valid steps of its sequences (n_valid of them, in
    sequence-major order), the sequence mask that scatters them into ``(n_sequences, longest)`` for the GRU, and where
    each step lies in the flat (env-major) rollout.

    :param observations: observations s_t, ``n_valid`` of them
    :param actions: actions a_t taken in the rollout, ``n_valid`` of them
    :param old_values: V(z_t) at rollout time, shape ``(n_valid,)``
    :param old_log_prob: log π(a_t | z_t) at rollout time, shape ``(n_valid,)``
    :param advantages: GAE advantages, shape ``(n_valid,)``
    :param returns: value targets (advantages plus rollout values), shape ``(n_valid,)``
    :param next_observations: true next observations s_{t+1} (the terminal observation where an episode ended),
        ``n_valid`` of them
    :param ais_rewards: rewards r_t as the environment gave them (without the bootstrap of time-outs), shape
        ``(n_valid,)``
    :param previous_actions: encoded a_{t-1} (zero at episode starts), shape ``(n_valid, action_dim)``
    :param initial_hidden: h before each sequence's first step, shape ``(n_sequences, hidden_size)``
    :param sequence_mask: True at the valid steps of the padded sequences, shape ``(n_sequences, longest)``
    :param flat_indices: flat (env-major) rollout index of each valid step, shape ``(n_valid,)``
    """

    observations: th.Tensor | TensorDict
    actions: th.Tensor
    old_values: th.Tensor
    old_log_prob: th.Tensor
    advantages: th.Tensor
    returns: th.Tensor
    next_observations: th.Tensor | TensorDict
    ais_rewards: th.Tensor
    previous_actions: th.Tensor
    initial_hidden: th.Tensor
    sequence_mask: th.Tensor
    flat_indices: th.Tensor


class SequenceInputs(NamedTuple):
    """
    What the GRU reads for a set of sequences (no loss targets), as in ``AISRolloutBufferSamples``.

    :param observations: observations s_t of the valid steps (``n_valid``, sequence-major)
    :param previous_actions: encoded a_{t-1} (zero at episode starts), shape ``(n_valid, action_dim)``
    :param initial_hidden: h before each sequence's first step, shape ``(n_sequences, hidden_size)``
    :param sequence_mask: True at the valid steps of the padded sequences, shape ``(n_sequences, longest)``
    :param flat_indices: flat (env-major) rollout index of each valid step, shape ``(n_valid,)``
    """

    observations: th.Tensor | TensorDict
    previous_actions: th.Tensor
    initial_hidden: th.Tensor
    sequence_mask: th.Tensor
    flat_indices: th.Tensor


class _AISStorage:
    """Fields and sampling shared by the array and the Dict-observation buffers."""

    # Provided by the RolloutBuffer base classes.
    buffer_size: int
    n_envs: int
    pos: int
    full: bool
    generator_ready: bool
    device: th.device
    observations: np.ndarray | dict[str, np.ndarray]
    actions: np.ndarray
    values: np.ndarray
    log_probs: np.ndarray
    advantages: np.ndarray
    returns: np.ndarray
    episode_starts: np.ndarray

    def __init__(
        self,
        buffer_size: int,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        device: th.device | str = "auto",
        gae_lambda: float = 1,
        gamma: float = 0.99,
        n_envs: int = 1,
        hidden_size: int = 256,
        encoded_action_dim: int = 1,
    ):
        self.hidden_size, self.encoded_action_dim = hidden_size, encoded_action_dim
        super().__init__(buffer_size, observation_space, action_space, device, gae_lambda, gamma, n_envs)  # type: ignore[call-arg]

    def reset(self) -> None:
        """Reset SB3's fields and also the AIS ones (hidden states, previous actions, raw rewards, next observations)."""
        super().reset()  # type: ignore[misc]
        # The recurrent fields stay on the model's device (tensors): the rollout writes them without a host copy.
        self.hidden_before = th.zeros((self.buffer_size, self.n_envs, self.hidden_size), device=self.device)
        self.previous_actions = th.zeros((self.buffer_size, self.n_envs, self.encoded_action_dim), device=self.device)
        self.ais_rewards = np.zeros((self.buffer_size, self.n_envs), dtype=np.float32)
        # s_{t+1} where it is not the next step's observation: terminal observations (flat index (pos, env) of the
        # step that ended the episode -> observation) and the observations after the rollout's last step.
        self.terminal_observations: dict[tuple[int, int], np.ndarray | dict[str, np.ndarray]] = {}
        self.final_observations: np.ndarray | dict[str, np.ndarray] | None = None
        self._next_index: np.ndarray | None = None
        self._next_extra: np.ndarray | dict[str, np.ndarray] | None = None
        self.layout: SequenceLayout | None = None
        self.episode_segments: SequenceLayout | None = None

    def resize_hidden(self, hidden_size: int) -> None:
        """
        Size the hidden-state field for another GRU (and empty the buffer).

        :param hidden_size: the GRU's hidden size
        """
        self.hidden_size = hidden_size
        self.reset()

    def add_ais_fields(
        self,
        hidden_before: th.Tensor,
        previous_actions: th.Tensor,
        ais_rewards: np.ndarray,
        next_obs: np.ndarray | dict,
        dones: np.ndarray,
    ) -> None:
        """
        Store the AIS fields of the step about to be added with ``add()`` (call it first).

        :param hidden_before: h_{t-1} after the episode-start reset, shape ``(n_envs, hidden_size)``
        :param previous_actions: encoded a_{t-1} after the reset, shape ``(n_envs, action_dim)``
        :param ais_rewards: r_t as given by the (possibly normalised) environment, shape ``(n_envs,)``
        :param next_obs: true next observation s_{t+1} (terminal observation where the episode ended)
        :param dones: where the episode ended at this step, shape ``(n_envs,)``
        """
        self.hidden_before[self.pos] = hidden_before
        self.previous_actions[self.pos] = previous_actions
        self.ais_rewards[self.pos] = ais_rewards
        for env in np.flatnonzero(dones):
            self.terminal_observations[(self.pos, int(env))] = _copy(select_observations(next_obs, env))
        # Kept for the last step only: afterwards the next observation is the next step's.
        self.final_observations = _copy(next_obs)

    def _prepare_next_observations(self) -> None:
        """Map every flat step to where its s_{t+1} lies: the next row of ``observations`` or an extra stored one."""
        assert self.final_observations is not None
        n_steps, n_envs = self.buffer_size, self.n_envs
        # Env-major flat index of (t, e) is e * n_steps + t; its next step is the following index.
        next_index = np.arange(n_steps * n_envs) + 1
        # Views of the rows: _stack copies them below.
        extras = [(env * n_steps + n_steps - 1, select_observations(self.final_observations, env)) for env in range(n_envs)]
        extras += [(env * n_steps + pos, obs) for (pos, env), obs in self.terminal_observations.items()]
        for k, (flat, _) in enumerate(extras):  # terminal observations come last and win over the final ones
            next_index[flat] = -(k + 1)
        self._next_index = next_index
        self._next_extra = _stack([obs for _, obs in extras])

    def next_observations_of(self, flat: np.ndarray) -> np.ndarray | dict[str, np.ndarray]:
        """
        The true s_{t+1} of the given flat (env-major) steps, after ``prepare_sequences``.

        :param flat: flat step indices
        :return: next observations, as the observations are stored
        """
        assert self._next_index is not None and self._next_extra is not None, "call prepare_sequences() first"
        index = self._next_index[flat]
        stored = index < 0
        return _merge(self.observations, np.where(stored, 0, index), self._next_extra, -index[stored] - 1, stored)

    def _flatten_all(self) -> None:
        # SB3's swap_and_flatten, (n_steps, n_envs, ...) -> env-major (n_envs * n_steps, ...): its swapaxes and
        # reshape are also tensor methods, so it flattens the device fields too.
        if isinstance(self.observations, dict):
            for key in self.observations:
                self.observations[key] = self.swap_and_flatten(self.observations[key])  # type: ignore[attr-defined]
        else:
            self.observations = self.swap_and_flatten(self.observations)  # type: ignore[attr-defined]
        sb3_fields = ("actions", "values", "log_probs", "advantages", "returns")
        for name in (*sb3_fields, "ais_rewards", "hidden_before", "previous_actions"):
            self.__dict__[name] = self.swap_and_flatten(self.__dict__[name])  # type: ignore[attr-defined]

    def prepare_sequences(self, sequence_length: int) -> None:
        """
        Cut the full rollout into training sequences and into episode segments, then flatten every field env-major.

        Idempotent within a rollout: the first call does the work.

        :param sequence_length: longest training sequence (truncated backpropagation length)
        """
        assert self.full, "the rollout buffer must be full before sampling"
        if self.generator_ready:
            return
        # Both layouts are cut on the (n_steps, n_envs) episode starts, before flattening env-major. Episode segments
        # are sequences that only end at episode starts (or at the rollout's ends): the GRU runs over them to recompute
        # the hidden state at every step with the current parameters.
        self.layout = build_sequences(self.episode_starts, sequence_length)
        self.episode_segments = build_sequences(self.episode_starts, self.buffer_size)
        self._flatten_all()
        self._prepare_next_observations()
        self.generator_ready = True

    def set_hidden_before(self, hidden_before: th.Tensor) -> None:
        """
        Replace the stored h_{t-1} of every step (flat, env-major), e.g. by states recomputed with the current GRU.

        :param hidden_before: shape ``(n_steps * n_envs, hidden_size)``
        """
        assert self.generator_ready, "call prepare_sequences() first"
        if hidden_before.shape != self.hidden_before.shape:
            raise ValueError(f"hidden_before has shape {hidden_before.shape}, expected {self.hidden_before.shape}")
        self.hidden_before = hidden_before.to(self.device, th.float32)

    def sequence_samples(self, layout: SequenceLayout, sequence_ids: np.ndarray) -> AISRolloutBufferSamples:
        """
        The fields of the given sequences of ``layout`` (after ``prepare_sequences``).

        :param layout: ``self.layout`` or ``self.episode_segments``
        :param sequence_ids: which sequences
        :return: the samples, valid steps in sequence-major order
        """
        inputs, flat = self._sequence_inputs(layout, sequence_ids)
        return AISRolloutBufferSamples(
            **inputs._asdict(),
            **self.step_samples(flat)._asdict(),
            next_observations=self._to_torch_obs(self.next_observations_of(flat)),
            ais_rewards=self.to_torch(self.ais_rewards[flat].flatten()),  # type: ignore[attr-defined]
        )

    def step_samples(self, indices: np.ndarray) -> PPOSamples:
        """
        PPO's fields of the given flat (env-major) steps (after ``prepare_sequences``).

        :param indices: flat step indices
        :return: the steps' actions, rollout values and log-probabilities, advantages and returns
        """
        return PPOSamples(
            actions=self.to_torch(self.actions[indices]),  # type: ignore[attr-defined]
            old_values=self.to_torch(self.values[indices].flatten()),  # type: ignore[attr-defined]
            old_log_prob=self.to_torch(self.log_probs[indices].flatten()),  # type: ignore[attr-defined]
            advantages=self.to_torch(self.advantages[indices].flatten()),  # type: ignore[attr-defined]
            returns=self.to_torch(self.returns[indices].flatten()),  # type: ignore[attr-defined]
        )

    def sequence_inputs(self, layout: SequenceLayout, sequence_ids: np.ndarray) -> SequenceInputs:
        """
        Only what the GRU reads for the given sequences (for the no-grad pass over the whole rollout).

        :param layout: ``self.layout`` or ``self.episode_segments``
        :param sequence_ids: which sequences
        :return: the GRU's inputs, valid steps in sequence-major order
        """
        return self._sequence_inputs(layout, sequence_ids)[0]

    def _sequence_inputs(self, layout: SequenceLayout, sequence_ids: np.ndarray) -> tuple[SequenceInputs, np.ndarray]:
        # The GRU's inputs, and the flat indices of the valid steps for gathering the other fields.
        indices, mask = padded_indices(layout, sequence_ids)
        flat = indices[mask]
        flat_indices = th.as_tensor(flat, device=self.device)
        inputs = SequenceInputs(
            observations=self._to_torch_obs(select_observations(self.observations, flat)),
            previous_actions=self.previous_actions[flat_indices],
            initial_hidden=self.hidden_before[th.as_tensor(indices[:, 0], device=self.device)],
            sequence_mask=th.as_tensor(mask, device=self.device),
            flat_indices=flat_indices,
        )
        return inputs, flat

    def sequence_minibatches(
        self, batch_size: int, sequence_length: int, rng: np.random.Generator
    ) -> Generator[AISRolloutBufferSamples, None, None]:
        """
        Shuffled minibatches of whole sequences with about ``batch_size`` steps each.

        :param batch_size: target number of steps per minibatch
        :param sequence_length: longest sequence (truncated backpropagation length)
        :param rng: random generator
        :return: a generator of the minibatches' samples
        """
        self.prepare_sequences(sequence_length)
        assert self.layout is not None
        for sequence_ids in minibatch_sequence_ids(self.layout, batch_size, rng):
            yield self.sequence_samples(self.layout, sequence_ids)

    def step_minibatches(self, batch_size: int, rng: np.random.Generator) -> Generator[np.ndarray, None, None]:
        """
        Flat (env-major) step indices in shuffled minibatches of ``batch_size``, as SB3's PPO samples its rollout.

        :param batch_size: steps per minibatch (the last one may be smaller)
        :param rng: random generator
        :return: a generator of arrays of flat step indices
        """
        order = rng.permutation(self.buffer_size * self.n_envs)
        for begin in range(0, len(order), batch_size):
            yield order[begin : begin + batch_size]

    def _to_torch_obs(self, observations: np.ndarray | dict[str, np.ndarray]) -> th.Tensor | TensorDict:
        if isinstance(observations, dict):
            return {key: self.to_torch(obs) for key, obs in observations.items()}  # type: ignore[attr-defined]
        return self.to_torch(observations)  # type: ignore[attr-defined]


class AISRolloutBuffer(_AISStorage, RolloutBuffer):
    """
    ``RolloutBuffer`` with the AIS fields, for array observations.

    :param buffer_size: Number of steps per env (n_steps)
    :param observation_space: Observation space
    :param action_space: Action space
    :param device: PyTorch device
    :param gae_lambda: GAE λ
    :param gamma: Discount factor
    :param n_envs: Number of parallel environments
    :param hidden_size: GRU hidden size
    :param encoded_action_dim: Size of the encoded action (one-hot for discrete actions)
    """


class AISDictRolloutBuffer(_AISStorage, DictRolloutBuffer):
    """
    ``DictRolloutBuffer`` with the AIS fields, for Dict observations. Parameters as ``AISRolloutBuffer``.
    """


def select_observations(
    obs: np.ndarray | dict[str, np.ndarray], index: int | list[int] | np.ndarray
) -> np.ndarray | dict[str, np.ndarray]:
    """
    Rows of an array observation, or of every entry of a Dict one.

    :param obs: observations, batch first (an array, or a dict of arrays)
    :param index: which rows (an int: a view of one row, as NumPy indexing gives it)
    :return: ``obs[index]``, with the structure of ``obs``
    """
    if isinstance(obs, dict):
        return {key: value[index] for key, value in obs.items()}
    return obs[index]


def _copy(obs: np.ndarray | dict[str, np.ndarray]) -> np.ndarray | dict[str, np.ndarray]:
    if isinstance(obs, dict):
        return {key: np.array(value) for key, value in obs.items()}
    return np.array(obs)


def _stack(rows: list) -> np.ndarray | dict[str, np.ndarray]:
    if isinstance(rows[0], dict):
        return {key: np.stack([row[key] for row in rows]) for key in rows[0]}
    return np.stack(rows)


def _merge(
    observations: np.ndarray | dict[str, np.ndarray],
    rows: np.ndarray,
    extra: np.ndarray | dict[str, np.ndarray],
    extra_rows: np.ndarray,
    use_extra: np.ndarray,
) -> np.ndarray | dict[str, np.ndarray]:
    """``observations[rows]`` with the entries where ``use_extra`` taken from ``extra[extra_rows]`` instead."""
    if isinstance(observations, dict):
        assert isinstance(extra, dict)
        return {key: _merge(observations[key], rows, extra[key], extra_rows, use_extra) for key in observations}  # type: ignore[misc]
    result = observations[rows]
    result[use_extra] = np.asarray(extra)[extra_rows].reshape(result[use_extra].shape)
    return result


def next_observations_from_step(
    new_obs: np.ndarray | dict[str, np.ndarray], dones: np.ndarray, infos: list[dict]
) -> np.ndarray | dict[str, np.ndarray]:
    """
    The true s_{t+1} of every env after ``VecEnv.step``: the terminal observation where the episode ended (SB3
    puts it in ``infos``; VecNormalize normalises it as it normalises ``new_obs``), else the new observation.

    :param new_obs: observations returned by ``step`` (reset observations where ``dones``)
    :param dones: episode ends
    :param infos: infos returned by ``step``
    :return: next observations, same structure as ``new_obs``
    """
    ended = np.flatnonzero(dones)
    if len(ended) == 0:
        return new_obs
    for idx in ended:
        if "terminal_observation" not in infos[idx]:
            raise KeyError(f"env {idx} ended an episode without 'terminal_observation' in its info (not an SB3 VecEnv?)")
    if isinstance(new_obs, dict):
        result = {key: value.copy() for key, value in new_obs.items()}
        for idx in ended:
            for key in result:
                result[key][idx] = infos[idx]["terminal_observation"][key]
        return result
    result_array = new_obs.copy()
    for idx in ended:
        result_array[idx] = infos[idx]["terminal_observation"]
    return result_array
