"""The benchmark scripts: the learning runner, its configurations, the declared studies and the Makefile's jobs."""

import argparse
import itertools
import json
import os
import re
import shlex
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import torch

from tests.helpers import evaluated_entry, fake_result, reporting_module

ROOT = Path(__file__).resolve().parents[1]


def test_learning_runner_skips_finished_jobs(tmp_path):
    fake_result(tmp_path, "ppo", 0, 1.0)
    done = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "learning.py"), "--algos", "ppo", "--envs", "Fake-v0", "--seeds", "0",
         "--budget", "3000", "--eval-freq", "1000", "--results", str(tmp_path)], check=True, capture_output=True, text=True,
    )  # fmt: skip
    assert "0 jobs to run" in done.stdout
    assert np.isclose(json.loads((tmp_path / "ppo__Fake-v0__0.json").read_text())["returns"][-1][0], 1.0)


def test_a_row_named_as_a_runner_configuration_takes_no_other_settings(monkeypatch):
    learning = _load_script("learning")
    studies = learning.load_studies()
    study = studies["memory_test"]
    row = study.row("ppo_frame_stack_16")
    # As if the declaration gave the frame-stacked row overrides: the runner would run its name's configuration.
    changed = replace(study, rows=(replace(row, overrides=("n_steps:64",)),))
    monkeypatch.setattr(learning.variants, "load_studies", lambda: {"memory_test": changed})
    with pytest.raises(ValueError, match=r"'ppo_frame_stack_16' .* takes no overrides"):
        learning.study_rows()


def test_a_result_file_of_other_settings_is_not_taken_for_the_declared_job(tmp_path, monkeypatch):
    learning = _load_script("learning")
    (tmp_path / "s.yml").write_text(
        f"kind: study\ndescription: d\nresults: {tmp_path / 'results'}\nseeds: [0]\nbudget: 6000\neval_freq: 1000\n"
        "eval_episodes: 2\ntasks:\n  Fake-v0:\nrows:\n  ppo: {config: ppo}\n"
    )
    monkeypatch.setattr(learning, "load_studies", lambda: {"s": learning.load_study(tmp_path / "s.yml")})
    args = learning.build_parser().parse_args(["--study", "s"])
    assert len(learning.study_todo(args, set())) == 1
    fake_result(tmp_path / "results", "ppo", 0, 1.0)  # budget 3000: a job of another study's settings
    with pytest.raises(SystemExit, match=r"budget, eval_freq, eval_episodes \(3000, 1000, 2\); study s declares"):
        learning.study_todo(args, set())


def test_a_truncated_result_file_is_a_job_to_run_again(tmp_path):
    learning = _load_script("learning")
    fake_result(tmp_path, "ppo", 0, 1.0)
    whole = tmp_path / "ppo__Fake-v0__0.json"
    assert learning.is_finished(whole)
    whole.write_text(whole.read_text()[:40])  # as a job killed mid-write would have left it before writes were atomic
    assert not learning.is_finished(whole) and not learning.is_finished(tmp_path / "missing.json")


@pytest.mark.parametrize(
    "arguments, message",
    [
        (["--jobs", "0"], "--jobs must be at least 1"),
        (["--budget", "1000", "--eval-freq", "2000"], "--eval-freq <= --budget"),
        (["--algos", "ppo_frame_stack_1"], "unknown algorithm 'ppo_frame_stack_1'"),
        (["--algos", "ppo_mlp"], "unknown algorithm 'ppo_mlp'"),
        (["--shard", "1/2"], "--shard not read without --study"),
        # (The runner here always gives --results.)
        (["--study", "memory_test", "--budget", "1000"], "--budget, --results not read with --study"),
        (["--study", "memory_test", "--eval-freq=10"], "--eval-freq, --results not read with --study"),
    ],
)
def test_learning_runner_rejects_bad_arguments(tmp_path, arguments, message):
    runner = [sys.executable, str(ROOT / "benchmarks" / "learning.py"), "--algos", "ppo", "--envs", "Fake-v0"]
    failed = subprocess.run([*runner, "--results", str(tmp_path), *arguments], capture_output=True, text=True)
    assert failed.returncode != 0 and message in failed.stderr


def test_frame_stack_size_is_a_parameter():
    learning = _load_script("learning")
    assert learning.overrides_for("ppo_frame_stack_8", "popgym-A-v0") == ("ppo", ["frame_stack:8"])
    assert learning.overrides_for("ppo_frame_stack_16", "popgym-A-v0") == ("ppo", ["frame_stack:16"])
    with pytest.raises(ValueError, match="k >= 2"):
        learning.variant("ppo_frame_stack_x")


