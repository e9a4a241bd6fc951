# The paper's exact configuration, one flag away from the shipped defaults:
#   python -m sb3_ais.zoo train --algo ais_ppo --env Hopper-v5 --conf-file sb3_ais/hyperparams/ais_ppo_paper.yml
# (the shipped ais_ppo.yml MuJoCo entries are the best configuration of the factor study in
# benchmarks/RESULTS.md). The memory-task entries are the same as in ais_ppo.yml.
# AISPPO hyperparameters for rl-zoo (python -m sb3_ais.zoo train --algo ais_ppo --env ENV).
# MuJoCo entries: the paper's table "Hyperparameters" (Patil, Mahajan, Precup): Adam, gamma 0.99, log_std_init 0.0,
# 12 PPO epochs, clip 0.2, no entropy bonus, batch 512, rollout 2048; GRU 256 with step size 1.5e-3 and lambda 0.3;
# actor with one hidden layer of 32 and step size 3.5e-4. Observations are not normalised (the paper does not
# pre-process the environments).
default: &paper
  policy: 'AISGRUPolicy'
  n_timesteps: !!float 1e6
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
  policy_kwargs: "dict(log_std_init=0.0, gru_hidden_size=256, net_arch=dict(pi=[32], vf=[32]))"

HalfCheetah-v5:
  <<: *paper
Hopper-v5:
  <<: *paper
Walker2d-v5:
  <<: *paper
Ant-v5:
  <<: *paper
Swimmer-v5:
  <<: *paper
# The paper runs Humanoid with actions in (-0.4, 0.4); gymnasium's Humanoid-v5 action space is already [-0.4, 0.4].
Humanoid-v5:
  <<: *paper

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
# POPGym (the paper has no memory tasks): the shipped ais_ppo.yml's shared memory entries, unchanged, so that every
# popgym-* id gets them with this file too (tests/test_shipped_settings.py checks they stay equal).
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
