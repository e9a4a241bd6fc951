import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from stable_baselines3.common.env_util import make_vec_env

from sb3_ais.common.policies import AISActorCriticPolicy
from sb3_ais.common.sequences import (
    SequenceLayout,
    build_sequences,
    minibatch_sequence_ids,
    padded_indices,
    scatter_to_sequences,
)


def test_build_sequences_cuts_at_episode_starts_and_length():
    starts = np.zeros((10, 2))
    starts[4, 0] = 1  # env 0: episodes [0, 4) and [4, 10)
    starts[0, 1] = 1  # env 1: one episode [0, 10)
    layout = build_sequences(starts, sequence_length=4)
    # env 0: [0,4), [4,8), [8,10); env 1 (offset 10): [10,14), [14,18), [18,20)
    assert layout.starts.tolist() == [0, 4, 8, 10, 14, 18]
    assert layout.lengths.tolist() == [4, 4, 2, 4, 4, 2]


def test_build_sequences_covers_every_step_once():
    rng = np.random.default_rng(0)
    starts = (rng.random((50, 3)) < 0.15).astype(np.float32)
    layout = build_sequences(starts, sequence_length=7)
    covered = np.concatenate([np.arange(s, s + n) for s, n in zip(layout.starts, layout.lengths)])
    assert sorted(covered.tolist()) == list(range(150))
    assert layout.lengths.max() <= 7
    # No episode start inside a sequence: only at its first step.
    flat_starts = starts.T.reshape(-1)
    for s, n in zip(layout.starts, layout.lengths):
        assert not flat_starts[s + 1 : s + n].any()


def test_padded_indices_and_mask():
    layout = build_sequences(np.zeros((5, 1)), sequence_length=3)
    indices, mask = padded_indices(layout, np.array([1, 0]))
    assert indices.tolist() == [[3, 4, 3], [0, 1, 2]]
    assert mask.tolist() == [[True, True, False], [True, True, True]]


