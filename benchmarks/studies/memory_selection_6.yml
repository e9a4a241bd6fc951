# The memory default of AISPPO, sixth selection round (issue "AISPPO on memory tasks"): long memory. Written before any
# of its jobs ran, after the first job of the test table (AISPPO's memory default on RepeatPreviousMedium, seed 10,
# MMER -0.44) had been seen; see the description for why the round is asked on its own grounds.
title: AISPPO memory default, selection round 6 (whole-episode sequences on a long-memory task; seeds 0-1)
kind: selection
description: >
  The six selection tasks are Easy ones whose cues lie a few steps back, so rounds 1-5 could not measure what
  truncated BPTT costs when a cue lies further back than a training sequence (32 steps); the issue names it, and
  RecurrentPPO trains on whole rollout segments (128 steps here). Round 1 tried whole-episode sequences on the former,
  detached entry and rejected them by the NoVel own-entry guard that round 3 replaced; they were never tried under the
  memory-entry guard. This round adds a long-memory selection task that is no test task, RepeatFirstEasy (the cue is
  the first card of a 51-step episode), and tries `sequence_length="episode"` (sequences cut only at episode starts
  and rollout ends) on the memory default. If adopted, gru_ppo.yml's memory entry takes it too (the two rows differ by
  the AIS loss only), and the test table's AISPPO and GRU-PPO jobs run again on it. Declared after one test job had
  been seen (the memory default on RepeatPreviousMedium, seed 10: MMER -0.44): if this round adopts, that task will
  have been seen before the choice, and the test table says so.
results: benchmarks/results/memory_selection_6
seeds: [0, 1]
budget: 500000
eval_freq: 10000
eval_episodes: 10
tasks:
  popgym-RepeatFirstEasy-v0:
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
    label: AISPPO, memory default (since round 5)
    # On the tasks of rounds 1-5 its jobs are round 5's (the same configuration, as overrides of the former entry);
    # RepeatFirstEasy runs here.
    results_from:
      popgym-RepeatPreviousEasy-v0: benchmarks/results/memory_selection_5
      popgym-CountRecallEasy-v0: benchmarks/results/memory_selection_5
      popgym-AutoencodeEasy-v0: benchmarks/results/memory_selection_5
      popgym-PositionOnlyCartPoleEasy-v0: benchmarks/results/memory_selection_5
      popgym-NoisyPositionOnlyPendulumEasy-v0: benchmarks/results/memory_selection_5
      popgym-BattleshipEasy-v0: benchmarks/results/memory_selection_5
      CartPoleNoVel-v1: benchmarks/results/memory_selection_5
      PendulumNoVel-v1: benchmarks/results/memory_selection_5
    jobs_of:
      popgym-RepeatPreviousEasy-v0: memory_undetached_standardized
      popgym-CountRecallEasy-v0: memory_undetached_standardized
      popgym-AutoencodeEasy-v0: memory_undetached_standardized
      popgym-PositionOnlyCartPoleEasy-v0: memory_undetached_standardized
      popgym-NoisyPositionOnlyPendulumEasy-v0: memory_undetached_standardized
      popgym-BattleshipEasy-v0: memory_undetached_standardized
      CartPoleNoVel-v1: memory_undetached_standardized
      PendulumNoVel-v1: memory_undetached_standardized
  memory_default_episode:
    config: ais_ppo
    overrides: ["sequence_length:'episode'"]
    label: AISPPO, memory default with whole-episode sequences
    # The tasks whose jobs ran: the other three were stopped once the rule was decided (see the outcome).
    tasks: [popgym-RepeatFirstEasy-v0, popgym-CountRecallEasy-v0, popgym-AutoencodeEasy-v0, popgym-BattleshipEasy-v0,
            CartPoleNoVel-v1, PendulumNoVel-v1]
rule: >
  Rounds 1-5's score over this round's seven POPGym tasks (the mean of the per-task median MMER over seeds 0-1):
  memory_default_episode becomes the memory default if its score is at least 0.03 above the memory default's and, on
  each NoVel task trained with the memory entry, its median final return is not below the memory default's by more
  than a tenth of the task's range (CartPoleNoVel 50, PendulumNoVel 150); else the memory default stays.
rule_check:
  function: memory_default_choice
  shipped: ais_ppo
  factors: [memory_default_episode]
  margin: 0.03
  novel_tolerance: {CartPoleNoVel-v1: 50, PendulumNoVel-v1: 150}
  seeds: [0, 1]
report:
  # Its jobs recorded no training episodes and its rule was read on the best deterministic evaluation: the former MMER.
  mmer: former
outcome: >
  Not adopted; the memory default stays (chunked 32-step sequences). Decided after 14 of the 20 jobs by the rule's own
  arithmetic (the report's best case): with the six POPGym jobs it still lacked (RepeatPreviousEasy,
  PositionOnlyCartPoleEasy, NoisyPositionOnlyPendulumEasy, seeds 0-1) all at MMER 1.0, POPGym's maximum,
  memory_default_episode's score would be at most 0.352 against the memory default's 0.361 + 0.03, so those jobs were
  stopped (the two RepeatPreviousEasy ones two minutes in) and their cores went to the test table. Median MMER over
  seeds 0-1, the memory default's in brackets: RepeatFirstEasy 1.00 (1.00), AutoencodeEasy -0.42 (-0.42; both rows
  at random the whole run), CountRecallEasy -0.35 (-0.30), BattleshipEasy -0.76 (-0.68); no task gained. Guard (not
  needed for the verdict): CartPoleNoVel 500, PendulumNoVel -331. The 51-step recall that motivated the round is
  solved by the chunked sequences already: once PPO's gradients reach the GRU, chained start states carry the first
  card and the 32-step window carries enough credit. Whole-episode sequences also cost time (AutoencodeEasy 1347-1389 s
  against 672-867 s; benchmarks/throughput.py: 2.1-2.2x RecurrentPPO against 2.7-2.9x).
