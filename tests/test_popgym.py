"""POPGym memory tasks: the observation wrappers, AISPPO and GRU-PPO on every POPGym space type, the zoo entry point."""

import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml
from gymnasium import spaces
from stable_baselines3.common.env_util import make_vec_env

from sb3_ais import AISPPO, GRUPPO
from sb3_ais.common.wrappers import MultiDiscreteObservation, OneHotObservation
from sb3_ais.zoo import HYPERPARAMS_DIR, with_gym_packages
from tests.conftest import FAST
from tests.helpers import SpaceEnv

ROOT = Path(__file__).resolve().parent.parent

# One task per POPGym (observation, action) space type, wrapped as the shipped ais_ppo.yml entries wrap them.
POPGYM_SPACE_TYPES = {
    "discrete_obs": ("popgym-RepeatPreviousEasy-v0", None),  # Discrete(4) -> Discrete(4)
    "multidiscrete_obs": ("popgym-CountRecallEasy-v0", None),  # MultiDiscrete([2, 2]) -> Discrete(27)
    "tuple_obs": ("popgym-AutoencodeEasy-v0", MultiDiscreteObservation),  # Tuple(Discrete, Discrete) -> Discrete(4)
    "box_obs_discrete_action": ("popgym-PositionOnlyCartPoleEasy-v0", None),  # Box(2) -> Discrete(2)
    "box_obs_box_action": ("popgym-NoisyPositionOnlyPendulumEasy-v0", None),  # Box(2) -> Box(1)
    "multidiscrete_action": ("popgym-BattleshipEasy-v0", OneHotObservation),  # Discrete(2) + previous action -> MD([8, 8])
}


# POPGym returns the same info dict from reset and step, and registers no render modes: gymnasium's checker warns.
pytestmark = [pytest.mark.filterwarnings("ignore:.*share an object"), pytest.mark.filterwarnings("ignore:.*render_mode")]


@pytest.fixture(scope="module")
def popgym():
    return pytest.importorskip("popgym")


def test_multidiscrete_observation_flattens_tuples_and_appends_the_previous_action():
    env = SpaceEnv(spaces.Tuple((spaces.Discrete(2), spaces.MultiDiscrete([3, 4]))), spaces.MultiDiscrete([5, 6]))
    wrapped = MultiDiscreteObservation(env, previous_action=True)
    # The previous action is shifted by one: 0 is "no action yet".
    assert wrapped.observation_space == spaces.MultiDiscrete([2, 3, 4, 6, 7])
    observation, _ = wrapped.reset(seed=0)
    assert wrapped.observation_space.contains(observation) and list(observation[3:]) == [0, 0]
    observation, *_ = wrapped.step(np.array([4, 0]))
    assert wrapped.observation_space.contains(observation) and list(observation[3:]) == [5, 1]


def test_one_hot_observation_sets_one_entry_per_component():
    env = SpaceEnv(spaces.MultiDiscrete([2, 3]), spaces.Discrete(4))
    wrapped = OneHotObservation(env, previous_action=True)
    assert wrapped.observation_space == spaces.Box(0.0, 1.0, (2 + 3 + 5,), np.float32)
    first, _ = wrapped.reset(seed=0)
    observation, *_ = wrapped.step(2)
    # Blocks: [0, 2) observation 0, [2, 5) observation 1, [5, 10) previous action (+1).
    assert first[5] == 1.0 and observation[5 + 3] == 1.0
    for block in (observation[0:2], observation[2:5], observation[5:10]):
        assert block.sum() == 1.0
    assert wrapped.observation_space.contains(observation)


def test_wrappers_name_a_space_they_cannot_encode():
    with pytest.raises(ValueError, match=r"observation space must be Discrete.*Box"):
        MultiDiscreteObservation(SpaceEnv(spaces.Box(-1, 1, (2,)), spaces.Discrete(2)))
    with pytest.raises(ValueError, match=r"action space must be Discrete.*Box"):
        OneHotObservation(SpaceEnv(spaces.Discrete(2), spaces.Box(-1, 1, (1,))), previous_action=True)


