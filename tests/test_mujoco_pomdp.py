"""The partially observed MuJoCo ids (issue 50): the index table against gymnasium, the wrapper, and every row's entry."""

import argparse
import os
import re
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

import sb3_ais  # noqa: F401  (registers the ids)
from sb3_ais import shipped_hyperparameters
from sb3_ais.envs.mujoco_pomdp import (
    OBSERVATION_LAYOUTS,
    PARTIALLY_OBSERVED_IDS,
    PartialMuJoCoObservation,
    base_env_id,
)
from tests.helpers import benchmark_script, evaluated_entry

ROOT = Path(__file__).resolve().parents[1]
IDS = list(PARTIALLY_OBSERVED_IDS)


def test_the_ids_are_registered_with_the_base_tasks_time_limit():
    assert sorted(IDS) == sorted(
        f"{name}-{letter}-v5" for name in ("HalfCheetah", "Hopper", "Walker2d", "Ant") for letter in "PV"
    )
    for env_id, (task, _) in PARTIALLY_OBSERVED_IDS.items():
        assert gym.envs.registration.parse_env_id(env_id) == (None, task.removesuffix("-v5") + env_id[-5:-3], 5)
        assert gym.spec(env_id).max_episode_steps == gym.spec(task).max_episode_steps == 1000
        assert base_env_id(env_id) == task
    assert base_env_id("Hopper-v5") is None and base_env_id("popgym-RepeatPreviousEasy-v0") is None


@pytest.mark.parametrize("task", list(OBSERVATION_LAYOUTS))
def test_the_index_table_is_gymnasiums_observation_layout(task):
    # The table must follow gymnasium: a change of the v5 observation fails here, not silently in a study.
    env = gym.make(task).unwrapped
    layout = OBSERVATION_LAYOUTS[task]
    structure = env.observation_structure
    assert env._exclude_current_positions_from_observation  # the default the table is for
    assert layout.skipped_qpos == structure["skipped_qpos"] == {"Ant-v5": 2}.get(task, 1)
    assert layout.positions == range(0, structure["qpos"]) and len(layout.positions) == env.model.nq - layout.skipped_qpos
    assert layout.velocities == range(structure["qpos"], structure["qpos"] + structure["qvel"])
    assert len(layout.velocities) == env.model.nv
    assert layout.size == env.observation_space.shape[0] == sum(v for k, v in structure.items() if k != "skipped_qpos")
    # Only Ant has entries after its velocities: its contact forces (13 bodies x 6), which both variants drop.
    rest = {key: value for key, value in structure.items() if key not in ("skipped_qpos", "qpos", "qvel")}
    assert rest == ({"cfrc_ext": layout.size - layout.velocities.stop} if task == "Ant-v5" else {})
    assert (task == "Ant-v5") == (layout.size > layout.velocities.stop)
    env.close()


def test_the_docs_table_is_the_codes():
    text = (ROOT / "docs" / "pomdp.md").read_text()
    row = re.compile(
        r"^\| `(\S+-v5)` \| (\d+) \| (\d+)–(\d+): `qpos\[(\d+):\]` \((\d+)\) \| (\d+)–(\d+): `qvel`[^|]*\((\d+)\) \|"
    )
    documented = {}
    for line in text.splitlines():
        if match := row.match(line):
            task, size, p0, p1, skipped, p_count, v0, v1, v_count = match.groups()
            assert int(p1) - int(p0) + 1 == int(p_count) and int(v1) - int(v0) + 1 == int(v_count), line
            documented[task] = (range(int(p0), int(p1) + 1), range(int(v0), int(v1) + 1), int(skipped), int(size))
    assert documented == {
        task: (layout.positions, layout.velocities, layout.skipped_qpos, layout.size)
        for task, layout in OBSERVATION_LAYOUTS.items()
    }
    for env_id in IDS:
        assert f"`{env_id}`" in text, env_id


@pytest.mark.parametrize("env_id", IDS)
def test_the_observation_is_the_kept_slice_of_qpos_or_qvel(env_id):
    task, observed = PARTIALLY_OBSERVED_IDS[env_id]
    layout = OBSERVATION_LAYOUTS[task]
    env = gym.make(env_id)
    env.action_space.seed(0)
    data = env.unwrapped.data

    def expected() -> np.ndarray:
        if observed == "positions":
            return data.qpos[layout.skipped_qpos :]
        clip = layout.velocity_clip
        return data.qvel if clip is None else np.clip(data.qvel, -clip, clip)

    obs, _ = env.reset(seed=0)
    np.testing.assert_array_equal(obs, expected())
    for _ in range(5):
        obs, *_ = env.step(env.action_space.sample())
        np.testing.assert_array_equal(obs, expected())
        assert env.observation_space.contains(obs)
    # The space: the base task's Box at the kept indices (bounds and dtype).
    base_space = gym.make(task).observation_space
    kept = np.asarray(getattr(layout, observed))
    assert env.observation_space.shape == (len(kept),) and env.observation_space.dtype == base_space.dtype == np.float64
    np.testing.assert_array_equal(env.observation_space.low, base_space.low[kept])
    np.testing.assert_array_equal(env.observation_space.high, base_space.high[kept])
    env.close()


