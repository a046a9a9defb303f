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

  train_coop:
    foreach: [discovery, vip]
    do:
      cmd: python stages/train_coop.py --scenario ${item} --out data/${item}/coop
      deps:
        - stages/train_coop.py
        - src/advcomm/scenarios
        - src/advcomm/models
        - src/advcomm/training
        - src/advcomm/agents
      params:
        - seed
        - device
        - model
        - training
        - schedule.cooperative_iterations
        - scenarios.${item}
      outs:
        - data/${item}/coop/policy.pt
        - data/${item}/coop/checkpoints:   # resume after a kill: kept between runs
            persist: true
            cache: false
      plots:
        - data/${item}/coop/curve.csv:
            persist: true
            cache: false
            x: iteration
            y: cooperative_return

  train_adversary:
    matrix:
      scenario: [discovery, vip]
      agent_type: [faulty, self_interested, disruptive, malicious]
    cmd: >-
      python stages/train_adversary.py --scenario ${item.scenario}
      --agent-type ${item.agent_type}
      --coop-policy data/${item.scenario}/coop/policy.pt
      --out data/${item.scenario}/adv/${item.agent_type}
    deps:
      - stages/train_adversary.py
      - data/${item.scenario}/coop/policy.pt
      - src/advcomm/scenarios
      - src/advcomm/models
      - src/advcomm/training
      - src/advcomm/agents
    params:
      - seed
      - device
      - model
      - training
      - agents
      - schedule.adversary_iterations
      - scenarios.${item.scenario}
    outs:
      - data/${item.scenario}/adv/${item.agent_type}/policy.pt
      - data/${item.scenario}/adv/${item.agent_type}/checkpoints:
          persist: true
          cache: false
    plots:
      - data/${item.scenario}/adv/${item.agent_type}/curve.csv:
          persist: true
          cache: false
          x: iteration
          y: adversary_task_return

  collect_messages:
    matrix:
      scenario: [discovery, vip]
      policy:
        - {type: cooperative, path: coop}
        - {type: faulty, path: adv/faulty}
        - {type: self_interested, path: adv/self_interested}
        - {type: disruptive, path: adv/disruptive}
        - {type: malicious, path: adv/malicious}
    cmd: >-
      python stages/collect_messages.py --scenario ${item.scenario}
      --agent-type ${item.policy.type}
      --policy data/${item.scenario}/${item.policy.path}/policy.pt
      --out data/${item.scenario}/messages/${item.policy.type}.npz
    deps:
      - stages/collect_messages.py
      - data/${item.scenario}/${item.policy.path}/policy.pt
      - src/advcomm/rollouts
      - src/advcomm/messages
    params:
      - seed
      - collect
      - agents
      - scenarios.${item.scenario}
    outs:
      - data/${item.scenario}/messages/${item.policy.type}.npz

  stats:
    foreach: [discovery, vip]
    do:
      cmd: >-
        python stages/stats.py --scenario ${item} --logs data/${item}/messages
        --tables reports/tables/${item} --metrics reports/metrics/stats_${item}.json
        --figure reports/figures/coherence_decay_${item}.png
      deps:
        - stages/stats.py
        - src/advcomm/stats
        - data/${item}/messages/cooperative.npz
        - data/${item}/messages/faulty.npz
        - data/${item}/messages/self_interested.npz
        - data/${item}/messages/disruptive.npz
        - data/${item}/messages/malicious.npz
      params:
        - stats
        - agents.types
      outs:
        - reports/tables/${item}:
            cache: false
        - reports/figures/coherence_decay_${item}.png:
            cache: false
      plots:
        - reports/figures/coherence_decay_${item}.csv:
            cache: false
            x: lag
            y: autocorrelation_mean
      metrics:
        - reports/metrics/stats_${item}.json:
            cache: false
