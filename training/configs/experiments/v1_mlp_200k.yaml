# Experiment v1 of training/EXPERIMENTS.md (the resolved config of that run): an MLP actor,
# plain PPO, the training store set, 200k steps. Superseded by the pointer actor (v2).
darkstore/DarkStore-v0:
  algo: ppo
  name: ppo_picker
  seed: 0
  n_timesteps: 200000
  n_envs: 8
  policy: MlpPolicy
  policy_kwargs:
    net_arch:
    - 256
    - 256
    activation_fn: relu
  env_kwargs:
    observation: ranked
    reward: shaped
    mode: no_depot
    max_items: 10
    max_steps: 50
    shaping_gamma: 0.99
  items:
  - 1
  - 10
  eval_freq: 50000
  eval_episodes: 100
  checkpoint_freq: 250000
  final_eval_episodes: 0
  vec_env: dummy
  progress_bar: false
  stores: train
  cap_factor: 2.0
  learning_rate: 0.0007
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.5
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
