# Time to result on the memory test tasks (issue "AISPPO on memory tasks"): every row of the test table on two of its
# tasks, run again side by side on one day, since wall times here change with the day (memory_rerun_500k: the same
# jobs ran 1.3-1.9x faster a day later) and the test table's jobs ran over several days. Seed 10 again, so each job
# also has a test-table twin (same seed) to compare returns with; the twins ran earlier commits (AISPPO's and GRU-PPO's
# GRU gradients from the nine-operation recurrence, autograd for GRU-PPO), so their seconds are not this code's.
# Scheduling: in one sitting, two jobs at a time, each beside another job of the queue (as every test-table job).
title: Time to result (memory test tasks, seed 10 run again, every row on one day)
kind: study
description: >
  Every row of the memory test table on RepeatPreviousMedium and CountRecallMedium, seed 10, 500k steps, the memory
  study's evaluation, all twelve jobs run two at a time on one day: return against wall-clock seconds, and what each
  row reaches by the time AISPPO's and RecurrentPPO's jobs end. Each job's twin in the test table ran an earlier
  commit: the same code for PPO, the frame stacks and RecurrentPPO (so the same returns), but for AISPPO and GRU-PPO
  the GRU's gradients from an earlier recurrence (the same gradients up to rounding, which training amplifies).
results: benchmarks/results/memory_time_500k
seeds: [10]
budget: 500000
eval_freq: 10000
eval_episodes: 10
tasks:
  popgym-RepeatPreviousMedium-v0:
  popgym-CountRecallMedium-v0:
rows:
  ppo:
    config: ppo
    label: PPO
  ppo_frame_stack_4:
    config: ppo_frame_stack_4
    label: PPO, 4 frames
  ppo_frame_stack_16:
    config: ppo_frame_stack_16
    label: PPO, 16 frames
  ppo_lstm:
    config: ppo_lstm
    label: RecurrentPPO
  gru_ppo:
    config: gru_ppo
    label: GRU-PPO
  ais_ppo:
    config: ais_ppo
    label: AISPPO (memory default)
report:
  # Each job beside its test-table twin: the same returns where the code path is the same, and the two days' seconds.
  rerun_of: memory_test
  time:
    tasks: [popgym-RepeatPreviousMedium-v0, popgym-CountRecallMedium-v0]
    at: [ais_ppo, ppo_lstm]
outcome: >
  Ran (2026-12-18, commit c188b1e, all twelve jobs on one day, two at a time). RecurrentPPO's jobs took 2386 s
  (RepeatPreviousMedium) and 2605 s (CountRecallMedium), AISPPO's 405 s and 480 s: 5.9x and 5.4x less. When AISPPO's
  jobs ended RecurrentPPO had reached -0.47 and -0.88 (best mean evaluation return so far), AISPPO -0.46 and -0.53; at
  RecurrentPPO's end -0.36 and -0.51, where AISPPO's whole budget gave -0.46 and -0.53. GRU-PPO: -0.42 and -0.83; the
  PPO rows -0.42 to -0.44 and -0.87 to -0.91. One seed: a description of time to result, not a ranking. The twins:
  PPO, the frame stacks and RecurrentPPO repeat their test-table returns exactly; AISPPO's and GRU-PPO's differ (AISPPO
  on CountRecallMedium -0.53 here, -0.71 in the test table), so one configuration spreads under rounding alone as much
  as rows differ. Seconds of the same code changed with the day: 16 frames on RepeatPreviousMedium 294 s (2026-12-17)
  against 156 s here. Added 2026-12-21: RecurrentPPO's CountRecallMedium test job, run that day on another CPU kind
  (family 25 model 17; every twin above ran on model 1), differs from its twin here from the second evaluation (MMER
  -0.56 against -0.51); rerun on the new CPU it repeats itself exactly (docs/findings.md, "Time").
