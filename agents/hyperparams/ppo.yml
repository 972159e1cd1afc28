# rl-zoo3 format (one entry per env id). Trained through the native vector env (agents/train_sb3.py).
# Source of the random-family entries: SB3's PPO defaults (learning_rate 3e-4, gamma 0.99, gae_lambda 0.95,
# n_epochs 10, clip_range 0.2, ent_coef 0) with 16 envs x 256 steps per rollout for the native vector env and a
# 3e5-step budget (not tuned).
WindGrid/TwoAreaRandom-v0: &two_area
  n_envs: 16
  n_timesteps: !!float 3e5
  policy: 'MlpPolicy'
  n_steps: 256
  batch_size: 256
  gae_lambda: 0.95
  gamma: 0.99
  n_epochs: 10
  ent_coef: 0.0
  learning_rate: !!float 3e-4
  clip_range: 0.2
WindGrid/ZhangdongRandom-v0: &zhangdong
  n_envs: 16
  n_timesteps: !!float 3e5
  policy: 'MlpPolicy'
  n_steps: 256
  batch_size: 256
  gae_lambda: 0.95
  gamma: 0.99
  n_epochs: 10
  ent_coef: 0.0
  learning_rate: !!float 3e-4
  clip_range: 0.2
# The fixed paper scenarios (--train-on scenario: training on the scenario itself, the analogue of the online
# protocol). Source: rl-zoo3's tuned PPO entry for Pendulum-v1 (hyperparams/ppo.yml of DLR-RM/rl-baselines3-zoo:
# n_envs 4, n_steps 1024, gae_lambda 0.95, n_epochs 10, ent_coef 0, learning_rate 1e-3, clip_range 0.2, gSDE with
# sde_sample_freq 4, 1e5 steps), a continuous-control task of similar size, with one change: gamma 0.99 instead of
# 0.9 (Pendulum's 10-step horizon is 0.2 s here, a seventh of the 1.4 s tie-power period; 0.99 reaches 2 s).
WindGrid/TwoArea-v0: &scenario
  n_envs: 4
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  n_steps: 1024
  gae_lambda: 0.95
  gamma: 0.99
  n_epochs: 10
  ent_coef: 0.0
  learning_rate: !!float 1e-3
  clip_range: 0.2
  use_sde: True
  sde_sample_freq: 4
WindGrid/TwoAreaWeak-v0: *scenario
WindGrid/Zhangdong-v0: *scenario
WindGrid/TwoAreaWECC-v0: *scenario  # Scenario I with the WECC plant: the same spaces and reward
WindGrid/IEEE39Wind-v0: *scenario  # the 39-bus farms: the fixed-scenario entry (not tuned for 3 actions, 24 observations)
WindGrid/IEEE39WindRandom-v0: *two_area  # its random faults: the random-family entry (not tuned)
# the -v1 ids (the simulator's step schedule): the same settings as their -v0
WindGrid/TwoAreaRandom-v1: *two_area
WindGrid/ZhangdongRandom-v1: *zhangdong
WindGrid/TwoArea-v1: *scenario
WindGrid/TwoAreaWeak-v1: *scenario
WindGrid/Zhangdong-v1: *scenario
