# The memory default of AISPPO, third selection round (issue "AISPPO on memory tasks"): round one's POPGym leader
# judged with a guard that runs the shared memory entry itself on the NoVel tasks. Written before its NoVel jobs ran
# (its POPGym jobs are round one's, seed 0 of them seen when this was written).
title: AISPPO memory default, selection round 3 (the memory entry on the NoVel tasks; seeds 0-1)
kind: selection
description: >
  Rounds one and two guarded with CartPoleNoVel-v1's and PendulumNoVel-v1's own tuned entries, the change applied to
  them. On CartPoleNoVel every change lowered the tuned entry, the detached ones too (whole-episode sequences 178 / 324,
  λ 0.9 198 / 439, the latent target 118 / 500, against 500 / 500 on seeds 0 / 1): that guard measured how near its
  edge a tuned entry sits, not whether a memory default carries to memory tasks outside POPGym. The memory default is
  the shared entry (`popgym`, `popgym_box_actions`) a task without an entry of its own gets; this round's guard trains
  that entry, shipped and changed, on the two NoVel tasks (`python -m sb3_ais.zoo train --memory-entry`, rl-zoo's
  100k budgets). The candidate is round one's only row with a POPGym score on seed 0 above the shipped entry's:
  PPO's gradients into the GRU with the AIS at PPO's rate (memory_undetached_ais_lr, 0.225 against 0.135).
results: benchmarks/results/memory_selection_3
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
    results_from:
      popgym-RepeatPreviousEasy-v0: benchmarks/results/memory_500k
      popgym-CountRecallEasy-v0: benchmarks/results/memory_500k
      popgym-AutoencodeEasy-v0: benchmarks/results/memory_500k
      popgym-PositionOnlyCartPoleEasy-v0: benchmarks/results/memory_500k
      popgym-NoisyPositionOnlyPendulumEasy-v0: benchmarks/results/memory_500k
      popgym-BattleshipEasy-v0: benchmarks/results/memory_500k
  memory_undetached_ais_lr:
    config: ais_ppo
    overrides: ["policy_kwargs.detach_ais:False", "ais_learning_rate:0.0003"]
    label: AISPPO, PPO's gradients into the GRU, AIS rate 3e-4
    # Its POPGym jobs are round one's (the same entry and change, the same seeds).
    results_from:
      popgym-RepeatPreviousEasy-v0: benchmarks/results/memory_selection
      popgym-CountRecallEasy-v0: benchmarks/results/memory_selection
      popgym-AutoencodeEasy-v0: benchmarks/results/memory_selection
      popgym-PositionOnlyCartPoleEasy-v0: benchmarks/results/memory_selection
      popgym-NoisyPositionOnlyPendulumEasy-v0: benchmarks/results/memory_selection
      popgym-BattleshipEasy-v0: benchmarks/results/memory_selection
rule: >
  Round one's score and margins: a row's score is POPGym's normalised mean over the six POPGym tasks (the mean of its
  per-task median MMER over seeds 0-1); the candidate becomes the memory default if its score is at least 0.03 above
  the shipped entry's and, on each NoVel task trained with the memory entry, its median final return is not below the
  shipped memory entry's by more than a tenth of the task's range (CartPoleNoVel 50, PendulumNoVel 150). Otherwise the
  memory default stays the shipped entry.
rule_check:
  function: memory_default_choice
  shipped: ais_ppo
  factors: [memory_undetached_ais_lr]
  margin: 0.03
  novel_tolerance: {CartPoleNoVel-v1: 50, PendulumNoVel-v1: 150}
  seeds: [0, 1]
report:
  # Its jobs recorded no training episodes and its rule was read on the best deterministic evaluation: the former MMER.
  mmer: former
outcome: >
  memory_undetached_ais_lr is adopted: POPGym score 0.209 against the shipped entry's 0.144 (+0.065, margin 0.03);
  with the memory entry on the NoVel tasks its median finals are 437 (CartPoleNoVel-v1, shipped 405) and -676
  (PendulumNoVel-v1, shipped -857), inside the guard. Round 4 (memory_selection_4) decides whether it is the memory
  default alone or with standardised reward targets.
