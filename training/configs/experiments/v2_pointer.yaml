# Experiment v2 of training/EXPERIMENTS.md: the item-pointer actor on the ranked observation
# (no previous move), 500k steps. Superseded by training/configs/ppo_picker.yaml (v3).
darkstore/DarkStore-v0:
  algo: ppo                     # plain PPO, no action mask: the bare policy must avoid shelves itself
  name: ppo_picker              # run folder / checkpoint stem
  seed: 0                       # training env i is seeded seed + i; eval callback seed + 1000
  n_timesteps: !!float 5e5      # environment steps of the whole run (about 9 min here)
  n_envs: 8                     # vectorised envs (DummyVecEnv: one process)
  vec_env: dummy                # 'dummy' (in-process; faster than subproc here) or 'subproc'
  policy: PointerPolicy         # item-pointer actor (training/pointer.py) + MLP critic
  policy_kwargs:
    net_arch:
      pi: [64, 64]              # hidden layers of the per-item scorer (shared by all items)
      vf: [128, 128]            # hidden layers of the critic MLP
    activation_fn: relu         # hidden activation
  learning_rate: !!float 1e-3   # Adam step size
  n_steps: 256                  # rollout length per env (8 x 256 = 2048 per update)
  batch_size: 256               # minibatch size
  n_epochs: 10                  # passes over each rollout
  gamma: 0.99                   # discount; the shaping term uses the same value
  gae_lambda: 0.5               # the exact shaping potential makes the TD error nearly the advantage
  clip_range: 0.2               # PPO ratio clip
  ent_coef: 0.0                 # no entropy bonus: the shaped reward explores enough
  vf_coef: 0.5                  # value-loss weight
  max_grad_norm: 0.5            # gradient clipping
  items: [1, 10]                # pick-list length drawn uniformly per episode
  stores: train                 # each episode on one of the 96 training stores (store_families)
  cap_factor: 2.0               # truncate an episode after 2 x its optimal length (min max_steps)
  env_kwargs:
    observation: ranked         # items nearest-first, each move's distance change as +-1 (no router)
    reward: shaped              # -1/step, -1/collision, potential = exact distance to go
    mode: no_depot              # the episode ends at the last pick
    max_items: 10               # observation padding: lists of up to 10 items
    max_steps: 50               # minimum truncation (cap_factor sets the rest)
  eval_freq: 50000              # EvalCallback period in env steps (training stores, 3 items)
  eval_episodes: 100            # episodes per EvalCallback evaluation
  checkpoint_freq: 250000       # CheckpointCallback period in env steps
  final_eval_episodes: 0        # validation: darkstore eval --stores validation --split validation
  progress_bar: false           # no progress bar (logs stay readable)
