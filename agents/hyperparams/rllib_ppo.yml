# RLlib PPO (new API stack: RLModule + Learner, EnvRunners + ConnectorV2), one entry per env id; read by
# agents/train_rllib.py (keys are PPOConfig arguments: env_runners(...), training(...), rl_module(...)).
# Source: RLlib's tuned example for Pendulum-v1, rllib/tuned_examples/ppo/pendulum_ppo.py of ray-project/ray
# (train_batch_size_per_learner 1024, minibatch_size 128, lr 2e-4, gamma 0.95, lambda 0.5, fcnet_activation relu,
# RLlib's PPO defaults otherwise: num_epochs 30, clip_param 0.3, vf_clip_param 10, kl_coeff 0.2, entropy_coeff 0,
# fcnet_hiddens [256, 256]; 2 env runners x 20 envs; 4e5 steps to a return of -300), a continuous-control task of
# similar size, with three changes:
#  - gamma 0.99 instead of 0.95 (as in ppo.yml: Pendulum's horizon of ~20 steps is 0.4 s here, a third of the
#    1.4 s tie-power period; 0.99 reaches 2 s);
#  - 1 env runner x 16 sub-envs of the native vector env (one engine call for 16 systems, as ppo.yml's random
#    entries), for a 2-core machine; more runners on a cluster with --num-env-runners;
#  - no MeanStdFilter connector: the observations are already scaled to O(1) by the env, and a filter's running
#    statistics would have to travel with the policy into the evaluation (which uses the Gymnasium API alone).
# The budget is ppo.yml's random-family budget (3e5 steps; not tuned).
WindGrid/TwoAreaRandom-v0: &two_area
  n_timesteps: !!float 3e5
  num_env_runners: 1
  num_envs_per_env_runner: 16
  train_batch_size_per_learner: 1024
  minibatch_size: 128
  num_epochs: 30
  lr: !!float 2e-4
  gamma: 0.99
  lambda_: 0.5
  clip_param: 0.3
  vf_clip_param: 10.0
  fcnet_hiddens: [256, 256]
  fcnet_activation: relu
WindGrid/ZhangdongRandom-v0: *two_area
# the -v1 ids (the simulator's step schedule): the same settings as their -v0
WindGrid/TwoAreaRandom-v1: *two_area
WindGrid/ZhangdongRandom-v1: *two_area
