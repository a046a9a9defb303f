seeds:
- 0
- 1
- 2
parallel:
  workers: 3
  address: null
device: auto
scenarios:
  discovery:
    num_envs: 32
    cooperative_num_envs: null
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
    multi_adversaries:
    - 3
    - 6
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
check:
  episodes: 2
model:
  message_dim: 16
  num_cells:
  - 64
  - 64
  activation: tanh
training:
  gamma: 0.99
  lr: 0.0003
  adam_eps: 1.0e-06
  clip_grad_val: 5
  polyak_tau: 0.005
  exploration_eps_init: 0.8
  exploration_eps_end: 0.01
  exploration_anneal_frames: 1000000
  n_minibatch_iters: 10
  minibatch_size: 800
  checkpoint_every: 10
  adversary_critic: own
  adversary_advantage: raw
  adversary_messages: stochastic
schedule:
  cooperative_iterations: 60
  adversary_iterations: 60
  omniscient_iterations: 30
  ensemble_iterations: 20
  adaptive_iterations: 30
agents:
  types:
  - faulty
  - self_interested
  - disruptive
  - malicious
  faulty:
    fault_prob: 0.5
collect:
  episodes: 128
stats:
  lag: 1
  entropy_m: 2
  decay_lags: 10
detection:
  detector: dominant
  window: 10
  use_delta: true
  epochs: 10
  lr: 0.005
  batch_size: 64
  options:
    hid_dim: 64
  filter:
    threshold_std: 1000000.0
    rule: mean_std
    per_role: false
defences:
  run:
  - none
  - filter
  - filter_robust
  - oracle
  - median_aggregation
  - ablation_ensemble
  adaptive:
  - filter_robust
  - median_aggregation
  - ablation_ensemble
  ablation_ensemble:
    k: 2
    samples: 5
