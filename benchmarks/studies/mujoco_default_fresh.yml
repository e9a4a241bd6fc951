# What a user gets on a task without an entry (issue "MuJoCo claims that survive a sceptical reader"): the MuJoCo
# `default` entry is the HalfCheetah-v5 and Ant-v5 entry, so mujoco_fresh ran it there on seeds 3-5; on Swimmer-v5,
# Walker2d-v5 and Humanoid-v5 it ran on seeds 0-2 only (mujoco_probes_300k), the seeds whose probes replaced it by the
# tasks' own entries. Here it runs on seeds 3-5, which chose nothing. Declared on 2026-12-24 before any of its jobs ran.
title: The MuJoCo default entry on fresh seeds 3-5 (Swimmer, Walker2d, Humanoid; 300k)
kind: study
description: >
  AISPPO's MuJoCo `default` entry (VecNormalize, 256-256 ReLU heads, log-std -2, no orthogonal init, the paper's GRU
  and AIS) on the three tasks whose shipped entries differ from it, seeds 3-5, 300k steps, the fresh table's
  evaluation, read against the fresh table's tuned PPO and AISPPO's own entries on the same seeds.
results: benchmarks/results/mujoco_default_fresh_300k
seeds: [3, 4, 5]
budget: 300000
eval_freq: 10000
eval_episodes: 5
tasks:
  Walker2d-v5:
  Swimmer-v5:
  Humanoid-v5:
rows:
  ais_ppo_mujoco_default:
    config: ais_ppo_mujoco_default
    label: AISPPO, the MuJoCo default entry
  # Not run again: their jobs are mujoco_fresh's (the same seeds, budget and evaluation).
  ppo:
    config: ppo
    label: PPO (rl-zoo's tuned entries)
    results_from: {default: benchmarks/results/mujoco_fresh_300k}
  ais_ppo:
    config: ais_ppo
    label: AISPPO (shipped entries)
    results_from: {default: benchmarks/results/mujoco_fresh_300k}
report:
  curves: true
  readings:
    ours: ais_ppo_mujoco_default
    against: [ppo, ais_ppo]
    level_within: 0.1
    why: >
      Declared before any job ran, the fresh table's rule: on each task, once both rows have seeds 3-5, the default is
      ahead of (behind) a row if its median final return is more than 10% of that row's median above (below) it, and
      level otherwise. Against tuned PPO: what a user with a new task can expect; against AISPPO's own entry: what the
      task's entry (chosen on seeds 0-2) adds on seeds that chose nothing.
