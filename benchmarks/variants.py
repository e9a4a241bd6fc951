"""
The benchmark's configurations: the config files, the named variants (one change to an entry each, and the factor
study's combinations), the rows the study declarations add, and how a row becomes rl-zoo's ``-params`` on an env.
What each row asks, and for a probe its rule and outcome, are in the declarations under benchmarks/studies/.
"""

import sys
from pathlib import Path

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
from studies import expand_policy_kwargs_overrides, load_studies, load_study

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
CONFIG = {
    "ppo": HERE / "hyperparams" / "ppo.yml",
    "ppo_lstm": HERE / "hyperparams" / "ppo_lstm.yml",
    # RecurrentPPO with the preprocessing, rollout and policy settings of AISPPO's shipped MuJoCo entries.
    "ppo_lstm_ais_settings": HERE / "hyperparams" / "ppo_lstm_ais_settings.yml",
    "gru_ppo": HERE.parent / "sb3_ais" / "hyperparams" / "gru_ppo.yml",
    "ais_ppo": HERE.parent / "sb3_ais" / "hyperparams" / "ais_ppo.yml",
    "ais_ppo_paper": HERE.parent / "sb3_ais" / "hyperparams" / "ais_ppo_paper.yml",
    "gru_ppo_paper": HERE.parent / "sb3_ais" / "hyperparams" / "gru_ppo_paper.yml",
}

