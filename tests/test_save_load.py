import numpy as np
import pytest
import torch as th
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env

from sb3_ais import AISPPO, GRUPPO
from tests.conftest import FAST


def _assert_same_state_dict(expected: dict, actual: dict) -> None:
    """The same entries (names, in order) holding equal tensors, compared name by name."""
    assert list(actual) == list(expected)
    for name, tensor in expected.items():
        assert th.equal(actual[name], tensor), name


def _assert_same_optimizer_state(expected: th.optim.Optimizer, actual: th.optim.Optimizer) -> None:
    """The same hyperparameters and Adam state (step, exp_avg, exp_avg_sq) for every parameter; some state at all."""
    expected_dict, actual_dict = expected.state_dict(), actual.state_dict()
    assert actual_dict["param_groups"] == expected_dict["param_groups"]
    assert list(actual_dict["state"]) == list(expected_dict["state"])
    assert len(expected_dict["state"]) > 0  # the optimiser has stepped: there is something to lose
    for index, state in expected_dict["state"].items():
        _assert_same_state_dict(state, actual_dict["state"][index])


def _predictions_along(model, observations):
    """Deterministic actions and returned states (hidden, previous action) over a sequence of observations."""
    state, start, actions, hidden, previous = None, np.ones(len(observations[0]), dtype=bool), [], [], []
    for obs in observations:
        action, state = model.predict(obs, state=state, episode_start=start, deterministic=True)
        start = np.zeros_like(start)
        actions.append(action)
        hidden.append(state.hidden)
        previous.append(state.previous_action)
    return np.array(actions), np.array(hidden), np.array(previous)


def _observations(model, n_steps=10, n_envs=2, seed=0):
    space = model.observation_space
    space.seed(seed)
    return [np.stack([space.sample() for _ in range(n_envs)]) for _ in range(n_steps)]


def _rollout_predictions(model, n_steps=20):
    env = model.get_env()
    obs = env.reset()
    state, starts, actions = None, np.ones(env.num_envs, dtype=bool), []
    for _ in range(n_steps):
        action, state = model.predict(obs, state=state, episode_start=starts, deterministic=True)
        actions.append(action)
        obs, _, starts, _ = env.step(action)
    return np.array(actions)


def test_save_load_round_trip(tmp_path):
    model = AISPPO("AISGRUPolicy", "Pendulum-v1", seed=0, ais_ipm="kl_mixture", ais_lambda=0.6, **FAST)
    model.learn(2 * FAST["n_steps"])
    model.save(tmp_path / "model.zip")
    loaded = AISPPO.load(tmp_path / "model.zip", env=model.get_env())

    assert loaded.ais_ipm == "kl_mixture" and loaded.ais_lambda == 0.6 and loaded.sequence_length == 8
    _assert_same_state_dict(model.policy.state_dict(), loaded.policy.state_dict())
    # Both optimisers' states (Adam steps and moments) are saved too, so that training continues them.
    _assert_same_optimizer_state(model.policy.optimizer, loaded.policy.optimizer)
    _assert_same_optimizer_state(model.policy.ais_optimizer, loaded.policy.ais_optimizer)

    model.get_env().seed(3)
    expected = _rollout_predictions(model)
    loaded.get_env().seed(3)
    np.testing.assert_array_equal(_rollout_predictions(loaded), expected)


def test_learn_continues_after_load(tmp_path):
    # A loaded model trains on exactly as the saved one would have: weights, both optimisers' states and the counters
    # (which set the schedules' progress) all come back. Both go on from a fresh env of the same seed.
    model = AISPPO("AISGRUPolicy", "Pendulum-v1", seed=0, **{**FAST, "learning_rate": lambda progress: 1e-3 * progress})
    model.learn(FAST["n_steps"])
    model.save(tmp_path / "model")
    loaded = AISPPO.load(tmp_path / "model", env=make_vec_env("Pendulum-v1", n_envs=1, seed=5))
    model.set_env(make_vec_env("Pendulum-v1", n_envs=1, seed=5))
    for continuing in (model, loaded):
        continuing.set_random_seed(1)
        continuing.learn(FAST["n_steps"], reset_num_timesteps=False)
    assert loaded.num_timesteps == 2 * FAST["n_steps"]
    assert loaded._n_updates == 2 * FAST["n_epochs"]
    _assert_same_state_dict(model.policy.state_dict(), loaded.policy.state_dict())
    _assert_same_optimizer_state(model.policy.optimizer, loaded.policy.optimizer)
    _assert_same_optimizer_state(model.policy.ais_optimizer, loaded.policy.ais_optimizer)


