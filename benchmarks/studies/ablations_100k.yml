# The IPM ablation rerun with this code (median kernel bandwidth, the default now) and the two training-path fixes
# undone one at a time, Hopper-v5, 100k steps, the paper's configuration, seeds 0-1.
kind: study
title: IPM and training-path ablation with this code (Hopper-v5, 100k steps, paper's configuration)
description: >
  The kernel rows of the ablation below used a fixed bandwidth of 1, nearly flat on raw MuJoCo observations; rerun here
  with the median-heuristic bandwidth (the default now), next to MMD energy, and with the two training-path fixes undone
  one at a time (stored sequence-start states; AIS gradients clipped at 0.5 as before).
results: benchmarks/results/ablations_100k
seeds: [0, 1]
budget: 100000
eval_freq: 10000
eval_episodes: 5
tasks:
  Hopper-v5:
rows:
  ais_ppo_paper:
    config: ais_ppo_paper
    label: MMD, energy distance (the paper's default)
  ais_ppo_mmd_gaussian:
    config: ais_ppo_mmd_gaussian
    label: MMD, Gaussian kernel, median-heuristic bandwidth
  ais_ppo_mmd_laplace:
    config: ais_ppo_mmd_laplace
    label: MMD, Laplace kernel, median-heuristic bandwidth
  paper_stored_states:
    config: paper_stored_states
    label: MMD energy, sequence-start states as stored in the rollout (instead of chained)
  paper_ais_clip:
    config: paper_ais_clip
    label: MMD energy, AIS gradients clipped at 0.5 (instead of not clipped)
outcome: >
  Finished: every row on seeds 0-1.
