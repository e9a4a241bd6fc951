# What chose the shared POPGym entry of ais_ppo.yml / gru_ppo.yml (issue "Memory tasks"; RESULTS.md, "POPGym
# selection"): AISPPO's entry against one change at a time, three tasks, two seeds, 200k steps. Its ais_ppo jobs ran
# at commit e351f44 (entry with λ 0.3, before the choice); from a later commit ais_ppo is the chosen entry (λ 0.7), so
# `git checkout e351f44 && make benchmark-memory-selection` reruns the study as it ran. Not the memory default
# selection of memory_selection.yml (500k, eight tasks), which came later.
kind: selection
title: POPGym selection (200k steps, AISPPO's shared POPGym entry against one change at a time)
description: >
  What chose `ais_ppo.yml`'s and `gru_ppo.yml`'s POPGym entry (GRU-PPO takes AISPPO's choice, so that the two differ
  by the AIS loss only): three of the six tasks (a discrete recall task, a discrete control task, a continuous noisy
  one), two seeds, 10 evaluation episodes every 10k steps. The `ais_ppo` jobs ran at commit e351f44 (`git checkout
  e351f44 && make benchmark-memory-selection` reruns the study as it ran); at later commits `ais_ppo` is the chosen
  entry. Round 2 puts the change the CountRecall probe pointed at (PPO's gradients into the GRU as well,
  `detach_ais=False`) against round 1's choice.
results: benchmarks/results/select_memory_200k
seeds: [0, 1]
budget: 200000
eval_freq: 10000
eval_episodes: 10
tasks:
  popgym-RepeatPreviousEasy-v0:
  popgym-PositionOnlyCartPoleEasy-v0:
  popgym-NoisyPositionOnlyPendulumEasy-v0:
report:
  # The rule as the report computes it: a row's score is the mean over tasks and seeds of the mean return of its last
  # `last` evaluations; in each round the best change replaces `against` if it beats it by more than `margin`.
  last: 5
  margin: 0.05
  rounds:
    - {against: ais_ppo, changes: [popgym_ais_and_features, popgym_lambda_07, popgym_sequence_64]}
    - {against: popgym_lambda_07, changes: [popgym_undetached]}
rows:
  ais_ppo:
    config: ais_ppo
    label: the POPGym entry before the selection (z_t input, λ 0.3, sequences of 32; `ais_ppo` at e351f44)
  popgym_ais_and_features:
    config: popgym_ais_and_features
    label: actor and critic read (z_t, s_t)
  popgym_lambda_07:
    config: popgym_lambda_07
    label: λ 0.7 (reward loss weighted more; round 1's choice, shipped from then until memory_selection_5's default)
  popgym_sequence_64:
    config: popgym_sequence_64
    label: sequences of 64
  # Round 2: PPO's gradients into the GRU as well (the CountRecall probe's change), against round 1's choice.
  popgym_undetached:
    config: popgym_undetached
    label: λ 0.7 and PPO's gradients into the GRU too (`detach_ais=False`; round 2)
rule: >
  A change replaces the entry's value only if its score (the mean over tasks and seeds of the mean return of the last
  5 evaluations) beats that of the entry as it was by more than 0.05; of several such changes the best one. Changes are
  not combined. Round 2 puts one more change against round 1's choice under the same rule, fixed before its jobs ran.
outcome: >
  Round 1: λ 0.7 (`popgym_lambda_07`, score 0.879 against 0.639), the shipped POPGym entry since (until selection
  round 5's memory default, memory_selection_5, replaced it, keeping λ 0.7). Round 2: kept (`popgym_undetached` is
  0.028 above it, within the margin).
