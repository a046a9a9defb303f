# The advcomm pipeline. Paths reach stages only through their cmd; params.yaml holds
# every value. Stages are added per hypothesis (see README and DESIGN in docs/).
stages:
  random_baseline:
    foreach: [discovery, vip]
    do:
      cmd: python stages/random_baseline.py --scenario ${item} --out data/${item}/random_baseline.json
      deps:
        - stages/random_baseline.py
        - src/advcomm/baselines.py
        - src/advcomm/scenarios
      params:
        - seed
        - check
        - scenarios.${item}
      metrics:
        - data/${item}/random_baseline.json:
            cache: false
