# Session 9 single-robot candidate B (runs/s9s/rule.txt): dagger_prev_picker.yaml (the shipped
# configuration, 2M steps) with 4 passes over the aggregated data per DAgger iteration, not 2.
darkstore/DarkStore-v0:
  algo: ppo                     # the zip is an SB3 PPO model (its actor is what imitation trains)
  name: dagger_picker           # checkpoint stem (the run folder is --out)
  seed: 0                       # env i reset with seed + i; the DAgger draws from seed too
  n_timesteps: !!float 2e6      # environment steps of all rollouts (split over the iterations)
  n_envs: 16                    # envs stepped together (one batched forward pass per step)
  policy: PointerPolicy         # item-pointer actor (training/pointer.py) + MLP critic (unused)
  policy_kwargs:
    net_arch:
      pi: [64, 64]              # hidden layers of the per-item scorer (as ppo_picker.yaml)
      vf: [128, 128]            # critic (as ppo_picker.yaml; not trained by imitation)
    activation_fn: relu
    prev_move_logits: gated  # the previous move reaches the move logits
  items: [1, 10]                # pick-list length drawn uniformly per episode
  stores: train                 # each episode on one of the 96 training stores
  cap_factor: 2.0               # truncate an episode after 2 x its optimal length (min max_steps)
  env_kwargs:
    observation: ranked_prev    # as ppo_picker.yaml: the network and its ONNX are unchanged
    reward: shaped              # unused by imitation (kept so the config is a valid PPO config)
    mode: no_depot              # the episode ends at the last pick: the expert routes to it
    max_items: 10
    max_steps: 50
  eval_freq: 0
  checkpoint_freq: 0
  final_eval_episodes: 0        # validation: darkstore eval --stores validation --split validation
  progress_bar: false
  imitation:
    iterations: 10              # rollout -> label -> aggregate -> train, ten times
    beta0: 1.0                  # iteration 0 follows the expert only (behaviour cloning)
    beta_decay: 0.5             # beta_i = 0.5 ** i: the learner drives more every iteration
    epochs: 4                   # passes over the aggregated data per iteration (shipped: 2)
    batch_size: 512
    learning_rate: !!float 1e-3
    target: set                 # -log P(any optimal move): no arbitrary tie-break
