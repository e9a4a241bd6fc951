# The memory default of AISPPO, fourth selection round (issue "AISPPO on memory tasks"): the AIS loss's reward term on
# a scale λ can weigh. Written before any of its jobs ran; round three's guard (the memory entry on the NoVel tasks).
title: AISPPO memory default, selection round 4 (standardised reward targets; seeds 0-1)
kind: selection
description: >
  Why the detached AIS forgets on CountRecallEasy: on POPGym the per-step rewards are ±1 / episode length, and after
  the zoo's reward normalisation their spread is 0.037 (CountRecallEasy, 20k steps of the shipped entry: reward loss
  0.0014 against transition loss 0.98, `python benchmarks/ais_loss_terms.py`). With λ 0.7 the reward term is then
  about 0.3% of the AIS loss, so the GRU learns what predicts the next observation (on recall tasks a random card)
  and not the count the reward depends on. The candidate standardises the reward head's targets with a running mean
  and standard deviation (`ais_standardize_rewards`): the paper's loss, the reward in units of its own spread.
results: benchmarks/results/memory_selection_4
seeds: [0, 1]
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
  CartPoleNoVel-v1: {budget: 100000, eval_episodes: 5, memory_entry: true}
  PendulumNoVel-v1: {budget: 100000, eval_episodes: 5, memory_entry: true}
rows:
  ais_ppo:
    config: ais_ppo
    label: AISPPO, former memory entry (detached; until selection round 5)
    # Its POPGym jobs are the memory study's; its NoVel jobs with the memory entry are round three's.
    results_from:
      default: benchmarks/results/memory_selection_3
      popgym-RepeatPreviousEasy-v0: benchmarks/results/memory_500k
      popgym-CountRecallEasy-v0: benchmarks/results/memory_500k
      popgym-AutoencodeEasy-v0: benchmarks/results/memory_500k
      popgym-PositionOnlyCartPoleEasy-v0: benchmarks/results/memory_500k
      popgym-NoisyPositionOnlyPendulumEasy-v0: benchmarks/results/memory_500k
      popgym-BattleshipEasy-v0: benchmarks/results/memory_500k
  memory_reward_standardized:
    config: ais_ppo
    overrides: ["ais_standardize_rewards:True"]
    label: AISPPO, standardised reward targets
rule: >
  Round three's rule: a row's score is POPGym's normalised mean over the six POPGym tasks (the mean of its per-task
  median MMER over seeds 0-1); the candidate is adopted if its score is at least 0.03 above the shipped entry's and,
  on each NoVel task trained with the memory entry, its median final return is not below the shipped memory entry's
  by more than a tenth of the task's range (CartPoleNoVel 50, PendulumNoVel 150). If this round's and round three's
  candidates are both adopted, their combination is run on the same tasks and seeds and becomes the memory default if
  its score is at least 0.03 above the better of the two under the same guard; else the better of the two is.
rule_check:
  function: memory_default_choice
  shipped: ais_ppo
  factors: [memory_reward_standardized]
  margin: 0.03
  novel_tolerance: {CartPoleNoVel-v1: 50, PendulumNoVel-v1: 150}
  seeds: [0, 1]
report:
  # Its jobs recorded no training episodes and its rule was read on the best deterministic evaluation: the former MMER.
  mmer: former
outcome: >
  memory_reward_standardized is adopted: POPGym score 0.203 against the shipped entry's 0.144 (CountRecallEasy -0.35
  against -0.83, AutoencodeEasy -0.44 against -0.49, BattleshipEasy -0.87 against -0.70); with the memory entry on the
  NoVel tasks, median finals 357 (CartPoleNoVel-v1: 1.5 inside the guard's 355, seeds 500 / 214) and -509
  (PendulumNoVel-v1, shipped -857). Round 3's candidate was adopted too (0.209, the better of the two), so by this
  rule their combination runs next (memory_selection_5).
