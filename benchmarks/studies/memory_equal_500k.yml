# The memory test table, powered and equal (issue "Is the AIS loss worth switching on?", items 3-6): the six POPGym
# tasks of memory_test (which chose nothing), five fresh seeds, every row on one settings block, POPGym's own metric,
# one code per row. Declared on 2026-12-24 before any of its jobs; it replaces memory_test (seeds 10-12, rows that
# differed by more than memory, our former metric) as the README's memory table once complete.
title: Memory test table, equal rows (POPGym tasks that chose nothing, seeds 10-14, 500k steps)
kind: study
description: >
  PPO, PPO with 16 stacked frames, RecurrentPPO, GRU-PPO and AISPPO on six POPGym tasks none of them was chosen on,
  seeds 10-14, 500k steps. One settings block for every row (the shared POPGym entry of the config files:
  rollout 8 envs x 128 steps, minibatch 256, 10 epochs, gamma 0.99, GAE 0.95, clip 0.2, entropy 0.01 (0 on the
  continuous-action task), Adam at 3e-4, rewards normalised, observations not; SB3's defaults for activation (tanh)
  and initialisation (orthogonal); actor and critic heads of one layer of 64). The rows differ in memory only: GRU-PPO
  and AISPPO read z_t = GRU(s_t, a_{t-1}, z_{t-1}) of width 128 shared by actor and critic and trained by PPO's loss
  (AISPPO also by the AIS loss, in the coupled update at ais_coef 3: the AIS-weight study's top candidate, which its
  rule gives AISPPO's rows although it picked 0, the AIS loss not paying on its tasks; the row joined then);
  RecurrentPPO reads an LSTM of 128 for the actor and one of its own for the critic (sb3-contrib's default
  arrangement; its shared_lstm option detaches the critic's gradient, so the value loss would never train the LSTM,
  unlike GRU-PPO's; no sb3-contrib arrangement has one LSTM trained by both losses); PPO and 16-frame PPO read s_t
  (or the last 16 observations) through a feed-forward layer of 128 in actor and critic each, where the recurrent
  rows have their memory. Two differences remain and are part of the memory: the GRU rows see the previous action as
  input (the AIS's definition; on MultiarmedBandit and Concentration every row sees it, popgym_observation adds it),
  and they truncate backpropagation through time at 32 steps with chained start states, while RecurrentPPO trains on
  whole 128-step rollout segments (it cannot truncate). Tuning effort: none for any row on these tasks; AISPPO's and
  GRU-PPO's shared memory entry was selected on other tasks and seeds (memory_selection to memory_selection_6),
  the PPO and RecurrentPPO rows take the same values unselected.
results: benchmarks/results/memory_equal_500k
seeds: [10, 11, 12, 13, 14]
budget: 500000
# The evaluation: POPGym's MMER (Morad et al. 2023: the maximum over the run of the mean return of the training
# episodes, sampled actions, that end in each 10k-step interval; the job files' training_returns), and beside it the
# deterministic policy's mean return over the last five evaluations (10 episodes every 10k steps).
eval_freq: 10000
eval_episodes: 10
tasks:
  popgym-PositionOnlyPendulumEasy-v0:
  popgym-NoisyPositionOnlyCartPoleEasy-v0:
  popgym-MultiarmedBanditEasy-v0:
  popgym-ConcentrationEasy-v0:
  popgym-RepeatPreviousMedium-v0:
  popgym-CountRecallMedium-v0:
rows:
  ppo_equal:
    config: ppo
    label: PPO
    overrides: ["policy_kwargs:dict(net_arch=dict(pi=[128, 64], vf=[128, 64]))"]
  ppo_frame_stack_16_equal:
    config: ppo
    label: PPO, 16 frames
    overrides: ["frame_stack:16", "policy_kwargs:dict(net_arch=dict(pi=[128, 64], vf=[128, 64]))"]
  ppo_lstm_equal:
    config: ppo_lstm
    label: RecurrentPPO
    overrides: ["policy_kwargs:dict(lstm_hidden_size=128, enable_critic_lstm=True, net_arch=dict(pi=[64], vf=[64]))"]
  gru_ppo:
    config: gru_ppo
    label: GRU-PPO
  ais_ppo_equal:
    config: ais_ppo
    label: AISPPO
# The code each row's numbers depend on (benchmarks/code_identity.py): a job records its fingerprint, and the runner
# refuses a job of a row whose recorded jobs ran other code. The feed-forward and LSTM rows do not run the GRU code.
# Their first jobs ran at 2f8ac1d; the split of issue 51 then changed sb3_ais/zoo and sb3_ais/hyperparams/__init__.py
# (fingerprint 863c80098347fb24 -> another). A rerun of ppo_equal on MultiarmedBanditEasy-v0, seed 10, 10240 steps
# (learning.py --algos ppo_equal --envs popgym-MultiarmedBanditEasy-v0 --seeds 10 --budget 10240 --eval-freq 5120) at
# 2f8ac1d and at d9a0f05 gave the same evaluation returns and training-episode means equal to 5e-18 (the order of a float
# sum: episodes are ordered by their Monitor wall time): the feed-forward rows may resume with --allow-code-change. The
# LSTM row's rerun did not finish this session; it resumes at 2f8ac1d's snapshot until one does. The paths leave out
# what builds the command (benchmarks/variants.py, jobs.py; its record holds the command) and the modules
# sb3_ais/hyperparams/__init__.py imports (base_entries.py, normalization.py, new since): kept as declared, so the
# recorded fingerprints stay comparable.
code:
  ppo_equal: &feed_forward [sb3_ais/zoo, sb3_ais/hyperparams/__init__.py, sb3_ais/common/wrappers.py, benchmarks/hyperparams/ppo.yml]
  ppo_frame_stack_16_equal: *feed_forward
  ppo_lstm_equal: [sb3_ais/zoo, sb3_ais/hyperparams/__init__.py, sb3_ais/common/wrappers.py, benchmarks/hyperparams/ppo_lstm.yml]
  gru_ppo: [sb3_ais]
  ais_ppo_equal: [sb3_ais]
report:
  mmer: true
  training_returns: true
  # The verdict the README states, declared on 2026-12-24 before any job of the AISPPO row (to be called ais_ppo_equal)
  # or of GRU-PPO: rliable's probability that an AISPPO run's POPGym MMER is above one of the other row's on the same
  # task, over the six tasks x five seeds, with its 95% stratified-bootstrap interval; AISPPO is ahead of a row where the
  # interval lies above 0.5, behind where it lies below, level where it holds 0.5. MMERs as they are (POPGym's returns
  # lie in [-1, 1]).
  # The README's bullet of that verdict (the count of jobs, then each row's reading once it and AISPPO have every seed
  # of every task: since 2026-12-25 a row no longer waits for the others, which changes no row's number).
  readme_verdict:
    lead: "[memory_equal_500k](benchmarks/studies/memory_equal_500k.yml) reruns it (5 seeds, equal rows, one code)"
    labels: {ais_ppo_equal: AISPPO, ppo_lstm_equal: RecurrentPPO, ppo_frame_stack_16_equal: PPO 16 frames, ppo_equal: PPO}
  aggregate:
    ours: ais_ppo_equal
    against: [gru_ppo, ppo_lstm_equal, ppo_frame_stack_16_equal, ppo_equal]
    score: popgym_mmer
    reading: interval
    # Checks of the verdict, not in its place (RESULTS.md's aggregate paragraph), added on 2026-12-25 after 17 of the
    # 30 AISPPO / GRU-PPO pairs of runs were in, AISPPO's MMER the higher in 13 of them: the maximum over 50 interval
    # means favours a row whose means are noisy, so the same reading on the means without the maximum, and on the
    # table's second column.
    checks:
      - score: late_training
        why: "the last 5 interval means of POPGym's training episodes: its MMER without the maximum"
      - score: late
        why: "the deterministic policy's last 5 evaluations, the table's second column"
