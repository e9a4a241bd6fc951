"""The benchmarks' settings: the hyperparameter entries, the runner's variants and probes, and what each row runs with."""

from pathlib import Path

import pytest

from tests.helpers import benchmark_script, evaluated_entry

ROOT = Path(__file__).resolve().parents[1]


def test_frame_stack_size_is_a_parameter():
    learning = benchmark_script("learning")
    assert learning.overrides_for("ppo_frame_stack_8", "popgym-A-v0") == ("ppo", ["frame_stack:8"])
    assert learning.overrides_for("ppo_frame_stack_16", "popgym-A-v0") == ("ppo", ["frame_stack:16"])
    with pytest.raises(ValueError, match="k >= 2"):
        learning.variant("ppo_frame_stack_x")


def test_shipped_mujoco_defaults_are_the_factor_study_configurations_they_cite():
    # ais_ppo.yml's MuJoCo entries must be what the factor study ran (the paper's file plus the variant's overrides),
    # so that the study's rows are the shipped defaults' results.
    import yaml

    learning = benchmark_script("learning")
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

    learning = benchmark_script("learning")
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

    learning = benchmark_script("learning")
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

    learning = benchmark_script("learning")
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

    learning = benchmark_script("learning")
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

    learning = benchmark_script("learning")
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

    learning = benchmark_script("learning")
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

    learning = benchmark_script("learning")
    shipped = yaml.safe_load((ROOT / "sb3_ais" / "hyperparams" / "ais_ppo.yml").read_text())[base]
    zoo_algo, overrides = learning.overrides_for(probe, env)
    ran, expected = evaluated_entry(shipped, overrides), evaluated_entry(shipped, [])
    assert zoo_algo == "ais_ppo" and all(expected["policy_kwargs"].get(key) != value for key, value in changed.items())
    assert ran.pop("policy_kwargs") == {**expected.pop("policy_kwargs"), **changed} and ran == expected


def test_matched_lr_probe_changes_only_the_ais_learning_rate_to_ppos():
    # The third Humanoid probe: the shipped entry, its AIS optimiser (which steps the GRU with detach_ais=False) at
    # PPO's learning rate, GRU-PPO's rate for its GRU; nothing else.
    import yaml

    learning = benchmark_script("learning")
    hyperparams = ROOT / "sb3_ais" / "hyperparams"
    shipped = yaml.safe_load((hyperparams / "ais_ppo.yml").read_text())["Humanoid-v5"]
    gru = yaml.safe_load((hyperparams / "gru_ppo.yml").read_text())["Humanoid-v5"]
    zoo_algo, overrides = learning.overrides_for("ais_ppo_matched_lr", "Humanoid-v5")
    ran, expected = evaluated_entry(shipped, overrides), evaluated_entry(shipped, [])
    probe_rate, shipped_rate = ran.pop("ais_learning_rate"), expected.pop("ais_learning_rate")
    assert zoo_algo == "ais_ppo" and probe_rate != shipped_rate
    assert probe_rate == ran["learning_rate"] == gru["learning_rate"]
    assert ran == expected and expected["policy_kwargs"]["detach_ais"] is False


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


# What a memory table's rows may differ in: the memory itself (and, for the feed-forward rows, the layer of the memory's
# width that stands where the recurrent rows have it), and the AIS loss's own keys.
_MEMORY_KEYS = {"policy", "policy_kwargs", "frame_stack", "sequence_length", "ais_learning_rate", "ais_lambda",
                "ais_standardize_rewards", "ais_coef"}  # fmt: skip


def test_memory_equal_rows_take_one_settings_block_and_differ_in_memory_only():
    # The declaration's claim, checked on the settings each job gets (its config entry with the row's overrides).
    pytest.importorskip("popgym")
    learning = benchmark_script("learning")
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
