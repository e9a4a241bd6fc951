# RecurrentPPO on AISPPO's settings on the fresh seeds: mujoco_recurrent_300k read it on seeds 0-2, the seeds that
# chose AISPPO's entries (a selection result that favours AISPPO). Here the same RecurrentPPO row runs on seeds 3-5,
# which chose nothing and on which AISPPO's and GRU-PPO's shipped entries already ran (mujoco_fresh). Declared on
# 2026-12-24 before any of its jobs ran, with mujoco_recurrent_300k at 8 of its 9 jobs.
title: RecurrentPPO on AISPPO's settings, fresh seeds 3-5 (MuJoCo, 300k)
kind: study
description: >
  RecurrentPPO with one shared LSTM of 256 and the settings of AISPPO's shipped entries
  (benchmarks/hyperparams/ppo_lstm_ais_settings.yml, as in mujoco_recurrent_300k) on Hopper-v5, Walker2d-v5 and
  HalfCheetah-v5, seeds 3-5, 300k steps, the fresh table's evaluation, read against the fresh table's AISPPO and
  GRU-PPO runs on the same seeds. These seeds chose nothing.
outcome: >
  All 9 jobs ran (the last, HalfCheetah-v5 seeds 4 and 5, on 2026-12-24). By the declared reading, AISPPO against
  RecurrentPPO on AISPPO's settings: ahead on HalfCheetah-v5 (4791 vs 3794, every seed) and Walker2d-v5 (1835 vs 899,
  every seed); not separable on Hopper-v5 (every run of both stood still). The reading of seeds 0-2, which chose
  AISPPO's entries (mujoco_recurrent_300k), holds on seeds that chose nothing. GRU-PPO beside them: 3618 on
  HalfCheetah-v5, level with RecurrentPPO (so the lead there is the AIS loss's), and 2699 on Walker2d-v5, above both.
results: benchmarks/results/mujoco_recurrent_fresh_300k
seeds: [3, 4, 5]
budget: 300000
eval_freq: 10000
eval_episodes: 5
tasks:
  Hopper-v5:
  Walker2d-v5:
  HalfCheetah-v5:
rows:
  ppo_lstm_ais_settings:
    config: ppo_lstm_ais_settings
    label: RecurrentPPO, AISPPO's settings
  # Not run again: their jobs are mujoco_fresh's (the same seeds, budget and evaluation).
  ais_ppo:
    config: ais_ppo
    label: AISPPO (shipped entries)
    results_from: {default: benchmarks/results/mujoco_fresh_300k}
  gru_ppo:
    config: gru_ppo
    label: GRU-PPO (shipped entries, no AIS loss)
    results_from: {default: benchmarks/results/mujoco_fresh_300k}
report:
  curves: true
  readings:
    ours: ais_ppo
    against: [ppo_lstm_ais_settings]
    level_within: 0.1
    why: >
      Declared before any job ran, the rule of mujoco_recurrent_300k on seeds that chose nothing: on each task, once
      both rows have seeds 3-5, AISPPO is ahead of (behind) RecurrentPPO if its median final return is more than 10%
      of RecurrentPPO's median above (below) it, and level otherwise; a task where every run of both rows stood still
      cannot separate them. GRU-PPO is shown beside them (the same GRU and settings, no AIS loss): whether a lead is
      the AIS loss's or the GRU's over the LSTM.
  # The README's RecurrentPPO bullet: the reading on seeds that chose nothing (seeds 0-2's stays in RESULTS.md).
  readme_line:
    lead: "RecurrentPPO ([study](benchmarks/studies/mujoco_recurrent_fresh.yml))"
    labels:
      ais_ppo: AISPPO
      ppo_lstm_ais_settings: RecurrentPPO
  stand_still:
    Hopper-v5:
      episode_length: 1000
      returns: [950, 1050]
      why: the healthy reward of 1 a step, earned by not falling and not moving