# The rl-zoo algorithm of each config file that is not named after its algorithm.
ZOO_NAMES = {"ais_ppo_paper": "ais_ppo", "gru_ppo_paper": "gru_ppo", "ppo_lstm_ais_settings": "ppo_lstm"}
# The factor study on MuJoCo (issue "AISPPO learns MuJoCo at least as well as tuned PPO"): the paper's configuration
# (ais_ppo_paper.yml) with one thing changed per variant, then combinations. Policy settings of tuned PPO
# (benchmarks/hyperparams/ppo.yml): initial log-std -2, 256-256 ReLU actor and critic, no orthogonal init.
_PAPER_NET = "log_std_init=0.0, gru_hidden_size=256, net_arch=dict(pi=[32], vf=[32])"
_PPO_NET = (
    "log_std_init=-2, ortho_init=False, activation_fn=nn.ReLU, gru_hidden_size=256, "
    "net_arch=dict(pi=[256, 256], vf=[256, 256])"
)
# Tuned PPO's rollout, minibatch, discount and optimiser values per env (ppo.yml), with the paper's AIS schedule
# kept per environment step: one AIS minibatch of 512 steps per epoch over the 512-step rollout, 12 epochs.
_PPO_ROLLOUT = {
    "HalfCheetah-v5": [
        "n_steps:512", "batch_size:64", "n_epochs:20", "gamma:0.98", "gae_lambda:0.92", "learning_rate:2.0633e-05",
        "ent_coef:0.000401762", "clip_range:0.1", "max_grad_norm:0.8", "vf_coef:0.58096",
        "ais_batch_size:512", "ais_n_epochs:12",
    ],
    "Hopper-v5": [
        "n_steps:512", "batch_size:32", "n_epochs:5", "gamma:0.999", "gae_lambda:0.99", "learning_rate:9.80828e-05",
        "ent_coef:0.00229519", "clip_range:0.2", "max_grad_norm:0.7", "vf_coef:0.835671",
        "ais_batch_size:512", "ais_n_epochs:12",
    ],
    "Walker2d-v5": [
        "n_steps:512", "batch_size:32", "n_epochs:20", "gamma:0.99", "gae_lambda:0.95", "learning_rate:5.05041e-05",
        "ent_coef:0.000585045", "clip_range:0.1", "max_grad_norm:1", "vf_coef:0.871923",
        "ais_batch_size:512", "ais_n_epochs:12",
    ],
}  # fmt: skip
FACTORS: dict[str, list[str] | dict[str, list[str]]] = {
    "paper_stored_states": ["sequence_start_states:'stored'"],
    "paper_exact_states": ["sequence_start_states:'exact'"],
    "paper_ais_clip": ["ais_max_grad_norm:0.5"],
    "paper_normalize": ["normalize:True"],
    "paper_normalize_obs": ["normalize:dict(norm_obs=True, norm_reward=False)"],
    "paper_log_std_m1": [f"policy_kwargs:dict({_PAPER_NET.replace('log_std_init=0.0', 'log_std_init=-1.0')})"],
    "paper_log_std_m2": [f"policy_kwargs:dict({_PAPER_NET.replace('log_std_init=0.0', 'log_std_init=-2.0')})"],
    "paper_ppo_net": [f"policy_kwargs:dict({_PPO_NET.replace('log_std_init=-2', 'log_std_init=0.0')})"],
    "paper_ais_and_features": [f"policy_kwargs:dict({_PAPER_NET}, actor_critic_input='ais_and_features')"],
    "paper_ppo_rollout": _PPO_ROLLOUT,
    # Combinations: VecNormalize + tuned PPO's policy settings; then + its rollout values; then + (z, s) input.
    "combo_norm_net": ["normalize:True", f"policy_kwargs:dict({_PPO_NET})"],
    "combo_norm_net_features": ["normalize:True", f"policy_kwargs:dict({_PPO_NET}, actor_critic_input='ais_and_features')"],
    "combo_norm_net_rollout": {
        env: ["normalize:True", f"policy_kwargs:dict({_PPO_NET})", *values] for env, values in _PPO_ROLLOUT.items()
    },
    "combo_norm_net_rollout_features": {
        env: ["normalize:True", f"policy_kwargs:dict({_PPO_NET}, actor_critic_input='ais_and_features')", *values]
        for env, values in _PPO_ROLLOUT.items()
    },
}
# Feed-forward PPO with the PPO-side values of ais_ppo.yml's MuJoCo default (VecNormalize, rollout, optimiser, the
# 256-256 ReLU actor and critic with log-std -2): the control that tells AISPPO's memory and AIS loss apart from its
# settings where rl-zoo has no tuned PPO (Ant). Only for Ant-v5, whose ppo.yml entry sets nothing else (on the other
# tasks the tuned entries' extra keys would stay). A test checks that these are the yaml's values.
_MUJOCO_DEFAULT_PPO_SIDE = [
    "normalize:True", "n_envs:1", "n_steps:2048", "batch_size:512", "n_epochs:12", "gamma:0.99", "gae_lambda:0.95",
    "clip_range:0.2", "ent_coef:0.0", "learning_rate:0.00035",
]  # fmt: skip
_AIS_PPO_SETTINGS = [*_MUJOCO_DEFAULT_PPO_SIDE, f"policy_kwargs:dict({_PPO_NET.replace('gru_hidden_size=256, ', '')})"]
# ais_ppo.yml's MuJoCo default as AISPPO overrides: the Swimmer probes start from it explicitly, because Swimmer's own
# entry has been the tuned-settings probe since that passed its rule (a test checks these against the yaml's default).
_AIS_MUJOCO_DEFAULT = [
    *_MUJOCO_DEFAULT_PPO_SIDE,
    "ais_batch_size:None",
    "ais_n_epochs:None",
    f"policy_kwargs:dict({_PPO_NET})",
]
# Tuned PPO's Swimmer entry (benchmarks/hyperparams/ppo.yml) with SB3's PPO defaults for what it does not set, as
# AISPPO overrides; the GRU width and the AIS update's minibatches and epochs (512, 12) stay the MuJoCo default's. A
# test checks them against ppo.yml.
_SWIMMER_PPO_SETTINGS = [
    "normalize:True", "n_envs:4", "n_steps:1024", "batch_size:256", "n_epochs:10", "gamma:0.9999", "gae_lambda:0.98",
    "clip_range:0.2", "ent_coef:0.0", "learning_rate:0.0006", "ais_batch_size:512", "ais_n_epochs:12",
    "policy_kwargs:dict(gru_hidden_size=256, net_arch=dict(pi=[64, 64], vf=[64, 64]))",
]  # fmt: skip
# The networks of the shared POPGym entry (ais_ppo.yml, gru_ppo.yml; both add detach_ais=False); a test checks them.
_POPGYM_NET = "gru_hidden_size=128, net_arch=dict(pi=[64], vf=[64])"
# The AIS values of ais_ppo.yml's memory entry before selection round 5 (with policy_kwargs dict(_POPGYM_NET): detached),
# and without the weight it took from the AIS-weight study (refused detached; unset it is 1 in the coupled mode).
_FORMER_MEMORY_AIS = ["ais_learning_rate:0.001", "ais_standardize_rewards:False", "ais_coef:None"]
# The rows' configurations. What each row asks, and for a probe its rule and outcome, are in the study declarations
# under benchmarks/studies/ (named after each entry; `grep -l NAME benchmarks/studies/*.yml`).
VARIANTS = {
    # The paper's IPM ablation (learning_100k, ablations_100k): the paper's configuration with one parameter changed.
    "ais_ppo_mmd_gaussian": ("ais_ppo_paper", ["ais_ipm:'mmd_gaussian'"]),
    "ais_ppo_mmd_laplace": ("ais_ppo_paper", ["ais_ipm:'mmd_laplace'"]),
    "ais_ppo_kl_gaussian": ("ais_ppo_paper", ["ais_ipm:'kl_gaussian'"]),
    # learning_100k's one-change rows. PPO gradients reach the GRU too, with the memory-task policy_kwargs of the time.
    "ais_ppo_undetached": (
        "ais_ppo",
        ["policy_kwargs:dict(gru_hidden_size=64, net_arch=dict(pi=[64], vf=[64]), detach_ais=False)"],
    ),
    "ais_ppo_constant_lr": ("ais_ppo", ["learning_rate:0.001", "clip_range:0.2"]),
    "gru_ppo_constant_lr": ("gru_ppo", ["learning_rate:0.001", "clip_range:0.2"]),
    "ais_ppo_no_normalize": ("ais_ppo", ["normalize:False"]),
    "gru_ppo_no_normalize": ("gru_ppo", ["normalize:False"]),
    "ais_ppo_normalize": ("ais_ppo_paper", ["normalize:True"]),
    "gru_ppo_normalize": ("gru_ppo_paper", ["normalize:True"]),
    # mujoco_300k's control on Ant-v5.
    "ppo_ais_settings": ("ppo", {"Ant-v5": _AIS_PPO_SETTINGS}),
    # mujoco_probes_300k: the probes on Swimmer-v5, Walker2d-v5 and Humanoid-v5, and the MuJoCo default entries that
    # were those tasks' AISPPO (and Walker2d's GRU-PPO) rows until their own entries.
    "ais_ppo_tuned_discount": ("ais_ppo", {"Swimmer-v5": [*_AIS_MUJOCO_DEFAULT, "gamma:0.9999", "gae_lambda:0.98"]}),
    "ais_ppo_tuned_ppo_settings": ("ais_ppo", {"Swimmer-v5": _SWIMMER_PPO_SETTINGS}),
    "ais_ppo_mujoco_default": ("ais_ppo", {env: _AIS_MUJOCO_DEFAULT for env in ("Swimmer-v5", "Walker2d-v5", "Humanoid-v5")}),
    "gru_ppo_mujoco_default": ("gru_ppo", {"Walker2d-v5": [f"policy_kwargs:dict({_PPO_NET})"]}),
    "ais_ppo_tuned_discount_log_std_0": (
        "ais_ppo",
        {
            "Swimmer-v5": [
                *_AIS_MUJOCO_DEFAULT,
                "gamma:0.9999",
                "gae_lambda:0.98",
                f"policy_kwargs:dict({_PPO_NET.replace('log_std_init=-2', 'log_std_init=0.0')})",
            ]
        },
    ),
    "ais_ppo_undetached_mujoco": (
        "ais_ppo",
        {
            "Humanoid-v5": [f"policy_kwargs:dict({_PPO_NET}, detach_ais=False)"],
            "Walker2d-v5": [
                f"policy_kwargs:dict({_PPO_NET.replace('log_std_init=-2', 'log_std_init=0.0')}, detach_ais=False)"
            ],
        },
    ),
    "ais_ppo_state_target": (
        "ais_ppo",
        {"Humanoid-v5": [f"policy_kwargs:dict({_PPO_NET}, detach_ais=False, next_state_indices=list(range(45)))"]},
    ),
    "ais_ppo_matched_lr": ("ais_ppo", {"Humanoid-v5": ["ais_learning_rate:0.00035"]}),
    # From the MuJoCo default explicitly: Walker2d's own entry is ais_ppo_log_std_0's since that passed its rule.
    "ais_ppo_tuned_rollout": ("ais_ppo", {"Walker2d-v5": [*_AIS_MUJOCO_DEFAULT, *_PPO_ROLLOUT["Walker2d-v5"]]}),
    "ais_ppo_log_std_0": (
        "ais_ppo",
        {"Walker2d-v5": [f"policy_kwargs:dict({_PPO_NET.replace('log_std_init=-2', 'log_std_init=0.0')})"]},
    ),
    # popgym_selection_200k and memory_probes_500k: one value of the memory entry of their commits changed (its AIS
    # detached, at 1e-3, raw reward targets, until selection round 5); the former entry is restored first, so that run
    # today they change what they changed then (popgym_selection_200k's rows also ran at λ 0.3, their entry's then).
    "popgym_ais_and_features": (
        "ais_ppo",
        [*_FORMER_MEMORY_AIS, f"policy_kwargs:dict({_POPGYM_NET}, actor_critic_input='ais_and_features')"],
    ),
    "popgym_lambda_07": ("ais_ppo", [*_FORMER_MEMORY_AIS, f"policy_kwargs:dict({_POPGYM_NET})", "ais_lambda:0.7"]),
    "popgym_sequence_64": ("ais_ppo", [*_FORMER_MEMORY_AIS, f"policy_kwargs:dict({_POPGYM_NET})", "sequence_length:64"]),
    "popgym_undetached": ("ais_ppo", [*_FORMER_MEMORY_AIS, f"policy_kwargs:dict({_POPGYM_NET}, detach_ais=False)"]),
    "popgym_undetached_clipped": (
        "ais_ppo",
        [*_FORMER_MEMORY_AIS, f"policy_kwargs:dict({_POPGYM_NET}, detach_ais=False)", "ais_max_grad_norm:0.5"],
    ),
    "gru_ppo_sequence_64": ("gru_ppo", ["sequence_length:64"]),
    "popgym_undetached_sequence_64": (
        "ais_ppo",
        [*_FORMER_MEMORY_AIS, f"policy_kwargs:dict({_POPGYM_NET}, detach_ais=False)", "sequence_length:64"],
    ),
    **{name: ("ais_ppo_paper", overrides) for name, overrides in FACTORS.items()},
    **{name: (name, []) for name in CONFIG},
}


