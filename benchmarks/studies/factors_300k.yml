# The factor study on MuJoCo (issue "AISPPO learns MuJoCo at least as well as tuned PPO"): the paper's configuration
# (ais_ppo_paper.yml) with one thing changed per variant, then combinations (learning.py FACTORS). At 300k only the
# combinations that ais_ppo.yml ships were run (one-factor rows at 300k were not run for compute); their jobs are
# AISPPO's HalfCheetah and Hopper rows of the six-task study (mujoco_300k, `jobs_of`). The training-path fixes are
# measured one at a time at 100k in ablations_100k.
kind: study
title: "Factor study: what limits AISPPO on MuJoCo (300k steps)"
description: >
  Final return per seed in brackets (seed 0 first). Same evaluation as above (5 episodes every 10k steps). The rows run
  here are the configurations the shipped defaults come from; one-factor rows at 300k were not run for compute (a job
  took 19-31 min per core on this day's machine). The only one-factor evidence at 300k is the one-seed pilot quoted in
  the issue that started this study (HalfCheetah-v5, seed 0, code before the fixes, evaluation every 50k): paper's
  configuration 1286; sequence-start states refreshed 1338; AIS unclipped 1444; both 1299; VecNormalize 3530; both +
  VecNormalize 1342; + tuned PPO's policy settings 4885 (seed 1: 5116; Hopper-v5 seed 0: 410). The training-path fixes
  are measured one at a time at 100k below. The reading is in the README.
results: benchmarks/results/factors_300k
seeds: [0, 1, 2]
budget: 300000
eval_freq: 10000
eval_episodes: 5
tasks:
  HalfCheetah-v5:
  Hopper-v5:
rows:
  ppo:
    config: ppo
    label: tuned PPO (MLP; reference, from the 300k study)
    results_from: {default: benchmarks/results/learning_300k}
  # The 300k study's ais_ppo_paper jobs, which ran at commit b45cb84, before the training-path fixes.
  ais_ppo_paper@b45cb84:
    config: ais_ppo_paper
    label: paper's configuration, code before the fixes (stored states, AIS clipped, PPO on sequences)
    results_from: {default: benchmarks/results/learning_300k}
    jobs_of: ais_ppo_paper
  # VecNormalize + tuned PPO's policy settings: ais_ppo.yml's HalfCheetah entry.
  combo_norm_net:
    config: combo_norm_net
    label: VecNormalize + tuned PPO's policy settings (log-std −2, 256-256 ReLU, no ortho init)
    tasks: [HalfCheetah-v5]
  # ... + tuned PPO's rollout values + (z_t, s_t) input: ais_ppo.yml's Hopper entry.
  combo_norm_net_rollout_features:
    config: combo_norm_net_rollout_features
    label: VecNormalize + PPO policy settings + PPO rollout values + (z_t, s_t) input
    tasks: [Hopper-v5]
outcome: >
  Finished: the two combinations ais_ppo.yml ships (HalfCheetah-v5, Hopper-v5) on seeds 0-2; their jobs are AISPPO's
  rows of the six-task study.
