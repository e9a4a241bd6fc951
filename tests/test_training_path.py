"""The update's training path: fresh sequence-start states, the two optimisers' clipping, rates and minibatches."""

import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env

from sb3_ais import AISPPO
from sb3_ais.ais_ppo.policies import AISGRUPolicy
from tests.conftest import FAST
from tests.helpers import SpaceEnv


def _step_by_step_states(model: AISPPO) -> tuple[th.Tensor, th.Tensor]:
    """h_{t-1} and z_t of every rollout step (one env), recomputed one step at a time with the current GRU."""
    buffer = model.rollout_buffer
    device = model.device
    obs = th.as_tensor(buffer.observations, device=device)
    previous_actions = buffer.previous_actions.to(device)
    hidden = buffer.hidden_before[:1].to(device)  # the state the rollout started from
    befores, outputs = [], []
    with th.no_grad():
        for t in range(len(obs)):
            if t > 0 and buffer.episode_starts[t]:
                hidden = th.zeros_like(hidden)
            befores.append(hidden)
            hidden = model.policy.gru_step(obs[t : t + 1], hidden, previous_actions[t : t + 1])
            outputs.append(hidden)
    return th.cat(befores).cpu(), th.cat(outputs)


def test_exact_sequence_start_states_match_step_by_step_recomputation(device):
    model = AISPPO("AISGRUPolicy", "Pendulum-v1", seed=0, sequence_start_states="exact", device=device, **FAST).learn(
        FAST["n_steps"]
    )
    # learn() ran one update, so the GRU has moved since the rollout; the states the rollout stored are stale.
    stale = model.rollout_buffer.hidden_before.cpu().numpy().copy()  # a copy: on CPU .numpy() shares the memory
    ais, _ = model.encode_rollout()
    reference_before, reference_ais = _step_by_step_states(model)
    assert th.allclose(ais, reference_ais, atol=1e-5)
    assert np.allclose(model.rollout_buffer.hidden_before.cpu().numpy(), reference_before.numpy(), atol=1e-5)
    assert not np.allclose(stale, reference_before.numpy(), atol=1e-3)
    assert ais.device.type == th.device(device).type


def test_chained_sequence_start_states_converge_to_the_exact_ones():
    model = AISPPO("AISGRUPolicy", "Pendulum-v1", seed=0, **FAST).learn(FAST["n_steps"])
    reference_before, reference_ais = _step_by_step_states(model)
    n_sequences = model.rollout_buffer.layout.n_sequences  # 64 steps in sequences of 8 (Pendulum never resets here)
    errors = []
    for _ in range(n_sequences):
        ais, _ = model.encode_rollout()
        errors.append(np.abs(model.rollout_buffer.hidden_before.cpu().numpy() - reference_before.numpy()).max())
    # Each pass makes one more sequence exact: the stale states of the rollout are gone after n_sequences passes.
    assert errors[0] > 1e-3 and errors[-1] < 1e-5
    assert th.allclose(ais, reference_ais, atol=1e-5)


def test_stored_sequence_start_states_are_left_as_the_rollout_stored_them():
    model = AISPPO("AISGRUPolicy", "Pendulum-v1", seed=0, sequence_start_states="stored", **FAST)
    captured = {}

    class Capture(BaseCallback):
        def _on_rollout_end(self) -> None:
            # A copy: on CPU .numpy() is a view of the buffer, which would follow any in-place overwrite.
            captured["hidden_before"] = self.model.rollout_buffer.hidden_before.cpu().numpy().copy()

        def _on_step(self) -> bool:
            return True

    model.learn(FAST["n_steps"], callback=Capture())
    stored = captured["hidden_before"][:, 0]  # (n_steps, n_envs=1, hidden) before flattening
    assert np.array_equal(model.rollout_buffer.hidden_before.cpu().numpy(), stored)


