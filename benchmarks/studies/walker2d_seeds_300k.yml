# Walker2d-v5 on five seeds: AISPPO (the shipped entry, whose seeds 0-2 are the ais_ppo_log_std_0 jobs of
# mujoco_probes_300k) against GRU-PPO on two more seeds (3, 4), in a folder of their own so that the six-task table
# stays on seeds 0-2. The reading's rule was written before the seed-3 and seed-4 jobs ran.
kind: probe
title: "Walker2d-v5 on five seeds: AISPPO against GRU-PPO"
description: >
  On seeds 0-2 GRU-PPO is ahead on the median and AISPPO on two of the three seeds; seeds 3 and 4 of the same two rows
  (`make benchmark-walker2d-seeds`), the same budget and evaluation, join them here. The six-task table above stays on
  seeds 0-2. Seeds 3-4 ran older commits; the fresh-seed study (mujoco_fresh, seeds 3-5, this release's code) does not
  keep the outcome below: AISPPO 1835 against GRU-PPO 2699 there, behind by its rule.
results: benchmarks/results/walker2d_seeds_300k
seeds: [3, 4]
budget: 300000
eval_freq: 10000
eval_episodes: 5
tasks:
  Walker2d-v5:
report:
  # The six-task study's seeds 0-2 of the same rows join this study's (the reading is over all five).
  joins: [benchmarks/results/learning_300k]
  # The reading the report computes: `ours` against `theirs` over `seeds`, by the rule below.
  pair: {ours: ais_ppo_log_std_0, theirs: gru_ppo, seeds: [0, 1, 2, 3, 4]}
rows:
  ais_ppo_log_std_0:
    config: ais_ppo_log_std_0
    label: AISPPO, the shipped Walker2d-v5 entry (initial log-std 0)
  gru_ppo:
    config: gru_ppo
    label: GRU-PPO, the same entry without the AIS loss
rule: >
  Over seeds 0-4, AISPPO is ahead of (behind) GRU-PPO if both its median final return and its median mean of the last
  5 evaluations are above (below) GRU-PPO's; if the two disagree, five seeds do not separate them either.
outcome: >
  AISPPO is ahead of GRU-PPO (median final return 1923 vs 1651, median of the last 5 evaluations 1852 vs 1525).
