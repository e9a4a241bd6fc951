# GRU-PPO baseline hyperparameters for rl-zoo (python -m sb3_ais.zoo train --algo gru_ppo --env ENV).
# Every entry is ais_ppo.yml's entry of the same name without its AIS keys (the ais_* keys, and Humanoid-v5's
# next_state_indices, which only the AIS's next-state head reads), so that the baseline differs from AISPPO only by
# the AIS loss: PPO's gradients alone train the GRU (detach_ais=False, GRU-PPO's own default). The values were chosen
# for AISPPO, not tuned for GRU-PPO. MuJoCo entries: the best configuration of AISPPO's factor study
# (benchmarks/RESULTS.md, "Factor study"): the paper's GRU of 256 with VecNormalize (observations and rewards) and
# tuned PPO's policy settings (initial log-std -2, 256-256 ReLU actor and critic, no orthogonal init); on Hopper-v5 also
# tuned PPO's rollout, minibatch, discount and optimiser values (rl-zoo's Hopper entry) and the actor and critic
# reading (z_t, s_t); on Walker2d-v5 initial log-std 0; on Swimmer-v5 tuned PPO's values. The paper's exact
# configuration is gru_ppo_paper.yml (--conf-file sb3_ais/hyperparams/gru_ppo_paper.yml).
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
  sequence_length: 32
  policy_kwargs: "dict(log_std_init=-2, ortho_init=False, activation_fn=nn.ReLU, gru_hidden_size=256, net_arch=dict(pi=[256, 256], vf=[256, 256]))"

HalfCheetah-v5:
  <<: *mujoco
# Walker2d-v5: ais_ppo.yml's Walker2d entry (initial log-std 0) without the AIS keys.
Walker2d-v5:
  <<: *mujoco
  policy_kwargs: "dict(log_std_init=0.0, ortho_init=False, activation_fn=nn.ReLU, gru_hidden_size=256, net_arch=dict(pi=[256, 256], vf=[256, 256]))"
# Ant-v5: ais_ppo.yml's Ant entry without the AIS keys; detach_ais=False is GRU-PPO's own default, written out as on
# Humanoid-v5.
Ant-v5:
  <<: *mujoco
  policy_kwargs: "dict(log_std_init=-2, ortho_init=False, activation_fn=nn.ReLU, gru_hidden_size=256, net_arch=dict(pi=[256, 256], vf=[256, 256]), detach_ais=False)"
# Swimmer-v5: ais_ppo.yml's Swimmer entry (tuned PPO's values with the default's GRU) without the AIS keys.
Swimmer-v5:
  <<: *mujoco
  n_envs: 4
  n_steps: 1024
  batch_size: 256
  n_epochs: 10
  gamma: 0.9999
  gae_lambda: 0.98
  learning_rate: !!float 6e-4
  policy_kwargs: "dict(gru_hidden_size=256, net_arch=dict(pi=[64, 64], vf=[64, 64]))"
# The paper runs Humanoid with actions in (-0.4, 0.4); gymnasium's Humanoid-v5 action space is already [-0.4, 0.4].
# Humanoid-v5: ais_ppo.yml's Humanoid entry; detach_ais=False is GRU-PPO's own default, written out to keep the two equal.
Humanoid-v5:
  <<: *mujoco
  policy_kwargs: "dict(log_std_init=-2, ortho_init=False, activation_fn=nn.ReLU, gru_hidden_size=256, net_arch=dict(pi=[256, 256], vf=[256, 256]), detach_ais=False)"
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
  policy_kwargs: "dict(log_std_init=-2, ortho_init=False, activation_fn=nn.ReLU, gru_hidden_size=256, net_arch=dict(pi=[256, 256], vf=[256, 256]), actor_critic_input='ais_and_features')"

# Memory tasks (rl-zoo's velocity-masked envs). Not from the paper: chosen here for 1e5-step budgets.
# Without VecNormalize, as ais_ppo.yml: the baseline gets the same preprocessing as AISPPO.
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
# clearly, on RepeatPrevious; the others did not. GRU-PPO takes AISPPO's values (it has no λ), so that the two
# differ by the AIS loss only; detach_ais=False is GRU-PPO's own default, written out as in AISPPO's memory default.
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
  sequence_length: 32
  policy_kwargs: "dict(gru_hidden_size=128, net_arch=dict(pi=[64], vf=[64]), detach_ais=False)"
  env_wrapper:
    - sb3_ais.common.wrappers.popgym_observation
popgym_box_actions:
  <<: *popgym
  ent_coef: 0.0
