# The memory default of AISPPO, fifth selection round (issue "AISPPO on memory tasks"): the combination that round 4's
# rule calls for once rounds 3 and 4 had each adopted their candidate. Written before any of its jobs ran.
title: AISPPO memory default, selection round 5 (the two adopted changes together; seeds 0-1)
kind: selection
description: >
  Round 3 adopted PPO's gradients into the GRU with the AIS at PPO's rate (memory_undetached_ais_lr, POPGym score
  0.209), round 4 standardised reward targets (memory_reward_standardized, 0.203). By round 4's rule their combination
  runs on the same tasks and seeds and becomes the memory default if its score is at least 0.03 above the better of the
  two (round 3's, 0.209), under the same guard: the memory entry on the NoVel tasks, against the shipped memory entry.
results: benchmarks/results/memory_selection_5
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
      default: benchmarks/results/memory_selection_3
      popgym-RepeatPreviousEasy-v0: benchmarks/results/memory_500k
      popgym-CountRecallEasy-v0: benchmarks/results/memory_500k
      popgym-AutoencodeEasy-v0: benchmarks/results/memory_500k
      popgym-PositionOnlyCartPoleEasy-v0: benchmarks/results/memory_500k
      popgym-NoisyPositionOnlyPendulumEasy-v0: benchmarks/results/memory_500k
      popgym-BattleshipEasy-v0: benchmarks/results/memory_500k
  memory_undetached_ais_lr:
    config: ais_ppo
    overrides: ["policy_kwargs.detach_ais:False", "ais_learning_rate:0.0003"]
    label: AISPPO, PPO's gradients into the GRU, AIS rate 3e-4 (round 3)
    results_from:
      default: benchmarks/results/memory_selection
      CartPoleNoVel-v1: benchmarks/results/memory_selection_3
      PendulumNoVel-v1: benchmarks/results/memory_selection_3
  memory_reward_standardized:
    config: ais_ppo
    overrides: ["ais_standardize_rewards:True"]
    label: AISPPO, standardised reward targets (round 4)
    results_from:
      default: benchmarks/results/memory_selection_4
  memory_undetached_standardized:
    config: ais_ppo
    overrides: ["policy_kwargs.detach_ais:False", "ais_learning_rate:0.0003", "ais_standardize_rewards:True"]
    label: AISPPO, both changes
rule: >
  Round 4's combination clause: the combination becomes the memory default if its POPGym score (the mean over the six
  POPGym tasks of the per-task median MMER over seeds 0-1) is at least 0.03 above round 3's candidate's (0.209) and, on each NoVel task
  trained with the memory entry, its median final return is not below the shipped memory entry's by more than a tenth
  of the task's range (CartPoleNoVel 50, PendulumNoVel 150); else round 3's candidate is the memory default.
rule_check:
  function: memory_default_choice
  shipped: memory_undetached_ais_lr
  guard_reference: ais_ppo
  factors: [memory_undetached_standardized]
  margin: 0.03
  novel_tolerance: {CartPoleNoVel-v1: 50, PendulumNoVel-v1: 150}
  seeds: [0, 1]
report:
  # Its jobs recorded no training episodes and its rule was read on the best deterministic evaluation: the former MMER.
  mmer: former
outcome: >
  memory_undetached_standardized is adopted and is AISPPO's memory default (ais_ppo.yml's popgym and popgym_box_actions
  entries since): POPGym score 0.254 against round 3's candidate's 0.209 (+0.045, margin 0.03). Per task, median MMER
  over seeds 0-1 (round 3's in brackets): CountRecallEasy -0.30 (-0.49), AutoencodeEasy -0.42 (-0.44), BattleshipEasy
  -0.68 (-0.73), NoisyPositionOnlyPendulumEasy 0.93 (0.91), PositionOnlyCartPoleEasy and RepeatPreviousEasy 1.00
  (1.00). Guard, the memory entry on the NoVel tasks: median finals 500 (CartPoleNoVel-v1, shipped 405) and -430
  (PendulumNoVel-v1, shipped -857). Selection seeds and tasks: the test table (memory_test) is what the claims use.
