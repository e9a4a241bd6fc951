# RepeatPreviousMedium asks for the suit of the card 32 steps back (popgym: num_decks=2, k=32). AISPPO's memory default
# trains on sequences of at most 32 steps (truncated BPTT), so no gradient reaches from a step to the cue 32 steps
# before it; RecurrentPPO trains on whole 128-step rollout segments. On the test table's seed 10 RecurrentPPO began to
# learn it after ~400k steps (MMER -0.36, training episodes -0.50 -> -0.44) where AISPPO stayed at random's level
# (-0.44). Round 6 of the selection rejected whole-episode sequences on other tasks (memory_selection_6). Declared
# before its jobs ran, after that one RecurrentPPO job had been seen. CountRecallMedium joined (before its jobs ran)
# once RecurrentPPO's seed-10 job there had been seen: MMER -0.51 where AISPPO's three test seeds have a median of
# -0.66; it asks for a count over the whole episode, whose queries lie up to ~100 steps after the cards they count.
kind: probe
title: "Long memory on two test tasks: does the 32-step truncation hold AISPPO back? (500k steps, seeds 0-1)"
description: >
  AISPPO's memory default against the same with whole-episode training sequences (`sequence_length="episode"`) on
  RepeatPreviousMedium and CountRecallMedium, the test table's budget and evaluation on seeds 0-1 (not its seeds
  10-12). A probe of two test tasks: it explains a result and chooses nothing (the memory default stays whatever it
  gives).
results: benchmarks/results/repeat_previous_probe_500k
seeds: [0, 1]
budget: 500000
eval_freq: 10000
eval_episodes: 10
tasks:
  popgym-RepeatPreviousMedium-v0:
  popgym-CountRecallMedium-v0:
rows:
  ais_ppo:
    config: ais_ppo
    label: AISPPO (memory default, sequences of 32)
  memory_default_episode:
    config: ais_ppo
    overrides: ["sequence_length:'episode'"]
    label: AISPPO, memory default with whole-episode sequences
rule: >
  Per task: if on both seeds the whole-episode row's MMER is more than 0.05 above the memory default's, the 32-step
  truncation is what holds AISPPO back on that task at 500k steps, and the README's memory section says so and names
  sequence_length="episode" for tasks whose cue lies 32 or more steps back; otherwise the truncation does not explain
  it at this budget, and the README says that.
report:
  # Its rule was read on the former MMER (the best deterministic evaluation); POPGym's is its training table's "best".
  mmer: former
  training_returns: true
outcome: >
  RepeatPreviousMedium: met (commit 7398a3f). MMER with whole-episode sequences -0.35 / -0.35 (seeds 0 / 1) against
  the memory default's -0.45 / -0.44; training episodes' late mean -0.41 / -0.39 against -0.50 / -0.51; 544-589 s
  against 473-474 s. The 32-step truncation is what holds AISPPO back there. CountRecallMedium: not met (commit
  cb673b4): -0.60 / -0.56 against -0.60 / -0.69 (level on seed 0), in 629-795 s against 462-494 s; the truncation does
  not explain AISPPO's result there at this budget. The memory default stays; the README names sequence_length="episode"
  for tasks whose cue lies 32 or more steps back.
