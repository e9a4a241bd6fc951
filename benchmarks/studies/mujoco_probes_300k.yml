# Probes of the six-task MuJoCo study (mujoco_300k) on the three tasks where AISPPO lost to a baseline, one change to
# the entry at a time, 300k steps, seeds 0-2, the study's evaluation and folder. Each probe row states its rule,
# written before its jobs ran, and its outcome; those adopted are ais_ppo.yml's entries since, and their jobs are
# AISPPO's rows of the six-task study (its `jobs_of`).
kind: probe
title: MuJoCo probes (300k steps, Swimmer-v5, Walker2d-v5, Humanoid-v5)
description: >
  One change to AISPPO's entry at a time on Swimmer-v5 (a long horizon), Walker2d-v5 and Humanoid-v5 (GRU-PPO ahead),
  the same budget, seeds and evaluation as the six-task study, beside its PPO and GRU-PPO rows. Each probe's rule was
  written before its jobs ran; a probe stopped once its first seeds decided its rule has those seeds only.
results: benchmarks/results/learning_300k
seeds: [0, 1, 2]
budget: 300000
eval_freq: 10000
eval_episodes: 5
tasks:
  Swimmer-v5:
  Walker2d-v5:
  Humanoid-v5:
rows:
  # Swimmer needs a long horizon (rl-zoo's tuned PPO: γ 0.9999, GAE λ 0.98; Franceschetti et al. 2022, "Making
  # Reinforcement Learning Work on Swimmer"); the MuJoCo default has γ 0.99. AISPPO with tuned PPO's two values, from
  # the MuJoCo default.
  ais_ppo_tuned_discount:
    config: ais_ppo_tuned_discount
    label: AISPPO with tuned PPO's γ and GAE λ
    colour: tab:purple
    tasks: [Swimmer-v5]
    rule: >
      ais_ppo.yml's Swimmer entry takes γ 0.9999 and GAE λ 0.98 only if this row's median final return (300k, seeds
      0-2) is above the shipped entry's (then the MuJoCo default) and it is ahead on at least two of the three seeds.
    outcome: >
      Not adopted (27 / 169 / 37, median 37, against the MuJoCo default's 98 / 96 / 63, median 96).
  # Second Swimmer probe, from the other end: every PPO-side value of tuned PPO's Swimmer entry (rl-zoo's values on
  # SB3's PPO defaults: 4 envs x 1024 steps, minibatch 256, 10 epochs, lr 6e-4, γ 0.9999, GAE λ 0.98, initial log-std
  # 0, 64-64 tanh actor and critic, orthogonal init; tanh reaches the AIS predictors too), the GRU and AIS values of the
  # MuJoCo default. If it reaches tuned PPO, the GRU and the AIS loss are not what loses on Swimmer.
  ais_ppo_tuned_ppo_settings:
    config: ais_ppo_tuned_ppo_settings
    label: AISPPO with tuned PPO's settings
    colour: tab:olive
    tasks: [Swimmer-v5]
    rule: >
      As for the tuned discount: ais_ppo.yml's Swimmer entry takes these values if the median final return (300k,
      seeds 0-2) is above the MuJoCo default's and it is ahead on at least two of the three seeds.
    outcome: >
      Adopted (336 / 352 on seeds 0-1 decided it): ais_ppo.yml's Swimmer entry since, and AISPPO's Swimmer row.
  # The MuJoCo default entry on Swimmer, Walker2d and Humanoid: the AISPPO rows until their probes were adopted.
  ais_ppo_mujoco_default:
    config: ais_ppo_mujoco_default
    label: AISPPO, the MuJoCo default entry (the AISPPO row until the task's own entry)
    colour: rosybrown
  # GRU-PPO's default entry on Walker2d-v5 (its GRU-PPO row until gru_ppo.yml's Walker2d entry), one seed.
  gru_ppo_mujoco_default:
    config: gru_ppo_mujoco_default
    label: GRU-PPO, the MuJoCo default entry (the GRU-PPO row until the task's own entry)
    colour: peru
    tasks: [Walker2d-v5]
    seeds: [0]
  # Third Swimmer probe, after the second reached tuned PPO's level (seed 0 at 140k): is a long discount plus tuned
  # PPO's exploration enough? The tuned discount with SB3's initial log-std 0 (tuned PPO's) instead of the default's
  # -2, all else the MuJoCo default's. Two seeds: an explanation, not an entry (no rule).
  ais_ppo_tuned_discount_log_std_0:
    config: ais_ppo_tuned_discount_log_std_0
    label: AISPPO with tuned PPO's γ, GAE λ and initial log-std 0
    colour: tab:cyan
    tasks: [Swimmer-v5]
    seeds: [0, 1]
  # Humanoid-v5: GRU-PPO (the same settings, PPO's gradients train the GRU, no AIS loss) beat AISPPO on every seed
  # (590 / 572 / 698 vs 550 / 505 / 528). Is the AIS loss or the detached GRU the difference (as on POPGym's
  # CountRecall)? The shipped entry with detach_ais=False, nothing else changed. Then the same question on Walker2d-v5,
  # after its entry took initial log-std 0: GRU-PPO beat AISPPO on the median (3188 / 2160 / 1095, median 2160, against
  # 904 / 3975 / 1749, median 1749).
  ais_ppo_undetached_mujoco:
    config: ais_ppo_undetached_mujoco
    label: AISPPO with PPO's gradients into the GRU (detach_ais=False)
    colour: tab:pink
    tasks: [Humanoid-v5, Walker2d-v5]
    rule: >
      Humanoid-v5: ais_ppo.yml's Humanoid entry takes detach_ais=False if this row's median final return (300k, seeds
      0-2) is above the shipped entry's (528) and it is ahead on at least two of three seeds; either way the row says
      which of the two the loss came from. Walker2d-v5: the Walker2d entry takes detach_ais=False if the median final
      return is above 1749 and it is ahead on at least two of the three seeds.
    outcome: >
      Humanoid-v5: adopted (552 / 499 / 551, median 551). Walker2d-v5: not adopted (1171 / 3777 / 844, median 1171;
      ahead on seed 0 only).
  # Walker2d-v5: AISPPO (the MuJoCo default: 2048-step rollouts, PPO on 4 minibatches x 12 epochs) lags tuned PPO for
  # most of the 300k steps (near 260 for 100k steps) and draws level only at the end (989 vs 967). Tuned PPO updates on
  # 512-step rollouts in minibatches of 32 for 20 epochs, 27 times as many PPO steps per environment step; on Hopper
  # taking those values (the AIS on its own 512-step minibatches) was what made AISPPO stand. The MuJoCo default with
  # tuned PPO's Walker2d rollout, minibatch, epoch and optimiser values, the nets unchanged.
  ais_ppo_tuned_rollout:
    config: ais_ppo_tuned_rollout
    label: AISPPO with tuned PPO's rollout and optimiser values
    colour: tab:brown
    tasks: [Walker2d-v5]
    seeds: [0, 1]
    rule: >
      ais_ppo.yml's Walker2d entry takes these values if this row's median final return (300k, seeds 0-2) is above the
      shipped entry's (989) and it is ahead on at least two of three seeds (1127 / 581 / 989).
    outcome: >
      Not adopted (578 / 832 on seeds 0-1 decided it: two of three below 989; seed 2 not run).
  # Second Walker2d-v5 probe, after the first rose earlier but ended lower (seed 0: 578 vs 1127): the default's curve
  # sits near 260 (the walker falls after ~200 steps) for 100k steps, tuned PPO's does not. Tuned PPO keeps SB3's
  # initial log-std 0 (action std 1); the default starts at -2 (std 0.14). Too little exploration early? The shipped
  # entry with initial log-std 0, nothing else changed.
  ais_ppo_log_std_0:
    config: ais_ppo_log_std_0
    label: AISPPO with initial log-std 0
    colour: tab:cyan
    tasks: [Walker2d-v5]
    rule: >
      As for the first Walker2d probe: the Walker2d entry takes it if the median final return (300k, seeds 0-2) is
      above 989 and it is ahead on at least two of three seeds.
    outcome: >
      Adopted (904 / 3975 / 1749, median 1749): ais_ppo.yml's Walker2d entry since, and AISPPO's Walker2d row.
  # Second Humanoid-v5 probe: GRU-PPO still ahead of the shipped entry on every seed (590 / 572 / 698 vs 552 / 499 /
  # 551). Humanoid-v5's 348 observation entries are qpos[2:] and qvel (45: the simulator's state without the x-y
  # position), then 303 quantities computed from that state; the next-state head has to predict all 348, so the
  # transition loss is mostly about the derived ones. The shipped entry with the next-state target restricted to the
  # 45 state entries, nothing else changed.
  ais_ppo_state_target:
    config: ais_ppo_state_target
    label: AISPPO predicting the next qpos and qvel only (next_state_indices)
    colour: darkgoldenrod
    tasks: [Humanoid-v5]
    rule: >
      ais_ppo.yml's Humanoid entry takes next_state_indices=list(range(45)) if this row's median final return (300k,
      seeds 0-2) is above the shipped entry's (551) and it is ahead of it on at least two of the three seeds.
    outcome: >
      Adopted (557 / 692 on seeds 0-1 decided it; seed 2: 582): ais_ppo.yml's Humanoid entry since, and AISPPO's
      Humanoid row.
  # Third Humanoid-v5 probe: with the state-only target the shipped entry is still behind GRU-PPO on two of three
  # seeds (557 / 692 / 582 against 590 / 572 / 698). With detach_ais=False PPO's gradients into the GRU are stepped by
  # the AIS optimiser, at ais_learning_rate (1.5e-3, 4.3 times GRU-PPO's 3.5e-4) and unclipped (GRU-PPO clips at 0.5).
  # The first of the two: the shipped entry with ais_learning_rate equal to its PPO learning_rate.
  ais_ppo_matched_lr:
    config: ais_ppo_matched_lr
    label: AISPPO with the AIS optimiser at PPO's learning rate (the GRU stepped as GRU-PPO's)
    colour: tab:gray
    tasks: [Humanoid-v5]
    seeds: [0, 1]
    rule: >
      ais_ppo.yml's Humanoid entry takes ais_learning_rate 3.5e-4 if this row's median final return (300k, seeds 0-2)
      is above the shipped entry's (582) and it is ahead of it on at least two of the three seeds.
    outcome: >
      Not adopted (560 / 576 on seeds 0-1 decided it: both below 582, so the median cannot pass it; seed 2 was
      stopped).
  # The six-task study's rows, for reference (its jobs).
  ppo:
    config: ppo
    label: PPO (MLP), from the six-task study
    results_from: {default: benchmarks/results/learning_300k}
  gru_ppo:
    config: gru_ppo
    label: GRU-PPO, from the six-task study
    results_from: {default: benchmarks/results/learning_300k}
outcome: >
  Adopted: tuned PPO's settings on Swimmer-v5, initial log-std 0 on Walker2d-v5, detach_ais=False and then the
  state-only next-state target on Humanoid-v5. Not adopted: the tuned discount (Swimmer-v5), detach_ais=False on
  Walker2d-v5, tuned PPO's rollout values (Walker2d-v5), the AIS optimiser at PPO's learning rate (Humanoid-v5).