def test_gru_ppo_save_load_restores_weights_optimiser_and_recurrent_predictions(tmp_path):
    model = GRUPPO("AISGRUPolicy", "CartPole-v1", seed=0, **FAST)
    model.learn(FAST["n_steps"])
    model.save(tmp_path / "gru")
    loaded = GRUPPO.load(tmp_path / "gru")
    assert not loaded.use_ais_loss and loaded.policy.ais_optimizer is None
    _assert_same_state_dict(model.policy.state_dict(), loaded.policy.state_dict())
    _assert_same_optimizer_state(model.policy.optimizer, loaded.policy.optimizer)
    observations = _observations(model)
    for expected, actual in zip(
        _predictions_along(model, observations), _predictions_along(loaded, observations), strict=True
    ):
        np.testing.assert_array_equal(actual, expected)


def test_set_parameters_from_get_parameters_gives_a_fresh_model_the_same_predictions():
    trained = AISPPO("AISGRUPolicy", "Pendulum-v1", seed=0, **FAST).learn(FAST["n_steps"])
    fresh = AISPPO("AISGRUPolicy", "Pendulum-v1", seed=1, **FAST)
    observations = _observations(trained)
    expected = _predictions_along(trained, observations)
    before = _predictions_along(fresh, observations)
    assert all(not np.allclose(b, e) for b, e in zip(before, expected, strict=True))  # the transfer has work to do
    fresh.set_parameters(trained.get_parameters())
    _assert_same_state_dict(trained.policy.state_dict(), fresh.policy.state_dict())
    _assert_same_optimizer_state(trained.policy.optimizer, fresh.policy.optimizer)
    _assert_same_optimizer_state(trained.policy.ais_optimizer, fresh.policy.ais_optimizer)
    for name, e, a in zip(
        ("actions", "hidden", "previous_action"), expected, _predictions_along(fresh, observations), strict=True
    ):
        np.testing.assert_array_equal(a, e, err_msg=name)


class _RolloutSteps(BaseCallback):
    """Every rollout step's GRU state as collect_rollouts used and produced it, over every learn() call."""

    def __init__(self):
        super().__init__()
        self.steps = []

    def _on_step(self) -> bool:
        step = self.locals
        self.steps.append(
            dict(
                obs=step["obs_tensor"].clone(),
                hidden_before=step["hidden_before"].clone(),
                previous_action=step["previous_action"].clone(),  # a_{t-1}, as the step used it
                hidden=step["hidden"].clone(),  # z_t
                encoded_action=step["encoded_actions"].clone(),  # a_t
                new_obs=np.array(step["new_obs"], copy=True),
                dones=np.array(step["dones"], copy=True),
            )
        )
        return True


def test_learn_without_resetting_continues_the_gru_state_of_the_last_observation():
    n_envs, n_steps = 2, FAST["n_steps"]
    # Pendulum's episodes last 200 steps: neither learn() call's 64 steps per env reaches an episode end.
    model = AISPPO("AISGRUPolicy", make_vec_env("Pendulum-v1", n_envs=n_envs, seed=0), seed=0, **FAST)
    steps = _RolloutSteps()
    model.learn(n_steps * n_envs, callback=steps)
    last = steps.steps[-1]
    hidden, previous_action = model._last_gru_state
    assert hidden.shape == (n_envs, model.policy.gru_hidden_size) and previous_action.shape[0] == n_envs
    assert th.equal(hidden, last["hidden"]) and th.equal(previous_action, last["encoded_action"])
    assert np.array_equal(model._last_obs, last["new_obs"]) and not last["dones"].any()
    assert (hidden.abs().amax(dim=1) > 1e-3).all()  # a reset (zero) state would not pass for it

    model.learn(n_steps * n_envs, callback=steps, reset_num_timesteps=False)
    assert len(steps.steps) == 2 * n_steps and model.num_timesteps == 2 * n_steps * n_envs
    first = steps.steps[n_steps]  # the second call's first step: it goes on from the first call's last one
    np.testing.assert_array_equal(first["obs"].numpy(), last["new_obs"])
    assert th.equal(first["hidden_before"], last["hidden"])
    assert th.equal(first["previous_action"], last["encoded_action"])
    final = steps.steps[-1]
    assert th.equal(model._last_gru_state[0], final["hidden"]) and th.equal(model._last_gru_state[1], final["encoded_action"])


