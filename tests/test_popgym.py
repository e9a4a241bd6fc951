"""POPGym memory tasks: the observation wrappers, AISPPO and GRU-PPO on every POPGym space type, the zoo entry point."""

import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch as th
import yaml
from gymnasium import spaces
from stable_baselines3.common.env_util import make_vec_env

from sb3_ais import AISPPO, GRUPPO
from sb3_ais.common.wrappers import (
    MultiDiscreteObservation,
    OneHotObservation,
    VecMultiDiscreteObservation,
    popgym_observation,
    tuple_observations_to_multidiscrete,
)
from sb3_ais.zoo import MEMORY_ENTRY, MEMORY_ENTRY_BOX_ACTIONS, HYPERPARAMS_DIR, with_gym_packages, with_memory_entry
from tests.conftest import FAST
from tests.helpers import SpaceEnv

ROOT = Path(__file__).resolve().parent.parent

# One task per POPGym (observation, action) space type, given to AISPPO and GRUPPO as POPGym makes them.
POPGYM_SPACE_TYPES = {
    "discrete_obs": "popgym-RepeatPreviousEasy-v0",  # Discrete(4) -> Discrete(4)
    "multidiscrete_obs": "popgym-CountRecallEasy-v0",  # MultiDiscrete([2, 2]) -> Discrete(27)
    "tuple_obs": "popgym-AutoencodeEasy-v0",  # Tuple(Discrete(2), Discrete(4)) -> Discrete(4)
    "box_obs_discrete_action": "popgym-PositionOnlyCartPoleEasy-v0",  # Box(2) -> Discrete(2)
    "box_obs_box_action": "popgym-NoisyPositionOnlyPendulumEasy-v0",  # Box(2) -> Box(1)
    "multidiscrete_action": "popgym-BattleshipEasy-v0",  # Discrete(2) -> MultiDiscrete([8, 8])
}
CONFIG_FILES = {
    "ppo": ROOT / "benchmarks" / "hyperparams" / "ppo.yml",
    "ppo_lstm": ROOT / "benchmarks" / "hyperparams" / "ppo_lstm.yml",
    "gru_ppo": HYPERPARAMS_DIR / "gru_ppo.yml",
    "ais_ppo": HYPERPARAMS_DIR / "ais_ppo.yml",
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
    # No wrapper: a Tuple observation is taken as it is (as SB3 takes Discrete and MultiDiscrete ones).
    env = make_vec_env(POPGYM_SPACE_TYPES[space_type], n_envs=2, seed=0)
    model = algo("AISGRUPolicy", env, seed=0, **FAST)
    before = [p.detach().clone() for p in model.policy.gru.parameters()]
    model.learn(2 * FAST["n_steps"] * env.num_envs)
    assert any(not th.equal(b, p) for b, p in zip(before, model.policy.gru.parameters())), "the GRU was not trained"
    assert np.isfinite(model.logger.name_to_value["train/loss"])
    if algo is AISPPO:
        assert model.logger.name_to_value["train/ais_loss"] > 0
    observation = env.reset()
    actions, state = model.predict(observation, deterministic=True)
    assert all(env.action_space.contains(np.asarray(a, dtype=env.action_space.dtype)) for a in actions)
    assert state.hidden.shape == (2, 16)
    if space_type == "tuple_obs":
        # The Tuple is one MultiDiscrete for the policy, one observation or a batch, before and after loading.
        assert model.observation_space == spaces.MultiDiscrete([2, 4])
        assert isinstance(observation, tuple)
        one = tuple(int(part[0]) for part in observation)
        single, _ = model.predict(one, deterministic=True)
        assert single == model.predict(np.array([one]), deterministic=True)[0][0]


def test_errors_name_the_tuple_space_the_user_gave(popgym):
    with pytest.raises(ValueError, match=r"needs a Dict observation space, got Tuple\(Discrete\(2\), Discrete\(4\)\)"):
        AISPPO("MultiInputAISGRUPolicy", POPGYM_SPACE_TYPES["tuple_obs"], **FAST)


def test_a_tuple_with_a_box_inside_is_refused_with_the_wrapper_to_use():
    env = SpaceEnv(spaces.Tuple((spaces.Box(-1, 1, (2,)), spaces.Discrete(3))), spaces.Discrete(2))
    with pytest.raises(ValueError, match=r"Tuple\(Box.*gymnasium.wrappers.FlattenObservation"):
        AISPPO("AISGRUPolicy", env, **FAST)


def test_tuple_observations_outside_their_space_are_refused_naming_the_component():
    space = spaces.Tuple((spaces.Discrete(2), spaces.Discrete(4)))
    assert tuple_observations_to_multidiscrete(space, (1, 3)).tolist() == [1, 3]
    assert tuple_observations_to_multidiscrete(space, (np.array([0, 1]), np.array([3, 2]))).tolist() == [[0, 3], [1, 2]]
    with pytest.raises(ValueError, match=r"component 1 is 7, must be in \[0, 4\)"):
        tuple_observations_to_multidiscrete(space, (1, 7))
    with pytest.raises(ValueError, match=r"component 0 is -1, must be in \[0, 2\)"):
        tuple_observations_to_multidiscrete(space, (np.array([0, -1]), np.array([3, 2])))


def test_discrete_spaces_whose_values_do_not_start_at_zero_are_refused():
    # SB3's one-hot encoding reads the values 0..n-1: a space from 1 would put its last value out of range.
    shifted = spaces.Tuple((spaces.Discrete(2), spaces.MultiDiscrete([3], start=[2])))
    with pytest.raises(ValueError, match=r"MultiDiscrete spaces must start at 0, got start=\[2\]"):
        MultiDiscreteObservation(SpaceEnv(shifted, spaces.Discrete(2)))
    with pytest.raises(ValueError, match="MultiDiscrete spaces must start at 0"):
        AISPPO("AISGRUPolicy", SpaceEnv(shifted, spaces.Discrete(2)), **FAST)
    with pytest.raises(ValueError, match="observation_space: Discrete spaces must start at 0, got start=1"):
        AISPPO("AISGRUPolicy", SpaceEnv(spaces.Discrete(3, start=1), spaces.Discrete(2)), **FAST)


def test_vec_multidiscrete_observation_encodes_terminal_observations_too():
    space = spaces.Tuple((spaces.Discrete(2), spaces.MultiDiscrete([3, 4])))
    env = make_vec_env(lambda: SpaceEnv(space, spaces.Discrete(2)), n_envs=2, seed=0)
    wrapped = VecMultiDiscreteObservation(env)
    assert wrapped.observation_space == spaces.MultiDiscrete([2, 3, 4])
    observation = wrapped.reset()
    assert observation.shape == (2, 3) and all(wrapped.observation_space.contains(row) for row in observation)
    terminal = None
    for _ in range(25):  # episodes are 10 to 20 steps
        observation, _, _, infos = wrapped.step(np.zeros(2, dtype=np.int64))
        terminal = next((info["terminal_observation"] for info in infos if "terminal_observation" in info), terminal)
    assert terminal is not None and wrapped.observation_space.contains(terminal)
    # A terminal observation is checked as the observations are: one outside the space is refused, not encoded.
    assert wrapped.encode((1, np.array([2, 3]))).tolist() == [1, 2, 3]
    with pytest.raises(ValueError, match=r"component 2 is 4, must be in \[0, 4\)"):
        wrapped.encode((1, np.array([2, 4])))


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
               "batch_size:64", "n_epochs:1", "policy_kwargs:dict(gru_hidden_size=16, detach_ais=False)"]  # fmt: skip
    completed = subprocess.run(command, cwd=tmp_path, capture_output=True, text=True, timeout=600, check=False)
    assert completed.returncode == 0, completed.stderr[-3000:]
    model = AISPPO.load(next(tmp_path.rglob("popgym-BattleshipEasy-v0.zip")), device="cpu")
    assert model.observation_space == spaces.Box(0.0, 1.0, (2 + 9 + 9,), np.float32)


