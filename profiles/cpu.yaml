# CPU reproduction profile: the whole DAG for one seed in about an hour on a 2-core CPU
# (`make reproduce-cpu`). Thesis scenarios and rules; smaller networks, fewer envs and
# iterations, fewer PPO epochs (all things the thesis leaves to the compute budget).
scenarios:
  discovery: {num_envs: 32, max_steps: 200}
  vip: {num_envs: 32, max_steps: 250}
model:
  message_dim: 16
  num_cells: [64, 64]
training:
  n_minibatch_iters: 10
  minibatch_size: 800
  checkpoint_every: 10
schedule:
  cooperative_iterations: 150
  adversary_iterations: 50
  omniscient_iterations: 3
collect:
  episodes: 32
detection:
  epochs: 10
