"""The shipped settings for Python users (sb3_ais.shipped_hyperparameters, make_shipped) are what the zoo uses."""

import argparse
import importlib.util

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper, VecNormalize

from sb3_ais import AISPPO, GRUPPO, make_shipped, shipped_hyperparameters
from sb3_ais.common.wrappers import OneHotObservation
from sb3_ais.hyperparams import HYPERPARAMS_DIR, ZOO_ONLY_KEYS

HAS_MUJOCO = importlib.util.find_spec("mujoco") is not None
HAS_POPGYM = importlib.util.find_spec("popgym") is not None
needs_mujoco = pytest.mark.skipif(not HAS_MUJOCO, reason="MuJoCo is not installed")
needs_popgym = pytest.mark.skipif(not HAS_POPGYM, reason="POPGym is not installed (pip install 'sb3-ais[memory]')")
PROGRESS = (1.0, 0.7, 0.25, 0.0)  # points of the remaining progress at which schedules are compared


def _wrapper_chain(env: VecEnv) -> list[str]:
    """The vectorised wrappers around ``env`` and the gym wrappers of its first environment, outermost first."""
    names = []
    while isinstance(env, VecEnvWrapper):
        names.append(type(env).__name__)
        env = env.venv
    inner = env.envs[0]
    while isinstance(inner, gym.Wrapper):
        names.append(type(inner).__name__)
        inner = inner.env
    return names


def _same_value(ours, theirs) -> bool:
    # rl-zoo turns numbers into ConstantSchedule and lin_<x> into its SimpleLinearSchedule; compare schedules by value.
    if callable(ours) or callable(theirs):
        ours, theirs = (value if callable(value) else (lambda _, v=value: v) for value in (ours, theirs))
        return all(np.isclose(ours(p), theirs(p)) for p in PROGRESS)
    return ours == theirs


def test_mujoco_entry():
    settings = shipped_hyperparameters("ais_ppo", "Hopper-v5")
    assert settings.entry == "Hopper-v5" and settings.policy == "AISGRUPolicy" and settings.n_envs == 1
    assert settings.normalize_kwargs == {"gamma": 0.999}  # normalize: true, with the entry's discount
    assert settings.n_timesteps == 1_000_000 and settings.env_wrapper is None
    assert not set(ZOO_ONLY_KEYS) & set(settings.kwargs)
    assert settings.kwargs["n_steps"] == 512 and settings.kwargs["ais_batch_size"] == 512
    policy_kwargs = settings.kwargs["policy_kwargs"]
    assert policy_kwargs["actor_critic_input"] == "ais_and_features" and policy_kwargs["log_std_init"] == -2
    from torch import nn

    assert policy_kwargs["activation_fn"] is nn.ReLU
    # Without their own entry, MuJoCo-like ids get the default entry.
    default = shipped_hyperparameters("gru_ppo", "Pendulum-v1")
    assert default.entry == "default" and "ais_lambda" not in default.kwargs


@needs_mujoco
def test_make_shipped_builds_the_mujoco_model_on_a_normalised_env():
    model = make_shipped("ais_ppo", "Hopper-v5", seed=0, verbose=0)
    assert isinstance(model, AISPPO) and isinstance(model.get_env(), VecNormalize)
    assert model.get_env().gamma == 0.999 and model.n_steps == 512 and model.n_epochs == 5
    assert model.policy.actor_critic_input == "ais_and_features" and model.gamma == 0.999
    gru = make_shipped("gru_ppo", "Humanoid-v5", seed=0)
    assert isinstance(gru, GRUPPO) and not gru.use_ais_loss and not gru.policy.detach_ais


def test_paper_config_file():
    settings = shipped_hyperparameters("ais_ppo", "Hopper-v5", HYPERPARAMS_DIR / "ais_ppo_paper.yml")
    assert settings.normalize_kwargs is None and settings.kwargs["n_steps"] == 2048
    assert settings.kwargs["policy_kwargs"]["net_arch"] == {"pi": [32], "vf": [32]}


@pytest.mark.parametrize("algo", ["ais_ppo", "gru_ppo"])
def test_paper_config_files_memory_entries_are_the_shipped_ones(algo):
    # The paper has no memory tasks: its config files carry the shipped memory entries, so that a popgym-* id does not
    # fall back to the paper's MuJoCo `default` (VecNormalize, which refuses POPGym's discrete observations).
    import yaml

    shipped = yaml.safe_load((HYPERPARAMS_DIR / f"{algo}.yml").read_text())
    paper = yaml.safe_load((HYPERPARAMS_DIR / f"{algo}_paper.yml").read_text())
    for entry in ("popgym", "popgym_box_actions", "CartPoleNoVel-v1", "PendulumNoVel-v1"):
        assert paper[entry] == shipped[entry], entry


