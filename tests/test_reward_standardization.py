"""ais_standardize_rewards: the reward head learns (r - μ) / σ over the rollouts so far, and r̂ comes back in r's units."""

import numpy as np
import pytest
import torch as th

from sb3_ais import AISPPO
from sb3_ais.ais_ppo.sequence_passes import encode_sequence_batch
from tests.conftest import FAST


def _trained(standardize: bool) -> AISPPO:
    model = AISPPO("AISGRUPolicy", "Pendulum-v1", seed=0, ais_standardize_rewards=standardize, **FAST)
    return model.learn(2 * FAST["n_steps"])


def test_the_reward_loss_is_on_rewards_standardised_over_every_rollout_so_far():
    model = _trained(True)
    buffer = model.rollout_buffer
    statistics = model.ais_reward_statistics
    # Two rollouts of Pendulum's rewards (all negative, spread over several units): the running mean is theirs.
    assert statistics.count == pytest.approx(2 * FAST["n_steps"] + 1e-4) and statistics.mean < -1.0
    last = buffer.ais_rewards.reshape(-1)
    assert abs(float(statistics.mean) - last.mean()) < 3 * last.std() and statistics.var > 0.1
    batch = next(buffer.sequence_minibatches(FAST["batch_size"], model.training_sequence_length, np.random.default_rng(0)))
    ais, _, _ = encode_sequence_batch(model.policy, batch)
    _, reward_loss, _ = model.ais_losses(ais, batch)
    predicted = model.policy.predict_reward(ais, model.policy.action_encoder(batch.actions))
    standardised = (batch.ais_rewards - float(statistics.mean)) / float(np.sqrt(statistics.var + 1e-8))
    th.testing.assert_close(reward_loss, th.mean((predicted - standardised) ** 2))
    # r̂ in the env's units: the head's output turned back.
    back = model.predicted_rewards(ais, model.policy.action_encoder(batch.actions))
    th.testing.assert_close(back, predicted * float(np.sqrt(statistics.var + 1e-8)) + float(statistics.mean))


def test_the_statistics_take_the_rollout_before_its_first_ais_loss(monkeypatch):
    model = AISPPO("AISGRUPolicy", "Pendulum-v1", seed=0, ais_standardize_rewards=True, **FAST)
    counts = []
    losses = model.ais_losses

    def recording(*args, **kwargs):
        counts.append(float(model.ais_reward_statistics.count))
        return losses(*args, **kwargs)

    monkeypatch.setattr(model, "ais_losses", recording)
    model.learn(FAST["n_steps"])
    assert counts and all(count == pytest.approx(FAST["n_steps"] + 1e-4) for count in counts)


def test_without_it_the_reward_loss_is_the_papers_and_the_statistics_stay_unread():
    model = _trained(False)
    assert model.ais_reward_statistics.count == pytest.approx(1e-4)  # never updated
    batch = next(model.rollout_buffer.sequence_minibatches(FAST["batch_size"], 8, np.random.default_rng(0)))
    ais, _, _ = encode_sequence_batch(model.policy, batch)
    encoded = model.policy.action_encoder(batch.actions)
    _, reward_loss, _ = model.ais_losses(ais, batch)
    th.testing.assert_close(reward_loss, th.mean((model.policy.predict_reward(ais, encoded) - batch.ais_rewards) ** 2))
    th.testing.assert_close(model.predicted_rewards(ais, encoded), model.policy.predict_reward(ais, encoded))


def test_the_statistics_are_saved_with_the_model(tmp_path):
    model = _trained(True)
    model.save(tmp_path / "model.zip")
    loaded = AISPPO.load(tmp_path / "model.zip")
    assert loaded.ais_standardize_rewards is True
    saved, restored = model.ais_reward_statistics, loaded.ais_reward_statistics
    assert saved.count == pytest.approx(2 * FAST["n_steps"] + 1e-4) and saved.mean < -1.0  # not the fresh 0 and 1e-4
    assert (restored.count, restored.mean, restored.var) == (saved.count, saved.mean, saved.var)
    # The count weighs the rollouts to come against those before: both go on to the same statistics.
    rewards = np.linspace(-2.0, 0.0, FAST["n_steps"])
    saved.update(rewards)
    restored.update(rewards)
    assert (restored.count, restored.mean, restored.var) == (saved.count, saved.mean, saved.var)


def test_a_non_boolean_or_a_model_without_the_ais_loss_is_refused():
    with pytest.raises(ValueError, match="ais_standardize_rewards must be True or False, got 'yes'"):
        AISPPO("AISGRUPolicy", "Pendulum-v1", ais_standardize_rewards="yes", **FAST)
    fast = {**FAST, "policy_kwargs": dict(gru_hidden_size=16, detach_ais=False)}
    with pytest.raises(ValueError, match=r"\['ais_standardize_rewards'\] have no effect without the AIS loss"):
        AISPPO("AISGRUPolicy", "Pendulum-v1", ais_standardize_rewards=True, use_ais_loss=False, **fast)
