# The pilot before the POPGym selection (RESULTS.md, "POPGym pilot"): its jobs ran at commit e77f576, with the first
# POPGym entry.
kind: study
title: POPGym pilot (100k steps, seed 0, the shared POPGym entries)
description: >
  A check that the shared POPGym settings run and learn before the 500k study spends its compute; 10 evaluation
  episodes every 10k steps. Not a result: one seed, a fifth of the study's budget. The jobs ran at commit e77f576, with
  the first POPGym entry.
results: benchmarks/results/pilot_memory_100k
seeds: [0]
budget: 100000
eval_freq: 10000
eval_episodes: 10
tasks:
  popgym-RepeatPreviousEasy-v0:
  popgym-CountRecallEasy-v0:
rows:
  ppo:
    config: ppo
    label: PPO (MLP)
  ais_ppo:
    config: ais_ppo
    label: AISPPO (shipped defaults)
outcome: >
  Both rows ran to their budget (a check, not a result); the 500k memory study followed.
