# Smoke profile: overrides merged onto params.yaml so the whole DAG runs in minutes.
# Apply it to a throw-away copy (`make smoke`), never to this checkout's results.
scenarios:
  discovery: {num_envs: 2, max_steps: 10}
  vip: {num_envs: 2, max_steps: 10}
check:
  episodes: 1
