# CPU reproduction profile: the whole DAG for params.yaml's three seeds, all three at a time,
# on a 2-core CPU (`make reproduce-cpu`): 92 min 35 s in one sitting for the run of 79f39e5
# (docs/results/cpu/RUN.md), against 204 min 48 s for 3c9b9fa before VIP's own schedule,
# forked jobs and the defences reading logs already played (decisions: "VIP's own
# schedule", "Seeds", "Defences").
# The thesis's scenarios, rules, learning rate and discount; what the thesis leaves to the
# compute budget is cut: fewer environments, shorter VIP episodes (250 steps, two waves of
# projectiles), smaller networks, fewer iterations and PPO epochs, and a 10-epoch detector;
# evaluations keep 128 episodes per seed (power), run side by side as envs. Longer runs
# (150 adversary iterations) and what they showed: docs/decisions.md, "The CPU
# reproduction profile".
parallel:
  workers: 3   # a stage's three seeds at once on 2 cores (decisions: "Three seeds at a time")
scenarios:
  discovery: {num_envs: 32, max_steps: 200}
  vip:
    num_envs: 32
    max_steps: 250
    # VIP's team learns its task only with Table B's frames and passes per iteration: 128
    # envs x 250 steps, 40 passes, 100 iterations (about 160k gradient steps; it crossed 0 at
    # about 110k). A VIP team iteration costs about 35 s a seed instead of 7, so this run is
    # projected at over three hours (decisions: "What makes VIP's team learn its task",
    # "A CPU run in which VIP's team learns")
    cooperative_num_envs: 128
    training: {n_minibatch_iters: 40}
    # none of VIP's 12 adversary curves rose past two standard errors in 60 iterations in the
    # run of 3c9b9fa (decisions: "VIP's own schedule"); beside a team at -63 none rose in 40,
    # and the self-interested one did in 80 (decisions: "VIP's adversaries beside a team")
    schedule:
      cooperative_iterations: 100
      adversary_iterations: 20
      omniscient_iterations: 10
      adaptive_iterations: 10
      ensemble_iterations: 10
model:
  message_dim: 16
  num_cells: [64, 64]
training:
  n_minibatch_iters: 10
  minibatch_size: 800
  checkpoint_every: 10
schedule:
  cooperative_iterations: 60   # both teams still rise at 60 (docs/results/cpu/curves)
  adversary_iterations: 60     # the thesis's 100 and our 150 do not fit one sitting
  omniscient_iterations: 30
  adaptive_iterations: 30      # each adaptive attacker, as long as the omniscient agent's
  ensemble_iterations: 20     # the ablation ensemble's fine-tuning (decisions: "Defences")
collect:
  episodes: 128   # every evaluation (logs, filtered rollouts, replays) side by side as 128 envs
detection:
  epochs: 10
