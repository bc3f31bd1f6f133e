# Parameters of the darkstore graph, read by `ros2 launch darkstore_bringup darkstore.launch.py`
# and by `darkstore launch` (the same file). Keys use `/**/` so a namespace per robot works.
# Every parameter is documented in its node (ros2 param describe <node> <name>).

/**/lifecycle_manager:
  ros__parameters:
    node_names: [slotting_node, sim_node, picker_node]   # bring-up order
    transition_timeout: 120.0  # s per transition (configuring slotting may solve)

/**/slotting_node:
  ros__parameters:
    autostart: false         # the lifecycle manager configures and activates it
    layout_file: ""          # ready layout.json; "" = slot from data_dir
    data_dir: ""             # Instacart folder or order_id,sku CSV; "" = generated data
    format: instacart        # instacart | csv
    n_skus: 0                # 0 = one SKU per slot
    rows: 13                 # standard store size
    cols: 13
    cross_aisle_every: 0
    method: route            # route | ilp_swap | ilp | frequency | abc | random
    route_moves: 5000        # route: annealing moves (deterministic: same data, same layout)
    route_sample: 2000       # route: training orders in the mean-route objective
    extra_faces: -1          # slots left over by n_skus become extra faces of fast movers
    lam: 1.0                 # weight of the pair-affinity term
    top_k: 30                # pairs linearised in the ILP
    time_limit: 120.0        # HiGHS seconds, a cap (ilp, ilp_swap, warm start ilp)
    ilp_gap: 0.02            # HiGHS stops at this gap: deterministic, same layout anywhere
    seed: 0
    generate_orders: 5000

/**/sim_node:
  ros__parameters:
    autostart: false
    layout_file: ""          # "" = the latched `layout` topic
    frame_id: map
    resolution: 1.0          # metres per cell
    state_rate: 2.0          # Hz of periodic robot_state
    allow_idle_moves: false  # accept moves without an active pick-list

/**/picker_node:
  ros__parameters:
    autostart: false
    policy: ppo              # ppo | ppo_sampled | ppo_masked | distance_rule | optimal | nearest | sshape | largest_gap | return
    sample_seed: 0           # ppo_sampled: seed of its draw (give each robot its own)
    model_path: ""           # "" = the shipped checkpoint
    max_items: 10
    queue_size: 100
    step_cap: 200
    move_timeout: 2.0        # s without an answer from the sim -> FAILED/TIMEOUT (held while the sim is inactive)
    start_timeout: 5.0
    sim_node: sim_node       # the sim whose lifecycle (<sim_node>/transition_event) the picker follows

/**/fleet_sim_node:
  ros__parameters:
    autostart: false
    layout_file: ""          # "" = the latched `layout` topic
    robot_count: 3           # robots robot_0 ... (darkstore launch --robots N sets it)
    planner: pibt            # pibt | prioritized | prioritized_orders | independent | mappo (learned)
    planner_model_path: ""   # mappo: .onnx with its .json card; "" = the shipped mappo_fleet.onnx
    planner_seed: 0          # mappo's sampling, pibt's priorities, prioritized's restarts and orders
    planner_deterministic: false  # mappo: most likely action (stalls in stand-offs; needs planner_lookahead 0)
    planner_shield: pibt     # mappo's safety layer: pibt (mask, then PIBT resolves conflicts) | mask
    planner_lookahead: 16    # mappo: ticks of look-ahead over its draws (0 = off; a centralised layer)
    planner_rollouts: 16     # mappo: candidate draws per tick of the look-ahead
    planner_orders: 64       # prioritized_orders: priority orders tried each time it plans
    tick_period: 0.1         # s per synchronous tick of all robots
    pick_ticks: 1
    drop_ticks: 1
    humans: 0

/**/fleet_dispatcher_node:
  ros__parameters:
    robot_count: 3
    allocation: nearest
    max_items: 10
    queue_size: 1000

/**/recorder_node:
  ros__parameters:
    bag_path: ""             # "" = bags/darkstore_<date>_<time>
    discovery_period: 0.5
    flush_period: 1.0        # s between chunk flushes

/**/order_stream_node:
  ros__parameters:
    data_dir: ""             # "" = generated orders
    format: instacart
    count: 20                # pick-lists to send; 0 = until stopped
    rate: 2.0                # pick-lists per second
    max_items: 10
    seed: 1
