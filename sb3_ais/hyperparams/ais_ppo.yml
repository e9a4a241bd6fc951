# AISPPO hyperparameters for rl-zoo (python -m sb3_ais.zoo train --algo ais_ppo --env ENV).
# MuJoCo entries: the best configuration of the factor study (benchmarks/RESULTS.md, "Factor study"): the paper's GRU
# and AIS settings (GRU 256, AIS Adam 1.5e-3, lambda 0.3, MMD energy) with VecNormalize (observations and rewards) and
# tuned PPO's policy settings (initial log-std -2, 256-256 ReLU actor and critic, no orthogonal init); on Hopper-v5 also
# tuned PPO's rollout, minibatch, discount and optimiser values (rl-zoo's Hopper entry), the actor and critic reading
# (z_t, s_t), and the AIS on its own 512-step minibatches for 12 epochs; on Walker2d-v5 initial log-std 0, on Ant-v5
# the AIS loss in PPO's step at weight 0.3, on Humanoid-v5 PPO's gradients into the GRU and a next-state target of
# qpos and qvel only, on Swimmer-v5 tuned PPO's values (their entries below say why). The paper's exact configuration
# is ais_ppo_paper.yml (--conf-file sb3_ais/hyperparams/ais_ppo_paper.yml).
default: &mujoco
  policy: 'AISGRUPolicy'
  n_timesteps: !!float 1e6
  normalize: true
  n_envs: 1
  n_steps: 2048
  batch_size: 512
  n_epochs: 12
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  learning_rate: !!float 3.5e-4
  ais_learning_rate: !!float 1.5e-3
  ais_lambda: 0.3
  ais_ipm: 'mmd_energy'
  sequence_length: 32
  policy_kwargs: "dict(log_std_init=-2, ortho_init=False, activation_fn=nn.ReLU, gru_hidden_size=256, net_arch=dict(pi=[256, 256], vf=[256, 256]))"

HalfCheetah-v5:
  <<: *mujoco
# Walker2d-v5: the default with SB3's initial log-std 0 (action std 1, as tuned PPO's Walker2d entry) instead of -2. With
# -2 AISPPO's walker kept falling after ~200 steps for its first ~100k steps; this entry passed the rule fixed before
# its runs (benchmarks/RESULTS.md; benchmarks/learning.py ais_ppo_log_std_0).
Walker2d-v5:
  <<: *mujoco
  policy_kwargs: "dict(log_std_init=0.0, ortho_init=False, activation_fn=nn.ReLU, gru_hidden_size=256, net_arch=dict(pi=[256, 256], vf=[256, 256]))"
# Ant-v5: the default with the AIS loss in PPO's step (detach_ais=False, one step on L_PPO + 0.3 L_AIS): ais_weight's
# rule (benchmarks/studies/ais_weight.yml; seeds 0-1, 300k, median final return) took its best coupled weight, 0.3
# (3346), over the detached default (2405; more than 10% above), and it is more than 10% above GRU-PPO's 1434. Two
# seeds that chose it, with seeds far apart (detached 1434 and 3377): not yet measured on fresh seeds.
Ant-v5:
  <<: *mujoco
  ais_coef: 0.3
  policy_kwargs: "dict(log_std_init=-2, ortho_init=False, activation_fn=nn.ReLU, gru_hidden_size=256, net_arch=dict(pi=[256, 256], vf=[256, 256]), detach_ais=False)"
# Swimmer-v5: tuned PPO's values (rl-zoo's Swimmer entry on SB3's PPO defaults: 4 envs x 1024 steps, minibatch 256,
# 10 epochs, lr 6e-4, γ 0.9999, GAE λ 0.98, 64-64 tanh nets, initial log-std 0) with the default's GRU and AIS (its AIS
# update on 512-step minibatches for 12 epochs). With the default AISPPO reached 96 at 300k against tuned PPO's 346;
# this entry passed the rule fixed before its runs (benchmarks/RESULTS.md; benchmarks/learning.py
# ais_ppo_tuned_ppo_settings).
Swimmer-v5:
  <<: *mujoco
  n_envs: 4
  n_steps: 1024
  batch_size: 256
  n_epochs: 10
  gamma: 0.9999
  gae_lambda: 0.98
  learning_rate: !!float 6e-4
  ais_batch_size: 512
  ais_n_epochs: 12
  policy_kwargs: "dict(gru_hidden_size=256, net_arch=dict(pi=[64, 64], vf=[64, 64]))"
