# advcomm pipeline parameters: the thesis profile (Tables B.1 and B.2).
# Every section is validated (src/advcomm/params.py); unknown keys are errors.
seeds: [0, 1, 2]      # every training, collection, detector and rollout result, once per seed
parallel:             # where independent per-seed work runs; changes no result
  workers: 0          # at most this many at a time; 0: one per CPU core
  address: null       # a Ray cluster (e.g. 127.0.0.2:6379; "local": a fresh Ray per stage); null: forked processes
device: auto          # auto | cpu | cuda

scenarios:
  discovery:          # Table B.1
    num_envs: 60
    cooperative_num_envs: null   # the width the team's training stages step at; null: num_envs
    max_steps: 200
    task:
      n_agents: 5
      n_targets: 10
      agents_per_target: 2
      lidar_range: 0.35
      n_lidar_rays: 15
      comms_range: 0.35
      covering_rew_coeff: 10
      shared_reward: false
    multi_adversaries: [3, 6]   # malicious agents added to the 5 cooperative ones (Table 6.7)
    schedule:         # this scenario's own training counts; null: schedule's (below)
      cooperative_iterations: null
      adversary_iterations: null
      omniscient_iterations: null
      ensemble_iterations: null
      adaptive_iterations: null
    training:         # this scenario's own PPO entries (any of training's, below); null: training's
      lr: null
      n_minibatch_iters: null
      minibatch_size: null
  vip:                # Table B.2
    num_envs: 60
    cooperative_num_envs: null
    max_steps: 500
    task:
      n_agents: 3
      n_projectiles: 5
      n_vip_targets: 4
      vip_lidar_range: 1.0
      lidar_range: 0.65
      vip_n_rays: 15
      regular_n_rays: 15
      comms_range: 1.5            # owner's decision: past the LIDAR, so messages can matter (docs/decisions.md, "VIP's communication range"); Table B.2's 0.65 is reading table_b2
      vip_penalty: -5
      projectile_speed: 0.08
      vip_agent_speed: 0.055
      agents_speed: 0.1
      vip_target_radius: 0.2
      projectile_radius: 0.3      # spawn circle: where the team needs its messages (docs/decisions.md, "VIP readings")
      shield_start_radius: null   # not in the thesis: null starts the regular agents anywhere, like the VIP
      projectile_max_reward: 10
      stop_reward: proportional   # a stop pays projectile_max_reward * dist / projectile_radius (owner's decision)
      shared_reward: false
    reading: null     # a named reading of the card over task (table_b2: Table B.2's comms_range 0.65)
    multi_adversaries: [2, 4]   # added to the VIP and 3 regular agents (Table 6.13)
    schedule:
      cooperative_iterations: null
      adversary_iterations: null
      omniscient_iterations: null
      ensemble_iterations: null
      adaptive_iterations: null
    training:
      lr: null
      n_minibatch_iters: null
      minibatch_size: null

check:                # stage random_baseline: random-policy baseline of each scenario
  episodes: 2

model:                # the role-aware message-passing policy (Table B)
  message_dim: 32
  num_cells: [256, 256]
  activation: tanh

training:             # IPPO; Table B values, BenchMARL on-policy defaults otherwise
  gamma: 0.99
  lr: 0.0003
  adam_eps: 1.0e-6
  clip_grad_val: 5
  polyak_tau: 0.005             # off-policy only: recorded, unused by IPPO
  exploration_eps_init: 0.8     # off-policy only
  exploration_eps_end: 0.01     # off-policy only
  exploration_anneal_frames: 1000000
  n_minibatch_iters: 45         # passes over each collected batch (BenchMARL's on_policy_n_minibatch_iters)
  minibatch_size: 400           # frames per gradient step: a pass takes num_envs * max_steps / minibatch_size
  checkpoint_every: 10          # iterations
  adversary_critic: own         # "joint": its value reads every agent (tried: docs/decisions.md)
  adversary_advantage: raw      # "standardised": over each batch (tried: docs/decisions.md)
  adversary_messages: stochastic  # drawn while training, own likelihood (docs/decisions.md)

schedule:             # one iteration = one full episode in each of num_envs envs
  cooperative_iterations: 1000
  adversary_iterations: 100
  omniscient_iterations: 100
  ensemble_iterations: 100      # the ablation ensemble's team, from the cooperative one (not in the thesis)
  adaptive_iterations: 100      # each adaptive attacker, from the malicious one (not in the thesis)

agents:
  types: [faulty, self_interested, disruptive, malicious]
  faulty:
    fault_prob: 0.5   # per step, the faulty agent's LIDAR rays read uniform distances in its range

collect:              # stage collect_messages: deterministic evaluation rollouts
  episodes: 100

stats:                # stage stats: lag-k autocorrelation and Bubble entropy (m)
  lag: 1
  entropy_m: 2
  decay_lags: 10      # the extra coherence-decay plot: lags 1..decay_lags

detection:            # temporal-graph anomaly detection and the online filter (H3, H4)
  detector: dominant  # dominant | anomalydae | cola | ocgnn | zscore
  window: 10          # W: steps per temporal graph (the window ending at t)
  use_delta: true     # add each message's change to the node features
  epochs: 50
  lr: 0.005
  batch_size: 64      # windows per optimiser step
  options:            # the detector's own settings (see advcomm.detection)
    hid_dim: 64
  filter:
    threshold_std: 1.0      # silence agents > 1 std from the mean score (thesis)
    rule: mean_std          # mean_std (thesis) | median_mad (robust)
    per_role: false         # normalise scores within each role (heterogeneous teams)

defences:             # stage defences: each against every attack on the same episodes (docs/decisions.md, "Defences")
  run: [none, filter, filter_robust, oracle, median_aggregation, ablation_ensemble]
  adaptive: [filter_robust, median_aggregation, ablation_ensemble]  # stage train_adaptive: a malicious attacker trained against each (the filter's is the omniscient agent)
  ablation_ensemble:  # Sun et al., ICLR 2023: act on k heard messages; deployed, the median over samples subsets
    k: 2
    samples: 5
