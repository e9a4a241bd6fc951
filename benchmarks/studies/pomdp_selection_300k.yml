# What AISPPO needs on partially observed MuJoCo (issue "Partially observed continuous control", item 3): one factor at
# a time from the base task's shipped entry, on two of the partially observed tasks, seeds 0-1. Declared on 2026-12-24
# with its rule, before any of its jobs. The coupled row runs at the weight ais_weight scores best on Ant-v5 (whose
# entry is the MuJoCo default, as HalfCheetah-v5's is), whether or not Ant-v5's entry adopts it; it is added here (its
# overrides only) once every Ant-v5 job of that study is in (the weight is read from them alone; until 2026-12-24, with
# no job of this study run, this said "once that study's outcome is declared", which waits for Humanoid-v5 too).
title: Partially observed MuJoCo, selection (HalfCheetah-P, Walker2d-V; seeds 0-1; 300k)
kind: selection
description: >
  AISPPO on its base task's shipped entry (HalfCheetah-v5's is the MuJoCo default; Walker2d-v5's adds log-std 0; both
  detached: the AIS loss alone trains the GRU, the paper's Algorithm 1) against one change at a time: the latent
  next-state target (P̂ predicts the next AIS of a slowly following copy instead of the next observation), training
  sequences of 64 steps instead of 32, and (once ais_weight has chosen) the coupled mode at its chosen weight; GRU-PPO
  on the same entry beside them (what the AIS loss adds). These tasks and seeds choose: a selection result.
results: benchmarks/results/pomdp_selection_300k
seeds: [0, 1]
budget: 300000
eval_freq: 10000
eval_episodes: 5
tasks:
  HalfCheetah-P-v5:
  Walker2d-V-v5:
rows:
  ais_ppo:
    config: ais_ppo
    label: AISPPO (base task's entry)
  ais_ppo_latent_target:
    config: ais_ppo
    label: latent next-state target
    overrides: ["ais_next_state_target:'latent'"]
  ais_ppo_sequence_64:
    config: ais_ppo
    label: sequences of 64 steps
    overrides: ["sequence_length:64"]
  # Added on 2026-12-24 once ais_weight's Ant-v5 jobs were in (12 of 12; before any of this row's jobs): its best
  # coupled weight there is 0.3 (median final over seeds 0-1: 0.1 2387, 0.3 3346, 1 3191, 3 2346; GRU-PPO 1434).
  ais_ppo_coupled_0.3:
    config: ais_ppo
    label: coupled, ais_coef 0.3 (ais_weight's best on Ant-v5)
    overrides: ["policy_kwargs.detach_ais:False", "ais_coef:0.3"]
  gru_ppo:
    config: gru_ppo
    label: GRU-PPO (base task's entry)
rule: >
  A candidate is each one-change row. Its score on a task is its median over seeds 0-1 of the last evaluation's mean
  return, as a fraction of the entry's (ais_ppo) median there. A candidate is adopted for the partially observed
  tasks if its score is at least 1.0 on both tasks and above 1.1 on at least one; of several, the one with the higher
  mean score; adopted candidates are not combined (each is one change). The partially observed ids then get an entry
  of their own in ais_ppo.yml (the base entry with the adopted change), else they keep the base task's. GRU-PPO's row
  chooses nothing: it says whether the AIS loss adds on these tasks at the selection seeds.
# The rule as the report computes it (benchmarks/reporting/rules.py), added before any job; the coupled row joined the
# candidates when it was added.
rule_check:
  function: one_change_choice
  entry: ais_ppo
  candidates: [ais_ppo_latent_target, ais_ppo_sequence_64, ais_ppo_coupled_0.3]
  seeds: [0, 1]
  at_least: 1.0
  above: 1.1
  beside: [gru_ppo]
code:
  default: [sb3_ais]
outcome: >
  All 20 jobs ran (the last on 2026-12-25; the first 16 rows' jobs at e470a31's snapshot, the coupled row's at
  7cb9792's: the same sb3_ais). The rule adopts no candidate. Scores, as fractions of the entry's median final return
  (HalfCheetah-P-v5 4096, Walker2d-V-v5 695): latent next-state target 0.91 / 1.08, sequences of 64 steps 1.06 / 0.65,
  coupled at ais_coef 0.3 0.87 / 0.38 (Walker2d-V-v5 seeds 0 / 1: 409 / 126). Each falls below 1.0 on one task, so the
  partially observed ids keep their base task's entries, and pomdp_test_300k's AISPPO row is that entry (added there
  before its first job). Beside them, choosing nothing: GRU-PPO 0.82 / 0.95 (3355 and 659): at these two seeds the
  AIS loss is ahead of the same GRU without it on HalfCheetah-P-v5 (seeds 3899 / 4294 against 3535 / 3174) and within
  a seed's spread on Walker2d-V-v5 (793 / 598 against 744 / 575); a selection result, which the test table answers.