def _load_script(name: str):
    import importlib.util

    spec = importlib.util.spec_from_file_location(name, ROOT / "benchmarks" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_memory_throughput_rows_are_the_memory_default_the_former_entry_and_one_change_each():
    throughput = _load_script("throughput")
    env = throughput.make_memory_env("popgym-RepeatPreviousEasy-v0", seed=0)
    models = {name: throughput.make_memory_model(name, env, seed=0) for name in throughput.MEMORY_ALGORITHMS}
    for name, model in models.items():
        assert (model.n_steps, model.batch_size, model.n_epochs) == (128, 256, 10), name
    shipped, detached = models["AISPPO"], models["AISPPO-detached"]
    # The memory default (selection round 5) against the entry before it.
    assert not shipped.policy.detach_ais and detached.policy.detach_ais
    assert (shipped.ais_lr_schedule(1.0), detached.ais_lr_schedule(1.0)) == (3e-4, 1e-3)
    assert shipped.ais_standardize_rewards and not detached.ais_standardize_rewards
    assert models["AISPPO-episode"].sequence_length == "episode" and models["AISPPO-latent"].ais_next_state_target == "latent"
    assert not models["AISPPO-episode"].policy.detach_ais
    assert shipped.taped_gru_gradients and not models["AISPPO-two-passes"].taped_gru_gradients


def test_throughput_models_share_the_papers_configuration():
    import pytest

    throughput = _load_script("throughput")
    from stable_baselines3.common.env_util import make_vec_env

    # The rows of the MuJoCo setting (the others are --setting memory's only).
    for name in (n for n in throughput.ALGORITHMS if n not in throughput.MEMORY_ONLY):
        model = throughput.make_model(name, make_vec_env("Hopper-v5", n_envs=1), 1, seed=0)
        assert (model.n_steps, model.batch_size, model.n_epochs) == (2048, 512, 12), name
        if name.startswith("AISPPO"):
            assert model.policy.detach_ais == (name not in ("AISPPO-undetached", "AISPPO-state-target")), name
        if name.startswith(("AISPPO", "GRU-PPO")):
            assert model.taped_gru_gradients == (not name.endswith("-autograd")), name
    # Hopper-v5's 11 observation entries are all state (qpos without x, qvel); Humanoid-v5 leads with 45 of 348.
    assert throughput.make_model("AISPPO-state-target", make_vec_env("Hopper-v5"), 1, 0).policy.next_state_indices == list(
        range(11)
    )
    assert throughput.mujoco_state_size(make_vec_env("Humanoid-v5")) == 45
    with pytest.raises(ValueError, match="no MuJoCo `data`"):
        throughput.mujoco_state_size(make_vec_env("Pendulum-v1"))
    with pytest.raises(ValueError, match="does not start with qpos"):  # Reacher's starts with cos and sin of angles
        throughput.mujoco_state_size(make_vec_env("Reacher-v5"))
    # The headline RecurrentPPO is matched to the GRU methods: one recurrent layer of 256 for actor and critic.
    matched = throughput.make_model("RecurrentPPO", "Pendulum-v1", 1, 0).policy
    assert matched.lstm_actor.hidden_size == 256 and matched.shared_lstm and matched.lstm_critic is None
    two = throughput.make_model("RecurrentPPO-two-LSTMs", "Pendulum-v1", 1, 0).policy
    assert two.lstm_actor.hidden_size == two.lstm_critic.hidden_size == 256
    assert throughput.make_model("AISPPO", "Pendulum-v1", 1, 0).policy.gru.hidden_size == 256
    assert throughput.make_model("PPO", "Pendulum-v1", 4, 0).n_steps == 512  # same rollout size with 4 envs
    with pytest.raises(ValueError, match="unknown algorithm"):
        throughput.make_model("DQN", "Pendulum-v1", 1, 0)


def test_throughput_times_the_parts_of_the_update():
    import torch as th

    throughput = _load_script("throughput")
    backward = th.Tensor.backward
    model = throughput.make_model("AISPPO", "Pendulum-v1", 4, seed=0)  # n_steps 512 on one env: one quick update
    phases = throughput.time_phases(model, updates=1)
    assert th.Tensor.backward is backward  # the timing wrapper is removed again
    parts = [phases[part] for part in throughput.UPDATE_PARTS]
    assert all(part > 0 for part in parts)
    assert sum(parts) <= phases["train_s"] <= phases["total_s"]
    assert "gru_forward_s" not in throughput.time_phases(throughput.make_model("PPO", "Pendulum-v1", 4, 0), updates=1)


def test_throughput_times_the_memory_defaults_one_recurrence_on_the_cpu_clock():
    import time

    throughput = _load_script("throughput")
    from sb3_ais.ais_ppo import sequence_passes
    from sb3_ais.common import optimizer_steps

    weight_gradients, grad, backward = optimizer_steps.gru_weight_gradients, torch.autograd.grad, torch.Tensor.backward
    encode = sequence_passes.encode_sequence_batch
    env = throughput.make_memory_env("popgym-RepeatPreviousEasy-v0", seed=0)
    phases = throughput.time_phases(throughput.make_memory_model("AISPPO", env, seed=0), 1, time.process_time)
    # Every timing wrapper is removed again (a wrapper left behind would add a later model's time to this one's).
    assert optimizer_steps.gru_weight_gradients is weight_gradients and torch.autograd.grad is grad
    assert sequence_passes.encode_sequence_batch is encode
    assert torch.Tensor.backward is backward
    assert all(phases[part] > 0 for part in ("gru_forward_s", "backward_s", "ais_loss_s", "ppo_step_s"))
    assert phases["train_s"] <= phases["total_s"] and phases["steps_per_s"] == 1024 / phases["total_s"]
    # The update's parts lie inside it, also for a second model timed after the first.
    later = throughput.time_phases(throughput.make_memory_model("AISPPO", env, seed=1), 1, time.process_time)
    for timed in (phases, later):
        assert sum(timed[part] for part in throughput.UPDATE_PARTS) <= timed["train_s"]


def test_shipped_mujoco_defaults_are_the_factor_study_configurations_they_cite():
    # ais_ppo.yml's MuJoCo entries must be what the factor study ran (the paper's file plus the variant's overrides),
    # so that the study's rows are the shipped defaults' results.
    import yaml

    learning = _load_script("learning")
    hyperparams = ROOT / "sb3_ais" / "hyperparams"
    shipped = yaml.safe_load((hyperparams / "ais_ppo.yml").read_text())
    paper = yaml.safe_load((hyperparams / "ais_ppo_paper.yml").read_text())
    for env, variant in learning.SHIPPED_VARIANTS.items():
        _, overrides = learning.overrides_for(variant, env)
        ran = evaluated_entry(paper[env], overrides, drop_none=False)
        assert evaluated_entry(shipped[env], [], drop_none=False) == ran, env


@pytest.mark.parametrize("task", ["HalfCheetah", "Hopper", "Walker2d", "Ant", "Humanoid", "Swimmer"])
def test_ppo_mujoco_entries_are_rl_zoos_v4_entries(task):
    # The PPO rows are rl-zoo's tuned values for the -v4 task (its MuJoCo defaults where it has none), unchanged.
    import yaml
    from rl_zoo3 import __file__ as zoo_init

    zoo = yaml.load((Path(zoo_init).parent / "hyperparams" / "ppo.yml").read_text(), Loader=yaml.UnsafeLoader)
    ours = yaml.load((ROOT / "benchmarks" / "hyperparams" / "ppo.yml").read_text(), Loader=yaml.UnsafeLoader)
    theirs = dict(zoo[f"{task}-v4"])
    ours = dict(ours[f"{task}-v5"])
    for entry in (theirs, ours):
        if "policy_kwargs" in entry:  # rl-zoo writes them over several lines
            entry["policy_kwargs"] = "".join(entry["policy_kwargs"].split())
    assert {k: float(v) if isinstance(v, (int, float)) else v for k, v in ours.items()} == {
        k: float(v) if isinstance(v, (int, float)) else v for k, v in theirs.items()
    }


def test_ppo_with_ais_settings_has_the_ppo_side_values_of_the_shipped_mujoco_default():
    import yaml
    from torch import nn

    learning = _load_script("learning")
    default = yaml.safe_load((ROOT / "sb3_ais" / "hyperparams" / "ais_ppo.yml").read_text())["default"]
    zoo_algo, overrides = learning.overrides_for("ppo_ais_settings", "Ant-v5")
    ran = evaluated_entry({}, overrides, drop_none=False)
    expected = {k: v for k, v in default.items() if not k.startswith("ais_") and k not in ("policy", "n_timesteps")}
    expected.pop("sequence_length")  # sequences are the GRU's; PPO steps on single-step minibatches in both
    expected["policy_kwargs"] = eval(expected["policy_kwargs"], {"dict": dict, "nn": nn})
    expected["policy_kwargs"].pop("gru_hidden_size")
    assert zoo_algo == "ppo" and ran == expected


def test_tuned_discount_variant_takes_tuned_ppos_values_on_swimmer():
    import yaml

    learning = _load_script("learning")
    ppo = yaml.safe_load((ROOT / "benchmarks" / "hyperparams" / "ppo.yml").read_text())["Swimmer-v5"]
    zoo_algo, overrides = learning.overrides_for("ais_ppo_tuned_discount", "Swimmer-v5")
    assert zoo_algo == "ais_ppo" and overrides[: len(learning._AIS_MUJOCO_DEFAULT)] == learning._AIS_MUJOCO_DEFAULT
    changed = overrides[len(learning._AIS_MUJOCO_DEFAULT) :]
    assert dict(o.split(":") for o in changed) == {"gamma": str(ppo["gamma"]), "gae_lambda": str(ppo["gae_lambda"])}
    # The third probe: the same two values and the shipped policy_kwargs with only the initial log-std changed (to 0).
    from torch import nn

    default = yaml.safe_load((ROOT / "sb3_ais" / "hyperparams" / "ais_ppo.yml").read_text())["default"]
    _, overrides = learning.overrides_for("ais_ppo_tuned_discount_log_std_0", "Swimmer-v5")
    ran = dict(o.split(":", 1) for o in overrides)  # later overrides win, as in rl-zoo's -params
    assert (float(ran["gamma"]), float(ran["gae_lambda"])) == (ppo["gamma"], ppo["gae_lambda"])
    expected = {**eval(default["policy_kwargs"], {"dict": dict, "nn": nn}), "log_std_init": 0.0}
    assert eval(ran["policy_kwargs"], {"dict": dict, "nn": nn}) == expected


def test_tuned_ppo_settings_variant_is_tuned_ppos_swimmer_entry_with_the_shipped_gru_and_ais():
    import yaml
    from torch import nn

    learning = _load_script("learning")
    ppo = yaml.safe_load((ROOT / "benchmarks" / "hyperparams" / "ppo.yml").read_text())["Swimmer-v5"]
    zoo_algo, overrides = learning.overrides_for("ais_ppo_tuned_ppo_settings", "Swimmer-v5")
    ran = {key: value for key, value in (o.split(":", 1) for o in overrides)}
    assert zoo_algo == "ais_ppo"
    # Every value tuned PPO's entry sets (but the policy, n_timesteps: the runner's), SB3's PPO defaults for the rest.
    for key in ("n_envs", "n_steps", "batch_size", "gamma", "learning_rate", "gae_lambda"):
        assert float(ran[key]) == float(ppo[key]), key
    assert ran["normalize"] == "True" and ppo["normalize"] is True
    assert (ran["n_epochs"], ran["clip_range"], ran["ent_coef"]) == ("10", "0.2", "0.0")
    policy_kwargs = eval(ran["policy_kwargs"], {"dict": dict})
    assert policy_kwargs == {"gru_hidden_size": 256, "net_arch": {"pi": [64, 64], "vf": [64, 64]}}  # tanh, log-std 0
    # The GRU and AIS values stay the MuJoCo default's.
    default = yaml.safe_load((ROOT / "sb3_ais" / "hyperparams" / "ais_ppo.yml").read_text())["default"]
    assert eval(default["policy_kwargs"], {"dict": dict, "nn": nn})["gru_hidden_size"] == 256
    assert (ran["ais_batch_size"], ran["ais_n_epochs"]) == (str(default["batch_size"]), str(default["n_epochs"]))


def test_adopted_probes_are_the_shipped_entries_and_the_mujoco_default_overrides_restore_the_default():
    import yaml

    learning = _load_script("learning")
    shipped = yaml.safe_load((ROOT / "sb3_ais" / "hyperparams" / "ais_ppo.yml").read_text())
    assert learning.ADOPTED_PROBES, "no adopted probe to check"
    for env, probe in learning.ADOPTED_PROBES.items():
        _, overrides = learning.overrides_for(probe, env)
        assert evaluated_entry(shipped["default"], overrides) == evaluated_entry(shipped[env], []), env
        # ... and the MuJoCo-default row of that env is the default entry run there.
        _, overrides = learning.overrides_for("ais_ppo_mujoco_default", env)
        assert evaluated_entry(shipped[env], overrides) == evaluated_entry(shipped["default"], []), env


def test_popgym_selection_variants_change_one_value_of_the_shipped_entry():
    import yaml

    learning = _load_script("learning")
    # Since selection round 5 AISPPO's memory default has PPO's gradients in the GRU, as GRU-PPO always does.
    for config in ("ais_ppo.yml", "gru_ppo.yml"):
        entries = yaml.load((ROOT / "sb3_ais" / "hyperparams" / config).read_text(), Loader=yaml.UnsafeLoader)
        assert entries["popgym"]["policy_kwargs"] == f"dict({learning._POPGYM_NET}, detach_ais=False)", config
    # The probes' rows restore the former memory entry (detached, AIS at 1e-3, raw rewards), then change one value.
    shipped = yaml.load((ROOT / "sb3_ais" / "hyperparams" / "ais_ppo.yml").read_text(), Loader=yaml.UnsafeLoader)["popgym"]
    former = evaluated_entry(shipped, [*learning._FORMER_MEMORY_AIS, f"policy_kwargs:dict({learning._POPGYM_NET})"])
    assert former["ais_learning_rate"] == 1e-3 and former["ais_standardize_rewards"] is False
    assert "detach_ais" not in former["policy_kwargs"]  # AISPPO's default: detached
    _, overrides = learning.overrides_for("popgym_ais_and_features", "popgym-RepeatPreviousEasy-v0")
    changed = evaluated_entry(shipped, overrides)
    assert changed["policy_kwargs"].pop("actor_critic_input") == "ais_and_features" and changed == former


@pytest.mark.parametrize("env", ["HalfCheetah-v5", "Hopper-v5", "Walker2d-v5"])
def test_tuned_rollout_values_are_tuned_ppos_entry(env):
    # The rollout factors and the Walker2d probe take tuned PPO's values from ppo.yml, the AIS keeps 512-step minibatches.
    import yaml

    learning = _load_script("learning")
    ppo = yaml.load((ROOT / "benchmarks" / "hyperparams" / "ppo.yml").read_text(), Loader=yaml.UnsafeLoader)[env]
    values = dict(override.split(":", 1) for override in learning._PPO_ROLLOUT[env])
    assert (values.pop("ais_batch_size"), values.pop("ais_n_epochs")) == ("512", "12")
    assert {key: float(value) for key, value in values.items()} == {key: float(ppo[key]) for key in values}
    keys = {"n_steps", "batch_size", "n_epochs", "gamma", "gae_lambda", "learning_rate", "ent_coef", "clip_range"}
    assert keys | {"max_grad_norm", "vf_coef"} == set(values)  # every rollout and optimiser value tuned PPO sets
    if env == "Walker2d-v5":
        zoo_algo, overrides = learning.overrides_for("ais_ppo_tuned_rollout", env)
        assert zoo_algo == "ais_ppo" and overrides == [*learning._AIS_MUJOCO_DEFAULT, *learning._PPO_ROLLOUT[env]]


@pytest.mark.parametrize(
    "probe, env, base, changed",
    [
        ("ais_ppo_log_std_0", "Walker2d-v5", "default", {"log_std_init": 0.0}),
        ("ais_ppo_undetached_mujoco", "Humanoid-v5", "default", {"detach_ais": False}),
        ("ais_ppo_undetached_mujoco", "Walker2d-v5", "Walker2d-v5", {"detach_ais": False}),
        ("ais_ppo_state_target", "Humanoid-v5", "default", {"detach_ais": False, "next_state_indices": list(range(45))}),
    ],
)
def test_probe_changes_only_one_policy_setting_of_the_entry_it_starts_from(probe, env, base, changed):
    # Each probe is one factor on the entry it was measured against (the env's entry, or the MuJoCo default where the
    # env's entry is the probe since it passed its rule; test_adopted_probes... checks those).
    import yaml

    learning = _load_script("learning")
    shipped = yaml.safe_load((ROOT / "sb3_ais" / "hyperparams" / "ais_ppo.yml").read_text())[base]
    zoo_algo, overrides = learning.overrides_for(probe, env)
    ran, expected = evaluated_entry(shipped, overrides), evaluated_entry(shipped, [])
    assert zoo_algo == "ais_ppo" and all(expected["policy_kwargs"].get(key) != value for key, value in changed.items())
    assert ran.pop("policy_kwargs") == {**expected.pop("policy_kwargs"), **changed} and ran == expected


def test_matched_lr_probe_changes_only_the_ais_learning_rate_to_ppos():
    # The third Humanoid probe: the shipped entry, its AIS optimiser (which steps the GRU with detach_ais=False) at
    # PPO's learning rate, GRU-PPO's rate for its GRU; nothing else.
    import yaml

    learning = _load_script("learning")
    hyperparams = ROOT / "sb3_ais" / "hyperparams"
    shipped = yaml.safe_load((hyperparams / "ais_ppo.yml").read_text())["Humanoid-v5"]
    gru = yaml.safe_load((hyperparams / "gru_ppo.yml").read_text())["Humanoid-v5"]
    zoo_algo, overrides = learning.overrides_for("ais_ppo_matched_lr", "Humanoid-v5")
    ran, expected = evaluated_entry(shipped, overrides), evaluated_entry(shipped, [])
    probe_rate, shipped_rate = ran.pop("ais_learning_rate"), expected.pop("ais_learning_rate")
    assert zoo_algo == "ais_ppo" and probe_rate != shipped_rate
    assert probe_rate == ran["learning_rate"] == gru["learning_rate"]
    assert ran == expected and expected["policy_kwargs"]["detach_ais"] is False


def _makefile_learning_runs(targets: list[str]) -> list[argparse.Namespace]:
    """The parsed arguments of every ``benchmarks/learning.py`` command the Makefile's targets run (``make -n``)."""
    printed = subprocess.run(["make", "-n", *targets], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    parser = _load_script("learning").build_parser()
    runs: list[argparse.Namespace] = []
    for command in printed.replace("\\\n", " ").splitlines():
        if "benchmarks/learning.py" not in command or command.lstrip().startswith("#"):
            continue
        words = shlex.split(command)
        runs.append(parser.parse_args(words[words.index("benchmarks/learning.py") + 1 :]))
    return runs


def _makefile_jobs() -> set[tuple[str, str, int, int, str]]:
    """(algo, env, seed, budget, results folder) of every job the Makefile's benchmark targets run."""
    # Every benchmark target, so that a new one cannot be left out of the check.
    targets = re.findall(r"^(benchmark-[\w-]+):", (ROOT / "Makefile").read_text(), flags=re.MULTILINE)
    jobs: set[tuple[str, str, int, int, str]] = set()
    studies = _load_script("studies").load_studies()
    for args in _makefile_learning_runs(targets):
        if args.study:
            jobs |= {
                (row.name, task.env, seed, task.budget, str(studies[args.study].folder(row, task).relative_to(ROOT)))
                for row, task, seed in studies[args.study].jobs()
            }
            continue
        folder = str((ROOT / args.results).resolve().relative_to(ROOT))
        jobs |= {
            (algo, env, seed, args.budget, folder) for algo, env, seed in itertools.product(args.algos, args.envs, args.seeds)
        }
    return jobs


def test_every_committed_job_is_one_the_makefile_runs():
    # "How to reproduce": each result file is the output of a job a `make benchmark-*` target would run.
    jobs = _makefile_jobs()
    missing = []
    for path in sorted((ROOT / "benchmarks" / "results").glob("*/*.json")):
        record = json.loads(path.read_text())
        if "algo" not in record:  # throughput and four-state files
            continue
        key = (record["algo"], record["env"], record["seed"], record["budget"], str(path.parent.relative_to(ROOT)))
        if key not in jobs:
            missing.append(key)
    assert not missing, f"job files no Makefile target produces: {missing}"


def test_reference_policies_cover_the_memory_studys_popgym_tasks():
    # The grey reference lines of the memory table and figure are looked up by task: a task the study runs but the
    # script skips would lose its reference silently.
    (run,) = _makefile_learning_runs(["benchmark-memory"])
    study = _load_script("studies").load_studies()[run.study]
    study_envs = {task.env for task in study.tasks if task.env.startswith("popgym-")}
    assert study_envs and study_envs == set(_load_script("reference_policies").POPGYM_ENVS)
    test = _load_script("studies").load_studies()["memory_test"]
    assert {task.env for task in test.tasks} == set(_load_script("reference_policies").TEST_POPGYM_ENVS)


def _declared_job_files() -> dict[Path, list[tuple[str, int]]]:
    """Every job file a declared study shows (its own or another's): path -> [(study, budget)]."""
    files: dict[Path, list[tuple[str, int]]] = {}
    for study in _load_script("studies").load_studies().values():
        for cell in study.cells():
            for path in cell.paths():
                files.setdefault(path, []).append((study.name, cell.task.budget))
    return files


def test_every_committed_result_belongs_to_a_declared_study():
    # A result file no declaration names is one no report section reads and no `make` line reruns.
    declared = _declared_job_files()
    orphans = []
    for path in sorted((ROOT / "benchmarks" / "results").glob("*/*.json")):
        record = json.loads(path.read_text())
        if "algo" not in record:  # throughput and four-state files
            continue
        if not any(budget == record["budget"] for _, budget in declared.get(path, [])):
            orphans.append(str(path.relative_to(ROOT)))
    assert not orphans, f"result files of no declared study (declare them in benchmarks/studies/): {orphans}"


def test_every_job_of_a_finished_study_has_its_file():
    # A study is finished once its declaration has an outcome: every job it shows (its own, and those of other
    # studies it reads) is then committed, with the declared budget and seed; a job stopped once a rule was decided
    # is not declared (the row's seeds say which ran).
    missing = []
    for study in _load_script("studies").load_studies().values():
        if not study.outcome:
            continue
        for cell in study.cells():
            for seed, path in zip(cell.seeds, cell.paths()):
                if not path.exists():
                    missing.append(f"{study.name}: {path.relative_to(ROOT)}")
                    continue
                record = json.loads(path.read_text())
                declared = (cell.task.budget, seed, cell.task.env, cell.task.memory_entry)
                if (record["budget"], record["seed"], record["env"], record.get("memory_entry", False)) != declared:
                    missing.append(f"{study.name}: {path.relative_to(ROOT)} is not the declared job ({record['budget']})")
    assert not missing, missing


def test_every_declared_job_has_a_configuration():
    # Each job a study runs resolves to an rl-zoo algorithm and overrides (a VARIANTS name, a frame stack or a row
    # declared with its config and overrides), on every task it runs on.
    learning = _load_script("learning")
    for study in _load_script("studies").load_studies().values():
        for row, task in {(row.name, task.env): (row, task) for row, task, _ in study.jobs()}.values():
            zoo_algo, overrides = learning.overrides_for(row.name, task.env, task.memory_entry)
            assert zoo_algo in learning.CONFIG and all(isinstance(o, str) for o in overrides), (study.name, row.name)


def test_shipped_rows_are_read_from_the_six_task_declaration():
    # learning.py's SHIPPED_VARIANTS and ADOPTED_PROBES are mujoco_300k.yml's `jobs_of` of AISPPO's row, split by
    # whether the row is a factor-study variant; that study runs no ais_ppo job where another row's jobs stand in.
    learning = _load_script("learning")
    study = _load_script("studies").load_studies()["mujoco_300k"]
    row = study.row("ais_ppo")
    assert {**learning.SHIPPED_VARIANTS, **learning.ADOPTED_PROBES} == row.jobs_of
    assert set(learning.SHIPPED_VARIANTS.values()) <= set(learning.FACTORS)
    assert {task.env for r, task, _ in study.jobs() if r.name == "ais_ppo"} == {"Ant-v5"}


def test_battleship_reference_policies_score_what_its_rules_give():
    pytest.importorskip("popgym")
    references = _load_script("reference_policies")
    env = "popgym-BattleshipEasy-v0"  # 8 x 8 board, 12 ship cells, at most 64 shots
    hit, miss = 1 / 12, -1 / (64 - 12)
    # The sweep shoots each cell once, so it sinks every ship: 12 hits and at most 52 misses, never below 0.
    sweep = references.episode_returns(env, references.POLICIES[env][references.BATTLESHIP_SWEEP], episodes=5)
    assert np.all(sweep >= -1e-9) and np.all(sweep <= 1 + 1e-9)
    # One cell: a hit at most once (a repeated hit on a ship cell counts as a miss), then 63 or 64 misses.
    one_cell = references.episode_returns(env, references.POLICIES[env][references.BATTLESHIP_ONE_CELL], episodes=5)
    assert all(min(abs(r - 64 * miss), abs(r - (hit + 63 * miss))) < 1e-9 for r in one_cell)
    table = references.reference_returns([env], episodes=5)
    assert table[env][references.BATTLESHIP_ONE_CELL]["mean"] < table[env][references.UNIFORM_RANDOM]["mean"]
    assert table[env][references.UNIFORM_RANDOM]["mean"] < table[env][references.BATTLESHIP_SWEEP]["mean"]
    assert table[env][references.UNIFORM_RANDOM]["episodes"] == 5


def test_concentration_reference_without_memory_repeats_its_first_mismatch():
    pytest.importorskip("popgym")
    references = _load_script("reference_policies")
    env = "popgym-ConcentrationEasy-v0"  # 52 cards matched by colour, 104 turns (52 pairs)
    match, mismatch = 1 / 26, -2 / 104
    # It matches pairs until its first mismatch, then turns the same two cards for every pair left: m matches and
    # 52 - m mismatches (m = 26 ends the episode early, every card face up).
    returns = references.episode_returns(env, references.POLICIES[env][references.CONCENTRATION_FIRST_FACE_DOWN], 20)
    matches = np.round((returns - 52 * mismatch) / (match - mismatch))
    assert np.allclose(returns, matches * match + (52 - matches) * mismatch) and np.all(matches < 26)
    table = references.reference_returns([env], episodes=20)
    assert table[env][references.CONCENTRATION_FIRST_FACE_DOWN]["mean"] < table[env][references.UNIFORM_RANDOM]["mean"]


def test_the_report_reads_references_only_for_the_evaluation_they_assume():
    baselines = reporting_module("baselines")
    reference = _load_script("reference_policies")
    assert (baselines.REFERENCE_EVALUATIONS, baselines.REFERENCE_EPISODES) == (
        reference.EVALUATIONS,
        reference.EVALUATION_EPISODES,
    )


def test_reference_policies_reject_bad_arguments():
    references = _load_script("reference_policies")
    with pytest.raises(ValueError, match="no reference policies for \\['Fake-v0'\\]"):
        references.reference_returns(["Fake-v0"], episodes=5)
    with pytest.raises(ValueError, match="episodes must be at least 1, got 0"):
        references.episode_returns("CartPole-v1", references.POLICIES["popgym-BattleshipEasy-v0"]["uniform random"], 0)


def test_training_returns_are_binned_by_the_steps_at_which_episodes_ended(tmp_path):
    learning = _load_script("learning")
    header = '#{"t_start": 0, "env_id": "X"}\nr,l,t\n'
    # Env 0: episodes of 3 and 5 steps ending at wall times 1 and 4; env 1: one of 4 steps ending at time 2.
    (tmp_path / "0.monitor.csv").write_text(header + "1.0,3,1.0\n2.0,5,4.0\n")
    (tmp_path / "1.monitor.csv").write_text(header + "-3.0,4,2.0\n")
    files = sorted(tmp_path.glob("*.monitor.csv"))
    # In wall-time order the episodes end at 3, 7 and 12 steps in all.
    assert learning.training_episode_returns(files, np.array([4, 8, 12, 16])) == [1.0, -3.0, 2.0, None]
    assert learning.training_episode_returns(files, np.array([12])) == [0.0]


def test_a_job_writes_its_curve_wall_time_and_machine(tmp_path):
    """One tiny rl-zoo job end to end: the record holds the evaluations and says where and with what it ran."""
    learning = _load_script("learning")
    message = learning.run_job("ppo", "CartPoleNoVel-v1", 0, budget=512, eval_freq=256, eval_episodes=2, results=tmp_path)
    assert message.startswith("done"), message
    record = json.loads(learning.result_path("ppo", "CartPoleNoVel-v1", 0, tmp_path).read_text())
    assert record["timesteps"] == [256, 512] and len(record["returns"]) == 2 and len(record["returns"][0]) == 2
    # CartPole's untrained episodes last tens of steps: some end in each interval, each returns its length.
    assert len(record["training_returns"]) == 2 and all(1 <= r <= 256 for r in record["training_returns"])
    assert record["wall_seconds"] > 0 and record["command"].startswith("python -m sb3_ais.zoo train --algo ppo")
    assert isinstance(record["uncommitted_changes"], bool) and not list(tmp_path.glob("*.partial"))
    # Its file there, a second call (another worker's copy of the job list) does not run it again.
    assert learning.run_job(
        "ppo", "CartPoleNoVel-v1", 0, budget=512, eval_freq=256, eval_episodes=2, results=tmp_path
    ).startswith("skipped")
    machine = record["machine"]
    assert machine["logical_cpus"] == os.cpu_count() and machine["versions"]["torch"] == torch.__version__
    assert machine["versions"]["stable_baselines3"] and len(machine["date"]) == len("2026-01-01")


def test_recurrent_ppo_on_ais_settings_takes_the_shipped_entries_values():
    import yaml

    shipped = yaml.safe_load((ROOT / "sb3_ais" / "hyperparams" / "ais_ppo.yml").read_text())
    recurrent = yaml.safe_load((ROOT / "benchmarks" / "hyperparams" / "ppo_lstm_ais_settings.yml").read_text())
    ppo_side = ("normalize", "n_envs", "n_steps", "batch_size", "n_epochs", "gamma", "gae_lambda", "clip_range",
                "ent_coef", "learning_rate", "max_grad_norm", "vf_coef")  # fmt: skip
    for env in ("HalfCheetah-v5", "Hopper-v5", "Walker2d-v5", "Ant-v5"):
        assert {k: shipped[env].get(k) for k in ppo_side} == {k: recurrent[env].get(k) for k in ppo_side}, env
        ours = evaluated_entry(shipped[env], [])["policy_kwargs"]
        theirs = evaluated_entry(recurrent[env], [])["policy_kwargs"]
        for key in ("log_std_init", "ortho_init", "activation_fn", "net_arch"):
            assert ours[key] == theirs[key], (env, key)
        assert theirs["lstm_hidden_size"] == ours["gru_hidden_size"] and theirs["shared_lstm"]


def test_ais_loss_terms_reports_both_terms_with_and_without_standardised_rewards():
    probe = _load_script("ais_loss_terms")
    plain = probe.loss_terms("popgym-CountRecallEasy-v0", 2048, standardize_rewards=False)
    standardised = probe.loss_terms("popgym-CountRecallEasy-v0", 2048, standardize_rewards=True)
    # POPGym's per-step rewards (±1/51 on this task, then scaled by VecNormalize) leave a squared error far below the
    # next observation's; with the flag through, the reward loss is in other units (same seed, same rollouts).
    assert plain["ais_reward_loss"] < 0.05 * plain["ais_transition_loss"]
    assert standardised["ais_reward_loss"] > 2 * plain["ais_reward_loss"]
    assert plain["reward_std"] > 0


def test_gru_backward_probes_stacked_recurrence_is_autograds_gradient_per_cotangent():
    # The probe's timing means something only if its hand-written BPTT gives each cotangent autograd's gradients.
    probe = _load_script("gru_backward_probe")
    assert probe.check_stacked() < 1e-12


def test_throughput_refuses_the_cpu_clock_with_subprocess_envs(monkeypatch, capsys):
    import sys

    import pytest

    throughput = _load_script("throughput")
    monkeypatch.setattr(sys, "argv", ["throughput.py", "--clock", "cpu", "--n-envs", "1", "4"])
    with pytest.raises(SystemExit):
        throughput.main()
    assert "SubprocVecEnv" in capsys.readouterr().err


def test_the_mmer_of_a_reference_policy_is_the_best_of_the_studies_evaluations():
    references = _load_script("reference_policies")
    # Two draws of 50 evaluations of 10 episodes: in each, one evaluation's episodes return 1 and the others 0.
    returns = np.zeros(1000)
    returns[:10] = 1.0
    returns[500:510] = 0.5
    assert references.best_evaluation_mean(returns) == 0.75
    assert references.best_evaluation_mean(np.ones(499)) is None  # not one draw of 500 episodes


def test_random_scores_roll_the_uniform_policy_and_cover_every_mujoco_task():
    random_scores = _load_script("random_scores")
    returns = random_scores.random_returns("CartPole-v1", episodes=3, seed=0)
    assert len(returns) == 3 and all(r >= 1.0 for r in returns)  # CartPole pays 1 a step
    assert returns == random_scores.random_returns("CartPole-v1", episodes=3, seed=0)  # seeded
    with pytest.raises(ValueError, match="episodes must be at least 1, got 0"):
        random_scores.random_returns("CartPole-v1", episodes=0)
    # The MuJoCo aggregate's zero: a committed random score for every task of a study normalised by random scores.
    committed = json.loads(random_scores.OUTPUT.read_text())
    assert {"Ant-v5", "Hopper-v5"} <= set(random_scores.normalised_tasks()) <= set(committed["scores"])
    assert committed["command"].startswith("python benchmarks/random_scores.py")


# What a memory table's rows may differ in: the memory itself (and, for the feed-forward rows, the layer of the memory's
# width that stands where the recurrent rows have it), and the AIS loss's own keys.
_MEMORY_KEYS = {"policy", "policy_kwargs", "frame_stack", "sequence_length", "ais_learning_rate", "ais_lambda",
                "ais_standardize_rewards", "ais_coef"}  # fmt: skip


def test_memory_equal_rows_take_one_settings_block_and_differ_in_memory_only():
    # The declaration's claim, checked on the settings each job gets (its config entry with the row's overrides).
    pytest.importorskip("popgym")
    learning = _load_script("learning")
    study = learning.load_studies()["memory_equal_500k"]
    for task in study.tasks:
        settings = {}
        for row in study.rows:
            zoo_algo, overrides = learning.variants.overrides_for(row.name, task.env)
            settings[row.name] = evaluated_entry(learning.variants.config_entry(zoo_algo, task.env), overrides)
        shared = [{k: v for k, v in entry.items() if k not in _MEMORY_KEYS} for entry in settings.values()]
        assert all(entry == shared[0] for entry in shared), task.env
        policy_kwargs = {name: entry["policy_kwargs"] for name, entry in settings.items()}
        memory_width = policy_kwargs["gru_ppo"]["gru_hidden_size"]
        heads = policy_kwargs["gru_ppo"]["net_arch"]
        for name, kwargs in policy_kwargs.items():
            # SB3's activation and initialisation everywhere: no row sets its own.
            assert not {"activation_fn", "ortho_init", "log_std_init"} & set(kwargs), (task.env, name)
            if name == "ppo_lstm_equal":
                assert kwargs["lstm_hidden_size"] == memory_width and kwargs["net_arch"] == heads
                assert kwargs["enable_critic_lstm"] and not kwargs.get("shared_lstm", False)
            elif settings[name]["policy"] == "MlpPolicy":
                assert kwargs["net_arch"] == {key: [memory_width, *layers] for key, layers in heads.items()}, name
            else:
                assert kwargs["gru_hidden_size"] == memory_width and kwargs["net_arch"] == heads, name
                assert settings[name]["sequence_length"] == settings["gru_ppo"]["sequence_length"], name
