# The AIS-weight curve (issue "Is the AIS loss worth switching on?", item 2): how the return moves with the weight of
# the AIS loss in the coupled update (one step of PPO's optimiser on L_PPO + ais_coef * L_AIS for the GRU; the
# predictor heads on their own optimiser), with the detached mode (the paper's Algorithm 1) beside it. Declared on
# 2026-12-24, with its rules, before any of its jobs and before the weighted update existed in code: its jobs run at a
# commit that has it (code rule below), every row at one code. The grid (declared 0.01 to 1 at first, before any job)
# was set by a probe of the weighted update's reach on the memory entry (benchmarks/ais_weight_reach.py on
# RepeatPreviousEasy, seed 0, three updates from
# the same start): the GRU's deviation from GRU-PPO's GRU is 0.35% of GRU-PPO's step at 0.01, 3.6% at 0.1, 35% at 1,
# 59% at 3 and 87% at 10, so 0.01 is GRU-PPO in all but name and the grid spans 0.1 to 3 instead. The rule's last
# sentence of the memory part (what the popgym entries take if the rule picks 0) was made explicit with 14 NoVel jobs
# run and no POPGym job, without changing what it decides.
# The memory part, decided on 2026-12-24 once every memory job was in (the report computes it; the study's outcome is
# written when the MuJoCo jobs are in too): the rule picks 0, the AIS loss does not pay on these tasks. Memory scores
# (mean over the six POPGym tasks of the median MMER less GRU-PPO's): ais_coef 3 +0.018, 1 +0.017, 0.3 -0.001, 0.1
# -0.012, detached -0.039 (3 and 1 are 0.0001 apart, and 1 passes the guard); the top one, ais_coef 3, is short of the
# +0.02 margin and also fails the CartPoleNoVel-v1 guard (309 against GRU-PPO's 481, more than 50 below). Its gains
# come from two tasks (CountRecallEasy -0.50 against -0.57, NoisyPositionOnlyPendulumEasy 0.84 against 0.81); on
# PositionOnlyCartPole, Autoencode and Battleship every weight is about 0.01 from GRU-PPO, and the detached mode is
# behind on RepeatPrevious (0.85 against 0.96) and CountRecall (-0.70). As the rule says, ais_ppo.yml's popgym entries
# take ais_coef 3 and memory_equal_500k's AISPPO row runs it. Ant-v5, decided on 2026-12-24 once its 12 jobs were in:
# median finals over seeds 0-1 GRU-PPO 1434, ais_coef 0.1 2387, 0.3 3346, 1 3191, 3 2346, detached 2405 (its seeds
# 1434 and 3377); the best weight, 0.3, is more than 10% above the detached entry, so ais_ppo.yml's Ant-v5 entry takes
# it (and it is more than 10% above GRU-PPO). Humanoid-v5, decided on 2026-12-25 once its 12 jobs were in: median
# finals over seeds 0-1 GRU-PPO 622 (594 / 651), ais_coef 0.1 582, 0.3 579, 1 678 (720 / 636), 3 602, detached 524; the
# entry takes ais_coef 1, which it already ran (coupled at the default weight), and 678 is 9% above GRU-PPO's 622, not
# more than 10%. All 120 jobs ran at 18be1e0 (sb3_ais as at the weighted update).
title: AIS-weight curve (selection tasks, seeds 0-1; POPGym 500k, NoVel 100k, MuJoCo 300k)
kind: selection
description: >
  AISPPO's return against the AIS loss's weight ais_coef in the coupled mode (0, 0.1, 0.3, 1, 3) and the detached
  mode, on the tasks and seeds that chose the memory default (the six POPGym tasks of memory_selection's rounds 1-5 and
  the two NoVel tasks on the shared memory entry, seeds 0-1) and on Ant-v5 and Humanoid-v5 (seeds 0-1; on the fresh
  seeds AISPPO was ahead of GRU-PPO on every seed of Ant-v5 and behind on every seed of Humanoid-v5). Weight 0 is
  GRU-PPO: AISPPO's coupled update at ais_coef 0 is GRU-PPO's update (tests/test_ais_weight.py), so the gru_ppo row
  stands for it. Every row starts from the task's shipped entry (the memory entry; Ant-v5's and Humanoid-v5's own)
  and changes only the mode and the weight. These seeds and tasks choose: every number here is a selection result.
