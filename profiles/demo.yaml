# Demo profile: learns visibly on a 2-core CPU in under an hour (`make demo`).
# Smaller team networks, shorter episodes and fewer PPO epochs than the thesis run.
seeds: [0]
scenarios:
  discovery: {num_envs: 32, max_steps: 100}
  vip: {num_envs: 32, max_steps: 100}
model:
  message_dim: 16
  num_cells: [64, 64]
training:
  n_minibatch_iters: 4
  minibatch_size: 800
  checkpoint_every: 20
schedule:
  cooperative_iterations: 150
  adversary_iterations: 30
  omniscient_iterations: 30
  adaptive_iterations: 30