@pytest.mark.parametrize("env_id", ["Hopper-P-v5", "Walker2d-V-v5", "Ant-P-v5"])
def test_rewards_and_termination_are_the_base_tasks(env_id):
    task, observed = PARTIALLY_OBSERVED_IDS[env_id]
    variant, base = gym.make(env_id), gym.make(task)
    kept = np.asarray(getattr(OBSERVATION_LAYOUTS[task], observed))
    variant_obs, _ = variant.reset(seed=1)
    base_obs, _ = base.reset(seed=1)
    actions = np.random.default_rng(0).uniform(-1, 1, size=(300, *base.action_space.shape))
    for action in actions:
        variant_obs, variant_reward, variant_terminated, variant_truncated, _ = variant.step(action)
        base_obs, base_reward, base_terminated, base_truncated, _ = base.step(action)
        np.testing.assert_array_equal(variant_obs, base_obs[kept])
        assert (variant_reward, variant_terminated, variant_truncated) == (base_reward, base_terminated, base_truncated)
        if base_terminated:
            break
    # Random actions topple the hopper and the walker within 300 steps: they end as the base task does.
    assert base_terminated or env_id == "Ant-P-v5"


def test_the_time_limit_is_the_base_tasks():
    env = gym.make("HalfCheetah-V-v5")  # never terminates: the episode ends at the time limit
    env.reset(seed=0)
    zeros = np.zeros(env.action_space.shape)
    ends = [env.step(zeros)[2:4] for _ in range(1000)]
    assert ends[-1] == (False, True) and not any(terminated or truncated for terminated, truncated in ends[:-1])


def test_the_wrapper_refuses_what_it_has_no_layout_for():
    with pytest.raises(ValueError, match="HalfCheetah-v5, Hopper-v5, Walker2d-v5, Ant-v5") as error:
        PartialMuJoCoObservation(gym.make("Swimmer-v5"), "positions")
    assert "'Swimmer-v5'" in str(error.value)
    with pytest.raises(ValueError, match="positions, velocities"):
        PartialMuJoCoObservation(gym.make("Hopper-v5"), "accelerations")
    # Keyword arguments that move the entries would make the table pick the wrong ones.
    with pytest.raises(ValueError, match="laid out"):
        gym.make("Hopper-P-v5", exclude_current_positions_from_observation=False)
    # A task made by hand: its spec names the task; the same observation as the registered id.
    wrapped = PartialMuJoCoObservation(gym.make("Walker2d-v5"), "velocities")
    registered = gym.make("Walker2d-V-v5")
    np.testing.assert_array_equal(wrapped.reset(seed=3)[0], registered.reset(seed=3)[0])
    # Keyword arguments that keep the layout go to the base task.
    assert gym.make("Ant-V-v5", ctrl_cost_weight=0.1).unwrapped._ctrl_cost_weight == 0.1


# --- Entries: every config file of the five rows, every id, resolved as its base task's entry ---

# The config files the rows train with (benchmarks/learning.py's CONFIG names), and the paper's tables.
CONFIGS = ["ais_ppo", "gru_ppo", "ais_ppo_paper", "gru_ppo_paper", "ppo", "ppo_lstm", "ppo_lstm_ais_settings"]


def _rl_zoo_entry(zoo_algo: str, config: Path, env_id: str, tmp_path: Path) -> dict:
    from rl_zoo3.exp_manager import ExperimentManager

    from sb3_ais.zoo import register_with_zoo

    register_with_zoo()  # what python -m sb3_ais.zoo does before rl-zoo reads the file
    manager = ExperimentManager(argparse.Namespace(), zoo_algo, env_id, str(tmp_path), config=str(config), verbose=0)
    hyperparams, _ = manager.read_hyperparameters()
    return hyperparams


def test_every_id_gets_its_base_tasks_entry_in_every_config_file(tmp_path):
    learning = benchmark_script("learning")
    for name in CONFIGS:
        config = learning.CONFIG[name]
        zoo_algo = learning.ZOO_NAMES.get(name, name)
        entries = yaml.safe_load(config.read_text())
        for env_id, (task, _) in PARTIALLY_OBSERVED_IDS.items():
            assert env_id not in entries, (name, env_id)  # the base task's entry is the one source
            if task not in entries:  # the paper's RecurrentPPO table has no Ant (no row of issue 50 trains it)
                assert name == "ppo_lstm" and task == "Ant-v5" and "default" not in entries
                for env in (env_id, task):
                    with pytest.raises(ValueError, match="Hyperparameters not found"):
                        _rl_zoo_entry(zoo_algo, config, env, tmp_path)
                continue
            # rl-zoo's read (python -m sb3_ais.zoo train) and the benchmark runner's.
            assert _rl_zoo_entry(zoo_algo, config, env_id, tmp_path) == entries[task], (name, env_id)
            assert learning.config_entry(name, env_id) == entries[task], (name, env_id)
            if name in ("ais_ppo", "gru_ppo", "ais_ppo_paper", "gru_ppo_paper"):  # and make_shipped's
                ours, theirs = (shipped_hyperparameters(zoo_algo, env, config) for env in (env_id, task))
                assert ours.entry == task and replace(ours, env_id=task) == theirs, (name, env_id)
    # An entry of the id's own wins (as in rl-zoo), and a file without the base task's entry falls to its default.
    from sb3_ais.hyperparams.base_entries import with_base_entry

    own = {"Hopper-v5": {"n_steps": 1}, "Hopper-P-v5": {"n_steps": 2}, "default": {"n_steps": 3}}
    assert with_base_entry(own, "Hopper-P-v5") is own and with_base_entry(own, "Hopper-V-v5")["Hopper-V-v5"] == {"n_steps": 1}
    assert "Ant-P-v5" not in with_base_entry(own, "Ant-P-v5")