class _RolloutStart(BaseCallback):
    """The state each env's rollout started from, as collected: h_{-1} and a_{-1} (zero where an episode starts)."""

    def _on_rollout_end(self) -> None:
        buffer = self.model.rollout_buffer
        self.hidden = buffer.hidden_before[0].clone()  # (n_envs, hidden) before flattening
        self.previous_action = buffer.previous_actions[0].clone()

    def _on_step(self) -> bool:
        return True


def _reference_ais(model, rollout_start, restart_at=None, restart_states=None):
    """
    z_t of every rollout step recomputed with the policy's single-step GRU, all envs together one step at a time:
    from the rollout's start states, reset at episode starts, with a_{t-1} the executed (clipped) previous action.
    Where ``restart_at`` (flat env-major mask) is set, the step starts from ``restart_states`` instead of the carried
    state (the training sequences' start states); unless it starts an episode.

    :return: ``(z_t, carried h_{t-1})``, flat env-major; the carried state is the one the step-by-step loop reaches
    """
    buffer, policy = model.rollout_buffer, model.policy
    n_envs, n_steps = model.n_envs, model.n_steps
    as_steps = lambda flat: flat.reshape(n_envs, n_steps, *flat.shape[1:]).transpose(0, 1)  # noqa: E731
    obs = as_steps(th.as_tensor(buffer.observations))
    actions = as_steps(th.as_tensor(np.clip(buffer.actions, -1, 1)))
    starts = th.as_tensor(buffer.episode_starts, dtype=th.float32)  # (n_steps, n_envs): never flattened
    hidden, previous_action = rollout_start.hidden, rollout_start.previous_action
    outputs, carried = [], []
    with th.no_grad():
        for t in range(n_steps):
            carried.append(hidden * (1 - starts[t]).unsqueeze(1))
            if restart_at is not None:
                hidden = th.where(as_steps(th.as_tensor(restart_at))[t].unsqueeze(1), as_steps(restart_states)[t], hidden)
            hidden = policy.gru_step(obs[t], hidden, previous_action, episode_starts=starts[t])
            outputs.append(hidden)
            previous_action = actions[t]
    flat = lambda steps: th.stack(steps).transpose(0, 1).reshape(n_envs * n_steps, -1)  # noqa: E731
    return flat(outputs), flat(carried)


@pytest.mark.parametrize("sequence_start_states", ["exact", "chained", "stored"])
def test_encode_rollout_matches_the_single_step_gru_over_several_envs_with_resets(sequence_start_states):
    n_envs, box = 3, spaces.Box(-1, 1, (3,), np.float32)
    env = make_vec_env(lambda: SpaceEnv(box, spaces.Box(-1, 1, (1,), np.float32)), n_envs=n_envs)
    model = AISPPO("AISGRUPolicy", env, seed=0, sequence_start_states=sequence_start_states, **FAST)
    rollout_start = _RolloutStart()
    # Two updates: the second rollout starts mid-episode from the states the first one left, and the GRU has moved
    # since the second rollout stored its states.
    model.learn(2 * FAST["n_steps"] * n_envs, callback=rollout_start)
    buffer = model.rollout_buffer
    starts = buffer.episode_starts
    assert starts.shape == (FAST["n_steps"], n_envs)
    assert all(starts[1:, env].any() for env in range(n_envs))  # every env resets inside the rollout
    mid_episode = ~starts[0].astype(bool)
    assert mid_episode.any() and rollout_start.hidden[th.as_tensor(mid_episode)].abs().min() > 0
    before = buffer.hidden_before.clone()

    ais, features = model.encode_rollout()
    exact_ais, exact_before = _reference_ais(model, rollout_start)
    np.testing.assert_allclose(features.numpy(), buffer.observations, atol=0)  # features(s_t) = s_t, env-major
    if sequence_start_states == "exact":
        reference, expected_before = exact_ais, exact_before
        assert not th.allclose(before, exact_before, atol=1e-3)  # stale: recomputation is needed
    else:
        # From the start states held before the call at every training sequence's first step.
        restart_at = np.zeros(len(ais), dtype=bool)
        restart_at[buffer.layout.starts] = True
        reference, carried = _reference_ais(model, rollout_start, restart_at, before)
        expected_before = carried if sequence_start_states == "chained" else before
        assert not th.allclose(reference, exact_ais, atol=1e-3)  # the start states matter: not the exact ones
    assert th.allclose(ais, reference, atol=1e-5)
    assert th.allclose(buffer.hidden_before, expected_before, atol=1e-5)


