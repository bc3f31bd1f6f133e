darkstore/Fleet-v0:
  activation_fn: relu
  batch_size: 512
  blocked: 0.05
  clip_range: 0.2
  critic: local
  critic_arch:
  - 256
  - 256
  dagger:
    bc_batch: 512
    bc_lr: 0.001
    beta0: 1.0
    beta_decay: 0.7
    checkpoint_every: 500000
    checkpoint_iterations: 10
    consistent_rows: false
    drop_unplanned: true
    episodes: 1
    epochs: 6
    init: ''
    iterations: 10
    lr_decay: constant
    teacher: prioritized_orders
    teacher_lookahead: 16
    teacher_model: ''
    teacher_orders: 16
    teacher_rollouts: 16
    value_warmup: 40000
  dwell_wants: false
  ent_coef: 0.01
  fleets:
  - 4
  - 8
  - 8
  gae_lambda: 0.9
  gamma: 0.98
  in_way: 0.0
  intent: 0
  learning_rate: 0.0003
  lists_per_env: 400
  max_grad_norm: 0.5
  max_items: 10
  max_ticks: 500
  n_epochs: 5
  n_steps: 256
  n_timesteps: 3000000
  name: s18_w3
  net_arch:
  - 128
  - 128
  progress: 0.1
  seed: 1
  sequential: true
  shield: mask
  sight: 0
  stores:
  - 13x13
  team: 0.0
  vf_coef: 0.5
  window: 3
