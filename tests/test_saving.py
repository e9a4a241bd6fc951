"""A shipped model saved and loaded keeps its VecNormalize statistics; evaluation envs take them, frozen."""

import numpy as np
import pytest
from stable_baselines3.common.vec_env import VecNormalize, unwrap_vec_normalize

from sb3_ais import load_shipped, make_shipped, save_shipped, shipped_hyperparameters

# Pendulum-v1 gets the `default` entry of ais_ppo.yml, which normalises observations and rewards; a small rollout.
ENV_ID = "Pendulum-v1"
SMALL = dict(n_steps=64, batch_size=32, n_epochs=1, sequence_length=8, policy_kwargs=dict(gru_hidden_size=16))


@pytest.fixture(scope="module")
def trained():
    """A shipped model trained 256 steps: its statistics are not the initial ones (mean 0, variance 1)."""
    model = make_shipped("ais_ppo", ENV_ID, seed=0, **SMALL).learn(256)
    statistics = model.get_vec_normalize_env()
    assert statistics.obs_rms.count > 256 and np.abs(statistics.obs_rms.mean).min() > 1e-3
    assert np.abs(statistics.obs_rms.var - 1).min() > 1e-3 and statistics.ret_rms.count > 256
    return model


def _raw_observations(n_steps=12, n_envs=1, seed=0):
    """Observations as the unnormalised env returns them (Pendulum's: cos, sin, angular velocity)."""
    space = shipped_hyperparameters("ais_ppo", ENV_ID).make_env(n_envs=1).observation_space
    space.seed(seed)
    return [np.stack([space.sample() for _ in range(n_envs)]) for _ in range(n_steps)]


def _acting(model, observations):
    """Deterministic actions and the recurrent states returned, along a sequence of (model-input) observations."""
    state, start, actions, hidden = None, np.ones(len(observations[0]), dtype=bool), [], []
    for obs in observations:
        action, state = model.predict(obs, state=state, episode_start=start, deterministic=True)
        start = np.zeros_like(start)
        actions.append(action)
        hidden.append(state.hidden)
    return np.array(actions), np.array(hidden)


def _normalised(model, observations):
    """The observations as the model's own env hands them to it."""
    return [model.get_vec_normalize_env().normalize_obs(obs) for obs in observations]


def _assert_same_statistics(actual: VecNormalize, expected: VecNormalize) -> None:
    for name in ("mean", "var", "count"):
        np.testing.assert_array_equal(getattr(actual.obs_rms, name), getattr(expected.obs_rms, name))
        np.testing.assert_array_equal(getattr(actual.ret_rms, name), getattr(expected.ret_rms, name))


def test_a_reloaded_shipped_model_acts_as_the_trained_one(trained, tmp_path):
    model_file = save_shipped(trained, tmp_path / "pendulum")
    assert model_file == tmp_path / "pendulum.zip" and model_file.is_file()
    assert (tmp_path / "pendulum" / "vecnormalize.pkl").is_file()  # rl-zoo's layout
    loaded = load_shipped("ais_ppo", ENV_ID, tmp_path / "pendulum.zip", n_envs=1, eval_env=True)
    _assert_same_statistics(loaded.get_vec_normalize_env(), trained.get_vec_normalize_env())

    # The same raw observations, each through its model's own env: the same actions and carried GRU states.
    raw = _raw_observations()
    actions, hidden = _acting(trained, _normalised(trained, raw))
    loaded_actions, loaded_hidden = _acting(loaded, _normalised(loaded, raw))
    np.testing.assert_array_equal(loaded_actions, actions)
    np.testing.assert_array_equal(loaded_hidden, hidden)
    assert np.abs(hidden[-1] - hidden[0]).max() > 1e-4  # the state moves: it is carried, not reset at every step
    # What a loaded model without its statistics would do (fresh ones): the trap, visibly different.
    fresh = shipped_hyperparameters("ais_ppo", ENV_ID).make_env(n_envs=1, eval_env=True)
    fresh_actions, _ = _acting(loaded, [fresh.normalize_obs(obs) for obs in raw])
    assert np.abs(fresh_actions - actions).max() > 1e-3

    # The loaded model's env hands it observations normalised by the trained statistics.
    env = loaded.get_env()
    obs = env.reset()
    np.testing.assert_array_equal(obs, trained.get_vec_normalize_env().normalize_obs(env.get_original_obs()))


def test_the_eval_env_takes_the_models_statistics_frozen_with_raw_rewards(trained, tmp_path):
    save_shipped(trained, tmp_path / "pendulum")
    settings = shipped_hyperparameters("ais_ppo", ENV_ID)
    training = trained.get_vec_normalize_env()
    sources = [trained, trained.get_env(), training, tmp_path / "pendulum" / "vecnormalize.pkl"]
    for source in sources:
        eval_env = settings.make_env(n_envs=1, seed=5, eval_env=True, statistics=source)
        assert isinstance(eval_env, VecNormalize) and not eval_env.training and not eval_env.norm_reward
        _assert_same_statistics(eval_env, training)
        assert eval_env.obs_rms is not training.obs_rms and eval_env.ret_rms is not training.ret_rms  # copies
        obs = eval_env.reset()
        np.testing.assert_array_equal(obs, training.normalize_obs(eval_env.get_original_obs()))
        for _ in range(20):
            obs, rewards, _, _ = eval_env.step(np.array([eval_env.action_space.sample()]))
            np.testing.assert_array_equal(obs, training.normalize_obs(eval_env.get_original_obs()))
            np.testing.assert_array_equal(rewards, eval_env.get_original_reward())  # no reward normalisation
        _assert_same_statistics(eval_env, training)  # stepping updated nothing

    # The training env goes on updating its own statistics; the eval env's copy stays where it was.
    eval_env = settings.make_env(n_envs=1, seed=5, eval_env=True, statistics=trained)
    count = training.obs_rms.count
    env = trained.get_env()
    for _ in range(5):
        env.step(np.array([env.action_space.sample()]))
    assert training.obs_rms.count == count + 5 and eval_env.obs_rms.count == count