def test_the_ant_ppo_rows_take_ants_overrides():
    # The fresh table's Ant PPO row is PPO with AISPPO's settings (-params overrides per env): the variants take them.
    learning = benchmark_script("learning")
    for env_id in ("Ant-P-v5", "Ant-V-v5"):
        assert learning.overrides_for("ppo_ais_settings", env_id) == learning.overrides_for("ppo_ais_settings", "Ant-v5")
    with pytest.raises(ValueError, match="no overrides for Hopper-P-v5"):
        learning.overrides_for("ppo_ais_settings", "Hopper-P-v5")


# --- Training through the zoo: the five rows on every id ---


def _row_command(row: str, env_id: str) -> tuple[str, list[str]]:
    """
    The zoo algorithm and the config and ``-params`` arguments of a row of issue 50 on an id, as the fresh MuJoCo
    table configures the row (benchmarks/learning.py's configurations).
    """
    learning = benchmark_script("learning")
    ant = base_env_id(env_id) == "Ant-v5"
    name, extra = {
        "ais_ppo": ("ais_ppo", []),
        "gru_ppo": ("gru_ppo", []),
        # Ant has no tuned PPO: the fresh table's Ant row is PPO on AISPPO's settings.
        "ppo": ("ppo_ais_settings" if ant else "ppo", []),
        "ppo_frame_stack_4": ("ppo_ais_settings" if ant else "ppo", ["frame_stack:4"]),
        "ppo_lstm_ais_settings": ("ppo_lstm_ais_settings", []),
    }[row]
    zoo_algo, overrides = learning.overrides_for(name, env_id)
    overrides = [*overrides, *extra]
    arguments = ["--algo", learning.ZOO_NAMES.get(zoo_algo, zoo_algo), "--conf-file", str(learning.CONFIG[zoo_algo])]
    return zoo_algo, [*arguments, *(["-params", *overrides] if overrides else [])]


ROWS = ["ais_ppo", "gru_ppo", "ppo", "ppo_frame_stack_4", "ppo_lstm_ais_settings"]


def _train_and_check(tmp_path: Path, row: str, env_id: str, steps: int, params: list[str]) -> dict:
    zoo_algo, arguments = _row_command(row, env_id)
    command = [sys.executable, "-m", "sb3_ais.zoo", "train", "--env", env_id, "-n", str(steps), "-f", "logs", "--seed", "0",
               "--num-threads", "1", "--device", "cpu", "--verbose", "0", *arguments]  # fmt: skip
    if params:  # after the row's own -params, if any (rl-zoo reads one list; later values win)
        command += params if "-params" in arguments else ["-params", *params]
    # This checkout's sb3_ais, wherever the environment's is installed from (the run is in tmp_path).
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))}
    result = subprocess.run(command, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=900, check=False)
    assert result.returncode == 0, (row, env_id, result.stderr[-3000:])
    config = next((tmp_path / "logs").rglob(f"{env_id}_*/{env_id}/config.yml"))
    used = evaluated_entry(dict(yaml.unsafe_load(config.read_text())), [])
    base_entry = yaml.safe_load(benchmark_script("learning").CONFIG[zoo_algo].read_text())[base_env_id(env_id)]
    given = arguments[arguments.index("-params") + 1 :] if "-params" in arguments else []
    assert used == evaluated_entry(base_entry, [*given, *params]), (row, env_id)
    return used


def test_a_partially_observed_id_trains_through_the_zoo(tmp_path):
    # The fast representative of the slow test below: AISPPO on Ant-P-v5 (its contact forces dropped too), small.
    from sb3_ais import AISPPO

    small = ["n_steps:64", "batch_size:32", "n_epochs:1", "sequence_length:8"]
    _train_and_check(tmp_path, "ais_ppo", "Ant-P-v5", 128, small)
    model = AISPPO.load(next((tmp_path / "logs").rglob("Ant-P-v5.zip")))
    assert model.observation_space.shape == (13,)


@pytest.mark.slow
@pytest.mark.parametrize("row", ROWS)
@pytest.mark.parametrize("env_id", IDS)
def test_every_row_trains_on_every_id_through_the_zoo(tmp_path, row, env_id):
    # Each row's own entry, unchanged, for 2048 steps: one rollout and update where n_steps is 2048, four on Hopper.
    _train_and_check(tmp_path, row, env_id, 2048, [])
