# Fresh seeds for the six-task MuJoCo table (issue "MuJoCo claims that survive a sceptical reader"): the shipped
# entries of AISPPO and GRU-PPO, tuned PPO, and PPO with AISPPO's settings on Ant-v5, on seeds that chose nothing,
# with the code a user installs. The six-task study's seeds 0-2 chose the shipped entries (a selection result).
# Walker2d-v5 runs seeds 3-4 again here although walker2d_seeds_300k has them: those ran older commits, and this
# release's code does not retrace older runs (HalfCheetah-v5 seed 0), so only a fresh run says what it does.
title: MuJoCo on fresh seeds 3-5 (300k steps)
kind: study
description: >
  The shipped MuJoCo entries of AISPPO and GRU-PPO against tuned PPO (and, on Ant-v5, which has no tuned PPO, PPO with
  AISPPO's own settings) on fresh seeds 3-5 at 300k steps, the six-task study's evaluation. These seeds are never
  used to choose anything.
results: benchmarks/results/mujoco_fresh_300k
seeds: [3, 4, 5]
budget: 300000
eval_freq: 10000
eval_episodes: 5
tasks:
  HalfCheetah-v5:
  Hopper-v5:
  Swimmer-v5:
  Ant-v5:
  Humanoid-v5:
  Walker2d-v5:
rows:
  ppo:
    config: ppo
    label: PPO (rl-zoo's tuned entries)
  gru_ppo:
    config: gru_ppo
    label: GRU-PPO (shipped entries, no AIS loss)
  ais_ppo:
    config: ais_ppo
    label: AISPPO (shipped entries)
  ppo_ais_settings:
    config: ppo_ais_settings
    label: PPO with AISPPO's settings
    tasks: [Ant-v5]
report:
  # The README's MuJoCo table (median final return per task and row, `*` while seeds are missing) and figure.
  readme_table:
    labels: {ppo: PPO (rl-zoo), gru_ppo: GRU-PPO, ais_ppo: AISPPO, ppo_ais_settings: "PPO (AISPPO's settings)"}
  curves: true
  # The paper's question on seeds that chose nothing: does the AIS loss add to the same settings without it (GRU-PPO),
  # and where does AISPPO stand against tuned PPO?
  # Normalised as (score − random) / (PPO's median − random): 0 is the uniform random policy
  # (benchmarks/random_scores.py), 1 tuned PPO.
  aggregate:
    ours: ais_ppo
    against: [gru_ppo, ppo]
    normalise_by: ppo
    random_scores: benchmarks/results/random_scores.json
  # The README's ahead / level / behind on these seeds, declared on 2026-12-21 with 22 of the 57 jobs finished
  # (before any task had every seed of AISPPO and a row it is read against).
  readings:
    ours: ais_ppo
    against: [gru_ppo, ppo, ppo_ais_settings]
    level_within: 0.1
    why: >
      The rule for the README's claims on these seeds (declared with 22 of the 57 jobs finished, before any task had
      every seed of AISPPO and of a row it is read against): on each task, once both rows have seeds 3-5, AISPPO is
      ahead of (behind) a row if its median final return is more than 10% of that row's median above (below) it, and
      level otherwise; a task where every run of both rows stood still cannot separate them.
  # Hopper-v5 at 300k: on seeds 0-2 every tuned row stood still from its first evaluations (return ≈ 1000, the healthy
  # reward). Declared before the fresh Hopper-v5 jobs of AISPPO and GRU-PPO ran: does it again, for every row?
  stand_still:
    Hopper-v5:
      episode_length: 1000
      returns: [950, 1050]
      why: the healthy reward of 1 a step, earned by not falling and not moving
outcome: >
  All 57 jobs ran (the last, AISPPO on Humanoid-v5 seed 5, on 2026-12-23). By the declared readings: AISPPO against
  GRU-PPO ahead on Ant-v5 (2705 vs 1384) and HalfCheetah-v5 (4791 vs 3618), level on Hopper-v5 and Swimmer-v5, behind
  on Humanoid-v5 (567 vs 675) and Walker2d-v5 (1835 vs 2699); against tuned PPO ahead on Ant-v5 (untuned there, 165)
  and Humanoid-v5 (567 vs 501), level on HalfCheetah-v5, Swimmer-v5 and Walker2d-v5, not separable on Hopper-v5 (every
  run of both stood still); against PPO with AISPPO's settings ahead on Ant-v5 (2705 vs 2065). Six-task IQM of finals
  over PPO's median: AISPPO 1.07 [1.03, 1.40], GRU-PPO 1.16 [0.98, 1.45], PPO 1.00 [0.96, 1.01].
  Added 2026-12-25: GRU-PPO's rows here ran at 766e508; a change of rounding alone (474f5d0, bisected with
  benchmarks/training_fingerprint.py) moves its seeds 3 / 4 to 2379 / 2066 on Ant-v5 and 621 / 566 on Humanoid-v5
  (mujoco_entries_fresh), so the Ant-v5 and Humanoid-v5 readings against GRU-PPO are within what rounding gives a
  seed (docs/findings.md).
