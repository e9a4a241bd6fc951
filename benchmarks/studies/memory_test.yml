# The memory test table (issue "AISPPO on memory tasks"): every row on the same shared POPGym entry, on tasks and
# seeds that chose nothing (the selection study, memory_selection, chose AISPPO's memory default on other tasks and
# seeds 0-1). The README's memory claims come from this table.
title: Memory test table (POPGym tasks that chose nothing, seeds 10-12, 500k steps)
kind: study
description: >
  PPO, PPO with 4 and 16 stacked frames, RecurrentPPO, GRU-PPO and AISPPO on six POPGym tasks none of them was chosen
  on, seeds 10-12, 500k steps, the memory study's evaluation. The tuning effort differs: AISPPO's memory default was
  selected in six rounds on other tasks and seeds (memory_selection to memory_selection_6), GRU-PPO takes it less
  the AIS keys, and the PPO, frame-stack and RecurrentPPO rows run the shared entry with no selection of their own.
results: benchmarks/results/memory_test_500k
seeds: [10, 11, 12]
budget: 500000
eval_freq: 10000
eval_episodes: 10
tasks:
  popgym-PositionOnlyPendulumEasy-v0:
  popgym-NoisyPositionOnlyCartPoleEasy-v0:
  popgym-MultiarmedBanditEasy-v0:
  popgym-ConcentrationEasy-v0:
  popgym-RepeatPreviousMedium-v0:
  popgym-CountRecallMedium-v0:
# AISPPO's row joined once the selection (memory_selection to memory_selection_5) had chosen its memory default and
# ais_ppo.yml's popgym entries had taken it. GRU-PPO's is that default without the AIS keys (GRU-PPO always trains
# the GRU with PPO's gradients), the same entry before and after the selection, so its jobs began earlier.
# AISPPO's jobs from commit 095dc05 on take both losses' GRU gradients from one backward recurrence (the same gradients
# as autograd's two passes, in about three quarters of the time from 9260687 on); its first three jobs (seed 10:
# RepeatPreviousMedium, CountRecallMedium, PositionOnlyPendulumEasy) ran the two passes at 766e508, so their seconds
# are the slower code's.
# The jobs that had not started by commit e55b991 run at it: its AISPPO and GRU-PPO give the same parameters, bit for
# bit, as 9260687's and 766e508's (make_shipped on CountRecallMedium, 2048 steps, seed 3), and learning.py records the
# training episodes' returns as well from it on (`training_returns`; the rows' evaluation is unchanged).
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
outcome: >
  All 108 jobs ran (the last, RecurrentPPO on CountRecallMedium seed 12, on 2026-12-21). The memory issue's done-when,
  the table's part (done_when below): not met. Against RecurrentPPO AISPPO's normalised mean is at or above (0.143 vs
  0.137), but it is ahead or tied on 3 of the 6 tasks where 4 are asked: ahead on MultiarmedBanditEasy (median MMER
  0.628 vs 0.520) and NoisyPositionOnlyCartPoleEasy (1.000 vs 0.764), tied on PositionOnlyPendulumEasy (0.923 vs
  0.897), behind on ConcentrationEasy (-0.600 vs -0.501), CountRecallMedium (-0.656 vs -0.505) and
  RepeatPreviousMedium (-0.439 vs -0.356). Against 16 stacked frames it is met (0.143 vs 0.115, 5 of 6). GRU-PPO,
  the same GRU and settings without the AIS loss, has the table's best normalised mean (0.17). ConcentrationEasy
  separates nothing (no row above random actions' MMER).
  These readings are on the former MMER (the best of the 50 deterministic evaluations), which the report showed
  then. Since the report reads POPGym's MMER (the training episodes' best 10k-step mean), 29 of the 108 jobs, run
  before the runner recorded training episodes, have none, and the done-when is open on it; the deterministic
  evaluation (the mean of the last five) has every job.
report:
  # POPGym's MMER, from the training episodes: the jobs before commit e55b991 recorded none and are left out of it.
  mmer: true
  # The jobs from commit e55b991 on: their training episodes beside their deterministic evaluation.
  training_returns: true
  # The memory tables: per task and row POPGym's MMER (and seconds) and the deterministic evaluation, the normalised
  # means, AISPPO's wins, ties and losses (the issue's done-when reads the MMER's).
  popgym_table: true
  # make report writes those tables (without the seconds) and this study's job count into the README, between markers.
  # The README shows the deterministic evaluation only: 29 of the 108 jobs ran before the runner recorded training
  # episodes, so POPGym's MMER cannot compare the rows (RESULTS.md has both; memory_equal_500k records it for every job).
  readme_table: {mmer: false}
  # The README's memory figure: every row's learning curves on the six test tasks.
  curves: true
  # The memory issue's done-when, the part this table decides (the speed part is benchmarks/throughput.py's), read
  # mechanically; declared on 2026-12-21, with RecurrentPPO's row at 1 seed of 3 and PPO's and 4 frames' incomplete.
  done_when:
    ours: ais_ppo
    against: [ppo_lstm, ppo_frame_stack_16]
    at_least: 4
    why: >
      The memory issue's done-when, read from this table (declared before RecurrentPPO's row was complete): AISPPO's
      normalised mean at or above RecurrentPPO's and 16-frame PPO's, and ahead or tied (medians within 0.05) on at
      least 4 of the 6 tasks against each; the speed condition (3x RecurrentPPO's) is measured side by side by
      benchmarks/throughput.py (docs/performance.md), not here.
  # Time to result: memory_time_500k runs every row of two of these tasks again side by side on one day (this table's
  # jobs ran over several days); its figure and table replace the ones this study showed.
