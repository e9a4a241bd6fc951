# The memory study (RESULTS.md, "Memory tasks"; the README's POPGym table): POPGym at 500k steps and the two rl-zoo
# NoVel tasks at their 100k budget, every row with the same rollout settings (the shared POPGym entry of each config
# file). Its NoVel jobs are in the learning study's folder (the PPO, RecurrentPPO and GRU rows are that study's jobs
# too). `make benchmark-memory` also writes the returns of policies that learn nothing (reference_policies.py).
kind: study
title: "Memory tasks: POPGym and the rl-zoo NoVel tasks"
description: >
  Every row runs with the same rollout, discount and optimiser values (the shared POPGym entry of each config file;
  the NoVel tasks from the 100k study above). POPGym: 500k steps, 10 evaluation episodes every 10k steps; discrete
  observations one-hot for every row, the previous action in Battleship's. MMER is POPGym's metric (Morad et al., ICLR
  2023): the maximum over evaluations of the mean episodic return, on POPGym's scale (returns in about [-1, 1]); here
  over deterministic evaluations, where POPGym's tables use training episodes at 10M steps. Steps/s and the time to the
  final return are per job, training and evaluation together, one job per core; two jobs ran at a time on two cores, so
  a job's time also depends on the job beside it, and on the day: the jobs run on 2026-12-16 and early on 12-17 took
  2.4-3.5x as long as the same jobs on other days (returns do not change: a rerun gives them to the last digit; `make
  benchmark-memory-rerun`, docs/findings.md). Read the seconds as rough; the rerun's one-day times are the comparison.
results: benchmarks/results/memory_500k
seeds: [0, 1, 2]
budget: 500000
eval_freq: 10000
eval_episodes: 10
tasks:
  popgym-RepeatPreviousEasy-v0:
  popgym-CountRecallEasy-v0:
  popgym-AutoencodeEasy-v0:
  popgym-PositionOnlyCartPoleEasy-v0:
  popgym-NoisyPositionOnlyPendulumEasy-v0:
  popgym-BattleshipEasy-v0:
  # rl-zoo's budgets and the learning study's evaluation and folder.
  CartPoleNoVel-v1: {budget: 100000, eval_episodes: 5, results: benchmarks/results/learning}
  PendulumNoVel-v1: {budget: 100000, eval_episodes: 5, results: benchmarks/results/learning}
report:
  # The report's memory section (MMER, POPGym's normalised mean, wins/ties/losses, the reference policies).
  section: memory
rows:
  ppo:
    config: ppo
    label: PPO (MLP)
    colour: tab:gray
  # Feed-forward PPO on the last k observations (rl-zoo's frame_stack): the memory baseline sb3-contrib's maintainers
  # suggest trying before a recurrent policy. Any ppo_frame_stack_<k> is a row (learning.py); add one here.
  ppo_frame_stack_4:
    config: ppo_frame_stack_4
    label: PPO, 4 frames
    colour: tab:olive
  ppo_frame_stack_16:
    config: ppo_frame_stack_16
    label: PPO, 16 frames
    colour: tab:green
  ppo_lstm:
    config: ppo_lstm
    label: RecurrentPPO (LSTM)
    colour: tab:blue
  gru_ppo:
    config: gru_ppo
    label: GRU-PPO
    colour: tab:orange
  ais_ppo:
    config: ais_ppo
    label: AISPPO (former entry, detached)
    colour: tab:red
outcome: >
  Finished: every row on the six POPGym tasks and the two NoVel tasks, seeds 0-2.