@needs_popgym
def test_popgym_id_without_an_entry_gets_the_shared_entry_and_trains():
    settings = shipped_hyperparameters("ais_ppo", "popgym-MultiarmedBanditEasy-v0")
    assert settings.entry == "popgym" and settings.n_envs == 8
    assert settings.normalize_kwargs == {"norm_obs": False, "norm_reward": True, "gamma": 0.99}
    assert settings.kwargs["ais_lambda"] == 0.7 and settings.kwargs["ent_coef"] == 0.01
    env = settings.make_env(seed=0)
    assert isinstance(env, VecNormalize) and not env.norm_obs and env.norm_reward and env.num_envs == 8
    one_hot = env.venv.envs[0]  # OneHotObservation(Monitor(...)) inside the VecNormalize, as make_vec_env wraps
    assert isinstance(one_hot, OneHotObservation) and one_hot.previous_action  # the bandit needs its last action
    assert isinstance(env.observation_space, gym.spaces.Box)
    eval_env = settings.make_env(n_envs=1, seed=1, eval_env=True)
    assert not eval_env.training and not eval_env.norm_reward and eval_env.num_envs == 1
    # A short training run with the entry (smaller rollout to keep it fast) and acting with the recurrent state.
    model = settings.make_model(env, seed=0, n_steps=16, batch_size=64, n_epochs=1, sequence_length=16).learn(256)
    action, state = model.predict(eval_env.reset(), state=None, episode_start=np.ones(1, dtype=bool))
    assert eval_env.action_space.contains(action[0]) and state is not None
    # Continuous actions: the box-actions entry (no entropy bonus).
    box = shipped_hyperparameters("gru_ppo", "popgym-NoisyPositionOnlyPendulumEasy-v0")
    assert box.entry == "popgym_box_actions" and box.kwargs["ent_coef"] == 0.0


@needs_popgym
def test_an_entry_of_the_popgym_ids_own_wins(tmp_path):
    config = tmp_path / "mine.yml"
    config.write_text(
        "popgym: {n_timesteps: 1000, n_steps: 64}\npopgym-RepeatPreviousEasy-v0: {n_timesteps: 2000, n_steps: 32, n_envs: 2}\n"
    )
    own = shipped_hyperparameters("ais_ppo", "popgym-RepeatPreviousEasy-v0", config)
    assert own.entry == "popgym-RepeatPreviousEasy-v0" and own.kwargs == {"n_steps": 32} and own.n_envs == 2
    shared = shipped_hyperparameters("ais_ppo", "popgym-CountRecallEasy-v0", config)
    assert shared.entry == "popgym" and shared.kwargs == {"n_steps": 64} and shared.normalize_kwargs is None


def test_novel_entry_schedules_and_no_normalisation():
    settings = shipped_hyperparameters("ais_ppo", "CartPoleNoVel-v1")
    assert settings.entry == "CartPoleNoVel-v1" and settings.n_envs == 8 and settings.normalize_kwargs is None
    lr, clip = settings.kwargs["learning_rate"], settings.kwargs["clip_range"]  # lin_0.001, lin_0.2
    assert [lr(p) for p in (1.0, 0.5, 0.0)] == pytest.approx([1e-3, 5e-4, 0.0])
    assert [clip(p) for p in (1.0, 0.5, 0.0)] == pytest.approx([0.2, 0.1, 0.0])
    assert settings.kwargs["ais_learning_rate"] == 3e-3
    pytest.importorskip("rl_zoo3")  # registers the NoVel ids
    model = make_shipped("ais_ppo", "CartPoleNoVel-v1", seed=0, n_envs=2)
    assert not isinstance(model.get_env(), VecNormalize) and model.n_envs == 2
    assert model.lr_schedule(0.5) == pytest.approx(5e-4) and model.clip_range(0.5) == pytest.approx(0.1)


def test_keyword_arguments_replace_the_entrys():
    model = make_shipped("ais_ppo", "Pendulum-v1", seed=0, n_steps=64, batch_size=32, policy_kwargs=dict(gru_hidden_size=8))
    assert model.n_steps == 64 and model.policy.gru_hidden_size == 8 and isinstance(model.get_env(), VecNormalize)


def test_a_misspelt_env_id_is_not_given_the_default_entry():
    with pytest.raises(ValueError, match="CartPol-v1 is not a registered environment id"):
        shipped_hyperparameters("ais_ppo", "CartPol-v1")
    with pytest.raises(ValueError, match="n_envs must be an int >= 1"):
        make_shipped("ais_ppo", "Pendulum-v1", n_envs=0)


