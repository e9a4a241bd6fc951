# RecurrentPPO on equal settings (issue "MuJoCo claims that survive a sceptical reader"): the six-task study's
# RecurrentPPO rows ran the paper's settings (no VecNormalize, [32] tanh heads, log-std 0) against AISPPO's shipped
# entries (VecNormalize, 256-256 ReLU heads, log-std -2 or 0, no orthogonal init). This study gives RecurrentPPO the
# shipped entries' preprocessing, rollout and policy settings (benchmarks/hyperparams/ppo_lstm_ais_settings.yml).
kind: study
title: RecurrentPPO on AISPPO's settings (MuJoCo, 300k)
description: >
  RecurrentPPO with one shared LSTM of 256 and the preprocessing, rollout, minibatch, discount, optimiser and
  actor-critic settings of AISPPO's shipped entries, on HalfCheetah-v5, Hopper-v5 and Walker2d-v5, seeds 0-2 (the
  seeds of the six-task table it is compared with), 300k steps, the six-task study's evaluation. Hopper-v5's entry
  also feeds (z_t, s_t) to AISPPO's heads, which sb3-contrib's RecurrentPPO cannot.
results: benchmarks/results/mujoco_recurrent_300k
outcome: >
  All 9 jobs ran (the last, Hopper-v5 seed 0, on 2026-12-24). By the declared reading, AISPPO (its entries chosen on
  these seeds) against RecurrentPPO on AISPPO's settings: ahead on HalfCheetah-v5 (4793 vs 3551, every seed) and
  Walker2d-v5 (1749 vs 1352; seed 0 the other way, 904 vs 1458); not separable on Hopper-v5 (every run of both stood
  still; RecurrentPPO's seed 0 fell at its last evaluation, 295). Against RecurrentPPO on the paper's settings ahead on
  all three (1028, 373, 318). The settings give RecurrentPPO 3.5x on HalfCheetah-v5 and 4.3x on Walker2d-v5. GRU-PPO
  on the same seeds (the same entries without the AIS loss) has 3931 and 2160: the LSTM row is level with it on
  HalfCheetah-v5 and below it on Walker2d-v5. The same row on fresh seeds 3-5: mujoco_recurrent_fresh.
seeds: [0, 1, 2]
budget: 300000
eval_freq: 10000
eval_episodes: 5
tasks:
  HalfCheetah-v5:
  Hopper-v5:
  Walker2d-v5:
rows:
  ppo_lstm_ais_settings:
    config: ppo_lstm_ais_settings
    label: RecurrentPPO, AISPPO's settings
  # The rows it is read against, their jobs those of the six-task study (mujoco_300k: the same seeds, budget and
  # evaluation), not run again: AISPPO's shipped entries (which these seeds chose) and RecurrentPPO on the paper's
  # settings.
  ais_ppo:
    config: ais_ppo
    label: AISPPO (shipped entries; seeds 0-2 chose them)
    results_from:
      HalfCheetah-v5: benchmarks/results/factors_300k
      Hopper-v5: benchmarks/results/factors_300k
      Walker2d-v5: benchmarks/results/learning_300k
    jobs_of:
      HalfCheetah-v5: combo_norm_net
      Hopper-v5: combo_norm_net_rollout_features
      Walker2d-v5: ais_ppo_log_std_0
  ppo_lstm:
    config: ppo_lstm
    label: RecurrentPPO, the paper's settings
    results_from: {default: benchmarks/results/learning_300k}
report:
  # Read by the band of the fresh MuJoCo table (mujoco_fresh's `readings`, declared before any of its tasks was
  # complete), added here on 2026-12-21 with 1 of this study's 9 jobs finished (HalfCheetah-v5 seed 0: 3666).
  readings:
    ours: ais_ppo
    against: [ppo_lstm_ais_settings, ppo_lstm]
    level_within: 0.1
    why: >
      The fresh MuJoCo table's rule (the README's RecurrentPPO claim reads it on seeds 3-5: mujoco_recurrent_fresh):
      on each task, once both rows have seeds 0-2, AISPPO is ahead of (behind) a row if its median final return is
      more than 10% of that row's median above (below) it, and level otherwise. AISPPO's row is a selection result on
      these seeds (they chose its entries), which favours it; RecurrentPPO's settings were not tuned on any seed.
  # Hopper-v5: AISPPO's three runs stood still (return ≈ 1000 in 1000 steps), as every tuned row did in the fresh
  # table. Declared on 2026-12-24 with 4 of the 9 jobs finished and none of Hopper-v5's RecurrentPPO jobs (the fresh
  # table's band): if RecurrentPPO stands still too, the task cannot separate the two rows.
  stand_still:
    Hopper-v5:
      episode_length: 1000
      returns: [950, 1050]
      why: the healthy reward of 1 a step, earned by not falling and not moving
  # No README line: these seeds chose AISPPO's entries, so the README's RecurrentPPO bullet is
  # mujoco_recurrent_fresh's (seeds 3-5, which chose nothing); this reading stays in RESULTS.md and findings.md.
