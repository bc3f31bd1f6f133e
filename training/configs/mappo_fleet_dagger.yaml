# The fleet policy by imitation: DAgger from a planner (a teacher at training time only), then
# optionally PPO. Read by training/fleet_imitation.py (yaml.safe_load); every key but dagger: is
# training/configs/mappo_fleet.yaml's. The shipped mappo_fleet.onnx is this configuration, seed 0,
# at the checkpoint chosen on validation (= training/configs/experiments/s17_por.yaml: DAgger from
# prioritized_orders at 16 priority orders a planning tick, then PPO with sequential decisions in
# priority order and GAE lambda 0.9, a checkpoint every 500k; the three seeds were stopped past
# 3.0M PPO steps for time (runs/s17/rule_s.txt, amended), each seed's checkpoint chosen by
# `python -m training.fleet_select select --score share` on a validation sample; shipped:
# s17_por_0_p3000320; training/EXPERIMENTS.md, session 17; session 12 shipped s12_seq_1_p5002240
# (DAgger from prioritized), session 10 s9_lam_0_p5504000 (all robots at once), session 8
# s8_es_1_p5504000 (lambda 0.5), session 7 the 2M-step network, sessions 5-6 600k).
darkstore/Fleet-v0:
  name: dagger_fleet            # run folder stem: runs/dagger_fleet_<seed>
  seed: 0                       # seeds the pick-lists, the mixture draws, BC and PPO
  n_timesteps: 6000000          # stage 2: PPO agent-steps after the value warm-up (0: DAgger only)
  fleets: [4, 8, 8]             # one 13x13 env per entry (DAgger rollouts and PPO alike)
  max_items: 10                 # training pick-lists: 1..10 slots, uniform, 'train' bucket only
  lists_per_env: 400            # fresh training lists per episode (an episode uses ~50)
  stores: ['13x13']             # training stores (fleet_train.store_pool)
  max_ticks: 500                # ticks per episode
  window: 2                     # local view radius: the 168-number observation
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
  gae_lambda: 0.9               # session 10 (runs/s10f/rule_share.txt); session 8: 0.5
  clip_range: 0.2
  ent_coef: 0.01
  vf_coef: 0.5
  max_grad_norm: 0.5
  dagger:
    teacher: prioritized_orders  # PrioritizedOrders labels every free robot's observation
    teacher_orders: 16          # its priority orders per planning tick (the planner's default: 64)
    iterations: 10              # DAgger iterations
    beta0: 1.0                  # iteration 0: the teacher drives
    beta_decay: 0.7             # beta_i = beta0 * 0.7^i: the learner takes over (0.04 at the last)
    episodes: 1                 # episodes per fleet entry per iteration (500 ticks each)
    epochs: 6                   # BC passes over the aggregated data per iteration
    bc_lr: !!float 1e-3
    bc_batch: 512
    value_warmup: 40000         # stage 2: agent-steps of PPO with the actor frozen first
    drop_unplanned: true        # no label for a robot whose search failed (WAIT = gave up)
    lr_decay: constant          # stage 2 step size: learning_rate throughout
    checkpoint_iterations: 10   # the weights after DAgger kept as a checkpoint too (_d10)
    checkpoint_every: 500000    # a checkpoint run folder every 500k PPO steps (early stopping)
