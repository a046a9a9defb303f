# Timing profile (benchmarks/thesis_time.py): the thesis profile with only the training
# iteration counts and the detector epochs cut. Every size that sets the cost of one unit
# (environments, steps, episodes, networks, PPO minibatches, windows) stays the thesis's,
# so the per-iteration and per-epoch times measured here scale to the full schedule.
seeds: [0]
schedule:
  cooperative_iterations: 2
  adversary_iterations: 2
  omniscient_iterations: 2
  adaptive_iterations: 2
detection:
  epochs: 2
