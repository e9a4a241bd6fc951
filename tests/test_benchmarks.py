"""The benchmark scripts: job bookkeeping of the learning runner and the report on synthetic results."""

import argparse
import itertools
import json
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch

from tests.helpers import evaluated_entry

ROOT = Path(__file__).resolve().parents[1]


def _fake_result(folder: Path, algo: str, seed: int, final: float, env: str = "Fake-v0", best: float = 1.0) -> None:
    record = {
        "algo": algo, "env": env, "seed": seed, "budget": 3000, "eval_freq": 1000, "eval_episodes": 2,
        "timesteps": [1000, 2000, 3000], "returns": [[0.0, 2 * best], [final / 2, final / 2], [final, final + 1.0]],
        "wall_seconds": 1.0 + seed, "command": f"-m sb3_ais.zoo train --algo {algo} --seed {seed}",
    }  # fmt: skip
    (folder / f"{algo}__{env}__{seed}.json").write_text(json.dumps(record))


def test_report_writes_table_and_figures(tmp_path):
    results = tmp_path / "results"
    results.mkdir()
    for seed in range(3):
        _fake_result(results, "ppo", seed, 10.0 + seed)
        _fake_result(results, "ais_ppo", seed, 20.0 + seed)
    out, figures = tmp_path / "RESULTS.md", tmp_path / "figures"
    subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "report.py"), "--results", str(results), "--figures", str(figures),
         "--output", str(out), "--factors", str(tmp_path / "no_factors")], check=True, capture_output=True,
    )  # fmt: skip
    text = out.read_text()
    assert "| Fake-v0 | AISPPO (shipped defaults) | 3 | 21.5 |" in text  # median over seeds of the last evaluation means
    assert "| Fake-v0 | PPO (MLP) | 3 | 11.5 |" in text
    assert "| not recorded | 3000 |" in text  # the fake files carry no episode lengths
    assert (figures / "learning_Fake-v0_3k.png").exists() and (figures / "learning_overview.png").exists()


def test_report_memory_section_scores_mmer_and_calls_wins_ties_losses(tmp_path):
    results, memory = tmp_path / "results", tmp_path / "memory"
    results.mkdir(), memory.mkdir()
    for seed in range(3):
        _fake_result(results, "ppo", seed, 10.0)
        # MMER = max over evaluations of the mean over episodes: the first evaluation's mean is `best`.
        _fake_result(memory, "ais_ppo", seed, -0.9, env="popgym-A-v0", best=0.8)
        _fake_result(memory, "ppo_lstm", seed, -0.9, env="popgym-A-v0", best=0.5)
        _fake_result(memory, "ppo_frame_stack_4", seed, -0.9, env="popgym-A-v0", best=0.78)
        _fake_result(memory, "ais_ppo", seed, -0.9, env="popgym-B-v0", best=0.1)
        _fake_result(memory, "ppo_lstm", seed, -0.9, env="popgym-B-v0", best=0.6)
    out, figures = tmp_path / "RESULTS.md", tmp_path / "figures"
    subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "report.py"), "--results", str(results), "--figures", str(figures),
         "--output", str(out), "--factors", str(tmp_path / "none"), "--memory", str(memory)], check=True, capture_output=True,
    )  # fmt: skip
    text = out.read_text()
    # Final return: mean of the last evaluation (-0.9, 0.1) = -0.4; wall 1, 2, 3 s -> 3000 / 2 steps/s median.
    assert "| popgym-A-v0 | AISPPO (shipped defaults) | 3 | -0.40 (-0.40 – -0.40) | 0.80 | 1500 | 2 |" in text
    assert "| popgym-A-v0 | RecurrentPPO (LSTM) | 3 | -0.40 (-0.40 – -0.40) | 0.50 |" in text
    assert "- vs RecurrentPPO (LSTM): wins 1 (A-v0 0.80 vs 0.50), ties 0, losses 1 (B-v0 0.10 vs 0.60)" in text
    assert "- vs PPO, 4 frames stacked: wins 0, ties 1 (A-v0 0.80 vs 0.78), losses 0" in text
    assert "- AISPPO (shipped defaults): 0.450" in text and "- RecurrentPPO (LSTM): 0.550" in text
    assert "not on every POPGym task yet: PPO (MLP); PPO, 4 frames stacked; PPO, 16 frames stacked; GRU-PPO" in text
    assert (figures / "memory_overview.png").exists()