def test_an_entrys_callback_is_named_not_dropped_silently(tmp_path):
    config = tmp_path / "with_callback.yml"
    config.write_text("Pendulum-v1: {n_steps: 64, batch_size: 32, callback: my_package.MyCallback}\n")
    with pytest.warns(UserWarning, match=r"callback \('my_package.MyCallback'\).*model.learn\(callback=...\)"):
        make_shipped("ais_ppo", "Pendulum-v1", seed=0, config_file=config, policy_kwargs=dict(gru_hidden_size=8))


def test_errors_are_clear(tmp_path):
    with pytest.raises(ValueError, match=r"algo 'ppo'.*'ais_ppo', 'gru_ppo'"):
        shipped_hyperparameters("ppo", "Hopper-v5")
    config = tmp_path / "no_default.yml"
    config.write_text("Hopper-v5: {n_timesteps: 1000}\n")
    with pytest.raises(ValueError, match="no entry for Pendulum-v1"):
        shipped_hyperparameters("ais_ppo", "Pendulum-v1", config)
    config.write_text("default: {n_timesteps: 1000, learning_rate: exp_0.1}\n")
    with pytest.raises(ValueError, match="lin_<initial value>"):
        shipped_hyperparameters("ais_ppo", "Pendulum-v1", config)
    with pytest.raises(ValueError, match="not a registered environment id"):
        shipped_hyperparameters("ais_ppo", "NoSuchEnv-v0").make_env()


ZOO_CASES = [
    pytest.param("ais_ppo", "Hopper-v5", None, marks=needs_mujoco, id="ais_ppo-Hopper"),
    pytest.param("gru_ppo", "Humanoid-v5", None, marks=needs_mujoco, id="gru_ppo-Humanoid"),
    pytest.param("ais_ppo", "HalfCheetah-v5", "ais_ppo_paper.yml", marks=needs_mujoco, id="ais_ppo_paper-HalfCheetah"),
    pytest.param("ais_ppo", "CartPoleNoVel-v1", None, id="ais_ppo-CartPoleNoVel"),
    pytest.param("ais_ppo", "Pendulum-v1", None, id="ais_ppo-default"),
    pytest.param("ais_ppo", "popgym-MultiarmedBanditEasy-v0", None, marks=needs_popgym, id="ais_ppo-popgym"),
    pytest.param("gru_ppo", "popgym-NoisyPositionOnlyPendulumEasy-v0", None, marks=needs_popgym, id="gru_ppo-popgym-box"),
]


@pytest.mark.parametrize(("algo", "env_id", "config_name"), ZOO_CASES)
def test_same_settings_as_the_zoo(algo, env_id, config_name, tmp_path):
    """rl-zoo's own reading and preprocessing (after sb3_ais.zoo's registration) gives the same keys and values."""
    pytest.importorskip("rl_zoo3")
    from rl_zoo3.exp_manager import ExperimentManager

    from sb3_ais.zoo import register_with_zoo, with_default_config

    register_with_zoo()
    if env_id.startswith("popgym-"):
        import popgym  # noqa: F401  (what --gym-packages popgym does)
    config = str(HYPERPARAMS_DIR / config_name) if config_name else with_default_config(["--algo", algo])[-1]
    manager = ExperimentManager(argparse.Namespace(), algo, env_id, str(tmp_path), config=config, verbose=0)
    theirs, _ = manager.read_hyperparameters()
    theirs, env_wrapper, callbacks, vec_env_wrapper = manager._preprocess_hyperparams(theirs)
    ours = shipped_hyperparameters(algo, env_id, config if config_name else None)

    assert set(theirs) == {"policy", *ours.kwargs}
    assert theirs.pop("policy") == ours.policy
    for key, value in theirs.items():
        assert _same_value(ours.kwargs[key], value), key
    assert manager.n_envs == ours.n_envs and manager.n_timesteps == ours.n_timesteps
    assert (manager.normalize_kwargs if manager.normalize else None) == ours.normalize_kwargs
    assert manager.frame_stack == ours.frame_stack and callbacks == [] and vec_env_wrapper is ours.vec_env_wrapper is None
    assert (env_wrapper is None) == (ours.env_wrapper is None)
    # The environments: the same wrappers in the same order, the same spaces, VecNormalize with the same settings.
    manager.env_wrapper, manager.vec_env_wrapper = env_wrapper, vec_env_wrapper
    zoo_env, our_env = manager.create_envs(2, no_log=True), ours.make_env(n_envs=2, seed=0)
    assert _wrapper_chain(zoo_env) == _wrapper_chain(our_env)
    assert zoo_env.observation_space == our_env.observation_space and zoo_env.action_space == our_env.action_space
    if isinstance(zoo_env, VecNormalize):
        for attribute in ("norm_obs", "norm_reward", "gamma", "clip_obs", "clip_reward", "training"):
            assert getattr(zoo_env, attribute) == getattr(our_env, attribute), attribute
    zoo_env.close()
    our_env.close()
