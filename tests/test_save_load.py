import numpy as np
import pytest
import torch as th

from sb3_ais import AISPPO, GRUPPO
from tests.conftest import FAST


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
    for (name, p), (_, q) in zip(model.policy.state_dict().items(), loaded.policy.state_dict().items()):
        assert th.equal(p, q), name
    # The AIS optimiser state (Adam moments) is saved too.
    saved_state, loaded_state = model.policy.ais_optimizer.state_dict(), loaded.policy.ais_optimizer.state_dict()
    assert len(loaded_state["state"]) == len(saved_state["state"]) > 0
    for key in saved_state["state"]:
        assert th.equal(saved_state["state"][key]["exp_avg"], loaded_state["state"][key]["exp_avg"])

    model.get_env().seed(3)
    expected = _rollout_predictions(model)
    loaded.get_env().seed(3)
    np.testing.assert_array_equal(_rollout_predictions(loaded), expected)


def test_learn_continues_after_load(tmp_path):
    model = AISPPO("AISGRUPolicy", "Pendulum-v1", seed=0, **FAST)
    model.learn(FAST["n_steps"])
    model.save(tmp_path / "model")
    loaded = AISPPO.load(tmp_path / "model", env=model.get_env())
    loaded.learn(FAST["n_steps"], reset_num_timesteps=False)
    assert loaded.num_timesteps == 2 * FAST["n_steps"]
    assert loaded._n_updates == 2 * FAST["n_epochs"]


def test_gru_ppo_save_load(tmp_path):
    model = GRUPPO("AISGRUPolicy", "CartPole-v1", seed=0, **FAST)
    model.learn(FAST["n_steps"])
    model.save(tmp_path / "gru")
    loaded = GRUPPO.load(tmp_path / "gru")
    assert not loaded.use_ais_loss and loaded.policy.ais_optimizer is None
    obs = np.zeros((1, 4), dtype=np.float32)
    a, _ = model.predict(obs, deterministic=True)
    b, _ = loaded.predict(obs, deterministic=True)
    np.testing.assert_array_equal(a, b)


def test_an_undetached_model_saved_before_ppo_stepped_the_gru_still_loads(tmp_path, monkeypatch):
    from sb3_ais.common.policies import AISActorCriticPolicy

    def old_ppo_parameters(policy):  # the PPO optimiser's parameters before it held the GRU
        ais_ids = {id(p) for p in policy.ais_parameters()}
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
    for a, b in zip(old.policy.parameters(), loaded.policy.parameters()):
        assert th.equal(a, b)
    gru = {id(p) for p in loaded.policy.gru.parameters()}
    assert gru <= {id(p) for group in loaded.policy.optimizer.param_groups for p in group["params"]}
    loaded.learn(FAST["n_steps"])  # and trains on
