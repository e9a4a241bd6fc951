# Partially observed continuous control, the test table (issue "Partially observed continuous control"): the paper's
# MuJoCo tasks with only the positions (-P) or only the velocities (-V) observed (sb3_ais/envs/mujoco_pomdp.py,
# docs/pomdp.md). Declared on 2026-12-24 before any of its jobs; its tasks and seeds chose nothing (the selection,
# pomdp_selection_300k, runs on HalfCheetah-P-v5 and Walker2d-V-v5, seeds 0-1).
title: Partially observed MuJoCo, test table (Hopper-P, Ant-P, HalfCheetah-V, Ant-V; seeds 3-7; 300k)
kind: study
description: >
  PPO, PPO with 4 stacked frames, RecurrentPPO, GRU-PPO and AISPPO on four partially observed MuJoCo tasks, seeds 3-7,
  300k steps, the fresh MuJoCo table's evaluation (5 deterministic episodes every 10k steps; a row's score is its
  median over seeds of the last evaluation's mean). Every row on its best-known settings, as in the fresh MuJoCo
  table: a partially observed id takes its base task's entry. PPO and 4-frame PPO: rl-zoo's tuned entry of the base
  task (benchmarks/hyperparams/ppo.yml); on Ant, which rl-zoo has not tuned, PPO on AISPPO's settings (VecNormalize,
  AISPPO's rollout and optimiser values, its 256-256 ReLU actor and critic with log-std -2). RecurrentPPO: AISPPO's
  settings with one LSTM of 256 where AISPPO has its GRU (benchmarks/hyperparams/ppo_lstm_ais_settings.yml).
  GRU-PPO and AISPPO: the base task's shipped entry (sb3_ais/hyperparams); AISPPO's row joined once the selection had
  chosen what it needs on these tasks (nothing: its row was added then, before its first job). Tuning effort differs as
  in the fresh table: PPO's entries are rl-zoo's tuned ones (not on Ant), AISPPO's and GRU-PPO's were chosen on the full
  tasks' seeds 0-2, RecurrentPPO's and Ant's PPO take AISPPO's. Beside each row, the full task's number where the fresh
  MuJoCo table (mujoco_fresh, seeds 3-5, commit 766e508) or mujoco_recurrent_fresh has that row (on Ant, AISPPO's and
  GRU-PPO's from mujoco_entries_fresh, which ran the entry they run): how much of the full-state return the row keeps.
results: benchmarks/results/pomdp_test_300k
seeds: [3, 4, 5, 6, 7]
budget: 300000
eval_freq: 10000
eval_episodes: 5
tasks:
  Hopper-P-v5:
  Ant-P-v5:
  HalfCheetah-V-v5:
  Ant-V-v5:
rows:
  ppo_lstm_ais_settings:
    config: ppo_lstm_ais_settings
    label: RecurrentPPO (AISPPO's settings)
  ppo:
    config: ppo
    label: PPO (rl-zoo's tuned entry)
    tasks: [Hopper-P-v5, HalfCheetah-V-v5]
  ppo_frame_stack_4:
    config: ppo_frame_stack_4
    label: PPO, 4 frames (rl-zoo's tuned entry)
    tasks: [Hopper-P-v5, HalfCheetah-V-v5]
  ppo_on_ais_settings:
    config: ppo
    label: PPO (AISPPO's settings; Ant)
    tasks: [Ant-P-v5, Ant-V-v5]
    overrides:
      - "normalize:True"
      - "n_envs:1"
      - "n_steps:2048"
      - "batch_size:512"
      - "n_epochs:12"
      - "gamma:0.99"
      - "gae_lambda:0.95"
      - "clip_range:0.2"
      - "ent_coef:0.0"
      - "learning_rate:0.00035"
      - "policy_kwargs:dict(log_std_init=-2, ortho_init=False, activation_fn=nn.ReLU, net_arch=dict(pi=[256, 256], vf=[256, 256]))"
  ppo_on_ais_settings_frame_stack_4:
    config: ppo
    label: PPO, 4 frames (AISPPO's settings; Ant)
    tasks: [Ant-P-v5, Ant-V-v5]
    overrides:
      - "frame_stack:4"
      - "normalize:True"
      - "n_envs:1"
      - "n_steps:2048"
      - "batch_size:512"
      - "n_epochs:12"
      - "gamma:0.99"
      - "gae_lambda:0.95"
      - "clip_range:0.2"
      - "ent_coef:0.0"
      - "learning_rate:0.00035"
      - "policy_kwargs:dict(log_std_init=-2, ortho_init=False, activation_fn=nn.ReLU, net_arch=dict(pi=[256, 256], vf=[256, 256]))"
  gru_ppo:
    config: gru_ppo
    label: GRU-PPO (base task's shipped entry)
  # Added on 2026-12-25, before any of its jobs, once pomdp_selection_300k's rule had adopted none of its candidates
  # (latent target 0.91 / 1.08, sequences of 64 1.06 / 0.65, coupled at 0.3 0.87 on HalfCheetah-P-v5): the partially
  # observed ids keep their base task's entry, so AISPPO's row is that entry, as GRU-PPO's.
  ais_ppo:
    config: ais_ppo
    label: AISPPO (base task's shipped entry)
report:
  curves: true
  # The README's verdict, declared on 2026-12-24 before any job: rliable's IQM of (final - random) / (GRU-PPO's median
  # - random) on each task (random: the uniform random policy, benchmarks/random_scores.py; GRU-PPO is the row every
  # task has, PPO's entry differs on Ant) and the probability that an AISPPO run ends above one of the row's, with
  # 95% stratified-bootstrap intervals over the four tasks x five seeds; AISPPO is ahead of a row where that interval
  # lies above 0.5, behind where below, level where it holds 0.5. The AISPPO row is to be called ais_ppo.
  aggregate:
    ours: ais_ppo
    against: [gru_ppo, ppo_lstm_ais_settings]
    normalise_by: gru_ppo
    random_scores: benchmarks/results/random_scores.json
    reading: interval
    # A check of the verdict, not in its place (RESULTS.md's aggregate paragraph), added on 2026-12-25 with seeds 3-4 of
    # GRU-PPO and AISPPO in: a final return is one evaluation of 5 episodes, and RecurrentPPO's Hopper-P-v5 runs
    # switch between standing (about 990) and falling (under 100) from one evaluation to the next.
    checks:
      - score: late
        why: "the mean of the last 5 evaluations, less noisy than the final one"
  # Which kind of hidden state memory pays on, whether 4 stacked frames are enough there, and whether the AIS loss adds
  # to the same GRU (issue "Partially observed continuous control", its findings). Declared on 2026-12-25 before any
  # job of the rows it reads (PPO, 4-frame PPO, GRU-PPO, AISPPO; RecurrentPPO, which had 5 jobs, is not read).
  hidden_state:
    why: >
      Declared before any job of the rows it reads. Per kind of hidden state (its two tasks, five seeds each), per
      question, the probability that a run of the first row ends above one of the second on the same task (rliable's,
      ties half, averaged over the two tasks) with its 95% stratified-bootstrap interval: the first is ahead where the
      interval lies above 0.5, behind where below, level where it holds 0.5. "PPO" is rl-zoo's tuned entry of the base
      task, on Ant PPO on AISPPO's settings (the table's rows), and "4 frames" the same with 4 stacked frames. Memory
      pays where GRU-PPO is ahead of PPO; 4 frames are enough where they are ahead of PPO and GRU-PPO is not ahead of
      them; the AIS loss adds where AISPPO is ahead of GRU-PPO.
    groups:
      Velocities hidden: [Hopper-P-v5, Ant-P-v5]
      Positions hidden: [HalfCheetah-V-v5, Ant-V-v5]
    rows:
      PPO: {Hopper-P-v5: ppo, HalfCheetah-V-v5: ppo, Ant-P-v5: ppo_on_ais_settings, Ant-V-v5: ppo_on_ais_settings}
      4 frames:
        Hopper-P-v5: ppo_frame_stack_4
        HalfCheetah-V-v5: ppo_frame_stack_4
        Ant-P-v5: ppo_on_ais_settings_frame_stack_4
        Ant-V-v5: ppo_on_ais_settings_frame_stack_4
      GRU-PPO: gru_ppo
      AISPPO: ais_ppo
    comparisons:
      memory pays: [GRU-PPO, PPO]
      frames pay: [4 frames, PPO]
      memory beyond frames: [GRU-PPO, 4 frames]
      the AIS loss adds: [AISPPO, GRU-PPO]
  readme_hidden_state: true
  readme_table:  # its last row reads the declared verdict (aggregate's interval)
    job_count: false  # the hidden state's part counts them
    labels:
      ppo_lstm_ais_settings: RecurrentPPO
      ppo: PPO
      ppo_frame_stack_4: PPO 4 frames
      ppo_on_ais_settings: PPO (Ant)
      ppo_on_ais_settings_frame_stack_4: 4 frames (Ant)
      gru_ppo: GRU-PPO
      ais_ppo: AISPPO
  # Hopper's healthy reward (1 a step for not falling) pays ≈1000 for standing still, as on full Hopper-v5 (mujoco_fresh's
  # band, declared there before its fresh jobs). Declared here on 2026-12-24 with three RecurrentPPO jobs finished (two
  # of which ran 1000-step episodes near 990 at most evaluations) and none of the other rows: a description of which
  # runs stood still, beside the verdict above (which it does not change).
  stand_still:
    Hopper-P-v5:
      episode_length: 1000
      returns: [950, 1050]
      why: the healthy reward of 1 a step, earned by not falling and not moving
  # How much of the full task's return each row keeps, beside the same row of the fresh MuJoCo tables (seeds 3-5, run
  # at their own commits, which the table names; no rerun). On Ant-v5 AISPPO's entry changed after mujoco_fresh
  # (detached, then coupled at ais_coef 0.3, the entry the Ant ids take here): its full-task number, and GRU-PPO's
  # beside it, come from mujoco_entries_fresh, which ran that entry on seeds 3-5 at the sb3_ais these rows run (db34ce8).
  # Ant's share is not the hidden state's alone: Ant-v5's observation has 78 contact-force entries (cfrc_ext) that
  # both Ant variants drop (docs/pomdp.md), so a share above 100% there can come from the forces' absence.
  full_task:
    random_scores: benchmarks/results/random_scores.json
    rows:
      ppo: [mujoco_fresh, ppo]
      ppo_on_ais_settings: [mujoco_fresh, ppo_ais_settings]
      gru_ppo: {Ant-v5: [mujoco_entries_fresh, gru_ppo], default: [mujoco_fresh, gru_ppo]}
      ais_ppo: {Ant-v5: [mujoco_entries_fresh, ais_ppo], default: [mujoco_fresh, ais_ppo]}
      ppo_lstm_ais_settings: [mujoco_recurrent_fresh, ppo_lstm_ais_settings]
# The code each row's numbers depend on (benchmarks/code_identity.py). The PPO and RecurrentPPO rows read the
# hyperparameter modules and their own config file, not sb3_ais's AISPPO / GRU-PPO entries (ais_ppo.yml, gru_ppo.yml),
# which the AIS-weight study and this issue's selection may still change: they can run before those choose.
# The RecurrentPPO row's first jobs ran at db7827d; sb3_ais/zoo changed after it (the Optuna sampler keeps the entry's
# policy_kwargs; rl-zoo's train path is the same), so the row resumes at db7827d's snapshot until a rerun of one of its
# jobs at a later commit gives the same numbers (then --allow-code-change, recorded here).
code:
  default: [sb3_ais]
  ppo: &ppo_code
    [sb3_ais/__init__.py, sb3_ais/zoo, sb3_ais/hyperparams/__init__.py, sb3_ais/hyperparams/base_entries.py,
     sb3_ais/hyperparams/normalization.py, sb3_ais/envs, sb3_ais/common/wrappers.py, benchmarks/hyperparams/ppo.yml]
  ppo_frame_stack_4: *ppo_code
  ppo_on_ais_settings: *ppo_code
  ppo_on_ais_settings_frame_stack_4: *ppo_code
  ppo_lstm_ais_settings:
    [sb3_ais/__init__.py, sb3_ais/zoo, sb3_ais/hyperparams/__init__.py, sb3_ais/hyperparams/base_entries.py,
     sb3_ais/hyperparams/normalization.py, sb3_ais/envs, sb3_ais/common/wrappers.py,
     benchmarks/hyperparams/ppo_lstm_ais_settings.yml]
  gru_ppo: [sb3_ais]
