"""
Learning-curve benchmark: (algorithm x env x seed) jobs with one budget for all algorithms, run through rl-zoo.

Each job is ``python -m sb3_ais.zoo train --algo A --env E -n BUDGET --seed S --eval-freq F --eval-episodes K``:
the deterministic policy is evaluated on a separate env every F steps (rl-zoo's EvalCallback, K episodes). The
result of each job is one JSON file ``benchmarks/results/learning/<algo>__<env>__<seed>.json``; a job whose file
exists is skipped, so an interrupted study resumes where it stopped. ``--jobs`` runs jobs in parallel processes
(one torch thread each; by default one per CPU core, so a larger machine is filled without flags).

Hyperparameters: ``ais_ppo``/``gru_ppo`` from ``sb3_ais/hyperparams``; ``ppo`` and ``ppo_lstm`` (RecurrentPPO) from
``benchmarks/hyperparams`` (rl-zoo's tuned values where rl-zoo has them, see the comments there).

    python benchmarks/learning.py --envs Hopper-v5 CartPoleNoVel-v1 --budget 50000 --seeds 0 1 2 --jobs 2
"""

import argparse
import datetime
import importlib.metadata
import itertools
import json
import os
import platform
import shlex
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import numpy as np
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
from studies import expand_policy_kwargs_overrides, load_studies

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
RESULTS = HERE / "results" / "learning"
CONFIG = {
    "ppo": HERE / "hyperparams" / "ppo.yml",
    "ppo_lstm": HERE / "hyperparams" / "ppo_lstm.yml",
    "gru_ppo": HERE.parent / "sb3_ais" / "hyperparams" / "gru_ppo.yml",
    "ais_ppo": HERE.parent / "sb3_ais" / "hyperparams" / "ais_ppo.yml",
    "ais_ppo_paper": HERE.parent / "sb3_ais" / "hyperparams" / "ais_ppo_paper.yml",
    "gru_ppo_paper": HERE.parent / "sb3_ais" / "hyperparams" / "gru_ppo_paper.yml",
}

