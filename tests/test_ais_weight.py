"""
The AIS loss as one weighted gradient in the coupled mode (``detach_ais=False``): the GRU takes one step of PPO's
optimiser on ``L_PPO + ais_coef * L_AIS``, so ``ais_coef`` 0 is GRU-PPO's update and the step moves smoothly with it.
"""

import warnings
from pathlib import Path

import numpy as np
import pytest
import torch as th
from stable_baselines3.common.env_util import make_vec_env

from sb3_ais import AISPPO, GRUPPO

DATA = Path(__file__).parent / "data"
# Several epochs and minibatches of whole sequences, Adam, and a clipping bound the gradients exceed.
SETTINGS = dict(n_steps=128, batch_size=32, n_epochs=3, sequence_length=16, max_grad_norm=0.05)
POLICY = dict(gru_hidden_size=16, net_arch=[16], detach_ais=False)


def _trained(algo: type, steps: int, start: dict[str, th.Tensor] | None = None, **kwargs) -> AISPPO:
    """A model trained ``steps`` steps from ``start`` (the named parameters it shares with it), on reset seeds."""
    policy_kwargs = dict(POLICY) if algo is AISPPO else {k: v for k, v in POLICY.items() if k != "detach_ais"}
    model = algo("AISGRUPolicy", "Pendulum-v1", seed=0, policy_kwargs=policy_kwargs, **{**SETTINGS, **kwargs})
    if start is not None:
        state = model.policy.state_dict()
        state.update({name: value for name, value in start.items() if name in state})
        model.policy.load_state_dict(state)
    model.set_random_seed(1)  # the same random streams from here on, whatever each constructor drew
    model.initial_weight_hh = model.policy.gru.weight_hh_l0.detach().clone()  # the start, as the model had it
    model.learn(steps)
    return model


def test_ais_coef_zero_is_gru_ppos_update():
    # Two rollouts, three epochs of four minibatches each, every step's gradient clipped (a norm above 0.05).
    gru_policy = {k: v for k, v in POLICY.items() if k != "detach_ais"}
    gru_ppo = GRUPPO("AISGRUPolicy", "Pendulum-v1", seed=0, policy_kwargs=gru_policy, **SETTINGS)
    start = {name: value.clone() for name, value in gru_ppo.policy.state_dict().items()}
    gru_ppo.set_random_seed(1)
    gru_ppo.learn(2 * SETTINGS["n_steps"])
    assert min(gru_ppo.logger.name_to_value["train/grad_norm"], float("inf")) > SETTINGS["max_grad_norm"]
    for ais_coef, same in ((0.0, True), (0.1, False)):
        model = _trained(AISPPO, 2 * SETTINGS["n_steps"], start, ais_coef=ais_coef)
        trained = model.policy.state_dict()
        differences = [(trained[name] - value).abs().max().item() for name, value in gru_ppo.policy.state_dict().items()]
        # 0: every parameter as GRU-PPO's, to rounding; a weight above 0 moves the GRU (the check can fail).
        assert (max(differences) <= 1e-6) == same, (ais_coef, max(differences))


def test_the_grus_step_moves_smoothly_with_ais_coef():
    # One update from the same start: the GRU's distance from GRU-PPO's GRU (ais_coef 0) grows in proportion to the
    # weight, from 0; the two-optimiser update this replaced added a whole Adam step of its own at any weight.
    settings = dict(max_grad_norm=10.0)
    base = _trained(AISPPO, SETTINGS["n_steps"], ais_coef=0.0, **settings)
    step = (base.policy.gru.weight_hh_l0 - base.initial_weight_hh).norm().item()
    deviations = {}
    for ais_coef in (1e-4, 1e-3, 1e-2, 1e-1):
        model = _trained(AISPPO, SETTINGS["n_steps"], ais_coef=ais_coef, **settings)
        assert th.equal(model.initial_weight_hh, base.initial_weight_hh)  # one start for every weight
        deviations[ais_coef] = (model.policy.gru.weight_hh_l0 - base.policy.gru.weight_hh_l0).norm().item()
    slopes = [deviation / ais_coef for ais_coef, deviation in deviations.items()]
    assert max(slopes) < 1.5 * min(slopes), deviations
    assert deviations[1e-4] < 1e-3 * step, (deviations, step)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(ais_coef=0.5), r"ais_coef=0\.5 weighs the AIS loss in the coupled update .* leave ais_coef unset"),
        (dict(ais_coef=-1.0, policy_kwargs=dict(detach_ais=False)), r"ais_coef must be a finite number >= 0"),
        (dict(ais_coef=float("nan"), policy_kwargs=dict(detach_ais=False)), r"ais_coef must be a finite number >= 0"),
    ],
)
def test_ais_coef_is_refused_where_it_would_not_be_read_or_is_no_weight(kwargs, message):
    with pytest.raises(ValueError, match=message):
        AISPPO("AISGRUPolicy", "Pendulum-v1", **kwargs)


def test_gru_ppo_has_no_ais_weight():
    with pytest.raises(ValueError, match="ais_coef"):
        GRUPPO("AISGRUPolicy", "Pendulum-v1", ais_coef=0.5)


def test_the_coupled_ais_optimiser_holds_the_predictors_only():
    model = AISPPO("AISGRUPolicy", "Pendulum-v1", policy_kwargs=POLICY, **SETTINGS)
    ais_ids = {id(p) for group in model.policy.ais_optimizer.param_groups for p in group["params"]}
    ppo_ids = {id(p) for group in model.policy.optimizer.param_groups for p in group["params"]}
    assert ais_ids == {id(p) for p in model.policy.ais_predictors.parameters()}
    assert not ais_ids & ppo_ids and {id(p) for p in model.policy.gru.parameters()} <= ppo_ids


def test_a_model_saved_by_the_two_optimiser_coupled_update_loads_with_a_warning_and_acts_the_same():
    # Saved at commit 2f8ac1d (detach_ais=False, the AIS optimiser stepping the GRU too); its deterministic actions on
    # five fixed observations, the GRU state carried, are stored beside it.
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        model = AISPPO.load(DATA / "aisppo_coupled_2f8ac1d.zip", env=make_vec_env("Pendulum-v1", n_envs=1))
    assert any("two-optimiser coupled update" in str(w.message) for w in caught), [str(w.message) for w in caught]
    observations = np.random.default_rng(0).normal(size=(5, 3)).astype(np.float32)
    actions, state, starts = [], None, np.array([True])
    for observation in observations:
        action, state = model.predict(observation[None], state=state, episode_start=starts, deterministic=True)
        actions.append(action[0])
        starts = np.array([False])
    assert np.allclose(np.array(actions), np.load(DATA / "aisppo_coupled_2f8ac1d_expected.npy"), atol=1e-6)
    model.learn(128, reset_num_timesteps=False)  # and trains on with the weighted update
