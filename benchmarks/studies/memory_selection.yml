# The memory default of AISPPO (issue "AISPPO on memory tasks"), selection round: one factor at a time from the shipped
# POPGym entry, on the six POPGym tasks of the memory study and the two rl-zoo NoVel tasks, seeds 0-1. These tasks
# and seeds choose; the test study (memory_test) reports on others.
title: AISPPO memory default, selection (500k POPGym, 100k NoVel; seeds 0-1)
kind: selection
description: >
  Which changes to the shipped POPGym entry make AISPPO keep what the task needs? One factor at a time: whole-episode
  training sequences (sequence_length 'episode'), PPO's gradients into the GRU as well (detach_ais=False, with each
  optimiser stepping its own loss's gradient), the next AIS as P̂'s target instead of the next observation
  (ais_next_state_target 'latent', Polyak rate 0.005), the reward loss weighted up (λ 0.9 instead of the entry's 0.7;
  POPGym's next observations are mostly unpredictable noise, its rewards carry what the task needs), then the best
  combination.
results: benchmarks/results/memory_selection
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
  # rl-zoo's budgets and the learning study's evaluation (the shipped entry's jobs are that study's).
  CartPoleNoVel-v1: {budget: 100000, eval_episodes: 5}
  PendulumNoVel-v1: {budget: 100000, eval_episodes: 5}
rows:
  ais_ppo:
    config: ais_ppo
    label: AISPPO, former memory entry (detached; until selection round 5)
    # Its POPGym jobs (seeds 0-1) are the memory study's: rerun on a later commit they gave the same returns to the
    # last digit. On the NoVel tasks it runs again here: the learning study's NoVel jobs ran code from before this
    # release's fixes (docs/findings.md), and the factors' first NoVel jobs (CartPoleNoVel seed 0 ended at 11-270
    # for four of them against that study's 500) asked whether today's code retraces them.
    results_from:
      popgym-RepeatPreviousEasy-v0: benchmarks/results/memory_500k
      popgym-CountRecallEasy-v0: benchmarks/results/memory_500k
      popgym-AutoencodeEasy-v0: benchmarks/results/memory_500k
      popgym-PositionOnlyCartPoleEasy-v0: benchmarks/results/memory_500k
      popgym-NoisyPositionOnlyPendulumEasy-v0: benchmarks/results/memory_500k
      popgym-BattleshipEasy-v0: benchmarks/results/memory_500k
  memory_episode:
    config: ais_ppo
    overrides: ["sequence_length:'episode'"]
    label: AISPPO, whole-episode sequences
    # Stopped once the CartPoleNoVel guard had decided (no result of the rest could adopt it): the jobs that ran.
    tasks: [popgym-CountRecallEasy-v0, CartPoleNoVel-v1, PendulumNoVel-v1]
    seeds: {popgym-CountRecallEasy-v0: [0]}
  memory_undetached:
    config: ais_ppo
    overrides: ["policy_kwargs.detach_ais:False"]
    label: AISPPO, PPO's gradients into the GRU too
    # Stopped once the CartPoleNoVel guard had decided (no result of the rest could adopt it): the jobs that ran.
    tasks: [popgym-CountRecallEasy-v0, popgym-BattleshipEasy-v0, CartPoleNoVel-v1, PendulumNoVel-v1]
    seeds: {popgym-CountRecallEasy-v0: [0], popgym-BattleshipEasy-v0: [0]}
  memory_latent:
    config: ais_ppo
    overrides: ["ais_next_state_target:'latent'"]
    label: AISPPO, latent next-state target
    # Stopped once the CartPoleNoVel guard had decided (no result of the rest could adopt it): the jobs that ran.
    tasks: [popgym-CountRecallEasy-v0, CartPoleNoVel-v1, PendulumNoVel-v1]
    seeds: {popgym-CountRecallEasy-v0: [0]}
  memory_lambda_09:
    config: ais_ppo
    overrides: ["ais_lambda:0.9"]
    label: AISPPO, λ 0.9 (reward loss weighted up)
    # Stopped once the CartPoleNoVel guard had decided (no result of the rest could adopt it): the jobs that ran.
    tasks: [popgym-CountRecallEasy-v0, popgym-BattleshipEasy-v0, CartPoleNoVel-v1, PendulumNoVel-v1]
    seeds: {popgym-CountRecallEasy-v0: [0], popgym-BattleshipEasy-v0: [0]}
  # Added after the first two memory_undetached jobs (CountRecallEasy and BattleshipEasy seed 0: MMER -0.56 and
  # -0.73, against -0.45 and -0.63 for the same setting before 2dfb2a1, when the AIS optimiser stepped PPO's gradient
  # of the GRU at 1e-3): with each optimiser stepping its own gradient, the AIS's (1e-3) outweighs PPO's (3e-4) three
  # to one in every step of the GRU (Adam scales each to its rate). The same with the AIS at PPO's rate: 3e-4, the
  # POPGym entry's learning_rate (on the NoVel tasks, whose PPO rate is 1e-3, it is below PPO's).
  memory_undetached_ais_lr:
    config: ais_ppo
    overrides: ["policy_kwargs.detach_ais:False", "ais_learning_rate:0.0003"]
    label: AISPPO, PPO's gradients into the GRU, AIS rate 3e-4
rule: >
  A row's score is POPGym's normalised mean over the six POPGym tasks: the mean of its
  per-task median MMER over seeds 0-1. A factor is adopted if its score is at least 0.03 above the shipped entry's and,
  on each NoVel task, its median final return is not below the shipped entry's by more than a tenth of the task's range
  (CartPoleNoVel 50 of 0 to 500, PendulumNoVel 150 of -1500 to 0). Adopted factors are then combined; the combination
  replaces the best adopted factor if its score is at least 0.03 above that factor's, under the same NoVel condition.
  With no factor adopted, the memory default stays the shipped entry.
rule_check:
  function: memory_default_choice
  shipped: ais_ppo
  factors: [memory_episode, memory_undetached, memory_latent, memory_lambda_09, memory_undetached_ais_lr]
  margin: 0.03
  novel_tolerance: {CartPoleNoVel-v1: 50, PendulumNoVel-v1: 150}
  seeds: [0, 1]
report:
  # Its jobs recorded no training episodes and its rule was read on the best deterministic evaluation: the former MMER.
  mmer: former
outcome: >
  No factor is adopted: every one fails the CartPoleNoVel-v1 guard (median finals over seeds 0-1: whole episodes 251,
  undetached 385, latent target 309, λ 0.9 319, undetached with the AIS at 3e-4 164, against the shipped entry's 500;
  the guard needs 450). The one complete factor row, undetached with the AIS at 3e-4, scores 0.209 on POPGym against
  the shipped entry's 0.144. The other factors' remaining jobs were not run once their guard had decided. Rounds 2-4
  (memory_selection_2, _3, _4) go on from here.