def _shipped_mujoco_jobs() -> dict[str, str]:
    """Per MuJoCo env, the row whose jobs are AISPPO's shipped-entry row (``jobs_of`` of mujoco_300k's ``ais_ppo``)."""
    return dict(load_study(HERE / "studies" / "mujoco_300k.yml").row("ais_ppo").jobs_of)


# The factor-study variant that ais_ppo.yml's entry ships, per MuJoCo env (tests check that the two are the same
# configuration): its jobs in results/factors_300k are the shipped defaults' results.
SHIPPED_VARIANTS = {env: name for env, name in _shipped_mujoco_jobs().items() if name in FACTORS}
# The probe that ais_ppo.yml's entry ships since it passed its rule, per env (a test checks that the two are the same
# configuration): its jobs in results/learning_300k are the shipped entry's results. The ais_ppo jobs that ran on the
# MuJoCo default before are kept as `ais_ppo_mujoco_default`.
ADOPTED_PROBES = {env: name for env, name in _shipped_mujoco_jobs().items() if name not in FACTORS}


# Feed-forward PPO on the last k observations (rl-zoo's frame_stack: VecFrameStack), the memory baseline sb3-contrib's
# maintainers suggest trying before a recurrent policy: ``ppo_frame_stack_<k>`` for any k >= 2.
FRAME_STACK_PREFIX = "ppo_frame_stack_"