def test_an_undetached_model_saved_before_ppo_stepped_the_gru_still_loads(tmp_path, monkeypatch):
    from sb3_ais.common.policies import AISActorCriticPolicy

    def old_ppo_parameters(policy):  # the PPO optimiser's parameters before it held the GRU
        modules = (policy.features_extractor, policy.history_encoder, policy.ais_predictors)
        ais_ids = {id(p) for module in modules for p in module.parameters()}
        return [p for p in policy.parameters() if id(p) not in ais_ids and p.requires_grad]

    with monkeypatch.context() as patch:
        patch.setattr(AISActorCriticPolicy, "ppo_parameters", old_ppo_parameters)
        old = AISPPO(
            "AISGRUPolicy", "Pendulum-v1", seed=0, **{**FAST, "policy_kwargs": dict(gru_hidden_size=16, detach_ais=False)}
        )
        old.learn(FAST["n_steps"])
        old.save(tmp_path / "old.zip")
    with pytest.warns(UserWarning, match="starts afresh"):
        loaded = AISPPO.load(tmp_path / "old.zip", env=old.get_env())
    _assert_same_state_dict(old.policy.state_dict(), loaded.policy.state_dict())
    gru = {id(p) for p in loaded.policy.gru.parameters()}
    assert gru <= {id(p) for group in loaded.policy.optimizer.param_groups for p in group["params"]}
    loaded.learn(FAST["n_steps"])  # and trains on


def test_load_checks_the_parameters_it_is_given_as_the_constructor_does(tmp_path):
    AISPPO("AISGRUPolicy", "Pendulum-v1", seed=0, **FAST).save(tmp_path / "model")
    env = make_vec_env("Pendulum-v1", n_envs=1)
    for given, message in ((dict(ais_lambda=5.0), "ais_lambda must be"), (dict(ais_ipm="bogus"), "ais_ipm must be"),
                           (dict(sequence_start_states="bogus"), "sequence_start_states must be")):  # fmt: skip
        with pytest.raises(ValueError, match=message):
            AISPPO.load(tmp_path / "model", env=env, **given)


def test_an_aisppo_file_is_not_loaded_as_gru_ppo(tmp_path):
    AISPPO("AISGRUPolicy", "Pendulum-v1", seed=0, **FAST).save(tmp_path / "model")
    with pytest.raises(ValueError, match=r"load it with AISPPO\.load"):
        GRUPPO.load(tmp_path / "model")


def test_a_latent_target_model_saved_before_the_policys_parts_were_modules_loads_and_acts_the_same():
    # Saved with commit 67e889e, when the policy named its parts flat (gru., reward_head., target_gru., ...); its
    # deterministic action, state and latent target for an all-ones observation are stored next to it.
    from pathlib import Path

    data = Path(__file__).parent / "data"
    model = AISPPO.load(data / "aisppo_latent_67e889e.zip", env=make_vec_env("Pendulum-v1", n_envs=1))
    action, state = model.predict(np.ones((1, 3), dtype=np.float32), deterministic=True)
    encoded = th.as_tensor(action.reshape(1, 1), dtype=th.float32)
    with th.no_grad():
        target = model.policy.next_state_target(th.ones(1, 3), th.as_tensor(state.hidden), encoded)
    got = np.concatenate([action.ravel(), state.hidden.ravel(), target.numpy().ravel()])
    assert np.allclose(got, np.load(data / "aisppo_latent_67e889e_expected.npy"), atol=1e-6)
    assert not th.equal(model.policy.next_state_target.gru.weight_hh_l0, model.policy.gru.weight_hh_l0)
    model.learn(FAST["n_steps"], reset_num_timesteps=False)  # and trains on, its optimisers' states loaded


