# The learning study at 300k steps on Hopper-v5 and HalfCheetah-v5 (RESULTS.md, main table): the 100k study's MuJoCo
# rows at three times the budget. Its PPO, RecurrentPPO and AISPPO (paper's configuration) jobs are also rows of the
# six-task study (mujoco_300k), which shares its folder.
kind: study
title: Learning study (300k steps, Hopper-v5 and HalfCheetah-v5)
description: >
  PPO, RecurrentPPO and the GRU methods in the paper's configuration on Hopper-v5 and HalfCheetah-v5 at 300k steps,
  seeds 0-2, 5 evaluation episodes every 10k steps.
results: benchmarks/results/learning_300k
seeds: [0, 1, 2]
budget: 300000
eval_freq: 10000
eval_episodes: 5
tasks:
  Hopper-v5:
  HalfCheetah-v5:
report:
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
  gru_ppo_paper:
    config: gru_ppo_paper
    label: GRU-PPO (paper's configuration)
    colour: navajowhite
  ais_ppo_paper:
    config: ais_ppo_paper
    label: AISPPO (paper's configuration)
    colour: lightcoral
outcome: >
  Finished: every row on both tasks, seeds 0-2.
