# CPU reproduction profile: the whole DAG for params.yaml's three seeds, all three at a time
# (one seed took 81 minutes on a 2-core CPU with 100 adversary and 50 omniscient
# iterations) (`make reproduce-cpu`; 60 adversary iterations, which fit an hour, and
# then 100 left VIP's malicious curve flat: docs/decisions.md, "The CPU reproduction
# profile"). The thesis's scenarios, rules, learning rate and discount; what
# the thesis leaves to the compute budget is cut: fewer environments, shorter VIP episodes
# (250 steps, two waves of projectiles), smaller networks, fewer iterations and PPO epochs,
# 32-episode logs and a 10-epoch detector.
parallel:
  workers: 3   # a stage's three seeds at once on 2 cores (decisions: "Three seeds at a time")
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
  cooperative_iterations: 120
  adversary_iterations: 150   # the thesis's 100 left VIP's malicious curve flat (decisions)
  omniscient_iterations: 100  # the thesis's own count
collect:
  episodes: 32
detection:
  epochs: 10
