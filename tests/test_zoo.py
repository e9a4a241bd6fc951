"""rl-zoo integration: train, enjoy, the shipped default config, and Optuna with a shared SQLite storage."""

import subprocess
import sys
from pathlib import Path

import optuna
import pytest
import yaml

from sb3_ais import AISPPO
from sb3_ais.zoo import HYPERPARAMS_DIR, with_default_config
from tests.helpers import evaluated_entry

SMALL = ["-params", "n_steps:64", "batch_size:32", "n_epochs:1", "sequence_length:8", "policy_kwargs:dict(gru_hidden_size=16)",
         "ais_learning_rate:'lin_0.003'"]  # fmt: skip


def _zoo(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "sb3_ais.zoo", *args], cwd=cwd, capture_output=True, text=True, timeout=600, check=False
    )


def test_default_config_is_added_only_for_our_algorithms():
    assert with_default_config(["--algo", "ais_ppo", "--env", "X"])[-1] == str(HYPERPARAMS_DIR / "ais_ppo.yml")
    assert with_default_config(["--algo=gru_ppo"])[-1] == str(HYPERPARAMS_DIR / "gru_ppo.yml")
    assert with_default_config(["--algo", "ais_ppo", "-conf", "mine.yml"]) == ["--algo", "ais_ppo", "-conf", "mine.yml"]
    assert with_default_config(["--algo", "ppo"]) == ["--algo", "ppo"]
    # Every form rl_zoo3's parser takes for the user's own file keeps it (the last --conf-file given would win).
    for given in (["-conf=mine.yml"], ["--conf", "mine.yml"], ["--conf-file=mine.yml"], ["--conf-f", "mine.yml"]):
        assert with_default_config(["--algo", "ais_ppo", *given]) == ["--algo", "ais_ppo", *given]


@pytest.mark.parametrize("algo", ["ais_ppo", "gru_ppo", "ais_ppo_paper", "gru_ppo_paper"])
def test_hyperparameter_files_cover_the_paper_tasks(algo):
    entries = yaml.safe_load((HYPERPARAMS_DIR / f"{algo}.yml").read_text())
    for env in (
        "HalfCheetah-v5",
        "Hopper-v5",
        "Walker2d-v5",
        "Ant-v5",
        "Humanoid-v5",
        "Swimmer-v5",
        "CartPoleNoVel-v1",
        "PendulumNoVel-v1",
        "MountainCarContinuousNoVel-v0",
        "default",
    ):
        assert env in entries, env
    hopper = entries["Hopper-v5"]
    if algo.endswith("_paper"):  # the paper's table, without normalisation
        assert hopper["n_steps"] == 2048 and hopper["n_epochs"] == 12 and "normalize" not in hopper
    else:  # the factor study's best configuration
        assert hopper["normalize"] and "log_std_init=-2" in hopper["policy_kwargs"]
    assert ("ais_lambda" in hopper) == algo.startswith("ais_ppo")


@pytest.mark.parametrize("pair", [("ais_ppo", "gru_ppo"), ("ais_ppo_paper", "gru_ppo_paper")])
def test_gru_ppo_entries_differ_from_ais_ppo_only_by_the_ais_loss(pair):
    # The baseline on the same code path gets the same preprocessing and PPO settings; only ais_* keys differ, and
    # in policy_kwargs next_state_indices (what the next-state head predicts: GRU-PPO has no such head).
    def without_next_state_indices(entry: dict) -> dict:
        entry = evaluated_entry(entry, [])
        entry.get("policy_kwargs", {}).pop("next_state_indices", None)
        return entry

    ais, gru = (yaml.safe_load((HYPERPARAMS_DIR / f"{name}.yml").read_text()) for name in pair)
    assert set(ais) == set(gru)
    for env in ais:
        assert "next_state_indices" not in gru[env].get("policy_kwargs", ""), env
        ppo_part = {key: value for key, value in ais[env].items() if not key.startswith("ais_")}
        assert without_next_state_indices(ppo_part) == without_next_state_indices(gru[env]), env


def test_usage_error_without_command():
    result = subprocess.run([sys.executable, "-m", "sb3_ais.zoo"], capture_output=True, text=True, check=False)
    assert result.returncode == 2 and "train" in result.stderr


def test_train_then_enjoy(tmp_path):
    train = _zoo("train", "--algo", "ais_ppo", "--env", "CartPoleNoVel-v1", "-n", "1024", "-f", "logs", "--seed", "1",
                 "--eval-freq", "512", "--eval-episodes", "2", *SMALL, cwd=tmp_path)  # fmt: skip
    assert train.returncode == 0, train.stderr[-2000:]
    run_dir = tmp_path / "logs" / "ais_ppo" / "CartPoleNoVel-v1_1"
    assert (run_dir / "CartPoleNoVel-v1.zip").exists() and (run_dir / "evaluations.npz").exists()
    model = AISPPO.load(run_dir / "CartPoleNoVel-v1.zip")
    assert model.ais_lr_schedule(1.0) == pytest.approx(0.003) and model.ais_lr_schedule(0.5) == pytest.approx(0.0015)
    enjoy = _zoo("enjoy", "--algo", "ais_ppo", "--env", "CartPoleNoVel-v1", "-f", "logs", "--no-render", "-n", "50",
                 cwd=tmp_path)  # fmt: skip
    assert enjoy.returncode == 0, enjoy.stderr[-2000:]