def test_popgym_entries_differ_between_benchmark_rows_only_by_their_memory():
    # PPO, frame-stacked PPO, RecurrentPPO, GRU-PPO and AISPPO get the same rollout, discount, optimiser and wrappers,
    # from one shared entry per file (and its continuous-action version), not one per POPGym id.
    entries = {name: yaml.safe_load(path.read_text()) for name, path in CONFIG_FILES.items()}
    memory_keys = {
        "policy", "policy_kwargs", "sequence_length", "ais_coef", "ais_learning_rate", "ais_lambda", "ais_standardize_rewards"
    }  # fmt: skip
    for name, file_entries in entries.items():
        assert not [env for env in file_entries if env.startswith("popgym-")], name
    for entry in (MEMORY_ENTRY, MEMORY_ENTRY_BOX_ACTIONS):
        shared = [{k: v for k, v in entries[name][entry].items() if k not in memory_keys} for name in CONFIG_FILES]
        assert all(settings == shared[0] for settings in shared), entry
        assert shared[0]["n_timesteps"] >= 5e5 and shared[0]["normalize"] == "dict(norm_obs=False, norm_reward=True)"
    assert entries["ais_ppo"][MEMORY_ENTRY_BOX_ACTIONS]["ent_coef"] == 0.0 < entries["ais_ppo"][MEMORY_ENTRY]["ent_coef"]