@pytest.mark.parametrize("actor_critic_input", ["ais", "ais_and_features"])
def test_first_epoch_reproduces_the_rollout_log_probs_and_values(actor_critic_input):
    model = AISPPO(
        "AISGRUPolicy",
        "Pendulum-v1",
        seed=0,
        **{**FAST, "policy_kwargs": dict(gru_hidden_size=16, actor_critic_input=actor_critic_input)},
    )
    model._setup_learn(FAST["n_steps"])

    class Nothing(BaseCallback):
        def _on_step(self) -> bool:
            return True

    callback = Nothing()
    callback.init_callback(model)
    assert model.collect_rollouts(model.env, callback, model.rollout_buffer, FAST["n_steps"])
    ais, features = model.encode_rollout()  # what PPO's first epoch reads
    buffer = model.rollout_buffer
    with th.no_grad():
        values, log_prob, _ = model.policy.evaluate_actions_on_ais(ais, th.as_tensor(buffer.actions), features)
    assert np.allclose(log_prob.numpy(), buffer.log_probs.flatten(), atol=1e-4)  # PPO ratio 1
    assert np.allclose(values.flatten().numpy(), buffer.values.flatten(), atol=1e-4)


def test_ais_gradients_are_not_clipped_by_default_and_clipped_when_asked(monkeypatch):
    calls: list[tuple[int, float]] = []
    clip = th.nn.utils.clip_grad_norm_

    def recording_clip(parameters, max_norm, *args, **kwargs):
        parameters = list(parameters)
        calls.append((len(parameters), max_norm))
        return clip(parameters, max_norm, *args, **kwargs)

    monkeypatch.setattr(th.nn.utils, "clip_grad_norm_", recording_clip)
    for ais_max_grad_norm in (None, 3.0):
        calls.clear()
        model = AISPPO("AISGRUPolicy", "Pendulum-v1", seed=0, ais_max_grad_norm=ais_max_grad_norm, **FAST)
        n_ais = len(model.policy.ais_parameters())
        model.learn(FAST["n_steps"])
        ais_clips = [norm for n_params, norm in calls if n_params == n_ais]
        ppo_clips = [norm for n_params, norm in calls if n_params == len(model.policy.ppo_parameters())]
        assert ppo_clips and set(ppo_clips) == {model.max_grad_norm}
        # No bound is an infinite one (the call still gives the norm that is logged).
        assert ais_clips and set(ais_clips) == {float("inf") if ais_max_grad_norm is None else 3.0}


def test_ais_learning_rate_is_set_at_construction_and_after_loading(tmp_path):
    model = AISPPO("AISGRUPolicy", "Pendulum-v1", learning_rate=3e-4, ais_learning_rate=2e-3, **FAST)
    assert model.policy.ais_optimizer.param_groups[0]["lr"] == pytest.approx(2e-3)
    assert model.policy.optimizer.param_groups[0]["lr"] == pytest.approx(3e-4)
    model.save(tmp_path / "model")
    loaded = AISPPO.load(tmp_path / "model")
    assert loaded.policy.ais_optimizer.param_groups[0]["lr"] == pytest.approx(2e-3)


