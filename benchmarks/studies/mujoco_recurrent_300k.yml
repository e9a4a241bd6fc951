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
