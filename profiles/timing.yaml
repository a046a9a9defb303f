# Timing profile (benchmarks/thesis_time.py): the thesis profile with only the training
# iteration counts and the detector epochs cut. Every size that sets the cost of one unit
# (environments, steps, episodes, networks, PPO minibatches, windows) stays the thesis's,
# so the per-iteration and per-epoch times measured here scale to the full schedule.
schedule:
  cooperative_iterations: 3
  adversary_iterations: 3
  omniscient_iterations: 3
detection:
  epochs: 2