# The rl-zoo algorithm of each config file that is not named after its algorithm.
ZOO_NAMES = {"ais_ppo_paper": "ais_ppo", "gru_ppo_paper": "gru_ppo"}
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
# The policy_kwargs of the shared POPGym entry (ais_ppo.yml, gru_ppo.yml); a test checks that they are the yaml's.
_POPGYM_NET = "gru_hidden_size=128, net_arch=dict(pi=[64], vf=[64])"
# Ablations of the paper (MMD kernels; MMD vs KL): AISPPO in the paper's configuration with one parameter changed.
VARIANTS = {
    "ais_ppo_mmd_gaussian": ("ais_ppo_paper", ["ais_ipm:'mmd_gaussian'"]),
    "ais_ppo_mmd_laplace": ("ais_ppo_paper", ["ais_ipm:'mmd_laplace'"]),
    "ais_ppo_kl_gaussian": ("ais_ppo_paper", ["ais_ipm:'kl_gaussian'"]),
    # PPO gradients reach the GRU too (AIS loss kept). The policy_kwargs are those of the memory-task yaml entries.
    "ais_ppo_undetached": (
        "ais_ppo",
        ["policy_kwargs:dict(gru_hidden_size=64, net_arch=dict(pi=[64], vf=[64]), detach_ais=False)"],
    ),
    # Constant learning rate and clip range instead of the memory-task yaml's lin_ schedules (same for both GRU methods).
    "ais_ppo_constant_lr": ("ais_ppo", ["learning_rate:0.001", "clip_range:0.2"]),
    "gru_ppo_constant_lr": ("gru_ppo", ["learning_rate:0.001", "clip_range:0.2"]),
    # Without VecNormalize (the memory-task yaml entries normalise observations and rewards, but ais_ppo's CartPoleNoVel).
    "ais_ppo_no_normalize": ("ais_ppo", ["normalize:False"]),
    "gru_ppo_no_normalize": ("gru_ppo", ["normalize:False"]),
    # With VecNormalize: on MuJoCo (as rl-zoo's tuned PPO has; the paper's table does not) and on CartPoleNoVel.
    "ais_ppo_normalize": ("ais_ppo_paper", ["normalize:True"]),
    "gru_ppo_normalize": ("gru_ppo_paper", ["normalize:True"]),
    "ppo_ais_settings": ("ppo", {"Ant-v5": _AIS_PPO_SETTINGS}),
    # Swimmer needs a long horizon (rl-zoo's tuned PPO: γ 0.9999, GAE λ 0.98; Franceschetti et al. 2022, "Making
    # Reinforcement Learning Work on Swimmer"), the shipped MuJoCo default has γ 0.99: AISPPO with tuned PPO's two values.
    # Rule, fixed before the jobs ran: ais_ppo.yml's Swimmer entry takes them only if this row's median final return
    # (300k, seeds 0-2) is above the shipped entry's (then the MuJoCo default) and it is ahead on at least two of the three
    # seeds. Outcome: not adopted (27 / 169 / 37, median 37, against the MuJoCo default's 98 / 96 / 63, median 96).
    "ais_ppo_tuned_discount": ("ais_ppo", {"Swimmer-v5": [*_AIS_MUJOCO_DEFAULT, "gamma:0.9999", "gae_lambda:0.98"]}),
    # Second Swimmer probe, from the other end: AISPPO with every PPO-side value of tuned PPO's Swimmer entry (rl-zoo's
    # values on SB3's PPO defaults: 4 envs x 1024 steps, minibatch 256, 10 epochs, lr 6e-4, γ 0.9999, GAE λ 0.98,
    # initial log-std 0, 64-64 tanh actor and critic, orthogonal init; tanh reaches the AIS predictors too), the GRU and
    # AIS values of the MuJoCo default. If it reaches tuned PPO, the GRU and the AIS loss are not what loses on Swimmer
    # and the settings can be separated next; if not, they are. Rule, fixed before the jobs ran: as for the tuned
    # discount (ais_ppo.yml's Swimmer entry takes these values if the median is above the MuJoCo default's and it is
    # ahead on at least two of three seeds). Outcome: adopted (336 / 352 on seeds 0-1 decided it; ADOPTED_PROBES).
    "ais_ppo_tuned_ppo_settings": ("ais_ppo", {"Swimmer-v5": _SWIMMER_PPO_SETTINGS}),
    # The MuJoCo default entry on Swimmer, Walker2d and Humanoid, the AISPPO rows until their probes were adopted, and
    # GRU-PPO's default entry on Walker2d (its GRU-PPO row until then).
    "ais_ppo_mujoco_default": ("ais_ppo", {env: _AIS_MUJOCO_DEFAULT for env in ("Swimmer-v5", "Walker2d-v5", "Humanoid-v5")}),
    "gru_ppo_mujoco_default": ("gru_ppo", {"Walker2d-v5": [f"policy_kwargs:dict({_PPO_NET})"]}),
    # Third Swimmer probe, after the second reached tuned PPO's level (seed 0 at 140k): is a long discount plus
    # tuned PPO's exploration enough? The tuned discount with the initial log-std of SB3's default (0, tuned PPO's)
    # instead of the default's -2, all else the MuJoCo default's. Two seeds: an explanation, not an entry.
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
    # Humanoid-v5 probe: GRU-PPO (the same settings, PPO's gradients train the GRU, no AIS loss) beat AISPPO on every
    # seed at 300k (590 / 572 / 698 vs 550 / 505 / 528). Is the AIS loss or the detached GRU the difference (as on
    # POPGym's CountRecall)? The shipped entry with PPO's gradients reaching the GRU as well (detach_ais=False), nothing
    # else changed. Rule, fixed before the jobs ran: ais_ppo.yml's Humanoid entry takes detach_ais=False if this row's
    # median final return (300k, seeds 0-2) is above the shipped entry's (528) and it is ahead on at least two of three
    # seeds; either way the row says which of the two the loss came from. Outcome: adopted (552 / 499 / 551, median
    # 551; ADOPTED_PROBES).
    # The same question on Walker2d-v5, after its entry took initial log-std 0: GRU-PPO with that entry beat AISPPO on
    # the median (3188 / 2160 / 1095, median 2160, against 904 / 3975 / 1749, median 1749). The shipped Walker2d entry with
    # detach_ais=False, nothing else changed. Rule, fixed before the jobs ran: ais_ppo.yml's Walker2d entry takes
    # detach_ais=False if this row's median final return (300k, seeds 0-2) is above 1749 and it is ahead on at least
    # two of the three seeds. Outcome: not adopted (1171 / 3777 / 844, median 1171; ahead on seed 0 only).
    "ais_ppo_undetached_mujoco": (
        "ais_ppo",
        {
            "Humanoid-v5": [f"policy_kwargs:dict({_PPO_NET}, detach_ais=False)"],
            "Walker2d-v5": [
                f"policy_kwargs:dict({_PPO_NET.replace('log_std_init=-2', 'log_std_init=0.0')}, detach_ais=False)"
            ],
        },
    ),
    # Second Humanoid-v5 probe: GRU-PPO is still ahead of the shipped entry on every seed (finals 590 / 572 / 698 vs
    # 552 / 499 / 551). Humanoid-v5's 348 observation entries are qpos[2:] and qvel (45: the simulator's state without
    # the x-y position), then 303 quantities computed from that state (body inertias, body velocities, actuator and
    # contact forces). The next-state head has to predict all 348, so the transition loss is mostly about the derived
    # ones. The shipped entry with the next-state target restricted to the 45 state entries, nothing else changed.
    # Rule, fixed before the jobs ran: ais_ppo.yml's Humanoid entry takes next_state_indices=list(range(45)) if this
    # row's median final return (300k, seeds 0-2) is above the shipped entry's (551) and it is ahead of the shipped
    # entry on at least two of the three seeds. Outcome: adopted (557 / 692 on seeds 0-1 decided it; seed 2: 582;
    # ADOPTED_PROBES).
    "ais_ppo_state_target": (
        "ais_ppo",
        {"Humanoid-v5": [f"policy_kwargs:dict({_PPO_NET}, detach_ais=False, next_state_indices=list(range(45)))"]},
    ),
    # Third Humanoid-v5 probe: with the state-only target the shipped entry is still behind GRU-PPO on two of three
    # seeds (557 / 692 / 582 against 590 / 572 / 698). With detach_ais=False the two differ by more than the AIS loss:
    # PPO's gradients into the GRU are stepped by the AIS optimiser, at ais_learning_rate (1.5e-3, 4.3 times the
    # 3.5e-4 at which GRU-PPO's optimiser steps its GRU) and without GRU-PPO's gradient clipping (max_grad_norm 0.5;
    # ais_max_grad_norm is None). The first of the two: the shipped entry with ais_learning_rate equal to its PPO
    # learning_rate, nothing else changed: is the loss to GRU-PPO the GRU's faster steps? Rule, fixed before the jobs
    # ran: ais_ppo.yml's Humanoid entry takes ais_learning_rate 3.5e-4 if this row's median final return (300k, seeds
    # 0-2) is above the shipped entry's (582) and it is ahead of it on at least two of the three seeds. Outcome: not
    # adopted (560 / 576 on seeds 0-1 decided it: both below 582, so the median cannot pass it; seed 2 was stopped).
    "ais_ppo_matched_lr": ("ais_ppo", {"Humanoid-v5": ["ais_learning_rate:0.00035"]}),
    # Walker2d-v5 probe: AISPPO (the MuJoCo default: 2048-step rollouts, PPO on 4 minibatches x 12 epochs) lags tuned
    # PPO for most of the 300k steps (its curve stays near 260 for 100k steps; PPO's rises from the start) and draws
    # level only at the end (989 vs 967). Tuned PPO's Walker2d entry updates on 512-step rollouts in minibatches of 32
    # for 20 epochs, 27 times as many PPO steps per environment step; on Hopper taking those values (with the AIS on
    # its own 512-step minibatches) was what made AISPPO stand. The shipped entry with tuned PPO's Walker2d rollout,
    # minibatch, epoch and optimiser values, nothing else changed (the nets stay the shipped ones). Rule, fixed before
    # the jobs ran: ais_ppo.yml's Walker2d entry takes them if this row's median final return (300k, seeds 0-2) is
    # above the shipped entry's (989) and it is ahead on at least two of three seeds (1127 / 581 / 989). Outcome: not
    # adopted (578 / 832 on seeds 0-1 decided it: two of three below 989; seed 2 not run).
    # (From the MuJoCo default explicitly: Walker2d's own entry is the second probe's since that passed its rule.)
    "ais_ppo_tuned_rollout": ("ais_ppo", {"Walker2d-v5": [*_AIS_MUJOCO_DEFAULT, *_PPO_ROLLOUT["Walker2d-v5"]]}),
    # Second Walker2d-v5 probe, after the first rose earlier but ended lower (seed 0: 578 vs 1127): the shipped
    # entry's curve sits near 260 (the walker falls after ~200 steps) for its first 100k steps, tuned PPO's does not.
    # Tuned PPO's Walker2d entry keeps SB3's initial log-std 0 (action std 1); the shipped entry starts at -2 (std
    # 0.14). Is it too little exploration early? The shipped entry with initial log-std 0, nothing else changed. Rule,
    # fixed before the jobs ran: as for the first probe (the Walker2d entry takes it if the median final return, 300k,
    # seeds 0-2, is above 989 and it is ahead on at least two of three seeds). Outcome: adopted (ADOPTED_PROBES).
    "ais_ppo_log_std_0": (
        "ais_ppo",
        {"Walker2d-v5": [f"policy_kwargs:dict({_PPO_NET.replace('log_std_init=-2', 'log_std_init=0.0')})"]},
    ),
    # The POPGym selection study (issue "Memory tasks"): the shared POPGym entry of ais_ppo.yml with one value changed.
    "popgym_ais_and_features": (
        "ais_ppo",
        [f"policy_kwargs:dict({_POPGYM_NET}, actor_critic_input='ais_and_features')"],
    ),
    "popgym_lambda_07": ("ais_ppo", ["ais_lambda:0.7"]),
    # Also a probe of the memory study (RESULTS.md, "POPGym probes"): on BattleshipEasy both GRU methods trail
    # frame-stacked PPO by far (MMER -0.68 / -0.78 against -0.43 with 4 frames); their curves start lower (-1.2, the
    # deterministic policy repeating shots) and are still rising at 500k. Every Battleship episode runs its full 64
    # steps, so the shipped sequences of 32 cut each one in two for backpropagation through time. Rule, fixed before
    # the jobs ran: ais_ppo.yml's Battleship entry takes sequence_length 64 if this row's median MMER (500k, seeds 0-2)
    # is above the shipped entry's (-0.68) and it is ahead of it on at least two of the three seeds. Outcome: not
    # adopted (-0.75 / -0.84 on seeds 0-1 decided it: both below -0.68, so the median cannot pass it; seed 2 not run).
    "popgym_sequence_64": ("ais_ppo", ["sequence_length:64"]),
    # Probe (RESULTS.md, "POPGym probes"): GRU-PPO beats AISPPO on CountRecallEasy (and is ahead on AutoencodeEasy);
    # with PPO's gradients reaching the GRU as well as the AIS loss (GRU-PPO plus the AIS loss), is the AIS loss or the
    # detached GRU the difference?
    # Also the selection study's second round, against the entry it chose (`popgym_lambda_07`, the shipped entry): its
    # rule (report.py SELECTION_ROUNDS) was fixed before these 200k jobs ran. Then at 500k on the other four POPGym tasks
    # as well: what the setting does across the suite, with no rule to adopt anything.
    "popgym_undetached": ("ais_ppo", [f"policy_kwargs:dict({_POPGYM_NET}, detach_ais=False)"]),
    # Probe of the one above: on NoisyPositionOnlyPendulumEasy its seed 0 reached ~0.80 and fell to ~0.25 at 330k
    # (final 0.28; the detached entry's three seeds end at 0.75-0.84). With detach_ais=False, PPO's gradients into the
    # GRU are stepped by the AIS optimiser (learning rate 1e-3) and that one is not clipped (ais_max_grad_norm None),
    # where GRU-PPO's GRU is clipped at 0.5. The same setting with the AIS optimiser clipped at 0.5 as well, nothing
    # else changed, seeds 0-2: a question about the collapse, no rule to adopt anything. Then on CountRecallEasy (seeds
    # 0-2) and RepeatPreviousEasy (seeds 0-2), where the unclipped setting gained: does the clip keep the gain?
    "popgym_undetached_clipped": (
        "ais_ppo",
        [f"policy_kwargs:dict({_POPGYM_NET}, detach_ais=False)", "ais_max_grad_norm:0.5"],
    ),
    # Probe (RESULTS.md, "POPGym probes"): on CountRecallEasy RecurrentPPO (MMER -0.38) is ahead of GRU-PPO (-0.47) and
    # AISPPO (-0.82). Its LSTM trains on whole rollout segments of up to n_steps=128 steps; the GRU methods cut
    # sequences at 32, and a CountRecallEasy episode is 51 steps. Is the cut what holds them back? GRU-PPO and AISPPO
    # (popgym_sequence_64) with sequences of 64, one change each, no rule to adopt anything (a description).
    "gru_ppo_sequence_64": ("gru_ppo", ["sequence_length:64"]),
    # Then, as popgym_sequence_64 lifted the detached entry on CountRecallEasy: does the longer cut add to what
    # detach_ais=False gives there? popgym_undetached with sequences of 64 (one change against it; a description).
    "popgym_undetached_sequence_64": (
        "ais_ppo",
        [f"policy_kwargs:dict({_POPGYM_NET}, detach_ais=False)", "sequence_length:64"],
    ),
    **{name: ("ais_ppo_paper", overrides) for name, overrides in FACTORS.items()},
    **{name: (name, []) for name in CONFIG},
}


