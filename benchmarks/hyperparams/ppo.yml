# Stock PPO (MLP) for the benchmark. MuJoCo: rl-zoo's tuned values for the -v4 tasks (rl_zoo3/hyperparams/ppo.yml,
# rl-zoo3 2.9), used unchanged for -v5. Memory tasks: rl-zoo's tuned CartPole-v1 / Pendulum-v1 PPO values.
Hopper-v5:
  normalize: true
  n_envs: 1
  policy: 'MlpPolicy'
  n_timesteps: !!float 1e6
  batch_size: 32
  n_steps: 512
  gamma: 0.999
  learning_rate: !!float 9.80828e-05
  ent_coef: 0.00229519
  clip_range: 0.2
  n_epochs: 5
  gae_lambda: 0.99
  max_grad_norm: 0.7
  vf_coef: 0.835671
  policy_kwargs: "dict(log_std_init=-2, ortho_init=False, activation_fn=nn.ReLU, net_arch=dict(pi=[256, 256], vf=[256, 256]))"
HalfCheetah-v5:
  normalize: true
  n_envs: 1
  policy: 'MlpPolicy'
  n_timesteps: !!float 1e6
  batch_size: 64
  n_steps: 512
  gamma: 0.98
  learning_rate: !!float 2.0633e-05
  ent_coef: 0.000401762
  clip_range: 0.1
  n_epochs: 20
  gae_lambda: 0.92
  max_grad_norm: 0.8
  vf_coef: 0.58096
  policy_kwargs: "dict(log_std_init=-2, ortho_init=False, activation_fn=nn.ReLU, net_arch=dict(pi=[256, 256], vf=[256, 256]))"
# Walker2d-v4 and Humanoid-v4: rl-zoo's tuned entries (Humanoid's n_timesteps is rl-zoo's 1e7; the benchmark sets -n).
Walker2d-v5:
  normalize: true
  n_envs: 1
  policy: 'MlpPolicy'
  n_timesteps: !!float 1e6
  batch_size: 32
  n_steps: 512
  gamma: 0.99
  learning_rate: !!float 5.05041e-05
  ent_coef: 0.000585045
  clip_range: 0.1
  n_epochs: 20
  gae_lambda: 0.95
  max_grad_norm: 1
  vf_coef: 0.871923
Humanoid-v5:
  normalize: true
  n_envs: 1
  policy: 'MlpPolicy'
  n_timesteps: !!float 1e7
  batch_size: 256
  n_steps: 512
  gamma: 0.95
  learning_rate: !!float 3.56987e-05
  ent_coef: 0.00238306
  clip_range: 0.3
  n_epochs: 5
  gae_lambda: 0.9
  max_grad_norm: 2
  vf_coef: 0.431892
  policy_kwargs: "dict(log_std_init=-2, ortho_init=False, activation_fn=nn.ReLU, net_arch=dict(pi=[256, 256], vf=[256, 256]))"
# Swimmer-v4: rl-zoo's tuned entry (on its MuJoCo defaults: VecNormalize, SB3's PPO defaults otherwise).
Swimmer-v5:
  normalize: true
  n_envs: 4
  policy: 'MlpPolicy'
  n_timesteps: !!float 1e6
  n_steps: 1024
  batch_size: 256
  gamma: 0.9999
  learning_rate: !!float 6e-4
  gae_lambda: 0.98
# Ant-v4: rl-zoo has no tuned entry (its tuned Ant values are commented out); its MuJoCo defaults: VecNormalize and
# SB3's PPO defaults (n_steps 2048, batch 64, 10 epochs, lr 3e-4, 64-64 tanh).
Ant-v5:
  normalize: true
  policy: 'MlpPolicy'
  n_timesteps: !!float 1e6
CartPoleNoVel-v1:
  normalize: true
  n_envs: 8
  policy: 'MlpPolicy'
  n_timesteps: !!float 1e5
  n_steps: 32
  batch_size: 256
  gae_lambda: 0.8
  gamma: 0.98
  n_epochs: 20
  ent_coef: 0.0
  learning_rate: lin_0.001
  clip_range: lin_0.2
PendulumNoVel-v1:
  normalize: true
  n_envs: 4
  policy: 'MlpPolicy'
  n_timesteps: !!float 1e5
  n_steps: 1024
  gae_lambda: 0.95
  gamma: 0.9
  n_epochs: 10
  ent_coef: 0.0
  learning_rate: !!float 1e-3
  clip_range: 0.2
  use_sde: true
  sde_sample_freq: 4

# POPGym memory tasks (Morad et al., ICLR 2023; pip install 'sb3-ais[memory]', then --env popgym-...). One shared
# entry for every row of the memory benchmark (PPO, frame-stacked PPO, RecurrentPPO, GRU-PPO, AISPPO): the same
# rollout, discount and optimiser values, so that rows differ by their memory: rl-zoo's memory-task scale (8 envs)
# with SB3's PPO learning rate and a small entropy bonus for the discrete-action tasks, not tuned on these tasks for
# any row. Frame-stacked PPO is this entry with rl-zoo's frame_stack (VecFrameStack; benchmarks/learning.py,
# ppo_frame_stack_<k>).
# Every POPGym id without an entry of its own gets this one (sb3_ais.zoo; popgym_box_actions for continuous actions,
# without the entropy bonus). Discrete observations are given to every row as one-hot vectors
# (sb3_ais.common.wrappers.popgym_observation: what SB3 policies do with them anyway; frame-stacking and RecurrentPPO
# need a Box), with the previous action where POPGym says the observation means nothing without it
# (obs_requires_prev_action: MultiarmedBandit, Battleship, Concentration, MineSweeper).
popgym: &popgym
  policy: 'MlpPolicy'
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
  env_wrapper:
    - sb3_ais.common.wrappers.popgym_observation
popgym_box_actions:
  <<: *popgym
  ent_coef: 0.0