def test_memory_rows_short_of_seeds_are_shown_but_not_compared(tmp_path):
    results, memory = tmp_path / "results", tmp_path / "memory"
    results.mkdir(), memory.mkdir()
    _fake_result(results, "ppo", 0, 10.0)
    for seed in range(3):
        _fake_result(memory, "ais_ppo", seed, -0.9, env="popgym-A-v0", best=0.8)
        _fake_result(memory, "ppo", seed, -0.9, env="popgym-A-v0", best=0.1)
    for seed in range(2):  # RecurrentPPO has two of the three seeds
        _fake_result(memory, "ppo_lstm", seed, -0.9, env="popgym-A-v0", best=0.9)
    out = tmp_path / "RESULTS.md"
    subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "report.py"), "--results", str(results), "--figures", str(tmp_path),
         "--output", str(out), "--factors", str(tmp_path / "none"), "--memory", str(memory)], check=True, capture_output=True,
    )  # fmt: skip
    text = out.read_text()
    # Every row keeps its own seeds (the complete rows are not cut down to RecurrentPPO's two).
    assert "| popgym-A-v0 | AISPPO (shipped defaults) | 3 |" in text and "| popgym-A-v0 | RecurrentPPO (LSTM) | 2 |" in text
    assert "left out of the comparisons below until they have them: A-v0 / RecurrentPPO (LSTM) (seeds [0, 1])" in text
    assert "- vs RecurrentPPO" not in text
    assert "- vs PPO (MLP): wins 1 (A-v0 0.80 vs 0.10)" in text


def test_probe_section_shows_probes_beside_the_memory_studys_rows(tmp_path):
    report = _load_script("report")
    memory, probes = tmp_path / "memory", tmp_path / "probes"
    memory.mkdir(), probes.mkdir()
    for seed in range(2):
        _fake_result(memory, "ais_ppo", seed, -0.9, env="popgym-A-v0", best=0.1)
        _fake_result(memory, "gru_ppo", seed, -0.5, env="popgym-A-v0", best=0.5)
        _fake_result(memory, "ais_ppo", seed, -0.9, env="popgym-B-v0", best=0.1)  # a task without probes: not shown
        _fake_result(probes, "popgym_undetached", seed, -0.4, env="popgym-A-v0", best=0.6)
    text = "\n".join(report.probe_section(probes, memory))
    assert "`gru_ppo` A-v0 0.50; `ais_ppo` A-v0 0.10; `popgym_undetached` A-v0 0.60." in text
    assert "| `popgym_undetached`: AISPPO with PPO's gradients into the GRU too" in text and "B-v0" not in text
    # Final return: the mean of the last evaluation's episodes (final, final + 1): -0.4 + 0.5 for the probe.
    assert "GRU too (`detach_ais=False`): GRU-PPO plus the AIS loss | 0.10 (0.10 – 0.10) [0.10, 0.10] |" in text
    assert "from the memory study) | -0.40 (-0.40 – -0.40) [-0.40, -0.40] |" in text  # AISPPO: -0.9 + 0.5
    assert text.count("--algo popgym_undetached") == 2 and "--algo ais_ppo" not in text  # references: commands elsewhere
    assert report.probe_section(tmp_path / "none", memory) == []