# The factor-study variant that ais_ppo.yml's entry ships, per MuJoCo env (tests check that the two are the same
# configuration): its jobs in results/factors_300k are the shipped defaults' results.
SHIPPED_VARIANTS = {"HalfCheetah-v5": "combo_norm_net", "Hopper-v5": "combo_norm_net_rollout_features"}
# The probe that ais_ppo.yml's entry ships since it passed its rule, per env (a test checks that the two are the same
# configuration): its jobs in results/learning_300k are the shipped entry's results. The ais_ppo jobs that ran on the
# MuJoCo default before are kept as `ais_ppo_mujoco_default`.
ADOPTED_PROBES = {
    "Swimmer-v5": "ais_ppo_tuned_ppo_settings",
    "Walker2d-v5": "ais_ppo_log_std_0",
    "Humanoid-v5": "ais_ppo_state_target",
}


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
            if row.name in VARIANTS or frame_stack_size(row.name) is not None:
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


def _algorithm_argument(algo: str) -> str:
    try:
        variant(algo)
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None
    return algo


def overrides_for(algo: str, env: str) -> tuple[str, list[str]]:
    """The rl-zoo algorithm and the ``-params`` overrides of a benchmark algorithm on an env."""
    zoo_algo, overrides = variant(algo)
    if isinstance(overrides, dict):
        if env not in overrides:
            raise ValueError(f"variant {algo!r} has no overrides for {env} (only {sorted(overrides)})")
        overrides = overrides[env]
    if any(o.startswith("policy_kwargs.") for o in overrides):
        overrides = expand_policy_kwargs_overrides(list(overrides), config_entry(zoo_algo, env).get("policy_kwargs"))
    return zoo_algo, list(overrides)


