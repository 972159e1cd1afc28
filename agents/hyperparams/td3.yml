# rl-zoo3 format.
# Source of the random-family entries: SB3's TD3 defaults with rl-zoo3's Gaussian action noise of std 0.1 (its
# Pendulum entry), 4 envs, a 1e5 buffer, 2,000 warm-up steps and a 1e5-step budget (not tuned).
WindGrid/TwoAreaRandom-v0: &two_area
  n_envs: 4
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  learning_rate: !!float 1e-3
  buffer_size: 100000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  noise_type: 'normal'
  noise_std: 0.1
WindGrid/ZhangdongRandom-v0: &zhangdong
  n_envs: 4
  n_timesteps: !!float 1e5
  policy: 'MlpPolicy'
  learning_rate: !!float 1e-3
  buffer_size: 100000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  noise_type: 'normal'
  noise_std: 0.1
# The fixed paper scenarios (--train-on scenario). Source: rl-zoo3's TD3 entry for Pendulum (hyperparams/td3.yml
# of DLR-RM/rl-baselines3-zoo: Gaussian action noise of std 0.1, learning_starts 1000, SB3's other defaults), with
# 5e4 steps (95 episodes).
# Departure: 4 envs instead of 1 (one gradient step per vector step, i.e. per 4 env steps): with 1 env a
# 2e4-step training ran at 11 env steps/s on 2 shared cores (30 min); with 4 envs at ~200 env steps/s.
WindGrid/TwoArea-v0: &scenario
  n_envs: 4
  n_timesteps: !!float 5e4
  policy: 'MlpPolicy'
  noise_type: 'normal'
  noise_std: 0.1
  learning_starts: 1000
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
