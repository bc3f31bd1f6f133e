# Session 15, candidate U (runs/s15f/rule.txt): expert iteration. The shipped fleet network's
# config (runs/s12_seq_*/config.yaml: sequential, window 2, 128x128) trained by DAgger from the
# look-ahead layer over the network it starts from (`--init` the seed's shipped Q* checkpoint):
# the teacher is the fleet sim's served default (FleetPolicyPlanner, look-ahead 16x16 through
# the PIBT shield) and acts every tick (beta 1), so the states are the served fleet's; the
# learner is trained on its moves by masked cross-entropy at a small step size, and a checkpoint
# is kept every 4 iterations for selection on validation. No PPO afterwards.
darkstore/Fleet-v0:
  activation_fn: relu
  batch_size: 512
  blocked: 0.05
  clip_range: 0.2
  critic: local
  critic_arch: [256, 256]
  dagger:
    teacher: lookahead
    teacher_lookahead: 16
    teacher_rollouts: 16
    iterations: 24
    beta0: 1.0
    beta_decay: 1.0
    episodes: 1
    epochs: 2
    bc_lr: 0.0001
    bc_batch: 512
    checkpoint_iterations: 4
  dwell_wants: false
  ent_coef: 0.01
  fleets: [4, 8, 8]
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
  n_timesteps: 0
  name: s15_xit
  net_arch: [128, 128]
  progress: 0.1
  sequential: true
  shield: mask
  sight: 0
  stores: [13x13]
  team: 0.0
  vf_coef: 0.5
  window: 2
