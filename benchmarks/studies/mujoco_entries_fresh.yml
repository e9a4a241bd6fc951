# The MuJoCo entries that the AIS-weight study changed, on the fresh seeds (issue "Is the AIS loss worth switching
# on?", item 6: re-measure Humanoid-v5's coupled entry on seeds 3-5). Declared on 2026-12-25, with its rule, before
# any of its jobs and before Humanoid-v5's part of ais_weight is in: its jobs run at the commit that applies that
# part's outcome to ais_ppo.yml (both entries then as shipped), every row at that one code. Ant-v5's entry changed on
# 2026-12-24 (detached to coupled at ais_coef 0.3, chosen on seeds 0-1); mujoco_fresh's AISPPO rows on seeds 3-5 ran
# the entries before. GRU-PPO runs again beside it so that the pair is one code.
title: Ant-v5 and Humanoid-v5 entries chosen by the AIS-weight study, fresh seeds 3-5 (300k)
kind: probe
description: >
  AISPPO on the Ant-v5 and Humanoid-v5 entries that ais_weight chose (on seeds 0-1) against GRU-PPO, the same entries
  without the AIS loss, on seeds 3-5 that chose nothing, with mujoco_fresh's budget and evaluation. These seeds choose
  nothing.
results: benchmarks/results/mujoco_entries_fresh_300k
seeds: [3, 4, 5]
budget: 300000
eval_freq: 10000
eval_episodes: 5
tasks:
  Ant-v5:
  Humanoid-v5:
rows:
  ais_ppo:
    config: ais_ppo
    label: AISPPO (the entries ais_weight chose)
  gru_ppo:
    config: gru_ppo
    label: GRU-PPO (the same entries, no AIS loss)
rule: >
  On each task, over seeds 3-5, AISPPO is ahead of (behind) GRU-PPO if both its median final return and its median
  mean of the last 5 evaluations are above (below) GRU-PPO's; if the two disagree, the seeds do not separate them.
code:
  default: [sb3_ais]
report:
  # The reading the report computes, by the rule above.
  pair: {ours: ais_ppo, theirs: gru_ppo, seeds: [3, 4, 5]}
  # The README's bullet under the MuJoCo table: the rule's reading per task.
  readme_pair:
    lead: "The shipped Humanoid-v5 and Ant-v5 entries (the table's ran older ones) on seeds 3-5 ([study](benchmarks/studies/mujoco_entries_fresh.yml))"
    labels: {ais_ppo: AISPPO, gru_ppo: GRU-PPO}
  curves: true