def test_ais_and_ppo_run_on_their_own_minibatches_and_epochs():
    steps = {"ppo": 0, "ais": 0}
    model = AISPPO(
        "AISGRUPolicy",
        "Pendulum-v1",
        seed=0,
        n_steps=64,
        batch_size=16,
        n_epochs=3,
        ais_batch_size=64,
        ais_n_epochs=5,
        sequence_length=8,
        policy_kwargs=dict(gru_hidden_size=16),
    )
    for name, optimizer in (("ppo", model.policy.optimizer), ("ais", model.policy.ais_optimizer)):
        step = optimizer.step

        def counted(*args, _step=step, _name=name, **kwargs):
            steps[_name] += 1
            return _step(*args, **kwargs)

        optimizer.step = counted
    model.learn(64)
    assert steps["ppo"] == 3 * (64 // 16)  # plain step minibatches, as SB3's PPO
    assert steps["ais"] == 5 * 1  # one minibatch of whole sequences holding the 64 steps, 5 epochs


def test_undetached_ais_rejects_separate_ais_minibatches():
    with pytest.raises(ValueError, match="ais_batch_size and ais_n_epochs"):
        AISPPO(
            "AISGRUPolicy",
            "Pendulum-v1",
            ais_n_epochs=3,
            **{**FAST, "policy_kwargs": dict(gru_hidden_size=16, detach_ais=False)},
        )


def test_callback_stopping_the_rollout_keeps_the_state_in_step_with_the_last_observation():
    class StopAfter(BaseCallback):
        def __init__(self, n: int):
            super().__init__()
            self.n, self.new_hidden = n, []

        def _on_step(self) -> bool:
            self.new_hidden.append(self.locals["hidden"].clone())
            return len(self.new_hidden) < self.n

    env = make_vec_env("Pendulum-v1", n_envs=1, seed=0)
    model = AISPPO("AISGRUPolicy", env, seed=0, **FAST)
    callback = StopAfter(5)
    model.learn(FAST["n_steps"], callback=callback)
    # SB3 leaves _last_obs at the observation of the 5th step (its step ran, its transition was dropped), so the
    # state to continue from is the one before that step: z after the 4th step, with the 4th action.
    hidden, previous_action = model._last_gru_state
    assert th.allclose(hidden, callback.new_hidden[3])
    assert previous_action.abs().sum() > 0
    with th.no_grad():
        recomputed = model.policy.gru_step(th.as_tensor(model._last_obs), hidden, previous_action)
    assert th.allclose(recomputed, callback.new_hidden[4], atol=1e-6)


def test_encode_rollout_runs_the_extractor_in_chunks_with_the_same_result(monkeypatch):
    from sb3_ais.ais_ppo import sequence_passes as module

    # "stored" leaves the start states as they are, so that the two passes start from the same ones.
    model = AISPPO("AISGRUPolicy", "Pendulum-v1", seed=0, sequence_start_states="stored", **FAST)
    model.learn(FAST["n_steps"])
    whole_ais, whole_features = model.encode_rollout()
    calls = []
    extract = model.policy.extract_features
    monkeypatch.setattr(model.policy, "extract_features", lambda obs: calls.append(len(obs)) or extract(obs))
    monkeypatch.setattr(module, "ENCODE_CHUNK_SIZE", 24)
    chunked_ais, chunked_features = model.encode_rollout()
    assert calls == [24, 24, 16]  # 64 steps in chunks of 24
    th.testing.assert_close(chunked_ais, whole_ais)
    th.testing.assert_close(chunked_features, whole_features)


class _SmallGRUPolicy(AISGRUPolicy):
    """A policy class whose own default GRU size is not the base class's 256."""

    def __init__(self, *args, gru_hidden_size: int = 12, **kwargs):
        super().__init__(*args, gru_hidden_size=gru_hidden_size, **kwargs)


def test_the_buffer_takes_the_gru_size_of_the_built_policy(tmp_path):
    # No gru_hidden_size in policy_kwargs: the buffer must not fall back to 256 while the policy's GRU has 12.
    settings = {**FAST, "policy_kwargs": {}}
    model = AISPPO(_SmallGRUPolicy, "Pendulum-v1", seed=0, **settings).learn(2 * FAST["n_steps"])
    assert model.policy.gru_hidden_size == 12
    assert model.rollout_buffer.hidden_before.shape[-1] == 12
    model.save(tmp_path / "model")
    loaded = AISPPO.load(tmp_path / "model", env=model.get_env())
    loaded.learn(FAST["n_steps"], reset_num_timesteps=False)
    assert loaded.rollout_buffer.hidden_before.shape[-1] == 12