def test_every_popgym_id_gets_the_shared_entry_and_an_encoding_sb3_accepts(popgym):
    entries = yaml.safe_load((HYPERPARAMS_DIR / "ais_ppo.yml").read_text())
    ids = [env_id for env_id in gym.registry if env_id.startswith("popgym-")]
    assert len(ids) >= 42
    for env_id in ids:
        env = gym.make(env_id)
        entry = with_memory_entry(entries, env_id)[env_id]
        expected = MEMORY_ENTRY_BOX_ACTIONS if isinstance(env.action_space, spaces.Box) else MEMORY_ENTRY
        assert entry == entries[expected], env_id
        assert entry["env_wrapper"] == ["sb3_ais.common.wrappers.popgym_observation"]
        wrapped = popgym_observation(env)
        assert isinstance(wrapped.observation_space, spaces.Box), env_id
        # One-hot where the observation is discrete; the previous action exactly where POPGym says the task needs it.
        if isinstance(env.observation_space, spaces.Box):
            assert wrapped is env
        else:
            assert wrapped.previous_action == env.unwrapped.obs_requires_prev_action, env_id
            observation, _ = wrapped.reset(seed=0)
            assert set(np.unique(observation)) <= {0.0, 1.0}
    # An id's own entry wins; ids of other suites are left to rl-zoo.
    assert with_memory_entry({"popgym-RepeatPreviousEasy-v0": {"n_envs": 1}, **entries}, "popgym-RepeatPreviousEasy-v0")[
        "popgym-RepeatPreviousEasy-v0"
    ] == {"n_envs": 1}
    assert "Hopper-v5" not in with_memory_entry({"default": {}}, "Hopper-v5")


# One process runs python -m sb3_ais.zoo train's entry point for every POPGym id in turn (the imports once, not 42 times).
_EVERY_ID = """
import sys, traceback
import gymnasium as gym, popgym
from sb3_ais.zoo.__main__ import main
algo, folder = sys.argv[1], sys.argv[2]
failed = []
for env_id in [e for e in gym.registry if e.startswith("popgym-")]:
    try:
        main(["train", "--algo", algo, "--env", env_id, "-n", "128", "-f", folder, "--seed", "0", "--device", "cpu",
              "--verbose", "0", "-params", "n_envs:2", "n_steps:64", "batch_size:64", "n_epochs:1",
              "policy_kwargs:dict(gru_hidden_size=8, detach_ais=False)"])
    except BaseException:
        failed.append((env_id, traceback.format_exc()[-1500:]))
print("trained", len([e for e in gym.registry if e.startswith("popgym-")]), "ids; failed:", failed)
sys.exit(1 if failed else 0)
"""


@pytest.mark.slow
@pytest.mark.parametrize("algo", ["ais_ppo", "gru_ppo"])
def test_zoo_trains_every_popgym_id(popgym, tmp_path, algo):
    # One update per id through the zoo's train entry point, with the shared entry's wrapper and VecNormalize.
    command = [sys.executable, "-c", _EVERY_ID, algo, str(tmp_path)]
    completed = subprocess.run(command, cwd=tmp_path, capture_output=True, text=True, timeout=1800, check=False)
    assert completed.returncode == 0, completed.stdout[-4000:] + completed.stderr[-2000:]
    assert len(list(tmp_path.rglob("*.zip"))) >= 42
