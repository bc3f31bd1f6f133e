# Shared-parameter PPO for the fleet (one network, every robot acts on its own observation).
# Read by training/fleet_train.py with yaml.safe_load; results in training/EXPERIMENTS.md.
darkstore/Fleet-v0:
  name: mappo_fleet             # run folder stem: runs/mappo_fleet_<seed>
  seed: 0                       # seeds the training pick-lists, the envs and PPO
  n_timesteps: !!float 6e5      # agent-steps of the whole run (20 agents per env tick)
  fleets: [4, 8, 8]             # one 13x13 parallel env per entry: 4 + 8 + 8 = 20 agents (sub-envs)
  max_items: 10                 # training pick-lists: 1..10 slots, uniform
  lists_per_env: 4000           # training-split pick-lists per parallel env (in order, cycling)
  stores: ['13x13']             # training stores: 13x13 and/or family-train (fleet_train.store_pool)
  max_ticks: 500                # ticks per episode (truncation)
  window: 2                     # local view radius: 5x5 cells in 6 channels (fleet_env.CHANNELS)
  progress: 0.1                 # reward per cell walked towards the goal (minus per cell away)
  blocked: 0.05                 # penalty per move refused because of another robot
  in_way: 0.0                   # penalty for blocking a robot of higher priority (off: see EXPERIMENTS.md)
  team: 0.0                     # weight of the fleet's mean reward (0: each robot its own)
  net_arch: [128, 128]          # hidden layers of the actor (and of a local critic)
  critic: local                 # local: critic on the robot's own view; central: MAPPO (see fleet_rl)
  critic_arch: [256, 256]       # hidden layers of a central critic
  activation_fn: relu           # hidden activation
  learning_rate: !!float 1e-3   # Adam step size (3e-4 learned far slower in a 60k-step check)
  n_steps: 256                  # rollout ticks per sub-env (20 x 256 = 5120 agent-steps)
  batch_size: 512               # minibatch size
  n_epochs: 5                   # passes over each rollout
  gamma: 0.98                   # discount (about 50 ticks of horizon)
  gae_lambda: 0.5               # GAE lambda: lowish, the progress term is dense
  clip_range: 0.2               # PPO ratio clip
  ent_coef: 0.01                # entropy bonus: keeps sampling, which breaks stand-offs
  vf_coef: 0.5                  # value-loss weight
  max_grad_norm: 0.5            # gradient clipping