def frame_stack_size(algo: str) -> int | None:
    """k of a ``ppo_frame_stack_<k>`` name (k >= 2), None for any other name."""
    size = algo.removeprefix(FRAME_STACK_PREFIX)
    return int(size) if algo.startswith(FRAME_STACK_PREFIX) and size.isdigit() and int(size) >= 2 else None


def study_rows() -> dict[str, tuple[str, list[str]]]:
    """
    The rows declared by the studies under ``benchmarks/studies`` (that are not ``VARIANTS`` names): name -> (the
    config or variant they start from, their overrides). A name declared twice must mean the same row.
    """
    rows: dict[str, tuple[str, list[str]]] = {}
    for study in load_studies().values():
        for row in study.rows:
            # A VARIANTS or frame-stack name is its own configuration: a config or overrides beside it would be ignored.
            if (row.name in VARIANTS or frame_stack_size(row.name) is not None) and (
                row.overrides or row.config not in (row.name, *([VARIANTS[row.name][0]] if row.name in VARIANTS else []))
            ):
                raise ValueError(
                    f"row {row.name!r} (study {study.name}) is a configuration of learning.py by its name: it takes no "
                    f"overrides and no other config (got config {row.config!r}, overrides {list(row.overrides)}); "
                    "give the row a name of its own"
                )
            # A row that shows another row's jobs (jobs_of) is not a configuration of its own.
            if row.name in VARIANTS or frame_stack_size(row.name) is not None or row.jobs_of:
                continue
            declared = (row.config, list(row.overrides))
            if rows.setdefault(row.name, declared) != declared:
                raise ValueError(f"row {row.name!r} is declared twice with different settings (study {study.name})")
    return rows