def test_more_seeds_section_joins_the_studys_seeds_and_reads_only_the_full_set(tmp_path):
    report = _load_script("report")
    study, extra = tmp_path / "study", tmp_path / "extra"
    study.mkdir(), extra.mkdir()

    def write(folder, seeds, ais=(30.0, 0.0), gru=(20.0, 41.0)):  # (final, best) of each row's fake runs
        for seed in seeds:
            _fake_result(folder, "ais_ppo_log_std_0", seed, ais[0], env="Walker2d-v5", best=ais[1])
            _fake_result(folder, "gru_ppo", seed, gru[0], env="Walker2d-v5", best=gru[1])

    write(study, range(3))
    _fake_result(study, "ppo", 0, 99.0, env="Walker2d-v5")  # not one of the two rows
    _fake_result(extra, "ais_ppo_log_std_0", 3, 30.0, env="Walker2d-v5")  # GRU-PPO's seed 3 has not run yet
    text = "\n".join(report.more_seeds_section(extra, study))
    assert "seeds [0, 1, 2] so far" in text and "[30, 30, 30] |" in text and "--algo ppo " not in text
    # Final returns 30.5 vs 20.5, but the means of the last evaluations, (0 + 15 + 30.5) / 3 against
    # (41 + 10 + 20.5) / 3, disagree with them.
    write(extra, (3, 4))
    text = "\n".join(report.more_seeds_section(extra, study))
    assert "(median final return 30 vs 20, last 5 evaluations 15 vs 24): not separated" in text
    assert "[30, 30, 30, 30, 30] |" in text and text.count("--algo gru_ppo") == 5
    for folder, seeds in ((study, range(3)), (extra, (3, 4))):
        write(folder, seeds, ais=(30.0, 41.0), gru=(20.0, 0.0))
    assert "AISPPO is ahead of GRU-PPO" in "\n".join(report.more_seeds_section(extra, study))
    for folder, seeds in ((study, range(3)), (extra, (3, 4))):
        write(folder, seeds, ais=(20.0, 0.0), gru=(30.0, 41.0))
    assert "AISPPO is behind GRU-PPO" in "\n".join(report.more_seeds_section(extra, study))
    assert report.more_seeds_section(tmp_path / "none", tmp_path / "none") == []


def test_learning_runner_skips_finished_jobs(tmp_path):
    _fake_result(tmp_path, "ppo", 0, 1.0)
    done = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "learning.py"), "--algos", "ppo", "--envs", "Fake-v0", "--seeds", "0",
         "--budget", "3000", "--eval-freq", "1000", "--results", str(tmp_path)], check=True, capture_output=True, text=True,
    )  # fmt: skip
    assert "0 jobs to run" in done.stdout
    assert np.isclose(json.loads((tmp_path / "ppo__Fake-v0__0.json").read_text())["returns"][-1][0], 1.0)