def config_entry(zoo_algo: str, env: str) -> dict:
    """The entry rl-zoo uses for ``env`` in the config file of ``zoo_algo`` (POPGym ids: the shared entry)."""
    from sb3_ais.zoo import with_memory_entry

    entries = yaml.safe_load(CONFIG[zoo_algo].read_text())
    if env.startswith("popgym-"):
        import popgym  # noqa: F401  (registers the ids)

        entries = with_memory_entry(entries, env)
    return entries.get(env, entries.get("default", {}))


def result_path(algo: str, env: str, seed: int, results: Path = RESULTS) -> Path:
    return results / f"{algo}__{env}__{seed}.json"


def run_job(algo: str, env: str, seed: int, budget: int, eval_freq: int, eval_episodes: int, results: Path) -> str:
    """Train one (algo, env, seed) job with rl-zoo and write its evaluation curve as JSON."""
    out = result_path(algo, env, seed, results)
    zoo_algo, overrides = overrides_for(algo, env)
    with tempfile.TemporaryDirectory(prefix=f"{algo}_{env}_{seed}_") as log_folder:
        command = [
            sys.executable, "-m", "sb3_ais.zoo", "train", "--algo", ZOO_NAMES.get(zoo_algo, zoo_algo), "--env", env,
            "-n", str(budget),
            "--seed", str(seed), "--eval-freq", str(eval_freq), "--eval-episodes", str(eval_episodes),
            "--n-eval-envs", "1", "--num-threads", "1", "--device", "cpu", "-f", log_folder,
            "--conf-file", str(CONFIG[zoo_algo].relative_to(ROOT)), "--verbose", "0",
        ]  # fmt: skip
        if overrides:
            command += ["-params", *overrides]
        start = time.time()
        # Run from the repository root (the one this script is in), so that its sb3_ais is the code that runs.
        completed = subprocess.run(command, capture_output=True, text=True, cwd=ROOT)
        wall = time.time() - start
        if completed.returncode != 0:
            (results / f"{out.stem}.log").write_text(completed.stdout + completed.stderr)
            return f"FAILED {out.name} (see {out.stem}.log)"
        evaluations = next(Path(log_folder).rglob("evaluations.npz"))
        data = np.load(evaluations)
    record = {
        "algo": algo,
        "zoo_algo": ZOO_NAMES.get(zoo_algo, zoo_algo),
        "overrides": overrides,
        "env": env,
        "seed": seed,
        "budget": budget,
        "eval_freq": eval_freq,
        "eval_episodes": eval_episodes,
        "timesteps": data["timesteps"].tolist(),
        "returns": data["results"].tolist(),
        "episode_lengths": data["ep_lengths"].tolist(),
        # Training and evaluation together, as a user waits for them (report.py's steps/s is budget / wall_seconds).
        "wall_seconds": wall,
        "commit": _commit(),
        # The same job's wall time differs between days by up to 3.5x (docs/findings.md); the host is part of the result.
        "machine": machine_description(),
        # As a reader runs it from the repository root (the job ran the same from a snapshot of `commit`).
        "command": "python " + shlex.join(command[1:]).replace(log_folder, "<tmp>"),
    }
    out.write_text(json.dumps(record))
    return f"done {out.name} in {wall:.0f}s, final mean return {np.mean(data['results'][-1]):.1f}"