def test_without_statistics_the_eval_env_has_fresh_ones():
    # As documented (what EvalCallback wants: it copies the training statistics in itself).
    eval_env = shipped_hyperparameters("ais_ppo", ENV_ID).make_env(n_envs=1, eval_env=True)
    np.testing.assert_array_equal(eval_env.obs_rms.mean, 0.0)
    np.testing.assert_array_equal(eval_env.obs_rms.var, 1.0)


def test_a_training_env_from_saved_statistics_updates_them(trained, tmp_path):
    save_shipped(trained, tmp_path / "pendulum")
    loaded = load_shipped("ais_ppo", ENV_ID, tmp_path / "pendulum", seed=1)
    statistics = loaded.get_vec_normalize_env()
    assert statistics.training and statistics.norm_reward
    _assert_same_statistics(statistics, trained.get_vec_normalize_env())
    count = statistics.obs_rms.count
    loaded.learn(64, reset_num_timesteps=False)
    assert statistics.obs_rms.count > count


def test_a_model_without_vecnormalize_saves_and_loads_without_statistics(tmp_path):
    config = tmp_path / "plain.yml"
    config.write_text("default: {normalize: false, n_steps: 64, batch_size: 32, n_epochs: 1, sequence_length: 8}\n")
    model = make_shipped("ais_ppo", ENV_ID, seed=0, config_file=config, policy_kwargs=dict(gru_hidden_size=8)).learn(64)
    assert model.get_vec_normalize_env() is None
    stale = tmp_path / "plain" / "vecnormalize.pkl"  # left by an earlier model saved to the same path
    stale.parent.mkdir()
    stale.write_bytes(b"")
    save_shipped(model, tmp_path / "plain")
    assert (tmp_path / "plain.zip").is_file() and not stale.exists()
    loaded = load_shipped("ais_ppo", ENV_ID, tmp_path / "plain", n_envs=1, eval_env=True, config_file=config)
    assert unwrap_vec_normalize(loaded.get_env()) is None
    raw = _raw_observations()
    np.testing.assert_array_equal(_acting(loaded, raw)[0], _acting(model, raw)[0])
    # The model (no VecNormalize) as the statistics of an env that does not normalise: nothing to copy.
    assert unwrap_vec_normalize(shipped_hyperparameters("ais_ppo", ENV_ID, config).make_env(statistics=model)) is None
    # Statistics beside a model of an entry that does not normalise were not this model's.
    stale.write_bytes(b"")
    with pytest.raises(ValueError, match=r"does not normalise, and .*vecnormalize\.pkl holds VecNormalize statistics"):
        load_shipped("ais_ppo", ENV_ID, tmp_path / "plain", config_file=config)


def test_missing_or_mismatched_statistics_are_clear_errors(trained, tmp_path):
    trained.save(tmp_path / "plain_save")  # model.save alone: no statistics
    expected = str(tmp_path / "plain_save" / "vecnormalize.pkl")
    with pytest.raises(FileNotFoundError, match="normalises, and there are no VecNormalize statistics at") as error:
        load_shipped("ais_ppo", ENV_ID, tmp_path / "plain_save")
    assert expected in str(error.value) and "save_shipped(model, " in str(error.value)
    with pytest.raises(FileNotFoundError, match="no model at"):
        load_shipped("ais_ppo", ENV_ID, tmp_path / "nothing")

    settings = shipped_hyperparameters("ais_ppo", ENV_ID)
    with pytest.raises(FileNotFoundError, match=r"no VecNormalize statistics at .*missing\.pkl: save_shipped"):
        settings.make_env(statistics=tmp_path / "missing.pkl")
    plain = make_shipped("ais_ppo", ENV_ID, seed=0, **SMALL)
    plain.set_env(plain.get_vec_normalize_env().venv)  # the same model without its VecNormalize
    with pytest.raises(ValueError, match=r"'default' entry of ais_ppo\.yml \(Pendulum-v1\) normalises, and the AISPPO"):
        settings.make_env(statistics=plain)
    with pytest.raises(ValueError, match=r"observations shaped \(3,\), its observations are shaped \(2,\)"):
        shipped_hyperparameters("ais_ppo", "MountainCarContinuous-v0").make_env(statistics=trained)
    config = tmp_path / "plain.yml"
    config.write_text("default: {normalize: false}\n")
    with pytest.raises(ValueError, match="does not normalise, and statistics were given"):
        shipped_hyperparameters("ais_ppo", ENV_ID, config).make_env(statistics=trained)
    with pytest.raises(TypeError, match="got int"):
        settings.make_env(statistics=3)