# The paper runs Humanoid with actions in (-0.4, 0.4); gymnasium's Humanoid-v5 action space is already [-0.4, 0.4].
# Humanoid-v5: the default with PPO's gradients reaching the GRU as well as the AIS loss (detach_ais=False, one step on
# L_PPO + ais_coef * L_AIS at the coupled mode's default ais_coef 1: chosen by ais_weight.yml on seeds 0-1, median final
# 678 against 602 for ais_coef 3, 582 for 0.1, 579 for 0.3 and 524 detached; GRU-PPO's 622 is within 10%, so the AIS
# loss is not shown to pay here), and the next-state head predicting the 45 state entries of the observation (qpos[2:],
# qvel), not the 303 quantities computed from them. Each passed the rule fixed before its runs (benchmarks/RESULTS.md;
# benchmarks/learning.py ais_ppo_undetached_mujoco, then ais_ppo_state_target).
Humanoid-v5:
  <<: *mujoco
  policy_kwargs: "dict(log_std_init=-2, ortho_init=False, activation_fn=nn.ReLU, gru_hidden_size=256, net_arch=dict(pi=[256, 256], vf=[256, 256]), detach_ais=False, next_state_indices=list(range(45)))"
Hopper-v5:
  <<: *mujoco
  n_steps: 512
  batch_size: 32
  n_epochs: 5
  gamma: 0.999
  gae_lambda: 0.99
  learning_rate: !!float 9.80828e-05
  ent_coef: 0.00229519
  max_grad_norm: 0.7
  vf_coef: 0.835671
  ais_batch_size: 512
  ais_n_epochs: 12
  policy_kwargs: "dict(log_std_init=-2, ortho_init=False, activation_fn=nn.ReLU, gru_hidden_size=256, net_arch=dict(pi=[256, 256], vf=[256, 256]), actor_critic_input='ais_and_features')"

# Memory tasks (rl-zoo's velocity-masked envs). Not from the paper: chosen here for 1e5-step budgets.
# CartPoleNoVel-v1 without VecNormalize: in benchmarks/RESULTS.md (3 seeds, 1e5 steps) AISPPO reached 500 / 343 / 500
# without it and 162-221 with it (normalised reward and observation targets keep moving under the AIS loss).
CartPoleNoVel-v1:
  policy: 'AISGRUPolicy'
  n_timesteps: !!float 1e5
  normalize: false
  n_envs: 8
  n_steps: 128
  batch_size: 256
  n_epochs: 10
  gamma: 0.98
  gae_lambda: 0.8
  clip_range: lin_0.2
  ent_coef: 0.0
  learning_rate: lin_0.001
  ais_learning_rate: !!float 3e-3
  ais_lambda: 0.3
  sequence_length: 32
  policy_kwargs: "dict(gru_hidden_size=64, net_arch=dict(pi=[64], vf=[64]))"

PendulumNoVel-v1:
  policy: 'AISGRUPolicy'
  n_timesteps: !!float 1e5
  normalize: true
  n_envs: 4
  n_steps: 512
  batch_size: 256
  n_epochs: 10
  gamma: 0.9
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  learning_rate: !!float 1e-3
  ais_learning_rate: !!float 3e-3
  ais_lambda: 0.3
  use_sde: true
  sde_sample_freq: 4
  sequence_length: 32
  policy_kwargs: "dict(gru_hidden_size=64, net_arch=dict(pi=[64], vf=[64]))"