def machine_description() -> dict[str, object]:
    """
    Where and with what a job ran, so that wall times from different days can be told apart.

    :return: date (UTC), the CPU as /proc/cpuinfo names it, logical CPUs, Python and the versions of the libraries
        whose code the job's time is spent in
    """
    cpu = platform.processor() or platform.machine()
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.exists():
        fields = dict(line.split(":", 1) for line in cpuinfo.read_text().splitlines() if ":" in line)
        fields = {key.strip(): value.strip() for key, value in fields.items()}
        cpu = f"{fields.get('model name', cpu)} (family {fields.get('cpu family', '?')}, model {fields.get('model', '?')})"
    packages = ("torch", "stable_baselines3", "sb3_contrib", "rl_zoo3", "gymnasium", "numpy", "popgym")
    versions = {}
    for package in packages:
        try:
            versions[package] = importlib.metadata.version(package)
        except importlib.metadata.PackageNotFoundError:
            versions[package] = None
    return {
        "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d"),
        "cpu": cpu,
        "logical_cpus": os.cpu_count(),
        "python": platform.python_version(),
        "versions": versions,
    }


def _commit() -> str:
    """The git commit of the code that ran (the benchmark may run from a snapshot worktree)."""
    result = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=HERE, capture_output=True, text=True)
    return result.stdout.strip() or "unknown"