@pytest.mark.parametrize(
    "arguments, message",
    [
        (["--jobs", "0"], "--jobs must be at least 1"),
        (["--budget", "1000", "--eval-freq", "2000"], "--eval-freq <= --budget"),
        (["--algos", "ppo_frame_stack_1"], "unknown algorithm 'ppo_frame_stack_1'"),
        (["--algos", "ppo_mlp"], "unknown algorithm 'ppo_mlp'"),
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


def test_memory_rows_take_any_frame_stack_size_in_order():
    report = _load_script("report")
    rows = report.memory_rows({"ppo_frame_stack_8", "ais_ppo", "ppo_frame_stack_32"})
    stacks = ["ppo_frame_stack_4", "ppo_frame_stack_8", "ppo_frame_stack_16", "ppo_frame_stack_32"]
    assert rows == ["ppo", *stacks, "ppo_lstm", "gru_ppo", "ais_ppo"]
    assert report.label("ppo_frame_stack_8") == "PPO, 8 frames stacked"


def test_iqm_matches_hand_computation():
    report = _load_script("report")
    scores = np.array([[1.0, 2.0, 3.0, 4.0], [5.0, 6.0, 7.0, 100.0]])
    iqm, low, high = report.iqm_with_ci(scores, reps=200)
    assert iqm == 4.5  # middle half of 1..7, 100 is (3, 4, 5, 6)
    assert low <= iqm <= high


def test_readme_table_matches_committed_results():
    """Every number in the README's median table is the median that the committed job files give."""
    report = _load_script("report")
    runs, _ = report.load(list(report.RESULT_FOLDERS))
    readme = (ROOT / "README.md").read_text()
    table = readme.split("Median over the 3 seeds of the final evaluation return:")[1].split("\n\n")[1]
    header, _, *rows = table.splitlines()
    algos = {
        "PPO (MLP)": "ppo",
        "RecurrentPPO": "ppo_lstm",
        "GRU-PPO": "gru_ppo",
        "AISPPO": "ais_ppo",
        "GRU-PPO, paper's config": "gru_ppo_paper",
        "AISPPO, paper's config": "ais_ppo_paper",
    }
    columns = [algos[name.strip()] for name in header.strip("|").split("|")[2:]]
    assert len(rows) >= 6
    for row in rows:
        env, budget, *cells = (cell.strip() for cell in row.strip("|").split("|"))
        by_algo = runs[(env.split(" ")[0], int(budget.rstrip("k")) * 1000)]
        for algo, cell in zip(columns, cells):
            # "—": no such configuration (the paper's on a memory task); "running": not every seed has finished
            if cell in ("not run", "—") or cell.startswith("running"):
                assert algo not in by_algo, f"{env} {budget} {algo}: README says {cell}"
                continue
            # A cell starts with the rounded median ("**1360**", "−14", "500 (165 with VecNormalize)").
            shown = float(cell.replace("**", "").replace("\u2212", "-").split(" ")[0])
            assert shown == round(float(np.median(report.final_returns(by_algo[algo])))), f"{env} {budget} {algo}"


def _load_script(name: str):
    import importlib.util

    spec = importlib.util.spec_from_file_location(name, ROOT / "benchmarks" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_throughput_models_share_the_papers_configuration():
    import pytest

    throughput = _load_script("throughput")
    from stable_baselines3.common.env_util import make_vec_env

    for name in throughput.ALGORITHMS:
        model = throughput.make_model(name, make_vec_env("Hopper-v5", n_envs=1), 1, seed=0)
        assert (model.n_steps, model.batch_size, model.n_epochs) == (2048, 512, 12), name
        if name.startswith("AISPPO"):
            assert model.policy.detach_ais == (name not in ("AISPPO-undetached", "AISPPO-state-target")), name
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


def test_selection_rule_keeps_the_shipped_entry_unless_a_change_beats_it_clearly():
    report = _load_script("report")
    assert report.choose_configuration({"ais_ppo": 0.50, "a": 0.54, "b": 0.30}, margin=0.05)[0] == "ais_ppo"
    chosen, why = report.choose_configuration({"ais_ppo": 0.50, "a": 0.56, "b": 0.60}, margin=0.05)
    assert chosen == "b" and "0.100" in why
    assert report.choose_configuration({"ais_ppo": 0.50}, margin=0.05)[0] == "ais_ppo"
    with pytest.raises(ValueError, match="'ais_ppo' has no score"):
        report.choose_configuration({"a": 0.5})


def test_selection_section_scores_the_last_evaluations(tmp_path):
    report = _load_script("report")
    # Evaluation means of a fake run: best, final / 2, final + 0.5; with last=2 the score is the mean of the last two.
    for seed in range(2):
        _fake_result(tmp_path, "ais_ppo", seed, 0.2, env="popgym-A-v0")
        _fake_result(tmp_path, "popgym_lambda_07", seed, 0.6, env="popgym-A-v0")
        _fake_result(tmp_path, "popgym_sequence_64", seed, 0.6, env="popgym-A-v0")
    record = json.loads((tmp_path / "ais_ppo__popgym-A-v0__0.json").read_text())
    assert report.late_return(record, last=2) == pytest.approx((0.1 + 0.7) / 2)
    text = "\n".join(report.selection_section(tmp_path))
    # Score with the default last 5 (all three evaluations): ais_ppo (1 + 0.1 + 0.7) / 3 = 0.6, λ 0.7 (1 + 0.3 + 1.1) / 3.
    assert "| `ais_ppo` | 0.600 | 0.600 |" in text and "| `popgym_lambda_07` | 0.800 | 0.800 |" in text
    assert "Round 1, against `ais_ppo`" in text and "**`popgym_lambda_07`**" in text  # ties with sequences of 64 at 0.8:
    # max() takes the first in label order
    assert "Not on every task yet: `popgym_ais_and_features`, `popgym_undetached`." in text
    assert "Round 2" not in text  # its change has not run
    for seed in range(2):
        _fake_result(tmp_path, "popgym_undetached", seed, 0.62, env="popgym-A-v0")  # score 0.82: within the margin
    text = "\n".join(report.selection_section(tmp_path))
    assert "Round 2, against `popgym_lambda_07` (1 tasks, seeds [0, 1]): **`popgym_lambda_07`**" in text


def test_popgym_selection_variants_change_one_value_of_the_shipped_entry():
    import yaml

    learning = _load_script("learning")
    for config in ("ais_ppo.yml", "gru_ppo.yml"):
        entries = yaml.load((ROOT / "sb3_ais" / "hyperparams" / config).read_text(), Loader=yaml.UnsafeLoader)
        assert entries["popgym"]["policy_kwargs"] == f"dict({learning._POPGYM_NET})", config
    _, overrides = learning.overrides_for("popgym_ais_and_features", "popgym-RepeatPreviousEasy-v0")
    assert overrides == [f"policy_kwargs:dict({learning._POPGYM_NET}, actor_critic_input='ais_and_features')"]


def test_readme_popgym_table_matches_committed_results():
    """The README's POPGym table is the one report.py makes from the committed job files, line for line."""
    report = _load_script("report")
    expected = report.popgym_summary_table(report.MEMORY_FOLDER)
    assert expected, "no POPGym job files committed"
    assert "\n".join(expected) in (ROOT / "README.md").read_text()


def test_popgym_summary_table_ends_with_the_normalised_mean_of_complete_columns(tmp_path):
    report = _load_script("report")
    for seed in range(3):
        _fake_result(tmp_path, "ais_ppo", seed, -0.9, env="popgym-A-v0", best=0.8)
        _fake_result(tmp_path, "ais_ppo", seed, -0.9, env="popgym-B-v0", best=0.2)
        _fake_result(tmp_path, "ppo_lstm", seed, -0.9, env="popgym-A-v0", best=0.5)
    _fake_result(tmp_path, "ppo_lstm", 0, -0.9, env="popgym-B-v0", best=0.9)  # one seed of three on B
    lines = report.popgym_summary_table(tmp_path)
    header, overall = ([c.strip() for c in line.strip("|").split("|")] for line in (lines[0], lines[-1]))
    cell = dict(zip(header, overall))
    # AISPPO: mean of the median MMERs (0.8 + 0.2) / 2; wall: median 2 s per task (1, 2, 3 s), summed over two tasks.
    assert cell["AISPPO (shipped defaults)"] == "0.50 (4 s in all)" and overall[0] == "**normalised mean**"
    assert cell["RecurrentPPO (LSTM)"] == "— (seeds missing)"  # short of seeds on B: no mean over unequal seeds
    assert "| B-v0 |" in lines[3] and "0.90 (1 s, 1 seed)" in lines[3]  # the task row still shows the partial column
    assert cell["PPO (MLP)"] == "— (seeds missing)"  # a column not run at all has no mean either


def test_report_shows_an_adopted_probe_as_aisppos_row(tmp_path, monkeypatch):
    report = _load_script("report")
    monkeypatch.setattr(report, "ADOPTED_PROBES", {"Fake-v0": "ais_ppo_tuned_ppo_settings"})
    for seed in range(2):
        _fake_result(tmp_path, "ppo", seed, 10.0)
        _fake_result(tmp_path, "ais_ppo_tuned_ppo_settings", seed, 30.0)
        _fake_result(tmp_path, "ais_ppo_tuned_ppo_settings", seed, 30.0, env="Other-v0")
    runs, _ = report.load([tmp_path], tmp_path / "no_factors")
    block = runs[("Fake-v0", 3000)]
    assert [r["seed"] for r in block["ais_ppo"]] == [0, 1] and len(block["ais_ppo_tuned_ppo_settings"]) == 2
    assert "ais_ppo" not in runs[("Other-v0", 3000)]  # adopted on its env only
    _fake_result(tmp_path, "ais_ppo", 0, 30.0)  # the same seed twice in AISPPO's row: an error, not a double count
    with pytest.raises(ValueError, match="both ais_ppo and ais_ppo_tuned_ppo_settings job files"):
        report.load([tmp_path], tmp_path / "no_factors")


def test_mujoco_win_loss_counts_tasks_with_every_seed_and_names_the_rest():
    report = _load_script("report")

    def rows(final: float, seeds: int) -> list[dict]:
        return [{"seed": seed, "returns": [[final, final]]} for seed in range(seeds)]

    budget = report.MUJOCO_BUDGET
    runs = {
        ("HalfCheetah-v5", budget): {"ais_ppo": rows(30.0, 3), "ppo": rows(20.0, 3)},
        ("Hopper-v5", budget): {"ais_ppo": rows(10.0, 3), "ppo": rows(20.0, 3), "gru_ppo": rows(5.0, 3)},
        ("Humanoid-v5", budget): {"ais_ppo": rows(50.0, 1), "ppo": rows(40.0, 1)},
    }
    ppo, gru_ppo, lstm = report.mujoco_win_loss(runs)
    assert ppo == (
        "- AISPPO vs PPO (MLP): ahead on 1 of 2 tasks run (HalfCheetah-v5 30 vs 20), behind on 1 (Hopper-v5 10 vs 20); "
        "not all seeds yet: Humanoid-v5 50 vs 40 on 1 seed; 3 of the six without both rows complete yet (Left out, above)."
    )
    assert gru_ppo.startswith("- AISPPO vs GRU-PPO: ahead on 1 of 1 tasks run (Hopper-v5 10 vs 5)")
    assert lstm == (
        "- AISPPO vs RecurrentPPO (LSTM): not run on any of the 3 tasks it runs on (HalfCheetah-v5, Hopper-v5, "
        "Walker2d-v5) for both yet."
    )
    runs[("Humanoid-v5", budget)]["ppo_lstm"] = rows(40.0, 3)  # not one of RecurrentPPO's tasks: not counted
    runs[("Hopper-v5", budget)]["ppo_lstm"] = rows(5.0, 3)
    assert report.mujoco_win_loss(runs)[2] == (
        "- AISPPO vs RecurrentPPO (LSTM): ahead on 1 of 1 tasks run (Hopper-v5 10 vs 5); 2 of the 3 tasks it runs on "
        "(HalfCheetah-v5, Hopper-v5, Walker2d-v5) without both rows complete yet (Left out, above)."
    )
    del runs[("Humanoid-v5", budget)]["ppo_lstm"], runs[("Hopper-v5", budget)]["ppo_lstm"]
    # Scored by the last evaluations instead: a late lead that the final evaluation hides counts.
    runs[("HalfCheetah-v5", budget)]["ppo"] = [{"seed": r["seed"], "returns": [[90.0], [90.0], [1.0]]} for r in rows(0, 3)]
    final = report.mujoco_win_loss(runs)[0]
    assert final.startswith("- AISPPO vs PPO (MLP): ahead on 1 of 2 tasks run (HalfCheetah-v5 30 vs 1)")
    late = report.mujoco_win_loss(runs, score=report.late_return)[0]
    assert late.startswith("- AISPPO vs PPO (MLP): ahead on 0 of 2 tasks run, behind on 2 (HalfCheetah-v5 30 vs 60; ")


def test_report_leaves_out_an_incomplete_row_instead_of_cutting_the_complete_ones(tmp_path):
    report = _load_script("report")
    for seed in range(3):
        _fake_result(tmp_path, "ppo", seed, 10.0)
        _fake_result(tmp_path, "ais_ppo", seed, 20.0)
    _fake_result(tmp_path, "gru_ppo", 0, 15.0)
    runs, notes = report.load([tmp_path], tmp_path / "no_factors")
    block = runs[("Fake-v0", 3000)]
    assert sorted(block) == ["ais_ppo", "ppo"] and len(block["ppo"]) == 3
    assert any(
        "GRU-PPO: only seeds [0] finished (final returns 16), left out until the row has seeds [0, 1, 2]" in n for n in notes
    )
    # Seeds that are not the fullest row's are not complete either, however many there are.
    _fake_result(tmp_path, "gru_ppo", 1, 15.0)
    _fake_result(tmp_path, "gru_ppo", 3, 15.0)
    runs, notes = report.load([tmp_path], tmp_path / "no_factors")
    assert sorted(runs[("Fake-v0", 3000)]) == ["ais_ppo", "ppo"]
    assert any("only seeds [0, 1, 3] finished" in n for n in notes)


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


def test_learning_table_has_the_mean_of_the_last_evaluations_beside_the_final_return(tmp_path):
    report = _load_script("report")
    for seed in range(3):
        _fake_result(tmp_path, "ais_ppo", seed, 20.0 + seed)
    records = [json.loads(path.read_text()) for path in sorted(tmp_path.glob("*.json"))]
    # Seed s: evaluation means 1, (20 + s) / 2, 20.5 + s; all three are within the last SELECTION_LAST (5).
    (row,) = report.final_table("Fake-v0", {"ais_ppo": records})
    cells = [cell.strip() for cell in row.strip("|").split("|")]
    assert cells[3] == "21.5" and cells[6] == "11.0", cells


def test_command_list_names_a_job_shown_under_two_names_once(tmp_path):
    # An adopted probe's job files are also AISPPO's row (report.load): RESULTS.md lists each job's command once.
    report = _load_script("report")
    _fake_result(tmp_path, "ais_ppo_log_std_0", 0, 10.0)
    _fake_result(tmp_path, "ais_ppo_log_std_0", 1, 12.0)
    records = [json.loads(path.read_text()) for path in sorted(tmp_path.glob("*.json"))]
    aliases = [{**record, "algo": "ais_ppo"} for record in records]
    lines = report.command_lines([*records, *aliases])
    assert lines == report.command_lines(records) and len(lines) == 2
    assert "--seed 0" in lines[0] and "--seed 1" in lines[1] and "(commit ?, 1 s)" in lines[0]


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
                (
                    row.name,
                    task.env,
                    seed,
                    task.budget,
                    str(row.results_folder(task.env, studies[args.study].results).relative_to(ROOT)),
                )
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
    runs = _makefile_learning_runs(["benchmark-memory"])
    study_envs = {env for args in runs if Path(args.results).name == "memory_500k" for env in args.envs}
    assert study_envs and study_envs == set(_load_script("reference_policies").POPGYM_ENVS)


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


def test_reference_policies_reject_bad_arguments():
    references = _load_script("reference_policies")
    with pytest.raises(ValueError, match="no reference policies for \\['Fake-v0'\\]"):
        references.reference_returns(["Fake-v0"], episodes=5)
    with pytest.raises(ValueError, match="episodes must be at least 1, got 0"):
        references.episode_returns("CartPole-v1", references.POLICIES["popgym-BattleshipEasy-v0"]["uniform random"], 0)


def test_memory_section_shows_the_reference_policies_in_its_table_and_figure(tmp_path):
    report = _load_script("report")
    memory = tmp_path / "memory"
    memory.mkdir()
    for seed in range(3):
        _fake_result(memory, "ais_ppo", seed, -0.9, env="popgym-A-v0", best=0.8)
    reference_file = tmp_path / "reference.json"
    reference_file.write_text(json.dumps({
        "command": "python benchmarks/reference_policies.py --episodes 4",
        "returns": {"popgym-A-v0": {"uniform random": {"mean": -0.456, "standard_error": 0.012, "episodes": 4}}},
    }))  # fmt: skip
    figure = tmp_path / "memory.png"
    text = "\n".join(report.memory_section(memory, tmp_path / "none", figure, reference_file))
    assert "| popgym-A-v0 | uniform random | -0.46 ± 0.01 | 4 |" in text
    assert "`python benchmarks/reference_policies.py --episodes 4`" in text and figure.exists()
    assert "uniform random" not in "\n".join(report.memory_section(memory, tmp_path / "none", figure, tmp_path / "no.json"))


def test_a_job_writes_its_curve_wall_time_and_machine(tmp_path):
    """One tiny rl-zoo job end to end: the record holds the evaluations and says where and with what it ran."""
    learning = _load_script("learning")
    message = learning.run_job("ppo", "CartPoleNoVel-v1", 0, budget=512, eval_freq=256, eval_episodes=2, results=tmp_path)
    assert message.startswith("done"), message
    record = json.loads(learning.result_path("ppo", "CartPoleNoVel-v1", 0, tmp_path).read_text())
    assert record["timesteps"] == [256, 512] and len(record["returns"]) == 2 and len(record["returns"][0]) == 2
    assert record["wall_seconds"] > 0 and record["command"].startswith("python -m sb3_ais.zoo train --algo ppo")
    machine = record["machine"]
    assert machine["logical_cpus"] == os.cpu_count() and machine["versions"]["torch"] == torch.__version__
    assert machine["versions"]["stable_baselines3"] and len(machine["date"]) == len("2026-01-01")


def test_rerun_section_says_whether_returns_repeat_and_compares_one_days_times(tmp_path):
    report = _load_script("report")
    study, rerun = tmp_path / "study", tmp_path / "rerun"
    study.mkdir()
    rerun.mkdir()
    for algo, final in (("ppo_lstm", 0.5), ("ais_ppo", 0.7)):
        _fake_result(study, algo, 0, final, env="popgym-A-v0")
        _fake_result(rerun, algo, 0, final if algo == "ppo_lstm" else 0.6, env="popgym-A-v0")
    _fake_result(rerun, "gru_ppo", 0, 0.1, env="popgym-A-v0")  # nothing to compare with: left out
    for folder, walls in ((study, {"ppo_lstm": 40.0, "ais_ppo": 12.0}), (rerun, {"ppo_lstm": 20.0, "ais_ppo": 5.0})):
        for algo, wall in walls.items():
            path = folder / f"{algo}__popgym-A-v0__0.json"
            record = json.loads(path.read_text()) | {"wall_seconds": wall, "commit": folder.name}
            if folder is rerun:
                record["machine"] = {"date": "2026-12-17"}
            path.write_text(json.dumps(record))
    lines = report.rerun_section(rerun, study)
    assert len(lines) == 4, lines  # header, separator, the two rows with a first run, slowest rerun first
    assert lines[2] == "| popgym-A-v0 | RecurrentPPO (LSTM) | 0 | yes | 40 (study) | 20 (rerun, 2026-12-17) | 2.00 | 1.00 |"
    assert lines[3].startswith("| popgym-A-v0 | AISPPO (shipped defaults) | 0 | **no** | 12 (study) | 5 (rerun, 2026-12-17)")
    assert lines[3].endswith("| 2.40 | 0.25 |")
    assert report.rerun_section(tmp_path / "nothing", study) == []