def variant(algo: str) -> tuple[str, list[str] | dict[str, list[str]]]:
    """
    The rl-zoo algorithm and the ``-params`` overrides (one list, or one per env) of a benchmark algorithm.

    :param algo: a name of ``VARIANTS``, ``ppo_frame_stack_<k>`` (PPO on the last k observations, k >= 2), or a row
        of a declared study (its config's overrides, then its own)
    :return: (rl-zoo algorithm, overrides)
    """
    if algo in VARIANTS:
        return VARIANTS[algo]
    if (size := frame_stack_size(algo)) is not None:
        return "ppo", [f"frame_stack:{size}"]
    rows = study_rows()
    if algo in rows:
        base, overrides = rows[algo]
        zoo_algo, base_overrides = variant(base)
        if isinstance(base_overrides, dict):
            return zoo_algo, {env: [*values, *overrides] for env, values in base_overrides.items()}
        return zoo_algo, [*base_overrides, *overrides]
    raise ValueError(
        f"unknown algorithm {algo!r}: one of {', '.join(VARIANTS)}, {FRAME_STACK_PREFIX}<k> with k >= 2, or a row of "
        "a study in benchmarks/studies"
    )


def overrides_for(algo: str, env: str, memory_entry: bool = False) -> tuple[str, list[str]]:
    """
    The rl-zoo algorithm and the ``-params`` overrides of a benchmark algorithm on an env.

    :param algo: a benchmark algorithm (see ``variant``)
    :param env: the env id
    :param memory_entry: the job trains with the config file's shared memory entry (its policy_kwargs are the base)
    :return: (rl-zoo algorithm, overrides)
    """
    zoo_algo, overrides = variant(algo)
    if isinstance(overrides, dict):
        from sb3_ais.envs.mujoco_pomdp import base_env_id

        # A partially observed MuJoCo id (Ant-P-v5) takes its base task's overrides, as it takes its base task's entry.
        overrides_env = base_env_id(env) if env not in overrides and base_env_id(env) in overrides else env
        if overrides_env not in overrides:
            raise ValueError(f"variant {algo!r} has no overrides for {env} (only {sorted(overrides)})")
        overrides = overrides[overrides_env]
    if any(o.startswith("policy_kwargs.") for o in overrides):
        entry_policy_kwargs = config_entry(zoo_algo, env, memory_entry).get("policy_kwargs")
        overrides = expand_policy_kwargs_overrides(list(overrides), entry_policy_kwargs)
    return zoo_algo, list(overrides)


def config_entry(zoo_algo: str, env: str, memory_entry: bool = False) -> dict:
    """
    The entry rl-zoo uses for ``env`` in the config file of ``zoo_algo``.

    :param zoo_algo: a key of ``CONFIG``
    :param env: the env id
    :param memory_entry: the shared memory entry whatever the id (else only for POPGym ids without their own)
    :return: the entry's hyperparameters as the yaml gives them
    """
    from sb3_ais.hyperparams.base_entries import with_base_entry
    from sb3_ais.zoo import with_memory_entry

    entries = with_base_entry(yaml.safe_load(CONFIG[zoo_algo].read_text()), env)
    if env.startswith("popgym-"):
        import popgym  # noqa: F401  (registers the ids)
    if env.startswith("popgym-") or memory_entry:
        import rl_zoo3.import_envs  # noqa: F401  (registers rl-zoo's own ids, e.g. CartPoleNoVel-v1)

        entries = with_memory_entry(entries, env, any_env=memory_entry)
    return entries.get(env, entries.get("default", {}))