def build_parser() -> argparse.ArgumentParser:
    """The command line (also read by the test that checks the Makefile's jobs against the committed results)."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument(
        "--algos",
        nargs="+",
        type=_algorithm_argument,
        default=["ppo", "ppo_lstm", "gru_ppo", "ais_ppo"],
        help=f"names of VARIANTS, or {FRAME_STACK_PREFIX}<k> (PPO with the last k observations stacked)",
    )
    parser.add_argument("--envs", nargs="+", default=["Hopper-v5", "HalfCheetah-v5", "CartPoleNoVel-v1", "PendulumNoVel-v1"])
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    parser.add_argument("--budget", type=int, default=300_000, help="environment steps per job (same for all)")
    parser.add_argument("--eval-freq", type=int, default=10_000)
    parser.add_argument("--eval-episodes", type=int, default=10)
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="parallel processes (default: one per CPU core)")
    parser.add_argument("--results", type=Path, default=RESULTS)
    parser.add_argument(
        "--study",
        help="run a study declared in benchmarks/studies/<STUDY>.yml (its rows, tasks, seeds, budgets, evaluation and "
        "folder; --algos/--envs/--seeds then only narrow it down)",
    )
    parser.add_argument("--shard", type=_shard, default=(1, 1), help="K/N: run every N-th job of the study from the K-th")
    return parser


def _shard(value: str) -> tuple[int, int]:
    try:
        k, n = (int(part) for part in value.split("/"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"--shard takes K/N (e.g. 2/4), got {value!r}") from None
    if not 1 <= k <= n:
        raise argparse.ArgumentTypeError(f"--shard K/N needs 1 <= K <= N, got {value!r}")
    return k, n


def study_todo(args: argparse.Namespace, given: set[str]) -> list[tuple[str, str, int, int, int, int, Path]]:
    """
    The unfinished jobs of ``--study``, as ``(algo, env, seed, budget, eval_freq, eval_episodes, results)``, narrowed
    by whichever of --algos/--envs/--seeds were given, then sharded.
    """
    studies = load_studies()
    if args.study not in studies:
        raise SystemExit(f"--study {args.study!r}: no benchmarks/studies/{args.study}.yml (declared: {', '.join(studies)})")
    study = studies[args.study]
    jobs = [
        (
            row.name,
            task.env,
            seed,
            task.budget,
            task.eval_freq,
            task.eval_episodes,
            row.results_folder(task.env, study.results),
        )
        for row, task, seed in study.jobs()
        if ("algos" not in given or row.name in args.algos)
        and ("envs" not in given or task.env in args.envs)
        and ("seeds" not in given or seed in args.seeds)
    ]
    k, n = args.shard
    return [job for i, job in enumerate(jobs) if i % n == k - 1 and not result_path(job[0], job[1], job[2], job[6]).exists()]


def main() -> None:
    parser = build_parser()
    args = parser.parse_args()
    if args.budget <= 0 or args.eval_freq <= 0 or args.eval_freq > args.budget:
        parser.error("need 0 < --eval-freq <= --budget")
    if args.jobs < 1:
        parser.error(f"--jobs must be at least 1, got {args.jobs}")

    if args.study:
        given = {name for name in ("algos", "envs", "seeds") if f"--{name}" in sys.argv}
        todo = study_todo(args, given)
    else:
        # Seeds outermost: a study stopped early still has complete (algo x env) sets for the first seeds.
        todo = [
            (algo, env, seed, args.budget, args.eval_freq, args.eval_episodes, args.results)
            for seed, env, algo in itertools.product(args.seeds, args.envs, args.algos)
            if not result_path(algo, env, seed, args.results).exists()
        ]
    for *_, results in todo:
        results.mkdir(parents=True, exist_ok=True)
    print(f"{len(todo)} jobs to run ({args.jobs} in parallel); finished jobs are skipped", flush=True)
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        futures = [pool.submit(run_job, *job) for job in todo]
        for future in as_completed(futures):
            print(future.result(), flush=True)


if __name__ == "__main__":
    main()