results: benchmarks/results/ais_weight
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
  # rl-zoo's budgets and the memory selection's evaluation, on the shared memory entry as the POPGym tasks.
  CartPoleNoVel-v1: {budget: 100000, eval_episodes: 5, memory_entry: true}
  PendulumNoVel-v1: {budget: 100000, eval_episodes: 5, memory_entry: true}
  # The fresh MuJoCo table's budget and evaluation.
  Ant-v5: {budget: 300000, eval_episodes: 5}
  Humanoid-v5: {budget: 300000, eval_episodes: 5}
rows:
  gru_ppo:
    config: gru_ppo
    label: "ais_coef 0 (GRU-PPO)"
  ais_coef_0.1:
    config: ais_ppo
    label: ais_coef 0.1
    overrides: ["policy_kwargs.detach_ais:False", "ais_coef:0.1"]
  ais_coef_0.3:
    config: ais_ppo
    label: ais_coef 0.3
    overrides: ["policy_kwargs.detach_ais:False", "ais_coef:0.3"]
  ais_coef_1:
    config: ais_ppo
    label: ais_coef 1
    overrides: ["policy_kwargs.detach_ais:False", "ais_coef:1.0"]
  ais_coef_3:
    config: ais_ppo
    label: ais_coef 3
    overrides: ["policy_kwargs.detach_ais:False", "ais_coef:3.0"]
  ais_detached:
    config: ais_ppo
    label: detached (Algorithm 1)
    # ais_coef unset: the memory entry's weight (3, set by this study) is refused with the AIS detached; at 18be1e0,
    # where its jobs ran, the entry had none, so the row's settings are the same.
    overrides: ["policy_kwargs.detach_ais:True", "ais_coef:None"]
rule: >
  Memory default. A candidate is each of the four weights and the detached mode. On each POPGym task its score is the
  median over seeds 0-1 of POPGym's MMER (the maximum over the run of the mean return of the training episodes that
  end in each 10k-step interval) less GRU-PPO's; its memory score is the mean of that over the six POPGym tasks. The
  memory default becomes the candidate with the highest memory score if that score is at least +0.02 and on each NoVel
  task its median over seeds 0-1 of the deterministic evaluations' last-five mean is not below GRU-PPO's by more than a
  tenth of the task's range (CartPoleNoVel-v1 50 of 0 to 500, PendulumNoVel-v1 150 of -1500 to 0). Otherwise the
  rule picks 0: the AIS loss does not pay on these tasks; the memory default's AISPPO rows then run the candidate
  with the highest memory score (whatever its sign; ais_ppo.yml's popgym entries take it, their comment saying the
  AIS loss did not pay), and the README says so. MuJoCo entries. On Ant-v5 and Humanoid-v5
  a candidate's score is its median over seeds 0-1 of the last evaluation's mean return. Ant-v5's entry (detached)
  changes to the coupled weight with the highest score only if that score is more than 10% above the detached row's;
  Humanoid-v5's entry (coupled, under the two-optimiser update that no longer exists) takes the candidate with the
  highest score. Either entry's note says whether its candidate is above GRU-PPO's score by more than 10%.
outcome: >
  Complete (120 of 120, all at 18be1e0). Memory default: the rule picks 0, the AIS loss does not pay on the six POPGym
  selection tasks (the top weight, ais_coef 3, scores +0.018 against the +0.02 margin and fails the CartPoleNoVel-v1
  guard); the popgym entries and memory_equal_500k's AISPPO row run ais_coef 3. Ant-v5: the entry changes from detached
  to coupled at ais_coef 0.3 (median final 3346 against the detached row's 2405 and GRU-PPO's 1434). Humanoid-v5: the
  entry stays coupled at ais_coef 1 (678 against GRU-PPO's 622, +9%, inside the 10%). Both MuJoCo entries are
  re-measured on seeds 3-5 that chose nothing by mujoco_entries_fresh.
code:
  default: [sb3_ais]
report:
  # The rule above, as the report computes it (benchmarks/reporting/weight_curve.py); the weights are the rows'.
  weight_curve:
    reference: gru_ppo
    detached: ais_detached
    margin: 0.02
    novel_tolerance: {CartPoleNoVel-v1: 50, PendulumNoVel-v1: 150}
    mujoco_entries: {Ant-v5: ais_detached, Humanoid-v5: null}  # the entries the rule started from (Humanoid-v5's: no row)
    mujoco_above: 0.10
  readme_weight: true
  mmer: true
  training_returns: true
