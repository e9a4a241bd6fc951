# The memory default of AISPPO, second selection round (issue "AISPPO on memory tasks"). Round one
# (memory_selection) adopted nothing: every factor failed the CartPoleNoVel-v1 guard. This round's candidates and rule
# were written before any of its jobs ran; the tasks and seeds are round one's, and they choose (memory_test reports).
title: AISPPO memory default, selection round 2 (500k POPGym, 100k NoVel; seeds 0-1)
kind: selection
description: >
  Round one's best POPGym rows let PPO's gradients into the GRU (memory_undetached_ais_lr: seed-0 POPGym score 0.225
  against the shipped entry's 0.135) but fell on CartPoleNoVel-v1 (finals 11 / 316 and 270 / 500 against 500 / 500).
  In those rows the value loss reaches the GRU as well as the policy loss. sb3-contrib's RecurrentPPO never lets it:
  its critic has an LSTM of its own (our RecurrentPPO rows) or, with shared_lstm, reads the actor's detached. This
  round lets only the policy loss's gradient into the GRU (detach_ais=False with detach_critic=True), alone and with
  the AIS at PPO's rate (round one's POPGym leader's other change).
results: benchmarks/results/memory_selection_2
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
  CartPoleNoVel-v1: {budget: 100000, eval_episodes: 5}
  PendulumNoVel-v1: {budget: 100000, eval_episodes: 5}
rows:
  ais_ppo:
    config: ais_ppo
    label: AISPPO, former memory entry (detached; until selection round 5)
    # Round one's jobs of the shipped entry: its POPGym rows are the memory study's, its NoVel rows were rerun there.
    results_from:
      default: benchmarks/results/memory_selection
      popgym-RepeatPreviousEasy-v0: benchmarks/results/memory_500k
      popgym-CountRecallEasy-v0: benchmarks/results/memory_500k
      popgym-AutoencodeEasy-v0: benchmarks/results/memory_500k
      popgym-PositionOnlyCartPoleEasy-v0: benchmarks/results/memory_500k
      popgym-NoisyPositionOnlyPendulumEasy-v0: benchmarks/results/memory_500k
      popgym-BattleshipEasy-v0: benchmarks/results/memory_500k
  memory_actor_gradient:
    config: ais_ppo
    overrides: ["policy_kwargs.detach_ais:False", "policy_kwargs.detach_critic:True"]
    label: AISPPO, the policy loss's gradients into the GRU
    # Its NoVel jobs failed the guard: by the rule its POPGym jobs were not run.
    tasks: [CartPoleNoVel-v1, PendulumNoVel-v1]
  memory_actor_gradient_ais_lr:
    config: ais_ppo
    overrides: ["policy_kwargs.detach_ais:False", "policy_kwargs.detach_critic:True", "ais_learning_rate:0.0003"]
    label: AISPPO, the policy loss's gradients into the GRU, AIS rate 3e-4
    tasks: [CartPoleNoVel-v1, PendulumNoVel-v1]
rule: >
  Round one's rule, unchanged: a row's score is POPGym's normalised mean over the six POPGym tasks (the mean of its
  per-task median MMER over seeds 0-1); a candidate is adopted if its score is at least 0.03 above the shipped entry's
  and, on each NoVel task, its median final return is not below the shipped entry's by more than a tenth of the task's
  range (CartPoleNoVel 50, PendulumNoVel 150). If both are adopted, the higher score is the memory default. The NoVel
  jobs run first; a candidate that fails their guard cannot be adopted, and its POPGym jobs are not run.
rule_check:
  function: memory_default_choice
  shipped: ais_ppo
  factors: [memory_actor_gradient, memory_actor_gradient_ais_lr]
  margin: 0.03
  novel_tolerance: {CartPoleNoVel-v1: 50, PendulumNoVel-v1: 150}
  seeds: [0, 1]
report:
  # Its jobs recorded no training episodes and its rule was read on the best deterministic evaluation: the former MMER.
  mmer: former
outcome: >
  Neither candidate is adopted. CartPoleNoVel-v1 finals (seed 0 / 1): the policy loss's gradient alone 118 / 161,
  with the AIS at 3e-4 175 / 500: medians 140 and 338 against the shipped entry's 500, outside the guard's 50
  (PendulumNoVel-v1: -258 / -1019 and -298 / -265 against -389 / -284). Keeping the value loss out of the GRU did not
  keep CartPoleNoVel's entry stable; by the rule their POPGym jobs were not run.
