# RecurrentPPO (sb3-contrib, LSTM) for the benchmark. MuJoCo: the paper's PPO settings with one shared LSTM of 256
# (the configuration of the throughput benchmark). Memory tasks: rl-zoo's tuned values (rl_zoo3/hyperparams/ppo_lstm.yml).
Hopper-v5: &paper
  policy: 'MlpLstmPolicy'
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
  policy_kwargs: "dict(log_std_init=0.0, lstm_hidden_size=256, shared_lstm=True, enable_critic_lstm=False, net_arch=dict(pi=[32], vf=[32]))"
HalfCheetah-v5:
  <<: *paper
Walker2d-v5:
  <<: *paper
CartPoleNoVel-v1:
  normalize: true
  n_envs: 8
  n_timesteps: !!float 1e5
  policy: 'MlpLstmPolicy'
  n_steps: 32
  batch_size: 256
  gae_lambda: 0.8
  gamma: 0.98
  n_epochs: 20
  ent_coef: 0.0
  learning_rate: lin_0.001
  clip_range: lin_0.2
  policy_kwargs: "dict(ortho_init=False, activation_fn=nn.ReLU, lstm_hidden_size=64, enable_critic_lstm=True, net_arch=dict(pi=[64], vf=[64]))"
PendulumNoVel-v1:
  normalize: true
  n_envs: 4
  n_timesteps: !!float 1e5
  policy: 'MlpLstmPolicy'
  n_steps: 1024
  gae_lambda: 0.95
  gamma: 0.9
  n_epochs: 10
  ent_coef: 0.0
  learning_rate: !!float 1e-3
  clip_range: 0.2
  use_sde: true
  sde_sample_freq: 4
  policy_kwargs: "dict(ortho_init=False, activation_fn=nn.ReLU, lstm_hidden_size=64, enable_critic_lstm=True, net_arch=dict(pi=[64], vf=[64]))"

# POPGym memory tasks (Morad et al., ICLR 2023; pip install 'sb3-ais[memory]', then --env popgym-...). One shared
# entry for every row of the memory benchmark (PPO, frame-stacked PPO, RecurrentPPO, GRU-PPO, AISPPO): the same
# rollout, discount and optimiser values, so that rows differ by their memory: rl-zoo's memory-task scale (8 envs)
# with SB3's PPO learning rate and a small entropy bonus for the discrete-action tasks, not tuned on these tasks for
# any row. The policy is the shape of rl-zoo's tuned NoVel entries (ReLU, a critic LSTM of its own, 64-unit heads)
# with an LSTM of 128, the size of the GRU methods' z_t.
# Every POPGym id without an entry of its own gets this one (sb3_ais.zoo; popgym_box_actions for continuous actions,
# without the entropy bonus). Discrete observations are given to every row as one-hot vectors
# (sb3_ais.common.wrappers.popgym_observation: what SB3 policies do with them anyway; frame-stacking and RecurrentPPO
# need a Box), with the previous action where POPGym says the observation means nothing without it
# (obs_requires_prev_action: MultiarmedBandit, Battleship, Concentration, MineSweeper).
popgym: &popgym
  policy: 'MlpLstmPolicy'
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
  policy_kwargs: "dict(ortho_init=False, activation_fn=nn.ReLU, lstm_hidden_size=128, enable_critic_lstm=True, net_arch=dict(pi=[64], vf=[64]))"
  env_wrapper:
    - sb3_ais.common.wrappers.popgym_observation
popgym_box_actions:
  <<: *popgym
  ent_coef: 0.0