@pytest.mark.parametrize("space_type", list(POPGYM_SPACE_TYPES))
@pytest.mark.parametrize("algo", [AISPPO, GRUPPO])
def test_trains_and_acts_on_every_popgym_space_type(popgym, space_type, algo):
    env_id, wrapper = POPGYM_SPACE_TYPES[space_type]
    wrapper_class = None if wrapper is None else (lambda env: wrapper(env, previous_action=True))
    env = make_vec_env(env_id, n_envs=2, seed=0, wrapper_class=wrapper_class)
    model = algo("AISGRUPolicy", env, seed=0, **FAST)
    model.learn(2 * FAST["n_steps"] * env.num_envs)
    assert np.isfinite(model.logger.name_to_value["train/loss"])
    if algo is AISPPO:
        assert model.logger.name_to_value["train/ais_loss"] > 0
    actions, state = model.predict(env.reset(), deterministic=True)
    assert all(env.action_space.contains(np.asarray(a, dtype=env.action_space.dtype)) for a in actions)
    assert state.hidden.shape == (2, 16)


def test_gym_packages_are_added_for_popgym_ids_only(popgym):
    assert with_gym_packages(["--env", "popgym-RepeatPreviousEasy-v0"])[-2:] == ["--gym-packages", "popgym"]
    assert with_gym_packages(["--env=popgym-BattleshipEasy-v0"])[-1] == "popgym"
    assert with_gym_packages(["--env", "Hopper-v5"]) == ["--env", "Hopper-v5"]
    given = ["--env", "popgym-BattleshipEasy-v0", "--gym-packages", "popgym", "mine"]
    assert with_gym_packages(given) == given


def test_zoo_trains_a_popgym_task_from_the_shipped_entry(popgym, tmp_path):
    # The shipped entry's wrapper (previous action, one-hot) and --gym-packages, added by sb3_ais.zoo.
    command = [sys.executable, "-m", "sb3_ais.zoo", "train", "--algo", "ais_ppo", "--env", "popgym-BattleshipEasy-v0",
               "-n", "2048", "-f", str(tmp_path), "--seed", "0", "--device", "cpu", "-params", "n_envs:2", "n_steps:64",
               "batch_size:64", "n_epochs:1", "policy_kwargs:dict(gru_hidden_size=16)"]  # fmt: skip
    completed = subprocess.run(command, cwd=tmp_path, capture_output=True, text=True, timeout=600, check=False)
    assert completed.returncode == 0, completed.stderr[-3000:]
    model = AISPPO.load(next(tmp_path.rglob("popgym-BattleshipEasy-v0.zip")), device="cpu")
    assert model.observation_space == spaces.Box(0.0, 1.0, (2 + 9 + 9,), np.float32)


def test_popgym_entries_differ_between_benchmark_rows_only_by_their_memory():
    # PPO, frame-stacked PPO, RecurrentPPO, GRU-PPO and AISPPO get the same rollout, discount, optimiser and wrappers.
    files = {
        "ppo": ROOT / "benchmarks" / "hyperparams" / "ppo.yml",
        "ppo_lstm": ROOT / "benchmarks" / "hyperparams" / "ppo_lstm.yml",
        "gru_ppo": HYPERPARAMS_DIR / "gru_ppo.yml",
        "ais_ppo": HYPERPARAMS_DIR / "ais_ppo.yml",
    }
    entries = {name: yaml.load(path.read_text(), Loader=yaml.UnsafeLoader) for name, path in files.items()}
    memory_keys = {"policy", "policy_kwargs", "sequence_length", "ais_learning_rate", "ais_lambda"}
    popgym_ids = [env for env in entries["ais_ppo"] if env.startswith("popgym-")]
    assert len(popgym_ids) == 6
    for env in popgym_ids:
        shared = [{k: v for k, v in entries[name][env].items() if k not in memory_keys} for name in files]
        assert all(settings == shared[0] for settings in shared), env
        assert shared[0]["n_timesteps"] >= 5e5


def test_shipped_popgym_wrappers_make_spaces_sb3_accepts(popgym):
    entries = yaml.load((HYPERPARAMS_DIR / "ais_ppo.yml").read_text(), Loader=yaml.UnsafeLoader)
    for env_id, entry in entries.items():
        if not env_id.startswith("popgym-"):
            continue
        env, previous_action = gym.make(env_id), False
        for wrapper in entry.get("env_wrapper") or []:
            ((name, kwargs),) = wrapper.items()
            assert name == "sb3_ais.common.wrappers.OneHotObservation"
            env, previous_action = OneHotObservation(env, **kwargs), kwargs["previous_action"]
        assert isinstance(env.observation_space, spaces.Box), env_id
        # The previous action is in the observation exactly where POPGym says the task needs it.
        assert previous_action == env.unwrapped.obs_requires_prev_action, env_id