def test_every_flat_state_dict_name_of_earlier_policies_loads_into_its_part():
    from sb3_ais.common.policies import _LEGACY_KEY_PREFIXES

    class _Linear(th.nn.Module):
        def __init__(self, observation_space, features_dim: int = 4):
            super().__init__()
            self.features_dim, self.linear = features_dim, th.nn.Linear(observation_space.shape[0], features_dim)

        def forward(self, observations):
            return self.linear(observations)

    # An extractor with weights and the latent target: every part that had a flat name has parameters.
    kwargs = dict(gru_hidden_size=8, features_extractor_class=_Linear)
    source = AISPPO("AISGRUPolicy", "Pendulum-v1", seed=0, ais_next_state_target="latent", **{**FAST, "policy_kwargs": kwargs})
    fresh = AISPPO("AISGRUPolicy", "Pendulum-v1", seed=1, ais_next_state_target="latent", **{**FAST, "policy_kwargs": kwargs})
    state = source.policy.state_dict()
    renamed = {new: old for old, new in _LEGACY_KEY_PREFIXES.items()}
    flat = {}
    for key, value in state.items():
        new = next((prefix for prefix in renamed if key.startswith(prefix)), None)
        flat[key if new is None else renamed[new] + key[len(new) :]] = value
    assert {prefix for prefix in _LEGACY_KEY_PREFIXES if any(key.startswith(prefix) for key in flat)} == set(
        _LEGACY_KEY_PREFIXES
    )
    fresh.policy.load_state_dict(flat)  # strict: every name found its part
    _assert_same_state_dict(state, fresh.policy.state_dict())


def test_load_with_a_new_batch_size_or_n_epochs_moves_the_defaults_derived_from_them(tmp_path):
    # Left at None, ais_batch_size, ais_n_epochs and sequence_length are saved as None and follow what load sets.
    kwargs = {**FAST, "sequence_length": None}
    AISPPO("AISGRUPolicy", "Pendulum-v1", **kwargs).save(tmp_path / "derived")
    loaded = AISPPO.load(tmp_path / "derived", batch_size=16, n_epochs=5)
    assert (loaded.ais_batch_size, loaded.ais_n_epochs, loaded.sequence_length) == (None, None, None)
    assert (loaded.resolved_ais_batch_size, loaded.resolved_ais_n_epochs, loaded.resolved_sequence_length) == (16, 5, 16)
    # Given explicitly (as every file saved before they were kept as None stores them), they stay.
    AISPPO("AISGRUPolicy", "Pendulum-v1", **{**kwargs, "ais_batch_size": 32, "ais_n_epochs": 2, "sequence_length": 8}).save(
        tmp_path / "explicit"
    )
    loaded = AISPPO.load(tmp_path / "explicit", batch_size=16, n_epochs=5)
    assert (loaded.resolved_ais_batch_size, loaded.resolved_ais_n_epochs, loaded.resolved_sequence_length) == (32, 2, 8)
    assert loaded.training_sequence_length == 8


@pytest.mark.parametrize(
    "saved, given",
    [
        (dict(), dict(ais_ipm="kl_mixture")),
        (dict(), dict(ais_next_state_target="latent")),
        (dict(ais_ipm="kl_mixture"), dict(ais_mixture_components=3)),
        (dict(), dict(use_ais_loss=False)),
    ],
)
def test_load_refuses_a_setting_that_changes_the_network_naming_it(tmp_path, saved, given):
    AISPPO("AISGRUPolicy", "Pendulum-v1", **FAST, **saved).save(tmp_path / "model")
    ((name, value),) = given.items()
    with pytest.raises(ValueError, match=rf"^{name}={value!r} changes the network .* leave {name} out of load"):
        AISPPO.load(tmp_path / "model", **given)


def test_load_takes_a_setting_that_builds_the_same_network(tmp_path):
    # mmd_gaussian and kl_gaussian both predict a diagonal Gaussian: the saved weights fit.
    model = AISPPO("AISGRUPolicy", "Pendulum-v1", ais_ipm="mmd_gaussian", **FAST)
    model.save(tmp_path / "model")
    loaded = AISPPO.load(tmp_path / "model", ais_ipm="kl_gaussian")
    assert loaded.ais_ipm == "kl_gaussian"
    _assert_same_state_dict(model.policy.state_dict(), loaded.policy.state_dict())


def test_load_takes_numpy_numbers_as_the_constructor_does(tmp_path):
    AISPPO("AISGRUPolicy", "Pendulum-v1", **FAST).save(tmp_path / "model")
    loaded = AISPPO.load(tmp_path / "model", ais_learning_rate=np.float32(1e-3), learning_rate=np.float32(2e-4))
    assert type(loaded.ais_learning_rate) is float and type(loaded.learning_rate) is float
    # The schedules train reads (the optimisers hold the saved rates until then).
    assert loaded.ais_lr_schedule(1.0) == pytest.approx(1e-3) and loaded.lr_schedule(1.0) == pytest.approx(2e-4)
