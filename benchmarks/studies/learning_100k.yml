# The learning study at 100k steps (issue "Benchmarks"; RESULTS.md, main table): the rl-zoo NoVel memory tasks and
# two MuJoCo tasks, with the variants that were run beside it (the paper's IPM ablation, VecNormalize, the gradient
# path, constant schedules). On MuJoCo the GRU methods ran in the paper's configuration (*_paper.yml); the shipped
# MuJoCo defaults' runs are the factor study's (factors_300k). The memory study (memory_500k) runs its frame-stacked
# PPO rows on the NoVel tasks into the same folder.
kind: study
title: Learning study (100k steps)
description: >
  PPO, RecurrentPPO, GRU-PPO and AISPPO on the rl-zoo NoVel tasks (CartPole and Pendulum without velocities) and, in
  the paper's configuration, on Hopper-v5 and HalfCheetah-v5, at 100k steps, seeds 0-2, 5 evaluation episodes every
  10k steps; beside them one change at a time: the IPM (MMD kernels, KL), VecNormalize on and off, PPO's gradients into
  the GRU, constant learning rate and clip range.
results: benchmarks/results/learning
seeds: [0, 1, 2]
budget: 100000
eval_freq: 10000
eval_episodes: 5
tasks:
  CartPoleNoVel-v1:
  PendulumNoVel-v1:
  Hopper-v5:
  HalfCheetah-v5:
report:
  # Read by the report's main table (with learning_300k and mujoco_300k), not a section of its own.
  section: learning
rows:
  ppo:
    config: ppo
    label: PPO (MLP)
    colour: tab:gray
  ppo_lstm:
    config: ppo_lstm
    label: RecurrentPPO (LSTM)
    colour: tab:blue
  gru_ppo:
    config: gru_ppo
    label: GRU-PPO
    colour: tab:orange
    tasks: [CartPoleNoVel-v1, PendulumNoVel-v1]
  ais_ppo:
    config: ais_ppo
    label: AISPPO (shipped defaults)
    colour: tab:red
    tasks: [CartPoleNoVel-v1, PendulumNoVel-v1]
  gru_ppo_paper:
    config: gru_ppo_paper
    label: GRU-PPO (paper's configuration)
    colour: navajowhite
    tasks: [Hopper-v5, HalfCheetah-v5]
  ais_ppo_paper:
    config: ais_ppo_paper
    label: AISPPO (paper's configuration)
    colour: lightcoral
    tasks: [Hopper-v5, HalfCheetah-v5]
  # The paper's IPM ablation (MMD kernels with a fixed bandwidth of 1 at the time; MMD vs KL), on Hopper.
  ais_ppo_mmd_gaussian:
    config: ais_ppo_mmd_gaussian
    label: AISPPO (MMD Gaussian)
    colour: tab:green
    tasks: [Hopper-v5]
  ais_ppo_mmd_laplace:
    config: ais_ppo_mmd_laplace
    label: AISPPO (MMD Laplace)
    colour: tab:purple
    tasks: [Hopper-v5]
  ais_ppo_kl_gaussian:
    config: ais_ppo_kl_gaussian
    label: AISPPO (KL, Gaussian)
    colour: tab:brown
    tasks: [Hopper-v5]
  # PPO's gradients reach the GRU too (AIS loss kept), with the policy_kwargs of the memory-task entries of the time.
  ais_ppo_undetached:
    config: ais_ppo_undetached
    label: AISPPO (PPO gradients into the GRU)
    colour: tab:pink
    tasks: [CartPoleNoVel-v1]
  # Constant learning rate and clip range instead of the memory-task entries' lin_ schedules (the same for both GRU
  # methods; one seed).
  ais_ppo_constant_lr:
    config: ais_ppo_constant_lr
    label: AISPPO (constant lr, clip)
    colour: tab:olive
    tasks: [CartPoleNoVel-v1]
    seeds: [0]
  gru_ppo_constant_lr:
    config: gru_ppo_constant_lr
    label: GRU-PPO (constant lr, clip)
    colour: tab:cyan
    tasks: [CartPoleNoVel-v1]
    seeds: [0]
  # Without VecNormalize (the memory-task entries normalise observations and rewards, but ais_ppo's CartPoleNoVel).
  ais_ppo_no_normalize:
    config: ais_ppo_no_normalize
    label: AISPPO (no VecNormalize)
    colour: darkred
    tasks: [PendulumNoVel-v1]
  gru_ppo_no_normalize:
    config: gru_ppo_no_normalize
    label: GRU-PPO (no VecNormalize)
    colour: darkorange
    tasks: [PendulumNoVel-v1]
  # With VecNormalize: on MuJoCo (as rl-zoo's tuned PPO has; the paper's table does not) and on CartPoleNoVel.
  ais_ppo_normalize:
    config: ais_ppo_normalize
    label: AISPPO (VecNormalize)
    colour: darkred
    tasks: [HalfCheetah-v5, CartPoleNoVel-v1]
  gru_ppo_normalize:
    config: gru_ppo_normalize
    label: GRU-PPO (VecNormalize)
    colour: darkorange
    tasks: [HalfCheetah-v5, CartPoleNoVel-v1]
outcome: >
  Finished: every row on its tasks and seeds.
