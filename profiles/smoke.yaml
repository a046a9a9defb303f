# Smoke profile: overrides merged onto params.yaml so the whole DAG runs in minutes.
# Apply it to a throw-away copy (`make smoke`), never to this checkout's results.
seeds: [0]
scenarios:
  discovery: {num_envs: 2, max_steps: 16}
  vip: {num_envs: 2, max_steps: 16}
check:
  episodes: 1
model:
  message_dim: 4
  num_cells: [16]
training:
  n_minibatch_iters: 1
  minibatch_size: 10
  checkpoint_every: 1
schedule:
  cooperative_iterations: 2
  adversary_iterations: 1
  omniscient_iterations: 1
  adaptive_iterations: 1
  ensemble_iterations: 1
collect:
  episodes: 3
detection:
  window: 4
  epochs: 2
  options: {hid_dim: 8}