def test_minibatches_partition_sequences():
    rng = np.random.default_rng(1)
    layout = build_sequences((rng.random((64, 2)) < 0.1).astype(np.float32), sequence_length=8)
    batches = minibatch_sequence_ids(layout, batch_size=32, rng=rng)
    assert sorted(np.concatenate(batches).tolist()) == list(range(layout.n_sequences))
    sizes = [int(layout.lengths[b].sum()) for b in batches]
    assert all(32 - 8 < size < 32 + 8 for size in sizes[:-1])
    assert len(batches) == -(-128 // 32)  # SB3's count of minibatches


def test_scatter_to_sequences_roundtrip_and_error():
    mask = th.tensor([[True, True, False], [True, False, False]])
    values = th.arange(6.0).reshape(3, 2)
    padded = scatter_to_sequences(values, mask)
    assert padded.shape == (2, 3, 2)
    assert th.equal(padded[mask], values)
    assert th.equal(padded[~mask], th.zeros(3, 2))
    with pytest.raises(ValueError, match="valid steps"):
        scatter_to_sequences(values[:2], mask)


def _random_rollout(n_steps=24, n_envs=3, seed=0):
    rng = np.random.default_rng(seed)
    starts = (rng.random((n_steps, n_envs)) < 0.12).astype(np.float32)
    starts[0, 0] = 1  # env 0 begins with a reset, envs 1, 2 continue an episode from a stored state
    obs = th.as_tensor(rng.normal(size=(n_steps, n_envs, 3)), dtype=th.float32)
    actions = th.as_tensor(rng.normal(size=(n_steps, n_envs, 2)), dtype=th.float32)
    return starts, obs, actions


def _policy():
    th.manual_seed(0)
    obs_space = spaces.Box(-np.inf, np.inf, (3,), np.float32)
    act_space = spaces.Box(-1, 1, (2,), np.float32)
    return AISActorCriticPolicy(obs_space, act_space, lambda _: 1e-3, gru_hidden_size=8)


def _step_by_step_reference(policy, starts, obs, actions, initial_hidden, detach_at=None):
    """Plain loop over time with resets at episode starts (and detached state at detach_at, for truncated BPTT)."""
    n_steps, n_envs = starts.shape
    hidden = initial_hidden
    previous_action = th.zeros(n_envs, 2)
    outputs, hidden_before, previous_actions = [], [], []
    encoded = policy.action_encoder(actions.reshape(-1, 2)).reshape(n_steps, n_envs, -1)
    for t in range(n_steps):
        start = th.as_tensor(starts[t])
        keep = (1 - start).unsqueeze(1)
        hidden, previous_action = hidden * keep, previous_action * keep
        if detach_at is not None:
            cut = th.as_tensor(detach_at[t]).unsqueeze(1)
            hidden = th.where(cut, hidden.detach(), hidden)
        hidden_before.append(hidden.detach())
        previous_actions.append(previous_action)
        hidden = policy.gru_step(obs[t], hidden, previous_action)
        outputs.append(hidden)
        previous_action = encoded[t]
    stack = th.stack  # (n_steps, n_envs, ...) -> env-major flat like SB3's swap_and_flatten
    flat = lambda x: stack(x).transpose(0, 1).reshape(n_envs * n_steps, -1)  # noqa: E731
    return flat(outputs), flat(hidden_before), flat(previous_actions)


def _fast_path(policy, starts, obs, hidden_before, previous_actions, sequence_length):
    n_steps, n_envs = starts.shape
    layout = build_sequences(starts, sequence_length)
    indices, mask = padded_indices(layout, np.arange(layout.n_sequences))
    flat_obs = obs.transpose(0, 1).reshape(n_envs * n_steps, -1)
    valid = indices[mask]
    mask_t = th.as_tensor(mask)
    features = scatter_to_sequences(policy.extract_features(flat_obs[valid]), mask_t)
    prev = scatter_to_sequences(previous_actions[valid], mask_t)
    ais = policy.history_encoder.sequences(features, prev, hidden_before[indices[:, 0]])[mask_t]
    result = th.empty_like(ais)
    result[th.as_tensor(valid)] = ais
    return result, layout


@pytest.mark.parametrize("sequence_length", [1000, 5])
def test_fast_path_matches_step_by_step_reference(sequence_length):
    policy = _policy()
    starts, obs, actions = _random_rollout()
    initial_hidden = th.randn(3, 8)
    n_steps, n_envs = starts.shape
    layout = build_sequences(starts, sequence_length)
    detach_at = np.zeros((n_steps, n_envs), dtype=bool)
    for s in layout.starts:
        detach_at[s % n_steps, s // n_steps] = True

    reference, hidden_before, previous_actions = _step_by_step_reference(
        policy, starts, obs, actions, initial_hidden, detach_at if sequence_length < n_steps else None
    )
    weights = th.randn_like(reference)
    (reference * weights).sum().backward()
    reference_grads = [p.grad.clone() for p in policy.gru.parameters()]
    policy.zero_grad()

    fast, _ = _fast_path(policy, starts, obs, hidden_before, previous_actions, sequence_length)
    (fast * weights).sum().backward()
    fast_grads = [p.grad.clone() for p in policy.gru.parameters()]

    assert th.allclose(fast, reference.detach(), atol=1e-6)
    for g_fast, g_ref in zip(fast_grads, reference_grads):
        assert th.allclose(g_fast, g_ref, atol=1e-5)


def test_minibatches_mix_short_and_long_sequences():
    # Short sequences are mostly episode ends; a minibatch of only those (as length-sorted grouping gives) biases the
    # update, so every minibatch should hold a shuffled mix whose mean length is near the rollout's.
    rng = np.random.default_rng(2)
    layout = build_sequences((rng.random((512, 4)) < 0.05).astype(np.float32), sequence_length=32)
    for seed in range(5):
        batches = minibatch_sequence_ids(layout, 256, np.random.default_rng(seed))
        mean_lengths = [layout.lengths[b].mean() for b in batches[:-1]]  # the last minibatch may be small
        assert min(mean_lengths) > 0.6 * layout.lengths.mean(), mean_lengths


def test_sequences_longer_than_a_minibatch_get_minibatches_of_their_own():
    # sequence_length="episode": a whole episode segment may be longer than batch_size. Before issue 51 it took the
    # sequences after it into its minibatch (seed 3: one minibatch, one gradient step, instead of four).
    layout = SequenceLayout(starts=np.array([0, 100, 110, 120]), lengths=np.array([100, 10, 10, 8]))
    for seed in range(20):
        groups = minibatch_sequence_ids(layout, 32, np.random.default_rng(seed))
        assert sorted(np.concatenate(groups)) == [0, 1, 2, 3]
        assert [len(group) for group in groups] == [1, 1, 1, 1], (seed, groups)


def _minibatch_sizes(lengths: list[int], batch_size: int, seed: int) -> list[int]:
    starts = np.cumsum(lengths) - np.array(lengths)
    layout = SequenceLayout(starts=starts, lengths=np.array(lengths))
    groups = minibatch_sequence_ids(layout, batch_size, np.random.default_rng(seed))
    assert sorted(np.concatenate(groups)) == list(range(len(lengths)))
    return [int(layout.lengths[group].sum()) for group in groups]


@pytest.mark.parametrize(
    "lengths, batch_size",
    [
        ([100, 10, 10, 8], 32),
        ([10, 100, *[5] * 20], 32),  # 210 steps: 7 minibatches
        ([300, 200, 40, 3, 3, 3, 1], 64),  # 553 steps: 9 minibatches, but only 7 sequences
        ([64] * 8, 64),
        ([33] * 10 + [7], 32),  # every sequence a little longer than the minibatch
        ([8] * 20 + [5], 32),  # sequence_length 8: SB3's count, ceil(165 / 32) = 6
    ],
)
def test_an_epoch_has_a_number_of_minibatches_that_does_not_depend_on_the_shuffle(lengths, batch_size):
    expected = min(-(-sum(lengths) // batch_size), len(lengths))
    for seed in range(30):
        sizes = _minibatch_sizes(lengths, batch_size, seed)
        assert len(sizes) == expected, (seed, sizes)
        assert min(sizes) > 0


def test_a_long_sequences_minibatch_ends_with_it():
    lengths = [10, 100, *[5] * 20]
    for seed in range(30):
        starts = np.cumsum(lengths) - np.array(lengths)
        layout = SequenceLayout(starts=starts, lengths=np.array(lengths))
        groups = minibatch_sequence_ids(layout, 32, np.random.default_rng(seed))
        long_group = next(group for group in groups if 1 in group)
        assert long_group[-1] == 1, (seed, groups)  # nothing after the long sequence shares its minibatch


def test_whole_episode_sequences_are_cut_only_at_episode_starts_and_rollout_ends():
    from sb3_ais import AISPPO
    from tests.helpers import CounterEnv

    env = make_vec_env(lambda: CounterEnv(length=40), n_envs=2)
    model = AISPPO("AISGRUPolicy", env, n_steps=64, batch_size=32, n_epochs=1, sequence_length="episode", seed=0,
                   policy_kwargs=dict(gru_hidden_size=8))  # fmt: skip
    assert model.training_sequence_length == 64
    model.learn(256)
    buffer = model.rollout_buffer
    buffer.prepare_sequences(model.training_sequence_length)
    starts = buffer.episode_starts.T.reshape(-1).astype(bool)  # env-major, as the layout's flat indices
    cut_at = set(buffer.layout.starts.tolist())
    assert cut_at == {i for i in range(128) if starts[i] or i % 64 == 0}
    assert buffer.layout.lengths.max() > 32  # longer than the minibatch: it trains on a minibatch of its own