def test_optuna_study_shared_through_sqlite(tmp_path):
    storage = f"sqlite:///{tmp_path / 'study.db'}"
    common = ["train", "--algo", "ais_ppo", "--env", "Pendulum-v1", "-n", "256", "-optimize", "--n-trials", "1",
              "--n-jobs", "1", "--sampler", "random", "--pruner", "none", "--storage", storage, "--study-name", "shared",
              "--eval-episodes", "1", "-f", "logs"]  # fmt: skip
    for seed in ("1", "2"):  # two processes (think: two machines) adding trials to one study
        result = _zoo(*common, "--seed", seed, cwd=tmp_path)
        assert result.returncode == 0, result.stderr[-2000:]
    study = optuna.load_study(study_name="shared", storage=storage)
    complete = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    assert len(complete) == 2
    assert {"ais_lambda", "ais_learning_rate", "ais_ipm", "gru_hidden_size"} <= set(complete[0].params)


def test_optuna_parameters_convert_to_aisppo_arguments():
    from sb3_ais.zoo import convert_ais_ppo_params

    params = dict(
        n_steps_pow=6, batch_size_pow=5, one_minus_gamma=0.01, one_minus_gae_lambda=0.05, learning_rate=1e-3,
        n_epochs=5, clip_range=0.2, sequence_length=64, gru_hidden_size=64, ais_lambda=0.5, ais_learning_rate=2e-3,
        ais_ipm="mmd_energy",
    )  # fmt: skip
    converted = convert_ais_ppo_params(params)
    assert converted["n_steps"] == 64 and converted["batch_size"] == 32 and converted["gamma"] == pytest.approx(0.99)
    assert converted["sequence_length"] == 32  # no longer than a minibatch of sequences
    assert convert_ais_ppo_params({**params, "sequence_length": "episode"})["sequence_length"] == "episode"
    without_ais = {key: value for key, value in params.items() if not key.startswith("ais_")}
    assert "ais_lambda" not in convert_ais_ppo_params(without_ais)
    AISPPO("AISGRUPolicy", "Pendulum-v1", **{**converted, "sequence_length": "episode"})  # a legal configuration


def test_a_trial_keeps_the_entrys_policy_kwargs_and_fits_the_ais_minibatches_to_the_sampled_rollout():
    from sb3_ais.zoo import with_entry_kept

    # Hopper-v5's entry: actor_critic_input and an AIS minibatch of 512, which a sampled 256-step rollout cannot hold.
    entry = {"ais_batch_size": 512, "policy_kwargs": {"actor_critic_input": "ais_and_observation", "gru_hidden_size": 256}}
    sampled = {"n_steps": 256, "batch_size": 64, "policy_kwargs": {"gru_hidden_size": 64}}
    kept = with_entry_kept(sampled, entry, use_ais_loss=True)
    assert kept["policy_kwargs"] == {"actor_critic_input": "ais_and_observation", "gru_hidden_size": 64}
    assert kept["ais_batch_size"] is None and kept["n_steps"] == 256
    assert "ais_batch_size" not in with_entry_kept(sampled, entry, use_ais_loss=False)  # GRUPPO has no AIS minibatches
    assert with_entry_kept(sampled, None, use_ais_loss=False)["policy_kwargs"] == {"gru_hidden_size": 64}
    assert sampled["policy_kwargs"] == {"gru_hidden_size": 64}  # not changed in place


@pytest.mark.parametrize("env_id, entry", [("CartPoleNoVel-v1", "popgym"), ("PendulumNoVel-v1", "popgym_box_actions")])
def test_memory_entry_flag_trains_any_env_with_the_shared_memory_entry(tmp_path, env_id, entry):
    train = _zoo("train", "--algo", "ais_ppo", "--env", env_id, "--memory-entry", "-n", "256", "-f", "logs", "--seed", "0",
                 "-params", "n_envs:2", "n_steps:64", "batch_size:64", "n_epochs:1", cwd=tmp_path)  # fmt: skip
    assert train.returncode == 0, train.stderr[-2000:]
    used = yaml.unsafe_load(next((tmp_path / "logs").rglob("config.yml")).read_text())
    shared = yaml.safe_load((HYPERPARAMS_DIR / "ais_ppo.yml").read_text())[entry]
    own = yaml.safe_load((HYPERPARAMS_DIR / "ais_ppo.yml").read_text())[env_id]
    expected = {**shared, "n_envs": 2, "n_steps": 64, "batch_size": 64, "n_epochs": 1}
    assert {key: used[key] for key in expected} == expected and shared != own
    enjoy = _zoo("enjoy", "--algo", "ais_ppo", "--env", env_id, "--memory-entry", "-f", "logs", cwd=tmp_path)
    assert enjoy.returncode != 0 and "--memory-entry is a train flag" in enjoy.stderr


def test_memory_entry_flag_needs_a_yaml_config():
    from sb3_ais.zoo.__main__ import main

    with pytest.raises(SystemExit, match="--memory-entry reads the shared entry of a yaml config file"):
        main(["train", "--memory-entry", "--algo", "ppo", "--env", "CartPole-v1", "--conf-file", "hyperparams.py"])