MountainCarContinuousNoVel-v0:
  policy: 'AISGRUPolicy'
  n_timesteps: !!float 3e5
  normalize: true
  n_envs: 1
  n_steps: 1024
  batch_size: 256
  n_epochs: 10
  gamma: 0.9999
  gae_lambda: 0.9
  clip_range: 0.1
  ent_coef: 0.0
  learning_rate: !!float 7.77e-05
  ais_learning_rate: !!float 1e-3
  ais_lambda: 0.3
  use_sde: true
  sde_sample_freq: 8
  sequence_length: 32
  policy_kwargs: "dict(log_std_init=0.0, gru_hidden_size=64, net_arch=dict(pi=[64], vf=[64]))"

# POPGym memory tasks (Morad et al., ICLR 2023; pip install 'sb3-ais[memory]', then --env popgym-...). One shared
# entry for every row of the memory benchmark (PPO, frame-stacked PPO, RecurrentPPO, GRU-PPO, AISPPO): the same
# rollout, discount and optimiser values, so that rows differ by their memory: rl-zoo's memory-task scale (8 envs)
# with SB3's PPO learning rate and a small entropy bonus for the discrete-action tasks, not tuned on these tasks. The
# AIS values were chosen on these tasks (benchmarks/RESULTS.md, "POPGym selection"; make benchmark-memory-selection):
# against λ 0.7, (z_t, s_t) input and sequences of 64, one change at a time on RepeatPrevious, PositionOnlyCartPole
# and NoisyPositionOnlyPendulum (200k steps, 2 seeds), λ 0.7 was the one change that beat the first entry (λ 0.3)
# clearly, on RepeatPrevious; the others did not. The memory default since (memory_selection to memory_selection_5,
# six POPGym tasks and the NoVel tasks, seeds 0-1, one change at a time and then the two adopted ones together, each
# rule written before its jobs): PPO's gradients into the GRU as well, the AIS at PPO's rate (round 3: POPGym score
# 0.209 against 0.144), and the reward head's targets standardised (round 4: 0.203 alone; POPGym's rewards are
# ±1/episode length, so the reward term was 0.3% of the AIS loss); together (round 5) 0.254, CountRecallEasy −0.30
# against −0.83. GRU-PPO's entry is this one without the AIS keys. Those rounds ran the two-optimiser coupled update;
# since issue 49 the coupled mode is one step on L_PPO + ais_coef * L_AIS. Its weight, 3, is the AIS-weight study's
# (benchmarks/studies/ais_weight.yml, seeds 0-1 of the same tasks): the AIS loss did not pay there. Its rule picks 0
# (GRU-PPO) because no weight's mean MMER gain over GRU-PPO reached its +0.02 margin (3: +0.018, 1: +0.017, 0.3:
# -0.001, 0.1: -0.012, detached: -0.039), and 3 also fails its CartPoleNoVel guard (309 against 481). Weight 3 is
# the top candidate, which the rule gives AISPPO's rows, so that AISPPO stays the AIS loss at its best-scoring weight.
# Every POPGym id without an entry of its own gets this one (sb3_ais.zoo; popgym_box_actions for continuous actions,
# without the entropy bonus). Discrete observations are given to every row as one-hot vectors
# (sb3_ais.common.wrappers.popgym_observation: what SB3 policies do with them anyway; frame-stacking and RecurrentPPO
# need a Box), with the previous action where POPGym says the observation means nothing without it
# (obs_requires_prev_action: MultiarmedBandit, Battleship, Concentration, MineSweeper and the Labyrinth tasks).
popgym: &popgym
  policy: 'AISGRUPolicy'
  n_timesteps: !!float 5e5
  normalize: "dict(norm_obs=False, norm_reward=True)"
  n_envs: 8
  n_steps: 128
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.01
  learning_rate: !!float 3e-4
  ais_learning_rate: !!float 3e-4
  ais_lambda: 0.7
  ais_standardize_rewards: true
  sequence_length: 32
  ais_coef: 3.0
  policy_kwargs: "dict(gru_hidden_size=128, net_arch=dict(pi=[64], vf=[64]), detach_ais=False)"
  env_wrapper:
    - sb3_ais.common.wrappers.popgym_observation
popgym_box_actions:
  <<: *popgym
  ent_coef: 0.0
