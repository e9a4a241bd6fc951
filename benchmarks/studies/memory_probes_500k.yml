# Probes of a memory-study result (RESULTS.md, "POPGym probes"), one change at a time against the memory study's own
# rows, its budget, seeds and evaluation. Descriptions, not a selection (the shipped POPGym entry was chosen by the
# 200k selection's round 2), except the one row with a rule of its own.
kind: probe
title: "POPGym probes (500k steps): one change to AISPPO at a time"
description: >
  One change to AISPPO's shipped POPGym entry at a time, first on the tasks where it lost (`detach_ais=False` then also
  on the other tasks, to show what the setting does across the suite), the same budget, seeds and evaluation as the
  memory study, beside that study's rows (`make benchmark-memory-probes`); `popgym_undetached_clipped` changes one thing
  more than `popgym_undetached`: the AIS optimiser's clipping. `gru_ppo_sequence_64` changes GRU-PPO's entry instead
  (is the cut at 32 steps what holds the GRU methods behind RecurrentPPO on CountRecall?).
results: benchmarks/results/memory_probes_500k
seeds: [0, 1, 2]
budget: 500000
eval_freq: 10000
eval_episodes: 10
tasks:
  popgym-CountRecallEasy-v0:
  popgym-AutoencodeEasy-v0:
  popgym-BattleshipEasy-v0:
  popgym-NoisyPositionOnlyPendulumEasy-v0:
  popgym-PositionOnlyCartPoleEasy-v0:
  popgym-RepeatPreviousEasy-v0:
report:
  # A line of the MMER (median over seeds) per row and task above the table: the former one (the best deterministic
  # evaluation), as its jobs recorded no training episodes and its rules were read on it.
  mmer: former
rows:
  gru_ppo:
    config: gru_ppo
    label: GRU-PPO (PPO's gradients train the GRU, no AIS loss; from the memory study)
    results_from: {default: benchmarks/results/memory_500k}
  ais_ppo:
    config: ais_ppo
    label: AISPPO, former memory entry (the AIS loss trains the GRU, PPO's gradients stop at z_t; from the memory study)
    results_from: {default: benchmarks/results/memory_500k}
  # GRU-PPO beats AISPPO on CountRecallEasy (and is ahead on AutoencodeEasy, where AISPPO is last of the rows with
  # memory, MMER -0.49 against GRU-PPO's -0.43): with PPO's gradients reaching the GRU as well as the AIS loss
  # (GRU-PPO plus the AIS loss), is the AIS loss or the detached GRU the difference? First on those two tasks, then on
  # the other four, so that a user told to try detach_ais=False on recall tasks sees what it does on the rest.
  popgym_undetached:
    config: popgym_undetached
    label: "AISPPO with PPO's gradients into the GRU too (`detach_ais=False`): GRU-PPO plus the AIS loss"
  # On NoisyPositionOnlyPendulumEasy popgym_undetached's seed 0 reached ~0.80 and fell to ~0.25 at 330k (final 0.28;
  # the detached entry's three seeds end at 0.75-0.84). With detach_ais=False PPO's gradients into the GRU are stepped
  # by the AIS optimiser (learning rate 1e-3), unclipped (ais_max_grad_norm None), where GRU-PPO's GRU is clipped at
  # 0.5. The same setting with the AIS optimiser clipped at 0.5, nothing else changed: did the clip stop the collapse?
  # Then on CountRecallEasy and RepeatPreviousEasy, where the unclipped setting gained: does the clip keep the gain?
  popgym_undetached_clipped:
    config: popgym_undetached_clipped
    label: "`popgym_undetached` with the AIS optimiser clipped at 0.5 (`ais_max_grad_norm=0.5`)"
    tasks: [popgym-NoisyPositionOnlyPendulumEasy-v0, popgym-CountRecallEasy-v0, popgym-RepeatPreviousEasy-v0]
  # BattleshipEasy: both GRU methods trail frame-stacked PPO by far (MMER -0.68 / -0.78 against -0.43 with 4 frames);
  # their curves start lower (-1.2, the deterministic policy repeating shots) and still rise at 500k. Every Battleship
  # episode runs its full 64 steps, so sequences of 32 cut each one in two for backpropagation through time.
  # CountRecallEasy: RecurrentPPO (MMER -0.38) is ahead of GRU-PPO (-0.47) and AISPPO (-0.82); its LSTM trains on
  # whole rollout segments of up to 128 steps, the GRU methods cut at 32, and an episode is 51 steps (a description).
  popgym_sequence_64:
    config: popgym_sequence_64
    label: AISPPO with sequences of 64 steps (`sequence_length=64`, whole Battleship, CountRecall episodes)
    tasks: [popgym-BattleshipEasy-v0, popgym-CountRecallEasy-v0]
    seeds: {popgym-BattleshipEasy-v0: [0, 1]}
    rule: >
      BattleshipEasy: ais_ppo.yml's Battleship entry takes sequence_length 64 if this row's median MMER (500k, seeds
      0-2) is above the shipped entry's (-0.68) and it is ahead of it on at least two of the three seeds.
      CountRecallEasy: a description, no rule.
    outcome: >
      BattleshipEasy: not adopted (-0.75 / -0.84 on seeds 0-1 decided it: both below -0.68, so the median cannot pass
      it; seed 2 not run).
  gru_ppo_sequence_64:
    config: gru_ppo_sequence_64
    label: GRU-PPO with sequences of 64 steps (`sequence_length=64`)
    tasks: [popgym-CountRecallEasy-v0]
  # As popgym_sequence_64 lifted the detached entry on CountRecallEasy: does the longer cut add to what
  # detach_ais=False gives there? popgym_undetached with sequences of 64 (a description).
  popgym_undetached_sequence_64:
    config: popgym_undetached_sequence_64
    label: "`popgym_undetached` with sequences of 64 steps"
    tasks: [popgym-CountRecallEasy-v0]
rule: >
  No rule adopts anything from these rows (descriptions of a memory-study result) except the one a row states itself
  (popgym_sequence_64 on BattleshipEasy).
outcome: >
  Finished. popgym_sequence_64 on BattleshipEasy: not adopted; the other rows describe, they adopt nothing.
