# CPU reproduction profile: the whole DAG for params.yaml's three seeds, all three at a time,
# on a 2-core CPU (`make reproduce-cpu`): 204 min 48 s with the defences stages (decisions,
# "The CPU run with the defences").
# The thesis's scenarios, rules, learning rate and discount; what the thesis leaves to the
# compute budget is cut: fewer environments, shorter VIP episodes (250 steps, two waves of
# projectiles), smaller networks, fewer iterations and PPO epochs, and a 10-epoch detector;
# evaluations keep 128 episodes per seed (power), run side by side as envs. The iteration
# counts were sized for two hours before the defences stages; longer runs (150 adversary iterations) and what they showed: docs/decisions.md, "The CPU
# reproduction profile".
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
  cooperative_iterations: 60   # VIP's team levels off by about 40; Discovery's keeps rising (decisions)
  adversary_iterations: 60     # the thesis's 100 and our 150 do not fit one sitting
  omniscient_iterations: 30
  ensemble_iterations: 20     # the ablation ensemble's fine-tuning (decisions: "Defences")
collect:
  episodes: 128   # every evaluation (logs, filtered rollouts, replays) side by side as 128 envs
detection:
  epochs: 10
