# RecurrentPPO (sb3-contrib) on equal settings with AISPPO's shipped MuJoCo entries (sb3_ais/hyperparams/ais_ppo.yml):
# the same VecNormalize (observations and rewards), rollout, minibatch, epoch, discount and optimiser values, the same
# actor and critic (256-256 ReLU, no orthogonal init, the entry's initial log-std), and one LSTM of 256 shared by
# actor and critic where AISPPO has its GRU of 256. What RecurrentPPO cannot take: the AIS loss, and Hopper-v5's
# actor_critic_input='ais_and_features' (sb3-contrib's heads read the LSTM output only). The rows of the paper's
# settings (no VecNormalize, [32] tanh heads, log-std 0) are ppo_lstm.yml's.
HalfCheetah-v5: &ais_settings
  policy: 'MlpLstmPolicy'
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
  policy_kwargs: "dict(log_std_init=-2, ortho_init=False, activation_fn=nn.ReLU, lstm_hidden_size=256, shared_lstm=True, enable_critic_lstm=False, net_arch=dict(pi=[256, 256], vf=[256, 256]))"
Walker2d-v5:
  <<: *ais_settings
  policy_kwargs: "dict(log_std_init=0.0, ortho_init=False, activation_fn=nn.ReLU, lstm_hidden_size=256, shared_lstm=True, enable_critic_lstm=False, net_arch=dict(pi=[256, 256], vf=[256, 256]))"
Hopper-v5:
  <<: *ais_settings
  n_steps: 512
  batch_size: 32
  n_epochs: 5
  gamma: 0.999
  gae_lambda: 0.99
  learning_rate: !!float 9.80828e-05
  ent_coef: 0.00229519
  max_grad_norm: 0.7
  vf_coef: 0.835671
# Ant-v5: AISPPO's Ant entry is its MuJoCo default, whose settings are HalfCheetah's (the partially observed Ant
# tasks, Ant-P-v5 and Ant-V-v5, take this entry: issue 50).
Ant-v5:
  <<: *ais_settings
