# Session 18 candidate V (runs/s18/rule_v.txt): s17_por.yaml (the shipped S configuration) with a 7 x 7 view (window 3) instead of 5 x 5, one change; PPO for 3M agent-steps (S* stopped at 3.0M).
# (s17_por.yaml: the shipped Q configuration with the DAgger teacher prioritized_orders at 16 priority orders.)
# The fleet policy by imitation: DAgger from the prioritized planner (a teacher at training
# time only), then optionally PPO. Read by training/fleet_imitation.py (yaml.safe_load);
# every key but dagger: is training/configs/mappo_fleet.yaml's. Results: training/EXPERIMENTS.md.
darkstore/Fleet-v0:
  name: s18_w3
  seed: 0                       # seeds the pick-lists, the mixture draws, BC and PPO
  n_timesteps: 3000000          # stage 2: PPO agent-steps after the value warm-up (3M, as S*)
  fleets: [4, 8, 8]             # one 13x13 env per entry (DAgger rollouts and PPO alike)
  max_items: 10                 # training pick-lists: 1..10 slots, uniform, 'train' bucket only
  lists_per_env: 400            # fresh training lists per episode (an episode uses ~50)
  stores: ['13x13']             # training stores (fleet_train.store_pool)
  max_ticks: 500                # ticks per episode
  window: 3                     # local view radius: 7 x 7 (S: 2, 5 x 5)
  sequential: true              # decide in priority order; a 25-number commitment window more
  progress: 0.1                 # stage 2 reward terms, as mappo_fleet.yaml
  blocked: 0.05
  in_way: 0.0
  team: 0.0
  net_arch: [128, 128]          # actor (and critic) hidden layers, as mappo_fleet.yaml
  critic: local
  activation_fn: relu
  learning_rate: !!float 3e-4   # stage 2 Adam step size
  n_steps: 256
  batch_size: 512
  n_epochs: 5
  gamma: 0.98
  gae_lambda: 0.9               # E: 0.5; a longer credit for what a jam costs (rule_y)
  clip_range: 0.2
  ent_coef: 0.01
  vf_coef: 0.5
  max_grad_norm: 0.5
  dagger:
    teacher: prioritized_orders  # PrioritizedOrders (16 priority orders a planning tick) labels every free robot
    teacher_orders: 16          # priority orders per planning tick (6.6 ms a tick at N = 8, session 16)
    iterations: 10
    beta0: 1.0                  # iteration 0: the teacher drives
    beta_decay: 0.7
    episodes: 1                 # episodes per fleet entry per iteration (500 ticks each)
    epochs: 6
    bc_lr: !!float 1e-3
    bc_batch: 512
    value_warmup: 40000         # stage 2: agent-steps of PPO with the actor frozen first
    drop_unplanned: true
    lr_decay: constant          # as s7_long.yaml
    checkpoint_iterations: 10     # the weights after DAgger, kept as checkpoint _d10
    checkpoint_every: 500000    # a checkpoint run folder at the first rollout past every 500k PPO steps
