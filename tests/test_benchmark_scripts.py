"""The benchmarks' measuring scripts: throughput, the reference policies, random scores, the loss and backward probes."""

import json

import numpy as np
import pytest
import torch

from tests.helpers import benchmark_script, reporting_module


def test_memory_throughput_rows_are_the_memory_default_the_former_entry_and_one_change_each():
    throughput = benchmark_script("throughput")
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

    throughput = benchmark_script("throughput")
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

    throughput = benchmark_script("throughput")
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

    throughput = benchmark_script("throughput")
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


def test_battleship_reference_policies_score_what_its_rules_give():
    pytest.importorskip("popgym")
    references = benchmark_script("reference_policies")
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
    references = benchmark_script("reference_policies")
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
    reference = benchmark_script("reference_policies")
    assert (baselines.REFERENCE_EVALUATIONS, baselines.REFERENCE_EPISODES) == (
        reference.EVALUATIONS,
        reference.EVALUATION_EPISODES,
    )


def test_reference_policies_reject_bad_arguments():
    references = benchmark_script("reference_policies")
    with pytest.raises(ValueError, match="no reference policies for \\['Fake-v0'\\]"):
        references.reference_returns(["Fake-v0"], episodes=5)
    with pytest.raises(ValueError, match="episodes must be at least 1, got 0"):
        references.episode_returns("CartPole-v1", references.POLICIES["popgym-BattleshipEasy-v0"]["uniform random"], 0)


def test_ais_loss_terms_reports_both_terms_with_and_without_standardised_rewards():
    probe = benchmark_script("ais_loss_terms")
    plain = probe.loss_terms("popgym-CountRecallEasy-v0", 2048, standardize_rewards=False)
    standardised = probe.loss_terms("popgym-CountRecallEasy-v0", 2048, standardize_rewards=True)
    # POPGym's per-step rewards (±1/51 on this task, then scaled by VecNormalize) leave a squared error far below the
    # next observation's; with the flag through, the reward loss is in other units (same seed, same rollouts).
    assert plain["ais_reward_loss"] < 0.05 * plain["ais_transition_loss"]
    assert standardised["ais_reward_loss"] > 2 * plain["ais_reward_loss"]
    assert plain["reward_std"] > 0


def test_gru_backward_probes_stacked_recurrence_is_autograds_gradient_per_cotangent():
    # The probe's timing means something only if its hand-written BPTT gives each cotangent autograd's gradients.
    probe = benchmark_script("gru_backward_probe")
    assert probe.check_stacked() < 1e-12


def test_throughput_refuses_the_cpu_clock_with_subprocess_envs(monkeypatch, capsys):
    import sys

    import pytest

    throughput = benchmark_script("throughput")
    monkeypatch.setattr(sys, "argv", ["throughput.py", "--clock", "cpu", "--n-envs", "1", "4"])
    with pytest.raises(SystemExit):
        throughput.main()
    assert "SubprocVecEnv" in capsys.readouterr().err


def test_the_mmer_of_a_reference_policy_is_the_best_of_the_studies_evaluations():
    references = benchmark_script("reference_policies")
    # Two draws of 50 evaluations of 10 episodes: in each, one evaluation's episodes return 1 and the others 0.
    returns = np.zeros(1000)
    returns[:10] = 1.0
    returns[500:510] = 0.5
    assert references.best_evaluation_mean(returns) == 0.75
    assert references.best_evaluation_mean(np.ones(499)) is None  # not one draw of 500 episodes


def test_random_scores_roll_the_uniform_policy_and_cover_every_mujoco_task():
    random_scores = benchmark_script("random_scores")
    returns = random_scores.random_returns("CartPole-v1", episodes=3, seed=0)
    assert len(returns) == 3 and all(r >= 1.0 for r in returns)  # CartPole pays 1 a step
    assert returns == random_scores.random_returns("CartPole-v1", episodes=3, seed=0)  # seeded
    with pytest.raises(ValueError, match="episodes must be at least 1, got 0"):
        random_scores.random_returns("CartPole-v1", episodes=0)
    # The MuJoCo aggregate's zero: a committed random score for every task of a study normalised by random scores.
    committed = json.loads(random_scores.OUTPUT.read_text())
    assert {"Ant-v5", "Hopper-v5"} <= set(random_scores.normalised_tasks()) <= set(committed["scores"])
    assert committed["command"].startswith("python benchmarks/random_scores.py")


def test_training_fingerprint_hashes_a_saved_policys_parameters_and_changes_with_any_of_them(tmp_path):
    from sb3_ais import GRUPPO

    fingerprint = benchmark_script("training_fingerprint")
    model = GRUPPO("AISGRUPolicy", "CartPole-v1", n_steps=32, batch_size=32, policy_kwargs=dict(gru_hidden_size=8), seed=0)
    model.save(tmp_path / "a.zip")
    again = GRUPPO.load(tmp_path / "a.zip")
    again.save(tmp_path / "b.zip")  # a load and save round trip keeps the numbers
    assert fingerprint.parameter_hash(tmp_path / "a.zip") == fingerprint.parameter_hash(tmp_path / "b.zip")
    with torch.no_grad():
        parameter = next(again.policy.parameters())
        parameter.view(-1)[0] += 1e-6 * max(1.0, float(parameter.view(-1)[0].abs()))  # a few float32 ulps
    again.save(tmp_path / "c.zip")
    assert fingerprint.parameter_hash(tmp_path / "c.zip") != fingerprint.parameter_hash(tmp_path / "a.zip")


def test_training_fingerprint_ignores_parameter_names(tmp_path):
    # The same numbers under other names (a module renamed by a refactor) are the same training.
    import io
    import zipfile

    from sb3_ais import GRUPPO

    fingerprint = benchmark_script("training_fingerprint")
    model = GRUPPO("AISGRUPolicy", "CartPole-v1", n_steps=32, batch_size=32, policy_kwargs=dict(gru_hidden_size=8), seed=0)
    model.save(tmp_path / "a.zip")
    with zipfile.ZipFile(tmp_path / "a.zip") as source, zipfile.ZipFile(tmp_path / "b.zip", "w") as target:
        state = torch.load(io.BytesIO(source.read("policy.pth")), map_location="cpu")
        renamed = {f"renamed.{name}": tensor for name, tensor in state.items()}
        for item in source.namelist():
            if item != "policy.pth":
                target.writestr(item, source.read(item))
        buffer = io.BytesIO()
        torch.save(renamed, buffer)
        target.writestr("policy.pth", buffer.getvalue())
    assert fingerprint.parameter_hash(tmp_path / "b.zip") == fingerprint.parameter_hash(tmp_path / "a.zip")


def test_training_fingerprint_of_a_zoo_run_is_the_same_on_a_rerun_and_differs_with_the_seed():
    from pathlib import Path

    fingerprint = benchmark_script("training_fingerprint")
    root = Path(__file__).resolve().parents[1]
    first, again, other_seed = (fingerprint.trained_hash(root, "gru_ppo", "CartPoleNoVel-v1", 64, seed) for seed in (0, 0, 1))
    assert first == again != other_seed
